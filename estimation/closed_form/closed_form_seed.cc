#include "estimation/closed_form/closed_form_seed.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "kinematics/frame_chain.h"

namespace activecal {
namespace {

bool HasDistortion(const Camera& camera) {
  for (double k : camera.distortion)
    if (k != 0.0) return true;
  return false;
}

// Undistorted pixel through the nominal camera; nullopt when it fails.
std::optional<Eigen::Vector2d> Undistort(const Camera& nominal, const Eigen::Vector2d& uv) {
  if (!HasDistortion(nominal)) return uv;
  const auto xn = PixelToNormalized(nominal, uv);
  if (!xn) return std::nullopt;
  return Eigen::Vector2d(nominal.cx + nominal.fx() * xn->x(), nominal.cy + nominal.fy() * xn->y());
}

struct ViewData {
  std::vector<LineCorrespondence> lines;  // from segments
  std::vector<PointCorrespondence> points;
};

ViewData Correspondences(const Dataset& dataset, const Observation& obs) {
  ViewData v;
  const Camera& nominal = dataset.camera.camera;
  const auto& lm = dataset.landmark;
  for (const auto& p : obs.points) {
    if (p.id < 0 || p.id >= static_cast<int>(lm.points.size())) continue;
    const auto uv = Undistort(nominal, p.uv);
    if (!uv) continue;
    PointCorrespondence c;
    c.uv = *uv;
    c.point = lm.points[p.id];
    v.points.push_back(c);
  }
  for (const auto& s : obs.segments) {
    if (s.id < 0 || s.id >= static_cast<int>(lm.segments.size())) continue;
    const auto [i, j] = lm.segments[s.id];
    if (i < 0 || j < 0 || i >= static_cast<int>(lm.points.size()) || j >= static_cast<int>(lm.points.size()))
      continue;
    const Eigen::Vector3d d = lm.points[j] - lm.points[i];
    const auto uv1 = Undistort(nominal, s.uv1), uv2 = Undistort(nominal, s.uv2);
    if (!(d.norm() > 0) || !uv1 || !uv2) continue;
    LineCorrespondence c;
    c.uv1 = *uv1;
    c.uv2 = *uv2;
    c.point = lm.points[i];
    c.direction = d.normalized();
    v.lines.push_back(c);
  }
  return v;
}

// Solves one view; fills status, pose (camera_from_landmark) and counts.
LineSolverSummary SolveView(const ViewData& data, const Camera& camera, const LineSolverOptions& solver,
                            const ClosedFormOptions& options, int* num_inliers) {
  if (options.use_ransac) {
    const RobustLineSolverSummary r =
        SolveLandmarkPoseRansac(data.lines, data.points, camera, solver, options.ransac);
    *num_inliers = static_cast<int>(r.line_inliers.size() + r.point_inliers.size());
    return r.solve;
  }
  std::vector<LineCorrespondence> lines = data.lines;
  if (options.lines_from_points) {
    const auto more = LinesFromPoints(data.points);
    lines.insert(lines.end(), more.begin(), more.end());
  }
  *num_inliers = static_cast<int>(data.lines.size() + data.points.size());
  return SolveLandmarkPose(lines, data.points, camera, solver);
}

// robust_station_choice replaces the mean only by a candidate whose score
// is below this fraction of the mean's.
constexpr double kRobustChoiceGain = 0.5;
// ... and by at least this much (px): rounding-level differences between
// exact views are no reason.
constexpr double kRobustChoiceMinGainPx = 0.01;
// A view's chain RMS standing for "cannot be predicted" (behind the camera).
constexpr double kInvalidPx = 1e6;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}


// The chain's prediction of one observation: the reprojection RMS (px) of
// its undistorted features from a station pose through base_from_hand and
// the nominal hand_from_camera, and how many coordinates it has.
class ChainPredictor {
 public:
  ChainPredictor(const Dataset& dataset, const Camera& camera, const Rigid3d& hand_from_camera,
                 const std::vector<ViewData>& data)
      : dataset_(dataset), hand_from_camera_(hand_from_camera), data_(data), pinhole_(camera) {
    pinhole_.distortion.fill(0.0);
  }

  double Coordinates(int k) const {
    return 2.0 * static_cast<double>(data_[k].lines.size() + data_[k].points.size());
  }

