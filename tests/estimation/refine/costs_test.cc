// ceres::GradientChecker on every cost of the refinement, with the manifolds
// the problem uses (one feature, and a whole view's features in one block),
// the view costs against the autodiff reference, and value checks against
// hand computations.
#include <array>
#include <functional>
#include <memory>
#include <random>

#include <ceres/gradient_checker.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>
#include <gtest/gtest.h>

#include "estimation/refine/information.h"
#include "estimation/refine/costs/conic_sampson_cost.h"
#include "estimation/refine/costs/line_reprojection_cost.h"
#include "estimation/refine/costs/floor_prior_cost.h"
#include "estimation/refine/costs/odometry_prior_cost.h"
#include "estimation/refine/costs/point_reprojection_cost.h"
#include "estimation/refine/costs/vector_prior_cost.h"
#include "estimation/refine/costs/view_cost.h"
#include "geometry/conic.h"
#include "kinematics/frame_chain.h"
#include "tests/estimation/refine/bundle_scene.h"

namespace activecal {
namespace {

// Relative agreement of the autodiff and numeric Jacobians.
constexpr double kGradientTolerance = 1e-6;
// The line cost holds its foot point constant (exact to first order only
// under distortion): a looser bound there.
constexpr double kLineGradientTolerance = 1e-5;
constexpr double kValueTolPx = 1e-9;

using PoseManifold = ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<3>>;

struct Blocks {
  std::array<double, 7> station{};
  std::array<double, 7> hand_from_camera{};
  std::array<double, 9> intrinsics{};
  std::array<double, 7> landmark{};
  std::vector<double> offsets, joints;
};

// Parameters near the truth of a test scene (perturbed so residuals are not 0).
Blocks MakeBlocks(const testing::Scene& scene, int observation, double k1, bool spatial) {
  Blocks b;
  const Pose2d p = scene.truth.planar_stations[scene.dataset.observations[observation].station];
  if (spatial) {
    RigidToPoseBlock(PlanarToRigid3(p) * Rigid3d::FromAngleAxis(Eigen::Vector3d(0.001, -0.001, 0.0),
                                                                Eigen::Vector3d(0.005, 0, 0.004)),
                     b.station.data());
  } else {
    b.station = {p.x + 0.01, p.y - 0.02, p.theta + 0.003, 0, 0, 0, 0};
  }
  RigidToPoseBlock(scene.truth.hand_from_camera *
                       Rigid3d::FromAngleAxis(Eigen::Vector3d(0.002, 0.001, -0.003),
                                              Eigen::Vector3d(0.001, 0.002, 0.0)),
                   b.hand_from_camera.data());
  Camera c = scene.truth.camera;
  c.focal_length *= 1.01;
  c.distortion = {k1, -0.3 * k1, 1e-3, -1e-3, 0.1 * k1};
  c.ToParameters(b.intrinsics.data());
  RigidToPoseBlock(scene.dataset.landmark.world_from_landmark, b.landmark.data());
  b.offsets.assign(5, 0.001);
  const Eigen::VectorXd& q = *scene.dataset.observations[observation].joints;
  b.joints.assign(q.data(), q.data() + q.size());
  return b;
}

ViewGeometry MakeView(const testing::Scene& scene, int observation, bool with_arm, bool spatial) {
  ViewGeometry v;
  v.base = spatial ? BaseType::kSpatial : BaseType::kPlanar;
  v.pixel_pitch_x = v.pixel_pitch_y = scene.truth.camera.pixel_pitch_x;
  const RobotModel& robot = scene.dataset.robot.model;
  if (with_arm) {
    v.arm = std::make_shared<const DhArm>(robot.arm);
    v.base_from_arm = robot.base_from_arm.Matrix();
  } else {
    v.base_from_hand = ObservationBaseFromHand(robot, scene.dataset.observations[observation]).Matrix();
  }
  return v;
}

void CheckGradient(ceres::CostFunction* cost, Blocks& b, bool with_arm, bool spatial,
                   double tolerance) {
  std::unique_ptr<ceres::CostFunction> owned(cost);
  PoseManifold pose_a, pose_b, pose_c;
  std::vector<const ceres::Manifold*> manifolds = {spatial ? &pose_a : nullptr, &pose_b, nullptr,
                                                   &pose_c};
  std::vector<const double*> params = {b.station.data(), b.hand_from_camera.data(),
                                       b.intrinsics.data(), b.landmark.data()};
  if (with_arm) {
    manifolds.push_back(nullptr);
    manifolds.push_back(nullptr);
    params.push_back(b.offsets.data());
    params.push_back(b.joints.data());
  }
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-5;
  ceres::GradientChecker checker(cost, &manifolds, nd);
  ceres::GradientChecker::ProbeResults results;
  checker.Probe(params.data(), tolerance, &results);
  // Entry-wise relative errors are meaningless for entries that are ~0
  // against a block of entries ~1e3; compare each block in its max norm.
  for (size_t k = 0; k < results.local_jacobians.size(); ++k) {
    const Eigen::MatrixXd& a = results.local_jacobians[k];
    const Eigen::MatrixXd& n = results.local_numeric_jacobians[k];
    const double scale = std::max(1e-300, n.cwiseAbs().maxCoeff());
    Eigen::Index mr = 0, mc = 0;
    (a - n).cwiseAbs().maxCoeff(&mr, &mc);
    EXPECT_LT((a - n).cwiseAbs().maxCoeff() / scale, tolerance)
        << "block " << k << " worst at (" << mr << ", " << mc << "): " << a(mr, mc) << " vs "
        << n(mr, mc) << ", residual " << results.residuals[mr];
  }
  EXPECT_GT(results.residuals.norm(), 0.0);
}

class CostGradient : public ::testing::TestWithParam<std::tuple<bool, bool, double>> {};

TEST_P(CostGradient, Point) {
  const auto [with_arm, spatial, k1] = GetParam();
  const testing::Scene scene = testing::MakeScene(testing::SceneSpec{});
  Blocks b = MakeBlocks(scene, 0, k1, spatial);
  const Observation& o = scene.dataset.observations[0];
  CheckGradient(PointReprojectionCost::Create(MakeView(scene, 0, with_arm, spatial),
                                              scene.dataset.landmark.points[o.points[2].id],
                                              o.points[2].uv, 0.5),
                b, with_arm, spatial, kGradientTolerance);
}

TEST_P(CostGradient, Line) {
  const auto [with_arm, spatial, k1] = GetParam();
  testing::SceneSpec spec;
  spec.segments = true;
  const testing::Scene scene = testing::MakeScene(spec);
  Blocks b = MakeBlocks(scene, 0, k1, spatial);
  const Observation& o = scene.dataset.observations[0];
  const auto [i, j] = scene.dataset.landmark.segments[o.segments[1].id];
  CheckGradient(LineReprojectionCost::Create(MakeView(scene, 0, with_arm, spatial),
                                             scene.dataset.landmark.points[i],
                                             scene.dataset.landmark.points[j], o.segments[1].uv1,
                                             o.segments[1].uv2, 0.5),
                b, with_arm, spatial, kLineGradientTolerance);
}

TEST_P(CostGradient, CircleConic) {
  const auto [with_arm, spatial, k1] = GetParam();
  testing::SceneSpec spec;
  spec.circles = true;
  const testing::Scene scene = testing::MakeScene(spec);
  Blocks b = MakeBlocks(scene, 0, k1, spatial);
  const Observation& o = scene.dataset.observations[0];
  const Circle3d& c = scene.dataset.landmark.circles[0];
  CheckGradient(ConicSampsonCost::Create(
                    MakeView(scene, 0, with_arm, spatial),
                    ConicSampsonCost::Circle(c.center, c.normal, c.radius, o.conics[0].edge, 0.5)),
                b, with_arm, spatial, kGradientTolerance);
}

TEST_P(CostGradient, SphereConic) {
  const auto [with_arm, spatial, k1] = GetParam();
  const testing::Scene scene = testing::MakeScene(testing::SceneSpec{});
  Blocks b = MakeBlocks(scene, 0, k1, spatial);
  // Edge points near the sphere's image: the landmark points' pixels.
  std::vector<Eigen::Vector2d> edge;
  for (const PointObservation& p : scene.dataset.observations[0].points) edge.push_back(p.uv);
  CheckGradient(ConicSampsonCost::Create(
                    MakeView(scene, 0, with_arm, spatial),
                    ConicSampsonCost::Sphere(Eigen::Vector3d(0, 0, -0.1), 0.15, edge, 0.5)),
                b, with_arm, spatial, kGradientTolerance);
}

// A whole view's features in one residual block (the refinement's form).
TEST_P(CostGradient, WholeViewPoints) {
  const auto [with_arm, spatial, k1] = GetParam();
  const testing::Scene scene = testing::MakeScene(testing::SceneSpec{});
  Blocks b = MakeBlocks(scene, 1, k1, spatial);
  std::vector<PointReprojectionCost> points;
  for (const PointObservation& p : scene.dataset.observations[1].points)
    points.emplace_back(scene.dataset.landmark.points[p.id], p.uv, 0.5);
  CheckGradient(ViewCost<PointReprojectionCost>::Create(MakeView(scene, 1, with_arm, spatial), points), b,
                with_arm, spatial, kGradientTolerance);
}

TEST_P(CostGradient, WholeViewSegments) {
  const auto [with_arm, spatial, k1] = GetParam();
  testing::SceneSpec spec;
  spec.segments = true;
  const testing::Scene scene = testing::MakeScene(spec);
  Blocks b = MakeBlocks(scene, 1, k1, spatial);
  std::vector<LineReprojectionCost> segments;
  for (const SegmentObservation& o : scene.dataset.observations[1].segments) {
    const auto [i, j] = scene.dataset.landmark.segments[o.id];
    segments.emplace_back(scene.dataset.landmark.points[i], scene.dataset.landmark.points[j], o.uv1, o.uv2, 0.5);
  }
  CheckGradient(ViewCost<LineReprojectionCost>::Create(MakeView(scene, 1, with_arm, spatial), segments), b,
                with_arm, spatial, kLineGradientTolerance);
}

// The view cost's Jacobians (by hand for points and segments, Jets of the
// 21 chain and intrinsics numbers for conics, the chain once by Jets) equal
// the autodiff reference (the whole chain and feature on Jets, one block
// per feature: ChainedCost) to rounding.
constexpr double kReferenceTolerance = 1e-9;

// arm_constant: the arm's blocks (joint offsets, joints) are in the cost
// but held constant (no Jacobian asked for them): the chain's derivative is
// then by hand (EvaluateChainByHand), through the arm's forward kinematics.
template <typename Feature>
void ExpectMatchesReference(const ViewGeometry& view, const std::vector<Feature>& features, Blocks& b,
                            bool with_arm, bool arm_constant = false) {
  std::unique_ptr<ceres::CostFunction> cost(ViewCost<Feature>::Create(view, features));
  std::vector<const double*> params = {b.station.data(), b.hand_from_camera.data(), b.intrinsics.data(),
                                       b.landmark.data()};
  if (with_arm) {
    params.push_back(b.offsets.data());
    params.push_back(b.joints.data());
  }
  const std::vector<int32_t>& sizes = cost->parameter_block_sizes();
  const int rows = cost->num_residuals();
  std::vector<std::vector<double>> jac(sizes.size());
  std::vector<double*> jac_ptr;
  for (size_t k = 0; k < sizes.size(); ++k) {
    jac[k].resize(static_cast<size_t>(rows) * sizes[k]);
    jac_ptr.push_back(arm_constant && k >= kJointOffsetsBlock ? nullptr : jac[k].data());
  }
  std::vector<double> r(rows);
  ASSERT_TRUE(cost->Evaluate(params.data(), r.data(), jac_ptr.data()));
  int row = 0;
  for (const Feature& f : features) {
    const int m = f.num_residuals();
    std::unique_ptr<ceres::CostFunction> reference(ChainedCost<Feature>::Create(view, f, m));
    std::vector<std::vector<double>> ref(sizes.size());
    std::vector<double*> ref_ptr;
    for (size_t k = 0; k < sizes.size(); ++k) {
      ref[k].resize(static_cast<size_t>(m) * sizes[k]);
      ref_ptr.push_back(ref[k].data());
    }
    std::vector<double> rr(m);
    ASSERT_TRUE(reference->Evaluate(params.data(), rr.data(), ref_ptr.data()));
    for (int i = 0; i < m; ++i) EXPECT_NEAR(r[row + i], rr[i], kReferenceTolerance * (1.0 + std::abs(rr[i])));
    for (size_t k = 0; k < sizes.size(); ++k) {
      if (jac_ptr[k] == nullptr) continue;
      double scale = 0.0, worst = 0.0;
      for (int i = 0; i < m; ++i) {
        for (int c = 0; c < sizes[k]; ++c) {
          const double a = jac[k][static_cast<size_t>(row + i) * sizes[k] + c], e = ref[k][i * sizes[k] + c];
          scale = std::max(scale, std::abs(e));
          worst = std::max(worst, std::abs(a - e));
        }
      }
      EXPECT_LE(worst, kReferenceTolerance * std::max(scale, 1e-300)) << "block " << k << " of feature at row " << row;
    }
    row += m;
  }
}

TEST_P(CostGradient, ViewCostsMatchTheAutodiffReference) {
  const auto [with_arm, spatial, k1] = GetParam();
  testing::SceneSpec spec;
  spec.segments = true;
  spec.circles = true;
  const testing::Scene scene = testing::MakeScene(spec);
  Blocks b = MakeBlocks(scene, 2, k1, spatial);
  const ViewGeometry view = MakeView(scene, 2, with_arm, spatial);
  const Observation& o = scene.dataset.observations[2];
  const LandmarkSection& l = scene.dataset.landmark;
  std::vector<PointReprojectionCost> points;
  for (const PointObservation& p : o.points) points.emplace_back(l.points[p.id], p.uv, 0.5);
  std::vector<LineReprojectionCost> segments;
  for (const SegmentObservation& s : o.segments)
    segments.emplace_back(l.points[l.segments[s.id].first], l.points[l.segments[s.id].second], s.uv1, s.uv2, 0.5);
  std::vector<ConicSampsonCost> conics = {
      ConicSampsonCost::Circle(l.circles[0].center, l.circles[0].normal, l.circles[0].radius, o.conics[0].edge, 0.5),
      ConicSampsonCost::Sphere(Eigen::Vector3d(0, 0, -0.1), 0.15, o.conics[0].edge, 0.5)};
  ExpectMatchesReference(view, points, b, with_arm);
  ExpectMatchesReference(view, segments, b, with_arm);
  ExpectMatchesReference(view, conics, b, with_arm);
  if (with_arm) {
    ExpectMatchesReference(view, points, b, with_arm, true);
    ExpectMatchesReference(view, segments, b, with_arm, true);
    ExpectMatchesReference(view, conics, b, with_arm, true);
  }
}

// Only some blocks asked for (the others constant in the problem): each
// asked block's columns by hand equal the reference's.
TEST(ChainByHand, AnySubsetOfBlocksMatchesTheReference) {
  const testing::Scene scene = testing::MakeScene(testing::SceneSpec{});
  for (bool spatial : {false, true}) {
    Blocks b = MakeBlocks(scene, 2, -0.2, spatial);
    // Off the unit sphere, as a block may drift between manifold updates.
    for (double& q : {std::ref(b.hand_from_camera[0]), std::ref(b.landmark[1])}) q *= 1.01;
    const ViewGeometry view = MakeView(scene, 2, false, spatial);
    const double* blocks[4] = {b.station.data(), b.hand_from_camera.data(), b.intrinsics.data(), b.landmark.data()};
    for (int mask = 1; mask < 8; ++mask) {
      std::array<bool, kMaxCostBlocks> want{};
      want[kStationBlock] = mask & 1;
      want[kHandFromCameraBlock] = mask & 2;
      want[kLandmarkBlock] = mask & 4;
      ChainDerivative by_hand;
      EvaluateChain(view, 0, blocks, want, &by_hand);
      // The reference: Jets over every block, one column per parameter.
      using Jet = ceres::Jet<double, 21>;
      std::array<std::array<Jet, 7>, 3> x;
      const int sizes[3] = {view.station_size(), 7, 7};
      const double* values[3] = {b.station.data(), b.hand_from_camera.data(), b.landmark.data()};
      int column = 0;
      for (int k = 0; k < 3; ++k)
        for (int i = 0; i < sizes[k]; ++i) x[k][i] = Jet(values[k][i], column++);
      const Eigen::Matrix<Jet, 3, 4> c =
          CameraFromLandmark34<Jet>(view, x[0].data(), x[1].data(), x[2].data(), nullptr, nullptr);
      const int first[3] = {0, sizes[0], sizes[0] + 7};
      const int block_ids[3] = {kStationBlock, kHandFromCameraBlock, kLandmarkBlock};
      for (int k = 0; k < 3; ++k) {
        const int c0 = by_hand.first_column[block_ids[k]];
        ASSERT_EQ(c0 >= 0, static_cast<bool>(want[block_ids[k]])) << "mask " << mask;
        if (c0 < 0) continue;
        for (int a = 0; a < 3; ++a) {
          for (int e = 0; e < 4; ++e) {
            EXPECT_NEAR(by_hand.camera_from_landmark(a, e), c(a, e).a, 1e-12);
            for (int i = 0; i < sizes[k]; ++i) {
              EXPECT_NEAR(by_hand.jacobian(4 * a + e, c0 + i), c(a, e).v[first[k] + i],
                          1e-9 * (1.0 + std::abs(c(a, e).v[first[k] + i])))
                  << "spatial " << spatial << " mask " << mask << " block " << k << " entry (" << a << ", " << e
                  << ") parameter " << i;
            }
          }
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllForms, CostGradient,
                         ::testing::Combine(::testing::Bool(), ::testing::Bool(),
                                            ::testing::Values(0.0, -0.2)));

TEST(PriorGradient, Odometry) {
  std::unique_ptr<ceres::CostFunction> cost(
      OdometryPriorCost::Create(Pose2d{1.0, 2.0, 3.1}, 0.1, 0.03));
  const double station[3] = {1.05, 1.9, -3.1};  // heading difference wraps
  const double* params[1] = {station};
  ceres::NumericDiffOptions nd;
  ceres::GradientChecker checker(cost.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params, kGradientTolerance, &results)) << results.error_log;
  // Hand computation: 0.05 / 0.1, -0.1 / 0.1, wrap(-6.2) / 0.03.
  EXPECT_NEAR(results.residuals[0], 0.5, 1e-12);
  EXPECT_NEAR(results.residuals[1], -1.0, 1e-12);
  EXPECT_NEAR(results.residuals[2], WrapAngle(-6.2) / 0.03, 1e-9);
}

TEST(PriorGradient, Floor) {
  std::unique_ptr<ceres::CostFunction> cost(FloorPriorCost::Create(0.02, 0.01, 0.005));
  // A base 3 cm above the floor and tilted by a few hundredths of a radian.
  double station[7];
  RigidToPoseBlock(Rigid3d::FromAngleAxis(Eigen::Vector3d(0.02, -0.015, 0.7), Eigen::Vector3d(1.0, 2.0, 0.05)), station);
  const double* params[1] = {station};
  // In the ambient (quaternion, translation) coordinates: on the tangent
  // space some derivatives are structurally zero (a turn about the vertical
  // leaves the tilt alone) and the checker's relative test fails on 1e-14 noise.
  ceres::NumericDiffOptions nd;
  ceres::GradientChecker checker(cost.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params, kGradientTolerance, &results)) << results.error_log;
  // Hand computation: (0.05 - 0.02) / 0.01, and the horizontal part of the
  // rotated z axis over 0.005.
  const Eigen::Matrix3d r = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.02, -0.015, 0.7), Eigen::Vector3d::Zero()).RotationMatrix();
  EXPECT_NEAR(results.residuals[0], 3.0, 1e-12);
  EXPECT_NEAR(results.residuals[1], r(0, 2) / 0.005, 1e-9);
  EXPECT_NEAR(results.residuals[2], r(1, 2) / 0.005, 1e-9);
}

TEST(PriorGradient, Vector) {
  Eigen::VectorXd mean(3);
  mean << 0.1, -0.2, 0.3;
  std::unique_ptr<ceres::CostFunction> cost(VectorPriorCost::Create(mean, 0.01));
  const double x[3] = {0.11, -0.2, 0.25};
  const double* params[1] = {x};
  ceres::NumericDiffOptions nd;
  ceres::GradientChecker checker(cost.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params, kGradientTolerance, &results)) << results.error_log;
  EXPECT_NEAR(results.residuals[0], 1.0, 1e-9);
  EXPECT_NEAR(results.residuals[2], -5.0, 1e-9);
}

// Values: at the truth the residuals vanish; the point residual equals the
// projection error in sigmas; the conic residual equals the geometry
// library's Sampson distance for an undistorted camera.
// A poor seed: the observed pixel's nearest point on the infinite 3-D line
// lies behind the camera although the segment itself is in front. The line
// cost then measures to the segment's nearer end and still evaluates (before,
// it refused, and with it the whole seed).
TEST(CostValues, LineFootBehindTheCameraStillEvaluates) {
  testing::SceneSpec spec;
  spec.segments = true;
  const testing::Scene scene = testing::MakeScene(spec);
  Blocks b = MakeBlocks(scene, 0, 0.0, false);
  const Observation& o = scene.dataset.observations[0];
  const Rigid3d world_from_camera =
      WorldFromCamera(PlanarToRigid3(scene.truth.planar_stations[o.station]),
                      ObservationBaseFromHand(scene.dataset.robot.model, o), scene.truth.hand_from_camera);
  const Rigid3d camera_from_landmark = world_from_camera.Inverse() * scene.dataset.landmark.world_from_landmark;
  const Rigid3d landmark_from_camera = camera_from_landmark.Inverse();
  // A line from a landmark point towards the camera: its end b is in front
  // (depth 0.1 of a's), the line beyond it passes behind the camera.
  const Eigen::Vector3d a_c = camera_from_landmark * scene.dataset.landmark.points[0];
  const Eigen::Vector3d d_c(0.5, 0.0, -0.9 * a_c.z());
  const Eigen::Vector3d behind = a_c + 1.5 * d_c;
  ASSERT_LT(behind.z(), 0.0);
  // The pixel whose ray (as a line through the centre) meets the 3-D line
  // at `behind`: the foot of that pixel is behind the camera.
  Eigen::Vector2d uv_behind, uv_front;
  ASSERT_TRUE(scene.truth.camera.Project(Eigen::Vector3d(-behind), &uv_behind));
  ASSERT_TRUE(scene.truth.camera.Project(Eigen::Vector3d(a_c + 0.5 * d_c), &uv_front));
  std::unique_ptr<ceres::CostFunction> cost(LineReprojectionCost::Create(
      MakeView(scene, 0, false, false), landmark_from_camera * a_c, landmark_from_camera * (a_c + d_c), uv_front,
      uv_behind, 0.5));
  const std::vector<const double*> params = {b.station.data(), b.hand_from_camera.data(), b.intrinsics.data(),
                                             b.landmark.data()};
  double r[2] = {0.0, 0.0};
  ASSERT_TRUE(cost->Evaluate(params.data(), r, nullptr));
  EXPECT_TRUE(std::isfinite(r[0]) && std::isfinite(r[1]));
  // The pixel on the segment's image stays near it (the blocks are a little
  // off the truth): a few sigmas at most.
  EXPECT_LT(std::abs(r[0]), 50.0);
}

TEST(CostValues, ZeroAtTruthAndSampsonMatchesGeometry) {
  testing::SceneSpec spec;
  spec.segments = true;
  spec.circles = true;
  spec.k1 = -0.15;
  const testing::Scene scene = testing::MakeScene(spec);
  const CalibrationEstimate truth = EstimateFromTruth(scene.dataset, scene.truth);
  RefineOptions options;
  auto bp = BuildProblem(scene.dataset, truth, options);
  ASSERT_TRUE(bp.ok()) << bp.message();
  // Points, segments (through the distortion: the tangent formulation) and
  // circles (undistorted in the cost) all vanish at the truth.
  EXPECT_LT((*bp)->ReprojectionRmsPx(), kValueTolPx);

  // Sampson distance against geometry/conic.h on an undistorted camera.
  Camera camera = scene.truth.camera;
  const Observation& o = scene.dataset.observations[0];
  const Rigid3d camera_from_landmark =
      scene.world_from_camera[0].Inverse() * scene.dataset.landmark.world_from_landmark;
  const Circle3d& c = scene.dataset.landmark.circles[0];
  const auto conic = ImageConicOfCircle(CalibrationMatrix(camera), camera_from_landmark * c.center,
                                        camera_from_landmark.rotation * c.normal, c.radius);
  ASSERT_TRUE(conic.has_value());
  std::vector<Eigen::Vector2d> edge = {o.conics[0].edge[0] + Eigen::Vector2d(1.5, -0.5),
                                       o.conics[0].edge[5] + Eigen::Vector2d(-0.7, 0.2)};
  const ConicSampsonCost feature = ConicSampsonCost::Circle(c.center, c.normal, c.radius, edge, 1.0);
  ViewGeometry view;
  view.pixel_pitch_x = view.pixel_pitch_y = camera.pixel_pitch_x;
  std::array<double, 9> intr{};
  camera.distortion = {0, 0, 0, 0, 0};
  camera.ToParameters(intr.data());
  double r[2];
  ASSERT_TRUE(feature.Residuals(intr.data(), view, camera_from_landmark.Matrix(), r));
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(std::abs(r[i]), conic->SampsonDistance(edge[i]), 1e-6);
  }
}

}  // namespace
}  // namespace activecal
