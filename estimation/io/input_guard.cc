#include "estimation/io/input_guard.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace activecal {
namespace {

constexpr uint64_t kMiB = 1024 * 1024;

// What a non-regular file is, for the message.
std::string NotRegular(mode_t mode) {
  if (S_ISDIR(mode)) return "is a folder, not a file";
  if (S_ISFIFO(mode)) return "is a FIFO (named pipe), not a regular file";
  if (S_ISCHR(mode)) return "is a character device (such as /dev/zero), not a regular file";
  if (S_ISBLK(mode)) return "is a block device, not a regular file";
  if (S_ISSOCK(mode)) return "is a socket, not a regular file";
  return "is not a regular file";
}

std::string TooLarge(uint64_t size, InputKind kind) {
  return "is " + ByteCount(size) + ", above the " + ByteCount(MaxInputBytes(kind)) + " limit for " +
         (kind == InputKind::kImage ? "an " : "a ") + InputKindName(kind) + " (datasets/FORMAT.md, Limits)";
}

Status CheckStat(const struct stat& st, InputKind kind) {
  if (!S_ISREG(st.st_mode)) return Status::Error(NotRegular(st.st_mode));
  const uint64_t size = static_cast<uint64_t>(st.st_size);
  if (size > MaxInputBytes(kind)) return Status::Error(TooLarge(size, kind));
  return Status::Ok();
}

Status StatError(int error) {
  if (error == ENOENT) return Status::Error("cannot be read: file not found");
  if (error == ENOTDIR) return Status::Error("cannot be read: file not found (a folder on its path is a file)");
  return Status::Error(std::string("cannot be read: ") + std::strerror(error));
}

}  // namespace

const char* InputKindName(InputKind kind) {
  switch (kind) {
    case InputKind::kDataset:
      return "dataset file";
    case InputKind::kScenario:
      return "scenario file";
    case InputKind::kDetections:
      return "detection cache";
    case InputKind::kFlagFile:
      return "flag file";
    case InputKind::kPoseFile:
      return "pose file";
    case InputKind::kCameraFile:
      return "camera file";
    case InputKind::kImage:
      return "image";
    case InputKind::kScratch:
      return "scratch file";
    case InputKind::kBag:
      return "bag";
  }
  return "file";
}

uint64_t MaxInputBytes(InputKind kind) {
  switch (kind) {
    case InputKind::kDataset:
    case InputKind::kDetections:
      return 64 * kMiB;
    case InputKind::kScenario:
    case InputKind::kPoseFile:
      return 16 * kMiB;
    case InputKind::kFlagFile:
    case InputKind::kCameraFile:
    case InputKind::kScratch:
      return 1 * kMiB;
    case InputKind::kImage:
      return 512 * kMiB;
    case InputKind::kBag:
      return 4096 * 1024 * kMiB;  // 4 TiB: a long recording; its reader never holds it whole
  }
  return 1 * kMiB;
}

std::string ByteCount(uint64_t bytes) {
  char buf[64];
  if (bytes < 1024) {
    std::snprintf(buf, sizeof(buf), "%llu bytes", static_cast<unsigned long long>(bytes));
  } else if (bytes < kMiB) {
    std::snprintf(buf, sizeof(buf), "%.1f KiB", bytes / 1024.0);
  } else if (bytes < 1024 * kMiB) {
    if (bytes % kMiB == 0) {
      std::snprintf(buf, sizeof(buf), "%llu MiB", static_cast<unsigned long long>(bytes / kMiB));
    } else {
      std::snprintf(buf, sizeof(buf), "%.1f MiB", bytes / double(kMiB));
    }
  } else {
    std::snprintf(buf, sizeof(buf), "%.1f GiB", bytes / double(1024 * kMiB));
  }
  return buf;
}

StatusOr<uint64_t> CheckInputFile(const std::string& path, InputKind kind) {
  if (path.empty()) return Status::Error("empty path");
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return StatError(errno);
  if (Status s = CheckStat(st, kind); !s.ok()) return s;
  return static_cast<uint64_t>(st.st_size);
}

StatusOr<std::string> ReadInputFile(const std::string& path, InputKind kind) {
  const StatusOr<uint64_t> checked = CheckInputFile(path, kind);
  if (!checked.ok()) return checked.status();
  // O_NONBLOCK: a FIFO put in the file's place since the check would block
  // open() until a writer came; fstat below then refuses it.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return StatError(errno);
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    const int error = errno;
    ::close(fd);
    return StatError(error);
  }
  if (Status s = CheckStat(st, kind); !s.ok()) {
    ::close(fd);
    return s;
  }
  const uint64_t limit = MaxInputBytes(kind);
  std::string bytes;
  bytes.reserve(static_cast<size_t>(st.st_size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof(buf));
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      return Status::Error(std::string("read error: ") + std::strerror(error));
    }
    if (n == 0) break;
    bytes.append(buf, static_cast<size_t>(n));
    // The file grew since fstat, or reports a size it does not have (/proc).
    if (bytes.size() > limit) {
      ::close(fd);
      return Status::Error("holds more than the " + ByteCount(limit) + " limit for " +
                           (kind == InputKind::kImage ? "an " : "a ") + InputKindName(kind) +
                           " (datasets/FORMAT.md, Limits)");
    }
  }
  ::close(fd);
  if (kind != InputKind::kImage) NormalizeInputText(&bytes);
  return bytes;
}

