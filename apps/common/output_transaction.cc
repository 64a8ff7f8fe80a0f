#include "apps/common/output_transaction.h"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "apps/common/app.h"
#include "apps/common/interrupt.h"

namespace activecal::app {
namespace {

namespace fs = std::filesystem;

std::string Normal(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  if (ec) p = path;
  p = p.lexically_normal();
  std::string s = p.string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

std::string Parent(const std::string& path) {
  const std::string p = fs::path(path).parent_path().string();
  return p.empty() ? "/" : p;
}

// The nearest folder at or above `dir` that exists, or an error when that
// is a file (then no folder can be made below it).
StatusOr<std::string> NearestExisting(const std::string& dir, const std::string& for_path) {
  std::string p = dir;
  for (;;) {
    struct stat st;
    if (::stat(p.c_str(), &st) == 0) {
      if (S_ISDIR(st.st_mode)) return p;
      return Status::Error(Parent(for_path) + ": cannot create the folder: " + p + " is a file, not a folder");
    }
    if (errno != ENOENT && errno != ENOTDIR) {
      return Status::Error(Parent(for_path) + ": cannot create the folder: " + p + ": " + std::strerror(errno));
    }
    if (p == "/") return Status::Error(Parent(for_path) + ": no existing folder above it");
    p = Parent(p);
  }
}

Status Flush(const std::string& path, const std::string& final_path) {
  // guard-exempt: fsync of a file this program staged
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::Error(final_path + ": cannot be read back: " + std::strerror(errno));
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    return Status::Error(final_path + ": cannot be flushed to disk: " + std::strerror(error));
  }
  ::close(fd);
  return Status::Ok();
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// A PNG ends with its IEND chunk: a file cut short by a full disk does not.
Status CheckPng(const std::string& path, const std::string& final_path) {
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static const unsigned char kEnd[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  // guard-exempt: the completeness check of a PNG this program staged
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::Error(final_path + ": cannot be read back: " + std::strerror(errno));
  unsigned char head[8] = {}, tail[12] = {};
  struct stat st;
  bool ok = ::fstat(fd, &st) == 0 && st.st_size >= 20 && ::pread(fd, head, 8, 0) == 8 &&
            ::pread(fd, tail, 12, st.st_size - 12) == 12;
  ::close(fd);
  ok = ok && std::memcmp(head, kSignature, 8) == 0 && std::memcmp(tail, kEnd, 12) == 0;
  if (!ok) return Status::Error(final_path + ": incomplete PNG (the disk full, or the drawing cut short)");
  return Status::Ok();
}

// Blocks SIGINT and SIGTERM in this thread while it lives.
class HoldSignals {
 public:
  HoldSignals() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~HoldSignals() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }

 private:
  sigset_t old_;
};

}  // namespace

OutputTransaction::OutputTransaction() {
  for (const std::string& f : FlagFiles()) AddInput(f);
}

OutputTransaction::~OutputTransaction() {
  if (!done_) {
    std::error_code ec;
    for (const Root& r : roots_) fs::remove_all(r.staging, ec);
  }
  if (in_output_phase_) LeaveOutputPhase();
}

void OutputTransaction::AddInput(const std::string& path) {
  if (path.empty()) return;
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) input_ids_.insert({st.st_dev, st.st_ino});
  input_names_.insert(Normal(path));
}

void OutputTransaction::ProtectName(const std::string& path) {
  if (!path.empty()) input_names_.insert(Normal(path));
}

void OutputTransaction::AddDatasetInputs(const std::string& dir, const std::vector<std::string>& images) {
  for (const char* name : {"dataset.yaml", "dataset.json", "ground_truth.yaml", "ground_truth.json"}) {
    const std::string path = (fs::path(dir) / name).string();
    AddInput(path);
  }
  for (const std::string& image : images) {
    AddInput(fs::path(image).is_absolute() ? image : (fs::path(dir) / image).string());
  }
}

bool OutputTransaction::IsInput(const std::string& final_path) const {
  if (input_names_.count(Normal(final_path))) return true;
  struct stat st;
  return ::stat(final_path.c_str(), &st) == 0 && input_ids_.count({st.st_dev, st.st_ino}) > 0;
}

Status OutputTransaction::CheckTarget(const std::string& path, const std::string& role) const {
  if (IsInput(path)) {
    return Status::Error(path + ": refusing to write " + role + " over an input of this run; give another path");
  }
  const std::string name = fs::path(path).filename().string();
  if (name.size() > NAME_MAX) {
    return Status::Error(path + ": the file name of " + role + " is longer than " + std::to_string(NAME_MAX) +
                         " bytes");
  }
  if (path.size() >= PATH_MAX) return Status::Error(path + ": the path of " + role + " is too long");
  return Status::Ok();
}

Status OutputTransaction::Declare(const std::string& path_in, const std::string& role) {
  if (path_in.empty()) return Status::Error("empty path for " + role);
  const std::string path = Normal(path_in);
  if (Status s = CheckTarget(path, role); !s.ok()) return s;
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    return Status::Error(path + ": is a folder; " + role + " needs a file name");
  }
  const auto [it, inserted] = declared_.emplace(path, role);
  if (!inserted) return Status::Error(path + ": " + it->second + " and " + role + " would both be written here");
  const StatusOr<std::string> existing = NearestExisting(Parent(path), path);
  if (!existing.ok()) return existing.status();
  return Status::Ok();
}

