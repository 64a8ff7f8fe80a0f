// Reading and writing the dataset contract (datasets/FORMAT.md).
//
// The reader walks the YAML tree once, converting and validating as it goes;
// the first problem found ends the walk with one message "FILE: KEY: reason".
// Internally a problem is thrown as ParseError and caught at the boundary,
// together with anything yaml-cpp (or the standard library) may throw, so
// that no exception escapes a Read* function.
//
// The writer emits numbers in their shortest round-trip form (std::to_chars),
// which reads back to the identical double, so read(write(d)) == d up to the
// matrix-to-quaternion conversion of rotations (a few 1e-17).
#include "estimation/dataset/dataset_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/target_layout.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

// Tolerance on |R^T R - I| and |det R - 1| for rotations in files.
constexpr double kRotationTolerance = 1e-6;
// A conic has 5 degrees of freedom, so fewer edge points cannot fix one.
constexpr int kMinConicEdgePoints = 5;

// ---------------------------------------------------------------------------
// Reading.

struct ParseError {
  std::string key;     // key path, empty for the whole file
  std::string reason;
};

[[noreturn]] void Fail(const std::string& key, const std::string& reason) {
  throw ParseError{key, reason};
}

std::string Join(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}
std::string Index(const std::string& parent, size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

std::string ShortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

// A value quoted in a message: short, and on one line whatever it holds.
std::string Printable(const std::string& value) {
  constexpr size_t kMaxShown = 40;
  std::string out;
  for (size_t i = 0; i < value.size() && i < kMaxShown; ++i) {
    const unsigned char c = static_cast<unsigned char>(value[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c < 0x20 || c == 0x7f) {
      out += '?';
    } else {
      out += static_cast<char>(c);
    }
  }
  if (value.size() > kMaxShown) out += "...";
  return out;
}

// What a node is, for "expected X, got Y" messages.
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      return "'" + Printable(node.Scalar()) + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
  }
  return "something else";
}

std::string Plural(size_t n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

void RequireMap(const YAML::Node& node, const std::string& key) {
  if (!node.IsMap()) Fail(key, "expected a mapping, got " + Describe(node));
}

void RequireSequence(const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence()) Fail(key, "expected a list, got " + Describe(node));
}

// parent[key] of a mapping, or a ParseError "missing required key".
YAML::Node Required(const YAML::Node& parent, const std::string& parent_key, const char* key) {
  RequireMap(parent, parent_key.empty() ? std::string("(top level)") : parent_key);
  const YAML::Node child = parent[key];
  if (!child) Fail(Join(parent_key, key), "missing required key");
  return child;
}

// parent[key] or an undefined node when absent (parent must be a mapping).
YAML::Node Optional(const YAML::Node& parent, const char* key) { return parent[key]; }

// A quoted scalar ("0.5" in JSON or YAML) is a string, not a number.
bool IsQuoted(const YAML::Node& node) { return node.Tag() == "!"; }

double Number(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) Fail(key, "expected a number, got " + Describe(node));
  if (IsQuoted(node)) Fail(key, "expected a number, got the string " + Describe(node));
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    // yaml-cpp refuses decimals beyond a double's range (1e999); say so.
    const std::string& s = node.Scalar();
    char* end = nullptr;
    errno = 0;
    const double parsed = std::strtod(s.c_str(), &end);
    if (end != s.c_str() && *end == '\0' && errno == ERANGE && std::isinf(parsed)) {
      Fail(key, "number out of range of a double: " + Describe(node));
    }
    Fail(key, "not a number: " + Describe(node));
  }
  if (std::isnan(v)) Fail(key, "NaN is not allowed (every number must be finite)");
  if (std::isinf(v)) Fail(key, "Inf is not allowed (every number must be finite)");
  return v;
}

double PositiveNumber(const YAML::Node& node, const std::string& key) {
  const double v = Number(node, key);
  if (!(v > 0.0)) Fail(key, "must be positive, got " + ShortNumber(v));
  return v;
}

int Integer(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) Fail(key, "expected an integer, got " + Describe(node));
  if (IsQuoted(node)) Fail(key, "expected an integer, got the string " + Describe(node));
  try {
    return node.as<int>();
  } catch (const YAML::Exception&) {
    Fail(key, "not an integer: " + Describe(node));
  }
}

std::string String(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) Fail(key, "expected a string, got " + Describe(node));
  return node.Scalar();
}

// A list of exactly n numbers; `what` explains n in the message when given.
Eigen::VectorXd Numbers(const YAML::Node& node, const std::string& key, size_t n,
                        const std::string& why = "") {
  const std::string expected =
      "expected " + Plural(n, "number") + (why.empty() ? "" : " (" + why + ")");
  if (!node.IsSequence()) Fail(key, expected + ", got " + Describe(node));
  if (node.size() != n) Fail(key, expected + ", got " + std::to_string(node.size()));
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n; ++i) v[static_cast<Eigen::Index>(i)] = Number(node[i], Index(key, i));
  return v;
}

Eigen::Vector2d Vector2(const YAML::Node& node, const std::string& key) {
  return Numbers(node, key, 2);
}
Eigen::Vector3d Vector3(const YAML::Node& node, const std::string& key) {
  return Numbers(node, key, 3);
}

Eigen::Matrix3d Rotation(const YAML::Node& node, const std::string& key) {
  const std::string expected = "expected a 3x3 rotation [[r11, r12, r13], [r21, ...], [r31, ...]]";
  if (!node.IsSequence()) Fail(key, expected + ", got " + Describe(node));
  if (node.size() != 3) Fail(key, expected + ", got " + Plural(node.size(), "row"));
  Eigen::Matrix3d r;
  for (size_t i = 0; i < 3; ++i) r.row(static_cast<Eigen::Index>(i)) = Vector3(node[i], Index(key, i));
  const double error = OrthonormalityError(r);
  if (!(error <= kRotationTolerance)) {
    Fail(key, "rotation not orthonormal to 1e-6 (largest |R^T R - I| or |det R - 1| is " +
                  ShortNumber(error) + ")");
  }
  return r;
}

