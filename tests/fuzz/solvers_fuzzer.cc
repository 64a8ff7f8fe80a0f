// Fuzzes the closed-form solvers' inputs: the bytes become image points and
// landmark points (doubles, NaN and Inf included), fed to the conic fits, the
// circle pose and the line/point solver. Each must return a status or
// solutions that are finite, never crash or abort.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include <Eigen/Core>

#include "estimation/closed_form/circle_pose.h"
#include "estimation/closed_form/line_solver.h"
#include "geometry/conic_fit.h"

namespace {

// Reads doubles from the input, 8 bytes each.
std::vector<double> Doubles(const uint8_t* data, size_t size) {
  std::vector<double> out(size / 8);
  for (size_t i = 0; i < out.size(); ++i) std::memcpy(&out[i], data + 8 * i, 8);
  return out;
}

void Check(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t mode = data[0] % 3;
  const std::vector<double> v = Doubles(data + 1, size - 1);
  if (v.size() > 4096) return 0;
  using namespace activecal;
  if (mode == 0 || mode == 1) {
    std::vector<Eigen::Vector2d> points;
    for (size_t i = 0; i + 1 < v.size(); i += 2) points.emplace_back(v[i], v[i + 1]);
    auto fit = mode == 0 ? FitConicAlgebraic(points) : FitEllipseDirect(points);
    if (fit.ok()) {
      Check(fit->conic.coeffs.allFinite());
      Eigen::Matrix3d k;
      k << 800, 0, 320, 0, 800, 240, 0, 0, 1;
      auto circle = CirclePoseFromConic(fit->conic, k, 0.1);
      if (circle.ok()) {
        for (const auto& c : *circle) Check(c.center.allFinite() && c.normal.allFinite());
      }
    }
  } else {
    // 5 doubles a point correspondence: u, v, x, y, z.
    std::vector<PointCorrespondence> points;
    for (size_t i = 0; i + 4 < v.size(); i += 5) {
      PointCorrespondence p;
      p.uv = Eigen::Vector2d(v[i], v[i + 1]);
      p.point = Eigen::Vector3d(v[i + 2], v[i + 3], v[i + 4]);
      points.push_back(p);
    }
    Camera camera;
    camera.focal_length = 800.0;
    camera.cx = 320.0;
    camera.cy = 240.0;
    const LineSolverSummary summary = SolveLandmarkPoseFromPoints(points, camera);
    if (summary.ok()) {
      for (const LineSolution& s : summary.solutions) {
        Check(s.camera_from_landmark.translation.allFinite() && std::isfinite(s.focal_length) &&
              std::isfinite(s.scale_x));
      }
    }
  }
  return 0;
}