Status OutputTransaction::DeclareFolder(const std::string& path_in, const std::string& role) {
  if (path_in.empty()) return Status::Error("empty path for " + role);
  const std::string path = Normal(path_in);
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) {
    return Status::Error(path + ": is a file; " + role + " needs a folder");
  }
  if (IsInput(path)) return Status::Error(path + ": refusing to write " + role + " over an input of this run");
  const auto [it, inserted] = declared_.emplace(path, role);
  if (!inserted) return Status::Error(path + ": " + it->second + " and " + role + " would both be written here");
  const StatusOr<std::string> existing = NearestExisting(path, path + "/x");
  if (!existing.ok()) return existing.status();
  return Status::Ok();
}

StatusOr<std::string> OutputTransaction::Staged(const std::string& final_path, bool folder) {
  if (done_) return Status::Error(final_path + ": the outputs are already committed");
  const StatusOr<std::string> existing = NearestExisting(folder ? final_path : Parent(final_path),
                                                         folder ? final_path + "/x" : final_path);
  if (!existing.ok()) return existing.status();
  if (!in_output_phase_) {
    EnterOutputPhase();
    in_output_phase_ = true;
  }
  const Root* root = nullptr;
  for (const Root& r : roots_) {
    if (r.existing == *existing) root = &r;
  }
  if (root == nullptr) {
    std::string staging = (fs::path(*existing) / ".activecal-XXXXXX").string();
    if (::mkdtemp(staging.data()) == nullptr) {
      const std::string folder_name = folder ? final_path : Parent(final_path);
      return Status::Error(folder_name + ": cannot write there (" + *existing + ": " + std::strerror(errno) + ")");
    }
    roots_.push_back({*existing, staging});
    root = &roots_.back();
  }
  const std::string relative = fs::path(final_path).lexically_relative(root->existing).string();
  const std::string staged = relative == "." ? root->staging : (fs::path(root->staging) / relative).string();
  std::error_code ec;
  fs::create_directories(folder ? staged : Parent(staged), ec);
  if (ec) return Status::Error(final_path + ": cannot write: " + ec.message());
  return staged;
}

StatusOr<std::string> OutputTransaction::StageFile(const std::string& path_in) {
  const std::string path = Normal(path_in);
  const auto role = declared_.find(path);
  if (Status s = CheckTarget(path, role == declared_.end() ? "an output" : role->second); !s.ok()) return s;
  for (const Entry& e : entries_) {
    if (!e.folder && e.final_path == path) return Status::Error(path + ": written twice by this run");
  }
  StatusOr<std::string> staged = Staged(path, false);
  if (!staged.ok()) return staged;
  struct stat st;
  if (::lstat(staged->c_str(), &st) == 0) {
    return Status::Error(path + ": two outputs of this run have this name");
  }
  entries_.push_back({path, *staged, false});
  return staged;
}

Status OutputTransaction::WriteFile(const std::string& path, const std::string& contents) {
  StatusOr<std::string> staged = StageFile(path);
  if (!staged.ok()) return staged.status();
  const std::string final_path = Normal(path);
  const int fd = ::open(staged->c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return Status::Error(final_path + ": cannot write: " + std::strerror(errno));
  const char* p = contents.data();
  size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      return Status::Error(final_path + ": cannot write: " + std::strerror(error));
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    return Status::Error(final_path + ": cannot write: " + std::strerror(error));
  }
  if (::close(fd) != 0) return Status::Error(final_path + ": cannot write: " + std::strerror(errno));
  return Status::Ok();
}

StatusOr<std::string> OutputTransaction::StageFolder(const std::string& path_in) {
  const std::string path = Normal(path_in);
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) {
    return Status::Error(path + ": is a file, not a folder");
  }
  StatusOr<std::string> staged = Staged(path, true);
  if (!staged.ok()) return staged;
  entries_.push_back({path, *staged, true});
  return staged;
}

