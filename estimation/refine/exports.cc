#include "estimation/refine/exports.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "estimation/io/yaml_writer.h"
#include "kinematics/urdf_chain.h"

namespace activecal {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

std::string G17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// The quaternion with w >= 0 (q and -q are the same rotation; one
// spelling keeps exports stable).
Eigen::Quaterniond Canonical(const Eigen::Quaterniond& q) {
  return q.w() < 0.0 ? Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

// XML attribute values: frame names are the user's.
std::string XmlEscaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

Rigid3d CameraLinkExport::Rep103LinkFromOptical() {
  // Columns: the optical axes in the link frame (x right = -y, y down = -z,
  // z forward = x).
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Rigid3d(r, Eigen::Vector3d::Zero());
}

std::vector<ExportedTransform> ExportedTransforms(const Dataset& dataset, const CalibrationEstimate& estimate,
                                                  const UncertaintySummary* uncertainty, const CameraLinkExport& link) {
  const FrameNames& f = dataset.robot.frames;
  const bool eye_to_hand = dataset.robot.setup == HandEyeSetup::kEyeToHand;
  std::vector<ExportedTransform> out;
  ExportedTransform hand_eye;
  hand_eye.name = "hand_eye";
  hand_eye.parent = eye_to_hand ? f.base : f.hand;
  hand_eye.child = f.camera;
  hand_eye.parent_from_child = estimate.hand_from_camera;
  if (uncertainty != nullptr && uncertainty->hand_eye.has_sigma) {
    hand_eye.has_sigma = true;
    hand_eye.translation_sigma_m = uncertainty->hand_eye.translation_sigma_m;
    hand_eye.rotation_sigma_rad = uncertainty->hand_eye.rotation_sigma_rad;
  }
  out.push_back(hand_eye);
  if (!link.name.empty()) {
    ExportedTransform to_link;
    to_link.name = "hand_eye_link";
    to_link.parent = hand_eye.parent;
    to_link.child = link.name;
    to_link.parent_from_child = estimate.hand_from_camera * link.link_from_optical.Inverse();
    out.push_back(to_link);
  }
  // A fixed arm: the target in the base (eye-in-hand) or hand (eye-to-hand)
  // frame. Its sigma is the station's (the landmark is held); the station
  // is world_from_base, so its rotation sigma carries over to the inverse
  // but its translation sigma only approximately (about the other frame's
  // origin): left out rather than mislabelled.
  if (dataset.robot.model.base == BaseType::kSpatial && estimate.world_from_base.size() == 1) {
    ExportedTransform target;
    target.name = "target";
    target.parent = eye_to_hand ? f.hand : f.base;
    target.child = f.landmark;
    target.parent_from_child = estimate.world_from_base.front().Inverse() * estimate.world_from_landmark;
    out.push_back(target);
  }
  return out;
}

std::string UrdfJointElement(const ExportedTransform& t) {
  return "<joint name=\"" + XmlEscaped(t.name) + "_joint\" type=\"fixed\"><parent link=\"" + XmlEscaped(t.parent) +
         "\"/><child link=\"" + XmlEscaped(t.child) + "\"/><origin " + UrdfOriginAttributes(t.parent_from_child) +
         "/></joint>";
}

// A word for a POSIX shell, in single quotes (a ' inside closed, escaped
// and reopened). Frame names are ROS names already (dataset.h
// ValidFrameName); quoted anyway, so that no name can ever be read as
// anything but one argument.
std::string ShellWord(const std::string& word) {
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string Ros2StaticTransformLine(const ExportedTransform& t) {
  const Eigen::Vector3d& p = t.parent_from_child.translation;
  const Eigen::Quaterniond q = Canonical(t.parent_from_child.rotation);
  return "ros2 run tf2_ros static_transform_publisher --x " + G17(p.x()) + " --y " + G17(p.y()) + " --z " +
         G17(p.z()) + " --qx " + G17(q.x()) + " --qy " + G17(q.y()) + " --qz " + G17(q.z()) + " --qw " +
         G17(q.w()) + " --frame-id " + ShellWord(t.parent) + " --child-frame-id " + ShellWord(t.child);
}

std::string Ros1StaticTransformLine(const ExportedTransform& t) {
  const Eigen::Vector3d& p = t.parent_from_child.translation;
  const Eigen::Quaterniond q = Canonical(t.parent_from_child.rotation);
  return "rosrun tf2_ros static_transform_publisher " + G17(p.x()) + " " + G17(p.y()) + " " + G17(p.z()) + " " +
         G17(q.x()) + " " + G17(q.y()) + " " + G17(q.z()) + " " + G17(q.w()) + " " + ShellWord(t.parent) + " " +
         ShellWord(t.child);
}

YAML::Node ExportsDocument(const std::vector<ExportedTransform>& transforms) {
  YAML::Node doc;
  doc["format"] = "activecal-exports/1";
  YAML::Node list(YAML::NodeType::Sequence);
  for (const ExportedTransform& t : transforms) {
    YAML::Node n;
    const Eigen::Quaterniond q = Canonical(t.parent_from_child.rotation);
    const Eigen::Vector3d& p = t.parent_from_child.translation;
    const Eigen::Vector3d rpy = UrdfRpy(t.parent_from_child.RotationMatrix());
    n["name"] = t.name;
    n["parent"] = t.parent;
    n["child"] = t.child;
    n["meaning"] = t.parent + "_from_" + t.child + ": p_" + t.parent + " = R p_" + t.child + " + t";
    n["matrix_4x4"] = yaml::MatrixNode(t.parent_from_child.Matrix());
    n["translation_m"] = yaml::VectorNode({p.x(), p.y(), p.z()});
    n["quaternion_xyzw"] = yaml::VectorNode({q.x(), q.y(), q.z(), q.w()});
    n["quaternion_wxyz"] = yaml::VectorNode({q.w(), q.x(), q.y(), q.z()});
    n["rpy_rad"] = yaml::VectorNode({rpy.x(), rpy.y(), rpy.z()});
    n["rpy_convention"] = "R = Rz(yaw) Ry(pitch) Rx(roll), fixed axes, as URDF";
    if (t.has_sigma) {
      n["translation_sigma_mm"] = yaml::VectorNode(
          {1e3 * t.translation_sigma_m.x(), 1e3 * t.translation_sigma_m.y(), 1e3 * t.translation_sigma_m.z()});
      n["rotation_sigma_deg"] =
          yaml::VectorNode({kDegPerRad * t.rotation_sigma_rad.x(), kDegPerRad * t.rotation_sigma_rad.y(),
                            kDegPerRad * t.rotation_sigma_rad.z()});
    }
    n["urdf_joint"] = UrdfJointElement(t);
    n["ros2_static_transform_publisher"] = Ros2StaticTransformLine(t);
    n["ros1_static_transform_publisher"] = Ros1StaticTransformLine(t);
    list.push_back(n);
  }
  doc["transforms"] = list;
  return doc;
}

std::string CameraInfoYaml(const Camera& camera, const std::string& camera_name) {
  const cv::Matx33d k = ToOpenCvCameraMatrix(camera);
  const std::vector<double> d = ToOpenCvDistortion(camera);
  const auto list = [](const std::vector<double>& v) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + G17(v[i]);
    return s + "]";
  };
  std::string name;
  for (const char c : camera_name) name += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  std::ostringstream y;
  y << "image_width: " << camera.width << "\nimage_height: " << camera.height << "\ncamera_name: " << name << "\n"
    << "camera_matrix:\n  rows: 3\n  cols: 3\n  data: "
    << list({k(0, 0), k(0, 1), k(0, 2), k(1, 0), k(1, 1), k(1, 2), k(2, 0), k(2, 1), k(2, 2)}) << "\n"
    << "distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: " << d.size() << "\n  data: " << list(d)
    << "\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
    << "projection_matrix:\n  rows: 3\n  cols: 4\n  data: "
    << list({k(0, 0), 0.0, k(0, 2), 0.0, 0.0, k(1, 1), k(1, 2), 0.0, 0.0, 0.0, 1.0, 0.0}) << "\n";
  return y.str();
}

YAML::Node EasyHandeyeDocument(const Dataset& dataset, const std::vector<ExportedTransform>& transforms) {
  const FrameNames& f = dataset.robot.frames;
  const ExportedTransform* hand_eye = nullptr;
  for (const ExportedTransform& t : transforms) {
    if (t.name == "hand_eye_link" || (t.name == "hand_eye" && hand_eye == nullptr)) hand_eye = &t;
  }
  YAML::Node doc;
  if (hand_eye == nullptr) return doc;
  YAML::Node p;
  p["eye_on_hand"] = dataset.robot.setup == HandEyeSetup::kEyeInHand;
  p["robot_base_frame"] = f.base;
  p["robot_effector_frame"] = f.hand;
  p["tracking_base_frame"] = hand_eye->child;
  p["tracking_marker_frame"] = f.landmark;
  doc["parameters"] = p;
  const Eigen::Quaterniond q = Canonical(hand_eye->parent_from_child.rotation);
  const Eigen::Vector3d& t = hand_eye->parent_from_child.translation;
  YAML::Node x;
  x["x"] = t.x();
  x["y"] = t.y();
  x["z"] = t.z();
  x["qx"] = q.x();
  x["qy"] = q.y();
  x["qz"] = q.z();
  x["qw"] = q.w();
  doc["transformation"] = x;
  return doc;
}

std::string ExportsUrdf(const std::vector<ExportedTransform>& transforms) {
  // One tree, as URDF requires: the hand hangs from the base by a floating
  // joint (the arm, not part of the calibration) when both appear.
  std::set<std::string> links, children;
  for (const ExportedTransform& t : transforms) {
    links.insert(t.parent);
    links.insert(t.child);
    children.insert(t.child);
  }
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n<robot name=\"activecal_calibration\">\n";
  for (const std::string& l : links) x << "  <link name=\"" << XmlEscaped(l) << "\"/>\n";
  std::vector<std::string> roots;
  for (const std::string& l : links)
    if (!children.count(l)) roots.push_back(l);
  for (size_t i = 1; i < roots.size(); ++i) {
    x << "  <joint name=\"" << XmlEscaped(roots[i]) << "_floating\" type=\"floating\"><parent link=\""
      << XmlEscaped(roots[0]) << "\"/><child link=\"" << XmlEscaped(roots[i]) << "\"/></joint>\n";
  }
  for (const ExportedTransform& t : transforms) x << "  " << UrdfJointElement(t) << "\n";
  x << "</robot>\n";
  return x.str();
}

std::string ExportsSummaryText(const std::vector<ExportedTransform>& transforms) {
  std::ostringstream s;
  char buf[512];
  for (const ExportedTransform& t : transforms) {
    const Eigen::Vector3d p = t.parent_from_child.translation * 1e3;
    const Eigen::Vector3d rpy = UrdfRpy(t.parent_from_child.RotationMatrix()) * kDegPerRad;
    const Eigen::Quaterniond q = Canonical(t.parent_from_child.rotation);
    s << t.name << ": " << t.parent << " -> " << t.child << " (" << t.parent << "_from_" << t.child << ")\n";
    std::snprintf(buf, sizeof(buf), "  translation  %.3f, %.3f, %.3f mm", p.x(), p.y(), p.z());
    s << buf;
    if (t.has_sigma) {
      std::snprintf(buf, sizeof(buf), "  (sigma %.3f, %.3f, %.3f mm)", 1e3 * t.translation_sigma_m.x(),
                    1e3 * t.translation_sigma_m.y(), 1e3 * t.translation_sigma_m.z());
      s << buf;
    }
    std::snprintf(buf, sizeof(buf), "\n  rotation     roll %.4f, pitch %.4f, yaw %.4f deg (R = Rz(yaw) Ry(pitch) Rx(roll))",
                  rpy.x(), rpy.y(), rpy.z());
    s << buf;
    if (t.has_sigma) {
      std::snprintf(buf, sizeof(buf), "  (sigma about x, y, z %.4f, %.4f, %.4f deg)",
                    kDegPerRad * t.rotation_sigma_rad.x(), kDegPerRad * t.rotation_sigma_rad.y(),
                    kDegPerRad * t.rotation_sigma_rad.z());
      s << buf;
    }
    std::snprintf(buf, sizeof(buf), "\n  quaternion   x y z w = %.9f %.9f %.9f %.9f\n", q.x(), q.y(), q.z(), q.w());
    s << buf;
  }
  return s.str();
}

}  // namespace activecal
