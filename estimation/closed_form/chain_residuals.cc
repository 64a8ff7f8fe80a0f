#include "estimation/closed_form/chain_residuals.h"

#include <algorithm>
#include <cmath>

#include "geometry/conic.h"
#include "kinematics/frame_chain.h"

namespace activecal {

Rigid3d ChainWorldFromCamera(const Dataset& dataset, const CalibrationEstimate& e, int k) {
  const Observation& o = dataset.observations[k];
  const Eigen::VectorXd* offsets =
      o.joints && e.joint_offsets.size() == dataset.robot.model.arm.num_joints() ? &e.joint_offsets : nullptr;
  const Rigid3d base_from_hand = ObservationBaseFromHand(dataset.robot.model, o, offsets);
  return WorldFromCamera(e.world_from_base[o.station], base_from_hand, e.hand_from_camera);
}

ChainResiduals EvaluateChain(const Dataset& dataset, const CalibrationEstimate& e) {
  ChainResiduals out;
  out.view_rms_px.assign(dataset.observations.size(), 0.0);
  const LandmarkSection& l = dataset.landmark;
  Camera pinhole = e.camera;
  pinhole.distortion.fill(0.0);
  const Eigen::Matrix3d k_matrix = CalibrationMatrix(pinhole);
  const auto undistort = [&](const Eigen::Vector2d& uv) -> std::optional<Eigen::Vector2d> {
    const auto xn = PixelToNormalized(e.camera, uv);
    if (!xn) return std::nullopt;
    return Eigen::Vector2d(pinhole.cx + pinhole.fx() * xn->x(), pinhole.cy + pinhole.fy() * xn->y());
  };
  double total = 0.0;
  for (size_t k = 0; k < dataset.observations.size(); ++k) {
    const Observation& o = dataset.observations[k];
    if (o.station < 0 || o.station >= static_cast<int>(e.world_from_base.size()) || (!o.joints && !o.base_from_hand)) {
      continue;
    }
    const Rigid3d camera_from_landmark =
        ChainWorldFromCamera(dataset, e, static_cast<int>(k)).Inverse() * l.world_from_landmark;
    double sum = 0.0;
    long n = 0;
    const auto add = [&](double r, int coords) {
      if (!std::isfinite(r) || std::abs(r) > kUnpredictablePx) r = kUnpredictablePx;
      sum += r * r;
      n += coords;
    };
    const auto unpredictable = [&](int coords) {
      ++out.unpredictable;
      sum += coords * kUnpredictablePx * kUnpredictablePx;
      n += coords;
    };
    for (const PointObservation& p : o.points) {
      if (p.id < 0 || p.id >= static_cast<int>(l.points.size())) continue;
      Eigen::Vector2d uv;
      if (!e.camera.Project(camera_from_landmark * l.points[p.id], &uv)) {
        unpredictable(2);
        continue;
      }
      add((uv - p.uv).squaredNorm() > 0 ? (uv - p.uv).norm() : 0.0, 2);
    }
    for (const SegmentObservation& s : o.segments) {
      if (s.id < 0 || s.id >= static_cast<int>(l.segments.size())) continue;
      const auto [ia, ib] = l.segments[s.id];
      const Eigen::Vector3d a = camera_from_landmark * l.points[ia], b = camera_from_landmark * l.points[ib];
      Eigen::Vector2d pa, pb;
      const auto u1 = undistort(s.uv1), u2 = undistort(s.uv2);
      if (!pinhole.Project(a, &pa) || !pinhole.Project(b, &pb) || !u1 || !u2 || (pa - pb).norm() == 0.0) {
        unpredictable(2);
        continue;
      }
      const Eigen::Vector3d line = pa.homogeneous().cross(pb.homogeneous());
      const double scale = line.head<2>().norm();
      const double d1 = line.dot(u1->homogeneous()) / scale, d2 = line.dot(u2->homogeneous()) / scale;
      // Two coordinates, one per end point: their squares sum as a point's would.
      sum += std::min(d1 * d1, kUnpredictablePx * kUnpredictablePx) + std::min(d2 * d2, kUnpredictablePx * kUnpredictablePx);
      n += 2;
    }
    for (const ConicObservation& c : o.conics) {
      std::optional<Conic> image;
      if (c.kind == ConicObservation::Kind::kCircle) {
        if (c.id < 0 || c.id >= static_cast<int>(l.circles.size())) continue;
        const Circle3d& circle = l.circles[c.id];
        const Eigen::Vector3d center = camera_from_landmark * circle.center;
        if (!(center.z() > 0.0)) {
          unpredictable(static_cast<int>(c.edge.size()));
          continue;
        }
        image = ImageConicOfCircle(k_matrix, center, camera_from_landmark.rotation * circle.normal, circle.radius);
      } else {
        if (c.id < 0 || c.id >= static_cast<int>(l.spheres.size())) continue;
        const Sphere3d& sphere = l.spheres[c.id];
        const Eigen::Vector3d center = camera_from_landmark * sphere.center;
        if (!(center.z() > sphere.radius)) {
          unpredictable(static_cast<int>(c.edge.size()));
          continue;
        }
        image = ImageConicOfSphere(k_matrix, center, sphere.radius);
      }
      if (!image) {
        unpredictable(static_cast<int>(c.edge.size()));
        continue;
      }
      for (const Eigen::Vector2d& uv : c.edge) {
        const auto u = undistort(uv);
        if (!u) {
          unpredictable(1);
          continue;
        }
        const double d = image->SampsonDistance(*u);
        sum += std::min(d * d, kUnpredictablePx * kUnpredictablePx);
        n += 1;
      }
    }
    if (n > 0) out.view_rms_px[k] = std::sqrt(sum / n);
    total += sum;
    out.coordinates += n;
  }
  out.rms_px = out.coordinates > 0 ? std::sqrt(total / out.coordinates) : 0.0;
  return out;
}

}  // namespace activecal