Rigid3d Pose(const YAML::Node& node, const std::string& key) {
  RequireMap(node, key);
  const Eigen::Matrix3d r = Rotation(Required(node, key, "rotation"), Join(key, "rotation"));
  const Eigen::Vector3d t = Vector3(Required(node, key, "translation"), Join(key, "translation"));
  return Rigid3d(r, t);
}

Pose2d PlanarPose(const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence()) Fail(key, "expected [x, y, theta], got " + Describe(node));
  const Eigen::VectorXd v = Numbers(node, key, 3, "x, y, theta");
  return Pose2d{v[0], v[1], v[2]};
}

// Distortion: 2 numbers (the paper's k1, k2) or 5 (OpenCV's k1, k2, p1, p2, k3).
int Distortion(const YAML::Node& node, const std::string& key, std::array<double, 5>* out) {
  if (!node.IsSequence() || (node.size() != 2 && node.size() != 5)) {
    Fail(key, "expected 2 numbers (k1, k2) or 5 (k1, k2, p1, p2, k3), got " +
                  (node.IsSequence() ? std::to_string(node.size()) : Describe(node)));
  }
  out->fill(0.0);
  for (size_t i = 0; i < node.size(); ++i) (*out)[i] = Number(node[i], Index(key, i));
  return static_cast<int>(node.size());
}

// An id that must index a table of `count` entries called `what`.
int Id(const YAML::Node& node, const std::string& key, size_t count, const char* what,
       const char* owner) {
  const int id = Integer(node, key);
  if (id < 0 || static_cast<size_t>(id) >= count) {
    Fail(key, "unknown " + std::string(what) + " id " + std::to_string(id) + " (" + owner +
                  " has " + Plural(count, what) + ")");
  }
  return id;
}

// For loops over optional lists: an absent key is an empty list.
YAML::Node OptionalList(const YAML::Node& parent, const std::string& key, const char* name) {
  const YAML::Node node = Optional(parent, name);
  if (node && !node.IsNull()) RequireSequence(node, Join(key, name));
  return node;
}
size_t ListSize(const YAML::Node& node) { return (node && node.IsSequence()) ? node.size() : 0; }

CameraSection ParseCamera(const YAML::Node& node, const std::string& key) {
  RequireMap(node, key);
  CameraSection section;
  Camera& c = section.camera;
  {
    const std::string k = Join(key, "image_size");
    const YAML::Node size = Required(node, key, "image_size");
    if (!size.IsSequence() || size.size() != 2) {
      Fail(k, "expected 2 integers (width, height), got " +
                  (size.IsSequence() ? std::to_string(size.size()) : Describe(size)));
    }
    section.width = Integer(size[0], Index(k, 0));
    section.height = Integer(size[1], Index(k, 1));
    if (section.width <= 0) Fail(Index(k, 0), "width must be positive, got " + std::to_string(section.width));
    if (section.height <= 0) Fail(Index(k, 1), "height must be positive, got " + std::to_string(section.height));
    c.width = section.width;
    c.height = section.height;
  }
  if (const YAML::Node pitch = Optional(node, "pixel_pitch")) {
    const std::string k = Join(key, "pixel_pitch");
    const Eigen::VectorXd p = Numbers(pitch, k, 2, "dx, dy in m/px");
    if (!(p[0] > 0.0)) Fail(Index(k, 0), "must be positive, got " + ShortNumber(p[0]));
    if (!(p[1] > 0.0)) Fail(Index(k, 1), "must be positive, got " + ShortNumber(p[1]));
    section.has_pixel_pitch = true;
    c.pixel_pitch_x = p[0];
    c.pixel_pitch_y = p[1];
  } else {
    section.has_pixel_pitch = false;
    c.pixel_pitch_x = c.pixel_pitch_y = 1.0;
  }
  c.focal_length = PositiveNumber(Required(node, key, "focal_length"), Join(key, "focal_length"));
  c.scale_x = PositiveNumber(Required(node, key, "scale_x"), Join(key, "scale_x"));
  const Eigen::Vector2d pp =
      Numbers(Required(node, key, "principal_point"), Join(key, "principal_point"), 2, "cx, cy");
  c.cx = pp.x();
  c.cy = pp.y();
  section.num_distortion =
      Distortion(Required(node, key, "distortion"), Join(key, "distortion"), &c.distortion);
  return section;
}

LandmarkSection ParseLandmark(const YAML::Node& node, const std::string& key, bool with_target = true);

// `landmark.target` (a FORMAT.md extension): the target expands to points,
// segments and circles. Lists given beside it (our writer emits them, for
// readers that do not know targets) must be the expansion exactly.
LandmarkSection ParseLandmarkTarget(const YAML::Node& node, const std::string& key,
                                    const Rigid3d& world_from_landmark) {
  const std::string target_key = Join(key, "target");
  const auto target = ParseTarget(node["target"], target_key);
  if (!target.ok()) {
    // ParseTarget's messages are "KEY: reason".
    const std::string& m = target.message();
    const size_t colon = m.find(": ");
    if (colon == std::string::npos) Fail(target_key, m);
    Fail(m.substr(0, colon), m.substr(colon + 2));
  }
  LandmarkSection expanded = TargetLandmark(*target);
  expanded.world_from_landmark = world_from_landmark;
  expanded.target = *target;
  if (node["spheres"] && ListSize(OptionalList(node, key, "spheres")) > 0) {
    Fail(Join(key, "spheres"), "not allowed beside landmark.target (a target has no spheres)");
  }
  // Segments listed without points refer to the target's points.
  YAML::Node copy = YAML::Clone(node);
  if (!copy["points"] || ListSize(OptionalList(node, key, "points")) == 0) {
    YAML::Node points(YAML::NodeType::Sequence);
    for (const Eigen::Vector3d& p : expanded.points) {
      YAML::Node xyz(YAML::NodeType::Sequence);
      for (int k = 0; k < 3; ++k) xyz.push_back(p[k]);
      points.push_back(xyz);
    }
    copy["points"] = points;
  }
  LandmarkSection listed = ParseLandmark(copy, key, /*with_target=*/false);
  const auto mismatch = [&](const char* what) {
    Fail(Join(key, what), std::string("differs from the expansion of landmark.target (") +
                              TargetTypeName(target->type) + "); give the target alone or its exact " + what);
  };
  constexpr double kTolerance = 1e-9;  // metres: the writer's numbers round-trip exactly
  if (!listed.points.empty()) {
    if (listed.points.size() != expanded.points.size()) mismatch("points");
    for (size_t i = 0; i < listed.points.size(); ++i)
      if ((listed.points[i] - expanded.points[i]).norm() > kTolerance) mismatch("points");
  }
  if (!listed.segments.empty() && listed.segments != expanded.segments) mismatch("segments");
  if (!listed.circles.empty()) {
    if (listed.circles.size() != expanded.circles.size()) mismatch("circles");
    for (size_t i = 0; i < listed.circles.size(); ++i) {
      const Circle3d &a = listed.circles[i], &b = expanded.circles[i];
      if ((a.center - b.center).norm() > kTolerance || (a.normal.normalized() - b.normal).norm() > kTolerance ||
          std::abs(a.radius - b.radius) > kTolerance)
        mismatch("circles");
    }
  }
  return expanded;
}

