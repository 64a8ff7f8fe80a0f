#include "estimation/closed_form/chain_closed_form.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <tuple>
#include <utility>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "estimation/closed_form/chain_residuals.h"
#include "estimation/closed_form/conic_views.h"
#include "estimation/closed_form/minimize_1d.h"
#include "estimation/closed_form/planar_pose.h"
#include "estimation/closed_form/point_thinning.h"
#include "estimation/dataset/threads.h"
#include "kinematics/frame_chain.h"

namespace activecal {

Status ChainClosedFormOptions::Validate() const {
  for (const Status& s : {per_view.Validate(), hand_eye.Validate(), planar_intrinsics.Validate(), station.Validate()}) {
    if (!s.ok()) return s;
  }
  if (!(focal_search_range > 1.0)) return Status::Error("focal_search_range must be > 1");
  if (focal_search_evaluations < 3) return Status::Error("focal_search_evaluations must be >= 3");
  if (!(search_tolerance > 0.0 && search_tolerance < 0.5))
    return Status::Error("search_tolerance must be in (0, 0.5)");
  if (passes < 1) return Status::Error("passes must be >= 1");
  if (threads < 1) return Status::Error("threads must be >= 1");
  return Status::Ok();
}

namespace {

// Step 5 searches f from this many of the best combinations.
constexpr size_t kSearchedCandidates = 2;

// The name of Zhang's candidate (PlanarCandidate), "planar homographies
// (fx, fy, cx, cy)" and the like.
constexpr const char* kPlanarHomographies = "planar homographies";

// Whether a combination's intrinsics come from the planar homographies:
// Zhang's own, or their principal point with another candidate's f ("planar
// homographies' principal point, ..."). On the 28-view 24 x 17 board the
// latter leads the first pass (the lens's distortion biases Zhang's f), and
// step 5's search from it changed neither pass's result: the distortion
// pass's winner, Zhang's own, is the same with or without it (and so is the
// first pass's alone, without the distortion pass).
bool HomographyIntrinsics(const std::string& name) { return name.rfind(kPlanarHomographies, 0) == 0; }
// Points a view keeps for the candidates' scores and the one-dimensional
// searches (SearchData): a view's pose has 6 degrees of freedom, so 24
// points spread over the image fix it nearly as well as 400 do, at a
// twentieth of the cost of every per-point step (the stations' generalized
// camera, the located points, the paper's RANSAC, the scores).
constexpr size_t kSearchPointsPerView = 24;
// Later passes (from an estimate a full search already gave) search the
// same range to the same tolerance with at most 3/5 of the evaluations (at
// least kMinLaterEvaluations). Brent's method ends most searches in 8-12
// evaluations either way (the bundled corridor: 8-11 in the first pass,
// 8-12 in the second), so the cap binds only on a rough profile; a tenth of
// the range instead lost 0.5 % of the corridor's 20-trial closed form at
// 1 px (the second pass may still move f far).
constexpr double kLaterSearchEvaluations = 0.6;
constexpr int kMinLaterEvaluations = 8;
// The best candidates scored on the thinned data are scored again on every
// feature before the search and the choice.
constexpr size_t kRescoredCandidates = 4;

bool HasChain(const Observation& o) { return o.joints.has_value() || o.base_from_hand.has_value(); }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Every view's pose with the intrinsics of `camera` known: the paper's
// line/point solution, and the round objects' where a view has no points or
// lines.
struct ViewPoses {
  ClosedFormSeed seed;  // the line/point views (status per view)
  std::vector<std::optional<Rigid3d>> world_from_camera;
  std::vector<RoundObjectsInView> round;
  // The view's pose is its round objects' (no points or lines gave one).
  std::vector<char> posed_by_round;
};

// A view's pose from its points with the intrinsics known: IPPE for
// coplanar points (planar_pose.h), OpenCV's SQPNP otherwise, on the
// undistorted rays; far
// from a small landmark it keeps the landmark's position (across and along
// the line of sight) where a linear solution does not. Nullopt for fewer
// than 4 points or a failure.
std::optional<Rigid3d> PnpPose(const Observation& o, const LandmarkSection& l, const Camera& camera) {
  std::vector<Eigen::Vector3d> object;
  std::vector<Eigen::Vector2d> image;
  for (const PointObservation& p : o.points) {
    if (p.id < 0 || p.id >= static_cast<int>(l.points.size())) continue;
    const auto ray = Unproject(camera, p.uv);
    if (!ray) continue;
    object.push_back(l.points[p.id]);
    image.emplace_back(ray->x(), ray->y());
  }
  if (object.size() < 4) return std::nullopt;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& x : object) centroid += x;
  centroid /= static_cast<double>(object.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& x : object) scatter += (x - centroid) * (x - centroid).transpose();
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
  if (ev[0] <= 1e-10 * ev[2]) {
    // Planar: IPPE (planar_pose.h), OpenCV's SOLVEPNP_IPPE without its
    // allocations (this runs for every view at every trial camera).
    const auto planar = SolvePlanarPose(object, image);
    if (!planar.ok()) return std::nullopt;
    const Rigid3d& pose = planar->front().camera_from_landmark;
    if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite()) return std::nullopt;
    return pose;
  }
  std::vector<cv::Point3d> cv_object;
  std::vector<cv::Point2d> cv_image;
  for (size_t i = 0; i < object.size(); ++i) {
    cv_object.emplace_back(object[i].x(), object[i].y(), object[i].z());
    cv_image.emplace_back(image[i].x(), image[i].y());
  }
  cv::Mat rvec, tvec;
  bool ok = false;
  try {
    ok = cv::solvePnP(cv_object, cv_image, cv::Matx33d::eye(), cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_SQPNP);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) return std::nullopt;
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Eigen::Matrix3d rot;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) rot(a, b) = r.at<double>(a, b);
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  if (!rot.allFinite() || !t.allFinite()) return std::nullopt;
  return Rigid3d(rot, t);
}

ViewPoses SolveViews(const Dataset& dataset, const Camera& camera, const ChainClosedFormOptions& options) {
  ViewPoses out;
  const int n = static_cast<int>(dataset.observations.size());
  out.world_from_camera.assign(n, std::nullopt);
  out.round.resize(n);
  out.posed_by_round.assign(n, 0);
  Dataset with_camera = dataset;
  with_camera.camera.camera = camera;
  ClosedFormOptions known = options.per_view;
  known.solver.estimate_intrinsics = false;
  known.resolve_with_median_intrinsics = false;
  // PnP first; the paper's line/point solution only where a view has no
  // PnP pose (segments only, too few points): it costs far more per view.
  std::vector<std::optional<Rigid3d>> pnp(n);
  bool need_paper = false;
  for (int k = 0; k < n; ++k) {
    pnp[k] = PnpPose(dataset.observations[k], dataset.landmark, camera);
    const Observation& o = dataset.observations[k];
    need_paper = need_paper || (!pnp[k] && (!o.points.empty() || !o.segments.empty()));
  }
  StatusOr<ClosedFormSeed> views = Status::Error("not needed: every view has its PnP pose");
  if (need_paper) views = SolveViewsClosedForm(with_camera, known);
  if (views.ok()) out.seed = *views;
  const Rigid3d& world_from_landmark = dataset.landmark.world_from_landmark;
  for (int k = 0; k < n; ++k) {
    const Observation& o = dataset.observations[k];
    if (pnp[k]) {
      out.world_from_camera[k] = world_from_landmark * pnp[k]->Inverse();
    } else if (views.ok() && views->views[k].ok()) {
      out.world_from_camera[k] = views->world_from_camera[k];
    }
    if (!o.conics.empty()) {
      out.round[k] = LocateRoundObjects(o, dataset.landmark, camera);
      if (!out.world_from_camera[k] && out.round[k].camera_from_landmark) {
        out.world_from_camera[k] = world_from_landmark * out.round[k].camera_from_landmark->Inverse();
        out.posed_by_round[k] = 1;
      }
    }
  }
  return out;
}