  // At most kInvalidPx, which also stands for a landmark point behind the
  // camera or a non-finite prediction.
  double Rms(const Rigid3d& world_from_base, int k) const {
    const Observation& obs = dataset_.observations[k];
    const Rigid3d world_from_camera =
        WorldFromCamera(world_from_base, ObservationBaseFromHand(dataset_.robot.model, obs), hand_from_camera_);
    const Rigid3d camera_from_landmark = world_from_camera.Inverse() * dataset_.landmark.world_from_landmark;
    // The refinement's residuals need every landmark point in front of the
    // camera (a segment's ends included), not only a finite RMS.
    for (const Eigen::Vector3d& p : dataset_.landmark.points) {
      if (!((camera_from_landmark * p).z() > 0.0)) return kInvalidPx;
    }
    const double rms = ReprojectionRmsPx(pinhole_, camera_from_landmark, data_[k].lines, data_[k].points);
    return std::isfinite(rms) ? std::min(rms, kInvalidPx) : kInvalidPx;
  }

 private:
  const Dataset& dataset_;
  const Rigid3d& hand_from_camera_;
  const std::vector<ViewData>& data_;
  Camera pinhole_;
};

// Steps 1 and 2 of the header: every view alone (f and S estimated unless
// the options say known), the median f and S, then (optionally) every view
// again with them known. Fills seed->views, camera and world_from_camera;
// data receives each view's correspondences.
void SolveEveryView(const Dataset& dataset, const ClosedFormOptions& options, ClosedFormSeed* seed,
                    std::vector<ViewData>* data) {
  const int num_obs = static_cast<int>(dataset.observations.size());
  const int num_stations = static_cast<int>(dataset.stations.size());
  const Rigid3d& world_from_landmark = dataset.landmark.world_from_landmark;
  data->assign(num_obs, ViewData());
  std::vector<double> focals, scales;
  for (int k = 0; k < num_obs; ++k) {
    const Observation& obs = dataset.observations[k];
    ViewSeed& view = seed->views[k];
    view.observation = k;
    view.station = obs.station;
    (*data)[k] = Correspondences(dataset, obs);
    view.num_lines = static_cast<int>((*data)[k].lines.size());
    view.num_points = static_cast<int>((*data)[k].points.size());
    if (obs.station < 0 || obs.station >= num_stations) {
      view.status = LineSolverStatus::kInvalidInput;
      view.message = "station index out of range";
      continue;
    }
    const LineSolverSummary s = SolveView((*data)[k], seed->camera, options.solver, options, &view.num_inliers);
    view.status = s.ok() ? LineSolverStatus::kOk : s.status;
    view.message = s.message;
    if (!s.ok()) continue;
    const LineSolution& best = s.solutions.front();
    view.world_from_camera = world_from_landmark * best.camera_from_landmark.Inverse();
    view.reprojection_rms_px = best.reprojection_rms_px;
    if (options.solver.estimate_intrinsics) {
      view.focal_length = best.focal_length;
      view.scale_x = best.scale_x;
      focals.push_back(best.focal_length);
      scales.push_back(best.scale_x);
    }
  }
  // f and S: robust (median) means over the views.
  if (!focals.empty()) {
    seed->camera.focal_length = Median(focals);
    seed->camera.scale_x = Median(scales);
    seed->intrinsics_estimated = true;
  }
  // Pass 2: every view again with the common f and S known (also rescues
  // views whose f was undetermined, e.g. fronto-parallel planar ones).
  if (options.resolve_with_median_intrinsics || focals.empty()) {
    LineSolverOptions known = options.solver;
    known.estimate_intrinsics = false;
    for (int k = 0; k < num_obs; ++k) {
      ViewSeed& view = seed->views[k];
      if (view.status == LineSolverStatus::kInvalidInput) continue;
      int inliers = 0;
      const LineSolverSummary s = SolveView((*data)[k], seed->camera, known, options, &inliers);
      if (!s.ok()) continue;  // keep pass 1's result and status
      const LineSolution& best = s.solutions.front();
      view.world_from_camera = world_from_landmark * best.camera_from_landmark.Inverse();
      view.reprojection_rms_px = best.reprojection_rms_px;
      view.num_inliers = inliers;
      view.status = LineSolverStatus::kOk;
      view.message.clear();
    }
  }
  for (int k = 0; k < num_obs; ++k) {
    if (seed->views[k].ok()) {
      seed->world_from_camera[k] = seed->views[k].world_from_camera;
    } else {
      seed->failed_views.push_back(k);
    }
  }
}

// The robust station pick (ClosedFormOptions::robust_station_choice) among
// the means of the station's best views; `mean` unless a candidate is
// clearly better. `poses` are the station's per-view eq. (6) poses, `views`
// every observation of the station with a chain.
Rigid3d RobustStationPose(const std::vector<Rigid3d>& poses, const std::vector<int>& views, const Rigid3d& mean,
                          const ChainPredictor& chain, const std::function<Rigid3d(const Rigid3d&)>& as_base) {
  // Score of a station pose: first the number of views it cannot predict
  // (landmark behind the camera: the refinement would refuse the seed),
  // then the least median of the views' chain RMS, robust to a minority of
  // wrong views whatever their error and free of a threshold in px.
  struct Score {
    int invalid = 0;
    double median_rms = 0.0;
  };
  auto score = [&](const Rigid3d& w) {
    Score sc;
    std::vector<double> rms;
    for (int k : views) {
      if (chain.Coordinates(k) == 0.0) continue;
      const double r = chain.Rms(w, k);
      if (r >= kInvalidPx) ++sc.invalid;
      rms.push_back(r);
    }
    sc.median_rms = rms.empty() ? 0.0 : Median(rms);
    return sc;
  };
  auto better = [](const Score& a, const Score& b) {
    return a.invalid != b.invalid ? a.invalid < b.invalid : a.median_rms < b.median_rms;
  };
  // Candidates: the means of the m views that reprojected best on their own
  // through the chain, m = 1 .. all (m = all is the paper's mean).
  const size_t n = poses.size();
  std::vector<std::pair<Score, size_t>> order;
  for (size_t j = 0; j < n; ++j) order.push_back({score(as_base(poses[j])), j});
  std::stable_sort(order.begin(), order.end(), [&](const auto& a, const auto& b) { return better(a.first, b.first); });
  const Score mean_score = score(mean);
  Score best = mean_score;
  Rigid3d best_pose = mean;
  std::vector<Rigid3d> top;
  for (size_t m = 0; m + 1 < n; ++m) {
    top.push_back(poses[order[m].second]);
    const Rigid3d candidate = as_base(MeanPose(top));
    const Score c = score(candidate);
    if (better(c, best)) {
      best = c;
      best_pose = candidate;
    }
  }
  // Only a clearly better candidate replaces the mean: when every view is
  // sound the chain's errors come mostly from the nominal hand-eye and
  // intrinsics, and the mean of all views is the better estimate.
  if (best.invalid < mean_score.invalid ||
      (best.invalid == mean_score.invalid && best.median_rms < kRobustChoiceGain * mean_score.median_rms &&
       mean_score.median_rms - best.median_rms > kRobustChoiceMinGainPx)) {
    return best_pose;
  }
  return mean;
}

// Step 3 of the header: every station from its views (eq. 6 inverted with the
// nominal hand_from_camera, then the mean over the postures), or its
// odometry when no view succeeded and that is allowed.
Status EstimateStations(const Dataset& dataset, const ClosedFormOptions& options, const ChainPredictor& chain,
                        const std::vector<std::vector<int>>& station_views, ClosedFormSeed* seed) {
  const RobotModel& robot = dataset.robot.model;
  const int num_stations = static_cast<int>(dataset.stations.size());
  std::vector<std::vector<Rigid3d>> per_station(num_stations);
  for (int s = 0; s < num_stations; ++s) {
    for (int k : station_views[s]) {
      if (!seed->views[k].ok()) continue;
      const Rigid3d base_from_hand = ObservationBaseFromHand(robot, dataset.observations[k]);
      per_station[s].push_back(WorldFromBase(seed->world_from_camera[k], base_from_hand, seed->hand_from_camera));
    }
  }
  const auto as_base = [&](const Rigid3d& w) {
    return robot.base == BaseType::kPlanar ? PlanarToRigid3(Rigid3ToPlanar(w)) : w;
  };
  seed->stations.resize(num_stations);
  for (int s = 0; s < num_stations; ++s) {
    StationSeed& st = seed->stations[s];
    if (per_station[s].empty()) {
      if (options.allow_odometry_fallback && dataset.stations[s].odometry && robot.base == BaseType::kPlanar) {
        st.pose = *dataset.stations[s].odometry;
        st.world_from_base = PlanarToRigid3(st.pose);
        st.from_odometry = true;
        continue;
      }
      return Status::Error("closed form: station " + std::to_string(s) +
                           " has no solvable observation and no odometry to fall back on");
    }
    st.num_views = static_cast<int>(per_station[s].size());
    const Rigid3d mean = as_base(MeanPose(per_station[s]));
    st.world_from_base = mean;
    st.pose = Rigid3ToPlanar(mean);
    const Rigid3d chosen = options.robust_station_choice && per_station[s].size() > 1
                               ? RobustStationPose(per_station[s], station_views[s], mean, chain, as_base)
                               : mean;
    st.robust_world_from_base = chosen;
    st.robust_differs = !(chosen.translation == mean.translation && chosen.rotation == mean.rotation);
  }
  for (const auto& st : seed->stations) {
    seed->world_from_base.push_back(st.world_from_base);
    seed->planar_stations.push_back(st.pose);
    seed->robust_world_from_base.push_back(st.from_odometry ? st.world_from_base : st.robust_world_from_base);
    seed->robust_differs = seed->robust_differs || st.robust_differs;
  }
  return Status::Ok();
}

}  // namespace

