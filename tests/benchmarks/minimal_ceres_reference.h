// The minimal Ceres program of the refinement's structure, the reference the
// per-solve time is compared with (bundle_benchmark's
// BM_PerSolveVsMinimalCeres): the same unknowns (f, S, cx, cy; the
// hand-eye rotation on Eigen's quaternion manifold and its translation;
// every station's x, y, theta), one residual block per view that computes
// the frame chain once and projects every point and segment of the view,
// residuals whitened by sigma, automatic derivatives, the stations
// eliminated first (Schur), the refinement's tolerances. Written the way a
// Ceres user would write it from the examples (snavely_reprojection_error.h),
// with what the refinement adds left out: distortion, joint offsets, the
// landmark, losses, priors, outlier bookkeeping, conics. So it fits only
// scenes without distortion, points and segments only, base_from_hand
// fixed (the benchmark's synthetic scenes).
#ifndef ACTIVECAL_TESTS_BENCHMARKS_MINIMAL_CERES_REFERENCE_H_
#define ACTIVECAL_TESTS_BENCHMARKS_MINIMAL_CERES_REFERENCE_H_

#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/ceres.h>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/estimate.h"

namespace activecal::minimal {

// One view: its features in the world frame and their pixels.
class ViewCost {
 public:
  ViewCost(const Rigid3d& base_from_hand, double dx, double dy, double sigma_px)
      : hand_from_base_(base_from_hand.Inverse()), dx_(dx), dy_(dy), inv_sigma_(1.0 / sigma_px) {}

  void AddPoint(const Eigen::Vector3d& world, const Eigen::Vector2d& uv) {
    points_.push_back(world);
    uv_.push_back(uv);
  }
  void AddSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector2d& uv1,
                  const Eigen::Vector2d& uv2) {
    segments_.push_back({a, b});
    segment_uv_.push_back({uv1, uv2});
  }
  int NumResiduals() const { return 2 * static_cast<int>(points_.size() + segments_.size()); }

  // parameters: [f, S, cx, cy], hand_from_camera quaternion (x, y, z, w),
  // its translation, the station (x, y, theta).
  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const T* k = parameters[0];
    const Eigen::Map<const Eigen::Quaternion<T>> q_hc(parameters[1]);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_hc(parameters[2]);
    const T* s = parameters[3];
    using std::cos;
    using std::sin;
    // camera_from_world = camera_from_hand * hand_from_base * base_from_world, once per view.
    Eigen::Matrix<T, 3, 3> r_bw;
    r_bw << cos(s[2]), sin(s[2]), T(0), -sin(s[2]), cos(s[2]), T(0), T(0), T(0), T(1);
    const Eigen::Matrix<T, 3, 1> t_bw = -(r_bw * Eigen::Matrix<T, 3, 1>(s[0], s[1], T(0)));
    const Eigen::Matrix<T, 3, 3> r_ch = q_hc.toRotationMatrix().transpose();
    const Eigen::Matrix<T, 3, 3> r_hb = hand_from_base_.RotationMatrix().cast<T>();
    const Eigen::Matrix<T, 3, 1> t_hb = hand_from_base_.translation.cast<T>();
    const Eigen::Matrix<T, 3, 3> r = r_ch * r_hb * r_bw;
    const Eigen::Matrix<T, 3, 1> t = r_ch * (r_hb * t_bw + t_hb - t_hc);
    const T fx = k[1] * k[0] / dx_, fy = k[0] / dy_;
    const auto project = [&](const Eigen::Vector3d& x, Eigen::Matrix<T, 2, 1>* uv) {
      const Eigen::Matrix<T, 3, 1> p = r * x.cast<T>() + t;
      (*uv)[0] = k[2] + fx * p[0] / p[2];
      (*uv)[1] = k[3] + fy * p[1] / p[2];
    };
    int i = 0;
    for (size_t n = 0; n < points_.size(); ++n) {
      Eigen::Matrix<T, 2, 1> uv;
      project(points_[n], &uv);
      residuals[i++] = (uv[0] - uv_[n].x()) * inv_sigma_;
      residuals[i++] = (uv[1] - uv_[n].y()) * inv_sigma_;
    }
    // Without distortion a segment's residuals are its observed pixels'
    // signed distances to the line through its projected end points.
    for (size_t n = 0; n < segments_.size(); ++n) {
      Eigen::Matrix<T, 2, 1> a, b;
      project(segments_[n][0], &a);
      project(segments_[n][1], &b);
      const Eigen::Matrix<T, 2, 1> d = b - a;
      const Eigen::Matrix<T, 2, 1> normal = Eigen::Matrix<T, 2, 1>(-d[1], d[0]) / d.norm();
      for (int e = 0; e < 2; ++e) {
        residuals[i++] = normal.dot(segment_uv_[n][e].cast<T>() - a) * inv_sigma_;
      }
    }
    return true;
  }

 private:
  Rigid3d hand_from_base_;
  double dx_, dy_, inv_sigma_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<Eigen::Vector2d> uv_;
  std::vector<std::array<Eigen::Vector3d, 2>> segments_;
  std::vector<std::array<Eigen::Vector2d, 2>> segment_uv_;
};

