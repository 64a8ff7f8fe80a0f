// Circle and sphere pose from image conics, two-view disambiguation (eq. 30)
// and the base pose from round objects (estimation/closed_form/circle_pose.h): exact data
// over 1,000 seeded scenes, then degenerate inputs, each with its status.
#include "estimation/closed_form/circle_pose.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "geometry/conic_fit.h"

namespace activecal {
namespace {

constexpr int kExactScenes = 1000;
// Exact conics: the true circle is among the candidates to this (m and unit normal).
constexpr double kExactPoseTolerance = 1e-8;
// A fronto-parallel view loses half the digits of the normal (sqrt(l1 - l2)).
constexpr double kFrontoParallelTolerance = 1e-7;
// Exact base poses (m, rad).
constexpr double kExactBaseTolerance = 1e-8;

Eigen::Matrix3d TestK() {
  Eigen::Matrix3d k;
  k << 800.0, 0.0, 320.0, 0.0, 780.0, 240.0, 0.0, 0.0, 1.0;
  return k;
}

Eigen::Vector3d RandomUnit(std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(*rng), g(*rng), g(*rng)).normalized();
}

// A direction within max_angle of `axis`.
Eigen::Vector3d RandomDirectionNear(const Eigen::Vector3d& axis, double max_angle,
                                    std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d p = axis.unitOrthogonal();
  const Eigen::Vector3d q = axis.cross(p);
  const double tilt = max_angle * std::sqrt(u(*rng)), azimuth = 2 * M_PI * u(*rng);
  return (std::cos(tilt) * axis +
          std::sin(tilt) * (std::cos(azimuth) * p + std::sin(azimuth) * q)).normalized();
}

// A circle in front of the camera, normal towards it, tilted 5 to 80 degrees
// from the line of sight, wholly in front (so it images as an ellipse).
Circle3d RandomCircle(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (;;) {
    Circle3d c;
    const Eigen::Vector3d dir = RandomDirectionNear(Eigen::Vector3d::UnitZ(), 0.35, rng);
    c.center = (0.5 + 4.5 * u(*rng)) * dir;
    c.radius = 0.02 + 0.48 * u(*rng);
    const double tilt = (5.0 + 75.0 * u(*rng)) * M_PI / 180.0;
    const Eigen::Vector3d p = dir.unitOrthogonal(), q = dir.cross(p);
    const double az = 2 * M_PI * u(*rng);
    c.normal = -std::cos(tilt) * dir + std::sin(tilt) * (std::cos(az) * p + std::sin(az) * q);
    const double z_min = c.center.z() - c.radius * std::sqrt(1.0 - c.normal.z() * c.normal.z());
    if (z_min > 0.2 && c.radius < 0.5 * c.center.norm()) return c;
  }
}

// Distance of a candidate to the truth: max of centre and normal errors.
double CandidateError(const CircleCandidate& cand, const Circle3d& truth) {
  const Eigen::Vector3d n = truth.normal.dot(truth.center) < 0.0 ? truth.normal : -truth.normal;
  return std::max((cand.center - truth.center).norm(), (cand.normal - n).norm());
}

double BestCandidateError(const std::vector<CircleCandidate>& cands, const Circle3d& truth) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : cands) best = std::min(best, CandidateError(c, truth));
  return best;
}

TEST(CirclePose, TrueSolutionAmongTwoOverThousandScenes) {
  std::mt19937 rng(4242);
  const Eigen::Matrix3d k = TestK();
  double worst = 0.0;
  for (int scene = 0; scene < kExactScenes; ++scene) {
    const Circle3d truth = RandomCircle(&rng);
    const auto conic = ImageConicOfCircle(k, truth.center, truth.normal, truth.radius);
    ASSERT_TRUE(conic && conic->IsEllipse()) << scene;
    const auto cands = CirclePoseFromConic(*conic, k, truth.radius);
    ASSERT_TRUE(cands.ok()) << scene << ": " << cands.message();
    ASSERT_EQ(cands->size(), 2u) << scene;
    const double err = BestCandidateError(*cands, truth);
    worst = std::max(worst, err);
    ASSERT_LT(err, kExactPoseTolerance) << scene;
    for (const auto& c : *cands) {
      EXPECT_LT(c.residual, 1e-10) << scene;
      EXPECT_LT(c.normal.dot(c.center), 0.0) << scene;  // faces the camera
      EXPECT_GT(c.center.z(), 0.0) << scene;
    }
  }
  std::printf("worst circle pose error over %d exact scenes: %.3g\n", kExactScenes, worst);
}

