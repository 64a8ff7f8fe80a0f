#include "apps/common/app.h"

#include <sys/stat.h>
#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <set>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "apps/common/interrupt.h"
#include "apps/common/run_info.h"
#include "apps/common/user_stderr.h"
#include "estimation/io/image_codec.h"
#include "estimation/io/input_guard.h"
#include "estimation/io/strict_number.h"

namespace activecal::app {
namespace {

std::string g_program = "activecal";
std::vector<std::string> g_flag_files;

// Paths are shown whole (within reason) in messages; values cut at 40.
constexpr size_t kShownPath = 1024;

// gflags' own flags that this parser does not implement: refused by name
// rather than accepted and ignored.
const std::set<std::string>& Unsupported() {
  static const std::set<std::string> names = {"fromenv",  "tryfromenv", "undefok",    "helpshort",
                                              "helpxml",  "helpon",     "helpmatch",  "helppackage"};
  return names;
}

// The flags defined in the program's own source file (apps/activecal_*.cc),
// as opposed to glog's and gflags' own.
bool IsProgramFlag(const gflags::CommandLineFlagInfo& info) {
  const std::string& file = info.filename;
  const std::string base = file.substr(file.find_last_of('/') + 1);
  return base.rfind("activecal_", 0) == 0 && file.find("/common/") == std::string::npos;
}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// "; did you mean --trials?" for a near miss among the program's flags.
std::string Suggestion(const std::string& name) {
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  std::string best;
  size_t best_distance = 3;  // at most two edits away
  for (const auto& f : flags) {
    if (!IsProgramFlag(f)) continue;
    const size_t d = EditDistance(name, f.name);
    if (d < best_distance) {
      best_distance = d;
      best = f.name;
    }
  }
  return best.empty() ? "" : "; did you mean --" + best + "?";
}

[[noreturn]] void Exit(const std::string& message) {
  std::cerr << g_program << ": error: " << message << std::endl;
  std::exit(1);
}

// A flag's default as --help shows it: strings quoted, numbers rounded to 6
// significant digits (gflags keeps 0.1 as 0.10000000000000001).
std::string ShownDefault(const gflags::CommandLineFlagInfo& f) {
  if (f.type == "string") return "\"" + f.default_value + "\"";
  if (f.type == "double") {
    double v = 0.0;
    if (ParseDecimalNumber(f.default_value, &v) == NumberSyntax::kOk) {
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%.6g", v);
      return buf;
    }
  }
  return f.default_value;
}

void PrintHelp(const Help& help) {
  std::printf("%s\n\nflags by purpose (with their defaults):\n", help.usage.c_str());
  std::vector<gflags::CommandLineFlagInfo> all;
  gflags::GetAllFlags(&all);
  std::map<std::string, gflags::CommandLineFlagInfo> flags;
  for (const auto& f : all)
    if (IsProgramFlag(f)) flags[f.name] = f;
  std::set<std::string> shown;
  const auto print = [](const gflags::CommandLineFlagInfo& f) {
    std::printf("  --%s=%s\n      %s\n", f.name.c_str(), ShownDefault(f).c_str(), f.description.c_str());
  };
  for (const HelpGroup& group : help.groups) {
    std::printf("\n%s:\n", group.title.c_str());
    for (const std::string& name : group.flags) {
      const auto it = flags.find(name);
      CHECK(it != flags.end()) << "--help names --" << name << ", which this program does not define";
      if (shown.insert(name).second) print(it->second);
    }
  }
  bool other = false;
  for (const auto& [name, f] : flags) {
    if (shown.count(name)) continue;
    if (!other) std::printf("\n%s:\n", help.groups.empty() ? "flags" : "other");
    other = true;
    print(f);
  }
  std::printf(
      "\ncommon:\n"
      "  --flagfile=FILE\n      read flags from FILE, one a line (# starts a comment line)\n"
      "  --help, -h\n      this text; --helpfull lists every flag, glog's (--minloglevel, --v) included\n"
      "  --version\n      the source revision and where the image codecs are loaded from\n");
  if (!help.examples.empty()) {
    std::printf("\nexamples:\n");
    for (const std::string& line : help.examples) std::printf("  %s\n", line.c_str());
  }
  std::printf("\nexit codes:\n  0  done\n  1  bad input or an error: one line on stderr, nothing written\n");
  for (const std::string& line : help.exit_codes) std::printf("  %s\n", line.c_str());
  std::printf("  130, 143  interrupted (SIGINT, SIGTERM): nothing half-written\n");
}

// A settings value, checked strictly for numeric flags (gflags itself reads
// 0x10 as 16 and takes nan, inf and 1e999).
std::string CheckValue(const gflags::CommandLineFlagInfo& info, const std::string& value) {
  if (info.type == "int32" || info.type == "int64" || info.type == "uint32" || info.type == "uint64") {
    int64_t v = 0;
    const NumberSyntax syntax = ParseDecimalInteger(value, &v);
    if (syntax == NumberSyntax::kOutOfRange) return "integer out of range: '" + PrintableValue(value) + "'";
    if (syntax != NumberSyntax::kOk) return NumberSyntaxMessage(syntax, value, "integer");
    const bool is_unsigned = info.type[0] == 'u';
    if (is_unsigned && value[0] == '-') return "must not be negative, got '" + PrintableValue(value) + "'";
    const bool is32 = info.type == "int32" || info.type == "uint32";
    if (is32 && (v < (is_unsigned ? 0 : INT32_MIN) || v > (is_unsigned ? int64_t{UINT32_MAX} : INT32_MAX))) {
      return "integer out of range: '" + PrintableValue(value) + "'";
    }
  } else if (info.type == "double") {
    double v = 0.0;
    const NumberSyntax syntax = ParseDecimalNumber(value, &v);
    if (syntax == NumberSyntax::kNaN || syntax == NumberSyntax::kInf) return "must be a finite number, got '" + value + "'";
    if (syntax != NumberSyntax::kOk) return NumberSyntaxMessage(syntax, value, "number");
  }
  return "";
}

// Collects the settings of the command line, expanding flag files in place.
class ArgumentParser {
 public:
  bool help = false, helpfull = false, version = false;
  std::vector<FlagSetting> settings;