LandmarkSection ParseLandmark(const YAML::Node& node, const std::string& key, bool with_target) {
  RequireMap(node, key);
  LandmarkSection landmark;
  landmark.world_from_landmark =
      Pose(Required(node, key, "world_from_landmark"), Join(key, "world_from_landmark"));
  if (with_target && node["target"]) return ParseLandmarkTarget(node, key, landmark.world_from_landmark);

  const YAML::Node points = OptionalList(node, key, "points");
  for (size_t i = 0; i < ListSize(points); ++i) {
    landmark.points.push_back(Vector3(points[i], Index(Join(key, "points"), i)));
  }
  const YAML::Node segments = OptionalList(node, key, "segments");
  for (size_t i = 0; i < ListSize(segments); ++i) {
    const std::string k = Index(Join(key, "segments"), i);
    const YAML::Node s = segments[i];
    if (!s.IsSequence() || s.size() != 2) {
      Fail(k, "expected 2 point ids [i, j], got " +
                  (s.IsSequence() ? std::to_string(s.size()) : Describe(s)));
    }
    const int a = Id(s[0], Index(k, 0), landmark.points.size(), "point", "landmark.points");
    const int b = Id(s[1], Index(k, 1), landmark.points.size(), "point", "landmark.points");
    if (a == b) Fail(k, "a segment needs two different point ids, got " + std::to_string(a) + " twice");
    landmark.segments.emplace_back(a, b);
  }
  const YAML::Node circles = OptionalList(node, key, "circles");
  for (size_t i = 0; i < ListSize(circles); ++i) {
    const std::string k = Index(Join(key, "circles"), i);
    const YAML::Node c = circles[i];
    RequireMap(c, k);
    Circle3d circle;
    circle.center = Vector3(Required(c, k, "center"), Join(k, "center"));
    circle.normal = Vector3(Required(c, k, "normal"), Join(k, "normal"));
    if (!(circle.normal.norm() > 0.0)) Fail(Join(k, "normal"), "must not be the zero vector");
    circle.radius = PositiveNumber(Required(c, k, "radius"), Join(k, "radius"));
    landmark.circles.push_back(circle);
  }
  const YAML::Node spheres = OptionalList(node, key, "spheres");
  for (size_t i = 0; i < ListSize(spheres); ++i) {
    const std::string k = Index(Join(key, "spheres"), i);
    const YAML::Node s = spheres[i];
    RequireMap(s, k);
    Sphere3d sphere;
    sphere.center = Vector3(Required(s, k, "center"), Join(k, "center"));
    sphere.radius = PositiveNumber(Required(s, k, "radius"), Join(k, "radius"));
    landmark.spheres.push_back(sphere);
  }
  return landmark;
}

BaseType ParseBaseType(const YAML::Node& node, const std::string& key) {
  const std::string base = String(node, key);
  if (base == "planar") return BaseType::kPlanar;
  if (base == "spatial") return BaseType::kSpatial;
  Fail(key, "expected 'planar' or 'spatial', got '" + Printable(base) + "'");
}

RobotSection ParseRobot(const YAML::Node& node, const std::string& key) {
  RequireMap(node, key);
  RobotSection robot;
  RobotModel& m = robot.model;
  m.base = ParseBaseType(Required(node, key, "base"), Join(key, "base"));
  m.base_from_arm = Pose(Required(node, key, "base_from_arm"), Join(key, "base_from_arm"));
  const std::string dh_key = Join(key, "arm_dh");
  const YAML::Node dh = Required(node, key, "arm_dh");
  std::vector<DhJoint> joints;
  if (!dh.IsNull()) {
    RequireSequence(dh, dh_key);
    for (size_t i = 0; i < dh.size(); ++i) {
      const std::string k = Index(dh_key, i);
      const YAML::Node j = dh[i];
      RequireMap(j, k);
      DhJoint joint;
      joint.a = Number(Required(j, k, "a"), Join(k, "a"));
      joint.alpha = Number(Required(j, k, "alpha"), Join(k, "alpha"));
      joint.d = Number(Required(j, k, "d"), Join(k, "d"));
      joint.theta_offset = Number(Required(j, k, "theta_offset"), Join(k, "theta_offset"));
      if (const YAML::Node limits = Optional(j, "limits")) {
        const std::string lk = Join(k, "limits");
        const Eigen::VectorXd l = Numbers(limits, lk, 2, "min, max in rad");
        if (!(l[0] <= l[1])) {
          Fail(lk, "min " + ShortNumber(l[0]) + " is greater than max " + ShortNumber(l[1]));
        }
        joint.min_angle = l[0];
        joint.max_angle = l[1];
      }
      joints.push_back(joint);
    }
  }
  m.arm = DhArm(std::move(joints));
  m.hand_from_camera = Pose(Required(node, key, "hand_from_camera"), Join(key, "hand_from_camera"));
  return robot;
}