TEST(CirclePose, ProjectedCenterIsNotEllipseCenter) {
  // A tilted circle off-axis: the image of its centre differs from the
  // ellipse's centre; the solver returns the former, exactly.
  const Eigen::Matrix3d k = TestK();
  Circle3d truth;
  truth.center = Eigen::Vector3d(0.3, -0.2, 1.0);
  truth.normal = Eigen::Vector3d(0.6, 0.2, -1.0).normalized();
  truth.radius = 0.15;
  const auto conic = ImageConicOfCircle(k, truth.center, truth.normal, truth.radius);
  ASSERT_TRUE(conic);
  const Eigen::Vector3d x = k * truth.center;
  const Eigen::Vector2d true_image_of_center = x.head<2>() / x.z();
  const Eigen::Vector2d ellipse_center = conic->ToEllipse()->center;
  EXPECT_GT((true_image_of_center - ellipse_center).norm(), 1.0);  // a shift of pixels
  const auto cands = CirclePoseFromConic(*conic, k, truth.radius);
  ASSERT_TRUE(cands.ok());
  double best = 1e9;
  for (const auto& c : *cands) best = std::min(best, (c.projected_center - true_image_of_center).norm());
  EXPECT_LT(best, 1e-8);
}

TEST(CirclePose, FrontoParallelGivesOneCandidate) {
  const Eigen::Matrix3d k = TestK();
  Circle3d truth;
  truth.center = Eigen::Vector3d(0.0, 0.0, 2.0);
  truth.normal = Eigen::Vector3d(0.0, 0.0, -1.0);
  truth.radius = 0.1;
  const auto conic = ImageConicOfCircle(k, truth.center, truth.normal, truth.radius);
  ASSERT_TRUE(conic);
  const auto cands = CirclePoseFromConic(*conic, k, truth.radius);
  ASSERT_TRUE(cands.ok()) << cands.message();
  EXPECT_LE(cands->size(), 2u);
  EXPECT_LT(BestCandidateError(*cands, truth), kFrontoParallelTolerance);
}

TEST(CirclePose, EdgeOnCircleReturnsStatuses) {
  const Eigen::Matrix3d k = TestK();
  // The circle's plane contains the optical centre: its image is a segment.
  const Eigen::Vector3d center(0.1, 0.05, 2.0);
  const Eigen::Vector3d normal = center.cross(Eigen::Vector3d::UnitX()).normalized();
  EXPECT_FALSE(ImageConicOfCircle(k, center, normal, 0.2).has_value());
  const Eigen::Vector3d e1 = normal.unitOrthogonal(), e2 = normal.cross(e1);
  std::vector<Eigen::Vector2d> edge;
  for (int i = 0; i < 30; ++i) {
    const double t = 2 * M_PI * i / 30;
    const Eigen::Vector3d p = k * (center + 0.2 * (std::cos(t) * e1 + std::sin(t) * e2));
    edge.push_back(p.head<2>() / p.z());
  }
  const auto fit = FitEllipseDirect(edge);
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.message().find("collinear"), std::string::npos) << fit.message();
  // A degenerate conic (a line pair) given directly.
  Eigen::Matrix<double, 6, 1> lines;
  lines << 0.0, 1.0, 0.0, -50.0, -100.0, 5000.0;  // (u - 100)(v - 50)
  const auto cands = CirclePoseFromConic(Conic::FromCoefficients(lines), k, 0.2);
  ASSERT_FALSE(cands.ok());
  EXPECT_NE(cands.message().find("not a real ellipse"), std::string::npos) << cands.message();
  const auto sphere = SpherePositionFromConic(Conic::FromCoefficients(lines), k, 0.2);
  ASSERT_FALSE(sphere.ok());
  EXPECT_NE(sphere.message().find("not a real ellipse"), std::string::npos) << sphere.message();
  EXPECT_FALSE(CirclePoseFromConic(Conic::FromEllipse(EllipseParams()), k, -1.0).ok());
}