  void Arguments(const std::vector<std::string>& args) {
    // The command line may repeat a flag (the last wins, as gflags has it:
    // `alias run='prog --trials=10'; run --trials=100`); a flag file may not.
    for (size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == "--") {
        if (i + 1 < args.size()) {
          Exit("unexpected argument '" + PrintableValue(args[i + 1]) +
               "': the programs take flags only (--name=value; see --help)");
        }
        break;
      }
      if (a.size() < 2 || a[0] != '-') {
        Exit("unexpected argument '" + PrintableValue(a) + "': the programs take flags only (--name=value; see --help)");
      }
      if (a == "-h" || a == "--help" || a == "-help" || a == "-?") {
        help = true;
        continue;
      }
      FlagSetting s = Split(a, "the command line");
      if (s.name == "helpfull") {
        helpfull = true;
        continue;
      }
      if (s.name == "version") {
        version = true;
        continue;
      }
      // --name value: the next argument, for a flag that is not boolean.
      gflags::CommandLineFlagInfo info;
      if (!s.has_value && s.name != "flagfile" && gflags::GetCommandLineFlagInfo(s.name.c_str(), &info) &&
          info.type != "bool") {
        if (i + 1 >= args.size()) Exit("--" + s.name + ": missing value (--" + s.name + "=VALUE)");
        s.value = args[++i];
        s.has_value = true;
      } else if (!s.has_value && s.name == "flagfile") {
        if (i + 1 >= args.size()) Exit("--flagfile: missing value (--flagfile=FILE)");
        s.value = args[++i];
        s.has_value = true;
      }
      Add(s, nullptr, 0);
    }
  }

 private:
  static FlagSetting Split(const std::string& text, const std::string& where) {
    FlagSetting s;
    const size_t dashes = text.compare(0, 2, "--") == 0 ? 2 : 1;
    const size_t eq = text.find('=');
    s.name = text.substr(dashes, eq == std::string::npos ? std::string::npos : eq - dashes);
    if (eq != std::string::npos) {
      s.value = text.substr(eq + 1);
      s.has_value = true;
    }
    s.where = where;
    return s;
  }

  void Add(const FlagSetting& s, std::map<std::string, std::string>* seen, int depth) {
    if (s.name == "flagfile") {
      if (!s.has_value || s.value.empty()) Exit("--flagfile: missing file name (in " + s.where + ")");
      ReadFlagFile(s.value, s.where, depth + 1);
      return;
    }
    const std::string canonical = Canonical(s);
    if (seen == nullptr) {
      settings.push_back(s);
      return;
    }
    const auto [it, inserted] = seen->emplace(canonical, s.where);
    if (!inserted) {
      Exit("--" + canonical + " is given twice (" + (it->second == s.where ? "in " + s.where : it->second + " and " + s.where) +
           "); give it once in a file");
    }
    settings.push_back(s);
  }