Status ClosedFormOptions::Validate() const {
  if (const Status s = solver.Validate(); !s.ok()) return Status::Error("solver: " + s.message());
  if (use_ransac) {
    if (const Status s = ransac.Validate(); !s.ok()) return Status::Error("ransac: " + s.message());
  }
  return Status::Ok();
}

namespace {

// Every view solved alone (the seed's views, world_from_camera and failed
// views), after the options and the observation count are checked.
StatusOr<ClosedFormSeed> SolveViews(const Dataset& dataset, const ClosedFormOptions& options,
                                    std::vector<ViewData>* data) {
  if (const Status valid = options.Validate(); !valid.ok()) {
    return Status::Error("closed form: invalid options: " + valid.message());
  }
  const int num_obs = static_cast<int>(dataset.observations.size());
  if (num_obs == 0) return Status::Error("closed form: the dataset has no observations");
  ClosedFormSeed seed;
  seed.camera = dataset.camera.camera;
  seed.hand_from_camera = dataset.robot.model.hand_from_camera;
  seed.views.resize(num_obs);
  seed.world_from_camera.assign(num_obs, Rigid3d::Identity());
  SolveEveryView(dataset, options, &seed, data);
  return seed;
}

}  // namespace

StatusOr<ClosedFormSeed> SolveViewsClosedForm(const Dataset& dataset, const ClosedFormOptions& options) {
  std::vector<ViewData> data;
  return SolveViews(dataset, options, &data);
}