// The unknowns, started at `seed`.
struct Parameters {
  std::array<double, 4> intrinsics{};
  std::array<double, 4> rotation{};  // Eigen order x, y, z, w
  std::array<double, 3> translation{};
  std::vector<std::array<double, 3>> stations;
};

struct Problem {
  // On the heap: the ceres::Problem holds pointers into it, so a moved
  // Problem must not move the numbers.
  std::unique_ptr<Parameters> parameters = std::make_unique<Parameters>();
  std::unique_ptr<ceres::Problem> problem;
  std::shared_ptr<ceres::ParameterBlockOrdering> ordering;
};

inline Problem BuildProblem(const Dataset& d, const CalibrationEstimate& seed, double sigma_px) {
  Problem out;
  Parameters& p = *out.parameters;
  p.intrinsics = {seed.camera.focal_length, seed.camera.scale_x, seed.camera.cx, seed.camera.cy};
  const Eigen::Quaterniond& q = seed.hand_from_camera.rotation;
  p.rotation = {q.x(), q.y(), q.z(), q.w()};
  for (int i = 0; i < 3; ++i) p.translation[i] = seed.hand_from_camera.translation[i];
  for (const Rigid3d& w : seed.world_from_base) {
    const Pose2d pose = Rigid3ToPlanar(w);
    p.stations.push_back({pose.x, pose.y, pose.theta});
  }
  out.problem = std::make_unique<ceres::Problem>();
  ceres::Problem& problem = *out.problem;
  problem.AddParameterBlock(p.rotation.data(), 4, new ceres::EigenQuaternionManifold);
  out.ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  const Rigid3d& world_from_landmark = d.landmark.world_from_landmark;
  for (const Observation& o : d.observations) {
    auto* cost = new ViewCost(ObservationBaseFromHand(d.robot.model, o), d.camera.camera.pixel_pitch_x,
                              d.camera.camera.pixel_pitch_y, sigma_px);
    for (const PointObservation& f : o.points) cost->AddPoint(world_from_landmark * d.landmark.points[f.id], f.uv);
    for (const SegmentObservation& f : o.segments) {
      const auto [a, b] = d.landmark.segments[f.id];
      cost->AddSegment(world_from_landmark * d.landmark.points[a], world_from_landmark * d.landmark.points[b], f.uv1,
                       f.uv2);
    }
    auto* function = new ceres::DynamicAutoDiffCostFunction<ViewCost, 4>(cost);
    for (int size : {4, 4, 3, 3}) function->AddParameterBlock(size);
    function->SetNumResiduals(cost->NumResiduals());
    problem.AddResidualBlock(function, nullptr, p.intrinsics.data(), p.rotation.data(), p.translation.data(),
                             p.stations[o.station].data());
  }
  for (auto& s : p.stations) out.ordering->AddElementToGroup(s.data(), 0);
  for (double* block : {p.intrinsics.data(), p.rotation.data(), p.translation.data()}) {
    out.ordering->AddElementToGroup(block, 1);
  }
  return out;
}

inline ceres::Solver::Summary Solve(Problem* p) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;  // 11 unknowns left after the stations
  options.linear_solver_ordering = p->ordering;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-10;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, p->problem.get(), &summary);
  return summary;
}

}  // namespace activecal::minimal

#endif  // ACTIVECAL_TESTS_BENCHMARKS_MINIMAL_CERES_REFERENCE_H_