std::vector<Station> ParseStations(const YAML::Node& node, const std::string& key, BaseType base) {
  RequireSequence(node, key);
  std::vector<Station> stations;
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string k = Index(key, i);
    const YAML::Node s = node[i];
    Station station;
    if (!s.IsNull()) {  // `- {}` and a bare `-` are both a station without guesses
      RequireMap(s, k);
      if (const YAML::Node odometry = Optional(s, "odometry")) {
        if (base != BaseType::kPlanar) {
          Fail(Join(k, "odometry"),
               "odometry is for base: planar; give world_from_base for base: spatial");
        }
        station.odometry = PlanarPose(odometry, Join(k, "odometry"));
      }
      if (const YAML::Node wfb = Optional(s, "world_from_base")) {
        if (base != BaseType::kSpatial) {
          Fail(Join(k, "world_from_base"),
               "world_from_base is for base: spatial; give odometry for base: planar");
        }
        station.world_from_base = Pose(wfb, Join(k, "world_from_base"));
      }
    }
    stations.push_back(station);
  }
  return stations;
}

Observation ParseObservation(const YAML::Node& node, const std::string& key, const Dataset& d,
                             const std::string& dir, const DatasetReadOptions& options) {
  RequireMap(node, key);
  Observation obs;
  {
    const std::string k = Join(key, "station");
    obs.station = Integer(Required(node, key, "station"), k);
    if (obs.station < 0 || static_cast<size_t>(obs.station) >= d.stations.size()) {
      Fail(k, "station index " + std::to_string(obs.station) + " out of range (the dataset has " +
                  Plural(d.stations.size(), "station") + ")");
    }
  }
  const YAML::Node joints = Optional(node, "joints");
  const YAML::Node bfh = Optional(node, "base_from_hand");
  if (joints && bfh) Fail(key, "give exactly one of joints and base_from_hand, got both");
  if (!joints && !bfh) Fail(key, "give exactly one of joints and base_from_hand, got neither");
  if (joints) {
    const int n = d.robot.model.arm.num_joints();
    if (n == 0) Fail(Join(key, "joints"), "joints given but robot.arm_dh is empty");
    obs.joints = Numbers(joints, Join(key, "joints"), static_cast<size_t>(n),
                         "the DH table has " + Plural(static_cast<size_t>(n), "joint"));
  } else {
    obs.base_from_hand = Pose(bfh, Join(key, "base_from_hand"));
  }
  if (const YAML::Node image = Optional(node, "image")) {
    const std::string k = Join(key, "image");
    obs.image = String(image, k);
    if (obs.image.empty()) Fail(k, "empty image path");
    if (options.check_images) {
      const fs::path path = fs::path(obs.image).is_absolute() ? fs::path(obs.image)
                                                               : fs::path(dir) / obs.image;
      std::error_code ec;
      if (!fs::is_regular_file(path, ec)) Fail(k, "image file not found: " + path.string());
    }
  }
  const LandmarkSection& lm = d.landmark;
  // One image sees each landmark feature once; a repeated id is ambiguous.
  std::set<int> seen_points, seen_segments, seen_circles, seen_spheres;
  auto once = [](std::set<int>* seen, int id, const std::string& k, const char* what) {
    if (!seen->insert(id).second) {
      Fail(k, std::string(what) + " id " + std::to_string(id) +
                  " appears more than once in this observation");
    }
  };
  const YAML::Node points = OptionalList(node, key, "points");
  for (size_t i = 0; i < ListSize(points); ++i) {
    const std::string k = Index(Join(key, "points"), i);
    RequireMap(points[i], k);
    PointObservation p;
    p.id = Id(Required(points[i], k, "id"), Join(k, "id"), lm.points.size(), "point",
              "landmark.points");
    once(&seen_points, p.id, Join(k, "id"), "point");
    p.uv = Vector2(Required(points[i], k, "uv"), Join(k, "uv"));
    obs.points.push_back(p);
  }
  const YAML::Node segments = OptionalList(node, key, "segments");
  for (size_t i = 0; i < ListSize(segments); ++i) {
    const std::string k = Index(Join(key, "segments"), i);
    RequireMap(segments[i], k);
    SegmentObservation s;
    s.id = Id(Required(segments[i], k, "id"), Join(k, "id"), lm.segments.size(), "segment",
              "landmark.segments");
    once(&seen_segments, s.id, Join(k, "id"), "segment");
    const std::string uk = Join(k, "uv");
    const YAML::Node uv = Required(segments[i], k, "uv");
    if (!uv.IsSequence() || uv.size() != 2) {
      Fail(uk, "expected 2 image points [[u1, v1], [u2, v2]], got " +
                   (uv.IsSequence() ? std::to_string(uv.size()) : Describe(uv)));
    }
    s.uv1 = Vector2(uv[0], Index(uk, 0));
    s.uv2 = Vector2(uv[1], Index(uk, 1));
    if (s.uv1 == s.uv2) Fail(uk, "the two image points are the same, so they define no line");
    obs.segments.push_back(s);
  }
  const YAML::Node conics = OptionalList(node, key, "conics");
  for (size_t i = 0; i < ListSize(conics); ++i) {
    const std::string k = Index(Join(key, "conics"), i);
    const YAML::Node c = conics[i];
    RequireMap(c, k);
    ConicObservation conic;
    const YAML::Node circle = Optional(c, "circle");
    const YAML::Node sphere = Optional(c, "sphere");
    if (circle && sphere) Fail(k, "give exactly one of circle and sphere, got both");
    if (!circle && !sphere) Fail(k, "give exactly one of circle and sphere, got neither");
    if (circle) {
      conic.kind = ConicObservation::Kind::kCircle;
      conic.id = Id(circle, Join(k, "circle"), lm.circles.size(), "circle", "landmark.circles");
      once(&seen_circles, conic.id, Join(k, "circle"), "circle");
    } else {
      conic.kind = ConicObservation::Kind::kSphere;
      conic.id = Id(sphere, Join(k, "sphere"), lm.spheres.size(), "sphere", "landmark.spheres");
      once(&seen_spheres, conic.id, Join(k, "sphere"), "sphere");
    }
    const std::string ek = Join(k, "edge");
    const YAML::Node edge = Required(c, k, "edge");
    RequireSequence(edge, ek);
    if (edge.size() < static_cast<size_t>(kMinConicEdgePoints)) {
      Fail(ek, "expected at least " + std::to_string(kMinConicEdgePoints) +
                   " edge points (a conic has 5 degrees of freedom), got " +
                   std::to_string(edge.size()));
    }
    for (size_t j = 0; j < edge.size(); ++j) conic.edge.push_back(Vector2(edge[j], Index(ek, j)));
    obs.conics.push_back(std::move(conic));
  }
  return obs;
}

