#include "estimation/dataset/section_readers.h"

#include <string>

#include "estimation/dataset/pose_formats.h"
#include "estimation/dataset/target_layout.h"

namespace activecal {
namespace {

using yaml::Fail;
using yaml::Join;
using yaml::Node;
using yaml::Printable;
using yaml::ShortNumber;

Circle3d ParseCircle(const Node& node) {
  Circle3d circle;
  circle.center = node.Required("center").Vector3();
  circle.normal = node.Required("normal").Vector3();
  if (!(circle.normal.norm() > 0.0)) Fail(Join(node.path(), "normal"), "must not be the zero vector");
  circle.radius = node.Required("radius").PositiveNumber();
  return circle;
}

Sphere3d ParseSphere(const Node& node) {
  Sphere3d sphere;
  sphere.center = node.Required("center").Vector3();
  sphere.radius = node.Required("radius").PositiveNumber();
  return sphere;
}

// The rotation of a pose node: 3 rows, or one of the two quaternion keys.
Eigen::Quaterniond ParsePoseRotation(const Node& node, std::string* warning) {
  const Node rotation = node.Optional("rotation");
  const Node wxyz = node.Optional("quaternion_wxyz");
  const Node xyzw = node.Optional("quaternion_xyzw");
  const int given = (rotation ? 1 : 0) + (wxyz ? 1 : 0) + (xyzw ? 1 : 0);
  if (given == 0) Fail(Join(node.path(), "rotation"), "missing required key (or quaternion_wxyz / quaternion_xyzw)");
  if (given > 1) Fail(node.path(), "give exactly one of rotation, quaternion_wxyz and quaternion_xyzw");
  if (rotation) {
    const std::string expected = "expected a 3x3 rotation [[r11, r12, r13], [r21, ...], [r31, ...]]";
    if (!rotation.IsSequence()) Fail(rotation.path(), expected + ", got " + yaml::Describe(rotation));
    if (rotation.size() != 3) Fail(rotation.path(), expected + ", got " + yaml::Plural(rotation.size(), "row"));
    Eigen::Matrix3d r;
    for (size_t i = 0; i < 3; ++i) r.row(static_cast<Eigen::Index>(i)) = rotation[i].Vector3();
    auto checked = CheckedRotation(r, warning);
    if (!checked.ok()) Fail(rotation.path(), checked.message());
    return Eigen::Quaterniond(*checked);
  }
  const Node& q = wxyz ? wxyz : xyzw;
  const Eigen::VectorXd v = q.Numbers(4, wxyz ? "w, x, y, z" : "x, y, z, w");
  const Eigen::Vector4d as_wxyz = wxyz ? Eigen::Vector4d(v[0], v[1], v[2], v[3]) : Eigen::Vector4d(v[3], v[0], v[1], v[2]);
  auto checked = CheckedQuaternion(as_wxyz, warning);
  if (!checked.ok()) Fail(q.path(), checked.message());
  return *checked;
}

}  // namespace

void ParseImageSize(const Node& size, int* width, int* height) {
  size.RequireLength(2, "expected 2 integers (width, height)");
  const int w = size[0].Integer(), h = size[1].Integer();
  if (w <= 0) Fail(size[0].path(), "width must be positive, got " + std::to_string(w));
  if (h <= 0) Fail(size[1].path(), "height must be positive, got " + std::to_string(h));
  for (int i = 0; i < 2; ++i) {
    const int v = i == 0 ? w : h;
    if (v > limits::kMaxImageSide) {
      Fail(size[i].path(), std::string(i == 0 ? "width " : "height ") + std::to_string(v) + " is above the limit of " +
                               std::to_string(limits::kMaxImageSide) + " px (datasets/FORMAT.md, Limits)");
    }
  }
  if (static_cast<int64_t>(w) * h > limits::kMaxImagePixels) {
    Fail(size.path(), std::to_string(w) + " x " + std::to_string(h) + " px is above the limit of " +
                          std::to_string(limits::kMaxImagePixels) + " pixels (datasets/FORMAT.md, Limits)");
  }
  *width = w;
  *height = h;
}

Rigid3d PoseReader::Read(const Node& node) {
  node.RequireMap();
  std::string warning;
  const Eigen::Quaterniond q = ParsePoseRotation(node, &warning);
  const Eigen::Vector3d t = node.Required("translation").Vector3();
  if (!warning.empty() && repaired_++ == 0) first_ = node.path() + ": " + warning;
  return Rigid3d(q, t);
}

std::vector<std::string> PoseReader::Warnings(const std::string& file) const {
  if (repaired_ == 0) return {};
  return {file + ": " + std::to_string(repaired_) + (repaired_ == 1 ? " pose" : " poses") +
          " re-orthonormalised (rotation not orthonormal to 1e-6, within 1e-3), the first " + first_};
}

void ParsePixelPitch(const Node& pitch, Camera* camera) {
  const Eigen::VectorXd p = pitch.Numbers(2, "dx, dy in m/px");
  if (!(p[0] > 0.0)) Fail(pitch[0].path(), "must be positive, got " + ShortNumber(p[0]));
  if (!(p[1] > 0.0)) Fail(pitch[1].path(), "must be positive, got " + ShortNumber(p[1]));
  camera->pixel_pitch_x = p[0];
  camera->pixel_pitch_y = p[1];
}

void ParseLandmarkFeatures(const Node& node, LandmarkSection* landmark) {
  const Node points = node.OptionalList("points");
  for (size_t i = 0; i < points.ListSize(); ++i) landmark->points.push_back(points[i].Vector3());
  const Node segments = node.OptionalList("segments");
  for (size_t i = 0; i < segments.ListSize(); ++i) {
    const Node s = segments[i];
    s.RequireLength(2, "expected 2 point ids [i, j]");
    const int a = s[0].Id(landmark->points.size(), "point", "landmark.points");
    const int b = s[1].Id(landmark->points.size(), "point", "landmark.points");
    if (a == b) Fail(s.path(), "a segment needs two different point ids, got " + std::to_string(a) + " twice");
    landmark->segments.emplace_back(a, b);
  }
  const Node circles = node.OptionalList("circles");
  for (size_t i = 0; i < circles.ListSize(); ++i) landmark->circles.push_back(ParseCircle(circles[i]));
  const Node spheres = node.OptionalList("spheres");
  for (size_t i = 0; i < spheres.ListSize(); ++i) landmark->spheres.push_back(ParseSphere(spheres[i]));
}

DhJoint ParseDhJoint(const Node& node, bool theta_offset_optional) {
  DhJoint joint;
  joint.a = node.Required("a").Number();
  joint.alpha = node.Required("alpha").Number();
  joint.d = node.Required("d").Number();
  if (!theta_offset_optional || node.Has("theta_offset")) {
    joint.theta_offset = node.Required("theta_offset").Number();
  }
  if (const Node limits = node.Optional("limits")) {
    const Eigen::VectorXd l = limits.Numbers(2, "min, max in rad");
    if (!(l[0] <= l[1])) {
      Fail(limits.path(), "min " + ShortNumber(l[0]) + " is greater than max " + ShortNumber(l[1]));
    }
    joint.min_angle = l[0];
    joint.max_angle = l[1];
  }
  return joint;
}

TargetDescription ParseTargetDescription(const Node& node) {
  TargetDescription t;
  const Node type = node.Required("type");
  const std::string name = type.String();
  if (name == "chessboard") {
    t.type = TargetType::kChessboard;
  } else if (name == "charuco") {
    t.type = TargetType::kCharuco;
  } else if (name == "apriltag") {
    t.type = TargetType::kAprilTag;
  } else if (name == "circle_grid") {
    t.type = TargetType::kCircleGrid;
  } else if (name == "irl2001") {
    // The paper's landmark has a fixed layout: nothing else to read.
    t.type = TargetType::kIrl2001;
    return t;
  } else {
    Fail(type.path(), "unknown target type '" + Printable(name) +
                          "' (known: chessboard, charuco, apriltag, circle_grid, irl2001)");
  }
  // A key the type does not need is read when given, and keeps its default otherwise.
  const auto number = [&node](const char* key, bool required, double* value) {
    if (required || node.Optional(key)) *value = node.Required(key).Number();
  };
  const auto integer = [&node](const char* key, bool required, int* value) {
    if (required || node.Optional(key)) *value = node.Required(key).Integer();
  };
  integer("rows", true, &t.rows);
  integer("cols", true, &t.cols);
  number("square", true, &t.square);
  number("marker", t.type == TargetType::kCharuco || t.type == TargetType::kAprilTag, &t.marker);
  number("radius", t.type == TargetType::kCircleGrid, &t.radius);
  // The dictionary by id (what the dataset writer writes) or by OpenCV's
  // name ("DICT_5X5_100": what a user's board generator says).
  if (const Node d = node.Optional("dictionary"); d && !d.IsNull()) {
    if (d.IsMap() || d.IsSequence()) Fail(d.path(), "expected a dictionary's name or id, got " + d.Describe());
    const StatusOr<int> id = ParseArucoDictionary(d.String());
    if (!id.ok()) Fail(d.path(), id.message());
    t.dictionary = *id;
  }
  integer("first_id", false, &t.first_id);
  const Status valid = ValidateTarget(t);
  if (!valid.ok()) Fail(node.path(), valid.message());
  return t;
}

}  // namespace activecal