StatusOr<ClosedFormSeed> SeedFromClosedForm(const Dataset& dataset, const ClosedFormOptions& options) {
  std::vector<ViewData> data;
  auto solved = SolveViews(dataset, options, &data);
  if (!solved.ok()) return solved;
  ClosedFormSeed seed = std::move(solved).value();
  const int num_obs = static_cast<int>(dataset.observations.size());
  const int num_stations = static_cast<int>(dataset.stations.size());
  if (static_cast<int>(seed.failed_views.size()) == num_obs) {
    std::ostringstream m;
    m << "closed form: no observation could be solved (observation 0: " << ToString(seed.views[0].status);
    if (!seed.views[0].message.empty()) m << ", " << seed.views[0].message;
    m << ")";
    return Status::Error(m.str());
  }

  // Every observation of each station that has a chain (joints or a pose).
  std::vector<std::vector<int>> station_views(num_stations);
  for (int k = 0; k < num_obs; ++k) {
    const Observation& obs = dataset.observations[k];
    if (obs.station < 0 || obs.station >= num_stations || (!obs.joints && !obs.base_from_hand)) continue;
    station_views[obs.station].push_back(k);
  }
  const ChainPredictor chain(dataset, seed.camera, seed.hand_from_camera, data);
  if (Status s = EstimateStations(dataset, options, chain, station_views, &seed); !s.ok()) return s;

  // Reprojection RMS through the chain, on the undistorted features (a
  // prediction behind the camera counts as 1e6 px).
  double sum = 0.0;
  long count = 0;
  for (int s = 0; s < num_stations; ++s) {
    for (int k : station_views[s]) {
      const double r = chain.Rms(seed.world_from_base[s], k);
      sum += r * r * chain.Coordinates(k);
      count += static_cast<long>(chain.Coordinates(k));
    }
  }
  seed.reprojection_rms_px = count > 0 ? std::sqrt(sum / count) : 0.0;
  return seed;
}

CalibrationEstimate EstimateFromClosedForm(const Dataset& dataset, const ClosedFormSeed& seed) {
  CalibrationEstimate e = NominalCalibration(dataset);
  e.camera = seed.camera;
  e.camera.width = dataset.camera.width;
  e.camera.height = dataset.camera.height;
  e.hand_from_camera = seed.hand_from_camera;
  e.world_from_base = seed.world_from_base;
  return e;
}

}  // namespace activecal
