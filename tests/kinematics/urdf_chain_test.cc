// Tests for kinematics/urdf_chain.h: URDF chains read with urdfdom against
// the DH tables they describe (the corridor scenario's 5-joint arm and a
// 6-joint UR5-like arm, datasets/robots/*.urdf, and random DH tables through
// UrdfFromDh) to 1e-12, against orocos-kdl's forward kinematics of the same
// URDF, on Ceres Jets against finite differences, and the parser's refusals.
#include "kinematics/urdf_chain.h"

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <ceres/jet.h>
#include <gtest/gtest.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include "kinematics/dh_arm.h"
#include "kinematics/frame_chain.h"

namespace activecal {
namespace {

// Round-off of a product of a dozen transforms with metre-sized links.
constexpr double kTight = 1e-12;
// A Jet derivative against a central finite difference.
constexpr double kDerivativeTol = 1e-7;
constexpr int kPostures = 1000;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

DhJoint Row(double a, double alpha, double d, double theta_offset, double lo, double hi) {
  DhJoint j;
  j.a = a;
  j.alpha = alpha;
  j.d = d;
  j.theta_offset = theta_offset;
  j.min_angle = lo;
  j.max_angle = hi;
  return j;
}

// datasets/scenarios/corridor.yaml's arm_dh and base_from_arm.
std::vector<DhJoint> CorridorRows() {
  return {Row(0.0, M_PI / 2, 0.35, 0.0, -3.14, 3.14), Row(0.30, 0.0, 0.0, 0.0, -0.3, 2.2),
          Row(0.25, 0.0, 0.0, 0.0, -2.4, 2.4), Row(0.0, M_PI / 2, 0.0, M_PI / 2, -2.0, 2.0),
          Row(0.0, 0.0, 0.12, 0.0, -3.14, 3.14)};
}
const Rigid3d kCorridorBaseFromArm(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.10, 0.0, 0.40));

// The UR5's standard DH table (datasets/robots/six_joint_arm.urdf).
std::vector<DhJoint> SixJointRows() {
  const double l = 2 * M_PI;
  return {Row(0.0, M_PI / 2, 0.089159, 0.0, -l, l), Row(-0.425, 0.0, 0.0, 0.0, -l, l),
          Row(-0.39225, 0.0, 0.0, 0.0, -M_PI, M_PI), Row(0.0, M_PI / 2, 0.10915, 0.0, -l, l),
          Row(0.0, -M_PI / 2, 0.09465, 0.0, -l, l), Row(0.0, 0.0, 0.0823, 0.0, -l, l)};
}

UrdfChain Parse(const std::string& xml, const std::string& base, const std::string& tip) {
  auto chain = ParseUrdfChain(xml, base, tip);
  EXPECT_TRUE(chain.ok()) << chain.message();
  return chain.ok() ? *chain : UrdfChain();
}

Eigen::VectorXd RandomPosture(const DhArm& arm, std::mt19937& rng) {
  Eigen::VectorXd q(arm.num_joints());
  for (int i = 0; i < q.size(); ++i) {
    const DhJoint& j = arm.joints()[i];
    std::uniform_real_distribution<double> u(j.HasLimits() ? j.min_angle : -M_PI, j.HasLimits() ? j.max_angle : M_PI);
    q[i] = u(rng);
  }
  return q;
}

double MaxEntryDifference(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) { return (a - b).cwiseAbs().maxCoeff(); }

// The largest entry difference between the two arms' forward kinematics
// over many postures.
double CompareForwardKinematics(const DhArm& dh, const DhArm& urdf, const Rigid3d& prefix = Rigid3d()) {
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int t = 0; t < kPostures; ++t) {
    const Eigen::VectorXd q = RandomPosture(dh, rng);
    const Eigen::Matrix4d a = prefix.Matrix() * dh.ArmFromHandMatrix<double>(q.data());
    const Eigen::Matrix4d b = urdf.ArmFromHandMatrix<double>(q.data());
    worst = std::max(worst, MaxEntryDifference(a, b));
  }
  return worst;
}

