#include "estimation/refine/opencv_baseline.h"

#include <chrono>
#include <map>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "kinematics/frame_chain.h"

namespace activecal {
namespace {

cv::Mat ToCv(const Eigen::Matrix3d& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}

cv::Mat ToCv(const Eigen::Vector3d& v) {
  cv::Mat out;
  cv::eigen2cv(v, out);
  return out;
}

Rigid3d FromCv(const cv::Mat& r, const cv::Mat& t) {
  Eigen::Matrix3d rm;
  Eigen::Vector3d tv;
  cv::cv2eigen(r, rm);
  cv::cv2eigen(t.reshape(1, 3), tv);
  return Rigid3d(ProjectToRotation(rm), tv);
}

}  // namespace

StatusOr<OpenCvBaselineSummary> RunOpenCvBaseline(const Dataset& d,
                                                  const OpenCvBaselineOptions& options) {
  if (const Status valid = options.Validate(); !valid.ok()) {
    return Status::Error("OpenCV baseline options: " + valid.message());
  }
  const auto start = std::chrono::steady_clock::now();
  OpenCvBaselineSummary out;

  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  for (size_t i = 0; i < d.observations.size(); ++i) {
    const Observation& obs = d.observations[i];
    if (obs.points.size() < 4) {
      out.warnings.push_back("observation " + std::to_string(i) + ": fewer than 4 points, left out");
      continue;
    }
    std::vector<cv::Point3f> obj;
    std::vector<cv::Point2f> img;
    for (const PointObservation& p : obs.points) {
      const Eigen::Vector3d& x = d.landmark.points[p.id];
      obj.emplace_back(x.x(), x.y(), x.z());
      img.emplace_back(p.uv.x(), p.uv.y());
    }
    object_points.push_back(obj);
    image_points.push_back(img);
    out.views_used.push_back(static_cast<int>(i));
  }
  if (out.views_used.size() < 3) {
    return Status::Error("OpenCV baseline: needs at least 3 views with 4 or more points, got " +
                         std::to_string(out.views_used.size()));
  }

  const Camera& nominal = d.camera.camera;
  cv::Mat k = cv::Mat(ToOpenCvCameraMatrix(nominal)).clone();
  cv::Mat dist = cv::Mat(ToOpenCvDistortion(nominal), true).reshape(1, 1);
  int flags = cv::CALIB_USE_INTRINSIC_GUESS;  // start from the nominal camera, as a user would
  if (options.fix_distortion) {
    flags |= cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_FIX_TANGENT_DIST;
  } else if (d.camera.num_distortion == 2) {
    flags |= cv::CALIB_FIX_K3 | cv::CALIB_FIX_TANGENT_DIST;  // the paper's k1, k2 model
  }
  if (options.fix_principal_point) flags |= cv::CALIB_FIX_PRINCIPAL_POINT;
  std::vector<cv::Mat> rvecs, tvecs;
  const cv::Size size(std::max(d.camera.width, 1), std::max(d.camera.height, 1));
  try {
    out.reprojection_rms_px = cv::calibrateCamera(
        object_points, image_points, size, k, dist, rvecs, tvecs, flags,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.max_iterations,
                         options.epsilon));
  } catch (const cv::Exception& e) {
    return Status::Error(std::string("OpenCV baseline: calibrateCamera failed: ") + e.what());
  }
  std::vector<double> dist_vec(dist.begin<double>(), dist.end<double>());
  auto camera = FromOpenCv(cv::Matx33d(k), dist_vec, nominal.pixel_pitch_x, nominal.pixel_pitch_y,
                           d.camera.width, d.camera.height);
  if (!camera) return Status::Error("OpenCV baseline: calibrateCamera returned an invalid camera");
  out.camera = *camera;

  // Per-view poses and hand poses, grouped by station.
  std::map<int, std::vector<size_t>> by_station;
  std::vector<Rigid3d> camera_from_landmark(out.views_used.size());
  std::vector<Rigid3d> base_from_hand(out.views_used.size());
  for (size_t v = 0; v < out.views_used.size(); ++v) {
    cv::Mat r;
    cv::Rodrigues(rvecs[v], r);
    camera_from_landmark[v] = FromCv(r, tvecs[v]);
    base_from_hand[v] = ObservationBaseFromHand(d.robot.model, d.observations[out.views_used[v]]);
    by_station[d.observations[out.views_used[v]].station].push_back(v);
  }

  const size_t num_stations = d.stations.size();
  out.world_from_base.assign(num_stations, Rigid3d());
  out.stations.assign(num_stations, Pose2d());
  out.station_ok.assign(num_stations, false);
  std::vector<Rigid3d> hand_from_camera_per_station;
  for (const auto& [station, views] : by_station) {
    if (views.size() < 3) {
      out.warnings.push_back("station " + std::to_string(station) +
                             ": fewer than 3 usable views, no robot-world hand-eye solution");
      continue;
    }
    std::vector<cv::Mat> r_world2cam, t_world2cam, r_base2gripper, t_base2gripper;
    for (size_t v : views) {
      r_world2cam.push_back(ToCv(camera_from_landmark[v].RotationMatrix()));
      t_world2cam.push_back(ToCv(camera_from_landmark[v].translation));
      const Rigid3d hand_from_base = base_from_hand[v].Inverse();
      r_base2gripper.push_back(ToCv(hand_from_base.RotationMatrix()));
      t_base2gripper.push_back(ToCv(hand_from_base.translation));
    }
    cv::Mat r_base2world, t_base2world, r_gripper2cam, t_gripper2cam;
    try {
      cv::calibrateRobotWorldHandEye(
          r_world2cam, t_world2cam, r_base2gripper, t_base2gripper, r_base2world, t_base2world,
          r_gripper2cam, t_gripper2cam,
          options.use_li_method ? cv::CALIB_ROBOT_WORLD_HAND_EYE_LI : cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH);
    } catch (const cv::Exception& e) {
      out.warnings.push_back("station " + std::to_string(station) +
                             ": calibrateRobotWorldHandEye failed: " + e.what());
      continue;
    }
    const Rigid3d camera_from_hand = FromCv(r_gripper2cam, t_gripper2cam);
    if (!camera_from_hand.translation.allFinite()) continue;
    hand_from_camera_per_station.push_back(camera_from_hand.Inverse());
    out.station_ok[station] = true;
  }
  if (hand_from_camera_per_station.empty()) {
    return Status::Error("OpenCV baseline: no station gave a robot-world hand-eye solution");
  }
  out.hand_from_camera = MeanPose(hand_from_camera_per_station);

  // Each station's base from its views with the common hand-eye (eq. 6).
  for (const auto& [station, views] : by_station) {
    if (!out.station_ok[station]) continue;
    std::vector<Rigid3d> bases;
    for (size_t v : views) {
      const Rigid3d world_from_camera = d.landmark.world_from_landmark * camera_from_landmark[v].Inverse();
      bases.push_back(WorldFromBase(world_from_camera, base_from_hand[v], out.hand_from_camera));
    }
    out.world_from_base[station] = MeanPose(bases);
    out.stations[station] = Rigid3ToPlanar(out.world_from_base[station]);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace activecal
