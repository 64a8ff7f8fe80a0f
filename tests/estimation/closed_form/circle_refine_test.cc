// Least-squares circle from the edge points of two views
// (estimation/closed_form/circle_refine.h): the cost's derivatives on the sphere
// manifold, exact data, better than the closed-form combination under noise,
// and degenerate inputs.
#include "estimation/closed_form/circle_refine.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <ceres/gradient_checker.h>
#include <ceres/sphere_manifold.h>
#include <gtest/gtest.h>

#include "estimation/closed_form/circle_edge_cost.h"
#include "estimation/closed_form/circle_pose.h"
#include "geometry/conic_fit.h"

namespace activecal {
namespace {

constexpr double kGradientTolerance = 1e-6;  // relative, ceres::GradientChecker (numeric side)
constexpr double kExactTolerance = 1e-9;     // m and unit normal

Eigen::Matrix3d TestK() {
  Eigen::Matrix3d k;
  k << 800.0, 0.0, 320.0, 0.0, 780.0, 240.0, 0.0, 0.0, 1.0;
  return k;
}

Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  Eigen::Matrix3d r;
  r << x, z.cross(x), z;
  return Rigid3d(r, eye);
}

std::vector<Eigen::Vector2d> Edge(const Eigen::Matrix3d& k, const Circle3d& c, int n,
                                  double sigma, std::mt19937* rng) {
  std::normal_distribution<double> noise(0.0, sigma > 0.0 ? sigma : 1.0);
  const Eigen::Vector3d e1 = c.normal.unitOrthogonal(), e2 = c.normal.cross(e1);
  std::vector<Eigen::Vector2d> edge;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Eigen::Vector3d p = k * (c.center + c.radius * (std::cos(a) * e1 + std::sin(a) * e2));
    Eigen::Vector2d uv = p.head<2>() / p.z();
    if (sigma > 0.0) uv += Eigen::Vector2d(noise(*rng), noise(*rng));
    edge.push_back(uv);
  }
  return edge;
}

Circle3d InCamera(const Rigid3d& camera_from_reference, const Circle3d& c) {
  Circle3d out = c;
  out.center = camera_from_reference * c.center;
  out.normal = camera_from_reference.rotation * c.normal;
  return out;
}

struct Scene {
  Circle3d truth;  // camera-1 frame
  Rigid3d camera1_from_camera2;
};

Scene RandomScene(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scene s;
  s.truth.center = Eigen::Vector3d(0.2 * (u(*rng) - 0.5), 0.2 * (u(*rng) - 0.5), 1.0 + u(*rng));
  const Eigen::Vector3d back = -s.truth.center.normalized();
  const Eigen::Vector3d side = back.unitOrthogonal();
  const double tilt = 0.3 + 0.6 * u(*rng), az = 2 * M_PI * u(*rng);
  s.truth.normal = (std::cos(tilt) * back +
                    std::sin(tilt) * (std::cos(az) * side + std::sin(az) * back.cross(side)))
                       .normalized();
  s.truth.radius = 0.1;
  s.camera1_from_camera2 =
      LookAt(Eigen::Vector3d(0.4 + 0.3 * u(*rng), 0.1 * u(*rng), 0.0), s.truth.center);
  return s;
}

TEST(CircleEdgeCost, GradientCheckerOnSphereManifold) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ceres::SphereManifold<3> sphere;
  const std::vector<const ceres::Manifold*> manifolds = {nullptr, &sphere};
  for (int trial = 0; trial < 20; ++trial) {
    const Rigid3d camera_from_reference =
        Rigid3d::FromAngleAxis(0.2 * Eigen::Vector3d(u(rng), u(rng), u(rng)),
                               Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)));
    double center[3] = {0.1 * u(rng), 0.1 * u(rng), 1.5 + 0.3 * u(rng)};
    Eigen::Vector3d n = Eigen::Vector3d(0.4 * u(rng), 0.4 * u(rng), -1.0).normalized();
    double normal[3] = {n.x(), n.y(), n.z()};
    // An edge point a few pixels off the circle's image, as in real data.
    Circle3d in_camera;
    in_camera.center = camera_from_reference * Eigen::Map<Eigen::Vector3d>(center);
    in_camera.normal = camera_from_reference.rotation * n;
    in_camera.radius = 0.1;
    const Eigen::Vector2d on_curve = Edge(TestK(), in_camera, 7, 0.0, &rng)[trial % 7];
    std::unique_ptr<ceres::CostFunction> cost(CircleEdgeCost::Create(
        on_curve + Eigen::Vector2d(3.0 * u(rng), 3.0 * u(rng)),
        Eigen::Vector4d(800.0, 780.0, 320.0, 240.0), camera_from_reference, 0.1, 0.5));
    std::vector<const double*> parameters = {center, normal};
    // Ridders' first step is at least this, absolute: the default 1e-2 (1 cm
    // on the centre) is far outside the Sampson distance's linear range.
    ceres::NumericDiffOptions numeric;
    numeric.ridders_relative_initial_step_size = 1e-4;
    ceres::GradientChecker checker(cost.get(), &manifolds, numeric);
    ceres::GradientChecker::ProbeResults results;
    const bool ok = checker.Probe(parameters.data(), kGradientTolerance, &results);
    EXPECT_TRUE(ok) << results.error_log;
  }
}