void CheckFormat(const YAML::Node& root, const char* expected) {
  const std::string format = String(Required(root, "", "format"), "format");
  if (format != expected) {
    Fail("format", "expected '" + std::string(expected) + "', got '" + Printable(format) + "'");
  }
}

Dataset ParseDatasetRoot(const YAML::Node& root, const std::string& dir,
                         const DatasetReadOptions& options) {
  if (!root.IsMap()) Fail("", "expected a mapping at the top level, got " + Describe(root));
  CheckFormat(root, kDatasetFormat);
  Dataset d;
  d.name = String(Required(root, "", "name"), "name");
  d.camera = ParseCamera(Required(root, "", "camera"), "camera");
  d.landmark = ParseLandmark(Required(root, "", "landmark"), "landmark");
  d.robot = ParseRobot(Required(root, "", "robot"), "robot");
  d.stations = ParseStations(Required(root, "", "stations"), "stations", d.robot.model.base);
  const YAML::Node observations = Required(root, "", "observations");
  RequireSequence(observations, "observations");
  d.observations.reserve(observations.size());
  for (size_t i = 0; i < observations.size(); ++i) {
    d.observations.push_back(
        ParseObservation(observations[i], Index("observations", i), d, dir, options));
  }
  return d;
}

GroundTruth ParseGroundTruthRoot(const YAML::Node& root, const Dataset& dataset) {
  if (!root.IsMap()) Fail("", "expected a mapping at the top level, got " + Describe(root));
  CheckFormat(root, kGroundTruthFormat);
  GroundTruth truth;
  truth.base = dataset.robot.model.base;
  const YAML::Node cam = Required(root, "", "camera");
  RequireMap(cam, "camera");
  // Sensor pitch and size are specifications, shared with the dataset.
  truth.camera = dataset.camera.camera;
  truth.camera.focal_length =
      PositiveNumber(Required(cam, "camera", "focal_length"), "camera.focal_length");
  truth.camera.scale_x = PositiveNumber(Required(cam, "camera", "scale_x"), "camera.scale_x");
  const Eigen::Vector2d pp = Numbers(Required(cam, "camera", "principal_point"),
                                     "camera.principal_point", 2, "cx, cy");
  truth.camera.cx = pp.x();
  truth.camera.cy = pp.y();
  truth.num_distortion = Distortion(Required(cam, "camera", "distortion"), "camera.distortion",
                                    &truth.camera.distortion);
  truth.hand_from_camera = Pose(Required(root, "", "hand_from_camera"), "hand_from_camera");
  const YAML::Node stations = Required(root, "", "stations");
  RequireSequence(stations, "stations");
  if (stations.size() != dataset.stations.size()) {
    Fail("stations", "expected " + Plural(dataset.stations.size(), "station") +
                         " (as in the dataset), got " + std::to_string(stations.size()));
  }
  for (size_t i = 0; i < stations.size(); ++i) {
    const std::string k = Index("stations", i);
    if (truth.base == BaseType::kPlanar) {
      if (!stations[i].IsSequence()) {
        Fail(k, "expected [x, y, theta] (the dataset's base is planar), got " +
                    Describe(stations[i]));
      }
      truth.planar_stations.push_back(PlanarPose(stations[i], k));
    } else {
      if (!stations[i].IsMap()) {
        Fail(k, "expected {rotation, translation} as world_from_base (the dataset's base is "
                "spatial), got " + Describe(stations[i]));
      }
      truth.spatial_stations.push_back(Pose(stations[i], k));
    }
  }
  return truth;
}

// Reads a whole file; a missing or empty file is a ParseError on the file.
std::string ReadText(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) Fail("", "file not found");
  if (fs::is_directory(path, ec)) Fail("", "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail("", std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) Fail("", "read error");
  const std::string s = text.str();
  if (s.find_first_not_of(" \t\r\n") == std::string::npos) Fail("", "file is empty");
  return s;
}

YAML::Node ParseText(const std::string& text, const std::string& path) {
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  try {
    return YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    Fail("", std::string("malformed ") + (json ? "JSON" : "YAML") + " at line " +
                 std::to_string(e.mark.line + 1) + ": nested too deeply");
  } catch (const YAML::Exception& e) {
    std::string where;
    if (!e.mark.is_null()) {
      where = " at line " + std::to_string(e.mark.line + 1) + ", column " +
              std::to_string(e.mark.column + 1);
    }
    Fail("", std::string("malformed ") + (json ? "JSON" : "YAML") + where + ": " + e.msg);
  }
}

// Runs `body`, turning every failure into "FILE: KEY: reason".
template <typename T, typename Body>
StatusOr<T> Guarded(const std::string& file, Body body) {
  auto message = [&file](const std::string& key, const std::string& reason) {
    return Status::Error(file + ": " + (key.empty() ? "" : key + ": ") + reason);
  };
  try {
    return body();
  } catch (const ParseError& e) {
    return message(e.key, e.reason);
  } catch (const YAML::Exception& e) {
    return message("", "YAML error: " + e.msg);
  } catch (const std::exception& e) {
    return message("", std::string("error: ") + e.what());
  } catch (...) {
    return message("", "unexpected error");
  }
}