TEST(SpherePose, ExactOverThousandScenes) {
  std::mt19937 rng(777);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Matrix3d k = TestK();
  double worst = 0.0;
  for (int scene = 0; scene < kExactScenes; ++scene) {
    const Eigen::Vector3d center =
        (0.5 + 4.5 * u(rng)) * RandomDirectionNear(Eigen::Vector3d::UnitZ(), 0.4, &rng);
    const double radius = std::min(0.02 + 0.3 * u(rng), 0.5 * center.z());
    const auto conic = ImageConicOfSphere(k, center, radius);
    ASSERT_TRUE(conic) << scene;
    const auto s = SpherePositionFromConic(*conic, k, radius);
    ASSERT_TRUE(s.ok()) << scene << ": " << s.message();
    worst = std::max(worst, (s->center - center).norm());
    ASSERT_LT((s->center - center).norm(), kExactPoseTolerance) << scene;
    EXPECT_LT(s->eigenvalue_mismatch, 1e-10);
    EXPECT_LT(s->residual, 1e-10);
  }
  std::printf("worst sphere centre error over %d exact scenes: %.3g m\n", kExactScenes, worst);
  // The camera inside the sphere: no contour.
  EXPECT_FALSE(ImageConicOfSphere(k, Eigen::Vector3d(0, 0, 0.1), 0.2).has_value());
}

// World-from-camera looking from `eye` at `target`, camera y towards `down`.
Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
               const Eigen::Vector3d& down) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = down.cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r << x, y, z;
  return Rigid3d(r, eye);
}

Circle3d Transform(const Rigid3d& a_from_b, const Circle3d& c) {
  Circle3d out;
  out.center = a_from_b * c.center;
  out.normal = a_from_b.rotation * c.normal;
  out.radius = c.radius;
  return out;
}

TEST(TwoViewCircle, PicksTrueSolutionInEveryNonDegenerateScene) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Matrix3d k = TestK();
  int non_degenerate = 0, picked = 0;
  for (int scene = 0; scene < kExactScenes; ++scene) {
    const Circle3d truth1 = RandomCircle(&rng);
    // Second posture: moved 0.1 to 0.6 m, looking at the circle again.
    const Eigen::Vector3d eye = (0.1 + 0.5 * u(rng)) * RandomUnit(&rng);
    const Eigen::Vector3d target =
        truth1.center + 0.05 * truth1.center.norm() * RandomUnit(&rng);
    const Rigid3d camera1_from_camera2 = LookAt(eye, target, Eigen::Vector3d::UnitY());
    const Circle3d truth2 = Transform(camera1_from_camera2.Inverse(), truth1);
    const auto conic1 = ImageConicOfCircle(k, truth1.center, truth1.normal, truth1.radius);
    const auto conic2 = ImageConicOfCircle(k, truth2.center, truth2.normal, truth2.radius);
    if (!conic2 || !conic2->IsEllipse()) continue;  // edge-on or behind in view 2
    const double z_min2 =
        truth2.center.z() - truth2.radius * std::sqrt(1.0 - truth2.normal.z() * truth2.normal.z());
    if (z_min2 < 0.1) continue;
    const auto c1 = CirclePoseFromConic(*conic1, k, truth1.radius);
    const auto c2 = CirclePoseFromConic(*conic2, k, truth2.radius);
    ASSERT_TRUE(c1.ok() && c2.ok()) << scene;
    // Non-degenerate: the false view-1 candidate maps onto neither view-2 candidate.
    int true1 = CandidateError((*c1)[0], truth1) < CandidateError((*c1)[1], truth1) ? 0 : 1;
    const CircleCandidate& wrong = (*c1)[1 - true1];
    double wrong_score = 1e9;
    for (const auto& b : *c2) {
      const Eigen::Vector3d c = camera1_from_camera2 * b.center;
      const Eigen::Vector3d n = camera1_from_camera2.rotation * b.normal;
      wrong_score = std::min(wrong_score, (wrong.center - c).norm() / truth1.radius +
                                              std::atan2(wrong.normal.cross(n).norm(),
                                                         std::abs(wrong.normal.dot(n))));
    }
    if (wrong_score < 1e-6) continue;
    ++non_degenerate;
    const auto choice =
        DisambiguateCircleTwoViews(*c1, *c2, camera1_from_camera2, truth1.radius);
    ASSERT_TRUE(choice.ok()) << scene << ": " << choice.message();
    if (choice->index1 == true1) ++picked;
    EXPECT_LT(CandidateError((*c1)[choice->index1], truth1), kExactPoseTolerance) << scene;
    EXPECT_LT((choice->combined.center - truth1.center).norm(), kExactPoseTolerance) << scene;
    EXPECT_LT(std::abs(std::abs(choice->combined.normal.dot(truth1.normal)) - 1.0), 1e-12);
  }
  std::printf("two-view disambiguation: %d of %d non-degenerate scenes (of %d)\n", picked,
              non_degenerate, kExactScenes);
  EXPECT_EQ(picked, non_degenerate);
  EXPECT_GT(non_degenerate, kExactScenes * 8 / 10);
}

