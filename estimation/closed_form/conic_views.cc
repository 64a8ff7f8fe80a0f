#include "estimation/closed_form/conic_views.h"

#include <cmath>
#include <algorithm>
#include <limits>

#include <glog/logging.h>

#include <Eigen/SVD>

#include "geometry/conic_fit.h"

namespace activecal {
namespace {

constexpr double kNormalWeightM = kCircleNormalWeightM;
// Alternatives kept: those within this factor of the best misfit plus the
// floor (metres), at most this many.
constexpr double kAlternativeFactor = 3.0;
constexpr double kAlternativeFloorM = 1e-4;
constexpr size_t kMaxAlternatives = 4;

struct Correspondence {
  Eigen::Vector3d landmark, camera;
  bool is_normal = false;
};

// Weighted Kabsch: camera_from_landmark minimising the centres' squared
// offsets plus the normals' (weighted); nullopt when they do not fix it.
std::optional<Rigid3d> FitRigid(const std::vector<Correspondence>& c, double* rms) {
  Eigen::Vector3d pl = Eigen::Vector3d::Zero(), pc = Eigen::Vector3d::Zero();
  int np = 0;
  for (const auto& x : c) {
    if (x.is_normal) continue;
    pl += x.landmark;
    pc += x.camera;
    ++np;
  }
  if (np == 0) return std::nullopt;
  pl /= np;
  pc /= np;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (const auto& x : c) {
    if (x.is_normal) {
      h += kNormalWeightM * kNormalWeightM * x.landmark * x.camera.transpose();
    } else {
      h += (x.landmark - pl) * (x.camera - pc).transpose();
    }
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s[1] > 1e-9 * std::max(s[0], 1e-300))) return std::nullopt;
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  const Rigid3d pose(r, pc - r * pl);
  double sum = 0.0;
  for (const auto& x : c) {
    if (!x.is_normal) sum += (pose * x.landmark - x.camera).squaredNorm();
  }
  *rms = std::sqrt(sum / np);
  return pose;
}

}  // namespace

void ApplyRoundAlternative(int a, RoundObjectsInView* view) {
  CHECK_GE(a, 0);
  CHECK_LT(a, static_cast<int>(view->alternatives.size()));
  const RoundPoseAlternative& alt = view->alternatives[a];
  view->camera_from_landmark = alt.camera_from_landmark;
  view->fit_rms_m = alt.fit_rms_m;
  for (size_t j = 0; j < alt.object_index.size(); ++j) {
    LocatedRoundObject& obj = view->objects[alt.object_index[j]];
    obj.chosen = true;
    obj.center = alt.centers[j];
    obj.normal = alt.normals[j];
  }
}

RoundObjectsInView LocateRoundObjects(const Observation& o, const LandmarkSection& l, const Camera& camera) {
  RoundObjectsInView out;
  Camera pinhole = camera;
  pinhole.distortion.fill(0.0);
  const Eigen::Matrix3d k = CalibrationMatrix(pinhole);
  for (const ConicObservation& c : o.conics) {
    const bool circle = c.kind == ConicObservation::Kind::kCircle;
    if (c.id < 0 || c.id >= static_cast<int>(circle ? l.circles.size() : l.spheres.size())) continue;
    auto edge = UndistortEdgePoints(camera, c.edge);
    if (!edge.ok()) continue;
    auto fit = FitEllipseDirect(*edge);
    if (!fit.ok()) continue;
    LocatedRoundObject obj;
    obj.kind = c.kind;
    obj.id = c.id;
    if (circle) {
      auto cand = CirclePoseFromConic(fit->conic, k, l.circles[c.id].radius);
      if (!cand.ok() || cand->empty()) continue;
      obj.candidates = *cand;
    } else {
      auto sphere = SpherePositionFromConic(fit->conic, k, l.spheres[c.id].radius);
      if (!sphere.ok()) continue;
      obj.sphere_center = sphere->center;
      obj.chosen = true;
      obj.center = sphere->center;
    }
    out.objects.push_back(obj);
  }
  // Every combination of circle candidates and normal signs (a landmark
  // normal may point either way): the one one rigid motion fits best.
  std::vector<int> circles;
  for (size_t i = 0; i < out.objects.size(); ++i) {
    if (out.objects[i].kind == ConicObservation::Kind::kCircle) circles.push_back(static_cast<int>(i));
  }
  if (circles.size() > 6) circles.resize(6);  // 4^6 combinations at most
  long combos = 1;
  for (int i : circles) combos *= 2 * static_cast<long>(out.objects[i].candidates.size());
  std::vector<RoundPoseAlternative> all;
  for (long code = 0; code < combos; ++code) {
    std::vector<Correspondence> corr;
    RoundPoseAlternative alt;
    long rest = code;
    for (int i : circles) {
      const int n = 2 * static_cast<int>(out.objects[i].candidates.size());
      const int pick = static_cast<int>(rest % n);
      rest /= n;
      const CircleCandidate& cand = out.objects[i].candidates[pick / 2];
      const Eigen::Vector3d normal = (pick % 2 ? -1.0 : 1.0) * cand.normal;
      const Circle3d& lc = l.circles[out.objects[i].id];
      corr.push_back({lc.center, cand.center, false});
      corr.push_back({lc.normal.normalized(), normal, true});
      alt.object_index.push_back(i);
      alt.centers.push_back(cand.center);
      alt.normals.push_back(normal);
    }
    for (const auto& obj : out.objects) {
      if (obj.kind == ConicObservation::Kind::kSphere) corr.push_back({l.spheres[obj.id].center, obj.center, false});
    }
    double rms = 0.0;
    const auto pose = FitRigid(corr, &rms);
    if (!pose) continue;
    // The normals' misfit counts too (in the same metres).
    double normal_misfit = 0.0;
    for (const auto& x : corr) {
      if (x.is_normal) normal_misfit += (pose->rotation * x.landmark - x.camera).squaredNorm();
    }
    alt.camera_from_landmark = *pose;
    alt.fit_rms_m = rms;
    alt.score_m = std::sqrt(rms * rms + kNormalWeightM * kNormalWeightM * normal_misfit);
    all.push_back(alt);
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const RoundPoseAlternative& a, const RoundPoseAlternative& b) { return a.score_m < b.score_m; });
  // Distinct poses only (the same pose reached by other candidate picks is
  // one alternative), and only those that fit nearly as well as the best:
  // within kAlternativeFactor of its misfit plus an absolute floor.
  for (const RoundPoseAlternative& a : all) {
    if (!out.alternatives.empty() &&
        a.score_m > kAlternativeFactor * out.alternatives.front().score_m + kAlternativeFloorM) {
      break;
    }
    bool distinct = true;
    for (const RoundPoseAlternative& b : out.alternatives) {
      distinct = distinct && (RotationAngleBetween(a.camera_from_landmark.rotation, b.camera_from_landmark.rotation) > 1e-3 ||
                              (a.camera_from_landmark.translation - b.camera_from_landmark.translation).norm() > 1e-6);
    }
    if (distinct) out.alternatives.push_back(a);
    if (out.alternatives.size() >= kMaxAlternatives) break;
  }
  if (!out.alternatives.empty()) ApplyRoundAlternative(0, &out);
  return out;
}

}  // namespace activecal