TEST(UrdfChain, CorridorArmMatchesItsDhTable) {
  const std::string xml = ReadFile(ACTIVECAL_SOURCE_DIR "/datasets/robots/corridor_arm.urdf");
  const DhArm dh(CorridorRows());
  const DhArm arm(std::make_shared<const UrdfChain>(Parse(xml, "arm_base", "hand")));
  ASSERT_EQ(arm.num_joints(), 5);
  const double worst = CompareForwardKinematics(dh, arm);
  std::printf("corridor arm, URDF arm_base -> hand against the DH table, %d postures: largest entry difference %.3g\n",
              kPostures, worst);
  EXPECT_LT(worst, kTight);
  // From the mobile base: the fixed joint arm_mount is base_from_arm.
  const DhArm from_base(std::make_shared<const UrdfChain>(Parse(xml, "base_link", "hand")));
  EXPECT_LT(CompareForwardKinematics(dh, from_base, kCorridorBaseFromArm), kTight);
  // Names and limits come from the URDF.
  EXPECT_EQ(arm.urdf()->JointNames(),
            (std::vector<std::string>{"shoulder_yaw", "shoulder_pitch", "elbow", "wrist_pitch", "wrist_roll"}));
  EXPECT_DOUBLE_EQ(arm.joints()[1].min_angle, -0.3);
  EXPECT_DOUBLE_EQ(arm.joints()[1].max_angle, 2.2);
}

TEST(UrdfChain, SixJointArmMatchesItsDhTable) {
  const std::string xml = ReadFile(ACTIVECAL_SOURCE_DIR "/datasets/robots/six_joint_arm.urdf");
  const DhArm dh(SixJointRows());
  const DhArm arm(std::make_shared<const UrdfChain>(Parse(xml, "base_link", "tool0")));
  ASSERT_EQ(arm.num_joints(), 6);
  const double worst = CompareForwardKinematics(dh, arm);
  std::printf("6-joint arm, URDF base_link -> tool0 against the DH table, %d postures: largest entry difference %.3g\n",
              kPostures, worst);
  EXPECT_LT(worst, kTight);
}

// Random DH tables, theta offsets and limits included, written as URDF by
// UrdfFromDh and read back.
TEST(UrdfChain, UrdfFromDhReproducesRandomTables) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int table = 0; table < 50; ++table) {
    std::vector<DhJoint> rows;
    const int n = 3 + table % 5;
    for (int i = 0; i < n; ++i) {
      rows.push_back(Row(0.5 * u(rng), M_PI * u(rng), 0.5 * u(rng), M_PI * u(rng), -2.5 - u(rng), 2.5 + u(rng)));
    }
    const DhArm dh(rows);
    const DhArm arm(std::make_shared<const UrdfChain>(Parse(UrdfFromDh(rows, "base", "tip"), "base", "tip")));
    ASSERT_EQ(arm.num_joints(), n);
    worst = std::max(worst, CompareForwardKinematics(dh, arm));
    for (int i = 0; i < n; ++i) {
      EXPECT_DOUBLE_EQ(arm.joints()[i].min_angle, rows[i].min_angle);
      EXPECT_DOUBLE_EQ(arm.joints()[i].max_angle, rows[i].max_angle);
    }
  }
  std::printf("50 random DH tables through UrdfFromDh: largest entry difference %.3g\n", worst);
  EXPECT_LT(worst, kTight);
}

