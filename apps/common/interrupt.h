// Cooperative interruption for the programs: SIGINT and SIGTERM set a flag
// instead of killing the process, the long-running parts (the refinement,
// the Monte Carlo loop) poll it through a std::function<bool()> in their
// options (estimation/ knows nothing of signals), and the program then exits
// without writing, so an interrupted run leaves the previous result or none,
// never half of one. A second signal of either kind takes the default action
// (the handler resets itself), so a hung run can still be stopped.
#ifndef ACTIVECAL_APPS_COMMON_INTERRUPT_H_
#define ACTIVECAL_APPS_COMMON_INTERRUPT_H_

#include <functional>
#include <string>

namespace activecal::app {

// Installs the SIGINT and SIGTERM handlers (sigaction). Call once, early.
void InstallInterruptHandler();

// The signal received (SIGINT or SIGTERM), or 0 when none has been.
int InterruptSignal();
inline bool Interrupted() { return InterruptSignal() != 0; }

// A stop predicate for options structs: true once a signal has arrived.
std::function<bool()> StopRequested();

// Prints "<program>: interrupted: no result written (<what>)" and returns the
// shell's exit code for the signal, 128 + signal (130 for SIGINT, 143 for
// SIGTERM).
int FailInterrupted(const std::string& what);

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_INTERRUPT_H_