std::optional<std::string> FindFile(const std::string& dir, const char* stem) {
  for (const char* ext : {".yaml", ".json"}) {
    const fs::path path = fs::path(dir) / (std::string(stem) + ext);
    std::error_code ec;
    if (fs::exists(path, ec)) return path.string();
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------
// Keys outside the contract: ignored by the reader (the contract may be
// extended), reported by the checker, since a misspelt optional key (say
// `pixel_pich`) would otherwise change a dataset's meaning silently.

void CollectUnknown(const YAML::Node& node, const std::string& key,
                    std::initializer_list<const char*> known, std::vector<std::string>* out) {
  if (!node.IsMap()) return;
  for (const auto& kv : node) {
    const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : "(not a name)";
    bool found = false;
    for (const char* k : known) found = found || name == k;
    if (!found) out->push_back(Join(key, name));
  }
}

template <typename F>
void ForEachItem(const YAML::Node& parent, const std::string& parent_key, const char* name, F f) {
  if (!parent.IsMap()) return;
  const YAML::Node list = parent[name];
  if (!list || !list.IsSequence()) return;
  for (size_t i = 0; i < list.size(); ++i) f(list[i], Index(Join(parent_key, name), i));
}

void CollectUnknownPose(const YAML::Node& parent, const std::string& parent_key, const char* name,
                        std::vector<std::string>* out) {
  if (!parent.IsMap() || !parent[name]) return;
  CollectUnknown(parent[name], Join(parent_key, name), {"rotation", "translation"}, out);
}

std::vector<std::string> UnknownKeysOf(const YAML::Node& root) {
  std::vector<std::string> out;
  CollectUnknown(root, "", {"format", "name", "camera", "landmark", "robot", "stations", "observations"},
                 &out);
  if (!root.IsMap()) return out;
  CollectUnknown(root["camera"], "camera",
                 {"image_size", "pixel_pitch", "focal_length", "scale_x", "principal_point", "distortion"},
                 &out);
  const YAML::Node landmark = root["landmark"];
  CollectUnknown(landmark, "landmark",
                 {"world_from_landmark", "target", "points", "segments", "circles", "spheres"}, &out);
  CollectUnknownPose(landmark, "landmark", "world_from_landmark", &out);
  if (landmark.IsMap() && landmark["target"]) {
    CollectUnknown(landmark["target"], "landmark.target",
                   {"type", "rows", "cols", "square", "marker", "radius", "dictionary", "first_id"}, &out);
  }
  ForEachItem(landmark, "landmark", "circles", [&](const YAML::Node& n, const std::string& k) {
    CollectUnknown(n, k, {"center", "normal", "radius"}, &out);
  });
  ForEachItem(landmark, "landmark", "spheres", [&](const YAML::Node& n, const std::string& k) {
    CollectUnknown(n, k, {"center", "radius"}, &out);
  });
  const YAML::Node robot = root["robot"];
  CollectUnknown(robot, "robot", {"base", "base_from_arm", "arm_dh", "hand_from_camera"}, &out);
  CollectUnknownPose(robot, "robot", "base_from_arm", &out);
  CollectUnknownPose(robot, "robot", "hand_from_camera", &out);
  ForEachItem(robot, "robot", "arm_dh", [&](const YAML::Node& n, const std::string& k) {
    CollectUnknown(n, k, {"a", "alpha", "d", "theta_offset", "limits"}, &out);
  });
  ForEachItem(root, "", "stations", [&](const YAML::Node& n, const std::string& k) {
    CollectUnknown(n, k, {"odometry", "world_from_base"}, &out);
    CollectUnknownPose(n, k, "world_from_base", &out);
  });
  ForEachItem(root, "", "observations", [&](const YAML::Node& n, const std::string& k) {
    CollectUnknown(n, k,
                   {"station", "joints", "base_from_hand", "image", "points", "segments", "conics"},
                   &out);
    CollectUnknownPose(n, k, "base_from_hand", &out);
    ForEachItem(n, k, "points", [&](const YAML::Node& p, const std::string& pk) {
      CollectUnknown(p, pk, {"id", "uv"}, &out);
    });
    ForEachItem(n, k, "segments", [&](const YAML::Node& p, const std::string& pk) {
      CollectUnknown(p, pk, {"id", "uv"}, &out);
    });
    ForEachItem(n, k, "conics", [&](const YAML::Node& p, const std::string& pk) {
      CollectUnknown(p, pk, {"circle", "sphere", "edge"}, &out);
    });
  });
  return out;
}

// ---------------------------------------------------------------------------
// Writing.

// Shortest decimal that reads back to exactly v (std::to_chars round trip).
// Non-finite values get YAML's spelling, so that the writer's own check
// (the reader) names them; they are never written to a file.
std::string FormatNumber(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, result.ptr);
}

void EmitNumber(YAML::Emitter& out, double v) { out << FormatNumber(v); }

template <typename Vector>
void EmitVector(YAML::Emitter& out, const Vector& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index i = 0; i < v.size(); ++i) EmitNumber(out, v[i]);
  out << YAML::EndSeq;
}

void EmitNumbers(YAML::Emitter& out, std::initializer_list<double> values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double v : values) EmitNumber(out, v);
  out << YAML::EndSeq;
}

void EmitPose(YAML::Emitter& out, const Rigid3d& pose) {
  const Eigen::Matrix3d r = pose.RotationMatrix();
  out << YAML::BeginMap;
  out << YAML::Key << "rotation" << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) EmitVector(out, Eigen::Vector3d(r.row(i).transpose()));
  out << YAML::EndSeq;
  out << YAML::Key << "translation" << YAML::Value;
  EmitVector(out, pose.translation);
  out << YAML::EndMap;
}

// landmark.target, with only the keys its type uses.
void EmitTarget(YAML::Emitter& out, const TargetDescription& t) {
  out << YAML::Key << "target" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "type" << YAML::Value << TargetTypeName(t.type);
  if (t.type != TargetType::kIrl2001) {
    out << YAML::Key << "rows" << YAML::Value << t.rows << YAML::Key << "cols" << YAML::Value << t.cols;
    out << YAML::Key << "square" << YAML::Value;
    EmitNumber(out, t.square);
  }
  if (t.type == TargetType::kCharuco || t.type == TargetType::kAprilTag) {
    out << YAML::Key << "marker" << YAML::Value;
    EmitNumber(out, t.marker);
  }
  if (t.type == TargetType::kCircleGrid) {
    out << YAML::Key << "radius" << YAML::Value;
    EmitNumber(out, t.radius);
  }
  if (t.type == TargetType::kCharuco) out << YAML::Key << "dictionary" << YAML::Value << t.dictionary;
  if (t.type == TargetType::kAprilTag) out << YAML::Key << "first_id" << YAML::Value << t.first_id;
  out << YAML::EndMap;
}