// orocos-kdl's forward kinematics of the same URDF (a chain built from
// urdfdom's joints: each segment's joint at its origin, in the parent frame).
KDL::Chain KdlChain(const urdf::ModelInterface& model, const std::string& base, const std::string& tip) {
  std::vector<urdf::JointConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr l = model.getLink(tip); l->name != base; l = model.getLink(l->parent_joint->parent_link_name)) {
    path.push_back(l->parent_joint);
  }
  KDL::Chain chain;
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    const urdf::Joint& j = **it;
    const urdf::Pose& o = j.parent_to_joint_origin_transform;
    const KDL::Frame origin(KDL::Rotation::Quaternion(o.rotation.x, o.rotation.y, o.rotation.z, o.rotation.w),
                            KDL::Vector(o.position.x, o.position.y, o.position.z));
    if (j.type == urdf::Joint::FIXED) {
      chain.addSegment(KDL::Segment(j.child_link_name, KDL::Joint(j.name, KDL::Joint::None), origin));
      continue;
    }
    const KDL::Vector axis = origin.M * KDL::Vector(j.axis.x, j.axis.y, j.axis.z);
    const KDL::Joint::JointType type = j.type == urdf::Joint::PRISMATIC ? KDL::Joint::TransAxis : KDL::Joint::RotAxis;
    chain.addSegment(KDL::Segment(j.child_link_name, KDL::Joint(j.name, origin.p, axis, type), origin));
  }
  return chain;
}

TEST(UrdfChain, AgreesWithOrocosKdl) {
  for (const auto& [file, base, tip] : {std::tuple<const char*, const char*, const char*>{"corridor_arm.urdf", "base_link", "hand"},
                                        {"six_joint_arm.urdf", "base_link", "tool0"}}) {
    const std::string xml = ReadFile(std::string(ACTIVECAL_SOURCE_DIR "/datasets/robots/") + file);
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
    ASSERT_TRUE(model);
    const KDL::Chain kdl = KdlChain(*model, base, tip);
    const UrdfChain ours = Parse(xml, base, tip);
    ASSERT_EQ(static_cast<int>(kdl.getNrOfJoints()), ours.num_joints());
    KDL::ChainFkSolverPos_recursive solver(kdl);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-M_PI, M_PI);
    double worst = 0.0;
    for (int t = 0; t < kPostures; ++t) {
      KDL::JntArray q(kdl.getNrOfJoints());
      Eigen::VectorXd qe(ours.num_joints());
      for (int i = 0; i < qe.size(); ++i) q(i) = qe[i] = u(rng);
      KDL::Frame f;
      ASSERT_GE(solver.JntToCart(q, f), 0);
      Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) m(r, c) = f.M(r, c);
        m(r, 3) = f.p(r);
      }
      worst = std::max(worst, MaxEntryDifference(m, ours.ArmFromHandMatrix<double>(qe.data())));
    }
    std::printf("%s against orocos-kdl, %d postures: largest entry difference %.3g\n", file, kPostures, worst);
    EXPECT_LT(worst, kTight);
  }
}

// A prismatic joint and a tilted axis, against a hand-made product.
TEST(UrdfChain, PrismaticAndTiltedAxes) {
  const std::string xml = R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
      <origin xyz="0.1 0.2 0.3" rpy="0.1 0.2 0.3"/><axis xyz="0 1 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <joint name="turn" type="continuous"><parent link="b"/><child link="c"/>
      <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="1 0 1"/></joint></robot>)";
  const UrdfChain chain = Parse(xml, "a", "c");
  ASSERT_EQ(chain.num_joints(), 2);
  EXPECT_TRUE(chain.joints()[0].has_limits);
  EXPECT_FALSE(chain.joints()[1].has_limits);
  const double q[2] = {0.37, -1.1};
  const Eigen::Vector3d axis1 = Eigen::Vector3d(0, 1, 1).normalized(), axis2 = Eigen::Vector3d(1, 0, 1).normalized();
  const Eigen::Matrix3d r0 = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX())).toRotationMatrix();
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.linear() = r0;
  expected.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  expected = expected * Eigen::Translation3d(q[0] * axis1) * Eigen::Translation3d(0, 0, 0.5) * Eigen::AngleAxisd(q[1], axis2);
  EXPECT_LT(MaxEntryDifference(expected.matrix(), chain.ArmFromHandMatrix<double>(q)), kTight);
}

