#include "activecal/import_settings.h"

#include "estimation/dataset/pose_formats.h"
#include "estimation/dataset/section_readers.h"
#include "estimation/dataset/target_layout.h"
#include "estimation/io/yaml_reader.h"

namespace activecal {

StatusOr<TargetDescription> TargetFrom(const api::ImportOptions& o, const std::string& prefix) {
  if (!o.target_file.empty()) {
    return yaml::Guarded<TargetDescription>(o.target_file, [&]() {
      const yaml::Node root = yaml::LoadFile(o.target_file);
      root.RequireMap();
      return ParseTargetDescription(root.Optional("target") ? root.Required("target") : root);
    });
  }
  TargetDescription t;
  if (o.target == "chessboard") {
    t.type = TargetType::kChessboard;
  } else if (o.target == "charuco") {
    t.type = TargetType::kCharuco;
  } else if (o.target == "apriltag") {
    t.type = TargetType::kAprilTag;
  } else if (o.target == "circle_grid") {
    t.type = TargetType::kCircleGrid;
  } else {
    return Status::Error(prefix + "target: unknown target '" + o.target +
                         "' (known: chessboard, charuco, apriltag, circle_grid)");
  }
  t.rows = o.target_rows;
  t.cols = o.target_cols;
  t.square = o.target_square_m;
  t.marker = o.target_marker_m;
  t.radius = o.target_radius_m;
  const StatusOr<int> dictionary = ParseArucoDictionary(o.target_dictionary);
  if (!dictionary.ok()) return Status::Error(prefix + "target_dictionary: " + dictionary.message());
  t.dictionary = *dictionary;
  t.first_id = o.target_first_id;
  if (Status s = ValidateTarget(t); !s.ok()) return Status::Error(prefix + "target: " + s.message());
  return t;
}

StatusOr<FolderImportOptions> FolderOptionsFrom(const api::ImportOptions& in, const std::string& prefix) {
  FolderImportOptions o;
  o.images = in.images;
  o.poses = in.poses;
  if (!in.pose_format.empty()) {
    auto f = ParsePoseFormat(in.pose_format);
    if (!f.ok()) return Status::Error(prefix + "pose_format: " + f.message());
    o.convention.format = *f;
  }
  if (in.pose_units == "mm") {
    o.convention.metres_per_unit = 1e-3;
  } else if (in.pose_units != "m") {
    return Status::Error(prefix + "pose_units: expected m or mm, got '" + in.pose_units + "'");
  }
  if (in.pose_angle_units == "deg") {
    o.convention.degrees = true;
  } else if (in.pose_angle_units != "rad") {
    return Status::Error(prefix + "pose_angle_units: expected rad or deg, got '" + in.pose_angle_units + "'");
  }
  auto order = ParseRpyOrder(in.rpy_order);
  if (!order.ok()) return Status::Error(prefix + "rpy_order: " + order.message());
  o.convention.rpy_order = *order;
  o.convention.transpose_rotations = in.pose_rotations_transposed;
  if (in.matrix_order == "column_major") {
    o.convention.column_major = true;
  } else if (in.matrix_order != "row_major") {
    return Status::Error(prefix + "matrix_order: expected row_major or column_major, got '" + in.matrix_order + "'");
  }
  o.convention.key = in.pose_key;
  o.urdf = in.urdf;
  o.base_link = in.base_link;
  o.tip_link = in.tip_link;
  o.dh_table = in.dh;
  // A file that states its own units (a FileStorage list's distance_unit)
  // is read by them unless the user stated others.
  o.convention.units_stated = in.pose_units_stated;
  o.convention.angles_stated = in.pose_angle_units_stated;
  if (!in.poses_are.empty()) {
    auto d = ParsePoseDirection(in.poses_are);
    if (!d.ok()) return Status::Error(prefix + "poses_are: " + d.message());
    o.poses_are = *d;
  }
  if (!in.setup.empty()) {
    auto s = ParseHandEyeSetup(in.setup);
    if (!s.ok()) return Status::Error(prefix + "setup: " + s.message());
    o.setup = *s;
  }
  // Read once the images' size is known (it picks one camera of several).
  o.intrinsics_file = in.intrinsics;
  o.intrinsics_key = in.intrinsics_key;
  if (!in.base_frame.empty() || !in.hand_frame.empty() || !in.camera_frame.empty() || !in.target_frame.empty()) {
    FrameNames f;
    if (!in.base_frame.empty()) f.base = in.base_frame;
    if (!in.hand_frame.empty()) f.hand = in.hand_frame;
    if (!in.camera_frame.empty()) f.camera = in.camera_frame;
    if (!in.target_frame.empty()) f.landmark = in.target_frame;
    o.frames = f;
  }
  o.check_target = in.check_conventions;
  if (in.chessboard_detector == "sb") {
    o.detect.chessboard_detector = ChessboardDetector::kSectorBased;
  } else if (in.chessboard_detector == "classic") {
    o.detect.chessboard_detector = ChessboardDetector::kClassic;
  } else {
    return Status::Error(prefix + "chessboard_detector: expected sb or classic, got '" + in.chessboard_detector + "'");
  }
  return o;
}

}  // namespace activecal