Status OutputTransaction::Commit() {
  if (done_) return Status::Error("the outputs are already committed");
  if (Interrupted()) return Status::Error("interrupted");
  // Every file to rename, in order: (staged, final), and the output folder
  // each lies under (empty for a file staged on its own).
  std::vector<std::pair<std::string, std::string>> files;
  std::vector<std::string> under;
  std::set<std::string> own;  // staged paths of the files staged on their own
  for (const Entry& e : entries_) {
    if (!e.folder) own.insert(e.staged);
  }
  for (const Entry& e : entries_) {
    if (!e.folder) {
      files.emplace_back(e.staged, e.final_path);
      under.emplace_back();
      continue;
    }
    std::vector<std::string> found;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(e.staged, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      if (it->is_directory(ec)) continue;
      found.push_back(it->path().string());
    }
    if (ec) return Status::Error(e.final_path + ": cannot list what was written: " + ec.message());
    std::sort(found.begin(), found.end());
    for (const std::string& f : found) {
      if (own.count(f)) continue;
      // Another root's staging folder inside this one (an output folder
      // inside another) is that root's.
      bool other = false;
      for (const Root& r : roots_) other = other || (f.rfind(r.staging + "/", 0) == 0 && e.staged.rfind(r.staging, 0) != 0);
      if (other) continue;
      const std::string relative = fs::path(f).lexically_relative(e.staged).string();
      files.emplace_back(f, (fs::path(e.final_path) / relative).string());
      under.push_back(e.final_path);
    }
  }
  // Checks before the first rename.
  std::set<std::string> finals;
  for (size_t k = 0; k < files.size(); ++k) {
    const auto& [staged, final_path] = files[k];
    if (Interrupted()) return Status::Error("interrupted");
    struct stat st;
    // No folder under an output folder may be a symbolic link: a rename
    // through one writes wherever it points (a link planted at
    // report/overlays).
    if (!under[k].empty()) {
      for (fs::path folder = fs::path(final_path).parent_path(); folder.string().size() > under[k].size();
           folder = folder.parent_path()) {
        if (::lstat(folder.c_str(), &st) == 0 && S_ISLNK(st.st_mode))
          return Status::Error(folder.string() + ": is a symbolic link; refusing to write through it (remove it)");
      }
    }
    if (::lstat(staged.c_str(), &st) != 0) return Status::Error(final_path + ": was not written");
    if (!S_ISREG(st.st_mode)) return Status::Error(final_path + ": was not written as a regular file");
    if (!finals.insert(final_path).second) return Status::Error(final_path + ": written twice by this run");
    if (IsInput(final_path)) {
      return Status::Error(final_path + ": refusing to write an output over an input of this run; give another path");
    }
    if (::stat(final_path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
      return Status::Error(final_path + ": is a folder, so this run's file of that name cannot be written");
    }
    if (Status s = Flush(staged, final_path); !s.ok()) return s;
    if (EndsWith(final_path, ".png")) {
      if (Status s = CheckPng(staged, final_path); !s.ok()) return s;
    }
  }
  if (Interrupted()) return Status::Error("interrupted");

  // The renames: signals held off, the destination folders locked.
  const HoldSignals hold;
  std::vector<int> locks;
  for (const Root& r : roots_) {
    // guard-exempt: fsync of an output folder
    const int fd = ::open(r.existing.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
      ::flock(fd, LOCK_EX);
      locks.push_back(fd);
    }
  }
  const auto unlock = [&]() {
    for (int fd : locks) {
      ::flock(fd, LOCK_UN);
      ::close(fd);
    }
  };
  std::set<std::string> folders;
  Status failed;
  for (const auto& [staged, final_path] : files) {
    const std::string folder = Parent(final_path);
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) {
      failed = Status::Error(folder + ": cannot create the folder: " + ec.message());
      break;
    }
    if (::rename(staged.c_str(), final_path.c_str()) != 0) {
      failed = Status::Error(final_path + ": cannot rename into place: " + std::strerror(errno));
      break;
    }
    folders.insert(folder);
    committed_.push_back(final_path);
  }
  // The renames themselves on disk.
  for (const std::string& folder : folders) {
    // guard-exempt: fsync of an output folder
    const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
      ::fsync(fd);
      ::close(fd);
    }
  }
  unlock();
  std::error_code ec;
  for (const Root& r : roots_) fs::remove_all(r.staging, ec);
  done_ = true;
  if (!failed.ok()) {
    std::string message = failed.message();
    if (!committed_.empty()) {
      message += " (" + std::to_string(committed_.size()) + " of " + std::to_string(files.size()) +
                 " outputs were already in place, the last " + committed_.back() + ")";
    }
    return Status::Error(message);
  }
  return Status::Ok();
}

std::string OutputTransaction::Describe(const std::string& message) const {
  std::string out = message;
  for (const Root& r : roots_) {
    for (size_t at = out.find(r.staging); at != std::string::npos; at = out.find(r.staging, at)) {
      out.replace(at, r.staging.size(), r.existing);
      at += r.existing.size();
    }
  }
  return out;
}

}  // namespace activecal::app
