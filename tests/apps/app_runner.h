// Running the built programs from end-to-end tests: temporary folders, shell
// quoting, a run's exit status and output, and the check that a refusal is
// clean (one stderr line, exit 1, no crash). The programs are found in
// $ACTIVECAL_BIN (set by CTest), else in the build tree's bin/.
#ifndef ACTIVECAL_TESTS_APPS_APP_RUNNER_H_
#define ACTIVECAL_TESTS_APPS_APP_RUNNER_H_

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace activecal::apptest {

namespace fs = std::filesystem;

inline std::string BinDir() {
  const char* bin = std::getenv("ACTIVECAL_BIN");
  return bin != nullptr ? bin : ACTIVECAL_BINARY_DIR "/bin";
}

inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// A fresh folder under the system's temporary folder, removed with its
// contents at the end of the scope.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "activecal_test") {
    std::string templ = (fs::temp_directory_path() / (prefix + "_XXXXXX")).string();
    EXPECT_NE(::mkdtemp(templ.data()), nullptr);
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string Sub(const std::string& name) const { return (fs::path(path_) / name).string(); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Single-quoted for /bin/sh.
inline std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Result {
  int exit_code = -1;    // -1 when killed by a signal
  bool signaled = false;
  int signal = 0;        // the signal that killed it
  std::string out, err;  // stdout and stderr
};

inline Result FromWaitStatus(int status, const std::string& out_path, const std::string& err_path) {
  Result r;
  r.signaled = WIFSIGNALED(status);
  r.signal = r.signaled ? WTERMSIG(status) : 0;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadAll(out_path);
  r.err = ReadAll(err_path);
  return r;
}

// Runs BinDir()/program with `args` (already shell-quoted where needed).
inline Result RunProgram(const std::string& program, const std::string& args) {
  TempDir tmp("activecal_run");
  const std::string out = tmp.Sub("stdout"), err = tmp.Sub("stderr");
  const std::string command =
      Quote(BinDir() + "/" + program) + " " + args + " >" + Quote(out) + " 2>" + Quote(err);
  return FromWaitStatus(std::system(command.c_str()), out, err);
}

// A program started in the background (for signal tests): Start, then
// Signal, then Wait.
class Background {
 public:
  Background(const std::string& program, const std::string& args)
      : tmp_("activecal_bg"), program_(BinDir() + "/" + program) {
    const std::string command = "exec " + Quote(BinDir() + "/" + program) + " " + args + " >" +
                                Quote(tmp_.Sub("stdout")) + " 2>" + Quote(tmp_.Sub("stderr"));
    pid_ = ::fork();
    if (pid_ == 0) {
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    EXPECT_GT(pid_, 0);
  }
  ~Background() {
    if (pid_ > 0 && !waited_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  // True while the program has not exited.
  bool Running() {
    if (waited_) return false;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      waited_ = true;
      status_ = status;
      return false;
    }
    return true;
  }
  void Signal(int signal) {
    if (!waited_) ::kill(pid_, signal);
  }
  // Waits until the program catches `signal` (its handler is installed: the
  // bit in /proc/PID/status SigCgt), so that a signal sent next tests the
  // program and not its start-up (which takes a second under ASan). False
  // when it exits first or `timeout` passes.
  //
  // The process is the program only once the shell has exec'd it
  // (/proc/PID/exe names it): before that it is /bin/sh, which catches
  // SIGINT itself (dash does with -c), so its SigCgt bit would be taken for
  // the program's and the signal would reach the program before its
  // handler exists.
  bool WaitUntilCatching(int signal, std::chrono::milliseconds timeout) {
    std::error_code ec;
    const fs::path program = fs::canonical(program_, ec);
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (!Running()) return false;
      const fs::path exe = fs::read_symlink("/proc/" + std::to_string(pid_) + "/exe", ec);
      if (ec || exe != program) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        continue;
      }
      std::ifstream status("/proc/" + std::to_string(pid_) + "/status");
      std::string line;
      while (std::getline(status, line)) {
        if (line.rfind("SigCgt:", 0) != 0) continue;
        const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
        if (mask & (1ULL << (signal - 1))) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  Result Wait() {
    if (!waited_) {
      ::waitpid(pid_, &status_, 0);
      waited_ = true;
    }
    return FromWaitStatus(status_, tmp_.Sub("stdout"), tmp_.Sub("stderr"));
  }

 private:
  TempDir tmp_;
  std::string program_;
  pid_t pid_ = -1;
  bool waited_ = false;
  int status_ = 0;
};

// A refusal: exit 1, not killed, exactly one non-empty stderr line starting
// with "<program>: error: " and holding every string of `expected`, and no
// sign of a crash (glog CHECK, uncaught exception, sanitizer report).
// `exit_code`: 1, or a documented refusal's code (apps/common/exit_codes.h).
inline void ExpectCleanFailure(const Result& r, const std::string& program,
                               const std::vector<std::string>& expected, int exit_code = 1) {
  EXPECT_FALSE(r.signaled) << "killed by signal " << r.signal << ": " << r.err;
  EXPECT_EQ(r.exit_code, exit_code) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "expected one stderr line, got:\n" << r.err;
  for (const char* bad : {"Check failed", "terminate", "*** ", "Aborted", "core dumped", "ERROR: "}) {
    EXPECT_EQ(r.err.find(bad), std::string::npos) << r.err;
  }
  EXPECT_EQ(r.err.rfind(program + ": error: ", 0), 0u) << r.err;
  EXPECT_GT(r.err.size(), program.size() + 9 + 1) << "empty message: " << r.err;
  for (const std::string& e : expected) EXPECT_NE(r.err.find(e), std::string::npos) << e << "\n" << r.err;
}

// True when the text holds a NaN or an infinity as YAML or JSON writes them
// (.nan, nan, NaN, .inf, inf, Infinity), as a whole word.
inline bool HasNonFinite(const std::string& text) {
  std::string lower;
  for (char c : text) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const std::string word : {"nan", "inf", "infinity"}) {
    for (size_t at = lower.find(word); at != std::string::npos; at = lower.find(word, at + 1)) {
      const bool start = at == 0 || !std::isalnum(static_cast<unsigned char>(lower[at - 1]));
      const size_t end = at + word.size();
      const bool stop = end == lower.size() || !std::isalnum(static_cast<unsigned char>(lower[end]));
      if (start && stop) return true;
    }
  }
  return false;
}

// Every entry under `dir`, recursively, as paths relative to it (for "no
// result and no temporary file left behind").
inline std::vector<std::string> ListTree(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return names;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    names.push_back(fs::relative(it->path(), dir, ec).string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace activecal::apptest

#endif  // ACTIVECAL_TESTS_APPS_APP_RUNNER_H_