namespace {

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// The value of the 4 hex digits at text[at], or -1.
int Hex4(const std::string& text, size_t at) {
  if (at + 4 > text.size()) return -1;
  int v = 0;
  for (size_t i = 0; i < 4; ++i) {
    const int d = HexDigit(text[at + i]);
    if (d < 0) return -1;
    v = v * 16 + d;
  }
  return v;
}

}  // namespace

void NormalizeInputText(std::string* text) {
  std::string& t = *text;
  // A UTF-8 byte-order mark: YAML 1.2 and RFC 8259 let a reader ignore it;
  // left in, it is part of the first key or number.
  if (t.size() >= 3 && t.compare(0, 3, "\xEF\xBB\xBF") == 0) t.erase(0, 3);
  // Line breaks: CR LF and a lone CR (old Mac editors, some exporters) are
  // line breaks in YAML, JSON and plain text alike; as LF every reader
  // counts the same lines.
  if (t.find('\r') != std::string::npos) {
    std::string out;
    out.reserve(t.size());
    for (size_t i = 0; i < t.size(); ++i) {
      if (t[i] != '\r') {
        out.push_back(t[i]);
      } else if (i + 1 >= t.size() || t[i + 1] != '\n') {
        out.push_back('\n');
      }
    }
    t.swap(out);
  }
  // JSON's UTF-16 surrogate pairs (\ud83d\ude00: what Python's json.dumps
  // writes for a character beyond the BMP) as the one 8-digit escape YAML
  // has for it (\U0001f600); yaml-cpp refuses each half on its own. Only in
  // a JSON document (its first character { or [), where a backslash is an
  // escape wherever it appears; an unpaired half stays, and is refused.
  const size_t first = t.find_first_not_of(" \t\n");
  if (first == std::string::npos || (t[first] != '{' && t[first] != '[') || t.find("\\u") == std::string::npos) {
    return;
  }
  std::string out;
  out.reserve(t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] != '\\') {
      out.push_back(t[i]);
      continue;
    }
    if (i + 1 < t.size() && t[i + 1] == 'u') {
      const int high = Hex4(t, i + 2);
      if (high >= 0xD800 && high <= 0xDBFF && i + 7 < t.size() && t[i + 6] == '\\' && t[i + 7] == 'u') {
        const int low = Hex4(t, i + 8);
        if (low >= 0xDC00 && low <= 0xDFFF) {
          const unsigned code = 0x10000u + ((static_cast<unsigned>(high) - 0xD800u) << 10) +
                                (static_cast<unsigned>(low) - 0xDC00u);
          char buf[16];
          std::snprintf(buf, sizeof(buf), "\\U%08x", code);
          out += buf;
          i += 11;
          continue;
        }
      }
    }
    // Any other escape: the backslash and the character it escapes.
    out.push_back(t[i]);
    if (i + 1 < t.size()) out.push_back(t[++i]);
  }
  t.swap(out);
}

bool SameFile(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

Status CheckNesting(const std::string& text, int max_depth) {
  int brackets = 0, elements = 0, deepest = 0;
  char quote = 0;
  size_t line_start = 0;
  bool at_line_start = true;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      at_line_start = true;
      line_start = i + 1;
      if (quote != 0 && quote != '"') quote = 0;  // a YAML plain scalar's quote ends with its line
      continue;
    }
    if (at_line_start && c != ' ') {
      at_line_start = false;
      deepest = std::max(deepest, static_cast<int>((i - line_start) / 2));
    }
    if (quote != 0) {
      if (c == '\\' && quote == '"') {
        ++i;
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    switch (c) {
      case '"':
      case '\'':
        quote = c;
        break;
      case '[':
      case '{':
        ++brackets;
        break;
      case ']':
      case '}':
        brackets = std::max(0, brackets - 1);
        break;
      case '<':
        if (i + 1 < text.size() && text[i + 1] == '/') {
          elements = std::max(0, elements - 1);
        } else if (i + 1 < text.size() && text[i + 1] != '?' && text[i + 1] != '!') {
          const size_t end = text.find('>', i);
          if (end != std::string::npos && text[end - 1] != '/') ++elements;
        }
        break;
      default:
        break;
    }
    deepest = std::max({deepest, brackets, elements});
    if (deepest > max_depth) break;
  }
  if (deepest > max_depth) {
    return Status::Error("nested deeper than " + std::to_string(max_depth) + " levels");
  }
  return Status::Ok();
}

Status CheckNoNulBytes(const std::string& text) {
  const size_t at = text.find('\0');
  if (at == std::string::npos) return Status::Ok();
  return Status::Error("holds a NUL byte at offset " + std::to_string(at) + ": not a text file");
}

}  // namespace activecal
