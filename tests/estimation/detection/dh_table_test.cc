// DH tables as the importer reads them (estimation/detection/folder_import.h
// ReadDhTable): a standard table is the dataset's arm_dh (the paper's eq.
// 7); a modified (Craig) one becomes a URDF chain whose forward kinematics
// are Craig's product T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i)
// TransZ(d_i) to 1e-12 at random joint angles; a bad convention is refused
// by key.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "estimation/detection/folder_import.h"
#include "kinematics/frame_chain.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

constexpr double kExact = 1e-12;

std::string WriteTable(const std::string& name, const std::string& text) {
  const std::string path = (fs::temp_directory_path() / (name + std::to_string(::getpid()) + ".yaml")).string();
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return path;
}

Eigen::Matrix4d RotX(double a) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return m;
}
Eigen::Matrix4d RotZ(double a) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return m;
}
Eigen::Matrix4d Trans(double x, double y, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 3) = Eigen::Vector3d(x, y, z);
  return m;
}

const double kRows[4][4] = {{0.0, 0.0, 0.333, 0.0}, {0.0, -M_PI / 2, 0.0, 0.1}, {0.316, M_PI / 2, 0.0, 0.0},
                            {0.0825, M_PI / 2, 0.384, -0.2}};  // a, alpha, d, theta_offset

std::string Table(const char* convention) {
  std::string t = std::string("convention: ") + convention + "\narm_dh:\n";
  for (const auto& r : kRows) {
    char line[160];
    std::snprintf(line, sizeof(line), "  - {a: %.17g, alpha: %.17g, d: %.17g, theta_offset: %.17g}\n", r[0], r[1],
                  r[2], r[3]);
    t += line;
  }
  return t;
}

TEST(DhTable, ModifiedIsCraigsProductAndStandardThePapers) {
  const auto modified = ReadDhTable(WriteTable("activecal_dh_modified", Table("modified")));
  ASSERT_TRUE(modified.ok()) << modified.message();
  EXPECT_TRUE(modified->arm.is_urdf());
  EXPECT_FALSE(modified->urdf_xml.empty());
  const auto standard = ReadDhTable(WriteTable("activecal_dh_standard", Table("standard")));
  ASSERT_TRUE(standard.ok()) << standard.message();
  EXPECT_FALSE(standard->arm.is_urdf());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q(4);
    for (int i = 0; i < 4; ++i) q[i] = u(rng);
    Eigen::Matrix4d craig = Eigen::Matrix4d::Identity(), paper = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 4; ++i) {
      const double a = kRows[i][0], alpha = kRows[i][1], d = kRows[i][2], theta = q[i] + kRows[i][3];
      craig = craig * RotX(alpha) * Trans(a, 0, 0) * RotZ(theta) * Trans(0, 0, d);
      paper = paper * RotZ(theta) * Trans(0, 0, d) * Trans(a, 0, 0) * RotX(alpha);
    }
    RobotModel m;
    m.base = BaseType::kSpatial;
    m.arm = modified->arm;
    EXPECT_LT((BaseFromHand(m, q).Matrix() - craig).cwiseAbs().maxCoeff(), kExact) << trial;
    m.arm = standard->arm;
    EXPECT_LT((BaseFromHand(m, q).Matrix() - paper).cwiseAbs().maxCoeff(), kExact) << trial;
  }
  const auto bad = ReadDhTable(WriteTable("activecal_dh_bad", Table("craig")));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("convention: expected standard"), std::string::npos) << bad.message();
}

}  // namespace
}  // namespace activecal
