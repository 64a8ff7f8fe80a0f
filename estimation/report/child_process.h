// Child processes (gnuplot) without std::system: system() ignores SIGINT in
// the caller while the child runs, so an interrupt sent to the program alone
// would be lost, and it waits however long the child takes. RunChild polls
// the stop predicate while it waits and ends the child when it is asked to.
#ifndef ACTIVECAL_ESTIMATION_REPORT_CHILD_PROCESS_H_
#define ACTIVECAL_ESTIMATION_REPORT_CHILD_PROCESS_H_

#include <functional>
#include <string>
#include <vector>

namespace activecal::report {

struct ChildResult {
  bool started = false;  // false: the program could not be run
  bool stopped = false;  // should_stop asked for it: the child was ended
  int exit_code = -1;    // its exit status; -1 when it did not exit by itself
};

// Runs argv[0] (looked up on PATH when it has no '/') with `argv`, stdin and
// stdout on /dev/null and stderr into `stderr_path` (/dev/null when empty),
// and waits for it, polling `should_stop` (may be empty) every 10 ms: then
// the child gets SIGTERM, and SIGKILL a second later.
ChildResult RunChild(const std::vector<std::string>& argv, const std::string& stderr_path,
                     const std::function<bool()>& should_stop);

// The path of `name` on PATH (or `name` itself when it holds a '/'), when it
// is an executable file; empty otherwise.
std::string FindExecutable(const std::string& name);

}  // namespace activecal::report

#endif  // ACTIVECAL_ESTIMATION_REPORT_CHILD_PROCESS_H_