  // The flag a setting names (noquiet names quiet), or an exit naming the
  // unknown flag and where it was.
  static std::string Canonical(const FlagSetting& s) {
    if (s.name.empty()) Exit("'-' or '--' without a flag name (in " + s.where + ")");
    gflags::CommandLineFlagInfo info;
    if (Unsupported().count(s.name)) {
      Exit("--" + s.name + " is not supported (in " + s.where + "): give the flags on the command line or in a "
           "--flagfile; --help lists them");
    }
    if (gflags::GetCommandLineFlagInfo(s.name.c_str(), &info)) return s.name;
    if (s.name.rfind("no", 0) == 0 && !s.has_value &&
        gflags::GetCommandLineFlagInfo(s.name.substr(2).c_str(), &info) && info.type == "bool") {
      return s.name.substr(2);
    }
    Exit("unknown flag --" + PrintableValue(s.name) + " (in " + s.where + ")" + Suggestion(s.name));
  }

  void ReadFlagFile(const std::string& path, const std::string& where, int depth) {
    if (depth > kMaxFlagFileDepth) {
      Exit("--flagfile=" + PrintableValue(path, kShownPath) + " (in " + where + "): flag files nested more than " +
           std::to_string(kMaxFlagFileDepth) + " deep (one includes itself?)");
    }
    const StatusOr<std::string> text = ReadInputFile(path, InputKind::kFlagFile);
    if (!text.ok()) Exit("--flagfile=" + PrintableValue(path, kShownPath) + ": " + text.message());
    g_flag_files.push_back(path);
    const StatusOr<std::vector<FlagSetting>> lines = ParseFlagFileText(*text, path);
    if (!lines.ok()) Exit(lines.message());
    std::map<std::string, std::string> seen;  // within this file
    for (const FlagSetting& s : *lines) Add(s, &seen, depth);
  }
};

}  // namespace

StatusOr<std::vector<FlagSetting>> ParseFlagFileText(const std::string& text, const std::string& source) {
  std::vector<FlagSetting> out;
  size_t start = 0;
  for (int line = 1; start <= text.size(); ++line) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string s = text.substr(start, end - start);
    start = end + 1;
    if (!s.empty() && s.back() == '\r') s.pop_back();
    const size_t first = s.find_first_not_of(" \t");
    if (first == std::string::npos || s[first] == '#') {
      if (end == text.size()) break;
      continue;
    }
    s = s.substr(first);
    const std::string where = PrintableValue(source, kShownPath) + ", line " + std::to_string(line);
    if (s.find('\0') != std::string::npos) return Status::Error(where + ": holds a NUL byte (not a text file?)");
    if (s.size() < 2 || s[0] != '-') {
      return Status::Error(where + ": expected --name=value, got '" + PrintableValue(s) + "'");
    }
    FlagSetting f;
    const size_t dashes = s.compare(0, 2, "--") == 0 ? 2 : 1;
    const size_t eq = s.find('=');
    f.name = s.substr(dashes, eq == std::string::npos ? std::string::npos : eq - dashes);
    // Without a value, trailing blanks are not part of the name.
    if (eq == std::string::npos) f.name = f.name.substr(0, f.name.find_last_not_of(" \t") + 1);
    if (eq != std::string::npos) {
      f.value = s.substr(eq + 1);
      f.has_value = true;
    }
    if (f.name.empty() || f.name.find_first_of(" \t") != std::string::npos) {
      return Status::Error(where + ": expected --name=value, got '" + PrintableValue(s) + "'");
    }
    f.where = where;
    out.push_back(f);
    if (end == text.size()) break;
  }
  return out;
}