// The distortion as written: 2 numbers when asked for and nothing is lost.
void EmitDistortion(YAML::Emitter& out, const Camera& c, int num_distortion) {
  const bool radial_only = c.distortion[2] == 0.0 && c.distortion[3] == 0.0 && c.distortion[4] == 0.0;
  const int n = (num_distortion == 2 && radial_only) ? 2 : 5;
  out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < n; ++i) EmitNumber(out, c.distortion[i]);
  out << YAML::EndSeq;
}

// Begins a list: block style, or flow `[]` when empty (YAML's block style has
// no spelling for an empty list).
void BeginList(YAML::Emitter& out, bool empty) {
  if (empty) out << YAML::Flow;
  out << YAML::BeginSeq;
}

const char* BaseName(BaseType base) { return base == BaseType::kPlanar ? "planar" : "spatial"; }

std::string EmitDataset(const Dataset& d) {
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kDatasetFormat;
  out << YAML::Key << "name" << YAML::Value << YAML::DoubleQuoted << d.name;

  const Camera& c = d.camera.camera;
  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "image_size" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << (d.camera.width > 0 ? d.camera.width : c.width)
      << (d.camera.height > 0 ? d.camera.height : c.height) << YAML::EndSeq;
  if (d.camera.has_pixel_pitch) {
    out << YAML::Key << "pixel_pitch" << YAML::Value;
    EmitNumbers(out, {c.pixel_pitch_x, c.pixel_pitch_y});
  }
  out << YAML::Key << "focal_length" << YAML::Value;
  EmitNumber(out, c.focal_length);
  out << YAML::Key << "scale_x" << YAML::Value;
  EmitNumber(out, c.scale_x);
  out << YAML::Key << "principal_point" << YAML::Value;
  EmitNumbers(out, {c.cx, c.cy});
  out << YAML::Key << "distortion" << YAML::Value;
  EmitDistortion(out, c, d.camera.num_distortion);
  out << YAML::EndMap;

  const LandmarkSection& lm = d.landmark;
  out << YAML::Key << "landmark" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "world_from_landmark" << YAML::Value;
  EmitPose(out, lm.world_from_landmark);
  if (lm.target) EmitTarget(out, *lm.target);
  out << YAML::Key << "points" << YAML::Value;
  BeginList(out, lm.points.empty());
  for (const Eigen::Vector3d& p : lm.points) EmitVector(out, p);
  out << YAML::EndSeq;
  out << YAML::Key << "segments" << YAML::Value;
  BeginList(out, lm.segments.empty());
  for (const auto& s : lm.segments) {
    out << YAML::Flow << YAML::BeginSeq << s.first << s.second << YAML::EndSeq;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "circles" << YAML::Value;
  BeginList(out, lm.circles.empty());
  for (const Circle3d& circle : lm.circles) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "center" << YAML::Value;
    EmitVector(out, circle.center);
    out << YAML::Key << "normal" << YAML::Value;
    EmitVector(out, circle.normal);
    out << YAML::Key << "radius" << YAML::Value;
    EmitNumber(out, circle.radius);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "spheres" << YAML::Value;
  BeginList(out, lm.spheres.empty());
  for (const Sphere3d& sphere : lm.spheres) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "center" << YAML::Value;
    EmitVector(out, sphere.center);
    out << YAML::Key << "radius" << YAML::Value;
    EmitNumber(out, sphere.radius);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;

  const RobotModel& robot = d.robot.model;
  out << YAML::Key << "robot" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "base" << YAML::Value << BaseName(robot.base);
  out << YAML::Key << "base_from_arm" << YAML::Value;
  EmitPose(out, robot.base_from_arm);
  out << YAML::Key << "arm_dh" << YAML::Value;
  BeginList(out, robot.arm.joints().empty());
  for (const DhJoint& j : robot.arm.joints()) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "a" << YAML::Value;
    EmitNumber(out, j.a);
    out << YAML::Key << "alpha" << YAML::Value;
    EmitNumber(out, j.alpha);
    out << YAML::Key << "d" << YAML::Value;
    EmitNumber(out, j.d);
    out << YAML::Key << "theta_offset" << YAML::Value;
    EmitNumber(out, j.theta_offset);
    if (j.HasLimits()) {
      out << YAML::Key << "limits" << YAML::Value;
      EmitNumbers(out, {j.min_angle, j.max_angle});
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "hand_from_camera" << YAML::Value;
  EmitPose(out, robot.hand_from_camera);
  out << YAML::EndMap;

  out << YAML::Key << "stations" << YAML::Value;
  BeginList(out, d.stations.empty());
  for (const Station& s : d.stations) {
    if (!s.odometry && !s.world_from_base) {
      out << YAML::Flow << YAML::BeginMap << YAML::EndMap;
      continue;
    }
    out << YAML::BeginMap;
    if (s.odometry) {
      out << YAML::Key << "odometry" << YAML::Value;
      EmitNumbers(out, {s.odometry->x, s.odometry->y, s.odometry->theta});
    }
    if (s.world_from_base) {
      out << YAML::Key << "world_from_base" << YAML::Value;
      EmitPose(out, *s.world_from_base);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;

  out << YAML::Key << "observations" << YAML::Value;
  BeginList(out, d.observations.empty());
  for (const Observation& o : d.observations) {
    out << YAML::BeginMap;
    out << YAML::Key << "station" << YAML::Value << o.station;
    if (o.joints) {
      out << YAML::Key << "joints" << YAML::Value;
      EmitVector(out, *o.joints);
    }
    if (o.base_from_hand) {
      out << YAML::Key << "base_from_hand" << YAML::Value;
      EmitPose(out, *o.base_from_hand);
    }
    if (!o.image.empty()) out << YAML::Key << "image" << YAML::Value << YAML::DoubleQuoted << o.image;
    if (!o.points.empty()) {
      out << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
      for (const PointObservation& p : o.points) {
        out << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << p.id
            << YAML::Key << "uv" << YAML::Value;
        EmitVector(out, p.uv);
        out << YAML::EndMap;
      }
      out << YAML::EndSeq;
    }
    if (!o.segments.empty()) {
      out << YAML::Key << "segments" << YAML::Value << YAML::BeginSeq;
      for (const SegmentObservation& s : o.segments) {
        out << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << s.id
            << YAML::Key << "uv" << YAML::Value << YAML::BeginSeq;
        EmitVector(out, s.uv1);
        EmitVector(out, s.uv2);
        out << YAML::EndSeq << YAML::EndMap;
      }
      out << YAML::EndSeq;
    }
    if (!o.conics.empty()) {
      out << YAML::Key << "conics" << YAML::Value << YAML::BeginSeq;
      for (const ConicObservation& c : o.conics) {
        out << YAML::BeginMap;
        out << YAML::Key << (c.kind == ConicObservation::Kind::kCircle ? "circle" : "sphere")
            << YAML::Value << c.id;
        out << YAML::Key << "edge" << YAML::Value << YAML::BeginSeq;
        for (const Eigen::Vector2d& e : c.edge) EmitVector(out, e);
        out << YAML::EndSeq;
        out << YAML::EndMap;
      }
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  if (!out.good()) Fail("", "cannot emit YAML: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

std::string EmitGroundTruth(const GroundTruth& t) {
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kGroundTruthFormat;
  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "focal_length" << YAML::Value;
  EmitNumber(out, t.camera.focal_length);
  out << YAML::Key << "scale_x" << YAML::Value;
  EmitNumber(out, t.camera.scale_x);
  out << YAML::Key << "principal_point" << YAML::Value;
  EmitNumbers(out, {t.camera.cx, t.camera.cy});
  out << YAML::Key << "distortion" << YAML::Value;
  EmitDistortion(out, t.camera, t.num_distortion);
  out << YAML::EndMap;
  out << YAML::Key << "hand_from_camera" << YAML::Value;
  EmitPose(out, t.hand_from_camera);
  out << YAML::Key << "stations" << YAML::Value;
  BeginList(out, t.num_stations() == 0);
  if (t.base == BaseType::kPlanar) {
    for (const Pose2d& p : t.planar_stations) EmitNumbers(out, {p.x, p.y, p.theta});
  } else {
    for (const Rigid3d& p : t.spatial_stations) EmitPose(out, p);
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  if (!out.good()) Fail("", "cannot emit YAML: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

}  // namespace

StatusOr<Dataset> ReadDataset(const std::string& dir, const DatasetReadOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    if (fs::exists(dir, ec)) {
      return Status::Error(dir + ": not a folder (give the folder that holds dataset.yaml)");
    }
    return Status::Error(dir + ": dataset folder not found");
  }
  const std::optional<std::string> path = FindFile(dir, "dataset");
  if (!path) return Status::Error(dir + ": no dataset.yaml or dataset.json in the folder");
  return Guarded<Dataset>(*path, [&]() {
    return ParseDatasetRoot(ParseText(ReadText(*path), *path), dir, options);
  });
}

std::vector<std::string> UnknownDatasetKeys(const std::string& dir) {
  const std::optional<std::string> path = FindFile(dir, "dataset");
  if (!path) return {};
  StatusOr<std::vector<std::string>> keys = Guarded<std::vector<std::string>>(
      *path, [&]() { return UnknownKeysOf(ParseText(ReadText(*path), *path)); });
  return keys.ok() ? *keys : std::vector<std::string>{};
}

std::optional<std::string> FindGroundTruth(const std::string& dir) {
  return FindFile(dir, "ground_truth");
}

StatusOr<GroundTruth> ReadGroundTruth(const std::string& dir, const Dataset& dataset) {
  const std::optional<std::string> path = FindGroundTruth(dir);
  if (!path) return Status::Error(dir + ": no ground_truth.yaml or ground_truth.json in the folder");
  return Guarded<GroundTruth>(*path, [&]() {
    return ParseGroundTruthRoot(ParseText(ReadText(*path), *path), dataset);
  });
}

Status WriteDataset(const Dataset& dataset, const std::string& dir) {
  const std::string path = (fs::path(dir) / "dataset.yaml").string();
  StatusOr<std::string> text = Guarded<std::string>(path, [&]() { return EmitDataset(dataset); });
  if (!text.ok()) return text.status();
  // Never write what the reader would refuse (NaN, bad ids, ...): check the
  // bytes with the reader itself, images aside (they may be written later).
  DatasetReadOptions no_images;
  no_images.check_images = false;
  StatusOr<Dataset> check = Guarded<Dataset>(path, [&]() {
    return ParseDatasetRoot(ParseText(*text, path), dir, no_images);
  });
  if (!check.ok()) return Status::Error("refusing to write an invalid dataset: " + check.message());
  return WriteFileAtomically(path, *text);
}

Status WriteGroundTruth(const GroundTruth& truth, const std::string& dir) {
  const std::string path = (fs::path(dir) / "ground_truth.yaml").string();
  StatusOr<std::string> text = Guarded<std::string>(path, [&]() { return EmitGroundTruth(truth); });
  if (!text.ok()) return text.status();
  // As for datasets: check the bytes with the reader, against a dataset stub
  // with the truth's base type and station count.
  Dataset stub;
  stub.robot.model.base = truth.base;
  stub.stations.resize(truth.num_stations());
  StatusOr<GroundTruth> check = Guarded<GroundTruth>(path, [&]() {
    return ParseGroundTruthRoot(ParseText(*text, path), stub);
  });
  if (!check.ok()) {
    return Status::Error("refusing to write invalid ground truth: " + check.message());
  }
  return WriteFileAtomically(path, *text);
}

Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return Status::Error(folder.string() + ": cannot create folder: " + ec.message());
  std::string tmp = (folder / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) {
    return Status::Error(path + ": cannot write: " + std::strerror(errno));
  }
  auto fail = [&](const std::string& what) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    return Status::Error(path + ": " + what + ": " + reason);
  };
  ::fchmod(fd, 0644);
  const char* p = contents.data();
  size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("cannot write");
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) return fail("cannot flush");
  if (::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(tmp.c_str());
    return Status::Error(path + ": cannot write: " + reason);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(tmp.c_str());
    return Status::Error(path + ": cannot rename into place: " + reason);
  }
  return Status::Ok();
}

std::string HashFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "missing";
  uint64_t h = 1469598103934665603ULL;
  char buf[65536];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ULL;
    }
  }
  char out[17];
  std::snprintf(out, sizeof(out), "%016llx", static_cast<unsigned long long>(h));
  return out;
}

}  // namespace activecal
