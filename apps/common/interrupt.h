// Interruption for the programs. SIGINT and SIGTERM end a run within
// milliseconds and never leave half of a result:
//
//  - While a program computes (nothing of its own on disk yet), the handler
//    prints "<program>: interrupted (SIGINT): no result written (<what>)"
//    and ends the process at once (_exit(128 + signal)); no step, however
//    long and whatever library it runs in (a Ceres covariance, a YAML parse,
//    OpenCV), needs to poll for that.
//  - While a program writes its outputs (apps/common/output_transaction.h
//    stages them and renames them into place), the handler only sets a flag:
//    the writing code polls it between files, removes what it staged and
//    the program then exits with the same line and code. The final renames
//    hold signals off, so a result is whole or absent.
//
// The long loops of the libraries (the refinement, the Monte Carlo trials,
// the planner's ranking, the image loops) also poll StopRequested() through
// their options (estimation/ knows nothing of signals), so that library
// users get the same stop. A second signal takes the default action (the
// handler resets itself), so a hung run can still be stopped.
#ifndef ACTIVECAL_APPS_COMMON_INTERRUPT_H_
#define ACTIVECAL_APPS_COMMON_INTERRUPT_H_

#include <functional>
#include <string>

namespace activecal::app {

// Installs the SIGINT and SIGTERM handlers (sigaction); app::Init calls it
// before anything else, so that no signal finds a program without it.
void InstallInterruptHandler();

// The signal received (SIGINT or SIGTERM), or 0 when none has been.
int InterruptSignal();
inline bool Interrupted() { return InterruptSignal() != 0; }

// A stop predicate for options structs: true once a signal has arrived.
std::function<bool()> StopRequested();

// What an interrupted run names as not written (its output paths), for the
// handler's line; set as soon as the program knows its outputs.
void SetInterruptedOutputs(const std::string& what);

// The output phase (OutputTransaction): signals set the flag instead of
// ending the process. Enter returns false when a signal is already ending
// the process (the caller then writes nothing); Leave returns to the
// immediate exit.
bool EnterOutputPhase();
void LeaveOutputPhase();

// Prints "<program>: interrupted (SIGINT): no result written (<what>)" and
// returns the shell's exit code for the signal, 128 + signal (130 for
// SIGINT, 143 for SIGTERM).
int FailInterrupted(const std::string& what);

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_INTERRUPT_H_
