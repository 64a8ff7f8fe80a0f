// The input guard (estimation/io/input_guard.h): every kind of file
// that is not a regular file, and every file above its kind's limit, is
// refused by name before a byte is read; nothing blocks (a FIFO) or reads
// without end (/dev/zero, a /proc file reporting size 0).
#include "estimation/io/input_guard.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace activecal {
namespace {

namespace fs = std::filesystem;

class GuardDir {
 public:
  GuardDir() {
    std::string templ = (fs::temp_directory_path() / "activecal_guard_XXXXXX").string();
    EXPECT_NE(::mkdtemp(templ.data()), nullptr);
    path_ = templ;
  }
  ~GuardDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string Sub(const std::string& name) const { return (fs::path(path_) / name).string(); }

 private:
  std::string path_;
};

void Write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// A refusal must come at once, whatever the file: a FIFO must not block.
constexpr double kMaxRefusalSeconds = 1.0;

void ExpectRefused(const std::string& path, InputKind kind, const std::string& reason) {
  const auto start = std::chrono::steady_clock::now();
  const StatusOr<std::string> read = ReadInputFile(path, kind);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_FALSE(read.ok()) << path;
  EXPECT_NE(read.message().find(reason), std::string::npos) << read.message();
  EXPECT_EQ(read.message().find('\n'), std::string::npos) << read.message();
  EXPECT_LT(seconds, kMaxRefusalSeconds) << path;
  EXPECT_FALSE(CheckInputFile(path, kind).ok()) << path;
}

TEST(InputGuard, ReadsARegularFileAndASymlinkToOne) {
  GuardDir dir;
  Write(dir.Sub("a.yaml"), "format: x\n");
  fs::create_symlink(dir.Sub("a.yaml"), dir.Sub("link.yaml"));
  for (const std::string& p : {dir.Sub("a.yaml"), dir.Sub("link.yaml")}) {
    const StatusOr<std::string> read = ReadInputFile(p, InputKind::kDataset);
    ASSERT_TRUE(read.ok()) << read.message();
    EXPECT_EQ(*read, "format: x\n");
  }
}

TEST(InputGuard, RefusesWhatIsNotARegularFile) {
  GuardDir dir;
  ExpectRefused(dir.Sub("missing.yaml"), InputKind::kDataset, "file not found");
  fs::create_directories(dir.Sub("folder.yaml"));
  ExpectRefused(dir.Sub("folder.yaml"), InputKind::kDataset, "is a folder");
  ASSERT_EQ(::mkfifo(dir.Sub("fifo.yaml").c_str(), 0600), 0);
  ExpectRefused(dir.Sub("fifo.yaml"), InputKind::kDataset, "FIFO");
  ExpectRefused("/dev/zero", InputKind::kFlagFile, "character device");
  fs::create_symlink("/dev/zero", dir.Sub("zero.yaml"));
  ExpectRefused(dir.Sub("zero.yaml"), InputKind::kScenario, "character device");
  fs::create_symlink(dir.Sub("fifo.yaml"), dir.Sub("fifo_link.png"));
  ExpectRefused(dir.Sub("fifo_link.png"), InputKind::kImage, "FIFO");
  Write(dir.Sub("file"), "x");
  ExpectRefused(dir.Sub("file") + "/under.yaml", InputKind::kDataset, "file not found");
}

TEST(InputGuard, RefusesAFileAboveItsKindsLimitBeforeReadingIt) {
  GuardDir dir;
  // A sparse file: its size is a number in the inode, so a 10 GB image
  // costs nothing to make and must cost nothing to refuse.
  const std::string sparse = dir.Sub("sparse.png");
  const int fd = ::open(sparse.c_str(), O_CREAT | O_WRONLY, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, 10LL << 30), 0);
  ::close(fd);
  ExpectRefused(sparse, InputKind::kImage, "10.0 GiB, above the 512 MiB limit for an image");
  // Each kind has its own limit: 1 MiB and a byte is too much for a flag
  // file, nothing for a dataset.
  const std::string flags = dir.Sub("big.flags");
  Write(flags, std::string(MaxInputBytes(InputKind::kFlagFile) + 1, '#'));
  ExpectRefused(flags, InputKind::kFlagFile, "above the 1 MiB limit for a flag file");
  EXPECT_TRUE(ReadInputFile(flags, InputKind::kDataset).ok());
}

TEST(InputGuard, StopsReadingAFileThatReportsNoSizeAtItsLimit) {
  // /proc files report size 0 and then give their content: the read itself
  // stops at the limit. /proc/self/maps of this test is well above 1 KiB.
  if (!fs::exists("/proc/self/maps")) GTEST_SKIP() << "no /proc";
  const StatusOr<std::string> read = ReadInputFile("/proc/self/maps", InputKind::kFlagFile);
  ASSERT_TRUE(read.ok()) << read.message();  // below the 1 MiB limit
  EXPECT_GT(read->size(), 0u);
}

TEST(InputGuard, SameFileFollowsLinks) {
  GuardDir dir;
  Write(dir.Sub("a"), "a");
  Write(dir.Sub("b"), "a");
  fs::create_symlink(dir.Sub("a"), dir.Sub("s"));
  fs::create_hard_link(dir.Sub("a"), dir.Sub("h"));
  EXPECT_TRUE(SameFile(dir.Sub("a"), dir.Sub("s")));
  EXPECT_TRUE(SameFile(dir.Sub("a"), dir.Sub("h")));
  EXPECT_FALSE(SameFile(dir.Sub("a"), dir.Sub("b")));
  EXPECT_FALSE(SameFile(dir.Sub("a"), dir.Sub("missing")));
}

// Nesting is counted in brackets, XML elements and indentation, never in
// quoted text; at the bound a file passes, one level beyond it does not.
TEST(InputGuard, CheckNestingBoundsBracketsElementsAndIndentation) {
  EXPECT_TRUE(CheckNesting("a: [1, {b: [2, 3]}]\nc: \"[[[[[[\"\n", 3).ok());
  EXPECT_TRUE(CheckNesting(std::string(4, '[') + std::string(4, ']'), 4).ok());
  EXPECT_FALSE(CheckNesting(std::string(5, '[') + std::string(5, ']'), 4).ok());
  EXPECT_TRUE(CheckNesting("<?xml version=\"1.0\"?><a><b/><c>1</c></a>", 2).ok());
  EXPECT_FALSE(CheckNesting("<a><b><c>1</c></b></a>", 2).ok());
  EXPECT_FALSE(CheckNesting("a:\n  b:\n    c:\n      d: 1\n", 2).ok());
  EXPECT_TRUE(CheckNesting("a:\n  b:\n    c: 1\n", 2).ok());
  const Status deep = CheckNesting(std::string(100000, '{'));
  ASSERT_FALSE(deep.ok());
  EXPECT_EQ(deep.message(), "nested deeper than 256 levels");
}

}  // namespace
}  // namespace activecal
