#include "estimation/closed_form/circle_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace activecal {
namespace {

// The back-projected cone C = K^T Q K, eigen-decomposed with l1 >= l2 > 0 > l3
// and e3 pointing forward (e3.z > 0).
struct Cone {
  double l1 = 0.0, l2 = 0.0, l3 = 0.0;
  Eigen::Vector3d e1, e2, e3;
};

StatusOr<Cone> DecomposeCone(const Conic& conic, const Eigen::Matrix3d& K,
                             const CirclePoseOptions& options, const char* who) {
  CHECK(options.Validate().ok()) << "invalid CirclePoseOptions: " << options.Validate().message();
  if (!conic.coeffs.allFinite() || !conic.IsEllipse()) {
    return Status::Error(std::string(who) + ": the image conic is not a real ellipse");
  }
  Eigen::Matrix3d c = K.transpose() * conic.Normalized().Matrix() * K;
  c /= c.norm();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c);
  Eigen::Vector3d mu = eig.eigenvalues();  // ascending
  Eigen::Matrix3d v = eig.eigenvectors();
  Cone cone;
  const int positive = (mu.array() > 0.0).count();
  if (positive == 2) {
    cone.l1 = mu[2], cone.l2 = mu[1], cone.l3 = mu[0];
    cone.e1 = v.col(2), cone.e2 = v.col(1), cone.e3 = v.col(0);
  } else if (positive == 1) {  // -C has the signature (+, +, -)
    cone.l1 = -mu[0], cone.l2 = -mu[1], cone.l3 = -mu[2];
    cone.e1 = v.col(0), cone.e2 = v.col(1), cone.e3 = v.col(2);
  } else {
    return Status::Error(std::string(who) + ": the back-projected cone is not a real cone");
  }
  if (!(cone.l2 > options.degenerate_tolerance * cone.l1) ||
      !(-cone.l3 > options.degenerate_tolerance * cone.l1)) {
    return Status::Error(std::string(who) +
                         ": the back-projected cone is degenerate (the object's plane passes "
                         "through the optical centre: seen edge-on)");
  }
  if (cone.e3.z() < 0.0) cone.e3 = -cone.e3;
  return cone;
}

Eigen::Vector2d ProjectWithK(const Eigen::Matrix3d& K, const Eigen::Vector3d& p) {
  const Eigen::Vector3d x = K * p;
  return x.head<2>() / x.z();
}

double AngleBetweenLines(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), std::abs(a.dot(b)));
}

}  // namespace

StatusOr<std::vector<CircleCandidate>> CirclePoseFromConic(const Conic& conic,
                                                           const Eigen::Matrix3d& K,
                                                           double radius,
                                                           const CirclePoseOptions& options) {
  const char* who = "circle pose";
  if (!(radius > 0.0) || !std::isfinite(radius)) {
    return Status::Error(std::string(who) + ": the radius must be positive");
  }
  auto cone_or = DecomposeCone(conic, K, options, who);
  if (!cone_or.ok()) return cone_or.status();
  const Cone& cone = *cone_or;
  const double l1 = cone.l1, l2 = cone.l2, l3 = cone.l3;
  const double a = std::sqrt(std::max(0.0, l1 - l2));
  const double b = std::sqrt(l2 - l3);
  const double w = std::sqrt(l1 - l3);
  const double root = std::sqrt(-l1 * l3);
  const bool coincident = (l1 - l2) <= options.coincident_tolerance * (l1 - l3);

  std::vector<CircleCandidate> out;
  for (const double s : {1.0, -1.0}) {
    CircleCandidate cand;
    cand.center = radius / (w * root) * (s * a * l3 * cone.e1 + b * l1 * cone.e3);
    Eigen::Vector3d n = ((a * cone.e1 + s * b * cone.e3) / w).normalized();
    if (n.dot(cand.center) > 0.0) n = -n;  // towards the camera
    cand.normal = n;
    cand.projected_center = ProjectWithK(K, cand.center);
    const auto reprojected = ImageConicOfCircle(K, cand.center, cand.normal, radius);
    cand.residual = reprojected ? ConicDistance(*reprojected, conic)
                                : std::numeric_limits<double>::infinity();
    out.push_back(cand);
    if (coincident) break;
  }
  return out;
}