// glibc's default allocator hands every block above 128 KiB (and any free
// space above 128 KiB at the heap's top) back to the system, so an image
// decoded, thresholded and freed 28 times faults its pages in 28 times: on
// the 28-view 1920 x 1200 set a third of the detection's time was page
// faults. Blocks up to 32 MiB (larger than any image a run keeps) come from
// the heap, and up to 128 MiB of free heap is kept for the next image.
// Peak memory is unchanged (what is kept was in use a moment before).
//
// The heap's first kHugePageHeap bytes are then asked for transparent huge
// pages (MADV_HUGEPAGE; the kernel's default "madvise" mode gives them only
// where asked): every first touch of a 4 KiB page is a fault, a costly one
// in a virtual machine, and a 28-view, 408-corner calibration touched 3,700
// of them (its Jacobians, 5 MB each, and the dataset's tree), a tenth of
// its run. The same as glibc's own glibc.malloc.hugetlb=1 tunable, which
// only the environment can set. Resident memory is counted in 2 MiB pages
// there (the kernel's khugepaged may also fill partly used ones), so it can
// grow by up to the 64 MiB advised: measured, the 28-view board's peak fell
// from 37 to 34 MB (fewer page tables). Not under the sanitizers (their
// allocators are their own).
namespace {
constexpr size_t kHugePageHeap = size_t{64} << 20;
constexpr uintptr_t kHugePage = uintptr_t{2} << 20;

void TuneAllocator() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
  // Grow the heap once by kHugePageHeap (the top pad of the next growth),
  // keep it (free space below the trim threshold stays), and advise it.
  const uintptr_t before = reinterpret_cast<uintptr_t>(sbrk(0));
  mallopt(M_TOP_PAD, static_cast<int>(kHugePageHeap));
  void* volatile grow = malloc(size_t{1} << 20);  // volatile: not elided with its free
  free(grow);
  mallopt(M_TOP_PAD, 128 << 10);  // glibc's default
  const uintptr_t after = reinterpret_cast<uintptr_t>(sbrk(0));
  const uintptr_t begin = (before + kHugePage - 1) & ~(kHugePage - 1), end = after & ~(kHugePage - 1);
  // Advice only: where it is refused (no transparent huge pages), nothing
  // changes.
  if (before != static_cast<uintptr_t>(-1) && end > begin) {
    madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  }
#endif
#endif
}
}  // namespace

void Init(int* argc, char*** argv, const std::string& usage) { Init(argc, argv, Help{usage, {}, {}, {}}); }

void Init(int* argc, char*** argv, const Help& help) {
  const std::string& usage = help.usage;
  TuneAllocator();
  // First: the programs' own stderr (apps/common/user_stderr.h), then the
  // handler, so that from here on a signal ends the run with its one line.
  BindUserStderr();
  InstallInterruptHandler();
  const std::string path = (*argc > 0) ? (*argv)[0] : "activecal";
  g_program = path.substr(path.find_last_of('/') + 1);
  gflags::SetUsageMessage(usage);
  gflags::SetVersionString(GitRevision());
  std::vector<std::string> args((*argv) + std::min(*argc, 1), (*argv) + *argc);
  ArgumentParser parser;
  parser.Arguments(args);
  if (parser.help) {
    PrintHelp(help);
    std::exit(0);
  }
  if (parser.helpfull) {
    gflags::ShowUsageWithFlags(path.c_str());
    std::exit(0);
  }
  if (parser.version) {
    std::printf("%s %s (revision %s)\n", g_program.c_str(), ProjectVersion().c_str(), GitRevision().c_str());
    // Where the image codecs come from: an installed program finds them
    // from its own location (estimation/io/image_codec.h).
    const StatusOr<std::string> codecs = ImageCodecModulePath();
    std::printf("image codecs: %s\n", codecs.ok() ? codecs->c_str() : codecs.message().c_str());
    std::exit(0);
  }
  for (const FlagSetting& s : parser.settings) {
    gflags::CommandLineFlagInfo info;
    std::string name = s.name, value = s.value;
    if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info)) {  // --noname
      name = name.substr(2);
      gflags::GetCommandLineFlagInfo(name.c_str(), &info);
      value = "false";
    } else if (!s.has_value) {
      if (info.type != "bool") Exit("--" + name + ": missing value (in " + s.where + ")");
      value = "true";
    }
    if (const std::string bad = CheckValue(info, value); !bad.empty()) {
      Exit("--" + name + ": " + bad + " (in " + s.where + ")");
    }
    if (gflags::SetCommandLineOption(name.c_str(), value.c_str()).empty()) {
      Exit("--" + name + ": invalid value '" + PrintableValue(value) + "' for a flag of type " + info.type + " (in " +
           s.where + ")");
    }
  }
  // Nothing is left for the program: every argument was a flag.
  *argc = std::min(*argc, 1);
  FLAGS_logtostderr = true;
  // The programs speak through their own one-line messages; Ceres' internal
  // warnings (e.g. a Levenberg-Marquardt step it retries with more damping
  // while refining a poor seed) would only be noise on stderr. Errors and
  // CHECK failures still print; --minloglevel=0 shows everything.
  if (gflags::GetCommandLineFlagInfoOrDie("minloglevel").is_default) FLAGS_minloglevel = google::GLOG_ERROR;
  google::InitGoogleLogging(g_program.c_str());
}

const std::string& ProgramName() { return g_program; }

const std::vector<std::string>& FlagFiles() { return g_flag_files; }

int Fail(const std::string& message) {
  std::cerr << g_program << ": error: " << message << std::endl;
  return 1;
}

}  // namespace activecal::app
