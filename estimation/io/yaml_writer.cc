#include "estimation/io/yaml_writer.h"

#include <charconv>
#include <cmath>

namespace activecal::yaml {

std::string FormatNumber(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, result.ptr);
}

void EmitNumber(YAML::Emitter& out, double v, NumberForm form) {
  if (form == NumberForm::kRoundTrip) {
    out << FormatNumber(v);
  } else {
    out << v;
  }
}

void EmitVector(YAML::Emitter& out, const Eigen::Ref<const Eigen::VectorXd>& v, NumberForm form) {
  out << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index i = 0; i < v.size(); ++i) EmitNumber(out, v[i], form);
  out << YAML::EndSeq;
}

void EmitNumbers(YAML::Emitter& out, std::initializer_list<double> values, NumberForm form) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double v : values) EmitNumber(out, v, form);
  out << YAML::EndSeq;
}

void EmitPose(YAML::Emitter& out, const Rigid3d& pose) {
  const Eigen::Matrix3d r = pose.RotationMatrix();
  out << YAML::BeginMap;
  out << YAML::Key << "rotation" << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) EmitVector(out, Eigen::Vector3d(r.row(i).transpose()));
  out << YAML::EndSeq;
  EmitVector(out, "translation", pose.translation);
  out << YAML::EndMap;
}

void EmitNumber(YAML::Emitter& out, const char* key, double v, NumberForm form) {
  out << YAML::Key << key << YAML::Value;
  EmitNumber(out, v, form);
}

void EmitVector(YAML::Emitter& out, const char* key, const Eigen::Ref<const Eigen::VectorXd>& v,
                NumberForm form) {
  out << YAML::Key << key << YAML::Value;
  EmitVector(out, v, form);
}

void EmitNumbers(YAML::Emitter& out, const char* key, std::initializer_list<double> values,
                 NumberForm form) {
  out << YAML::Key << key << YAML::Value;
  EmitNumbers(out, values, form);
}

void EmitPose(YAML::Emitter& out, const char* key, const Rigid3d& pose) {
  out << YAML::Key << key << YAML::Value;
  EmitPose(out, pose);
}

void BeginList(YAML::Emitter& out, bool empty) {
  if (empty) out << YAML::Flow;
  out << YAML::BeginSeq;
}

void BeginList(YAML::Emitter& out, const char* key, bool empty) {
  out << YAML::Key << key << YAML::Value;
  BeginList(out, empty);
}

YAML::Node FlowNode(YAML::Node node) {
  node.SetStyle(YAML::EmitterStyle::Flow);
  return node;
}

YAML::Node VectorNode(const std::vector<double>& values) {
  YAML::Node n;
  for (double x : values) n.push_back(x);
  return FlowNode(n);
}

YAML::Node MatrixNode(const Eigen::MatrixXd& m) {
  YAML::Node n;
  for (int i = 0; i < m.rows(); ++i) {
    YAML::Node row;
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    n.push_back(FlowNode(row));
  }
  return FlowNode(n);
}

YAML::Node PoseNode(const Rigid3d& pose) {
  YAML::Node n;
  n["rotation"] = MatrixNode(pose.RotationMatrix());
  n["translation"] = VectorNode({pose.translation.x(), pose.translation.y(), pose.translation.z()});
  return n;
}

}  // namespace activecal::yaml