TEST(CircleRefine, ExactTwoViewsFromPerturbedStart) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Matrix3d k = TestK();
  for (int scene = 0; scene < 50; ++scene) {
    const Scene s = RandomScene(&rng);
    const Rigid3d camera2_from_camera1 = s.camera1_from_camera2.Inverse();
    std::vector<CircleView> views(2);
    views[0].edge = Edge(k, s.truth, 40, 0.0, &rng);
    views[0].K = k;
    views[1].edge = Edge(k, InCamera(camera2_from_camera1, s.truth), 40, 0.0, &rng);
    views[1].K = k;
    views[1].camera_from_reference = camera2_from_camera1;
    Circle3d start = s.truth;
    start.center += 0.01 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    start.normal = (start.normal + 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
    const auto r = RefineCircle(views, start);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_LT((r->circle.center - s.truth.center).norm(), kExactTolerance) << scene;
    EXPECT_LT((r->circle.normal - s.truth.normal).norm(), kExactTolerance) << scene;
    EXPECT_LT(r->final_rms_px, 1e-9);
  }
}

TEST(CircleRefine, BeatsClosedFormCombinationUnderNoise) {
  std::mt19937 rng(13);
  const Eigen::Matrix3d k = TestK();
  std::vector<double> closed, refined;
  for (int scene = 0; scene < 100; ++scene) {
    const Scene s = RandomScene(&rng);
    const Rigid3d camera2_from_camera1 = s.camera1_from_camera2.Inverse();
    std::vector<CircleView> views(2);
    views[0].edge = Edge(k, s.truth, 60, 0.5, &rng);
    views[0].K = k;
    views[1].edge = Edge(k, InCamera(camera2_from_camera1, s.truth), 60, 0.5, &rng);
    views[1].K = k;
    views[1].camera_from_reference = camera2_from_camera1;
    std::vector<std::vector<CircleCandidate>> cands;
    for (const auto& v : views) {
      const auto fit = FitEllipseDirect(v.edge);
      ASSERT_TRUE(fit.ok());
      const auto c = CirclePoseFromConic(fit->conic, k, s.truth.radius);
      ASSERT_TRUE(c.ok());
      cands.push_back(*c);
    }
    const auto choice =
        DisambiguateCircleTwoViews(cands[0], cands[1], s.camera1_from_camera2, s.truth.radius);
    if (!choice.ok()) continue;
    CircleRefineOptions options;
    options.sigma_px = 0.5;
    const auto r = RefineCircle(views, choice->combined, options);
    ASSERT_TRUE(r.ok()) << r.message();
    closed.push_back((choice->combined.center - s.truth.center).norm());
    refined.push_back((r->circle.center - s.truth.center).norm());
    EXPECT_LE(r->final_rms_px, r->initial_rms_px + 1e-12);
  }
  ASSERT_GT(closed.size(), 80u);
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::printf("median centre error over two views (0.5 px): closed-form combination %.3f mm, "
              "Ceres least squares on the edge points %.3f mm\n",
              1e3 * median(closed), 1e3 * median(refined));
  EXPECT_LT(median(refined), median(closed));
}

TEST(CircleRefine, DegenerateInputsReturnStatuses) {
  Circle3d c;
  c.center = Eigen::Vector3d(0.0, 0.0, 1.0);
  c.normal = Eigen::Vector3d(0.0, 0.0, -1.0);
  c.radius = 0.1;
  std::vector<CircleView> views(1);
  views[0].K = TestK();
  views[0].edge = {{1, 2}, {3, 4}};
  const auto few = RefineCircle(views, c);
  ASSERT_FALSE(few.ok());
  EXPECT_NE(few.message().find("at least 5"), std::string::npos) << few.message();
  std::mt19937 rng(1);
  views[0].edge = Edge(TestK(), c, 20, 0.0, &rng);
  Circle3d edge_on = c;
  edge_on.normal = Eigen::Vector3d(1.0, 0.0, 0.0);
  const auto e = RefineCircle(views, edge_on);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.message().find("edge-on"), std::string::npos) << e.message();
}

}  // namespace
}  // namespace activecal
