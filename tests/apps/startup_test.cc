// What every program loads before it runs a line: OpenCV's imgcodecs (with
// GDAL, GDCM and about 120 more libraries, 0.14 s at every start) must not be
// among them; it is loaded with the first image (image_codec.h).
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

// The dynamic loader's list of a program's libraries, as ldd prints it
// (LD_TRACE_LOADED_OBJECTS: glibc's loader lists and exits, running nothing).
std::string LoadedAtStart(const std::string& program) {
  const std::string command = "LD_TRACE_LOADED_OBJECTS=1 " + Quote(BinDir() + "/" + program) + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return "";
  std::string out;
  char buffer[4096];
  while (const size_t n = std::fread(buffer, 1, sizeof(buffer), pipe)) out.append(buffer, n);
  ::pclose(pipe);
  return out;
}

class Startup : public ::testing::TestWithParam<const char*> {};

TEST_P(Startup, NoImageCodecsLinked) {
  const std::string libraries = LoadedAtStart(GetParam());
  ASSERT_NE(libraries.find("libopencv_core"), std::string::npos) << "no loader listing:\n" << libraries;
  EXPECT_EQ(libraries.find("libopencv_imgcodecs"), std::string::npos) << libraries;
  EXPECT_EQ(libraries.find("libgdal"), std::string::npos) << libraries;
}

INSTANTIATE_TEST_SUITE_P(Programs, Startup,
                         ::testing::Values("activecal_calibrate", "activecal_check", "activecal_experiment",
                                           "activecal_import", "activecal_plan", "activecal_simulate"));

}  // namespace
}  // namespace activecal::apptest
