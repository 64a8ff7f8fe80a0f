// Joint offsets refine on a URDF chain as on its DH table: the same scene
// (tests/estimation/refine/bundle_scene.h, the corridor arm) with its arm
// given as a DH table and as the URDF written from it (kinematics/urdf_chain.h)
// gives the same refined estimate with joint offsets free, the recorded
// joints off by known offsets.
#include <memory>

#include <gtest/gtest.h>

#include "estimation/refine/refine.h"
#include "kinematics/dh_arm.h"
#include "kinematics/urdf_chain.h"
#include "tests/estimation/refine/bundle_scene.h"

namespace activecal {
namespace {

constexpr double kSameEstimate = 1e-8;   // DH and URDF runs, m and rad

Dataset WithUrdfArm(const Dataset& dh) {
  Dataset d = dh;
  const std::string xml = UrdfFromDh(dh.robot.model.arm.joints(), "arm_base", "flange");
  auto chain = ParseUrdfChain(xml, "arm_base", "flange");
  EXPECT_TRUE(chain.ok()) << chain.message();
  d.robot.model.arm = DhArm(std::make_shared<const UrdfChain>(*chain));
  d.robot.urdf_xml = xml;
  d.robot.base_link = "arm_base";
  d.robot.tip_link = "flange";
  return d;
}

TEST(UrdfRefinement, JointOffsetsComeBackThroughDhAndUrdfAlike) {
  testing::SceneSpec spec;
  const testing::Scene scene = testing::MakeScene(spec);
  ASSERT_GT(scene.dataset.robot.model.arm.num_joints(), 0);
  const int n = scene.dataset.robot.model.arm.num_joints();
  // The controller reports q - delta: the true angles are the recorded ones
  // plus the offsets delta (on the joints the data determine; the
  // observability check fixes the rest).
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(n);
  delta[1] = 0.01;
  delta[2] = -0.008;
  Dataset dh = scene.dataset;
  for (Observation& o : dh.observations) {
    ASSERT_TRUE(o.joints.has_value());
    *o.joints -= delta;
  }
  const Dataset urdf = WithUrdfArm(dh);
  ASSERT_TRUE(urdf.robot.model.arm.is_urdf());

  RefineOptions options;
  options.parameters.Set(RefineParameter::kJointOffsets, true);
  options.priors.joint_offset_sigma_rad = 0.05;  // a weak prior: joint 1 and the station yaw are one direction
  options.priors.joint_sigma_rad = 1e-9;
  options.observability.fix_unobservable = false;
  options.driver.compute_covariance = false;
  const CalibrationEstimate seed = EstimateFromTruth(scene.dataset, scene.truth);
  auto a = Refine(dh, {NamedSeed{"truth", seed}}, options);
  auto b = Refine(urdf, {NamedSeed{"truth", seed}}, options);
  ASSERT_TRUE(a.ok()) << a.message();
  ASSERT_TRUE(b.ok()) << b.message();
  const CalibrationEstimate& ea = a->summary.estimate;
  const CalibrationEstimate& eb = b->summary.estimate;
  EXPECT_EQ(a->fixed_by_observability.size(), b->fixed_by_observability.size());
  ASSERT_EQ(ea.joint_offsets.size(), n);
  ASSERT_EQ(eb.joint_offsets.size(), n);
  EXPECT_LT((ea.joint_offsets - eb.joint_offsets).cwiseAbs().maxCoeff(), kSameEstimate);
  EXPECT_LT((ea.hand_from_camera.Matrix() - eb.hand_from_camera.Matrix()).cwiseAbs().maxCoeff(), kSameEstimate);
  for (size_t k = 0; k < ea.world_from_base.size(); ++k) {
    EXPECT_LT((ea.world_from_base[k].Matrix() - eb.world_from_base[k].Matrix()).cwiseAbs().maxCoeff(), kSameEstimate);
  }
  // The same optimum through either chain (the corridor scene leaves the
  // offsets partly traded against the hand-eye, so they are compared with
  // each other, not with delta).
  EXPECT_NEAR(a->summary.reprojection_rms_px, b->summary.reprojection_rms_px, 1e-9);
  EXPECT_GT((eb.joint_offsets).cwiseAbs().maxCoeff(), 1e-3);  // the offsets moved
}

}  // namespace
}  // namespace activecal
