// Hostile inputs against every program: the classes of an outside attack on
// the programs (FIFOs, devices, folders and sparse files where files belong,
// alias bombs, duplicate keys, octal and hex numbers, unknown flags inside
// flag files, stray arguments, unbounded counts, outputs onto inputs, full
// disks, number-like strings in JSON, a detection cache trusted over its
// dataset, ...), each as a case of this table. Every case runs the built
// program under a time limit (a hang is a failure, not a stuck suite) and
// checks what it must: a refusal is exit 1, not a signal, one stderr line
// "<program>: error: ..." naming the file or flag and the reason, within
// seconds, nothing in the output folder, no staging folder left behind and
// the inputs unchanged; an accepted hostile input ends in a complete result.
// Reliability.CasesPerProgram prints the count per program and the table of
// classes.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/io/yaml_reader.h"
#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

const std::string kScenarios = ACTIVECAL_SOURCE_DIR "/datasets/scenarios";
// A refusal comes at once; a run is killed (and fails) after kRunLimit.
constexpr double kMaxRefusalSeconds = 10.0;
constexpr int kRunLimitSeconds = 120;

// --- Fixtures made once for the suite, copied for every case -----------------

class Fixtures {
 public:
  static Fixtures& Get() {
    static Fixtures* f = new Fixtures();
    return *f;
  }
  bool ok() const { return ok_; }
  // A feature dataset with its ground truth (corridor, 6 stations x 2).
  const std::string& features() const { return features_; }
  // An image dataset (the corridor rendered, 6 stations x 2 postures).
  const std::string& images() const { return images_; }
  // ViSP-like import folders made here: a chessboard set (3 images) and an
  // eye-in-hand set (3 images, poses, camera file).
  const std::string& chessboard() const { return chessboard_; }
  const std::string& eye_in_hand() const { return eye_in_hand_; }

 private:
  Fixtures() : tmp_("activecal_reliability") {
    features_ = tmp_.Sub("features");
    images_ = tmp_.Sub("images");
    const Result a = RunProgram("activecal_simulate", "--scenario=" + Quote(kScenarios + "/corridor.yaml") +
                                                          " --postures=2 --seed=3 --out=" + Quote(features_));
    const Result b = RunProgram("activecal_simulate", "--scenario=" + Quote(kScenarios + "/corridor.yaml") +
                                                          " --postures=2 --seed=4 --render --out=" + Quote(images_));
    chessboard_ = tmp_.Sub("chessboard");
    eye_in_hand_ = tmp_.Sub("eye_in_hand");
    fs::create_directories(chessboard_);
    fs::create_directories(eye_in_hand_);
    for (int i = 1; i <= 3; ++i) {
      const cv::Mat board = Board(i);
      cv::imwrite(chessboard_ + "/chessboard-" + std::to_string(i) + ".jpg", board);
      cv::imwrite(eye_in_hand_ + "/franka_image-" + std::to_string(i) + ".png", board);
      WriteText(eye_in_hand_ + "/franka_pose_rPe_" + std::to_string(i) + ".yaml",
                "rows: 6\ncols: 1\ndata:\n  - [" + std::to_string(0.3 + 0.01 * i) +
                    "]\n  - [0.0]\n  - [0.3]\n  - [3.0]\n  - [0.0]\n  - [" + std::to_string(0.1 * i) + "]\n");
    }
    WriteText(eye_in_hand_ + "/franka_camera.xml", CameraXml("600"));
    ok_ = a.exit_code == 0 && b.exit_code == 0;
  }

  // A 9 x 6 inner-corner chessboard (10 x 7 squares of 40 px), turned a
  // little per view, on a 640 x 480 grey image.
  static cv::Mat Board(int view) {
    cv::Mat image(480, 640, CV_8UC1, cv::Scalar(200));
    const cv::Point2f centre(320, 240);
    const double angle = 0.05 * view;
    for (int r = 0; r < 7; ++r) {
      for (int c = 0; c < 10; ++c) {
        if ((r + c) % 2) continue;
        std::vector<cv::Point> quad;
        for (const auto& [dx, dy] : std::vector<std::pair<int, int>>{{0, 0}, {1, 0}, {1, 1}, {0, 1}}) {
          const double x = (c + dx - 5) * 40.0, y = (r + dy - 3.5) * 40.0;
          quad.emplace_back(static_cast<int>(centre.x + x * std::cos(angle) - y * std::sin(angle)),
                            static_cast<int>(centre.y + x * std::sin(angle) + y * std::cos(angle)));
        }
        cv::fillConvexPoly(image, quad, cv::Scalar(30), cv::LINE_AA);
      }
    }
    return image;
  }

 public:
  static std::string CameraXml(const std::string& px) {
    return "<?xml version=\"1.0\"?>\n<root>\n  <camera>\n    <model>\n      <px>" + px +
           "</px>\n      <py>600</py>\n      <u0>320</u0>\n      <v0>240</v0>\n      <kud>0</kud>\n    </model>\n"
           "  </camera>\n</root>\n";
  }

 private:
  TempDir tmp_;
  std::string features_, images_, chessboard_, eye_in_hand_;
  bool ok_ = false;
};

// --- A case ----------------------------------------------------------------------

// The case's own folder: a copy of the fixture it names, and an output folder.
struct CaseDir {
  explicit CaseDir(const std::string& copy_of) : tmp("activecal_rel_case") {
    input = tmp.Sub("input");
    out = tmp.Sub("out");
    fs::create_directories(out);
    if (!copy_of.empty()) fs::copy(copy_of, input, fs::copy_options::recursive);
  }
  TempDir tmp;
  std::string input, out;
  std::string Sub(const std::string& name) const { return tmp.Sub(name); }
};

enum class Expect {
  kRefused,           // exit 1, one error line (warnings before it allowed when `warnings`)
  kSucceeds,          // exit 0
  kHelp,              // exit 0, the program's own flags on stdout, not glog's
};

struct Case {
  std::string name;
  std::string klass;  // the class of hostile input it belongs to (the table)
  std::string program;
  std::string fixture;  // "", "features", "images", "chessboard", "eye_in_hand"
  // Spoils the copy and returns the arguments (paths already quoted).
  std::function<std::string(CaseDir&)> setup;
  Expect expect = Expect::kRefused;
  std::vector<std::string> expected;  // in the error line (kRefused) or stdout (kHelp)
  bool warnings = false;              // warning lines may precede the error
  // Extra checks after the run (the result's contents, files left).
  std::function<void(const CaseDir&, const Result&)> check;
  bool in_case_dir = false;  // run with the case folder as the working folder
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::string Fixture(const std::string& name) {
  const Fixtures& f = Fixtures::Get();
  if (name == "features") return f.features();
  if (name == "images") return f.images();
  if (name == "chessboard") return f.chessboard();
  if (name == "eye_in_hand") return f.eye_in_hand();
  return "";
}

// Names, sizes and bytes of the regular files under `dir` (FIFOs and devices
// by name only), to check that a run left its inputs as they were.
std::map<std::string, std::string> Fingerprint(const std::string& dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return out;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const std::string rel = fs::relative(it->path(), dir, ec).string();
    const fs::file_status st = it->symlink_status(ec);
    if (fs::is_regular_file(st)) {
      struct stat s;
      ::stat(it->path().c_str(), &s);
      out[rel] = s.st_size < (1 << 24) ? ReadAll(it->path().string()) : "size " + std::to_string(s.st_size);
    } else {
      out[rel] = "type " + std::to_string(static_cast<int>(st.type()));
    }
  }
  return out;
}

// Runs BinDir()/program under `timeout`, and the wall time it took.
Result RunTimed(const std::string& program, const std::string& args, double* seconds,
                const std::string& prefix = "") {
  TempDir tmp("activecal_rel_run");
  const std::string out = tmp.Sub("stdout"), err = tmp.Sub("stderr");
  const std::string command = prefix + "timeout -s KILL " + std::to_string(kRunLimitSeconds) + " " +
                              Quote(BinDir() + "/" + program) + " " + args + " >" + Quote(out) + " 2>" + Quote(err);
  const auto start = std::chrono::steady_clock::now();
  const int status = std::system(command.c_str());
  *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return FromWaitStatus(status, out, err);
}

// Hidden staging folders (apps/common/output_transaction.h) left anywhere
// under `dir`.
std::vector<std::string> StagingLeft(const std::string& dir) {
  std::vector<std::string> left;
  for (const std::string& p : ListTree(dir)) {
    if (p.find(".activecal-") != std::string::npos) left.push_back(p);
  }
  return left;
}

void ExpectRefusal(const Result& r, const Case& c) {
  EXPECT_FALSE(r.signaled) << "killed by signal " << r.signal << ": " << r.err;
  EXPECT_EQ(r.exit_code, 1) << r.err;
  ASSERT_FALSE(r.err.empty());
  std::string last = r.err;
  if (c.warnings) {
    last = r.err.substr(0, r.err.size() - 1);
    last = r.err.substr(last.find_last_of('\n') == std::string::npos ? 0 : last.find_last_of('\n') + 1);
  }
  EXPECT_EQ(last.find('\n'), last.size() - 1) << "expected one stderr line, got:\n" << r.err;
  EXPECT_EQ(last.rfind(c.program + ": error: ", 0), 0u) << r.err;
  for (const char* bad : {"Check failed", "terminate", "*** ", "Aborted", "core dumped", "ERROR: ", "Sanitizer"}) {
    EXPECT_EQ(r.err.find(bad), std::string::npos) << r.err;
  }
  for (const std::string& e : c.expected) EXPECT_NE(last.find(e), std::string::npos) << e << "\n" << r.err;
  for (char ch : last) EXPECT_TRUE(ch == '\n' || static_cast<unsigned char>(ch) >= 0x20) << r.err;
}

class Reliability : public ::testing::TestWithParam<Case> {};

TEST_P(Reliability, HostileInput) {
  ASSERT_TRUE(Fixtures::Get().ok());
  const Case& c = GetParam();
  CaseDir dir(Fixture(c.fixture));
  const std::string args = c.setup(dir);
  const auto before = Fingerprint(dir.input);
  double seconds = 0.0;
  const Result r = RunTimed(c.program, args, &seconds, c.in_case_dir ? "cd " + Quote(dir.tmp.path()) + " && " : "");
  if (std::getenv("ACTIVECAL_SHOW_ERRORS")) std::printf("%s (%.2f s): %s", c.name.c_str(), seconds, r.err.c_str());
  switch (c.expect) {
    case Expect::kRefused:
      ExpectRefusal(r, c);
      EXPECT_LT(seconds, kMaxRefusalSeconds) << c.name;
      EXPECT_TRUE(ListTree(dir.out).empty()) << "left in the output folder: " << ListTree(dir.out).front();
      break;
    case Expect::kSucceeds:
      EXPECT_FALSE(r.signaled) << r.err;
      EXPECT_EQ(r.exit_code, 0) << r.err;
      break;
    case Expect::kHelp:
      EXPECT_EQ(r.exit_code, 0) << r.err;
      for (const std::string& e : c.expected) EXPECT_NE(r.out.find(e), std::string::npos) << e << "\n" << r.out;
      // The program's flags, not glog's or gflags' internals.
      for (const char* internal : {"--logtostderr", "--minloglevel=", "--tab_completion", "--undefok"}) {
        EXPECT_EQ(r.out.find(internal), std::string::npos) << internal << "\n" << r.out;
      }
      break;
  }
  EXPECT_TRUE(StagingLeft(dir.tmp.path()).empty()) << StagingLeft(dir.tmp.path()).front();
  EXPECT_EQ(Fingerprint(dir.input), before) << "the run changed its input";
  if (c.check) c.check(dir, r);
}

