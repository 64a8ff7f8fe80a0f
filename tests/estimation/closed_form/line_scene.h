// Synthetic line/point scenes with exact ground truth for the line solver's
// tests and benchmarks (independent of the simulator).
#ifndef ACTIVECAL_TESTS_ESTIMATION_CLOSED_FORM_LINE_SCENE_H_
#define ACTIVECAL_TESTS_ESTIMATION_CLOSED_FORM_LINE_SCENE_H_

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimation/closed_form/line_solver.h"
#include "geometry/camera.h"
#include "geometry/rigid3.h"

namespace activecal {
namespace testing {

struct LineScene {
  Camera camera;                 // true camera, no distortion
  Rigid3d camera_from_landmark;  // true pose
  std::vector<Eigen::Vector3d> endpoints;         // 2 per line, landmark frame
  std::vector<Eigen::Vector2d> endpoint_pixels;   // their (noisy) images
  std::vector<LineCorrespondence> lines;          // segment i: endpoints 2i, 2i+1
  std::vector<PointCorrespondence> points;        // every endpoint
};

inline Eigen::Vector3d RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized();
}

inline Eigen::Matrix3d RandomRotation(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  return Eigen::AngleAxisd(u(rng), RandomUnit(rng)).toRotationMatrix();
}

// A camera 640 x 480, 9.9 um pixels, f in [6, 12] mm, S in [0.95, 1.05],
// looking at a landmark of size ~1 m from 2.5-7 m (so that it fills the image). Planar landmarks lie in a
// random plane of the landmark frame (so the solver must find it), viewed at
// 15-60 degrees from the plane's normal. All endpoints image inside the frame.
inline LineScene MakeLineScene(std::mt19937& rng, int num_lines, bool planar, double noise_px,
                               bool random_plane_frame = true) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (;;) {
    LineScene s;
    s.camera.pixel_pitch_x = s.camera.pixel_pitch_y = 9.9e-6;
    s.camera.focal_length = 0.006 + 0.006 * u01(rng);
    s.camera.scale_x = 0.95 + 0.1 * u01(rng);
    s.camera.cx = 320.0;
    s.camera.cy = 240.0;
    s.camera.width = 640;
    s.camera.height = 480;
    // Landmark-plane frame P (planar) inside the landmark frame L.
    const Eigen::Matrix3d l_from_p = planar && random_plane_frame ? RandomRotation(rng)
                                                                  : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d l_origin = planar && random_plane_frame ? Eigen::Vector3d(0.3 * RandomUnit(rng))
                                                                  : Eigen::Vector3d::Zero();
    // Viewing direction (from the landmark to the camera), in L.
    Eigen::Vector3d view;
    if (planar) {
      const double tilt = (15.0 + 45.0 * u01(rng)) * M_PI / 180.0, az = 2 * M_PI * u01(rng);
      view = l_from_p * Eigen::Vector3d(std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az),
                                        std::cos(tilt));
    } else {
      view = RandomUnit(rng);
    }
    // Far enough for the whole landmark (radius < 0.9 m) to image inside.
    const double distance = 0.9 * std::max(s.camera.fx(), s.camera.fy()) / 230.0 * (1.0 + 0.5 * u01(rng));
    const Eigen::Vector3d centre_l = l_origin + distance * view;
    // Camera axes: z towards the landmark origin, random roll, small jitter.
    const Eigen::Vector3d z = -view;
    Eigen::Vector3d x = z.unitOrthogonal();
    const double roll = 2 * M_PI * u01(rng);
    x = Eigen::AngleAxisd(roll, z) * x;
    Eigen::Matrix3d landmark_from_camera_r;
    landmark_from_camera_r.col(0) = x;
    landmark_from_camera_r.col(1) = z.cross(x);
    landmark_from_camera_r.col(2) = z;
    landmark_from_camera_r = landmark_from_camera_r * Eigen::AngleAxisd(0.05, RandomUnit(rng)).toRotationMatrix();
    const Rigid3d landmark_from_camera(landmark_from_camera_r, centre_l);
    s.camera_from_landmark = landmark_from_camera.Inverse();
    bool inside = true;
    for (int i = 0; i < 2 * num_lines && inside; ++i) {
      Eigen::Vector3d p(u01(rng) - 0.5, u01(rng) - 0.5, planar ? 0.0 : u01(rng) - 0.5);
      p = l_from_p * p + l_origin;
      Eigen::Vector2d uv;
      if (!s.camera.Project(s.camera_from_landmark * p, &uv) || !s.camera.InImage(uv, 5.0)) inside = false;
      s.endpoints.push_back(p);
      s.endpoint_pixels.push_back(uv + noise_px * Eigen::Vector2d(noise(rng), noise(rng)));
    }
    if (!inside) continue;
    for (int i = 0; i < num_lines; ++i) {
      LineCorrespondence l;
      l.uv1 = s.endpoint_pixels[2 * i];
      l.uv2 = s.endpoint_pixels[2 * i + 1];
      l.point = s.endpoints[2 * i];
      l.direction = (s.endpoints[2 * i + 1] - s.endpoints[2 * i]).normalized();
      s.lines.push_back(l);
    }
    for (size_t i = 0; i < s.endpoints.size(); ++i) {
      PointCorrespondence p;
      p.uv = s.endpoint_pixels[i];
      p.point = s.endpoints[i];
      s.points.push_back(p);
    }
    return s;
  }
}

struct PoseErrors {
  double rotation_rad = 0.0;
  double translation_rel = 0.0;  // |t - t_true| / |t_true|
  double focal_rel = 0.0;
  double scale_rel = 0.0;
};

inline PoseErrors ErrorsOf(const LineScene& s, const Rigid3d& camera_from_landmark, double f, double scale) {
  PoseErrors e;
  e.rotation_rad = RotationAngleBetween(s.camera_from_landmark.rotation, camera_from_landmark.rotation);
  e.translation_rel = (camera_from_landmark.translation - s.camera_from_landmark.translation).norm() /
                      s.camera_from_landmark.translation.norm();
  e.focal_rel = std::abs(f - s.camera.focal_length) / s.camera.focal_length;
  e.scale_rel = std::abs(scale - s.camera.scale_x) / s.camera.scale_x;
  return e;
}

// The best solution (smallest rotation error) of a summary.
inline PoseErrors BestErrors(const LineScene& s, const LineSolverSummary& summary) {
  PoseErrors best;
  best.rotation_rad = 1e9;
  for (const auto& sol : summary.solutions) {
    const PoseErrors e = ErrorsOf(s, sol.camera_from_landmark, sol.focal_length, sol.scale_x);
    if (e.rotation_rad < best.rotation_rad) best = e;
  }
  return best;
}

}  // namespace testing
}  // namespace activecal

#endif  // ACTIVECAL_TESTS_ESTIMATION_CLOSED_FORM_LINE_SCENE_H_