StatusOr<SpherePoseSummary> SpherePositionFromConic(const Conic& conic, const Eigen::Matrix3d& K,
                                                    double radius,
                                                    const CirclePoseOptions& options) {
  const char* who = "sphere position";
  if (!(radius > 0.0) || !std::isfinite(radius)) {
    return Status::Error(std::string(who) + ": the radius must be positive");
  }
  auto cone_or = DecomposeCone(conic, K, options, who);
  if (!cone_or.ok()) return cone_or.status();
  const Cone& cone = *cone_or;
  // Least squares for the two equal eigenvalues of an exact sphere image.
  const double l = 0.5 * (cone.l1 + cone.l2);
  SpherePoseSummary summary;
  summary.center = radius * std::sqrt((l - cone.l3) / -cone.l3) * cone.e3;
  summary.projected_center = ProjectWithK(K, summary.center);
  summary.eigenvalue_mismatch = (cone.l1 - cone.l2) / (cone.l1 - cone.l3);
  const auto reprojected = ImageConicOfSphere(K, summary.center, radius);
  summary.residual = reprojected ? ConicDistance(*reprojected, conic)
                                 : std::numeric_limits<double>::infinity();
  return summary;
}

Circle3d CombineCircleEstimates(const std::vector<Circle3d>& estimates,
                                const std::vector<Eigen::Vector3d>& camera_positions) {
  CHECK(!estimates.empty());
  CHECK_EQ(estimates.size(), camera_positions.size());
  Eigen::Matrix3d info_sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d info_center = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  double radius_sum = 0.0, weight_sum = 0.0;
  for (size_t k = 0; k < estimates.size(); ++k) {
    const Circle3d& e = estimates[k];
    const Eigen::Vector3d ray = e.center - camera_positions[k];
    const double d = ray.norm();
    CHECK_GT(d, 0.0);
    const Eigen::Vector3d u = ray / d;
    // Across the ray the centre is known to ~d/f per pixel, along it to
    // ~d^2/(f r): information (I - u u^T + (r/d)^2 u u^T) / d^2.
    const double along = (e.radius / d) * (e.radius / d);
    const Eigen::Matrix3d info =
        (Eigen::Matrix3d::Identity() - (1.0 - along) * u * u.transpose()) / (d * d);
    info_sum += info;
    info_center += info * e.center;
    Eigen::Vector3d n = e.normal.normalized();
    if (k > 0 && n.dot(estimates[0].normal) < 0.0) n = -n;
    normal_sum += n / (d * d);
    radius_sum += e.radius / (d * d);
    weight_sum += 1.0 / (d * d);
  }
  Circle3d out;
  out.center = info_sum.ldlt().solve(info_center);
  out.normal = normal_sum.normalized();
  out.radius = radius_sum / weight_sum;
  return out;
}

StatusOr<TwoViewCircleSummary> DisambiguateCircleTwoViews(
    const std::vector<CircleCandidate>& view1, const std::vector<CircleCandidate>& view2,
    const Rigid3d& camera1_from_camera2, double radius, const TwoViewCircleOptions& options) {
  CHECK(options.Validate().ok()) << "invalid TwoViewCircleOptions: " << options.Validate().message();
  if (view1.empty() || view2.empty()) {
    return Status::Error("two-view circle: a view has no circle candidate");
  }
  if (!(radius > 0.0)) return Status::Error("two-view circle: the radius must be positive");
  const Eigen::Matrix3d r12 = camera1_from_camera2.RotationMatrix();
  TwoViewCircleSummary summary;
  summary.score = std::numeric_limits<double>::infinity();
  std::vector<double> best_for_i(view1.size(), std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < view1.size(); ++i) {
    for (size_t j = 0; j < view2.size(); ++j) {
      // Eq. (30): the view-2 circle in camera 1.
      const Eigen::Vector3d c = camera1_from_camera2 * view2[j].center;
      const Eigen::Vector3d n = r12 * view2[j].normal;
      const double score = (view1[i].center - c).norm() / radius +
                           AngleBetweenLines(view1[i].normal, n);
      best_for_i[i] = std::min(best_for_i[i], score);
      if (score < summary.score) {
        summary.score = score;
        summary.index1 = static_cast<int>(i);
        summary.index2 = static_cast<int>(j);
      }
    }
  }
  summary.runner_up_score = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < view1.size(); ++i) {
    if (static_cast<int>(i) != summary.index1) {
      summary.runner_up_score = std::min(summary.runner_up_score, best_for_i[i]);
    }
  }
  if (!(summary.runner_up_score >= options.ambiguity_factor * summary.score) ||
      !(summary.runner_up_score - summary.score >= options.min_margin)) {
    std::ostringstream os;
    os << "two-view circle: ambiguous (the consistency scores " << summary.score << " and "
       << summary.runner_up_score
       << " are too close: the relative motion does not separate the two candidates)";
    return Status::Error(os.str());
  }
  Circle3d e1, e2;
  e1.center = view1[summary.index1].center;
  e1.normal = view1[summary.index1].normal;
  e1.radius = radius;
  e2.center = camera1_from_camera2 * view2[summary.index2].center;
  e2.normal = r12 * view2[summary.index2].normal;
  e2.radius = radius;
  summary.combined =
      CombineCircleEstimates({e1, e2}, {Eigen::Vector3d::Zero(), camera1_from_camera2.translation});
  return summary;
}