// --- The cases ---------------------------------------------------------------------

// What each program needs to run, and one flag of each type it has.
struct Program {
  std::string name;
  std::string fixture;
  std::function<std::string(const CaseDir&)> base;  // the required flags
  std::string int_flag, double_flag, bool_flag, misspelt, meant;
};

std::vector<Program> Programs() {
  const std::string corridor = Quote(kScenarios + "/corridor.yaml");
  return {
      {"activecal_check", "features", [](const CaseDir& d) { return "--dataset=" + Quote(d.input); }, "v", "",
       "check_images", "datset", "dataset"},
      {"activecal_simulate", "",
       [corridor](const CaseDir& d) { return "--scenario=" + corridor + " --postures=1 --out=" + Quote(d.out + "/sim"); },
       "postures", "noise_px", "render", "senario", "scenario"},
      {"activecal_calibrate", "features",
       [](const CaseDir& d) { return "--dataset=" + Quote(d.input) + " --out=" + Quote(d.out + "/r.yaml"); },
       "threads", "sigma_px", "fix_unobservable", "sigma_pxx", "sigma_px"},
      {"activecal_plan", "features",
       [](const CaseDir& d) {
         return "--dataset=" + Quote(d.input) + " --station=0 --candidates=2 --out=" + Quote(d.out + "/p.yaml");
       },
       "candidates", "sigma_px", "", "candidate", "candidates"},
      {"activecal_experiment", "",
       [corridor](const CaseDir& d) {
         return "--scenario=" + corridor + " --trials=1 --postures=2 --methods=closed_form --crlb=false --quiet --out=" +
                Quote(d.out + "/exp");
       },
       "trials", "loss_scale_px", "quiet", "trails", "trials"},
      {"activecal_import", "chessboard",
       [](const CaseDir& d) {
         return "--source=visp_chessboard --input=" + Quote(d.input) + " --out=" + Quote(d.out + "/imp");
       },
       "v", "", "absolute_image_paths", "sorce", "source"},
  };
}

// A flag file written into the case folder; its quoted path.
std::string FlagFile(const CaseDir& d, const std::string& text, const std::string& name = "run.flags") {
  WriteText(d.Sub(name), text);
  return Quote(d.Sub(name));
}

void AddFlagCases(const Program& p, std::vector<Case>* cases) {
  const std::string short_name = p.name.substr(std::string("activecal_").size());
  const auto add = [&](const std::string& name, const std::string& klass,
                       std::function<std::string(CaseDir&)> extra, std::vector<std::string> expected,
                       Expect expect = Expect::kRefused) {
    const auto base = p.base;
    cases->push_back({short_name + "_" + name, klass, p.name, p.fixture,
                      [base, extra](CaseDir& d) { return base(d) + " " + extra(d); }, expect, expected, false, {}});
  };
  const std::string k_flags = "flags: unknown, stray or malformed";
  const std::string k_flagfile = "flag files: unknown flags, non-files, limits";
  const std::string k_numbers = "numbers: octal, hex, NaN, out of range";
  add("UnknownFlag", k_flags, [](CaseDir&) { return std::string("--no_such_flag=1"); }, {"unknown flag --no_such_flag"});
  add("MisspeltFlag", k_flags, [p](CaseDir&) { return "--" + p.misspelt + "=1"; },
      {"unknown flag --" + p.misspelt, "did you mean --" + p.meant + "?"});
  add("StrayArgument", k_flags, [](CaseDir&) { return std::string("extra"); }, {"unexpected argument 'extra'"});
  add("ArgumentAfterDashes", k_flags, [](CaseDir&) { return std::string("-- extra"); },
      {"unexpected argument 'extra'"});
  add("GflagsFromEnv", k_flags, [](CaseDir&) { return std::string("--fromenv=out"); }, {"--fromenv is not supported"});
  add("UnknownFlagInFlagFile", k_flagfile,
      [](CaseDir& d) { return "--flagfile=" + FlagFile(d, "# a comment\n--no_such_flag=1\n"); },
      {"unknown flag --no_such_flag", "run.flags, line 2"});
  add("MisspeltFlagInFlagFile", k_flagfile,
      [p](CaseDir& d) { return "--flagfile=" + FlagFile(d, "--" + p.misspelt + "=1\n"); },
      {"unknown flag --" + p.misspelt, "did you mean --" + p.meant});
  add("FlagFileNotAFlag", k_flagfile, [](CaseDir& d) { return "--flagfile=" + FlagFile(d, "trials=1\n"); },
      {"run.flags, line 1: expected --name=value"});
  add("FlagFileTwice", k_flagfile,
      [p](CaseDir& d) { return "--flagfile=" + FlagFile(d, "--" + p.meant + "=a\n--" + p.meant + "=b\n"); },
      {"--" + p.meant + " is given twice"});
  add("FlagFileIncludesItself", k_flagfile,
      [](CaseDir& d) { return "--flagfile=" + FlagFile(d, "--flagfile=" + d.Sub("run.flags") + "\n"); },
      {"nested more than 8 deep"});
  add("FlagFileBinary", k_flagfile,
      [](CaseDir& d) { return "--flagfile=" + FlagFile(d, std::string("--a\0b=1\n", 7)); }, {"NUL byte"});
  add("FlagFileDevZero", k_flagfile, [](CaseDir&) { return std::string("--flagfile=/dev/zero"); },
      {"--flagfile=/dev/zero", "character device"});
  add("FlagFileFifo", k_flagfile,
      [](CaseDir& d) {
        ::mkfifo(d.Sub("fifo.flags").c_str(), 0600);
        return "--flagfile=" + Quote(d.Sub("fifo.flags"));
      },
      {"fifo.flags", "FIFO"});
  add("FlagFileFolder", k_flagfile,
      [](CaseDir& d) {
        fs::create_directories(d.Sub("dir.flags"));
        return "--flagfile=" + Quote(d.Sub("dir.flags"));
      },
      {"dir.flags", "is a folder"});
  add("FlagFileMissing", k_flagfile, [](CaseDir& d) { return "--flagfile=" + Quote(d.Sub("none.flags")); },
      {"none.flags", "file not found"});
  add("FlagFileTooLarge", k_flagfile,
      [](CaseDir& d) { return "--flagfile=" + FlagFile(d, std::string((1 << 20) + 1, '#')); },
      {"above the 1 MiB limit for a flag file"});
  if (!p.int_flag.empty()) {
    add("IntegerHex", k_numbers, [p](CaseDir&) { return "--" + p.int_flag + "=0x10"; },
        {"--" + p.int_flag, "not a decimal integer: '0x10'"});
    add("IntegerOctal", k_numbers, [p](CaseDir&) { return "--" + p.int_flag + "=010"; },
        {"--" + p.int_flag, "leading zero"});
    add("IntegerOverflow", k_numbers, [p](CaseDir&) { return "--" + p.int_flag + "=99999999999"; },
        {"--" + p.int_flag, "out of range"});
    add("IntegerInFlagFileHex", k_numbers,
        [p](CaseDir& d) { return "--flagfile=" + FlagFile(d, "--" + p.int_flag + "=0x10\n"); },
        {"--" + p.int_flag, "not a decimal integer", "run.flags, line 1"});
    add("MissingValue", k_flags, [p](CaseDir&) { return "--" + p.int_flag; }, {"--" + p.int_flag, "missing value"});
  }
  if (!p.double_flag.empty()) {
    add("NumberNaN", k_numbers, [p](CaseDir&) { return "--" + p.double_flag + "=nan"; },
        {"--" + p.double_flag, "must be a finite number"});
    add("NumberHexFloat", k_numbers, [p](CaseDir&) { return "--" + p.double_flag + "=0x1p3"; },
        {"--" + p.double_flag, "not a decimal number"});
    add("NumberOverflow", k_numbers, [p](CaseDir&) { return "--" + p.double_flag + "=1e999"; },
        {"--" + p.double_flag, "out of range"});
  }
  if (!p.bool_flag.empty()) {
    add("BooleanJunk", k_flags, [p](CaseDir&) { return "--" + p.bool_flag + "=maybe"; },
        {"--" + p.bool_flag, "invalid value 'maybe'"});
  }
  const std::string k_help = "--help, -h, --version";
  const std::string own = "--" + p.meant + "=";
  cases->push_back({short_name + "_Help", k_help, p.name, "", [](CaseDir&) { return std::string("--help"); },
                    Expect::kHelp, {own, "--flagfile=FILE", "--version"}, false, {}});
  cases->push_back({short_name + "_DashH", k_help, p.name, "", [](CaseDir&) { return std::string("-h"); },
                    Expect::kHelp, {own}, false, {}});
  cases->push_back({short_name + "_Version", k_help, p.name, "", [](CaseDir&) { return std::string("--version"); },
                    Expect::kHelp, {p.name, "revision "}, false, {}});
}

// The dataset file of a copied dataset folder, as a node tree to edit.
YAML::Node LoadDataset(const CaseDir& d) { return YAML::LoadFile(d.input + "/dataset.yaml"); }
void SaveDataset(const CaseDir& d, const YAML::Node& root) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << root;
  WriteText(d.input + "/dataset.yaml", std::string(e.c_str()) + "\n");
}
// Text with its line breaks written as other tools write them.
std::string CrOnly(const std::string& t) {
  std::string out = t;
  for (char& c : out) c = c == '\n' ? '\r' : c;
  return out;
}
std::string CrLf(const std::string& t) {
  std::string out;
  for (char c : t) out += c == '\n' ? std::string("\r\n") : std::string(1, c);
  return out;
}

// A YAML tree as JSON text, as another tool would write it: numbers and
// true/false/null bare, every other scalar a quoted string (the fixture's
// strings need no escapes), one member a line.
std::string JsonText(const YAML::Node& n) {
  if (n.IsMap()) {
    std::string out = "{";
    bool first = true;
    for (const auto& kv : n) {
      out += std::string(first ? "\n" : ",\n") + "\"" + kv.first.Scalar() + "\": " + JsonText(kv.second);
      first = false;
    }
    return out + "\n}";
  }
  if (n.IsSequence()) {
    std::string out = "[";
    for (size_t i = 0; i < n.size(); ++i) out += (i ? ", " : "") + JsonText(n[i]);
    return out + "]";
  }
  if (n.IsNull()) return "null";
  const std::string v = n.Scalar();
  char* end = nullptr;
  std::strtod(v.c_str(), &end);
  const bool number = !v.empty() && end == v.c_str() + v.size() && v.find_first_of("xXnN") == std::string::npos;
  if (number || v == "true" || v == "false") return v;
  return "\"" + v + "\"";
}