// Observations with a chain, per station.
std::vector<std::vector<int>> StationViews(const Dataset& dataset) {
  std::vector<std::vector<int>> out(dataset.stations.size());
  for (size_t k = 0; k < dataset.observations.size(); ++k) {
    const Observation& o = dataset.observations[k];
    if (o.station < 0 || o.station >= static_cast<int>(out.size()) || !HasChain(o)) continue;
    out[o.station].push_back(static_cast<int>(k));
  }
  return out;
}

// AX = XB over every pair of posed views at each station.
std::vector<MotionPair> MotionPairs(const Dataset& dataset, const ViewPoses& views,
                                    const std::vector<std::vector<int>>& station_views) {
  std::vector<MotionPair> pairs;
  for (const std::vector<int>& ks : station_views) {
    for (size_t a = 0; a < ks.size(); ++a) {
      for (size_t b = a + 1; b < ks.size(); ++b) {
        const int i = ks[a], j = ks[b];
        if (!views.world_from_camera[i] || !views.world_from_camera[j]) continue;
        const Rigid3d hand_i = ObservationBaseFromHand(dataset.robot.model, dataset.observations[i]);
        const Rigid3d hand_j = ObservationBaseFromHand(dataset.robot.model, dataset.observations[j]);
        MotionPair p;
        p.hand_motion = hand_j.Inverse() * hand_i;
        p.camera_motion = views.world_from_camera[j]->Inverse() * *views.world_from_camera[i];
        pairs.push_back(p);
      }
    }
  }
  return pairs;
}

Rigid3d OnBase(BaseType base, const Rigid3d& w) {
  return base == BaseType::kPlanar ? PlanarToRigid3(Rigid3ToPlanar(w)) : w;
}

// The paper's station: the mean of the views' eq. (6) poses.
StatusOr<Rigid3d> MeanStation(const Dataset& dataset, const ViewPoses& views, const std::vector<int>& ks,
                              const Rigid3d& hand_from_camera) {
  std::vector<Rigid3d> poses;
  for (int k : ks) {
    if (!views.world_from_camera[k]) continue;
    poses.push_back(WorldFromBase(*views.world_from_camera[k],
                                  ObservationBaseFromHand(dataset.robot.model, dataset.observations[k]),
                                  hand_from_camera));
  }
  if (poses.empty()) return Status::Error("no view of the station has a pose");
  return OnBase(dataset.robot.model.base, MeanPose(poses));
}

// The station's features for the generalized-camera solve.
StationFeatures Features(const Dataset& dataset, const Camera& camera, const ViewPoses& views,
                         const std::vector<int>& ks, const Rigid3d& hand_from_camera) {
  StationFeatures f;
  const LandmarkSection& l = dataset.landmark;
  for (size_t v = 0; v < ks.size(); ++v) {
    const Observation& o = dataset.observations[ks[v]];
    const int view = static_cast<int>(v);
    f.camera_from_base.push_back(
        (ObservationBaseFromHand(dataset.robot.model, o) * hand_from_camera).Inverse());
    for (const PointObservation& p : o.points) {
      if (p.id < 0 || p.id >= static_cast<int>(l.points.size())) continue;
      const auto ray = Unproject(camera, p.uv);
      if (!ray) continue;
      f.rays.push_back({view, *ray, l.points[p.id]});
    }
    for (const SegmentObservation& s : o.segments) {
      if (s.id < 0 || s.id >= static_cast<int>(l.segments.size())) continue;
      const auto r1 = Unproject(camera, s.uv1), r2 = Unproject(camera, s.uv2);
      if (!r1 || !r2) continue;
      const Eigen::Vector3d normal = r1->cross(*r2);
      if (!(normal.norm() > 0.0)) continue;
      const auto [a, b] = l.segments[s.id];
      f.plane_points.push_back({view, normal.normalized(), l.points[a]});
      f.plane_points.push_back({view, normal.normalized(), l.points[b]});
    }
    for (const LocatedRoundObject& obj : views.round[ks[v]].objects) {
      if (!obj.chosen) continue;
      StationFeatures::Located loc;
      loc.view = view;
      loc.camera_point = obj.center;
      if (obj.kind == ConicObservation::Kind::kCircle) {
        loc.landmark_point = l.circles[obj.id].center;
        loc.has_normal = true;
        loc.camera_normal = obj.normal;
        loc.landmark_normal = l.circles[obj.id].normal.normalized();
      } else {
        loc.landmark_point = l.spheres[obj.id].center;
      }
      f.located.push_back(loc);
    }
  }
  return f;
}

// An unposed view's choices of its circles (ResolveRoundAmbiguity) on a
// planar base: every combination of each circle's candidate and normal sign
// (4^3 at most), each giving the station alone from base_from_camera: the
// heading that turns the first circle's normal, seen from the base, onto
// its horizontal direction in the world, then the position that puts its
// centre on the world's. `misfit_m`: the RMS misfit of every chosen
// circle's centre and (0.1 m per radian) normal, and the view's located
// spheres, at that station. A spatial base gets none (one circle leaves its
// rotation about the normal free), nor does a circle whose normal is near
// the vertical (the heading is free).
template <typename Option>
std::vector<Option> UnposedCircleOptions(const Dataset& dataset, int k, const Rigid3d& base_from_camera,
                                         const RoundObjectsInView& round) {
  constexpr size_t kMaxCircles = 3;
  constexpr double kNormalWeightM = kCircleNormalWeightM;
  constexpr double kMinHorizontal = 0.1;  // sin of the normal's angle from the vertical
  std::vector<Option> out;
  if (dataset.robot.model.base != BaseType::kPlanar) return out;
  std::vector<int> circles;
  for (size_t i = 0; i < round.objects.size() && circles.size() < kMaxCircles; ++i) {
    const LocatedRoundObject& obj = round.objects[i];
    if (obj.kind == ConicObservation::Kind::kCircle && !obj.candidates.empty()) circles.push_back(static_cast<int>(i));
  }
  if (circles.empty()) return out;
  const LandmarkSection& l = dataset.landmark;
  const Rigid3d& world_from_landmark = l.world_from_landmark;
  long combos = 1;
  for (int i : circles) combos *= 2 * static_cast<long>(round.objects[i].candidates.size());
  for (long code = 0; code < combos; ++code) {
    Option option;
    option.view = k;
    long rest = code;
    for (int i : circles) {
      const LocatedRoundObject& obj = round.objects[i];
      const int n = 2 * static_cast<int>(obj.candidates.size());
      const int pick = static_cast<int>(rest % n);
      rest /= n;
      const CircleCandidate& cand = obj.candidates[pick / 2];
      option.back += pick % 2;  // the candidate's normal points towards the camera
      option.circles.emplace_back(i, cand.center, (pick % 2 ? -1.0 : 1.0) * cand.normal);
    }
    // The first circle fixes the station.
    const auto& [first, center, normal] = option.circles.front();
    const Circle3d& c0 = l.circles[round.objects[first].id];
    const Eigen::Vector3d n_world = world_from_landmark.rotation * c0.normal.normalized();
    const Eigen::Vector3d n_base = base_from_camera.rotation * normal;
    if (n_world.head<2>().norm() < kMinHorizontal || n_base.head<2>().norm() < kMinHorizontal) continue;
    const double theta = std::atan2(n_world.y(), n_world.x()) - std::atan2(n_base.y(), n_base.x());
    const Eigen::Matrix3d rz = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Eigen::Vector3d t = world_from_landmark * c0.center - rz * (base_from_camera * center);
    t.z() = 0.0;
    option.station = Rigid3d(rz, t);
    const Rigid3d camera_from_landmark = (option.station * base_from_camera).Inverse() * world_from_landmark;
    double sum = 0.0;
    int terms = 0;
    for (const auto& [index, c, nc] : option.circles) {
      const Circle3d& lc = l.circles[round.objects[index].id];
      sum += (camera_from_landmark * lc.center - c).squaredNorm() +
             kNormalWeightM * kNormalWeightM * (camera_from_landmark.rotation * lc.normal.normalized() - nc).squaredNorm();
      ++terms;
    }
    for (const LocatedRoundObject& obj : round.objects) {
      if (obj.kind != ConicObservation::Kind::kSphere || !obj.chosen) continue;
      sum += (camera_from_landmark * l.spheres[obj.id].center - obj.center).squaredNorm();
      ++terms;
    }
    option.misfit_m = std::sqrt(sum / terms);
    out.push_back(option);
  }
  return out;
}