TEST(TwoViewCircle, AmbiguousWhenViewsAgreeOnBoth) {
  // The same view twice (no motion): both candidates are consistent.
  const Eigen::Matrix3d k = TestK();
  Circle3d truth;
  truth.center = Eigen::Vector3d(0.1, 0.0, 2.0);
  truth.normal = Eigen::Vector3d(0.5, 0.0, -1.0).normalized();
  truth.radius = 0.2;
  const auto conic = ImageConicOfCircle(k, truth.center, truth.normal, truth.radius);
  const auto cands = CirclePoseFromConic(*conic, k, truth.radius);
  ASSERT_TRUE(cands.ok());
  const auto choice = DisambiguateCircleTwoViews(*cands, *cands, Rigid3d(), truth.radius);
  ASSERT_FALSE(choice.ok());
  EXPECT_NE(choice.message().find("ambiguous"), std::string::npos) << choice.message();
  EXPECT_FALSE(DisambiguateCircleTwoViews({}, *cands, Rigid3d(), truth.radius).ok());
}

TEST(TwoViewCircle, LeastSquaresCombinationBeatsOneViewUnderNoise) {
  // Edge points with 0.5 px noise, direct fit, both views: the combined
  // centre is better than view 1's alone (median over the scenes).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.5);
  const Eigen::Matrix3d k = TestK();
  std::vector<double> single, combined;
  for (int scene = 0; scene < 200; ++scene) {
    Circle3d truth1;
    truth1.center = Eigen::Vector3d(0.2 * (u(rng) - 0.5), 0.2 * (u(rng) - 0.5), 1.0 + u(rng));
    truth1.normal = RandomDirectionNear(-truth1.center.normalized(), 0.9, &rng);
    truth1.radius = 0.1;
    const Eigen::Vector3d eye = Eigen::Vector3d(0.4 + 0.3 * u(rng), 0.1 * u(rng), 0.0);
    const Rigid3d camera1_from_camera2 = LookAt(eye, truth1.center, Eigen::Vector3d::UnitY());
    const Circle3d truth2 = Transform(camera1_from_camera2.Inverse(), truth1);
    std::vector<std::vector<CircleCandidate>> cands;
    for (const Circle3d& t : {truth1, truth2}) {
      const Eigen::Vector3d e1 = t.normal.unitOrthogonal(), e2 = t.normal.cross(e1);
      std::vector<Eigen::Vector2d> edge;
      for (int i = 0; i < 60; ++i) {
        const double a = 2 * M_PI * i / 60;
        const Eigen::Vector3d p =
            k * (t.center + t.radius * (std::cos(a) * e1 + std::sin(a) * e2));
        edge.emplace_back(p.x() / p.z() + noise(rng), p.y() / p.z() + noise(rng));
      }
      const auto fit = FitEllipseDirect(edge);
      ASSERT_TRUE(fit.ok());
      const auto c = CirclePoseFromConic(fit->conic, k, t.radius);
      ASSERT_TRUE(c.ok());
      cands.push_back(*c);
    }
    const auto choice =
        DisambiguateCircleTwoViews(cands[0], cands[1], camera1_from_camera2, truth1.radius);
    if (!choice.ok()) continue;
    single.push_back((cands[0][choice->index1].center - truth1.center).norm());
    combined.push_back((choice->combined.center - truth1.center).norm());
  }
  ASSERT_GT(single.size(), 150u);
  std::nth_element(single.begin(), single.begin() + single.size() / 2, single.end());
  std::nth_element(combined.begin(), combined.begin() + combined.size() / 2, combined.end());
  std::printf("median centre error: one view %.3g mm, both views %.3g mm\n",
              1e3 * single[single.size() / 2], 1e3 * combined[combined.size() / 2]);
  EXPECT_LT(combined[combined.size() / 2], single[single.size() / 2]);
}