namespace {

struct PlanarSolution {
  Pose2d pose;
  double rms_center_m = 0.0;
  double cost = 0.0;  // rms_center_m plus the normals' misfit (weighted, m)
};

Eigen::Vector2d Rotate2(double theta, const Eigen::Vector2d& p) {
  const double c = std::cos(theta), s = std::sin(theta);
  return Eigen::Vector2d(c * p.x() - s * p.y(), s * p.x() + c * p.y());
}

}  // namespace

StatusOr<PlanarBaseFromRoundSummary> PlanarBaseFromRoundObjects(
    const std::vector<RoundObjectObservation>& objects, const PlanarBaseFromRoundOptions& options) {
  CHECK(options.Validate().ok()) << "invalid PlanarBaseFromRoundOptions: " << options.Validate().message();
  const char* who = "base pose from round objects";
  if (objects.empty()) return Status::Error(std::string(who) + ": no round object observed");

  // Centres: world (a) and base (b) frames; normals of circles that are not
  // horizontal give directions (na, nb).
  std::vector<Eigen::Vector2d> a, b, na, nb;
  double max_height_error = 0.0;
  for (const auto& o : objects) {
    const Eigen::Vector3d cb = o.base_from_camera * o.camera_center;
    a.push_back(o.world_center.head<2>());
    b.push_back(cb.head<2>());
    max_height_error = std::max(max_height_error, std::abs(o.world_center.z() - cb.z()));
    if (o.kind == ConicObservation::Kind::kCircle) {
      const Eigen::Vector3d nw = o.world_normal.normalized();
      const Eigen::Vector3d nbase = o.base_from_camera.rotation * o.camera_normal.normalized();
      if (nw.head<2>().norm() >= options.min_horizontal_normal &&
          nbase.head<2>().norm() >= options.min_horizontal_normal &&
          nw.head<2>().norm() > 0.0) {
        na.push_back(nw.head<2>());
        nb.push_back(nbase.head<2>());
      }
    }
  }
  const int n = static_cast<int>(a.size());
  Eigen::Vector2d a_mean = Eigen::Vector2d::Zero(), b_mean = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) {
    a_mean += a[i] / n;
    b_mean += b[i] / n;
  }
  double spread = 0.0;
  for (int i = 0; i < n; ++i) spread = std::max(spread, (a[i] - a_mean).norm());

  PlanarBaseFromRoundSummary summary;
  summary.max_height_error_m = max_height_error;
  const bool heading_from_normals = !na.empty();
  const bool heading_from_centers = spread >= options.min_center_spread_m;
  std::vector<PlanarSolution> solutions;
  auto finish = [&](double theta) {
    PlanarSolution s;
    s.pose.theta = WrapAngle(theta);
    const Eigen::Vector2d t = a_mean - Rotate2(s.pose.theta, b_mean);
    s.pose.x = t.x();
    s.pose.y = t.y();
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += (Rotate2(s.pose.theta, b[i]) + t - a[i]).squaredNorm();
    s.rms_center_m = std::sqrt(sum / n);
    return s;
  };

  if (!heading_from_normals && !heading_from_centers) {
    if (!options.heading_prior) {
      std::ostringstream os;
      os << who << ": unobservable heading: "
         << (n == 1 ? (objects[0].kind == ConicObservation::Kind::kSphere ? "a sphere"
                                                                           : "a horizontal circle")
                    : "spheres and horizontal circles on one vertical axis")
         << " fix only 2 of x, y, theta (the base may turn about the vertical axis through ("
         << a_mean.x() << ", " << a_mean.y()
         << ")); give a heading prior, a circle that is not horizontal, or a second object";
      return Status::Error(os.str());
    }
    const PlanarSolution s = finish(*options.heading_prior);
    summary.world_from_base = s.pose;
    summary.rms_center_m = s.rms_center_m;
    summary.theta_observed = false;
    summary.observable =
        "x, y given the heading prior (the heading is unobservable from these objects)";
    return summary;
  }

  // theta maximises sum w (R(theta) b) . a over direction pairs: centred
  // centres and (weighted) horizontal normals. Sign flips of the normals are
  // enumerated when their orientation is not known.
  const int num_normals = static_cast<int>(na.size());
  const int flips = options.normal_faces_viewer ? 1 : (1 << std::min(num_normals, 10));
  for (int mask = 0; mask < flips; ++mask) {
    double sin_sum = 0.0, cos_sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p = b[i] - b_mean, q = a[i] - a_mean;
      cos_sum += p.dot(q);
      sin_sum += p.x() * q.y() - p.y() * q.x();
    }
    for (int k = 0; k < num_normals; ++k) {
      const double sign = ((mask >> k) & 1) ? -1.0 : 1.0;
      const Eigen::Vector2d p = nb[k] * options.normal_weight_m;
      const Eigen::Vector2d q = sign * na[k] * options.normal_weight_m;
      cos_sum += p.dot(q);
      sin_sum += p.x() * q.y() - p.y() * q.x();
    }
    PlanarSolution solution = finish(std::atan2(sin_sum, cos_sum));
    // Misfit of the normals with this solution's signs, in the same units.
    double normal_sum = 0.0;
    for (int k = 0; k < num_normals; ++k) {
      const double sign = ((mask >> k) & 1) ? -1.0 : 1.0;
      normal_sum += (Rotate2(solution.pose.theta, nb[k]) - sign * na[k]).squaredNorm();
    }
    solution.cost = solution.rms_center_m +
                    options.normal_weight_m * std::sqrt(normal_sum / std::max(1, num_normals));
    solutions.push_back(solution);
  }
  std::stable_sort(solutions.begin(), solutions.end(),
                   [](const PlanarSolution& x, const PlanarSolution& y) { return x.cost < y.cost; });
  summary.world_from_base = solutions[0].pose;
  summary.rms_center_m = solutions[0].rms_center_m;
  summary.theta_observed = true;
  summary.observable = heading_from_normals ? "x, y, theta (heading from a circle's normal)"
                                            : "x, y, theta (heading from two or more centres)";
  for (size_t k = 1; k < solutions.size(); ++k) {
    const Pose2d& p = solutions[k].pose;
    const Pose2d& q = solutions[0].pose;
    if (std::abs(p.x - q.x) + std::abs(p.y - q.y) + std::abs(WrapAngle(p.theta - q.theta)) > 1e-12) {
      summary.alternatives.emplace_back(p, solutions[k].rms_center_m);
    }
  }
  return summary;
}