// The paper's two-view disambiguation (eq. 30) over a whole station: where
// a view's round objects leave more than one pose (RoundPoseAlternative),
// the arm's known motion between the views decides. With the hand-eye x,
// every alternative of every view gives the station a pose (eq. 6); the one
// alternative per view that agrees best with the others is kept: each
// alternative in turn is the anchor, every other view takes its alternative
// nearest the anchor, and the anchor of the smallest total disagreement
// wins. Views posed by their points count with their one pose. A landmark
// symmetric under a half turn (two coplanar circles) leaves the whole
// station ambiguous, since every view flips alike; a planar base's floor
// decides then (the flipped station is off the floor), a spatial base
// keeps the views' best fits.
// A view whose round objects do not fix its pose (one circle: its rotation
// about the normal is free) still locates each circle, twice over (the
// cone's two sections, and the normal's sign): every such choice with the
// hand-eye x and the arm's pose gives the station on its own (the circle's
// centre and normal, station_pose.h), or none where the choice cannot be
// (a spatial base, a normal along the floor's axis); the same vote then
// picks one choice per view, and the chosen circles enter the stations'
// generalized-camera solve (Features), the view itself staying unposed.
void ResolveRoundAmbiguity(const Dataset& dataset, const std::vector<std::vector<int>>& station_views,
                           const Rigid3d& x, ViewPoses* views) {
  const Rigid3d& world_from_landmark = dataset.landmark.world_from_landmark;
  for (const std::vector<int>& ks : station_views) {
    struct Option {
      int view = 0, alternative = -1;  // -1: the view's fixed pose, or its circles' choice below
      Rigid3d station;
      // An unposed view's circles as chosen: (object index, centre, normal).
      std::vector<std::tuple<int, Eigen::Vector3d, Eigen::Vector3d>> circles;
      double misfit_m = 0.0;  // of that choice at its own station
      int back = 0;  // circles whose landmark normal points away from the camera, as chosen
    };
    std::vector<std::vector<Option>> per_view;
    bool ambiguous = false;
    for (int k : ks) {
      const Rigid3d base_from_hand = ObservationBaseFromHand(dataset.robot.model, dataset.observations[k]);
      const RoundObjectsInView& round = views->round[k];
      // A view posed by its round objects alone has alternatives to choose from.
      const bool from_round = views->posed_by_round[k] && round.alternatives.size() > 1;
      std::vector<Option> options;
      if (from_round) {
        ambiguous = true;
        for (size_t a = 0; a < round.alternatives.size(); ++a) {
          const Rigid3d wc = world_from_landmark * round.alternatives[a].camera_from_landmark.Inverse();
          options.push_back({k, static_cast<int>(a), WorldFromBase(wc, base_from_hand, x), {}, 0.0});
        }
      } else if (views->world_from_camera[k]) {
        options.push_back({k, -1, WorldFromBase(*views->world_from_camera[k], base_from_hand, x), {}, 0.0});
      } else {
        options = UnposedCircleOptions<Option>(dataset, k, base_from_hand * x, round);
        ambiguous = ambiguous || !options.empty();
      }
      if (!options.empty()) per_view.push_back(options);
    }
    if (!ambiguous) continue;
    // Disagreement of two station poses: metres plus radians at the
    // landmark's distance from the station (1 m at least).
    const auto distance = [&](const Rigid3d& a, const Rigid3d& b) {
      const double lever = std::max(1.0, (a.translation - world_from_landmark.translation).norm());
      return (a.translation - b.translation).norm() + lever * RotationAngleBetween(a.rotation, b.rotation);
    };
    double best_total = std::numeric_limits<double>::infinity();
    int best_back = std::numeric_limits<int>::max();
    std::vector<int> best_pick;
    for (const std::vector<Option>& anchor_view : per_view) {
      for (const Option& anchor : anchor_view) {
        // A planar base stands on the floor: a pose off it (height, tilt)
        // counts against the anchor in every view.
        double total = 0.0;
        if (dataset.robot.model.base == BaseType::kPlanar) {
          const Rigid3d& a = anchor.station;
          const double lever = std::max(1.0, (a.translation - world_from_landmark.translation).norm());
          const double tilt = std::acos(std::clamp((a.rotation * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
          total += static_cast<double>(per_view.size()) * (std::abs(a.translation.z()) + lever * tilt);
        }
        std::vector<int> pick;
        int back = 0;
        for (const std::vector<Option>& options : per_view) {
          const auto cost = [&](const Option& o) { return distance(o.station, anchor.station) + o.misfit_m; };
          size_t nearest = 0;
          for (size_t a = 1; a < options.size(); ++a) {
            if (cost(options[a]) < cost(options[nearest])) nearest = a;
          }
          total += cost(options[nearest]);
          back += options[nearest].back;
          pick.push_back(static_cast<int>(nearest));
        }
        // A tie (to rounding) is the landmark's own symmetry: one circle
        // seen in every view, its normal along the floor, is the same
        // circle to a station half-turned about the vertical through its
        // centre. The data cannot choose; the side the landmark's normal
        // points to is taken (FORMAT.md), and the refinement's search for
        // other minima (global_search.h) states the other.
        const double tie = 1e-9 + 1e-6 * std::min(total, best_total);
        if (total < best_total - tie || (total <= best_total + tie && back < best_back)) {
          best_total = total;
          best_back = back;
          best_pick = pick;
        }
      }
    }
    for (size_t v = 0; v < per_view.size(); ++v) {
      const Option& chosen = per_view[v][static_cast<size_t>(best_pick[v])];
      const int k = chosen.view;
      for (const auto& [index, center, normal] : chosen.circles) {
        LocatedRoundObject& obj = views->round[k].objects[static_cast<size_t>(index)];
        obj.chosen = true;
        obj.center = center;
        obj.normal = normal;
      }
      if (chosen.alternative < 0) continue;
      ApplyRoundAlternative(chosen.alternative, &views->round[k]);
      views->world_from_camera[k] = world_from_landmark * views->round[k].camera_from_landmark->Inverse();
    }
  }
}

bool HasRoundAlternatives(const ViewPoses& views) {
  for (const RoundObjectsInView& r : views.round) {
    if (r.alternatives.size() > 1) return true;
  }
  return false;
}

CalibrationEstimate MakeEstimate(const Dataset& dataset, const Camera& camera, const Rigid3d& hand_from_camera,
                                 const std::vector<Rigid3d>& stations) {
  CalibrationEstimate e = NominalCalibration(dataset);
  e.camera = camera;
  e.camera.width = dataset.camera.width;
  e.camera.height = dataset.camera.height;
  e.hand_from_camera = hand_from_camera;
  e.world_from_base = stations;
  return e;
}

// Stations solved from all postures (generalized camera); a station that
// cannot be solved so takes `fallback`'s pose when given.
StatusOr<std::vector<Rigid3d>> GeneralizedStations(const Dataset& dataset, const Camera& camera,
                                                   const ViewPoses& views,
                                                   const std::vector<std::vector<int>>& station_views,
                                                   const Rigid3d& hand_from_camera,
                                                   const StationPoseOptions& options,
                                                   const std::vector<Rigid3d>* fallback) {
  std::vector<Rigid3d> out;
  for (size_t s = 0; s < station_views.size(); ++s) {
    const StationFeatures f = Features(dataset, camera, views, station_views[s], hand_from_camera);
    auto pose = SolveStationPose(f, dataset.landmark.world_from_landmark, dataset.robot.model.base, options);
    if (pose.ok()) {
      out.push_back(pose->world_from_base);
    } else if (fallback != nullptr && s < fallback->size()) {
      out.push_back((*fallback)[s]);
    } else {
      return Status::Error("station " + std::to_string(s) + ": " + pose.message());
    }
  }
  return out;
}

struct Intrinsics {
  std::string name;
  Camera camera;
};

struct Candidate {
  ChainVariant variant;
  CalibrationEstimate estimate;
  bool from_axxb = false;
  HandEyeSolution hand_eye;
  int views_index = 0;  // into the ViewPoses of the intrinsics candidates
  std::vector<Rigid3d> mean_fallback;  // the view mean's stations, for stations the postures do not fix
};

// Radial k1, k2 by linear least squares at the chain's predictions (Zhang
// 2000, sec. 3.3): u - u_ideal = fx x (k1 r^2 + k2 r^4), likewise v.
std::optional<std::array<double, 2>> RadialDistortion(const Dataset& dataset, const CalibrationEstimate& e) {
  Camera pinhole = e.camera;
  pinhole.distortion.fill(0.0);
  std::vector<Eigen::Vector2d> rows;
  std::vector<double> rhs;
  for (size_t k = 0; k < dataset.observations.size(); ++k) {
    const Observation& o = dataset.observations[k];
    if (o.station < 0 || o.station >= static_cast<int>(e.world_from_base.size()) || !HasChain(o)) continue;
    const Rigid3d camera_from_landmark =
        ChainWorldFromCamera(dataset, e, static_cast<int>(k)).Inverse() * dataset.landmark.world_from_landmark;
    for (const PointObservation& p : o.points) {
      if (p.id < 0 || p.id >= static_cast<int>(dataset.landmark.points.size())) continue;
      const Eigen::Vector3d pc = camera_from_landmark * dataset.landmark.points[p.id];
      if (!(pc.z() > 0.0)) continue;
      const double x = pc.x() / pc.z(), y = pc.y() / pc.z(), r2 = x * x + y * y;
      rows.emplace_back(pinhole.fx() * x * r2, pinhole.fx() * x * r2 * r2);
      rhs.push_back(p.uv.x() - (pinhole.cx + pinhole.fx() * x));
      rows.emplace_back(pinhole.fy() * y * r2, pinhole.fy() * y * r2 * r2);
      rhs.push_back(p.uv.y() - (pinhole.cy + pinhole.fy() * y));
    }
  }
  if (rows.size() < 6) return std::nullopt;
  Eigen::MatrixXd a(rows.size(), 2);
  Eigen::VectorXd b(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    a.row(i) = rows[i].transpose();
    b[i] = rhs[i];
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  if (!(svd.singularValues()[1] > 1e-9 * svd.singularValues()[0])) return std::nullopt;
  const Eigen::Vector2d k12 = svd.solve(b);
  if (!k12.allFinite()) return std::nullopt;
  return std::array<double, 2>{k12[0], k12[1]};
}

class ChainSolver {
 public:
  // `first_pass`: the paper's per-view intrinsics are a candidate.
  // `later_pass`: the search of step 5 starts from an estimate that a full
  // search already gave, so it takes fewer evaluations
  // (kLaterSearchEvaluations).
  ChainSolver(const Dataset& dataset, const ChainClosedFormOptions& options, bool first_pass = true,
              bool later_pass = false)
      : dataset_(dataset),
        options_(options),
        station_views_(StationViews(dataset)),
        first_pass_(first_pass),
        later_pass_(later_pass) {}

  // Steps 2-5 with the pixels undistorted by `distorted` (its distortion;
  // its intrinsics are the nominal ones of the candidates).
  // `base_name` names the starting intrinsics ("nominal", or the first
  // pass's estimate when the pixels are undistorted with a distortion).
  StatusOr<ChainClosedForm> Run(const Camera& nominal, const std::string& base_name) {
    ChainClosedForm out;
    // Step 2: intrinsics candidates.
    std::vector<Intrinsics> intrinsics = {{base_name, nominal}};
    // The paper's per-view solutions (and their RANSAC) on the thinned
    // views: their f and S are medians over the views, and each view's pose
    // is solved again below (PnP on every point).
    Dataset undistorting = SearchData();
    undistorting.camera.camera = nominal;
    ClosedFormOptions paper = options_.per_view;
    paper.solver.estimate_intrinsics = true;
    // Its second pass poses every view again with the medians known; where
    // the views were thinned (large boards) and every view has 4 or more
    // points, PnP on every point poses them all below (ViewsFromSeed) and
    // that pass's poses are never read: left out (half of this solve, a
    // tenth of the closed form on the 28-view 24 x 17 board).
    // (Should PnP fail on a view after all, the pass runs: ViewsFromSeed's
    // caller below.)
    paper_second_pass_skipped_ = first_pass_ && &SearchData() != &dataset_ && EveryViewHasPnpPoints();
    if (paper_second_pass_skipped_) paper.resolve_with_median_intrinsics = false;
    // The paper's per-view intrinsics: not again in the distortion pass
    // (its k1, k2 move the pixels by a fraction of a pixel, and on a large
    // board this solve is the closed form's most costly step).
    StatusOr<ClosedFormSeed> paper_views = Status::Error("the paper's per-view intrinsics: first pass only");
    if (first_pass_) paper_views = SolveViewsClosedForm(undistorting, paper);
    if (paper_views.ok() && paper_views->intrinsics_estimated) {
      intrinsics.push_back({"view medians (the paper's per-view f, S)", paper_views->camera});
    }
    auto dlt = DltCandidate(nominal);
    if (dlt) intrinsics.push_back(*dlt);
    auto zhang = PlanarCandidate(nominal, &out.notes);
    if (zhang) {
      intrinsics.push_back(*zhang);
      // The homographies' principal point is often better than their f
      // (which the search of step 5 then finds along the postures).
      if (zhang->name.find("cx, cy") != std::string::npos) {
        const Intrinsics& f_source = intrinsics[paper_views.ok() && paper_views->intrinsics_estimated ? 1 : 0];
        Intrinsics centre{"planar homographies' principal point, " + f_source.name + "' f", f_source.camera};
        centre.camera.cx = zhang->camera.cx;
        centre.camera.cy = zhang->camera.cy;
        intrinsics.push_back(centre);
      }
    }

    // Held parameters keep the nominal value in every candidate; candidates
    // left equal to an earlier one are dropped.
    {
      std::vector<Intrinsics> kept;
      for (Intrinsics cand : intrinsics) {
        if (options_.hold_focal_length) cand.camera.focal_length = nominal.focal_length;
        if (options_.hold_scale_x) cand.camera.scale_x = nominal.scale_x;
        if (options_.hold_principal_point) {
          cand.camera.cx = nominal.cx;
          cand.camera.cy = nominal.cy;
        }
        bool repeated = false;
        for (const Intrinsics& k : kept) {
          repeated = repeated || (k.camera.focal_length == cand.camera.focal_length &&
                                  k.camera.scale_x == cand.camera.scale_x && k.camera.cx == cand.camera.cx &&
                                  k.camera.cy == cand.camera.cy);
        }
        if (!repeated) kept.push_back(cand);
      }
      // The view medians' poses below are tied to index 1 only when it is
      // still the view medians' candidate.
      paper_medians_kept_ = kept.size() > 1 && kept[1].name == "view medians (the paper's per-view f, S)";
      intrinsics = kept;
    }
    // Steps 3-4 for each (the view medians' poses are the paper's second
    // pass, already solved).
    std::vector<Candidate> candidates;
    for (size_t c = 0; c < intrinsics.size(); ++c) {
      if (c == 1 && paper_medians_kept_ && paper_views.ok() && paper_views->intrinsics_estimated &&
          options_.per_view.resolve_with_median_intrinsics) {
        bool all_by_pnp = true;
        ViewPoses from_seed = ViewsFromSeed(*paper_views, &all_by_pnp);
        if (paper_second_pass_skipped_ && !all_by_pnp) {
          // A view PnP could not pose takes the paper's pose at the medians:
          // the second pass after all.
          paper.resolve_with_median_intrinsics = true;
          paper_views = SolveViewsClosedForm(undistorting, paper);
          paper_second_pass_skipped_ = false;
          if (paper_views.ok()) from_seed = ViewsFromSeed(*paper_views);
        }
        views_.push_back(std::move(from_seed));
      } else {
        views_.push_back(SolveViews(dataset_, intrinsics[c].camera, options_));
      }
      const ViewPoses& views = views_.back();
      // The hand-eye from located centres does not depend on a round
      // object's ambiguous pose; AX = XB on the views' poses does: it is
      // solved again after the ambiguity is resolved with the located one.
      std::vector<std::pair<std::string, Rigid3d>> hand_eyes = {{"nominal", dataset_.robot.model.hand_from_camera}};
      if (options_.hold_hand_from_camera) {
        hand_eye_notes_.push_back("held at the nominal value (fixed in the refinement)");
      }
      HandEyeSolution axxb, located_solution;
      if (!options_.hold_hand_from_camera) {
        const std::vector<MotionPair> pairs = MotionPairs(dataset_, views, station_views_);
        auto he = SolveHandEye(pairs, dataset_.robot.model.hand_from_camera, options_.hand_eye);
        if (he.ok()) {
          axxb = *he;
          hand_eyes.push_back({"AX = XB", he->hand_from_camera});
          if (!he->degenerate.empty()) hand_eye_notes_.push_back(he->degenerate);
        } else {
          hand_eye_notes_.push_back(he.message() + ": nominal hand-eye kept");
        }
        auto located =
            SolveHandEyeFromLocatedPoints(LocatedViews(views, SearchData()), dataset_.robot.model.hand_from_camera);
        if (located.ok()) {
          located_solution = *located;
          hand_eyes.push_back({"located points (AX = XB without rotations)", located->hand_from_camera});
          // Far from the landmark the located points fix the rotation far
          // better than the translation (the views' depth is poor): also with
          // the nominal translation.
          if (located->rotation_determined) {
            hand_eyes.push_back({"located points' rotation, nominal translation",
                                 Rigid3d(located->hand_from_camera.rotation,
                                         dataset_.robot.model.hand_from_camera.translation)});
          }
        }
        if (located.ok() && HasRoundAlternatives(views)) {
          ViewPoses resolved = views;
          ResolveRoundAmbiguity(dataset_, station_views_, located->hand_from_camera, &resolved);
          auto again = SolveHandEye(MotionPairs(dataset_, resolved, station_views_),
                                    dataset_.robot.model.hand_from_camera, options_.hand_eye);
          if (again.ok()) {
            axxb = *again;
            hand_eyes.push_back({"AX = XB", again->hand_from_camera});
          }
        }
      }  // hand-eye not held
      for (const auto& [he_name, x] : hand_eyes) {
        // Round objects' ambiguous poses resolved with this hand-eye.
        ViewPoses resolved = views;
        ResolveRoundAmbiguity(dataset_, station_views_, x, &resolved);
        // Stations: the paper's mean, and all postures at once.
        std::vector<Rigid3d> mean;
        std::string mean_failure;
        for (const std::vector<int>& ks : station_views_) {
          auto m = MeanStation(dataset_, resolved, ks, x);
          if (!m.ok()) {
            mean_failure = m.message();
            break;
          }
          mean.push_back(*m);
        }
        // On the thinned data (scored again on every feature if among the best).
        auto general = GeneralizedStations(SearchData(), intrinsics[c].camera, resolved, station_views_, x,
                                           options_.station, mean_failure.empty() ? &mean : nullptr);
        for (int kind = 0; kind < 2; ++kind) {
          Candidate cand;
          cand.variant.intrinsics = intrinsics[c].name;
          cand.variant.hand_eye = he_name;
          cand.variant.stations = kind == 0 ? "view mean (eq. 6)" : "all postures at once";
          cand.from_axxb = he_name != "nominal";
          cand.hand_eye = he_name == "AX = XB" ? axxb : located_solution;
          if (he_name == "located points' rotation, nominal translation") cand.hand_eye.hand_from_camera = x;
          cand.views_index = static_cast<int>(c);
          if (kind == 0 && !mean_failure.empty()) {
            cand.variant.message = mean_failure;
          } else if (kind == 1 && !general.ok()) {
            cand.variant.message = general.message();
          } else {
            cand.estimate = MakeEstimate(dataset_, intrinsics[c].camera, x, kind == 0 ? mean : *general);
            cand.mean_fallback = kind == 1 && mean_failure.empty() ? mean : std::vector<Rigid3d>();
            Score(&cand, SearchData());
          }
          candidates.push_back(cand);
        }
      }
    }
    // Step 5: the lowest whole-chain RMS (fewest unpredictable features
    // first), after the search of f from each of the best few.
    std::vector<const Candidate*> ranked;
    const size_t first_variant = out.variants.size();
    for (const Candidate& c : candidates) {
      out.variants.push_back(c.variant);
      if (c.variant.ok) ranked.push_back(&c);
    }
    std::stable_sort(ranked.begin(), ranked.end(),
                     [](const Candidate* a, const Candidate* b) { return Better(a->variant, b->variant); });
    // The best few on every feature (the stations of "all postures at once"
    // solved again from all of them), ranked again among themselves.
    if (&SearchData() != &dataset_) {
      const size_t n = std::min(ranked.size(), kRescoredCandidates);
      for (size_t i = 0; i < n; ++i) {
        Candidate* c = &candidates[static_cast<size_t>(ranked[i] - candidates.data())];
        Rescore(c);
        out.variants[first_variant + static_cast<size_t>(ranked[i] - candidates.data())] = c->variant;
      }
      std::stable_sort(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(n),
                       [](const Candidate* a, const Candidate* b) {
                         if (a->variant.ok != b->variant.ok) return a->variant.ok;
                         return Better(a->variant, b->variant);
                       });
      while (!ranked.empty() && !ranked.front()->variant.ok) ranked.erase(ranked.begin());
    }
    const Candidate* best = ranked.empty() ? nullptr : ranked.front();
    if (best == nullptr) {
      std::string why = "closed form: no combination gives an estimate";
      for (const Candidate& c : candidates) {
        if (!c.variant.message.empty()) {
          why += " (" + c.variant.intrinsics + ", " + c.variant.hand_eye + ", " + c.variant.stations + ": " +
                 c.variant.message + ")";
          break;
        }
      }
      return Status::Error(why);
    }
    Candidate winner = *best;
    out.views_thinned = &BuiltSearchData() != &dataset_;
    const bool homographies_lead = out.views_thinned && HomographyIntrinsics(best->variant.intrinsics);
    const bool searches = options_.search_focal_length &&
                          (!options_.hold_focal_length ||
                           (options_.search_principal_point && !options_.hold_principal_point));
    out.search_skipped = searches && options_.search_only_off_homographies && homographies_lead;
    if (options_.search_focal_length && !out.search_skipped) {
      // Each of the best few searched on its own thread (the searches read
      // the views and the thinned data, built before, and write only their
      // own candidate), merged in rank order: the same winner and variants
      // for any thread count.
      const size_t n = std::min(ranked.size(), kSearchedCandidates);
      std::vector<Candidate> searched(n);
      std::vector<std::vector<ChainVariant>> found(n);
      SearchData();
      ForEachOnThreads(n, options_.threads, [&](size_t i) {
        searched[i] = *ranked[i];
        SearchFrom(&searched[i], &found[i]);
      });
      for (size_t i = 0; i < n; ++i) {
        out.variants.insert(out.variants.end(), found[i].begin(), found[i].end());
        if (Better(searched[i].variant, winner.variant)) {
          winner = searched[i];
          out.intrinsics_searched = true;
        }
      }
    }
    out.estimate = winner.estimate;
    out.reprojection_rms_px = winner.variant.rms_px;
    out.unpredictable_features = winner.variant.unpredictable;
    out.intrinsics_source = winner.variant.intrinsics;
    out.hand_eye_source = winner.variant.hand_eye;
    out.stations_source = winner.variant.stations;
    if (winner.from_axxb) out.hand_eye = winner.hand_eye;
    if (!winner.from_axxb) {
      // One note per kind of degeneracy (each intrinsics candidate's views
      // give their own axis estimate; the first is enough to act on).
      for (const std::string& n : hand_eye_notes_) {
        const std::string kind = n.substr(0, n.find('('));
        bool seen = false;
        for (const std::string& m : out.notes) seen = seen || m.rfind("hand-eye: " + kind, 0) == 0;
        if (!seen) out.notes.push_back("hand-eye: " + n);
      }
      if (hand_eye_notes_.empty()) {
        out.notes.push_back("hand-eye: the relative motions' estimate reprojected worse than the nominal one, "
                            "which is kept (views too far or too few for their relative poses)");
      }
    } else if (!winner.hand_eye.degenerate.empty()) {
      out.notes.push_back("hand-eye: " + winner.hand_eye.degenerate);
    }
    out.views = views_[winner.views_index].seed;
    // The view medians' seed without its second pass holds the views' poses
    // at their own f: not the per-view solution at the winner's intrinsics
    // (WithViews solves that when asked for).
    if (paper_second_pass_skipped_ && paper_medians_kept_ && winner.views_index == 1) out.views = ClosedFormSeed();
    return out;
  }

 private:
  // Whether every view has 4 or more of the landmark's points (PnpPose's
  // least).
  bool EveryViewHasPnpPoints() const {
    const int n = static_cast<int>(dataset_.landmark.points.size());
    for (const Observation& o : dataset_.observations) {
      int valid = 0;
      for (const PointObservation& p : o.points) valid += p.id >= 0 && p.id < n ? 1 : 0;
      if (valid < 4) return false;
    }
    return true;
  }

  static bool Better(const ChainVariant& a, const ChainVariant& b) {
    if (a.unpredictable != b.unpredictable) return a.unpredictable < b.unpredictable;
    return a.rms_px < b.rms_px;
  }

  void Score(Candidate* c) const { Score(c, dataset_); }

  // A candidate scored on the thinned data, on every feature: its
  // generalized stations solved again from all points (the view mean's
  // stations do not depend on the points kept).
  void Rescore(Candidate* c) const {
    if (c->variant.stations == "all postures at once") {
      ViewPoses resolved = views_[static_cast<size_t>(c->views_index)];
      ResolveRoundAmbiguity(dataset_, station_views_, c->estimate.hand_from_camera, &resolved);
      auto general = GeneralizedStations(dataset_, c->estimate.camera, resolved, station_views_,
                                         c->estimate.hand_from_camera, options_.station,
                                         c->mean_fallback.empty() ? nullptr : &c->mean_fallback);
      if (!general.ok()) {
        c->variant.ok = false;
        c->variant.message = general.message();
        return;
      }
      c->estimate = MakeEstimate(dataset_, c->estimate.camera, c->estimate.hand_from_camera, *general);
    }
    Score(c);
  }
  void Score(Candidate* c, const Dataset& data) const {
    const ChainResiduals r = EvaluateChain(data, c->estimate);
    c->variant.ok = r.coordinates > 0;
    c->variant.rms_px = r.rms_px;
    c->variant.unpredictable = r.unpredictable;
    c->variant.thinned = &data != &dataset_;
    if (!c->variant.ok) c->variant.message = "no feature to evaluate";
  }

  // The paper's second pass as view poses (line/point views; round objects
  // located with the same camera).
  // `all_by_pnp`: set false where a view with points was not posed by PnP.
  ViewPoses ViewsFromSeed(const ClosedFormSeed& seed, bool* all_by_pnp = nullptr) const {
    ViewPoses out;
    const int n = static_cast<int>(dataset_.observations.size());
    out.seed = seed;
    out.world_from_camera.assign(n, std::nullopt);
    out.round.resize(n);
    out.posed_by_round.assign(n, 0);
    for (int k = 0; k < n; ++k) {
      const Observation& o = dataset_.observations[k];
      if (const auto pnp = PnpPose(o, dataset_.landmark, seed.camera)) {
        out.world_from_camera[k] = dataset_.landmark.world_from_landmark * pnp->Inverse();
      } else {
        if (all_by_pnp != nullptr && !o.points.empty()) *all_by_pnp = false;
        if (seed.views[k].ok()) out.world_from_camera[k] = seed.world_from_camera[k];
      }
      if (o.conics.empty()) continue;
      out.round[k] = LocateRoundObjects(o, dataset_.landmark, seed.camera);
      if (!out.world_from_camera[k] && out.round[k].camera_from_landmark) {
        out.world_from_camera[k] = dataset_.landmark.world_from_landmark * out.round[k].camera_from_landmark->Inverse();
        out.posed_by_round[k] = 1;
      }
    }
    return out;
  }

  // Every posed view's landmark points (and located round objects) in its
  // camera frame, for the hand-eye from located points.
  std::vector<LocatedPointView> LocatedViews(const ViewPoses& views) const { return LocatedViews(views, dataset_); }
  std::vector<LocatedPointView> LocatedViews(const ViewPoses& views, const Dataset& data) const {
    std::vector<LocatedPointView> out;
    const LandmarkSection& l = data.landmark;
    for (size_t k = 0; k < data.observations.size(); ++k) {
      const Observation& o = data.observations[k];
      if (!HasChain(o) || o.station < 0 || o.station >= static_cast<int>(data.stations.size())) continue;
      LocatedPointView v;
      v.station = o.station;
      v.base_from_hand = ObservationBaseFromHand(dataset_.robot.model, o);
      if (views.world_from_camera[k]) {
        const Rigid3d camera_from_landmark = views.world_from_camera[k]->Inverse() * l.world_from_landmark;
        for (const PointObservation& p : o.points) {
          if (p.id < 0 || p.id >= static_cast<int>(l.points.size())) continue;
          v.point_ids.push_back(p.id);
          v.camera_points.push_back(camera_from_landmark * l.points[p.id]);
        }
      }
      // Round objects' centres as located by their conics (ids after the points').
      for (const LocatedRoundObject& obj : views.round[k].objects) {
        if (!obj.chosen) continue;
        const int base = static_cast<int>(l.points.size()) +
                         (obj.kind == ConicObservation::Kind::kCircle ? 0 : static_cast<int>(l.circles.size()));
        v.point_ids.push_back(base + obj.id);
        v.camera_points.push_back(obj.center);
      }
      if (!v.point_ids.empty()) out.push_back(v);
    }
    return out;
  }

  // Non-planar landmarks: every view's 3 x 4 projection by the DLT (>= 6
  // points off one plane), decomposed into K (OpenCV's RQ); the medians of
  // fx, fy, cx, cy over the views. Unlike the paper's line solution it
  // needs no known principal point.
  std::optional<Intrinsics> DltCandidate(const Camera& nominal) const {
    const LandmarkSection& l = dataset_.landmark;
    std::vector<double> fx, fy, cx, cy;
    for (const Observation& o : dataset_.observations) {
      std::vector<Eigen::Vector3d> object;
      std::vector<Eigen::Vector2d> image;
      for (const PointObservation& p : o.points) {
        if (p.id < 0 || p.id >= static_cast<int>(l.points.size())) continue;
        const auto ray = Unproject(nominal, p.uv);
        if (!ray) continue;
        object.push_back(l.points[p.id]);
        image.emplace_back(nominal.cx + nominal.fx() * ray->x(), nominal.cy + nominal.fy() * ray->y());
      }
      if (object.size() < 6) continue;
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (const auto& x : object) centroid += x;
      centroid /= static_cast<double>(object.size());
      Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
      double scale = 0.0;
      for (const auto& x : object) {
        scatter += (x - centroid) * (x - centroid).transpose();
        scale += (x - centroid).norm();
      }
      const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
      if (!(ev[0] > 1e-6 * ev[2])) return std::nullopt;  // coplanar points: a homography, not a DLT
      scale = object.size() / scale;
      // Normalised DLT: points about their centroid, pixels by the nominal K.
      const int n = static_cast<int>(object.size());
      Eigen::MatrixXd a(2 * n, 12);
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector4d x = ((object[i] - centroid) * scale).homogeneous();
        const double u = (image[i].x() - nominal.cx) / nominal.fx(), v = (image[i].y() - nominal.cy) / nominal.fy();
        a.row(2 * i) << x.transpose(), Eigen::RowVector4d::Zero(), -u * x.transpose();
        a.row(2 * i + 1) << Eigen::RowVector4d::Zero(), x.transpose(), -v * x.transpose();
      }
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
      const Eigen::VectorXd h = svd.matrixV().col(11);
      Eigen::Matrix<double, 3, 4> pn;
      pn << h.segment<4>(0).transpose(), h.segment<4>(4).transpose(), h.segment<4>(8).transpose();
      // Undo the normalisations: P = K_nominal Pn T.
      Eigen::Matrix3d kn = Eigen::Matrix3d::Identity();
      kn(0, 0) = nominal.fx();
      kn(1, 1) = nominal.fy();
      kn(0, 2) = nominal.cx;
      kn(1, 2) = nominal.cy;
      Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
      t.topLeftCorner<3, 3>() *= scale;
      t.topRightCorner<3, 1>() = -scale * centroid;
      const Eigen::Matrix<double, 3, 4> p = kn * pn * t;
      cv::Matx34d pm;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) pm(r, c) = p(r, c);
      cv::Mat k, rot, trans;
      try {
        cv::decomposeProjectionMatrix(cv::Mat(pm), k, rot, trans);
      } catch (const cv::Exception&) {
        continue;
      }
      k /= k.at<double>(2, 2);
      const double kfx = std::abs(k.at<double>(0, 0)), kfy = std::abs(k.at<double>(1, 1));
      if (!(kfx > 0.0 && kfy > 0.0) || !std::isfinite(kfx) || !std::isfinite(kfy)) continue;
      fx.push_back(kfx);
      fy.push_back(kfy);
      cx.push_back(k.at<double>(0, 2));
      cy.push_back(k.at<double>(1, 2));
    }
    if (fx.size() < 1) return std::nullopt;
    Camera c = nominal;
    c.focal_length = Median(fy) * nominal.pixel_pitch_y;
    c.scale_x = Median(fx) * nominal.pixel_pitch_x / c.focal_length;
    c.cx = Median(cx);
    c.cy = Median(cy);
    return Intrinsics{"views' projection matrices (DLT, medians)", c};
  }

  // Zhang's intrinsics when the landmark's points are coplanar.
  std::optional<Intrinsics> PlanarCandidate(const Camera& nominal, std::vector<std::string>* notes) const {
    const LandmarkSection& l = dataset_.landmark;
    if (l.points.size() < 4) return std::nullopt;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : l.points) centroid += p;
    centroid /= static_cast<double>(l.points.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& p : l.points) scatter += (p - centroid) * (p - centroid).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    if (!(eig.eigenvalues()[0] <= 1e-12 * eig.eigenvalues()[2])) return std::nullopt;  // not planar
    const Eigen::Vector3d ex = eig.eigenvectors().col(2), ey = eig.eigenvectors().col(1);
    std::vector<PlanarView> views;
    for (const Observation& o : dataset_.observations) {
      PlanarView v;
      for (const PointObservation& p : o.points) {
        if (p.id < 0 || p.id >= static_cast<int>(l.points.size())) continue;
        const auto ray = Unproject(nominal, p.uv);  // undistorted with the nominal camera
        if (!ray) continue;
        const Eigen::Vector3d d = l.points[p.id] - centroid;
        v.plane.emplace_back(d.dot(ex), d.dot(ey));
        v.uv.emplace_back(nominal.cx + nominal.fx() * ray->x(), nominal.cy + nominal.fy() * ray->y());
      }
      if (v.plane.size() >= 4) views.push_back(v);
    }
    auto k = PlanarIntrinsicsFromViews(views, nominal, options_.planar_intrinsics);
    if (!k.ok()) {
      notes->push_back("intrinsics: the planar landmark's homographies do not determine them: " + k.message());
      return std::nullopt;
    }
    Camera c = nominal;
    c.focal_length = k->fy * nominal.pixel_pitch_y;
    c.scale_x = (k->fx * nominal.pixel_pitch_x) / c.focal_length;
    c.cx = k->cx;
    c.cy = k->cy;
    return Intrinsics{std::string(kPlanarHomographies) + " (" + k->form + ")", c};
  }

  // The dataset the candidates are scored and the search profiles on: every
  // view's points thinned to at most kSearchPointsPerView, spread over the
  // image (SpreadPoints; segments and conics kept); the dataset itself when
  // no view has more.
  // SearchData() once it has been called (const: for the search threads).
  const Dataset& BuiltSearchData() const { return search_data_ ? *search_data_ : dataset_; }
  const Dataset& SearchData() {
    if (search_data_) return *search_data_;
    std::optional<Dataset> thinned = ThinnedPoints(dataset_, kSearchPointsPerView);
    if (!thinned) return dataset_;
    search_data_ = std::make_unique<Dataset>(std::move(*thinned));
    return *search_data_;
  }

  static bool he_kind_rotation_only(const std::string& kind) {
    return kind == "located points' rotation, nominal translation";
  }

  // The chain with camera cam from the candidate `from`: the views' poses
  // (PnP), the hand-eye of from's kind and the stations solved again on
  // data; c holds the estimate and its score. Its RMS, or +inf where the
  // chain cannot be solved or predicts no feature of some kind.
  double EvaluateAt(const Candidate& from, const Camera& cam, Candidate* c, const Dataset& data) const {
    ViewPoses views = views_[from.views_index];
    for (size_t k = 0; k < data.observations.size(); ++k) {
      const Observation& o = data.observations[k];
      const auto pnp = PnpPose(o, data.landmark, cam);
      if (pnp) views.world_from_camera[k] = dataset_.landmark.world_from_landmark * pnp->Inverse();
      if (!o.conics.empty()) {
        views.round[k] = LocateRoundObjects(o, data.landmark, cam);
        if (!pnp && views.round[k].camera_from_landmark) {
          views.world_from_camera[k] = dataset_.landmark.world_from_landmark * views.round[k].camera_from_landmark->Inverse();
          views.posed_by_round[k] = 1;
        }
      }
    }
    Rigid3d x = from.estimate.hand_from_camera;
    ResolveRoundAmbiguity(data, station_views_, x, &views);
    if (from.variant.hand_eye == "AX = XB") {
      auto he = SolveHandEye(MotionPairs(data, views, station_views_), dataset_.robot.model.hand_from_camera,
                             options_.hand_eye);
      if (he.ok()) {
        x = he->hand_from_camera;
        c->hand_eye = *he;
      }
    } else if (from.variant.hand_eye != "nominal") {
      auto he = SolveHandEyeFromLocatedPoints(LocatedViews(views, data), dataset_.robot.model.hand_from_camera);
      if (he.ok()) {
        x = he_kind_rotation_only(from.variant.hand_eye) ? Rigid3d(he->hand_from_camera.rotation,
                                                           dataset_.robot.model.hand_from_camera.translation)
                                                 : he->hand_from_camera;
        c->hand_eye = *he;
        c->hand_eye.hand_from_camera = x;
      }
    }
    ResolveRoundAmbiguity(data, station_views_, x, &views);
    auto stations = GeneralizedStations(data, cam, views, station_views_, x, options_.station, nullptr);
    if (!stations.ok()) return std::numeric_limits<double>::infinity();
    c->estimate = MakeEstimate(data, cam, x, *stations);
    Score(c, data);
    return c->variant.unpredictable > 0 ? std::numeric_limits<double>::infinity() : c->variant.rms_px;
  }

  // Step 5 from one of the best combinations: f, then cx, cy and f again,
  // each searched along the postures (SearchIntrinsic).
  //
  // Where the views' points are thinned, the searches compare candidates on
  // the thinned data only, and the result is solved and scored on every
  // feature once, at the end: kept when it reprojects better there than the
  // combination it started from. Scoring every search's result on every
  // feature instead cost four times the searches themselves on a 28-view,
  // 408-corner board.
  void SearchFrom(Candidate* winner, std::vector<ChainVariant>* variants) const {
    const Candidate start = *winner;
    const bool thinned = &BuiltSearchData() != &dataset_;
    double reference = thinned ? std::numeric_limits<double>::infinity() : winner->variant.rms_px;
    bool moved = false;
    if (!options_.hold_focal_length) moved = SearchIntrinsic(0, winner, variants, &reference) || moved;
    if (options_.search_principal_point && !options_.hold_principal_point) {
      moved = SearchIntrinsic(1, winner, variants, &reference) || moved;
      moved = SearchIntrinsic(2, winner, variants, &reference) || moved;
      if (!options_.hold_focal_length) moved = SearchIntrinsic(0, winner, variants, &reference) || moved;
    }
    if (!thinned || !moved) return;
    Candidate full = *winner;
    const double rms = EvaluateAt(*winner, winner->estimate.camera, &full, dataset_);
    if (std::isfinite(rms) && rms < start.variant.rms_px) {
      full.variant.intrinsics = winner->variant.intrinsics;
      full.variant.stations = winner->variant.stations;
      variants->push_back(full.variant);
      *winner = full;
    } else {
      *winner = start;
    }
  }

  // One search of step 5, keeping the winner's other intrinsics; parameter
  // 0: f; 1, 2: cx, cy. The winner is replaced, and true returned, where the
  // search found an RMS below *reference (the winner's on the search data;
  // +inf: not known yet, then its value at the start), which becomes the
  // new reference.
  bool SearchIntrinsic(int parameter, Candidate* winner, std::vector<ChainVariant>* variants,
                       double* reference) const {
    const Camera base = winner->estimate.camera;
    const auto evaluate = [&](double value, Candidate* c, const Dataset& data) {
      Camera cam = base;
      if (parameter == 0) cam.focal_length = base.focal_length * std::exp(value);
      if (parameter == 1) cam.cx = base.cx + value;
      if (parameter == 2) cam.cy = base.cy + value;
      return EvaluateAt(*winner, cam, c, data);
    };
    // Brent's method over the range (log f, or the centre's offset in px),
    // from the winner's own value (0).
    const double range = parameter == 0 ? std::log(options_.focal_search_range) : options_.center_search_px;
    int evaluations = options_.focal_search_evaluations;
    if (later_pass_) {
      evaluations = std::max(kMinLaterEvaluations, static_cast<int>(kLaterSearchEvaluations * evaluations));
      evaluations = std::min(evaluations, options_.focal_search_evaluations);
    }
    // The profile on at most kSearchPointsPerView points a view (the
    // minimum moves little, each step costs far less on a 400-corner board;
    // SearchFrom scores the end result on every feature).
    const Dataset& data = BuiltSearchData();
    Candidate found = *winner, trial = *winner;
    double rms = std::numeric_limits<double>::infinity();
    double at_start = std::numeric_limits<double>::quiet_NaN();
    const auto profile = [&](double x) {
      trial = *winner;
      const double value = evaluate(x, &trial, data);
      if (std::isnan(at_start)) at_start = value;
      if (value < rms) {
        rms = value;
        found = trial;
      }
      return value;
    };
    Minimize1DOptions search;
    search.tolerance = options_.search_tolerance * range;
    search.max_evaluations = evaluations;
    Minimize1D(profile, -range, range, 0.0, search);
    if (std::isinf(*reference) && !std::isnan(at_start)) *reference = at_start;
    if (!(std::isfinite(rms) && rms < *reference)) return false;
    *reference = rms;
    {
      std::ostringstream name;
      if (parameter == 0) {
        name << winner->variant.intrinsics << ", f searched along the postures (" << found.estimate.camera.focal_length
             << ")";
      } else if (winner->variant.intrinsics.find("centre searched") == std::string::npos) {
        name << winner->variant.intrinsics << ", centre searched";
      } else {
        name << winner->variant.intrinsics;
      }
      found.variant.intrinsics = name.str();
      found.variant.stations = "all postures at once";
      variants->push_back(found.variant);
      *winner = found;
    }
    return true;
  }

  const Dataset& dataset_;
  const ChainClosedFormOptions& options_;
  std::vector<std::vector<int>> station_views_;
  std::vector<ViewPoses> views_;
  bool paper_medians_kept_ = false;
  // This pass's paper solution skipped its second pass (every view posed
  // by PnP instead).
  bool paper_second_pass_skipped_ = false;
  std::unique_ptr<Dataset> search_data_;
  bool first_pass_ = true;
  bool later_pass_ = false;
  std::vector<std::string> hand_eye_notes_;
};

bool Improves(const ChainClosedForm& a, const ChainClosedForm& b) {
  if (a.unpredictable_features != b.unpredictable_features) return a.unpredictable_features < b.unpredictable_features;
  return a.reprojection_rms_px < b.reprojection_rms_px;
}

}  // namespace