// dataset.yaml with `from` replaced by `to` (the first occurrence).
void EditText(const std::string& file, const std::string& from, const std::string& to) {
  std::string text = ReadAll(file);
  const size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  WriteText(file, text);
}

// Nested aliases of ten each, padded with references to reach `bytes`.
std::string AliasBomb(size_t bytes) {
  std::string text = "format: activecal-dataset/1\nname: bomb\na0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int i = 1; i <= 9; ++i) {
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", *a" : "*a") + std::to_string(i - 1);
    text += "]\n";
  }
  for (int k = 0; text.size() < bytes; ++k) text += "b" + std::to_string(k) + ": [*a9, *a9, *a9, *a9]\n";
  return text;
}

void MakeSparse(const std::string& path, off_t size) {
  const int fd = ::open(path.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
  if (fd >= 0) {
    if (::ftruncate(fd, size) != 0) std::perror("ftruncate");
    ::close(fd);
  }
}

void AddDatasetCases(const Program& p, std::vector<Case>* cases) {
  const std::string short_name = p.name.substr(std::string("activecal_").size());
  const auto add = [&](const std::string& name, const std::string& klass, std::function<void(CaseDir&)> spoil,
                       std::vector<std::string> expected) {
    const auto base = p.base;
    cases->push_back({short_name + "_" + name, klass, p.name, p.fixture,
                      [base, spoil](CaseDir& d) {
                        spoil(d);
                        return base(d);
                      },
                      Expect::kRefused, expected, false, {}});
  };
  const std::string k_files = "inputs that are not regular files, or too large";
  const std::string k_yaml = "YAML: aliases, duplicate keys, documents, numbers";
  const std::string k_counts = "counts beyond their limits";
  const std::string ds = "dataset.yaml";
  add("DatasetIsDevZero", k_files,
      [ds](CaseDir& d) {
        fs::remove(d.input + "/" + ds);
        fs::create_symlink("/dev/zero", d.input + "/" + ds);
      },
      {ds, "character device"});
  add("DatasetIsFifo", k_files,
      [ds](CaseDir& d) {
        fs::remove(d.input + "/" + ds);
        ::mkfifo((d.input + "/" + ds).c_str(), 0600);
      },
      {ds, "FIFO"});
  add("DatasetIsFolder", k_files,
      [ds](CaseDir& d) {
        fs::remove(d.input + "/" + ds);
        fs::create_directories(d.input + "/" + ds);
      },
      {ds, "is a folder"});
  add("DatasetSparse100MB", k_files, [ds](CaseDir& d) { MakeSparse(d.input + "/" + ds, 100 << 20); },
      {ds, "above the 64 MiB limit for a dataset file"});
  add("DatasetAliasBomb", k_yaml, [ds](CaseDir& d) { WriteText(d.input + "/" + ds, AliasBomb(1 << 20)); },
      {ds, "aliases expand to more than 100000 nodes"});
  add("DatasetDuplicateKey", k_yaml,
      [](CaseDir& d) { EditText(d.input + "/dataset.yaml", "  scale_x:", "  focal_length: 1\n  scale_x:"); },
      {"camera.focal_length: duplicate key"});
  add("DatasetOctalImageSize", k_yaml,
      [](CaseDir& d) { EditText(d.input + "/dataset.yaml", "[640, 480]", "[0640, 0400]"); },
      {"camera.image_size[0]", "leading zero"});
  add("DatasetHexStation", k_yaml,
      [](CaseDir& d) { EditText(d.input + "/dataset.yaml", "station: 1", "station: 0x1"); },
      {"station", "not an integer: '0x1'"});
  add("DatasetTwoDocuments", k_yaml,
      [](CaseDir& d) { WriteText(d.input + "/dataset.yaml", ReadAll(d.input + "/dataset.yaml") + "---\nname: b\n"); },
      {"more than one YAML document"});
  add("DatasetRawBytes", k_yaml,
      [](CaseDir& d) { WriteText(d.input + "/dataset.yaml", std::string("format: [\x01\xfe\n\x1b[31m\n", 14)); },
      {"malformed YAML"});
  add("DatasetImageSizeHuge", k_counts,
      [](CaseDir& d) { EditText(d.input + "/dataset.yaml", "[640, 480]", "[2000000000, 1]"); },
      {"camera.image_size[0]", "above the limit"});
  add("DatasetTooManyStations", k_counts,
      [](CaseDir& d) {
        YAML::Node root = LoadDataset(d);
        YAML::Node stations(YAML::NodeType::Sequence);
        for (int i = 0; i < 10001; ++i) stations.push_back(YAML::Node(YAML::NodeType::Map));
        root["stations"] = stations;
        SaveDataset(d, root);
      },
      {"stations", "more than the limit of 10000"});
  add("ImageIsDevZero", k_files,
      [](CaseDir& d) {
        YAML::Node root = LoadDataset(d);
        root["observations"][0]["image"] = "zero.png";
        SaveDataset(d, root);
        fs::create_symlink("/dev/zero", d.input + "/zero.png");
      },
      {"observations[0].image", "character device"});
  add("ImageIsFifo", k_files,
      [](CaseDir& d) {
        YAML::Node root = LoadDataset(d);
        root["observations"][1]["image"] = "fifo.png";
        SaveDataset(d, root);
        ::mkfifo((d.input + "/fifo.png").c_str(), 0600);
      },
      {"observations[1].image", "FIFO"});
  add("ImageIsFolder", k_files,
      [](CaseDir& d) {
        YAML::Node root = LoadDataset(d);
        root["observations"][2]["image"] = "folder.png";
        SaveDataset(d, root);
        fs::create_directories(d.input + "/folder.png");
      },
      {"observations[2].image", "is a folder"});
  const std::string k_nested = "nesting that recursive parsers cannot survive";
  const std::string k_text = "text as other tools write it";
  add("DatasetNestedDeep", k_nested,
      [ds](CaseDir& d) { WriteText(d.input + "/" + ds, "format: activecal-dataset/1\nname: " + std::string(100000, '{') + "\n"); },
      {ds, "nested too deeply"});
  add("DatasetUnterminatedQuote", k_text,
      [](CaseDir& d) { EditText(d.input + "/dataset.yaml", "name: \"corridor\"", "name: \"corridor"); },
      {"dataset.yaml", "a quoted string is never closed"});
  add("DatasetTabIndentation", k_text,
      [](CaseDir& d) { EditText(d.input + "/dataset.yaml", "\n  image_size:", "\n\timage_size:"); },
      {"dataset.yaml", "malformed YAML"});
  add("DatasetEmpty", k_files, [ds](CaseDir& d) { WriteText(d.input + "/" + ds, ""); }, {ds, "empty"});
  add("DatasetInfiniteFocalLength", "numbers: octal, hex, NaN, out of range",
      [](CaseDir& d) { EditText(d.input + "/dataset.yaml", "  scale_x: 1\n", "  scale_x: .inf\n"); },
      {"camera.scale_x"});
  // Valid text as other tools write it: read as it means.
  const auto accepted = [&](const std::string& name, std::function<std::string(const std::string&)> rewrite) {
    const auto base = p.base;
    cases->push_back({short_name + "_" + name, k_text, p.name, p.fixture,
                      [base, rewrite](CaseDir& d) {
                        WriteText(d.input + "/dataset.yaml", rewrite(ReadAll(d.input + "/dataset.yaml")));
                        return base(d);
                      },
                      Expect::kSucceeds, {}, true, {}});
  };
  accepted("DatasetWithByteOrderMark", [](const std::string& t) { return "\xEF\xBB\xBF" + t; });
  accepted("DatasetWithCrOnlyLineBreaks", CrOnly);
  accepted("DatasetWithCrLfLineBreaks", CrLf);
  if (p.name != "activecal_plan") {  // the planner does not read the ground truth
    add("GroundTruthIsDevZero", k_files,
        [](CaseDir& d) {
          fs::remove(d.input + "/ground_truth.yaml");
          fs::create_symlink("/dev/zero", d.input + "/ground_truth.yaml");
        },
        {"ground_truth.yaml", "character device"});
    add("GroundTruthDuplicateKey", k_yaml,
        [](CaseDir& d) {
          EditText(d.input + "/ground_truth.yaml", "hand_from_camera:", "format: x\nhand_from_camera:");
        },
        {"ground_truth.yaml", "format: duplicate key"});
  }
}

// The outputs of calibrate and plan: never onto an input, never a folder,
// names within the limit; a full disk is an error and leaves nothing.
void AddOutputCases(const std::string& program, std::vector<Case>* cases) {
  const std::string short_name = program.substr(std::string("activecal_").size());
  const std::string extra = program == "activecal_plan" ? " --station=0 --candidates=2" : "";
  const auto add = [&](const std::string& name, std::function<std::string(CaseDir&)> out,
                       std::vector<std::string> expected) {
    cases->push_back({short_name + "_" + name, "outputs onto inputs, folders, long names", program, "features",
                      [extra, out](CaseDir& d) { return "--dataset=" + Quote(d.input) + extra + " --out=" + out(d); },
                      Expect::kRefused, expected, false, {}});
  };
  add("OutIsTheDataset", [](CaseDir& d) { return Quote(d.input + "/dataset.yaml"); },
      {"dataset.yaml", "refusing to write", "over an input of this run"});
  add("OutIsTheGroundTruth", [](CaseDir& d) { return Quote(d.input + "/ground_truth.yaml"); },
      {"ground_truth.yaml", "refusing to write"});
  add("OutBesideAJsonDataset",
      [](CaseDir& d) {
        // dataset.yaml would win over the dataset.json beside it.
        fs::rename(d.input + "/dataset.yaml", d.input + "/dataset.json");
        return Quote(d.input + "/dataset.yaml");
      },
      {"dataset.yaml", "refusing to write"});
  add("OutIsALinkToTheDataset",
      [](CaseDir& d) {
        fs::create_symlink(d.input + "/dataset.yaml", d.Sub("link.yaml"));
        return Quote(d.Sub("link.yaml"));
      },
      {"link.yaml", "refusing to write"});
  add("OutIsAFolder",
      [](CaseDir& d) {
        fs::create_directories(d.Sub("folder.yaml"));
        return Quote(d.Sub("folder.yaml"));
      },
      {"folder.yaml", "is a folder"});
  add("OutNameTooLong", [](CaseDir& d) { return Quote(d.out + "/" + std::string(251, 'n') + ".yaml"); },
      {"longer than 255 bytes"});
  // A legal name of 245 characters: the outputs' temporary names must not
  // push it over the file system's limit.
  cases->push_back({short_name + "_OutNameOf245Characters", "outputs onto inputs, folders, long names", program,
                    "features",
                    [extra](CaseDir& d) {
                      return "--dataset=" + Quote(d.input) + extra + " --out=" + Quote(d.out + "/" + std::string(240, 'n') + ".yaml");
                    },
                    Expect::kSucceeds, {}, false,
                    [](const CaseDir& d, const Result&) {
                      EXPECT_TRUE(fs::exists(d.out + "/" + std::string(240, 'n') + ".yaml"));
                    }});
}

// The scenario file of activecal_simulate and activecal_experiment, spoiled
// as the dataset file is (the same guard and reader, InputKind::kScenario).
void AddScenarioCases(const std::string& program, std::vector<Case>* cases) {
  const std::string short_name = program.substr(std::string("activecal_").size());
  const std::string k_files = "inputs that are not regular files, or too large";
  const std::string k_yaml = "YAML: aliases, duplicate keys, documents, numbers";
  const std::string k_numbers = "numbers: octal, hex, NaN, out of range";
  const std::string tail = program == "activecal_simulate"
                               ? std::string(" --postures=1")
                               : std::string(" --trials=1 --postures=2 --methods=closed_form --crlb=false --quiet");
  // `make` writes (or plants) d.Sub("s.yaml") from the corridor's text.
  const auto add = [&](const std::string& name, const std::string& klass,
                       std::function<void(const std::string& file)> make, std::vector<std::string> expected) {
    cases->push_back({short_name + "_Scenario" + name, klass, program, "",
                      [make, tail](CaseDir& d) {
                        make(d.Sub("s.yaml"));
                        return "--scenario=" + Quote(d.Sub("s.yaml")) + tail + " --out=" + Quote(d.out + "/o");
                      },
                      Expect::kRefused, expected, false, {}});
  };
  const auto edited = [](const std::string& from, const std::string& to) {
    return [from, to](const std::string& file) {
      WriteText(file, ReadAll(kScenarios + "/corridor.yaml"));
      EditText(file, from, to);
    };
  };
  add("IsFifo", k_files, [](const std::string& f) { ::mkfifo(f.c_str(), 0600); }, {"s.yaml", "FIFO"});
  add("IsFolder", k_files, [](const std::string& f) { fs::create_directories(f); }, {"s.yaml", "is a folder"});
  add("IsDevNull", k_files, [](const std::string& f) { fs::create_symlink("/dev/null", f); },
      {"s.yaml", "character device"});
  add("Sparse100MB", k_files, [](const std::string& f) { MakeSparse(f, 100 << 20); },
      {"s.yaml", "above the 16 MiB limit for a scenario file"});
  add("AliasBomb", k_yaml, [](const std::string& f) { WriteText(f, AliasBomb(1 << 20)); },
      {"s.yaml", "aliases expand to more than 100000 nodes"});
  add("DuplicateKey", k_yaml, edited("  scale_x:", "  focal_length: 1\n  scale_x:"),
      {"camera.focal_length: duplicate key"});
  add("TwoDocuments", k_yaml,
      [](const std::string& f) { WriteText(f, ReadAll(kScenarios + "/corridor.yaml") + "---\nname: b\n"); },
      {"more than one YAML document"});
  add("OctalImageSize", k_numbers, edited("[640, 480]", "[0640, 0400]"), {"camera.image_size[0]", "leading zero"});
  add("HexPostures", k_numbers, edited("postures_per_station: 6", "postures_per_station: 0x6"),
      {"postures_per_station", "0x6"});
  add("NaNFocalLength", k_numbers, edited("focal_length: 0.016", "focal_length: .nan"), {"focal_length"});
  add("InfinityNoise", k_numbers, edited("noise_px: 0.3", "noise_px: .inf"), {"noise_px"});
  add("NegativeNoise", k_numbers, edited("noise_px: 0.3", "noise_px: -0.3"), {"noise_px"});
  add("NoiseOutOfRange", k_numbers, edited("noise_px: 0.3", "noise_px: 1e999"), {"noise_px", "out of range"});
  const std::string k_counts = "counts beyond their limits";
  const std::string k_nested = "nesting that recursive parsers cannot survive";
  const std::string k_text = "text as other tools write it";
  add("TooManyStations", k_counts,
      [](const std::string& f) {
        std::string t = ReadAll(kScenarios + "/corridor.yaml");
        std::string many = "stations:\n";
        for (int i = 0; i < 10001; ++i) many += "  - [" + std::to_string(i % 7) + ", 6.0, -1.5]\n";
        const size_t a = t.find("stations:"), b = t.find("postures_per_station:");
        WriteText(f, t.substr(0, a) + many + t.substr(b));
      },
      {"stations", "more than the limit of 10000"});
  add("ConicEdgePointsHuge", k_counts, edited("  outlier_rate: 0.0", "  outlier_rate: 0.0\n  conic_edge_points: 100000000"),
      {"conic_edge_points", "must be at most 10000"});
  add("PosturesHuge", k_counts, edited("postures_per_station: 6", "postures_per_station: 2000000000"),
      {"postures_per_station"});
  add("NestedDeep", k_nested,
      [](const std::string& f) { WriteText(f, "format: activecal-scenario/1\nname: " + std::string(100000, '[') + "\n"); },
      {"s.yaml", "nested too deeply"});
  add("UnterminatedQuote", k_text, edited("name: corridor", "name: \"corridor"), {"s.yaml", "malformed YAML"});
  add("Empty", k_files, [](const std::string& f) { WriteText(f, ""); }, {"s.yaml", "empty"});
  add("StationsNotAList", k_yaml,
      [](const std::string& f) {
        std::string t = ReadAll(kScenarios + "/corridor.yaml");
        const size_t a = t.find("stations:"), b = t.find("postures_per_station:");
        WriteText(f, t.substr(0, a) + "stations: 5\n" + t.substr(b));
      },
      {"stations"});
  add("UnknownFeature", k_yaml, edited("features: [points, segments]", "features: [points, bananas]"),
      {"features", "bananas"});
  add("HexNoise", k_numbers, edited("noise_px: 0.3", "noise_px: 0x1"), {"noise_px", "0x1"});
  add("RawControlBytesInAKey", k_text,
      [](const std::string& f) {
        WriteText(f, ReadAll(kScenarios + "/corridor.yaml") + std::string("\x1b[31mred\x07: 1\n"));
      },
      {"s.yaml", "unknown key", "?[31mred?"});
  add("MisspeltSection", k_yaml, edited("simulation:", "simulaton:"), {"s.yaml", "simulaton: unknown key"});
  // Valid text as other tools write it: a byte-order mark, CR-only line breaks.
  const auto accepted = [&](const std::string& name, std::function<std::string(const std::string&)> rewrite) {
    cases->push_back({short_name + "_Scenario" + name, k_text, program, "",
                      [rewrite, tail](CaseDir& d) {
                        WriteText(d.Sub("s.yaml"), rewrite(ReadAll(kScenarios + "/corridor.yaml")));
                        return "--scenario=" + Quote(d.Sub("s.yaml")) + tail + " --out=" + Quote(d.out + "/o");
                      },
                      Expect::kSucceeds, {}, false, {}});
  };
  accepted("WithByteOrderMark", [](const std::string& t) { return "\xEF\xBB\xBF" + t; });
  accepted("WithCrOnlyLineBreaks", CrOnly);
  accepted("WithCrLfLineBreaks", CrLf);
}

// A PNG whole on disk: it ends with its IEND chunk.
bool PngComplete(const std::string& path) {
  const std::string bytes = ReadAll(path);
  return bytes.size() > 20 && bytes.compare(0, 4, "\x89PNG") == 0 &&
         bytes.compare(bytes.size() - 8, 8, std::string("IEND\xae\x42\x60\x82", 8)) == 0;
}

void AddProgramCases(std::vector<Case>* cases) {
  const std::string corridor = Quote(kScenarios + "/corridor.yaml");
  const std::string k_counts = "counts beyond their limits";
  const std::string k_lost = "lost or mixed data";
  const std::string k_silent = "silently wrong results";
  const std::string k_messages = "unclear messages";
  // The report on images too small for the overlay's inset (under about
  // 48 px high): 46 px high images, every v (and the principal point) shifted
  // by one constant (the same camera, cropped) so that the first view's
  // features end 2 px below the image's top edge: its clipped feature box is
  // then small enough to be magnified, and the inset does not fit above the
  // caption. The report is written whole, every PNG complete.
  cases->push_back({"calibrate_ReportOnImages46PxHigh", "crashes on small images", "activecal_calibrate", "features",
                    [](CaseDir& d) {
                      YAML::Node root = LoadDataset(d);
                      YAML::Node obs = root["observations"];
                      double top = -1e300;
                      for (const auto& p : obs[0]["points"]) top = std::max(top, p["uv"][1].as<double>());
                      for (const auto& g : obs[0]["segments"]) {
                        for (int k = 0; k < 2; ++k) top = std::max(top, g["uv"][k][1].as<double>());
                      }
                      const double shift = top - 2.0;
                      const auto shifted = [shift](YAML::Node uv) { uv[1] = uv[1].as<double>() - shift; };
                      shifted(root["camera"]["principal_point"]);
                      root["camera"]["image_size"] = YAML::Load("[640, 46]");
                      fs::create_directories(d.input + "/img");
                      for (size_t i = 0; i < obs.size(); ++i) {
                        for (auto p : obs[i]["points"]) shifted(p["uv"]);
                        for (auto g : obs[i]["segments"]) {
                          shifted(g["uv"][0]);
                          shifted(g["uv"][1]);
                        }
                        const std::string name = "img/obs_" + std::to_string(i) + ".png";
                        cv::imwrite(d.input + "/" + name, cv::Mat(46, 640, CV_8UC1, cv::Scalar(120)));
                        obs[i]["image"] = name;
                      }
                      SaveDataset(d, root);
                      return "--dataset=" + Quote(d.input) + " --out=" + Quote(d.out + "/r.yaml") +
                             " --report=" + Quote(d.out + "/report");
                    },
                    Expect::kSucceeds, {}, false,
                    [](const CaseDir& d, const Result& r) {
                      EXPECT_TRUE(fs::exists(d.out + "/report/report.md")) << r.err;
                      int pngs = 0;
                      for (const std::string& f : ListTree(d.out + "/report")) {
                        if (fs::path(f).extension() != ".png") continue;
                        ++pngs;
                        EXPECT_TRUE(PngComplete(d.out + "/report/" + f)) << f;
                      }
                      EXPECT_GT(pngs, 0);
                      EXPECT_TRUE(fs::exists(d.out + "/report/overlays/obs_000.png")) << r.err;
                    }});
  // calibrate
  cases->push_back({"calibrate_FreeAndFixTheSame", k_silent, "activecal_calibrate", "features",
                    [](CaseDir& d) {
                      return "--dataset=" + Quote(d.input) + " --out=" + Quote(d.out + "/r.yaml") +
                             " --free=stations,focal_length --fix=focal_length";
                    },
                    Expect::kRefused, {"--free and --fix both name focal_length"}, false, {}});
  cases->push_back({"calibrate_SigmaTiny", k_messages, "activecal_calibrate", "features",
                    [](CaseDir& d) {
                      return "--dataset=" + Quote(d.input) + " --out=" + Quote(d.out + "/r.yaml") + " --sigma_px=1e-300";
                    },
                    Expect::kRefused, {"sigma_px must be in [1e-6, 1e6] px"}, false, {}});
  cases->push_back({"calibrate_EveryImageFails", k_lost, "activecal_calibrate", "images",
                    [](CaseDir& d) {
                      for (const std::string& f : ListTree(d.input + "/images")) {
                        cv::imwrite(d.input + "/images/" + f, cv::Mat(480, 640, CV_8UC1, cv::Scalar(110)));
                      }
                      return "--dataset=" + Quote(d.input) + " --out=" + Quote(d.out + "/r.yaml");
                    },
                    Expect::kRefused, {"no usable image"}, true, {}});
  cases->push_back({"calibrate_ImageHeader30000", k_counts, "activecal_calibrate", "images",
                    [](CaseDir& d) {
                      // A header that declares 30000 x 30000: refused from the
                      // header, the others calibrate.
                      std::string png = ReadAll(d.input + "/images/000.png");
                      const char size[8] = {0, 0, 0x75, 0x30, 0, 0, 0x75, 0x30};
                      png.replace(16, 8, size, 8);
                      WriteText(d.input + "/images/000.png", png);
                      return "--dataset=" + Quote(d.input) + " --out=" + Quote(d.out + "/r.yaml");
                    },
                    Expect::kSucceeds, {}, false,
                    [](const CaseDir&, const Result& r) {
                      EXPECT_NE(r.err.find("is 30000x30000 by its PNG header, above the limit"), std::string::npos)
                          << r.err;
                    }});
  cases->push_back({"calibrate_ImageSparse10GB", k_counts, "activecal_calibrate", "images",
                    [](CaseDir& d) {
                      MakeSparse(d.input + "/images/001.png", 10LL << 30);
                      return "--dataset=" + Quote(d.input) + " --out=" + Quote(d.out + "/r.yaml");
                    },
                    Expect::kSucceeds, {}, false,
                    [](const CaseDir&, const Result& r) {
                      EXPECT_NE(r.err.find("10.0 GiB, above the 512 MiB limit for an image"), std::string::npos) << r.err;
                    }});
  // The detection cache is trusted no more than the dataset: with the image
  // size changed, a cached run refuses as a fresh one.
  cases->push_back({"calibrate_CacheNotTrustedOverTheDataset", k_silent, "activecal_calibrate", "images",
                    [](CaseDir& d) {
                      const Result first = RunProgram("activecal_calibrate", "--dataset=" + Quote(d.input) + " --out=" +
                                                                                 Quote(d.Sub("first/r.yaml")));
                      EXPECT_EQ(first.exit_code, 0) << first.err;
                      EditText(d.input + "/dataset.yaml", "[640, 480]", "[320, 480]");
                      return "--dataset=" + Quote(d.input) + " --out=" + Quote(d.Sub("first/r.yaml"));
                    },
                    Expect::kRefused, {"no usable image", "camera.image_size says 320x480"}, true, {}});
  // Number-like strings in JSON: a dataset folder named 1e5 and 0x1A.
  for (const std::string folder : {"1e5", "0x1A"}) {
    cases->push_back({"calibrate_JsonDatasetNamed" + std::string(folder == "1e5" ? "1e5" : "0x1A"), k_silent,
                      "activecal_calibrate", "features",
                      [folder](CaseDir& d) {
                        fs::rename(d.input, d.Sub(folder));
                        fs::create_directories(d.input);  // the copy's inputs moved
                        return "--dataset=" + Quote(folder) + " --out=" + Quote(d.out + "/r.json");
                      },
                      Expect::kSucceeds, {}, false,
                      [folder](const CaseDir& d, const Result& r) {
                        const std::string json = ReadAll(d.out + "/r.json");
                        EXPECT_NE(json.find("\"dataset\": \"" + folder + "\""), std::string::npos) << json.substr(0, 200);
                        const StatusOr<bool> strict = yaml::Guarded<bool>("r.json", [&]() {
                          const yaml::Node root(yaml::ParseText(json, "r.json"), "");
                          EXPECT_EQ(root.Required("dataset").String(), folder);
                          EXPECT_EQ(root.Required("dataset").yaml().Tag(), "!");
                          return true;
                        });
                        EXPECT_TRUE(strict.ok()) << strict.message() << r.err;
                      },
                      /*in_case_dir=*/true});
  }
  // plan
  const auto plan = [](const std::string& flags) {
    return [flags](CaseDir& d) {
      return "--dataset=" + Quote(d.input) + " --station=0 --out=" + Quote(d.out + "/p.yaml") + " " + flags;
    };
  };
  cases->push_back({"plan_CandidatesHuge", k_counts, "activecal_plan", "features", plan("--candidates=1000000000"),
                    Expect::kRefused, {"--candidates: must be at most 100000"}, false, {}});
  cases->push_back({"plan_SearchRoundsHuge", k_counts, "activecal_plan", "features", plan("--search_rounds=1000000000"),
                    Expect::kRefused, {"--search_rounds: must be at most 1000"}, false, {}});
  cases->push_back({"plan_CandidatesTimesRounds", k_counts, "activecal_plan", "features",
                    plan("--candidates=100000 --search_rounds=1000"), Expect::kRefused,
                    {"at most 200000 candidates in all"}, false, {}});
  // experiment
  const auto exp = [corridor](const std::string& flags, const std::string& scenario = "") {
    return [flags, scenario, corridor](CaseDir& d) {
      return "--scenario=" + (scenario.empty() ? corridor : Quote(d.Sub(scenario))) + " --quiet --out=" +
             Quote(d.out + "/exp") + " " + flags;
    };
  };
  cases->push_back({"experiment_TrialsHuge", k_counts, "activecal_experiment", "", exp("--trials=1000000000"),
                    Expect::kRefused, {"--trials: must be at most 1000000"}, false, {}});
  cases->push_back({"experiment_TrialsTimesSweep", k_counts, "activecal_experiment", "",
                    exp("--trials=1000000 --noise_px=0.1,0.2"), Expect::kRefused, {"more than the limit of 1000000"},
                    false, {}});
  cases->push_back({"experiment_ThreadsHuge", k_counts, "activecal_experiment", "", exp("--threads=100000"),
                    Expect::kRefused, {"--threads: must be at most 256"}, false, {}});
  cases->push_back({"experiment_SweepHexValue", k_silent, "activecal_experiment", "", exp("--noise_px=0.1,0x1"),
                    Expect::kRefused, {"--noise_px: '0x1' is not a number"}, false, {}});
  cases->push_back({"experiment_PolicyStationOutOfRange", k_silent, "activecal_experiment", "",
                    exp("--trials=1 --postures_policy=planned --policy_station=99"), Expect::kRefused,
                    {"--policy_station: 99 is out of range", "has 6 stations"}, false, {}});
  cases->push_back({"experiment_PolicyCandidatesHuge", k_counts, "activecal_experiment", "",
                    exp("--trials=1 --postures_policy=planned --policy_candidates=1000000000"), Expect::kRefused,
                    {"--policy_candidates: must be at most 100000"}, false, {}});
  cases->push_back({"experiment_EveryTrialFails", k_silent, "activecal_experiment", "",
                    [corridor](CaseDir& d) {
                      // No posture keeps the landmark 10000 px inside the image.
                      WriteText(d.Sub("s.yaml"), ReadAll(kScenarios + "/corridor.yaml") + "");
                      EditText(d.Sub("s.yaml"), "border_px: 10", "border_px: 10000");
                      return "--scenario=" + Quote(d.Sub("s.yaml")) +
                             " --trials=2 --postures=2 --methods=closed_form --crlb=false --quiet --out=" +
                             Quote(d.out + "/exp");
                    },
                    Expect::kRefused, {"every trial failed (2 of 2", "nothing written"}, false, {}});
  cases->push_back({"experiment_OutputOntoTheScenario", k_lost, "activecal_experiment", "",
                    [](CaseDir& d) {
                      fs::create_directories(d.Sub("o"));
                      WriteText(d.Sub("o/run.yaml"), ReadAll(kScenarios + "/corridor.yaml"));
                      return "--scenario=" + Quote(d.Sub("o/run.yaml")) +
                             " --trials=1 --postures=2 --methods=closed_form --crlb=false --quiet --out=" +
                             Quote(d.Sub("o"));
                    },
                    Expect::kRefused, {"run.yaml", "refusing to write"}, false,
                    [](const CaseDir& d, const Result&) {
                      EXPECT_EQ(ReadAll(d.Sub("o/run.yaml")), ReadAll(kScenarios + "/corridor.yaml"));
                      EXPECT_EQ(ListTree(d.Sub("o")), std::vector<std::string>{"run.yaml"});
                    }});
  // simulate
  const auto sim_scenario = [](const std::string& from, const std::string& to) {
    return [from, to](CaseDir& d) {
      WriteText(d.Sub("s.yaml"), ReadAll(kScenarios + "/corridor.yaml"));
      EditText(d.Sub("s.yaml"), from, to);
      return "--scenario=" + Quote(d.Sub("s.yaml")) + " --render --out=" + Quote(d.out + "/sim");
    };
  };
  cases->push_back({"simulate_ImageSize2e9", k_counts, "activecal_simulate", "",
                    sim_scenario("[640, 480]", "[2000000000, 2000000000]"), Expect::kRefused,
                    {"camera.image_size[0]", "above the limit"}, false, {}});
  cases->push_back({"simulate_ImagePixelsAboveLimit", k_counts, "activecal_simulate", "",
                    sim_scenario("[640, 480]", "[20000, 20000]"), Expect::kRefused,
                    {"camera.image_size", "above the limit of 100000000 pixels"}, false, {}});
  cases->push_back({"simulate_PosturesHuge", k_counts, "activecal_simulate", "",
                    sim_scenario("postures_per_station: 6", "postures_per_station: 1000000000"), Expect::kRefused,
                    {"postures_per_station", "more than the limit of 100000 observations"}, false, {}});
  cases->push_back({"simulate_PosturesFlagHuge", k_counts, "activecal_simulate", "",
                    [corridor](CaseDir& d) { return "--scenario=" + corridor + " --postures=1000000000 --out=" + Quote(d.out + "/sim"); },
                    Expect::kRefused, {"--postures: must be at most 100000"}, false, {}});
  cases->push_back({"simulate_ScenarioIsDevZero", "inputs that are not regular files, or too large",
                    "activecal_simulate", "",
                    [](CaseDir& d) { return "--scenario=/dev/zero --out=" + Quote(d.out + "/sim"); }, Expect::kRefused,
                    {"/dev/zero", "character device"}, false, {}});
  cases->push_back({"simulate_OutputOntoTheScenario", k_lost, "activecal_simulate", "",
                    [](CaseDir& d) {
                      fs::create_directories(d.Sub("o"));
                      WriteText(d.Sub("o/dataset.yaml"), ReadAll(kScenarios + "/corridor.yaml"));
                      return "--scenario=" + Quote(d.Sub("o/dataset.yaml")) + " --postures=1 --out=" + Quote(d.Sub("o"));
                    },
                    Expect::kRefused, {"dataset.yaml", "refusing to write"}, false,
                    [](const CaseDir& d, const Result&) {
                      EXPECT_EQ(ReadAll(d.Sub("o/dataset.yaml")), ReadAll(kScenarios + "/corridor.yaml"));
                      EXPECT_EQ(ListTree(d.Sub("o")), std::vector<std::string>{"dataset.yaml"});
                    }});
  // import
  const auto visp = [](const std::string& source) {
    return [source](CaseDir& d) {
      return "--source=" + source + " --input=" + Quote(d.input) + " --out=" + Quote(d.out + "/imp");
    };
  };
  const auto spoil_then = [](std::function<void(CaseDir&)> spoil, std::function<std::string(CaseDir&)> args) {
    return [spoil, args](CaseDir& d) {
      spoil(d);
      return args(d);
    };
  };
  cases->push_back({"import_FileNumberOverflow", k_messages, "activecal_import", "chessboard",
                    spoil_then([](CaseDir& d) { fs::copy_file(d.input + "/chessboard-1.jpg", d.input + "/chessboard-99999999999.jpg"); },
                               visp("visp_chessboard")),
                    Expect::kSucceeds, {}, false,
                    [](const CaseDir& d, const Result& r) {
                      EXPECT_NE(r.err.find("chessboard-99999999999.jpg: its number is out of range, left out"),
                                std::string::npos) << r.err;
                      EXPECT_TRUE(fs::exists(d.out + "/imp/dataset.yaml"));
                    }});
  for (const auto& [name, px, reason] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"CameraXmlLetter", "e", "not a decimal number: 'e'"},
           {"CameraXmlOverflow", "1e999", "out of range"},
           {"CameraXmlNaN", "nan", "NaN is not allowed"},
           {"CameraXmlHex", "0x258", "not a decimal number"},
           {"CameraXmlNegative", "-600", "must be positive"}}) {
    const std::string value = px;
    cases->push_back({"import_" + name, "the importers' files", "activecal_import", "eye_in_hand",
                      spoil_then([value](CaseDir& d) { WriteText(d.input + "/franka_camera.xml", Fixtures::CameraXml(value)); },
                                 visp("visp_eye_in_hand")),
                      Expect::kRefused, {"franka_camera.xml", reason}, false, {}});
  }
  const auto pose = [](std::function<void(const std::string&)> spoil) {
    return [spoil](CaseDir& d) {
      const std::string file = d.input + "/franka_pose_rPe_2.yaml";
      fs::remove(file);
      spoil(file);
      return "--source=visp_eye_in_hand --input=" + Quote(d.input) + " --out=" + Quote(d.out + "/imp");
    };
  };
  cases->push_back({"import_PoseFileIsFolder", "the importers' files", "activecal_import", "eye_in_hand",
                    pose([](const std::string& f) { fs::create_directories(f); }), Expect::kRefused,
                    {"franka_pose_rPe_2.yaml", "is a folder"}, false, {}});
  cases->push_back({"import_PoseFileIsFifo", "the importers' files", "activecal_import", "eye_in_hand",
                    pose([](const std::string& f) { ::mkfifo(f.c_str(), 0600); }), Expect::kRefused,
                    {"franka_pose_rPe_2.yaml", "FIFO"}, false, {}});
  cases->push_back({"import_PoseFileIsDevZero", "the importers' files", "activecal_import", "eye_in_hand",
                    pose([](const std::string& f) { fs::create_symlink("/dev/zero", f); }), Expect::kRefused,
                    {"franka_pose_rPe_2.yaml", "character device"}, false, {}});
  cases->push_back({"import_PoseFileDuplicateKey", "the importers' files", "activecal_import", "eye_in_hand",
                    pose([](const std::string& f) { WriteText(f, "data: [1, 2, 3, 4, 5, 6]\ndata: [1, 2, 3, 4, 5, 6]\n"); }),
                    Expect::kRefused, {"franka_pose_rPe_2.yaml", "data: duplicate key"}, false, {}});
  cases->push_back({"import_PoseFileHexNumber", "the importers' files", "activecal_import", "eye_in_hand",
                    pose([](const std::string& f) { WriteText(f, "data: [0x1, 2, 3, 4, 5, 6]\n"); }), Expect::kRefused,
                    {"franka_pose_rPe_2.yaml", "data[0]: not a number"}, false, {}});
  cases->push_back({"import_TabbCountHuge", k_counts, "activecal_import", "chessboard",
                    spoil_then([](CaseDir& d) { WriteText(d.input + "/robot_cali.txt", "1000000000\n1 0 0 0\n"); },
                               visp("tabb")),
                    Expect::kRefused, {"robot_cali.txt", "more than the limit of 100000"}, false, {}});
  cases->push_back({"import_TabbPosesAreDevZero", "the importers' files", "activecal_import", "chessboard",
                    spoil_then([](CaseDir& d) { fs::create_symlink("/dev/zero", d.input + "/robot_cali.txt"); },
                               visp("tabb")),
                    Expect::kRefused, {"robot_cali.txt", "character device"}, false, {}});
  cases->push_back({"import_ImagesThatAreNotImages", "inputs that are not regular files, or too large",
                    "activecal_import", "chessboard",
                    spoil_then(
                        [](CaseDir& d) {
                          fs::remove(d.input + "/chessboard-1.jpg");
                          ::mkfifo((d.input + "/chessboard-1.jpg").c_str(), 0600);
                          MakeSparse(d.input + "/chessboard-2.jpg", 10LL << 30);
                        },
                        visp("visp_chessboard")),
                    Expect::kSucceeds, {}, false,
                    [](const CaseDir&, const Result& r) {
                      EXPECT_NE(r.err.find("chessboard-1.jpg: is a FIFO"), std::string::npos) << r.err;
                      EXPECT_NE(r.err.find("chessboard-2.jpg: is 10.0 GiB"), std::string::npos) << r.err;
                    }});
  // A large image without the board: the chessboard fallback rejects it in
  // milliseconds (CALIB_CB_FAST_CHECK) instead of minutes.
  cases->push_back({"import_ImageWithoutTheBoard", "hangs and unbounded work", "activecal_import", "chessboard",
                    spoil_then(
                        [](CaseDir& d) {
                          cv::Mat noise(480, 640, CV_8UC1);
                          cv::randu(noise, 0, 255);
                          cv::imwrite(d.input + "/chessboard-4.jpg", noise);
                        },
                        visp("visp_chessboard")),
                    Expect::kSucceeds, {}, false,
                    [](const CaseDir&, const Result& r) {
                      EXPECT_NE(r.err.find("chessboard-4.jpg: chessboard not found"), std::string::npos) << r.err;
                    }});
  cases->push_back({"import_InputIsAFile", "inputs that are not regular files, or too large", "activecal_import", "",
                    [](CaseDir& d) {
                      WriteText(d.Sub("file"), "x");
                      return "--source=tabb --input=" + Quote(d.Sub("file")) + " --out=" + Quote(d.out + "/imp");
                    },
                    Expect::kRefused, {"not a folder"}, false, {}});
  cases->push_back({"import_OutUnderAFile", "outputs onto inputs, folders, long names", "activecal_import",
                    "chessboard",
                    [](CaseDir& d) {
                      WriteText(d.Sub("file"), "x");
                      return "--source=visp_chessboard --input=" + Quote(d.input) + " --out=" + Quote(d.Sub("file/imp"));
                    },
                    Expect::kRefused, {"is a file, not a folder"}, false, {}});
  // --source=folder: the user's pose file and camera file, each spoiled as
  // the outside attack did (FileStorage nested deep, non-files, sizes,
  // aliases, duplicate keys, numbers); the same command on valid files
  // imports (import_FolderValidFiles), so each refusal is the spoil's.
  const auto poses_yml = [](int views) {
    std::string t = "%YAML:1.0\nposes:\n";
    for (int i = 0; i < views; ++i) {
      t += "  - !!opencv-matrix\n    rows: 4\n    cols: 4\n    dt: d\n    data: [1., 0., 0., " +
           std::to_string(0.3 + 0.01 * i) + ", 0., 1., 0., 0., 0., 0., 1., " + std::to_string(0.5 + 0.02 * i) +
           ", 0., 0., 0., 1.]\n";
    }
    return t;
  };
  const std::string camera_yml =
      "%YAML:1.0\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n"
      "  dt: d\n  data: [600., 0., 320., 0., 600., 240., 0., 0., 1.]\ndistortion_coefficients: !!opencv-matrix\n"
      "  rows: 1\n  cols: 5\n  dt: d\n  data: [0., 0., 0., 0., 0.]\n";
  const auto folder = [poses_yml, camera_yml](std::function<void(const std::string& poses, const std::string& camera)> spoil) {
    return [poses_yml, camera_yml, spoil](CaseDir& d) {
      const std::string poses = d.Sub("poses.yml"), camera = d.Sub("camera.yml");
      WriteText(poses, poses_yml(3));
      WriteText(camera, camera_yml);
      spoil(poses, camera);
      return "--source=folder --images=" + Quote(d.input) + " --poses=" + Quote(poses) + " --intrinsics=" +
             Quote(camera) + " --target=chessboard --target_rows=6 --target_cols=9 --target_square_m=0.04" +
             " --setup=eye_in_hand --out=" + Quote(d.out + "/imp");
    };
  };
  const auto deep = [](bool xml) {
    std::string t = xml ? "<?xml version=\"1.0\"?>\n<opencv_storage>\n<poses>" : "%YAML:1.0\nposes: ";
    for (int i = 0; i < 100000; ++i) t += xml ? "<_>" : "[";
    return t + "\n";
  };
  const std::string k_files = "inputs that are not regular files, or too large";
  const std::string k_yaml = "YAML: aliases, duplicate keys, documents, numbers";
  const std::string k_nested = "nesting that recursive parsers cannot survive";
  cases->push_back({"import_FolderValidFiles", "the importers' files", "activecal_import", "chessboard",
                    folder([](const std::string&, const std::string&) {}), Expect::kSucceeds, {}, true,
                    [](const CaseDir& d, const Result& r) { EXPECT_TRUE(fs::exists(d.out + "/imp/dataset.yaml")) << r.err; }});
  // A chessboard of 2 rows of inner corners (it passed validation and
  // aborted on an uncaught cv::Exception), and a 1 x 1 image sorting first
  // (its size was taken as the set's: every other image left out, the
  // failure blamed on --target_rows; now it alone is left out, by name).
  cases->push_back({"import_FolderChessboardTwoRows", "crashes on small images", "activecal_import", "chessboard",
                    [folder](CaseDir& d) {
                      std::string args = folder([](const std::string&, const std::string&) {})(d);
                      const size_t at = args.find("--target_rows=6");
                      args.replace(at, 15, "--target_rows=2");
                      return args;
                    },
                    Expect::kRefused, {"rows and cols must be at least 3 for a chessboard"}, true, {}});
  cases->push_back({"import_FolderOnePixelImageFirst", "unclear messages", "activecal_import", "chessboard",
                    [folder, poses_yml](CaseDir& d) {
                      cv::imwrite(d.input + "/chessboard-0.jpg", cv::Mat(1, 1, CV_8UC1, cv::Scalar(128)));
                      return folder([poses_yml](const std::string& p, const std::string&) { WriteText(p, poses_yml(4)); })(d);
                    },
                    Expect::kSucceeds, {}, true, [](const CaseDir& d, const Result& r) {
                      EXPECT_NE(r.err.find("chessboard-0.jpg: size 1x1 differs from the set's 640x480"), std::string::npos)
                          << r.err;
                      EXPECT_TRUE(fs::exists(d.out + "/imp/dataset.yaml")) << r.err;
                    }});
  struct FolderCase {
    std::string name, klass;
    std::function<void(const std::string&, const std::string&)> spoil;
    std::vector<std::string> expected;
  };
  for (const FolderCase& c : std::vector<FolderCase>{
           {"PosesFileStorageNestedDeep", k_nested,
            [deep](const std::string& p, const std::string&) { WriteText(p, deep(false)); },
            {"poses.yml", "nested deeper than 256 levels"}},
           {"PosesFileStorageXmlNestedDeep", k_nested,
            [deep](const std::string& p, const std::string&) { WriteText(p, deep(true)); },
            {"poses.yml", "nested deeper than 256 levels"}},
           {"IntrinsicsFileStorageNestedDeep", k_nested,
            [deep](const std::string&, const std::string& c) { WriteText(c, deep(false)); },
            {"camera.yml", "nested deeper than 256 levels"}},
           {"PosesFifo", k_files,
            [](const std::string& p, const std::string&) {
              fs::remove(p);
              ::mkfifo(p.c_str(), 0600);
            },
            {"poses.yml", "FIFO"}},
           {"PosesDevZero", k_files,
            [](const std::string& p, const std::string&) {
              fs::remove(p);
              fs::create_symlink("/dev/zero", p);
            },
            {"poses.yml", "character device"}},
           {"PosesSparse100MB", k_files, [](const std::string& p, const std::string&) { MakeSparse(p, 100 << 20); },
            {"poses.yml", "above the 16 MiB limit"}},
           {"PosesProcFile", k_files,
            [](const std::string& p, const std::string&) {
              fs::remove(p);
              fs::create_symlink("/proc/self/pagemap", p);
            },
            {"poses.yml"}},
           {"IntrinsicsFifo", k_files,
            [](const std::string&, const std::string& c) {
              fs::remove(c);
              ::mkfifo(c.c_str(), 0600);
            },
            {"camera.yml", "FIFO"}},
           {"IntrinsicsDevZero", k_files,
            [](const std::string&, const std::string& c) {
              fs::remove(c);
              fs::create_symlink("/dev/zero", c);
            },
            {"camera.yml", "character device"}},
           {"IntrinsicsSparse100MB", k_files, [](const std::string&, const std::string& c) { MakeSparse(c, 100 << 20); },
            {"camera.yml", "above the 1 MiB limit"}},
           {"IntrinsicsIsFolder", k_files,
            [](const std::string&, const std::string& c) {
              fs::remove(c);
              fs::create_directories(c);
            },
            {"camera.yml", "is a folder"}},
           {"PosesAliasBomb", k_yaml, [](const std::string& p, const std::string&) { WriteText(p, AliasBomb(1 << 20)); },
            {"poses.yml", "aliases expand to more than 100000 nodes"}},
           // The nested aliases under poses: (10^10 nodes expanded).
           {"PosesAliasBombUnderPoses", k_yaml,
            [](const std::string& p, const std::string&) {
              std::string t = AliasBomb(0);
              t = t.substr(t.find("a0:")) + "poses: [*a9, *a9, *a9, *a9]\n";
              WriteText(p, t);
            },
            {"poses.yml", "aliases expand to more than 100000 nodes"}},
           {"PosesDuplicateKey", k_yaml,
            [](const std::string& p, const std::string&) {
              WriteText(p, "poses:\n  - [0.3, 0, 0.5, 0, 0, 0]\nposes:\n  - [0.3, 0, 0.5, 0, 0, 0]\n");
            },
            {"poses.yml", "duplicate key"}},
           {"PosesWithByteOrderMarkAndCrLf", "text as other tools write it", nullptr, {}},
           {"PosesTooFew", "lost or mixed data",
            [poses_yml](const std::string& p, const std::string&) { WriteText(p, poses_yml(2)); }, {"poses.yml", "2"}},
           {"PosesEmpty", "lost or mixed data", [](const std::string& p, const std::string&) { WriteText(p, "\n"); },
            {"poses.yml", "empty"}},
           // The readers of what users' tools write (datasets/FORMAT.md,
           // "Users' files"), each spoiled.
           {"PosesStatedUnitUnknown", "unclear messages",
            [](const std::string& p, const std::string&) {
              WriteText(p, "rot_type: rotation vector\ndistance_unit: furlong\npose1: [0.3, 0, 0.5, 0, 0, 0]\n"
                           "pose2: [0.31, 0, 0.52, 0, 0, 0]\npose3: [0.32, 0, 0.54, 0, 0, 0]\n");
            },
            {"poses.yml", "distance_unit: 'furlong' is not a unit read here"}},
           {"PosesStatedCountWrong", "lost or mixed data",
            [](const std::string& p, const std::string&) {
              WriteText(p, "num_of_poses: 5\nrot_type: rotation vector\npose1: [0.3, 0, 0.5, 0, 0, 0]\n"
                           "pose2: [0.31, 0, 0.52, 0, 0, 0]\npose3: [0.32, 0, 0.54, 0, 0, 0]\n");
            },
            {"poses.yml", "num_of_poses says 5, the file has 3"}},
           {"IntrinsicsTransposed", "unclear messages",
            [](const std::string&, const std::string& c) { WriteText(c, "K: [600, 0, 0, 0, 600, 0, 320, 240, 1]\n"); },
            {"camera.yml", "column by column"}},
           {"IntrinsicsNoCamera", "unclear messages",
            [](const std::string&, const std::string& c) { WriteText(c, "focal: 600\nsensor: {w: 640}\n"); },
            {"camera.yml", "no camera found", "its keys: focal, sensor"}},
           {"IntrinsicsTwoCamerasNeitherTheImages", "unclear messages",
            [](const std::string&, const std::string& c) {
              WriteText(c, "cam0: {camera_model: pinhole, intrinsics: [600, 600, 320, 240], resolution: [752, 480]}\n"
                           "cam1: {camera_model: pinhole, intrinsics: [610, 610, 330, 250], resolution: [752, 480]}\n");
            },
            {"camera.yml", "2 cameras in one file", "--intrinsics_key"}},
           {"IntrinsicsOmnidirectional", "unclear messages",
            [](const std::string&, const std::string& c) {
              WriteText(c, "cam0: {camera_model: omni, intrinsics: [0.8, 600, 600, 320, 240], resolution: [640, 480]}\n");
            },
            {"camera.yml", "camera_model: 'omni' is not supported"}},
           {"IntrinsicsHugeResolution", "lost or mixed data",
            [](const std::string&, const std::string& c) {
              WriteText(c, "{\"fx\": 600, \"fy\": 600, \"ppx\": 320, \"ppy\": 240, \"resolution\": [1e300, 480]}\n");
            },
            {"camera.yml", "width and height must be 1 to 10^6 pixels"}},
       }) {
    if (!c.spoil) {  // valid: read as it means
      cases->push_back({"import_Folder" + c.name, c.klass, "activecal_import", "chessboard",
                        folder([poses_yml](const std::string& p, const std::string&) {
                          WriteText(p, "\xEF\xBB\xBF" + CrLf(poses_yml(3)));
                        }),
                        Expect::kSucceeds, {}, true, {}});
      continue;
    }
    cases->push_back({"import_Folder" + c.name, c.klass, "activecal_import", "chessboard", folder(c.spoil),
                      Expect::kRefused, c.expected, true, {}});
  }
  // check: the dataset as JSON (dataset.json), as other tools write it and
  // spoiled; the name line is `"name": "corridor"`.
  const auto json = [](std::function<void(std::string*)> edit) {
    return [edit](CaseDir& d) {
      std::string text = JsonText(LoadDataset(d)) + "\n";
      edit(&text);
      fs::remove(d.input + "/dataset.yaml");
      WriteText(d.input + "/dataset.json", text);
      return "--dataset=" + Quote(d.input);
    };
  };
  const auto replace = [](const std::string& from, const std::string& to) {
    return [from, to](std::string* t) {
      const size_t at = t->find(from);
      if (at != std::string::npos) t->replace(at, from.size(), to);
    };
  };
  const std::string k_json = "JSON as other tools write it, or spoiled";
  cases->push_back({"check_JsonDataset", k_json, "activecal_check", "features", json([](std::string*) {}),
                    Expect::kSucceeds, {}, true, {}});
  cases->push_back({"check_JsonSurrogatePairInName", k_json, "activecal_check", "features",
                    json(replace("\"name\": \"corridor\"", "\"name\": \"corridor \\ud83d\\ude00\"")),
                    Expect::kSucceeds, {}, true, {}});
  cases->push_back({"check_JsonUnpairedSurrogate", k_json, "activecal_check", "features",
                    json(replace("\"name\": \"corridor\"", "\"name\": \"corridor \\ud83d\"")), Expect::kRefused,
                    {"dataset.json"}, false, {}});
  cases->push_back({"check_JsonDuplicateKey", k_json, "activecal_check", "features",
                    json(replace("\"name\": \"corridor\"", "\"name\": \"corridor\", \"name\": \"other\"")),
                    Expect::kRefused, {"dataset.json", "name: duplicate key"}, false, {}});
  cases->push_back({"check_JsonUnterminatedString", k_json, "activecal_check", "features",
                    json([](std::string* t) { *t = t->substr(0, t->find("\"corridor\"") + 9) + "\n"; }),
                    Expect::kRefused, {"dataset.json", "malformed JSON"}, false, {}});
  cases->push_back({"check_JsonNestedDeep", k_json, "activecal_check", "features",
                    json([](std::string* t) { *t = "{\"format\": \"activecal-dataset/1\", \"x\": " + std::string(100000, '[') + "\n"; }),
                    Expect::kRefused, {"dataset.json", "nested too deeply"}, false, {}});
  cases->push_back({"check_JsonWithByteOrderMark", k_json, "activecal_check", "features",
                    json([](std::string* t) { *t = "\xEF\xBB\xBF" + *t; }), Expect::kSucceeds, {}, true, {}});
  cases->push_back({"check_JsonWithCrLfAndSurrogatePair", k_json, "activecal_check", "features",
                    json([](std::string* t) {
                      const size_t at = t->find("\"corridor\"");
                      t->replace(at, 10, "\"corridor \\ud83d\\ude00\"");
                      *t = CrLf(*t);
                    }),
                    Expect::kSucceeds, {}, true, {}});
  cases->push_back({"check_JsonComment", k_json, "activecal_check", "features",
                    json([](std::string* t) { *t = "// written by hand\n" + *t; }), Expect::kRefused,
                    {"dataset.json"}, false, {}});
  cases->push_back({"check_JsonNaN", k_json, "activecal_check", "features",
                    json(replace("\"scale_x\": 1", "\"scale_x\": NaN")), Expect::kRefused, {"dataset.json", "scale_x"},
                    false, {}});
  // check
  cases->push_back({"check_DatasetFolderIsAFifo", "inputs that are not regular files, or too large", "activecal_check",
                    "",
                    [](CaseDir& d) {
                      ::mkfifo(d.Sub("fifo").c_str(), 0600);
                      return "--dataset=" + Quote(d.Sub("fifo"));
                    },
                    Expect::kRefused, {"not a folder"}, false, {}});
}

