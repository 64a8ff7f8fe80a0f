// The exported tf command lines as a user pastes them into a shell: bash
// parses them (bash -n), and run with ros2 and rosrun replaced by functions
// that print their arguments, they pass the frame names and numbers as the
// arguments they are and run nothing else. Hostile frame names are refused
// by the name check (ValidFrameName) before any export; the quoting keeps
// even those inert, which the second test shows on the lines themselves.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/dataset/dataset.h"
#include "estimation/refine/exports.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

struct Shell {
  int exit_code = -1;
  std::vector<std::string> arguments;  // one per line printed by the stubs
  bool canary = false;                 // whether a planted command ran
};

// Runs `line` in bash with ros2/rosrun stubbed; `check_only` runs bash -n.
Shell RunLine(const std::string& line, bool check_only) {
  const fs::path dir = fs::temp_directory_path() / ("activecal_shell_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path script = dir / "line.sh", out = dir / "out", canary = dir / "canary";
  {
    std::ofstream s(script);
    s << "cd '" << dir.string() << "'\n"
      << "ros2() { printf '%s\\n' \"$@\"; }\nrosrun() { printf '%s\\n' \"$@\"; }\n"
      << line << "\n";
  }
  const std::string command = std::string("bash ") + (check_only ? "-n " : "") + "'" + script.string() + "' >'" +
                              out.string() + "' 2>&1";
  Shell r;
  const int status = std::system(command.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(out);
  for (std::string a; std::getline(in, a);) r.arguments.push_back(a);
  r.canary = fs::exists(canary);
  fs::remove_all(dir);
  return r;
}

ExportedTransform Transform(const std::string& parent, const std::string& child) {
  ExportedTransform t;
  t.name = "hand_eye";
  t.parent = parent;
  t.child = child;
  t.parent_from_child = Rigid3d(Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2).normalized(), Eigen::Vector3d(0.1, -2e-3, 1.5));
  return t;
}

TEST(ExportsShell, ValidNamesParseAndPassAsArguments) {
  for (const auto& [parent, child] : std::vector<std::pair<std::string, std::string>>{
           {"tool0", "camera_optical_frame"}, {"/robot/flange", "cam_1/optical"}, {"_a", "B9_"}}) {
    ASSERT_TRUE(ValidFrameName(parent) && ValidFrameName(child));
    const ExportedTransform t = Transform(parent, child);
    for (const bool ros2 : {true, false}) {
      const std::string line = ros2 ? Ros2StaticTransformLine(t) : Ros1StaticTransformLine(t);
      EXPECT_EQ(RunLine(line, true).exit_code, 0) << line;
      const Shell run = RunLine(line, false);
      ASSERT_EQ(run.exit_code, 0) << line;
      // ros2 run tf2_ros static_transform_publisher --x X ... --frame-id P
      // --child-frame-id C; rosrun tf2_ros static_transform_publisher X Y Z
      // QX QY QZ QW P C: every word one argument, the names whole.
      const std::vector<std::string>& a = run.arguments;
      ASSERT_EQ(a.size(), ros2 ? 21u : 11u) << line;
      EXPECT_EQ(a[ros2 ? 18 : 9], parent) << line;
      EXPECT_EQ(a[ros2 ? 20 : 10], child) << line;
      if (ros2) {
        EXPECT_EQ(a[17], "--frame-id");
      }
      EXPECT_FALSE(run.canary);
    }
  }
}

TEST(ExportsShell, HostileNamesAreRefusedAndInertEvenIfNot) {
  const std::vector<std::string> hostile = {
      "a; touch canary",  "$(touch canary)", "`touch canary`", "a' ; touch canary; echo '", "a\ntouch canary",
      "a b",              "",                "a\"b",           "-rf",                       "caf\xc3\xa9",
      "a|touch canary",   "a&&touch canary", "${IFS}touch${IFS}canary"};
  for (const std::string& name : hostile) {
    EXPECT_FALSE(ValidFrameName(name)) << name;
    const ExportedTransform t = Transform(name, "camera_optical_frame");
    for (const std::string& line : {Ros2StaticTransformLine(t), Ros1StaticTransformLine(t)}) {
      EXPECT_EQ(RunLine(line, true).exit_code, 0) << line;
      const Shell run = RunLine(line, false);
      EXPECT_FALSE(run.canary) << "ran a command: " << line;
      EXPECT_EQ(run.exit_code, 0) << line;
    }
  }
}

}  // namespace
}  // namespace activecal