// --- Base pose from round objects -------------------------------------

struct BaseScene {
  Pose2d truth{1.0, 1.5, 0.3};
  Rigid3d world_from_base = PlanarToRigid3(truth);
  // The camera on the arm, 1 m up, looking at `target`.
  Rigid3d BaseFromCameraLookingAt(const Eigen::Vector3d& target_world,
                                  const Eigen::Vector3d& eye_base) const {
    const Rigid3d world_from_camera =
        LookAt(world_from_base * eye_base, target_world, Eigen::Vector3d(0, 0, -1));
    return world_from_base.Inverse() * world_from_camera;
  }
  RoundObjectObservation Circle(const Circle3d& world, const Eigen::Vector3d& eye_base) const {
    RoundObjectObservation o;
    o.kind = ConicObservation::Kind::kCircle;
    o.world_center = world.center;
    o.world_normal = world.normal;
    o.base_from_camera = BaseFromCameraLookingAt(world.center, eye_base);
    const Rigid3d camera_from_world = (world_from_base * o.base_from_camera).Inverse();
    o.camera_center = camera_from_world * world.center;
    o.camera_normal = camera_from_world.rotation * world.normal;
    if (o.camera_normal.dot(o.camera_center) > 0.0) o.camera_normal = -o.camera_normal;
    return o;
  }
  RoundObjectObservation Sphere(const Eigen::Vector3d& center_world,
                                const Eigen::Vector3d& eye_base) const {
    RoundObjectObservation o;
    o.kind = ConicObservation::Kind::kSphere;
    o.world_center = center_world;
    o.base_from_camera = BaseFromCameraLookingAt(center_world, eye_base);
    o.camera_center = (world_from_base * o.base_from_camera).Inverse() * center_world;
    return o;
  }
};

void ExpectPose(const Pose2d& got, const Pose2d& want, double tol) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(WrapAngle(got.theta - want.theta), 0.0, tol);
}

TEST(PlanarBaseFromRound, VerticalCircleFixesXYTheta) {
  BaseScene s;
  Circle3d wall;  // on a wall facing the robot
  wall.center = Eigen::Vector3d(5.0, 2.0, 1.2);
  wall.normal = Eigen::Vector3d(-1.0, 0.0, 0.0);
  wall.radius = 0.1;
  const auto r = PlanarBaseFromRoundObjects({s.Circle(wall, Eigen::Vector3d(0.2, 0.1, 1.0))});
  ASSERT_TRUE(r.ok()) << r.message();
  ExpectPose(r->world_from_base, s.truth, kExactBaseTolerance);
  EXPECT_TRUE(r->theta_observed);
  EXPECT_NE(r->observable.find("x, y, theta"), std::string::npos);
  EXPECT_TRUE(r->alternatives.empty());
  EXPECT_LT(r->max_height_error_m, 1e-12);

  // Unknown normal orientation: the mirror pose through the wall is the other solution.
  PlanarBaseFromRoundOptions options;
  options.normal_faces_viewer = false;
  const auto both = PlanarBaseFromRoundObjects({s.Circle(wall, Eigen::Vector3d(0.2, 0.1, 1.0))},
                                               options);
  ASSERT_TRUE(both.ok());
  ASSERT_EQ(both->alternatives.size(), 1u);
  const Pose2d& p = both->world_from_base;
  const Pose2d& q = both->alternatives[0].first;
  const bool primary_true = std::abs(p.x - s.truth.x) + std::abs(p.y - s.truth.y) < 1e-8;
  ExpectPose(primary_true ? p : q, s.truth, kExactBaseTolerance);
}

