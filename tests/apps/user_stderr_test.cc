// The programs' lines reach the user's stderr while image decoding has fd 2
// on /dev/null (apps/common/user_stderr.h). Each case runs in a child
// process (a death test), since it rebinds std::cerr and moves fd 2.
#include "apps/common/user_stderr.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "estimation/detection/image_file.h"
#include "tests/apps/app_runner.h"

namespace activecal::app {
namespace {

constexpr int kLines = 40;  // lines written while another thread decodes

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// In the child: fd 2 on `path`, as a user's `2>path` would set it.
void StderrTo(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0 || ::dup2(fd, 2) < 0) _exit(3);
  ::close(fd);
}

int CountLines(const std::string& text, const std::string& line) {
  int n = 0;
  for (size_t at = text.find(line); at != std::string::npos; at = text.find(line, at + line.size())) ++n;
  return n;
}

TEST(UserStderrDeathTest, LinesGetThroughWhileFd2IsSilenced) {
  apptest::TempDir tmp("activecal_user_stderr");
  const std::string path = tmp.Sub("stderr.txt");
  EXPECT_EXIT(
      {
        StderrTo(path);
        BindUserStderr();
        // What the decoder does: fd 2 on /dev/null for a while.
        const int saved = ::dup(2);
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 2);
        std::cerr << "through cerr" << std::endl;
        WriteUserStderr(std::string("through the writer\n"));
        ::dup2(saved, 2);
        // The duplicate is not passed on to child processes.
        const bool cloexec = (::fcntl(UserStderrFd(), F_GETFD) & FD_CLOEXEC) != 0;
        _exit(UserStderrFd() != 2 && cloexec ? 0 : 4);
      },
      ::testing::ExitedWithCode(0), "");
  const std::string text = ReadAll(path);
  EXPECT_EQ(CountLines(text, "through cerr\n"), 1) << text;
  EXPECT_EQ(CountLines(text, "through the writer\n"), 1) << text;
}

// The failure this guards against, end to end: one thread decodes images
// (DecodeGreyImage silences fd 2 for each), another writes lines; every line
// must arrive.
TEST(UserStderrDeathTest, NoLineLostBesideADecodingThread) {
  apptest::TempDir tmp("activecal_user_stderr");
  const std::string path = tmp.Sub("stderr.txt");
  cv::Mat noise(1200, 1600, CV_8UC1);
  cv::randu(noise, 0, 255);  // incompressible: each decode takes a while
  std::vector<uchar> png;
  ASSERT_TRUE(cv::imencode(".png", noise, png));
  const std::string bytes(png.begin(), png.end());
  EXPECT_EXIT(
      {
        StderrTo(path);
        BindUserStderr();
        std::atomic<bool> done{false};
        std::thread decoder([&] {
          while (!done.load()) {
            if (!DecodeGreyImage(bytes).ok()) _exit(5);
          }
        });
        for (int i = 0; i < kLines; ++i) {
          std::cerr << "line " << i << std::endl;
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        done = true;
        decoder.join();
        _exit(0);
      },
      ::testing::ExitedWithCode(0), "");
  const std::string text = ReadAll(path);
  for (int i = 0; i < kLines; ++i) {
    EXPECT_EQ(CountLines(text, "line " + std::to_string(i) + "\n"), 1) << "line " << i << " lost:\n" << text;
  }
}

}  // namespace
}  // namespace activecal::app
