// Reading and writing the dataset contract (datasets/FORMAT.md).
//
// The reader walks the YAML tree once, converting and validating as it goes
// with the shared node reader (estimation/io/yaml_reader.h); the first
// problem found ends the walk with one message "FILE: KEY: reason".
//
// The writer emits numbers in their shortest round-trip form
// (estimation/io/yaml_writer.h), which reads back to the identical
// double, so read(write(d)) == d up to the matrix-to-quaternion conversion of
// rotations (a few 1e-17).
#include "estimation/dataset/dataset_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <system_error>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "estimation/io/input_guard.h"
#include "estimation/dataset/section_readers.h"
#include "estimation/dataset/target_layout.h"
#include "estimation/io/yaml_reader.h"
#include "estimation/io/yaml_writer.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

using yaml::BeginList;
using yaml::CheckFormat;
using yaml::Describe;
using yaml::EmitNumber;
using yaml::EmitNumbers;
using yaml::EmitPose;
using yaml::EmitVector;
using yaml::Fail;
using yaml::Guarded;
using yaml::Index;
using yaml::Join;
using yaml::Node;
using yaml::Plural;
using yaml::Printable;
using yaml::ShortNumber;

// A conic has 5 degrees of freedom, so fewer edge points cannot fix one.
constexpr int kMinConicEdgePoints = 5;

// What one read carries along: the folder, the options, the pose reader
// (which counts re-orthonormalised rotations for the warning) and, for the
// writer's check of its own bytes, the URDF text to use instead of reading
// the file (which may not be written yet).
struct ReadContext {
  std::string dir;
  DatasetReadOptions options;
  PoseReader poses;
  const std::string* urdf_text = nullptr;
};

// ---------------------------------------------------------------------------
// Reading.

// focal_length, scale_x, principal_point and distortion: the part of the
// camera that a dataset and its ground truth both hold. Returns the number of
// distortion coefficients given.
int ParseIntrinsics(const Node& node, Camera* c) {
  c->focal_length = node.Required("focal_length").PositiveNumber();
  c->scale_x = node.Required("scale_x").PositiveNumber();
  const Eigen::Vector2d pp = node.Required("principal_point").Numbers(2, "cx, cy");
  c->cx = pp.x();
  c->cy = pp.y();
  return node.Required("distortion").Distortion(&c->distortion);
}

CameraSection ParseCamera(const Node& node) {
  CameraSection section;
  Camera& c = section.camera;
  ParseImageSize(node.Required("image_size"), &section.width, &section.height);
  c.width = section.width;
  c.height = section.height;
  // Without pixel_pitch the focal length is in pixels (datasets/FORMAT.md,
  // "Every key").
  if (const Node pitch = node.Optional("pixel_pitch")) {
    ParsePixelPitch(pitch, &c);
    section.has_pixel_pitch = true;
  } else {
    section.has_pixel_pitch = false;
    c.pixel_pitch_x = c.pixel_pitch_y = 1.0;
  }
  section.num_distortion = ParseIntrinsics(node, &c);
  return section;
}

LandmarkSection ParseLandmark(const Node& node, ReadContext& ctx, bool with_target = true);