TEST(PlanarBaseFromRound, TiltedCircleFixesXYTheta) {
  BaseScene s;
  Circle3d c;
  c.center = Eigen::Vector3d(4.0, 3.0, 0.5);
  c.normal = Eigen::Vector3d(-1.0, -0.5, 1.0).normalized();
  c.radius = 0.2;
  const auto r = PlanarBaseFromRoundObjects({s.Circle(c, Eigen::Vector3d(0.1, 0.0, 1.2))});
  ASSERT_TRUE(r.ok()) << r.message();
  ExpectPose(r->world_from_base, s.truth, kExactBaseTolerance);
}

TEST(PlanarBaseFromRound, HorizontalCircleOrSphereLeaveHeadingUnobservable) {
  BaseScene s;
  Circle3d table;  // on a table top
  table.center = Eigen::Vector3d(3.0, 2.0, 0.7);
  table.normal = Eigen::Vector3d(0.0, 0.0, 1.0);
  table.radius = 0.1;
  const auto circle = s.Circle(table, Eigen::Vector3d(0.2, 0.0, 1.0));
  const auto r = PlanarBaseFromRoundObjects({circle});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("horizontal circle"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("unobservable"), std::string::npos) << r.message();

  const auto sphere = s.Sphere(Eigen::Vector3d(4.0, 1.0, 0.4), Eigen::Vector3d(0.2, 0.0, 1.0));
  const auto rs = PlanarBaseFromRoundObjects({sphere});
  ASSERT_FALSE(rs.ok());
  EXPECT_NE(rs.message().find("a sphere"), std::string::npos) << rs.message();

  // With the heading known, x and y follow.
  PlanarBaseFromRoundOptions options;
  options.heading_prior = s.truth.theta;
  for (const auto& o : {circle, sphere}) {
    const auto p = PlanarBaseFromRoundObjects({o}, options);
    ASSERT_TRUE(p.ok()) << p.message();
    ExpectPose(p->world_from_base, s.truth, kExactBaseTolerance);
    EXPECT_FALSE(p->theta_observed);
    EXPECT_NE(p->observable.find("heading prior"), std::string::npos);
  }
  EXPECT_FALSE(PlanarBaseFromRoundObjects({}).ok());
}

TEST(PlanarBaseFromRound, TwoSpheresFixXYTheta) {
  BaseScene s;
  const auto a = s.Sphere(Eigen::Vector3d(4.0, 1.0, 0.4), Eigen::Vector3d(0.2, 0.0, 1.0));
  const auto b = s.Sphere(Eigen::Vector3d(3.5, 3.0, 0.9), Eigen::Vector3d(0.1, 0.1, 1.1));
  const auto r = PlanarBaseFromRoundObjects({a, b});
  ASSERT_TRUE(r.ok()) << r.message();
  ExpectPose(r->world_from_base, s.truth, kExactBaseTolerance);
  EXPECT_NE(r->observable.find("two or more centres"), std::string::npos);
}

TEST(PlanarBaseFromRound, FromImageConicsThroughTwoPostures) {
  // End to end: a wall circle imaged from two arm postures on one base,
  // candidates from each conic, the pair chosen by eq. (30), then the base.
  BaseScene s;
  const Eigen::Matrix3d k = TestK();
  Circle3d wall;
  wall.center = Eigen::Vector3d(4.0, 2.5, 1.1);
  wall.normal = Eigen::Vector3d(-1.0, -0.2, 0.0).normalized();
  wall.radius = 0.12;
  const Rigid3d base_from_camera1 = s.BaseFromCameraLookingAt(wall.center, {0.2, 0.0, 1.0});
  const Rigid3d base_from_camera2 = s.BaseFromCameraLookingAt(wall.center, {0.3, 0.4, 1.3});
  std::vector<std::vector<CircleCandidate>> cands;
  for (const Rigid3d& bc : {base_from_camera1, base_from_camera2}) {
    const Circle3d in_camera = Transform((s.world_from_base * bc).Inverse(), wall);
    const auto conic = ImageConicOfCircle(k, in_camera.center, in_camera.normal, wall.radius);
    ASSERT_TRUE(conic);
    const auto c = CirclePoseFromConic(*conic, k, wall.radius);
    ASSERT_TRUE(c.ok());
    cands.push_back(*c);
  }
  const auto choice = DisambiguateCircleTwoViews(
      cands[0], cands[1], base_from_camera1.Inverse() * base_from_camera2, wall.radius);
  ASSERT_TRUE(choice.ok()) << choice.message();
  RoundObjectObservation o;
  o.world_center = wall.center;
  o.world_normal = wall.normal;
  o.camera_center = choice->combined.center;
  o.camera_normal = choice->combined.normal;
  o.base_from_camera = base_from_camera1;
  const auto r = PlanarBaseFromRoundObjects({o});
  ASSERT_TRUE(r.ok()) << r.message();
  ExpectPose(r->world_from_base, s.truth, kExactBaseTolerance);
}

}  // namespace
}  // namespace activecal

