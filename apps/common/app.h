// Shared command-line plumbing for the activecal programs: gflags are read
// only in apps/, and user errors end in one clear stderr line and exit 1.
#ifndef ACTIVECAL_APPS_COMMON_APP_H_
#define ACTIVECAL_APPS_COMMON_APP_H_

#include <string>

namespace activecal::app {

// Parses flags and sets up logging (glog to stderr, no log files); `usage`
// is the one-line description shown by --help.
void Init(int* argc, char*** argv, const std::string& usage);

// Prints "<program>: error: <message>" to stderr and returns exit code 1,
// so that callers write `return app::Fail(...)`.
int Fail(const std::string& message);

// The program's name as Init found it (argv[0] without its folder).
const std::string& ProgramName();

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_APP_H_