// The paper's per-view solution with the winner's intrinsics, for the
// result's per-view report, where the candidates used PnP instead.
static StatusOr<ChainClosedForm> WithViews(const Dataset& dataset, const ChainClosedFormOptions& options,
                                           StatusOr<ChainClosedForm> cf) {
  if (!options.paper_views || !cf.ok() || cf->views.views.size() == dataset.observations.size()) return cf;
  Dataset with_camera = dataset;
  with_camera.camera.camera = cf->estimate.camera;
  ClosedFormOptions known = options.per_view;
  known.solver.estimate_intrinsics = false;
  known.resolve_with_median_intrinsics = false;
  auto seed = SolveViewsClosedForm(with_camera, known);
  if (seed.ok()) cf->views = *seed;
  return cf;
}

static StatusOr<ChainClosedForm> SolveChainClosedFormPasses(const Dataset& dataset, const ChainClosedFormOptions& options);

StatusOr<ChainClosedForm> SolveChainClosedForm(const Dataset& dataset, const ChainClosedFormOptions& options) {
  return WithViews(dataset, options, SolveChainClosedFormPasses(dataset, options));
}

static StatusOr<ChainClosedForm> SolveChainClosedFormPasses(const Dataset& dataset, const ChainClosedFormOptions& options) {
  if (const Status s = options.Validate(); !s.ok()) return Status::Error("closed form: invalid options: " + s.message());
  if (dataset.observations.empty()) return Status::Error("closed form: the dataset has no observations");
  if (dataset.stations.empty()) return Status::Error("closed form: the dataset has no stations");
  Camera nominal = dataset.camera.camera;
  nominal.width = dataset.camera.width;
  nominal.height = dataset.camera.height;
  auto first = ChainSolver(dataset, options).Run(nominal, "nominal");
  if (!first.ok()) return first;
  // A second pass of steps 2-5 from the first's intrinsics: the views'
  // poses, the hand-eye and the stations follow the f found (a fixed second
  // pass, not an iteration to convergence); kept when the chain reprojects
  // better.
  for (int pass = 1; pass < options.passes; ++pass) {
    // (Without a search, every later pass runs, as it always did.)
    const bool searches = options.search_focal_length &&
                          (!options.hold_focal_length || (options.search_principal_point && !options.hold_principal_point));
    if (options.later_pass_only_after_search && searches && !first->intrinsics_searched && first->views_thinned &&
        HomographyIntrinsics(first->intrinsics_source)) {
      break;
    }
    auto again = ChainSolver(dataset, options, true, true)
                     .Run(first->estimate.camera, "pass " + std::to_string(pass) + "'s");
    ++first->passes_run;
    if (!again.ok() || !Improves(*again, *first)) break;
    again->passes_run = first->passes_run;
    first = std::move(again);
  }
  if (!options.estimate_distortion) return first;
  // Step 6: k1, k2 at the chain's predictions, then steps 2-5 again on the
  // pixels undistorted with them; kept when the chain reprojects better.
  const auto k = RadialDistortion(dataset, first->estimate);
  if (!k) return first;
  Camera distorted = first->estimate.camera;
  distorted.distortion = {(*k)[0], (*k)[1], 0.0, 0.0, 0.0};
  auto second = ChainSolver(dataset, options, false, true)
                    .Run(distorted, "the first pass's, undistorted with k1, k2");
  if (!second.ok() || !Improves(*second, *first)) return first;
  second->notes.push_back("distortion: k1, k2 by linear least squares at the chain's predictions");
  return second;
}

}  // namespace activecal
