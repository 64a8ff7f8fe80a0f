#include "estimation/detection/real_import.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset_io.h"
#include "estimation/io/input_guard.h"
#include "estimation/io/strict_number.h"
#include "estimation/io/yaml_reader.h"
#include "estimation/detection/image_file.h"

namespace activecal {
namespace fs = std::filesystem;

StatusOr<RealSource> ParseRealSource(const std::string& name) {
  if (name == "tabb") return RealSource::kTabb;
  if (name == "visp_eye_in_hand") return RealSource::kVispEyeInHand;
  if (name == "visp_chessboard") return RealSource::kVispChessboard;
  if (name == "visp_circles") return RealSource::kVispCircles;
  if (name == "visp_eye_to_hand") return RealSource::kVispEyeToHand;
  return Status::Error("unknown source '" + name +
                       "' (known: tabb, visp_eye_in_hand, visp_eye_to_hand, visp_chessboard, visp_circles)");
}

TargetDescription RealSourceTarget(RealSource source) {
  TargetDescription t;
  t.type = TargetType::kChessboard;
  switch (source) {
    case RealSource::kTabb:  // calibration_object.txt: 8x6 chessboard, tile 28.5 mm
      t.cols = 8;
      t.rows = 6;
      t.square = 0.0285;
      break;
    case RealSource::kVispEyeInHand:  // chessboard-data.txt: 9 x 6, 0.0236 m
      t.cols = 9;
      t.rows = 6;
      t.square = 0.0236;
      break;
    case RealSource::kVispChessboard:  // default-chessboard.cfg: 9 x 6, 0.025 m
      t.cols = 9;
      t.rows = 6;
      t.square = 0.025;
      break;
    case RealSource::kVispCircles:  // default-circles.cfg: 6 x 6 circles, 0.034 m apart
      t.type = TargetType::kCircleGrid;
      t.cols = 6;
      t.rows = 6;
      t.square = 0.034;
      // grid2d.fig draws radius 450 at spacing 1350 (xfig units): a third.
      t.radius = 0.034 / 3.0;
      break;
    case RealSource::kVispEyeToHand:  // apriltag-data.txt: one 36h11 tag, 0.048 m
      t.type = TargetType::kAprilTag;
      t.rows = t.cols = 1;
      t.marker = t.square = 0.048;
      break;  // first_id: found in the first image (ImportRealSet)
  }
  return t;
}

// ViSP's camera XML (vpXmlParserCamera) read as XML, not by pattern: the
// comments dropped, exactly one <camera> element, and in it each of px, py,
// u0, v0 (and kud, its distorted model's k1) at most once with a strict
// decimal number. std::regex is not used on input (its recursion overflows
// the stack on a long number).
namespace {

// One image and its robot pose (if any), before detection.
struct RawView {
  std::string file;  // absolute
  std::optional<Rigid3d> base_from_hand;
};

// Through the input guard (estimation/io/input_guard.h): a pose file
// that is a folder, a FIFO or /dev/zero is refused by name.
std::string ReadText(const fs::path& path, InputKind kind, Status* status) {
  StatusOr<std::string> text = ReadInputFile(path.string(), kind);
  if (!text.ok()) {
    *status = Status::Error(path.string() + ": " + text.message());
    return "";
  }
  return std::move(*text);
}

// robot_cali.txt: a count, then that many 4x4 row-major matrices (mm).
StatusOr<std::vector<RawView>> ReadTabb(const fs::path& dir) {
  Status status;
  const fs::path file = dir / "robot_cali.txt";
  const std::string text = ReadText(file, InputKind::kPoseFile, &status);
  if (!status.ok()) return status;
  std::istringstream in(text);
  int count = 0;
  if (!(in >> count) || count <= 0) return Status::Error(file.string() + ": first line must be the pose count");
  if (static_cast<size_t>(count) > limits::kMaxObservations) {
    return Status::Error(file.string() + ": " + std::to_string(count) + " poses, more than the limit of " +
                         std::to_string(limits::kMaxObservations) + " (datasets/FORMAT.md, Limits)");
  }
  std::vector<RawView> views;
  for (int i = 0; i < count; ++i) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        if (!(in >> m(r, c)) || !std::isfinite(m(r, c))) {
          std::ostringstream s;
          s << file.string() << ": matrix " << i << " entry (" << r << ", " << c << "): not a number";
          return Status::Error(s.str());
        }
    const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
    if (OrthonormalityError(rot) > 1e-4) {
      std::ostringstream s;
      s << file.string() << ": matrix " << i << ": rotation not orthonormal to 1e-4";
      return Status::Error(s.str());
    }
    // B_i = base -> gripper: the base's pose in the hand frame (SOURCE.md),
    // hand_from_base in mm. Invert for base_from_hand; metres.
    const Rigid3d hand_from_base(ProjectToRotation(rot), Eigen::Vector3d(m.topRightCorner<3, 1>() * 1e-3));
    char name[32];
    std::snprintf(name, sizeof(name), "image%02d.png", i);
    views.push_back({(dir / name).string(), hand_from_base.Inverse()});
  }
  return views;
}

// franka_pose_rPe_N.yaml: vpPoseVector data [tx ty tz tux tuy tuz], rMe.
// Read as the dataset is (estimation/io/yaml_reader.h): the input
// guard, strict decimal numbers, no duplicate keys.
StatusOr<Rigid3d> ReadVispPose(const fs::path& file) {
  return yaml::Guarded<Rigid3d>(file.string(), [&]() {
    const yaml::Node root = yaml::LoadFile(file.string(), yaml::NonFinite::kNotAllowed, InputKind::kPoseFile);
    root.RequireMap();
    const yaml::Node data = root.Required("data");
    data.RequireLength(6, "expected 6 numbers [tx ty tz tux tuy tuz]");
    double v[6];
    for (size_t i = 0; i < 6; ++i) {
      const yaml::Node item = data[i];
      if (item.IsSequence()) {
        item.RequireLength(1, "expected [number]");
        v[i] = item[0].Number();
      } else {
        v[i] = item.Number();
      }
    }
    return Rigid3d::FromAngleAxis(Eigen::Vector3d(v[3], v[4], v[5]), Eigen::Vector3d(v[0], v[1], v[2]));
  });
}

// Files in dir named prefix<N>suffix (N one or more decimal digits),
// sorted by N. A name whose number does not fit an int
// (chessboard-99999999999.jpg) is left out with a warning rather than
// guessed at. Matched by hand, not std::regex: no regex runs on input (its
// recursion overflows the stack on long names).
std::vector<std::pair<int, fs::path>> NumberedFiles(const fs::path& dir, const std::string& prefix,
                                                    const std::string& suffix, std::vector<std::string>* warnings) {
  std::vector<std::pair<int, fs::path>> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    // Zero padding (image007) is decimal padding, not octal.
    const size_t first = digits.find_first_not_of('0');
    const std::string significant = first == std::string::npos ? "0" : digits.substr(first);
    int64_t n = 0;
    if (significant.size() > 10 || ParseDecimalInteger(significant, &n) != NumberSyntax::kOk || n > INT32_MAX) {
      warnings->push_back(PrintableValue(name, 255) + ": its number is out of range, left out");
      continue;
    }
    out.emplace_back(static_cast<int>(n), entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

StatusOr<std::vector<RawView>> ReadVispEyeInHand(const fs::path& dir, std::vector<std::string>* warnings) {
  std::vector<RawView> views;
  for (const auto& [n, image] : NumberedFiles(dir, "franka_image-", ".png", warnings)) {
    const fs::path pose = dir / ("franka_pose_rPe_" + std::to_string(n) + ".yaml");
    if (!fs::exists(pose)) return Status::Error(pose.string() + ": missing (the pose of " + image.string() + ")");
    auto p = ReadVispPose(pose);
    if (!p.ok()) return p.status();
    views.push_back({image.string(), *p});
  }
  return views;
}

// px, py, u0, v0, kud from ViSP's franka_camera.xml (VispCameraXml);
// nullopt when the file is absent or has no <px>. A focal length that is not
// positive is an error naming the file and the tag.
StatusOr<std::optional<Camera>> ReadVispCamera(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::optional<Camera>();
  Status status;
  const std::string text = ReadText(file, InputKind::kCameraFile, &status);
  if (!status.ok()) return status;
  auto values = VispCameraXml(file.string(), text);
  if (!values.ok()) return values.status();
  if (!*values) return std::optional<Camera>();
  const auto [px, py, u0, v0, kud] = **values;
  if (!(px > 0.0) || !(py > 0.0)) return Status::Error(file.string() + ": <px>, <py>: must be positive");
  Camera c;
  c.focal_length = py;  // pitch 1: f in pixels, S = px / py
  c.scale_x = px / py;
  c.cx = u0;
  c.cy = v0;
  c.distortion = {kud, 0.0, 0.0, 0.0, 0.0};
  return std::optional<Camera>(c);
}

double RotationAngle(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(r).angle();
}

// See RealImportOptions::disambiguate_symmetric_boards.
int Disambiguate(const TargetDescription& target, const std::vector<Rigid3d>& base_from_hand,
                 const cv::Size& size, std::vector<TargetDetection>* detections) {
  if (detections->size() < 3) return 0;
  const LandmarkSection l = TargetLandmark(target);
  std::vector<cv::Point3f> obj;
  for (const auto& p : l.points) obj.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::vector<cv::Point3f>> objs;
  std::vector<std::vector<cv::Point2f>> imgs;
  for (const auto& d : *detections) {
    std::vector<cv::Point2f> v;
    for (const auto& p : d.points) v.emplace_back(p.uv.x(), p.uv.y());
    imgs.push_back(v);
    objs.push_back(obj);
  }
  // The order of a view changes only its pose, not the intrinsics: calibrate
  // once, then compare both orders' rotations with the robot's.
  cv::Mat k, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  cv::calibrateCamera(objs, imgs, size, k, dist, rvecs, tvecs);
  const auto camera_from_board = [&](size_t i, bool reversed) {
    cv::Mat rvec, tvec;
    std::vector<cv::Point2f> v = imgs[i];
    if (reversed) std::reverse(v.begin(), v.end());
    cv::solvePnP(obj, v, k, dist, rvec, tvec);
    cv::Mat r;
    cv::Rodrigues(rvec, r);
    Eigen::Matrix3d e;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) e(a, b) = r.at<double>(a, b);
    return e;
  };
  const Eigen::Matrix3d c0 = camera_from_board(0, false);
  const Eigen::Matrix3d h0 = base_from_hand[0].RotationMatrix();
  int flipped = 0;
  for (size_t i = 1; i < detections->size(); ++i) {
    // base_from_board is fixed: H_i^T H_0 = X C_i C_0^T X^T, so both sides
    // have the same rotation angle whatever the hand-eye rotation X.
    const double robot = RotationAngle(base_from_hand[i].RotationMatrix().transpose() * h0);
    const double as_is = std::abs(RotationAngle(camera_from_board(i, false) * c0.transpose()) - robot);
    const double reversed = std::abs(RotationAngle(camera_from_board(i, true) * c0.transpose()) - robot);
    if (reversed < as_is) {
      (*detections)[i] = ReverseChessboardOrder(target, (*detections)[i]);
      ++flipped;
    }
  }
  // The views now agree with view 0; which of the two board frames they
  // agree on should not depend on which image sorts first (two imports of
  // the same images in another order gave target frames half a turn apart):
  // the frame most views were detected in is kept, every view turned when
  // more were reversed than kept (a tie keeps view 0's).
  const int n = static_cast<int>(detections->size());
  if (flipped > n - flipped) {
    for (auto& d : *detections) d = ReverseChessboardOrder(target, d);
    flipped = n - flipped;
  }
  return flipped;
}

}  // namespace

StatusOr<RealImportResult> ImportRealSet(RealSource source, const std::string& input_dir,
                                         const RealImportOptions& options) {
  const fs::path dir = fs::absolute(input_dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::Error(input_dir + ": not a folder");
  RealImportResult result;
  result.target = RealSourceTarget(source);

  std::vector<RawView> raw;
  std::optional<Camera> nominal;
  switch (source) {
    case RealSource::kTabb: {
      auto v = ReadTabb(dir);
      if (!v.ok()) return v.status();
      raw = *v;
      break;
    }
    case RealSource::kVispEyeInHand: {
      auto v = ReadVispEyeInHand(dir, &result.warnings);
      if (!v.ok()) return v.status();
      raw = *v;
      auto camera = ReadVispCamera(dir / "franka_camera.xml");
      if (!camera.ok()) return camera.status();
      nominal = *camera;
      break;
    }
    case RealSource::kVispEyeToHand: {
      // The duality of header comment: base_from_hand := inverse(rMe).
      auto v = ReadVispEyeInHand(dir, &result.warnings);
      if (!v.ok()) return v.status();
      raw = *v;
      for (RawView& view : raw) view.base_from_hand = view.base_from_hand->Inverse();
      auto camera = ReadVispCamera(dir / "franka_camera.xml");
      if (!camera.ok()) return camera.status();
      nominal = *camera;
      // The tag's id is not in apriltag-data.txt: the first image that shows
      // one 36h11 tag names it.
      TargetDescription probe = result.target;
      probe.cols = 587;  // every 36h11 id, 0-586
      probe.square = 2.0 * probe.marker;
      for (const RawView& view : raw) {
        if (options.should_stop && options.should_stop()) return Status::Error("interrupted");
        const StatusOr<cv::Mat> img = ReadGreyImageFile(view.file);
        if (!img.ok()) continue;
        auto det = DetectTarget(*img, probe, options.detect);
        if (det.ok() && det->points.size() == 4) {
          result.target.first_id = det->points[0].id / 4;
          break;
        }
      }
      break;
    }
    case RealSource::kVispChessboard:
      for (const auto& [n, image] : NumberedFiles(dir, "chessboard-", ".jpg", &result.warnings)) raw.push_back({image.string(), {}});
      break;
    case RealSource::kVispCircles:
      for (const auto& [n, image] : NumberedFiles(dir, "circles-", ".jpg", &result.warnings)) raw.push_back({image.string(), {}});
      break;
  }
  if (raw.empty()) return Status::Error(input_dir + ": no images of this source's naming found");
  result.images_total = static_cast<int>(raw.size());

  // Detect.
  std::vector<TargetDetection> detections;
  std::vector<RawView> used;
  cv::Size size;
  // The images left out with why: a warning each, and they travel in the
  // dataset (left_out).
  std::vector<std::pair<std::string, std::string>> left_out;
  const auto leave_out = [&](const std::string& file, const std::string& name, const std::string& why) {
    result.warnings.push_back(name + ": " + why + ", left out");
    left_out.emplace_back(file, why);
  };
  int done = 0;
  for (const RawView& v : raw) {
    if (options.should_stop && options.should_stop()) return Status::Error("interrupted");
    if (options.progress) options.progress(done++, static_cast<int>(raw.size()));
    const std::string name = PrintableValue(fs::path(v.file).filename().string(), 255);
    if (!fs::exists(v.file)) {
      leave_out(v.file, name, "missing");
      continue;
    }
    // Through the input guard and the header check (image_file.h): a folder,
    // a FIFO, a sparse 10 GB file or a 30000 x 30000 PNG is refused before
    // it is decoded.
    const StatusOr<cv::Mat> read = ReadGreyImageFile(v.file);
    if (!read.ok()) {
      leave_out(v.file, name, read.message());
      continue;
    }
    const cv::Mat& img = *read;
    if (size.area() == 0) size = img.size();
    if (img.size() != size) {
      std::ostringstream why;
      why << "size " << img.cols << "x" << img.rows << " differs from " << size.width << "x" << size.height;
      leave_out(v.file, name, why.str());
      continue;
    }
    auto det = DetectTarget(img, result.target, options.detect);
    if (!det.ok()) {
      leave_out(v.file, name, det.message());
      continue;
    }
    detections.push_back(*det);
    used.push_back(v);
  }
  if (used.empty()) return Status::Error(input_dir + ": the target was found in none of the images");
  result.images_used = static_cast<int>(used.size());

  if (options.disambiguate_symmetric_boards && IsHalfTurnSymmetric(result.target) && used[0].base_from_hand) {
    std::vector<Rigid3d> bfh;
    for (const auto& v : used) bfh.push_back(*v.base_from_hand);
    result.boards_flipped = Disambiguate(result.target, bfh, size, &detections);
  }

  // The dataset.
  Dataset& d = result.dataset;
  d.name = source == RealSource::kTabb             ? "tabb_rwhec_dataset1"
           : source == RealSource::kVispEyeInHand ? "visp_eye_in_hand"
           : source == RealSource::kVispCircles   ? "visp_circles"
           : source == RealSource::kVispEyeToHand ? "visp_eye_to_hand"
                                                    : "visp_chessboard";
  d.camera.width = size.width;
  d.camera.height = size.height;
  d.camera.has_pixel_pitch = false;
  d.camera.num_distortion = 5;
  Camera cam = nominal ? *nominal : NominalCamera(size.width, size.height);
  cam.width = size.width;
  cam.height = size.height;
  d.camera.camera = cam;
  d.landmark = TargetLandmark(result.target);
  d.landmark.target = result.target;
  d.robot.model.base = BaseType::kSpatial;
  if (source == RealSource::kVispEyeToHand) d.robot.setup = HandEyeSetup::kEyeToHand;
  const bool per_view_stations = source == RealSource::kVispChessboard || source == RealSource::kVispCircles;
  d.stations.resize(per_view_stations ? used.size() : 1);
  const fs::path out_dir = fs::absolute(options.dataset_dir.empty() ? "." : options.dataset_dir);
  for (size_t i = 0; i < used.size(); ++i) {
    Observation o;
    o.station = per_view_stations ? static_cast<int>(i) : 0;
    o.base_from_hand = used[i].base_from_hand ? *used[i].base_from_hand : Rigid3d::Identity();
    o.image = DatasetImagePath(used[i].file, out_dir.string(), options.absolute_image_paths);
    o.points = detections[i].points;
    o.segments = detections[i].segments;
    o.conics = detections[i].conics;
    d.observations.push_back(std::move(o));
    result.image_files.push_back(used[i].file);
  }
  for (const auto& [file, why] : left_out)
    d.left_out.push_back({DatasetImagePath(file, out_dir.string(), options.absolute_image_paths), why});
  return result;
}

int DisambiguateSymmetricBoards(const TargetDescription& target, const std::vector<Rigid3d>& base_from_hand,
                                const cv::Size& image_size, std::vector<TargetDetection>* detections) {
  return Disambiguate(target, base_from_hand, image_size, detections);
}

}  // namespace activecal
