#include "apps/common/interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <iostream>

#include "apps/common/app.h"
#include "apps/common/user_stderr.h"

namespace activecal::app {
namespace {

// Lock-free, so that reading and setting them is async-signal-safe.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be lock-free");

// kComputing: a signal ends the process at once. kWriting: it only sets
// g_signal. kExiting: the handler has claimed the exit (EnterOutputPhase
// must not start writing).
enum Phase : int { kComputing = 0, kWriting = 1, kExiting = 2 };
std::atomic<int> g_phase{kComputing};

// The handler's two lines (SIGINT, SIGTERM), built ahead of time since a
// handler may not allocate: two buffers, the one in use named by an atomic
// index, so that a line being rebuilt is never the one the handler reads.
constexpr size_t kLineSize = 4096;
char g_lines[2][2][kLineSize];
size_t g_lengths[2][2];
std::atomic<int> g_current{0};

void BuildLines(const std::string& what) {
  const int next = 1 - g_current.load();
  for (int k = 0; k < 2; ++k) {
    std::string line = ProgramName() + ": interrupted (" + (k == 0 ? "SIGINT" : "SIGTERM") +
                       "): no result written" + (what.empty() ? "" : " (" + what + ")") + "\n";
    if (line.size() >= kLineSize) line = line.substr(0, kLineSize - 5) + "...)\n";
    std::memcpy(g_lines[next][k], line.data(), line.size());
    g_lengths[next][k] = line.size();
  }
  g_current.store(next);
}

extern "C" void OnSignal(int signal) {
  g_signal.store(signal, std::memory_order_relaxed);
  int expected = kComputing;
  if (g_phase.compare_exchange_strong(expected, kExiting)) {
    const int current = g_current.load();
    const int k = signal == SIGTERM ? 1 : 0;
    // The programs' stderr, not fd 2: a decoding thread may have fd 2 on
    // /dev/null at this moment (apps/common/user_stderr.h).
    WriteUserStderr(g_lines[current][k], g_lengths[current][k]);
    ::_exit(128 + signal);
  }
}

}  // namespace

void InstallInterruptHandler() {
  BuildLines("");
  struct sigaction action = {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  // Both signals held off while the handler runs. The handler stays (no
  // SA_RESETHAND): while the outputs are written every further signal only
  // sets the flag again, so a second Ctrl-C cannot kill the program between
  // staging and cleanup (it left the staging folder and no message); the
  // writing phase polls the flag and ends with its one line. SIGKILL
  // remains for a program that must die at once. No SA_RESTART: the only
  // blocking calls that a signal cuts short (waiting for gnuplot) check the
  // flag and retry.
  sigaddset(&action.sa_mask, SIGINT);
  sigaddset(&action.sa_mask, SIGTERM);
  action.sa_flags = 0;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int InterruptSignal() { return g_signal.load(std::memory_order_relaxed); }

std::function<bool()> StopRequested() {
  return []() { return g_signal.load(std::memory_order_relaxed) != 0; };
}

void SetInterruptedOutputs(const std::string& what) { BuildLines(what); }

bool EnterOutputPhase() {
  int expected = kComputing;
  if (g_phase.compare_exchange_strong(expected, kWriting)) return true;
  if (expected == kWriting) return true;  // nested
  // The handler is ending the process: write nothing, wait for the end.
  for (;;) ::pause();
}

void LeaveOutputPhase() {
  int expected = kWriting;
  g_phase.compare_exchange_strong(expected, kComputing);
}

int FailInterrupted(const std::string& what) {
  const int signal = InterruptSignal();
  std::cerr << ProgramName() << ": interrupted (" << (signal == SIGTERM ? "SIGTERM" : "SIGINT")
            << "): no result written" << (what.empty() ? "" : " (" + what + ")") << std::endl;
  return 128 + (signal != 0 ? signal : SIGINT);
}

}  // namespace activecal::app