namespace activecal {
namespace {

TEST(CirclePose, DistortedEdgePointsThroughUndistortion) {
  // A camera with radial distortion: edge points projected through it,
  // undistorted to the pinhole, fitted, posed: the true circle returns.
  Camera camera;
  camera.focal_length = 800.0;
  camera.cx = 320.0;
  camera.cy = 240.0;
  camera.distortion = {-0.2, 0.05, 0.0, 0.0, 0.0};
  Circle3d truth;
  truth.center = Eigen::Vector3d(0.25, 0.1, 1.2);
  truth.normal = Eigen::Vector3d(0.3, -0.2, -1.0).normalized();
  truth.radius = 0.1;
  const Eigen::Vector3d e1 = truth.normal.unitOrthogonal(), e2 = truth.normal.cross(e1);
  std::vector<Eigen::Vector2d> edge;
  for (int i = 0; i < 50; ++i) {
    const double a = 2 * M_PI * i / 50;
    Eigen::Vector2d uv;
    ASSERT_TRUE(camera.Project(truth.center + 0.1 * (std::cos(a) * e1 + std::sin(a) * e2), &uv));
    edge.push_back(uv);
  }
  // Fitted on the distorted points the conic is wrong; undistorted it is exact.
  const auto undistorted = UndistortEdgePoints(camera, edge);
  ASSERT_TRUE(undistorted.ok()) << undistorted.message();
  const auto fit = FitEllipseDirect(*undistorted);
  ASSERT_TRUE(fit.ok());
  const auto cands = CirclePoseFromConic(fit->conic, CalibrationMatrix(camera), truth.radius);
  ASSERT_TRUE(cands.ok());
  EXPECT_LT(BestCandidateError(*cands, truth), 1e-6);  // PixelToNormalized's iteration limit
  const auto raw = FitEllipseDirect(edge);
  ASSERT_TRUE(raw.ok());
  const auto raw_cands = CirclePoseFromConic(raw->conic, CalibrationMatrix(camera), truth.radius);
  ASSERT_TRUE(raw_cands.ok());
  EXPECT_GT(BestCandidateError(*raw_cands, truth), 1e-3);
}

}  // namespace
}  // namespace activecal

namespace activecal {
namespace {

TEST(PlanarBaseFromRound, LandmarkCirclesAndSpheresInTheWorld) {
  LandmarkSection landmark;
  landmark.world_from_landmark =
      Rigid3d::FromAngleAxis(Eigen::Vector3d(0.0, 0.0, M_PI / 2), Eigen::Vector3d(1.0, 2.0, 0.5));
  Circle3d c;
  c.center = Eigen::Vector3d(1.0, 0.0, 0.0);
  c.normal = Eigen::Vector3d(1.0, 0.0, 0.0);
  c.radius = 0.05;
  landmark.circles.push_back(c);
  Sphere3d s;
  s.center = Eigen::Vector3d(0.0, 1.0, 0.2);
  s.radius = 0.03;
  landmark.spheres.push_back(s);
  const Circle3d wc = WorldCircle(landmark, 0);
  EXPECT_LT((wc.center - Eigen::Vector3d(1.0, 3.0, 0.5)).norm(), 1e-12);
  EXPECT_LT((wc.normal - Eigen::Vector3d(0.0, 1.0, 0.0)).norm(), 1e-12);
  EXPECT_EQ(wc.radius, 0.05);
  const Sphere3d ws = WorldSphere(landmark, 0);
  EXPECT_LT((ws.center - Eigen::Vector3d(0.0, 2.0, 0.7)).norm(), 1e-12);
  EXPECT_EQ(ws.radius, 0.03);
}

}  // namespace
}  // namespace activecal