// The templated evaluation on Jets: its derivatives against central
// differences, with joint offsets.
TEST(UrdfChain, JetDerivativesMatchFiniteDifferences) {
  const UrdfChain chain = Parse(ReadFile(ACTIVECAL_SOURCE_DIR "/datasets/robots/six_joint_arm.urdf"), "base_link", "tool0");
  using Jet = ceres::Jet<double, 12>;
  const double q0[6] = {0.3, -1.2, 0.8, 0.4, -0.6, 1.7};
  const double o0[6] = {0.01, -0.02, 0.03, 0.0, 0.01, -0.01};
  Jet q[6], o[6];
  for (int i = 0; i < 6; ++i) {
    q[i] = Jet(q0[i], i);
    o[i] = Jet(o0[i], 6 + i);
  }
  const Eigen::Matrix<Jet, 4, 4> m = chain.ArmFromHandMatrix(q, o);
  const double h = 1e-6;
  for (int k = 0; k < 12; ++k) {
    double qp[6], qm[6], op[6], om[6];
    for (int i = 0; i < 6; ++i) {
      qp[i] = qm[i] = q0[i];
      op[i] = om[i] = o0[i];
    }
    if (k < 6) {
      qp[k] += h;
      qm[k] -= h;
    } else {
      op[k - 6] += h;
      om[k - 6] -= h;
    }
    const Eigen::Matrix4d d = (chain.ArmFromHandMatrix<double>(qp, op) - chain.ArmFromHandMatrix<double>(qm, om)) / (2 * h);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) EXPECT_NEAR(m(r, c).v[k], d(r, c), kDerivativeTol) << "entry " << r << c << " d/d" << k;
  }
}

// UrdfRpy and UrdfOriginAttributes read back through urdfdom to 1e-12,
// near pitch = +-90 degrees too.
TEST(UrdfChain, OriginAttributesReadBackThroughUrdfdom) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int t = 0; t < 500; ++t) {
    Eigen::Vector3d w(u(rng), u(rng), u(rng));
    w = w.normalized() * M_PI * std::abs(u(rng));
    Rigid3d pose = Rigid3d::FromAngleAxis(w, Eigen::Vector3d(u(rng), u(rng), u(rng)));
    if (t % 5 == 0) {  // near gimbal lock: pitch within 1e-7 of +-90 degrees
      const double pitch = (t % 10 == 0 ? 1 : -1) * (M_PI / 2 - 1e-7 * std::abs(u(rng)));
      pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitZ()) *
                                         Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                         Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitX()));
    }
    const std::string xml = "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"fixed\">"
                            "<parent link=\"a\"/><child link=\"b\"/><origin " + UrdfOriginAttributes(pose) +
                            "/></joint></robot>";
    const UrdfChain chain = Parse(xml, "a", "b");
    worst = std::max(worst, MaxEntryDifference(chain.last_from_tip().Matrix(), pose.Matrix()));
  }
  std::printf("500 poses through URDF origin attributes and urdfdom: largest entry difference %.3g\n", worst);
  EXPECT_LT(worst, kTight);
}

TEST(UrdfChain, RefusesWhatItCannotUse) {
  const std::string six = ReadFile(ACTIVECAL_SOURCE_DIR "/datasets/robots/six_joint_arm.urdf");
  const auto message = [](const StatusOr<UrdfChain>& r) { return r.ok() ? std::string("ok") : r.message(); };
  EXPECT_NE(message(ParseUrdfChain("not xml", "a", "b")).find("not a valid URDF"), std::string::npos);
  EXPECT_NE(message(ParseUrdfChain(six, "base_link", "flange")).find("no link 'flange'"), std::string::npos);
  EXPECT_NE(message(ParseUrdfChain(six, "tool0", "base_link")).find("does not descend from"), std::string::npos);
  EXPECT_NE(message(ParseUrdfChain(six, "", "tool0")).find("no base link"), std::string::npos);
  const std::string floating = R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="free" type="floating"><parent link="a"/><child link="b"/></joint></robot>)";
  EXPECT_NE(message(ParseUrdfChain(floating, "a", "b")).find("floating"), std::string::npos);
  const std::string mimic = R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
    <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/><mimic joint="j1"/></joint></robot>)";
  EXPECT_NE(message(ParseUrdfChain(mimic, "a", "c")).find("mimic"), std::string::npos);
}

}  // namespace
}  // namespace activecal