StatusOr<std::vector<Eigen::Vector2d>> UndistortEdgePoints(
    const Camera& camera, const std::vector<Eigen::Vector2d>& edge) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(edge.size());
  for (size_t i = 0; i < edge.size(); ++i) {
    const auto xn = PixelToNormalized(camera, edge[i]);
    if (!xn) {
      std::ostringstream os;
      os << "undistorting edge point " << i << " (" << edge[i].x() << ", " << edge[i].y()
         << "): the distortion model does not invert there";
      return Status::Error(os.str());
    }
    out.emplace_back(camera.cx + camera.fx() * xn->x(), camera.cy + camera.fy() * xn->y());
  }
  return out;
}

Circle3d WorldCircle(const LandmarkSection& landmark, int id) {
  CHECK(id >= 0 && id < static_cast<int>(landmark.circles.size())) << "circle id " << id;
  const Circle3d& c = landmark.circles[id];
  Circle3d out;
  out.center = landmark.world_from_landmark * c.center;
  out.normal = (landmark.world_from_landmark.rotation * c.normal).normalized();
  out.radius = c.radius;
  return out;
}

Sphere3d WorldSphere(const LandmarkSection& landmark, int id) {
  CHECK(id >= 0 && id < static_cast<int>(landmark.spheres.size())) << "sphere id " << id;
  Sphere3d out;
  out.center = landmark.world_from_landmark * landmark.spheres[id].center;
  out.radius = landmark.spheres[id].radius;
  return out;
}

}  // namespace activecal
