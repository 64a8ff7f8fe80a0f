#include "apps/common/interrupt.h"

#include <signal.h>

#include <atomic>
#include <iostream>

#include "apps/common/app.h"

namespace activecal::app {
namespace {

// Lock-free, so that setting it is async-signal-safe.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be lock-free");

extern "C" void OnSignal(int signal) { g_signal.store(signal, std::memory_order_relaxed); }

}  // namespace

void InstallInterruptHandler() {
  struct sigaction action = {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  // SA_RESETHAND: a second signal kills as usual. No SA_RESTART is needed:
  // the programs do no blocking reads that a signal would cut short.
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int InterruptSignal() { return g_signal.load(std::memory_order_relaxed); }

std::function<bool()> StopRequested() {
  return []() { return g_signal.load(std::memory_order_relaxed) != 0; };
}

int FailInterrupted(const std::string& what) {
  const int signal = InterruptSignal();
  std::cerr << ProgramName() << ": interrupted (" << (signal == SIGTERM ? "SIGTERM" : "SIGINT")
            << "): no result written (" << what << ")" << std::endl;
  return 128 + (signal != 0 ? signal : SIGINT);
}

}  // namespace activecal::app
