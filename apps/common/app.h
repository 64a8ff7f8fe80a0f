// Shared command-line plumbing for the activecal programs: gflags are read
// only in apps/, and user errors end in one clear stderr line and exit 1.
//
// The command line is parsed here rather than by gflags::ParseCommandLineFlags,
// which ignores unknown flags inside a --flagfile (--trails=1 ran 10 trials),
// ignores arguments that are not flags, reads 0x10 as 16, and exits with its
// own multi-line messages. Every argument must be a flag the program knows
// (its own, or glog's such as --minloglevel): --name=value, --name value,
// --bool, --nobool. --flagfile=FILE reads one flag a line (blank lines and
// lines starting with # are skipped) through the input guard
// (estimation/io/input_guard.h), nested up to kMaxFlagFileDepth. A flag
// given twice in one flag file is an error (as a key given twice in a YAML
// file); on the command line the last one wins, and the command line may
// override a flag file. Numbers are decimal
// (estimation/io/strict_number.h) and finite. --help and -h show the
// program's own flags with their defaults, --helpfull every flag, --version
// the source revision.
#ifndef ACTIVECAL_APPS_COMMON_APP_H_
#define ACTIVECAL_APPS_COMMON_APP_H_

#include <string>
#include <vector>

#include "geometry/status.h"

namespace activecal::app {

inline constexpr int kMaxFlagFileDepth = 8;

// Tunes the allocator for large images (app.cc says why), installs the
// interrupt handler (apps/common/interrupt.h), parses the command line as
// above and sets up logging (glog to stderr, no log files);
// `usage` is the description --help shows. A bad command line prints one
// "<program>: error: ..." line and exits 1; --help and --version exit 0.
void Init(int* argc, char*** argv, const std::string& usage);

// --help's layout: the program's flags by purpose, then worked examples and
// the exit codes. A flag in no group is listed under "other"; a group that
// names a flag the program does not define is a programmer error.
struct HelpGroup {
  std::string title;               // "input and output"
  std::vector<std::string> flags;  // names without "--"
};
struct Help {
  std::string usage;               // what the program does, and its usage lines
  std::vector<HelpGroup> groups;
  // Worked examples: a "# what it does" line, then the command line.
  std::vector<std::string> examples;
  // The program's own exit codes beyond 0, 1 and 130/143: "3  ...".
  std::vector<std::string> exit_codes;
};
void Init(int* argc, char*** argv, const Help& help);

// Prints "<program>: error: <message>" to stderr and returns exit code 1,
// so that callers write `return app::Fail(...)`.
int Fail(const std::string& message);

// The program's name as Init found it (argv[0] without its folder).
const std::string& ProgramName();

// The flag files read by Init, in order (inputs of the run).
const std::vector<std::string>& FlagFiles();

// One flag as written: --name=value (has_value), --name or --noname.
struct FlagSetting {
  std::string name;     // without dashes, as written (noquiet stays noquiet)
  std::string value;
  bool has_value = false;
  std::string where;    // "the command line" or "FILE, line N"
};

// Splits a flag file's text into settings; an error names `source` and the
// line ("FILE, line 3: expected --name=value, got 'trials=1'").
StatusOr<std::vector<FlagSetting>> ParseFlagFileText(const std::string& text, const std::string& source);

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_APP_H_