// `landmark.target` (a FORMAT.md extension): the target expands to points,
// segments and circles. Lists given beside it (our writer emits them, for
// readers that do not know targets) must be the expansion exactly.
LandmarkSection ParseLandmarkTarget(const Node& node, const Rigid3d& world_from_landmark, ReadContext& ctx) {
  const TargetDescription target = ParseTargetDescription(node.Required("target"));
  LandmarkSection expanded = TargetLandmark(target);
  expanded.world_from_landmark = world_from_landmark;
  expanded.target = target;
  if (node.OptionalList("spheres").ListSize() > 0) {
    Fail(Join(node.path(), "spheres"), "not allowed beside landmark.target (a target has no spheres)");
  }
  // Segments listed without points refer to the target's points (the
  // section read again with them filled in).
  std::optional<Node> filled;
  if (!node.Optional("points") || node.OptionalList("points").ListSize() == 0) {
    YAML::Node copy = YAML::Clone(node.yaml());
    YAML::Node points(YAML::NodeType::Sequence);
    for (const Eigen::Vector3d& p : expanded.points) {
      YAML::Node xyz(YAML::NodeType::Sequence);
      for (int k = 0; k < 3; ++k) xyz.push_back(p[k]);
      points.push_back(xyz);
    }
    copy["points"] = points;
    filled.emplace(copy, node.path());
  }
  LandmarkSection listed = ParseLandmark(filled ? *filled : node, ctx, /*with_target=*/false);
  const auto mismatch = [&](const char* what) {
    Fail(Join(node.path(), what), std::string("differs from the expansion of landmark.target (") +
                                      TargetTypeName(target.type) + "); give the target alone or its exact " +
                                      what);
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

LandmarkSection ParseLandmark(const Node& node, ReadContext& ctx, bool with_target) {
  LandmarkSection landmark;
  landmark.world_from_landmark = ctx.poses.Read(node.Required("world_from_landmark"));
  if (with_target && node.Optional("target")) return ParseLandmarkTarget(node, landmark.world_from_landmark, ctx);
  ParseLandmarkFeatures(node, &landmark);
  return landmark;
}

BaseType ParseBaseType(const Node& node) {
  const std::string base = node.String();
  if (base == "planar") return BaseType::kPlanar;
  if (base == "spatial") return BaseType::kSpatial;
  Fail(node.path(), "expected 'planar' or 'spatial', got '" + Printable(base) + "'");
}

// robot.setup and robot.frames (datasets/FORMAT.md, "Extensions").
void ParseSetupAndFrames(const Node& node, RobotSection* robot) {
  if (const Node setup = node.Optional("setup")) {
    const std::string name = setup.String();
    if (name == "eye_in_hand") {
      robot->setup = HandEyeSetup::kEyeInHand;
    } else if (name == "eye_to_hand") {
      robot->setup = HandEyeSetup::kEyeToHand;
    } else {
      Fail(setup.path(), "expected eye_in_hand or eye_to_hand, got '" + Printable(name) + "'");
    }
  }
  if (const Node frames = node.Optional("frames")) {
    frames.RequireMap();
    robot->has_frames = true;
    const auto name = [&frames](const char* key, std::string* out) {
      if (!frames.Optional(key)) return;
      *out = frames.Required(key).String();
      if (out->empty()) Fail(Join(frames.path(), key), "empty frame name");
      // The names go into exported shell lines and URDF (dataset.h).
      if (!ValidFrameName(*out))
        Fail(Join(frames.path(), key), "'" + Printable(*out) +
                                           "' is not a ROS frame name (a letter, _ or / first, then letters, "
                                           "digits, _ and /, at most 255)");
    };
    name("base", &robot->frames.base);
    name("hand", &robot->frames.hand);
    name("camera", &robot->frames.camera);
    name("landmark", &robot->frames.landmark);
    // One tree in the URDF: four different frames.
    const std::pair<const char*, const std::string*> all[4] = {{"base", &robot->frames.base},
                                                               {"hand", &robot->frames.hand},
                                                               {"camera", &robot->frames.camera},
                                                               {"landmark", &robot->frames.landmark}};
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        if (*all[i].second == *all[j].second)
          Fail(frames.path(), "'" + *all[i].second + "' names two frames (" + all[i].first + " and " + all[j].first +
                                  "): the exports' URDF needs four different frames");
  }
}

// robot.urdf with robot.base_link and robot.tip_link: the arm from a URDF
// file relative to the dataset folder (kinematics/urdf_chain.h).
void ParseUrdfArm(const Node& node, ReadContext& ctx, RobotSection* robot) {
  const Node urdf = node.Required("urdf");
  robot->urdf = urdf.String();
  if (robot->urdf.empty()) Fail(urdf.path(), "empty path");
  robot->base_link = node.Required("base_link").String();
  robot->tip_link = node.Required("tip_link").String();
  if (ctx.urdf_text != nullptr) {
    robot->urdf_xml = *ctx.urdf_text;
  } else {
    const fs::path path = fs::path(robot->urdf).is_absolute() ? fs::path(robot->urdf) : fs::path(ctx.dir) / robot->urdf;
    try {
      robot->urdf_xml = yaml::ReadText(path.string());
    } catch (const yaml::ParseError& e) {
      Fail(urdf.path(), path.string() + ": " + e.reason);
    }
  }
  auto chain = ParseUrdfChain(robot->urdf_xml, robot->base_link, robot->tip_link);
  if (!chain.ok()) Fail(urdf.path(), chain.message());
  robot->model.arm = DhArm(std::make_shared<const UrdfChain>(std::move(chain).value()));
}

RobotSection ParseRobot(const Node& node, ReadContext& ctx) {
  RobotSection robot;
  RobotModel& m = robot.model;
  m.base = ParseBaseType(node.Required("base"));
  m.base_from_arm = ctx.poses.Read(node.Required("base_from_arm"));
  ParseSetupAndFrames(node, &robot);
  if (node.Optional("urdf")) {
    // The arm comes from the URDF: arm_dh, when given, must be empty.
    const Node dh = node.Optional("arm_dh");
    if (dh && !dh.IsNull() && dh.ListSize() > 0) Fail(dh.path(), "give either arm_dh or urdf, not both");
    ParseUrdfArm(node, ctx, &robot);
  } else {
    // A null arm_dh is an arm without joints (observations then give
    // base_from_hand).
    const Node dh = node.Required("arm_dh");
    std::vector<DhJoint> joints;
    if (!dh.IsNull()) {
      dh.RequireSequence();
      for (size_t i = 0; i < dh.size(); ++i) joints.push_back(ParseDhJoint(dh[i]));
    }
    m.arm = DhArm(std::move(joints));
  }
  m.hand_from_camera = ctx.poses.Read(node.Required("hand_from_camera"));
  return robot;
}

std::vector<Station> ParseStations(const Node& node, BaseType base, ReadContext& ctx) {
  node.RequireSequence();
  if (node.size() > limits::kMaxStations) {
    Fail(node.path(), Plural(node.size(), "station") + ", more than the limit of " +
                          std::to_string(limits::kMaxStations) + " (datasets/FORMAT.md, Limits)");
  }
  std::vector<Station> stations;
  for (size_t i = 0; i < node.size(); ++i) {
    const Node s = node[i];
    Station station;
    if (!s.IsNull()) {  // `- {}` and a bare `-` are both a station without guesses
      s.RequireMap();
      if (const Node odometry = s.Optional("odometry")) {
        if (base != BaseType::kPlanar) {
          Fail(odometry.path(), "odometry is for base: planar; give world_from_base for base: spatial");
        }
        station.odometry = odometry.PlanarPose();
      }
      if (const Node wfb = s.Optional("world_from_base")) {
        if (base != BaseType::kSpatial) {
          Fail(wfb.path(), "world_from_base is for base: spatial; give odometry for base: planar");
        }
        station.world_from_base = ctx.poses.Read(wfb);
      }
    }
    stations.push_back(station);
  }
  return stations;
}

// An observed feature's id: it indexes the landmark's `count` features
// called `what` (held in `owner`), and appears once in the observation, since
// one image sees each landmark feature once and a repeated id is ambiguous.
int ParseFeatureId(const Node& node, size_t count, const char* what, const char* owner, std::set<int>* seen) {
  const int id = node.Id(count, what, owner);
  if (!seen->insert(id).second) {
    Fail(node.path(), std::string(what) + " id " + std::to_string(id) + " appears more than once in this observation");
  }
  return id;
}

PointObservation ParseObservedPoint(const Node& node, const LandmarkSection& lm, std::set<int>* seen) {
  PointObservation p;
  p.id = ParseFeatureId(node.Required("id"), lm.points.size(), "point", "landmark.points", seen);
  p.uv = node.Required("uv").Vector2();
  return p;
}

SegmentObservation ParseObservedSegment(const Node& node, const LandmarkSection& lm, std::set<int>* seen) {
  SegmentObservation s;
  s.id = ParseFeatureId(node.Required("id"), lm.segments.size(), "segment", "landmark.segments", seen);
  const Node uv = node.Required("uv");
  uv.RequireLength(2, "expected 2 image points [[u1, v1], [u2, v2]]");
  s.uv1 = uv[0].Vector2();
  s.uv2 = uv[1].Vector2();
  if (s.uv1 == s.uv2) Fail(uv.path(), "the two image points are the same, so they define no line");
  return s;
}

// Circles and spheres have ids of their own, each seen once.
ConicObservation ParseObservedConic(const Node& node, const LandmarkSection& lm, std::set<int>* seen_circles,
                                    std::set<int>* seen_spheres) {
  node.RequireMap();
  ConicObservation conic;
  const Node circle = node.Optional("circle");
  const Node sphere = node.Optional("sphere");
  if (circle && sphere) Fail(node.path(), "give exactly one of circle and sphere, got both");
  if (!circle && !sphere) Fail(node.path(), "give exactly one of circle and sphere, got neither");
  if (circle) {
    conic.kind = ConicObservation::Kind::kCircle;
    conic.id = ParseFeatureId(circle, lm.circles.size(), "circle", "landmark.circles", seen_circles);
  } else {
    conic.kind = ConicObservation::Kind::kSphere;
    conic.id = ParseFeatureId(sphere, lm.spheres.size(), "sphere", "landmark.spheres", seen_spheres);
  }
  const Node edge = node.Required("edge");
  edge.RequireSequence();
  if (edge.size() < static_cast<size_t>(kMinConicEdgePoints)) {
    Fail(edge.path(), "expected at least " + std::to_string(kMinConicEdgePoints) +
                          " edge points (a conic has 5 degrees of freedom), got " + std::to_string(edge.size()));
  }
  for (size_t j = 0; j < edge.size(); ++j) conic.edge.push_back(edge[j].Vector2());
  return conic;
}

// `image`: a path relative to the dataset folder (or absolute), checked to
// exist when the options ask for it.
std::string ParseImage(const Node& node, const std::string& dir, const DatasetReadOptions& options) {
  const std::string image = node.String();
  if (image.empty()) Fail(node.path(), "empty image path");
  if (options.check_images) {
    // A regular file (not a folder, a FIFO or a device; input_guard.h); its
    // size and header are the detector's to check.
    const fs::path path = fs::path(image).is_absolute() ? fs::path(image) : fs::path(dir) / image;
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) Fail(node.path(), "image file not found: " + path.string());
    const StatusOr<uint64_t> file = CheckInputFile(path.string(), InputKind::kImage);
    if (!file.ok() && !S_ISREG(st.st_mode)) Fail(node.path(), "image " + path.string() + ": " + file.message());
  }
  return image;
}

// observations[i].joints, in the arm's order; with joint_names (URDF arms)
// the angles are picked by name, so a controller's full joint state (a
// gripper's joints too) can be given as it is.
Eigen::VectorXd ParseJoints(const Node& joints, const Node& names, const RobotSection& robot) {
  const int n = robot.model.arm.num_joints();
  if (n == 0) Fail(joints.path(), "joints given but robot.arm_dh is empty");
  if (!names) {
    const std::string why = robot.model.arm.is_urdf()
                                ? "the URDF chain from " + robot.base_link + " to " + robot.tip_link + " has " +
                                      Plural(static_cast<size_t>(n), "movable joint") + "; or give joint_names"
                                : "the DH table has " + Plural(static_cast<size_t>(n), "joint");
    return joints.Numbers(static_cast<size_t>(n), why);
  }
  if (!robot.model.arm.is_urdf()) Fail(names.path(), "joint_names need robot.urdf (a DH table's joints have no names)");
  names.RequireSequence();
  const std::vector<double> values = joints.NumberList();
  if (values.size() != names.size()) {
    Fail(joints.path(), "expected " + Plural(names.size(), "number") + " (as joint_names has), got " +
                            std::to_string(values.size()));
  }
  std::vector<std::string> given;
  for (size_t i = 0; i < names.size(); ++i) {
    given.push_back(names[i].String());
    for (size_t j = 0; j < i; ++j) {
      if (given[j] == given[i]) Fail(names[i].path(), "joint '" + Printable(given[i]) + "' is named twice");
    }
  }
  const std::vector<std::string> chain = robot.model.arm.urdf()->JointNames();
  Eigen::VectorXd q(n);
  for (int k = 0; k < n; ++k) {
    const auto it = std::find(given.begin(), given.end(), chain[k]);
    if (it == given.end()) Fail(names.path(), "joint '" + Printable(chain[k]) + "' of the URDF chain is missing");
    q[k] = values[static_cast<size_t>(it - given.begin())];
  }
  return q;
}

Observation ParseObservation(const Node& node, const Dataset& d, ReadContext& ctx) {
  const std::string& dir = ctx.dir;
  const DatasetReadOptions& options = ctx.options;
  Observation obs;
  const Node station = node.Required("station");
  obs.station = station.Integer();
  if (obs.station < 0 || static_cast<size_t>(obs.station) >= d.stations.size()) {
    Fail(station.path(), "station index " + std::to_string(obs.station) + " out of range (the dataset has " +
                             Plural(d.stations.size(), "station") + ")");
  }
  // The arm's posture: joint angles through the DH table, or the
  // controller's pose.
  const Node joints = node.Optional("joints");
  const Node bfh = node.Optional("base_from_hand");
  if (joints && bfh) Fail(node.path(), "give exactly one of joints and base_from_hand, got both");
  if (!joints && !bfh) Fail(node.path(), "give exactly one of joints and base_from_hand, got neither");
  const Node names = node.Optional("joint_names");
  if (joints) {
    obs.joints = ParseJoints(joints, names, d.robot);
  } else {
    if (names) Fail(names.path(), "joint_names given without joints");
    obs.base_from_hand = ctx.poses.Read(bfh);
  }
  if (const Node image = node.Optional("image")) obs.image = ParseImage(image, dir, options);
  std::set<int> seen_points, seen_segments, seen_circles, seen_spheres;
  const Node points = node.OptionalList("points");
  for (size_t i = 0; i < points.ListSize(); ++i) {
    obs.points.push_back(ParseObservedPoint(points[i], d.landmark, &seen_points));
  }
  const Node segments = node.OptionalList("segments");
  for (size_t i = 0; i < segments.ListSize(); ++i) {
    obs.segments.push_back(ParseObservedSegment(segments[i], d.landmark, &seen_segments));
  }
  const Node conics = node.OptionalList("conics");
  for (size_t i = 0; i < conics.ListSize(); ++i) {
    obs.conics.push_back(ParseObservedConic(conics[i], d.landmark, &seen_circles, &seen_spheres));
  }
  return obs;
}

Dataset ParseDatasetRoot(const Node& root, ReadContext& ctx) {
  root.RequireMap();
  CheckFormat(root, kDatasetFormat);
  Dataset d;
  d.name = root.Required("name").String();
  d.camera = ParseCamera(root.Required("camera"));
  d.landmark = ParseLandmark(root.Required("landmark"), ctx);
  d.robot = ParseRobot(root.Required("robot"), ctx);
  d.stations = ParseStations(root.Required("stations"), d.robot.model.base, ctx);
  const Node observations = root.Required("observations");
  observations.RequireSequence();
  if (observations.size() > limits::kMaxObservations) {
    Fail(observations.path(), Plural(observations.size(), "observation") + ", more than the limit of " +
                                  std::to_string(limits::kMaxObservations) + " (datasets/FORMAT.md, Limits)");
  }
  d.observations.reserve(observations.size());
  for (size_t i = 0; i < observations.size(); ++i) {
    d.observations.push_back(ParseObservation(observations[i], d, ctx));
  }
  const Node left_out = root.OptionalList("left_out");
  if (left_out.ListSize() > limits::kMaxObservations) {
    Fail(left_out.path(), Plural(left_out.ListSize(), "image") + ", more than the limit of " +
                              std::to_string(limits::kMaxObservations) + " (datasets/FORMAT.md, Limits)");
  }
  for (size_t i = 0; i < left_out.ListSize(); ++i) {
    const Node item = left_out[i];
    item.RequireMap();
    d.left_out.push_back({item.Required("image").String(), item.Required("reason").String()});
  }
  return d;
}

GroundTruth ParseGroundTruthRoot(const Node& root, const Dataset& dataset, PoseReader& poses) {
  root.RequireMap();
  CheckFormat(root, kGroundTruthFormat);
  GroundTruth truth;
  truth.base = dataset.robot.model.base;
  const Node cam = root.Required("camera");
  cam.RequireMap();
  // Sensor pitch and size are specifications, shared with the dataset.
  truth.camera = dataset.camera.camera;
  truth.num_distortion = ParseIntrinsics(cam, &truth.camera);
  truth.hand_from_camera = poses.Read(root.Required("hand_from_camera"));
  const Node stations = root.Required("stations");
  stations.RequireSequence();
  if (stations.size() != dataset.stations.size()) {
    Fail(stations.path(), "expected " + Plural(dataset.stations.size(), "station") + " (as in the dataset), got " +
                              std::to_string(stations.size()));
  }
  for (size_t i = 0; i < stations.size(); ++i) {
    const Node s = stations[i];
    if (truth.base == BaseType::kPlanar) {
      if (!s.IsSequence()) {
        Fail(s.path(), "expected [x, y, theta] (the dataset's base is planar), got " + Describe(s));
      }
      truth.planar_stations.push_back(s.PlanarPose());
    } else {
      if (!s.IsMap()) {
        Fail(s.path(), "expected {rotation, translation} as world_from_base (the dataset's base is "
                       "spatial), got " + Describe(s));
      }
      truth.spatial_stations.push_back(poses.Read(s));
    }
  }
  return truth;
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
  CollectUnknown(parent[name], Join(parent_key, name),
                 {"rotation", "quaternion_wxyz", "quaternion_xyzw", "translation"}, out);
}

std::vector<std::string> UnknownKeysOf(const YAML::Node& root) {
  std::vector<std::string> out;
  CollectUnknown(root, "",
                 {"format", "name", "camera", "landmark", "robot", "stations", "observations", "left_out"}, &out);
  ForEachItem(root, "", "left_out", [&](const YAML::Node& n, const std::string& k) {
    CollectUnknown(n, k, {"image", "reason"}, &out);
  });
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
  CollectUnknown(robot, "robot",
                 {"base", "base_from_arm", "arm_dh", "hand_from_camera", "setup", "frames", "urdf", "base_link",
                  "tip_link"},
                 &out);
  if (robot.IsMap() && robot["frames"]) {
    CollectUnknown(robot["frames"], "robot.frames", {"base", "hand", "camera", "landmark"}, &out);
  }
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
                   {"station", "joints", "joint_names", "base_from_hand", "image", "points", "segments", "conics"},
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
// Writing, section by section in the order of datasets/FORMAT.md ("How
// activecal writes datasets": same data, same bytes).

// landmark.target, with only the keys its type uses.
void EmitTarget(YAML::Emitter& out, const TargetDescription& t) {
  out << YAML::Key << "target" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "type" << YAML::Value << TargetTypeName(t.type);
  if (t.type != TargetType::kIrl2001) {
    out << YAML::Key << "rows" << YAML::Value << t.rows << YAML::Key << "cols" << YAML::Value << t.cols;
    EmitNumber(out, "square", t.square);
  }
  if (t.type == TargetType::kCharuco || t.type == TargetType::kAprilTag) EmitNumber(out, "marker", t.marker);
  if (t.type == TargetType::kCircleGrid) EmitNumber(out, "radius", t.radius);
  if (t.type == TargetType::kCharuco) out << YAML::Key << "dictionary" << YAML::Value << t.dictionary;
  if (t.type == TargetType::kAprilTag) out << YAML::Key << "first_id" << YAML::Value << t.first_id;
  out << YAML::EndMap;
}

// The distortion as written: 2 numbers when asked for and nothing is lost.
void EmitDistortion(YAML::Emitter& out, const Camera& c, int num_distortion) {
  const bool radial_only = c.distortion[2] == 0.0 && c.distortion[3] == 0.0 && c.distortion[4] == 0.0;
  const int n = (num_distortion == 2 && radial_only) ? 2 : 5;
  out << YAML::Key << "distortion" << YAML::Value;
  EmitVector(out, Eigen::Map<const Eigen::VectorXd>(c.distortion.data(), n));
}

// What ParseIntrinsics reads: the camera's part shared with the ground truth.
void EmitIntrinsics(YAML::Emitter& out, const Camera& c, int num_distortion) {
  EmitNumber(out, "focal_length", c.focal_length);
  EmitNumber(out, "scale_x", c.scale_x);
  EmitNumbers(out, "principal_point", {c.cx, c.cy});
  EmitDistortion(out, c, num_distortion);
}

void EmitCamera(YAML::Emitter& out, const CameraSection& section) {
  const Camera& c = section.camera;
  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "image_size" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << (section.width > 0 ? section.width : c.width) << (section.height > 0 ? section.height : c.height)
      << YAML::EndSeq;
  if (section.has_pixel_pitch) EmitNumbers(out, "pixel_pitch", {c.pixel_pitch_x, c.pixel_pitch_y});
  EmitIntrinsics(out, c, section.num_distortion);
  out << YAML::EndMap;
}

// Every list is written, empty ones as `[]`, so that readers that do not know
// landmark.target still find the features it expands to.
void EmitCircle(YAML::Emitter& out, const Circle3d& circle) {
  out << YAML::Flow << YAML::BeginMap;
  EmitVector(out, "center", circle.center);
  EmitVector(out, "normal", circle.normal);
  EmitNumber(out, "radius", circle.radius);
  out << YAML::EndMap;
}

void EmitSphere(YAML::Emitter& out, const Sphere3d& sphere) {
  out << YAML::Flow << YAML::BeginMap;
  EmitVector(out, "center", sphere.center);
  EmitNumber(out, "radius", sphere.radius);
  out << YAML::EndMap;
}

void EmitLandmark(YAML::Emitter& out, const LandmarkSection& lm) {
  out << YAML::Key << "landmark" << YAML::Value << YAML::BeginMap;
  EmitPose(out, "world_from_landmark", lm.world_from_landmark);
  if (lm.target) EmitTarget(out, *lm.target);
  BeginList(out, "points", lm.points.empty());
  for (const Eigen::Vector3d& p : lm.points) EmitVector(out, p);
  out << YAML::EndSeq;
  BeginList(out, "segments", lm.segments.empty());
  for (const auto& s : lm.segments) out << YAML::Flow << YAML::BeginSeq << s.first << s.second << YAML::EndSeq;
  out << YAML::EndSeq;
  BeginList(out, "circles", lm.circles.empty());
  for (const Circle3d& circle : lm.circles) EmitCircle(out, circle);
  out << YAML::EndSeq;
  BeginList(out, "spheres", lm.spheres.empty());
  for (const Sphere3d& sphere : lm.spheres) EmitSphere(out, sphere);
  out << YAML::EndSeq;
  out << YAML::EndMap;
}

const char* BaseName(BaseType base) { return base == BaseType::kPlanar ? "planar" : "spatial"; }

void EmitDhJoint(YAML::Emitter& out, const DhJoint& j) {
  out << YAML::Flow << YAML::BeginMap;
  EmitNumber(out, "a", j.a);
  EmitNumber(out, "alpha", j.alpha);
  EmitNumber(out, "d", j.d);
  EmitNumber(out, "theta_offset", j.theta_offset);
  if (j.HasLimits()) EmitNumbers(out, "limits", {j.min_angle, j.max_angle});
  out << YAML::EndMap;
}

// The extensions (setup, frames, urdf) only when they say something, so
// that a dataset without them is written as before.
void EmitRobot(YAML::Emitter& out, const RobotSection& section) {
  const RobotModel& robot = section.model;
  out << YAML::Key << "robot" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "base" << YAML::Value << BaseName(robot.base);
  EmitPose(out, "base_from_arm", robot.base_from_arm);
  if (section.setup != HandEyeSetup::kEyeInHand) {
    out << YAML::Key << "setup" << YAML::Value << HandEyeSetupName(section.setup);
  }
  if (section.has_frames) {
    out << YAML::Key << "frames" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "base" << YAML::Value << YAML::DoubleQuoted << section.frames.base;
    out << YAML::Key << "hand" << YAML::Value << YAML::DoubleQuoted << section.frames.hand;
    out << YAML::Key << "camera" << YAML::Value << YAML::DoubleQuoted << section.frames.camera;
    out << YAML::Key << "landmark" << YAML::Value << YAML::DoubleQuoted << section.frames.landmark;
    out << YAML::EndMap;
  }
  if (robot.arm.is_urdf()) {
    out << YAML::Key << "urdf" << YAML::Value << YAML::DoubleQuoted << section.urdf;
    out << YAML::Key << "base_link" << YAML::Value << YAML::DoubleQuoted << section.base_link;
    out << YAML::Key << "tip_link" << YAML::Value << YAML::DoubleQuoted << section.tip_link;
    BeginList(out, "arm_dh", true);
  } else {
    BeginList(out, "arm_dh", robot.arm.joints().empty());
    for (const DhJoint& j : robot.arm.joints()) EmitDhJoint(out, j);
  }
  out << YAML::EndSeq;
  EmitPose(out, "hand_from_camera", robot.hand_from_camera);
  out << YAML::EndMap;
}

// A station without guesses is `{}`.
void EmitStations(YAML::Emitter& out, const std::vector<Station>& stations) {
  BeginList(out, "stations", stations.empty());
  for (const Station& s : stations) {
    if (!s.odometry && !s.world_from_base) {
      out << YAML::Flow << YAML::BeginMap << YAML::EndMap;
      continue;
    }
    out << YAML::BeginMap;
    if (s.odometry) EmitNumbers(out, "odometry", {s.odometry->x, s.odometry->y, s.odometry->theta});
    if (s.world_from_base) EmitPose(out, "world_from_base", *s.world_from_base);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

// One observation; feature lists only when not empty.
void EmitObservation(YAML::Emitter& out, const Observation& o) {
  out << YAML::BeginMap;
  out << YAML::Key << "station" << YAML::Value << o.station;
  if (o.joints) EmitVector(out, "joints", *o.joints);
  if (o.base_from_hand) EmitPose(out, "base_from_hand", *o.base_from_hand);
  if (!o.image.empty()) out << YAML::Key << "image" << YAML::Value << YAML::DoubleQuoted << o.image;
  if (!o.points.empty()) {
    out << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
    for (const PointObservation& p : o.points) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << p.id;
      EmitVector(out, "uv", p.uv);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  if (!o.segments.empty()) {
    out << YAML::Key << "segments" << YAML::Value << YAML::BeginSeq;
    for (const SegmentObservation& s : o.segments) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << s.id << YAML::Key << "uv"
          << YAML::Value << YAML::BeginSeq;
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
      out << YAML::Key << (c.kind == ConicObservation::Kind::kCircle ? "circle" : "sphere") << YAML::Value << c.id;
      out << YAML::Key << "edge" << YAML::Value << YAML::BeginSeq;
      for (const Eigen::Vector2d& e : c.edge) EmitVector(out, e);
      out << YAML::EndSeq;
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
}

// The emitted text, one trailing newline; a ParseError if the emitter failed.
std::string EmittedText(const YAML::Emitter& out) {
  if (!out.good()) Fail("", "cannot emit YAML: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

std::string EmitDataset(const Dataset& d) {
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kDatasetFormat;
  out << YAML::Key << "name" << YAML::Value << YAML::DoubleQuoted << d.name;
  EmitCamera(out, d.camera);
  EmitLandmark(out, d.landmark);
  EmitRobot(out, d.robot);
  EmitStations(out, d.stations);
  BeginList(out, "observations", d.observations.empty());
  for (const Observation& o : d.observations) EmitObservation(out, o);
  out << YAML::EndSeq;
  if (!d.left_out.empty()) {
    out << YAML::Key << "left_out" << YAML::Value << YAML::BeginSeq;
    for (const LeftOutImage& l : d.left_out) {
      out << YAML::BeginMap << YAML::Key << "image" << YAML::Value << YAML::DoubleQuoted << l.image << YAML::Key
          << "reason" << YAML::Value << YAML::DoubleQuoted << l.reason << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  return EmittedText(out);
}

std::string EmitGroundTruth(const GroundTruth& t) {
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kGroundTruthFormat;
  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  EmitIntrinsics(out, t.camera, t.num_distortion);
  out << YAML::EndMap;
  EmitPose(out, "hand_from_camera", t.hand_from_camera);
  BeginList(out, "stations", t.num_stations() == 0);
  if (t.base == BaseType::kPlanar) {
    for (const Pose2d& p : t.planar_stations) EmitNumbers(out, {p.x, p.y, p.theta});
  } else {
    for (const Rigid3d& p : t.spatial_stations) EmitPose(out, p);
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  return EmittedText(out);
}

}  // namespace

StatusOr<Dataset> ReadDataset(const std::string& dir, const DatasetReadOptions& options,
                              std::vector<std::string>* warnings) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    if (fs::exists(dir, ec)) {
      return Status::Error(dir + ": not a folder (give the folder that holds dataset.yaml)");
    }
    return Status::Error(dir + ": dataset folder not found");
  }
  const std::optional<std::string> path = FindFile(dir, "dataset");
  if (!path) return Status::Error(dir + ": no dataset.yaml or dataset.json in the folder");
  ReadContext ctx;
  ctx.dir = dir;
  ctx.options = options;
  StatusOr<Dataset> d = Guarded<Dataset>(*path, [&]() {
    return ParseDatasetRoot(yaml::LoadFile(*path, yaml::NonFinite::kNotAllowed, InputKind::kDataset), ctx);
  });
  if (d.ok()) {
    for (const std::string& w : ctx.poses.Warnings(*path)) {
      if (warnings != nullptr) {
        warnings->push_back(w);
      } else {
        LOG(WARNING) << w;
      }
    }
  }
  return d;
}

std::vector<std::string> UnknownDatasetKeys(const std::string& dir) {
  const std::optional<std::string> path = FindFile(dir, "dataset");
  if (!path) return {};
  StatusOr<std::vector<std::string>> keys = Guarded<std::vector<std::string>>(
      *path, [&]() { return UnknownKeysOf(yaml::ParseText(yaml::ReadText(*path), *path)); });
  return keys.ok() ? *keys : std::vector<std::string>{};
}

std::optional<std::string> FindGroundTruth(const std::string& dir) {
  return FindFile(dir, "ground_truth");
}

StatusOr<GroundTruth> ReadGroundTruth(const std::string& dir, const Dataset& dataset) {
  const std::optional<std::string> path = FindGroundTruth(dir);
  if (!path) return Status::Error(dir + ": no ground_truth.yaml or ground_truth.json in the folder");
  PoseReader poses;
  StatusOr<GroundTruth> truth =
      Guarded<GroundTruth>(*path, [&]() { return ParseGroundTruthRoot(yaml::LoadFile(*path), dataset, poses); });
  for (const std::string& w : poses.Warnings(*path)) LOG(WARNING) << w;
  return truth;
}

StatusOr<Dataset> CanonicalDataset(const Dataset& dataset, const std::string& dir, const std::string& name,
                                   std::string* text_out) {
  StatusOr<std::string> text = Guarded<std::string>(name, [&]() { return EmitDataset(dataset); });
  if (!text.ok()) return text.status();
  ReadContext ctx;
  ctx.dir = dir;
  ctx.options.check_images = false;
  ctx.urdf_text = dataset.robot.model.arm.is_urdf() ? &dataset.robot.urdf_xml : nullptr;
  StatusOr<Dataset> read =
      Guarded<Dataset>(name, [&]() { return ParseDatasetRoot(yaml::ParseDocument(*text, name), ctx); });
  if (read.ok() && text_out != nullptr) *text_out = std::move(*text);
  return read;
}

Status WriteDataset(const Dataset& dataset, const std::string& dir) {
  const std::string path = (fs::path(dir) / "dataset.yaml").string();
  StatusOr<std::string> text = Guarded<std::string>(path, [&]() { return EmitDataset(dataset); });
  if (!text.ok()) return text.status();
  // Never write what the reader would refuse (NaN, bad ids, ...): check the
  // bytes with the reader itself, images aside (they may be written later).
  ReadContext ctx;
  ctx.dir = dir;
  ctx.options.check_images = false;
  ctx.urdf_text = dataset.robot.model.arm.is_urdf() ? &dataset.robot.urdf_xml : nullptr;
  StatusOr<Dataset> check = Guarded<Dataset>(path, [&]() {
    return ParseDatasetRoot(yaml::ParseDocument(*text, path), ctx);
  });
  if (!check.ok()) return Status::Error("refusing to write an invalid dataset: " + check.message());
  // A URDF named relative to the folder goes with it (its text is part of
  // the dataset), written before the dataset that names it.
  if (dataset.robot.model.arm.is_urdf() && !fs::path(dataset.robot.urdf).is_absolute()) {
    const std::string urdf_path = (fs::path(dir) / dataset.robot.urdf).string();
    std::error_code ec;
    const StatusOr<std::string> present =
        fs::exists(urdf_path, ec) ? Guarded<std::string>(urdf_path, [&]() { return yaml::ReadText(urdf_path); })
                                  : StatusOr<std::string>(Status::Error("absent"));
    if (!present.ok() || *present != dataset.robot.urdf_xml) {
      if (Status s = WriteFileAtomically(urdf_path, dataset.robot.urdf_xml); !s.ok()) return s;
    }
  }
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
    PoseReader poses;
    return ParseGroundTruthRoot(yaml::ParseDocument(*text, path), stub, poses);
  });
  if (!check.ok()) {
    return Status::Error("refusing to write invalid ground truth: " + check.message());
  }
  return WriteFileAtomically(path, *text);
}

std::string DatasetImagePath(const std::string& file, const std::string& dataset_dir, bool absolute) {
  const std::filesystem::path path = std::filesystem::absolute(file);
  if (absolute) return path.string();
  const std::string relative = std::filesystem::relative(path, std::filesystem::absolute(dataset_dir)).generic_string();
  return relative.empty() ? path.string() : relative;
}

Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return Status::Error(folder.string() + ": cannot create folder: " + ec.message());
  // A short temporary name: the target's own may be up to NAME_MAX long, so
  // a name built from it could exceed the limit.
  std::string tmp = (folder / ".activecal-XXXXXX").string();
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

namespace {

constexpr uint64_t kFnvOffset = 1469598103934665603ULL;
constexpr uint64_t kFnvPrime = 1099511628211ULL;

std::string HexDigest(uint64_t h) {
  char out[17];
  std::snprintf(out, sizeof(out), "%016llx", static_cast<unsigned long long>(h));
  return out;
}

}  // namespace

std::string HashBytes(const std::string& bytes) {
  uint64_t h = kFnvOffset;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= kFnvPrime;
  }
  return HexDigest(h);
}

std::string HashFile(const std::string& path) {
  // Through the input guard, its bytes as they are (the image kind: no text
  // normalisation, the largest limit); "missing" for what it refuses (a
  // folder, a FIFO, /dev/zero, a file over the limit).
  const StatusOr<std::string> bytes = ReadInputFile(path, InputKind::kImage);
  return bytes.ok() ? HashBytes(*bytes) : "missing";
}

}  // namespace activecal