std::vector<Case> AllCases() {
  std::vector<Case> cases;
  for (const Program& p : Programs()) {
    AddFlagCases(p, &cases);
    if (p.fixture == "features") AddDatasetCases(p, &cases);
  }
  for (const char* program : {"activecal_calibrate", "activecal_plan"}) AddOutputCases(program, &cases);
  for (const char* program : {"activecal_simulate", "activecal_experiment"}) AddScenarioCases(program, &cases);
  AddProgramCases(&cases);
  return cases;
}

const std::vector<Case>& Cases() {
  static const std::vector<Case>* cases = new std::vector<Case>(AllCases());
  return *cases;
}

INSTANTIATE_TEST_SUITE_P(Cases, Reliability, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

// The count of cases per program, here and in the other end-to-end suites
// (tests/apps/bad_input_test.cc: Reliability.CasesPerProgram counts this
// table; bad_input's count is printed by BadInput.Count), and the classes.
TEST(ReliabilityTable, CasesPerProgram) {
  std::map<std::string, int> per_program;
  std::map<std::string, std::set<std::string>> per_class;
  for (const Case& c : Cases()) {
    ++per_program[c.program];
    per_class[c.klass].insert(c.name);
  }
  std::printf("hostile-input cases per program (this table):\n");
  for (const auto& [program, n] : per_program) std::printf("  %-22s %d\n", program.c_str(), n);
  std::printf("classes:\n");
  for (const auto& [klass, names] : per_class) std::printf("  %-50s %zu cases\n", klass.c_str(), names.size());
  constexpr int kMinCasesPerProgram = 60;  // this table alone; bad_input_test.cc adds its own
  for (const auto& [program, n] : per_program) EXPECT_GE(n, kMinCasesPerProgram) << program;
  EXPECT_EQ(per_program.size(), 6u);
}

// --- Full disks and write errors ------------------------------------------------
//
// Every program's outputs under a file size limit (RLIMIT_FSIZE, with
// SIGXFSZ ignored: writes past it fail with EFBIG, as on a full disk) and,
// where this test may mount one, on a 64 KiB tmpfs (ENOSPC): a non-zero exit
// with one error line, nothing in the output folder, no staging folder.

struct WriteCase {
  std::string name, program;
  std::string fixture;
  std::function<std::string(const CaseDir&, const std::string& out)> args;
};

std::vector<WriteCase> WriteCases() {
  const std::string corridor = Quote(kScenarios + "/corridor.yaml");
  return {
      {"Calibrate", "activecal_calibrate", "features",
       [](const CaseDir& d, const std::string& out) { return "--dataset=" + Quote(d.input) + " --out=" + Quote(out + "/r.yaml"); }},
      {"CalibrateReport", "activecal_calibrate", "features",
       [](const CaseDir& d, const std::string& out) {
         return "--dataset=" + Quote(d.input) + " --out=" + Quote(out + "/r.yaml") + " --report=" + Quote(out + "/report");
       }},
      {"CalibrateImages", "activecal_calibrate", "images",
       [](const CaseDir& d, const std::string& out) { return "--dataset=" + Quote(d.input) + " --out=" + Quote(out + "/r.json"); }},
      {"Plan", "activecal_plan", "features",
       [](const CaseDir& d, const std::string& out) {
         return "--dataset=" + Quote(d.input) + " --station=0 --candidates=40 --out=" + Quote(out + "/p.yaml");
       }},
      {"Simulate", "activecal_simulate", "",
       [corridor](const CaseDir&, const std::string& out) { return "--scenario=" + corridor + " --postures=3 --out=" + Quote(out + "/sim"); }},
      {"SimulateRender", "activecal_simulate", "",
       [corridor](const CaseDir&, const std::string& out) {
         return "--scenario=" + corridor + " --postures=1 --render --out=" + Quote(out + "/sim");
       }},
      {"Experiment", "activecal_experiment", "",
       [corridor](const CaseDir&, const std::string& out) {
         return "--scenario=" + corridor + " --trials=2 --postures=2 --methods=closed_form --crlb=false --quiet --out=" +
                Quote(out + "/exp");
       }},
      {"Import", "activecal_import", "chessboard",
       [](const CaseDir& d, const std::string& out) {
         return "--source=visp_chessboard --input=" + Quote(d.input) + " --out=" + Quote(out + "/imp");
       }},
  };
}

void PrintTo(const WriteCase& c, std::ostream* os) { *os << c.name; }

class WriteErrors : public ::testing::TestWithParam<WriteCase> {};

// The error line names a write failure: the system's reason, an image
// OpenCV could not write, or a PNG the commit found cut short.
void ExpectWriteFailure(const Result& r, const std::string& program, const std::string& reason) {
  EXPECT_FALSE(r.signaled) << "killed by signal " << r.signal << ": " << r.err;
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const size_t last = r.err.rfind(program + ": error: ");
  ASSERT_NE(last, std::string::npos) << r.err;
  const std::string line = r.err.substr(last);
  EXPECT_TRUE(line.find(reason) != std::string::npos || line.find("cannot write the image") != std::string::npos ||
              line.find("incomplete PNG") != std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("Aborted"), std::string::npos) << r.err;
}

TEST_P(WriteErrors, FileSizeLimitFailsTheRunAndLeavesNothing) {
  ASSERT_TRUE(Fixtures::Get().ok());
  const WriteCase& c = GetParam();
  CaseDir dir(Fixture(c.fixture));
  // 512 bytes per file (dash counts 512-byte blocks): below the largest
  // output of every program (the experiment's CSVs of two trials are about
  // 530 bytes each); reading is not limited.
  double seconds = 0.0;
  const Result r = RunTimed(c.program, c.args(dir, dir.out), &seconds, "trap '' XFSZ; ulimit -f 1; exec ");
  ExpectWriteFailure(r, c.program, "File too large");
  EXPECT_TRUE(ListTree(dir.out).empty()) << ListTree(dir.out).front();
}

TEST_P(WriteErrors, FullDiskFailsTheRunAndLeavesNothing) {
  ASSERT_TRUE(Fixtures::Get().ok());
  const WriteCase& c = GetParam();
  CaseDir dir(Fixture(c.fixture));
  const std::string mount = dir.Sub("small_disk");
  fs::create_directories(mount);
  // A private mount namespace with a 64 KiB tmpfs; skipped where this test
  // may not mount one (not root, or no unshare).
  const std::string probe = "unshare -m sh -c " + Quote("mount -t tmpfs -o size=64k tmpfs " + mount) + " 2>/dev/null";
  if (std::system(probe.c_str()) != 0) GTEST_SKIP() << "cannot mount a small tmpfs here";
  double seconds = 0.0;
  const std::string inner = "mount -t tmpfs -o size=64k tmpfs " + mount + " && mkdir " + mount + "/out && ";
  const std::string args = c.args(dir, mount + "/out");
  TempDir tmp("activecal_rel_disk");
  const std::string command = "unshare -m sh -c " +
                              Quote(inner + "timeout -s KILL " + std::to_string(kRunLimitSeconds) + " " +
                                    Quote(BinDir() + "/" + c.program) + " " + args + " >" + tmp.Sub("stdout") +
                                    " 2>" + tmp.Sub("stderr") + "; echo $? > " + tmp.Sub("rc") + "; ls -A " + mount +
                                    "/out > " + tmp.Sub("left"));
  (void)seconds;
  std::system(command.c_str());
  Result r;
  r.exit_code = std::atoi(ReadAll(tmp.Sub("rc")).c_str());
  r.err = ReadAll(tmp.Sub("stderr"));
  // The outputs of some programs fit in 64 KiB: then the run succeeds whole.
  if (r.exit_code == 0) {
    std::printf("%s: fits in 64 KiB\n", c.name.c_str());
    return;
  }
  ExpectWriteFailure(r, c.program, "No space left on device");
  EXPECT_EQ(ReadAll(tmp.Sub("left")), "") << "left on the full disk";
}

INSTANTIATE_TEST_SUITE_P(Cases, WriteErrors, ::testing::ValuesIn(WriteCases()),
                         [](const ::testing::TestParamInfo<WriteCase>& info) { return info.param.name; });

// --- activecal_check on a 1 MB alias-amplified file: memory and time bounded ----

TEST(ReliabilityBounds, CheckOnAMegabyteOfAliases) {
  TempDir tmp("activecal_rel_bomb");
  const std::string dir = tmp.Sub("bomb");
  fs::create_directories(dir);
  WriteText(dir + "/dataset.yaml", AliasBomb(1 << 20));
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    const std::string program = BinDir() + "/activecal_check";
    const std::string flag = "--dataset=" + dir;
    ::execl(program.c_str(), program.c_str(), flag.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  struct rusage usage = {};
  ASSERT_EQ(::wait4(pid, &status, 0, &usage), pid);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double rss_mb = usage.ru_maxrss / 1024.0;
  std::printf("activecal_check on a %d-byte alias-amplified dataset: exit %d, %.3f s, peak RSS %.1f MB\n", 1 << 20,
              WEXITSTATUS(status), seconds, rss_mb);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
  // A bounded reader needs a few MB (memory is not timing); the unbounded
  // one took 937 MB. Under AddressSanitizer the program's own shadow memory
  // and allocator caches come to about 100 MB, so the bound is wider there.
#if defined(__SANITIZE_ADDRESS__)
  constexpr double kMaxRssMb = 400.0;
#else
  constexpr double kMaxRssMb = 100.0;
#endif
  EXPECT_LT(rss_mb, kMaxRssMb);
}

}  // namespace
}  // namespace activecal::apptest
