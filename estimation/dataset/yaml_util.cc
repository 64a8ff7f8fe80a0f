#include "estimation/dataset/yaml_util.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace activecal::yaml {

bool Node::Has(const std::string& key) const {
  return node && node.IsMap() && node[key] && !node[key].IsNull();
}

Node Node::Child(const std::string& key) const {
  if (!node || !node.IsMap()) throw YamlError(path.empty() ? "(top level)" : path, "expected a map");
  const std::string child_path = path.empty() ? key : path + "." + key;
  if (!node[key] || node[key].IsNull()) throw YamlError(child_path, "missing");
  return Node{node[key], child_path};
}

Node Node::Optional(const std::string& key) const {
  const std::string child_path = path.empty() ? key : path + "." + key;
  if (!node || !node.IsMap() || !node[key]) return Node{YAML::Node(), child_path};
  return Node{node[key], child_path};
}

Node Node::At(size_t i) const {
  return Node{node[i], path + "[" + std::to_string(i) + "]"};
}

size_t Node::Size() const {
  if (!node || !node.IsSequence()) throw YamlError(path, "expected a list");
  return node.size();
}

double Node::Double() const {
  if (!node || !node.IsScalar()) throw YamlError(path, "expected a number");
  double v;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw YamlError(path, "not a number: '" + node.Scalar() + "'");
  }
  if (!std::isfinite(v)) throw YamlError(path, "must be finite, got " + node.Scalar());
  return v;
}

double Node::PositiveDouble() const {
  const double v = Double();
  if (!(v > 0.0)) throw YamlError(path, "must be positive, got " + node.Scalar());
  return v;
}

double Node::NonNegativeDouble() const {
  const double v = Double();
  if (v < 0.0) throw YamlError(path, "must not be negative, got " + node.Scalar());
  return v;
}

int Node::Int() const {
  const double v = Double();
  if (v != std::floor(v) || std::abs(v) > 2e9) throw YamlError(path, "expected an integer");
  return static_cast<int>(v);
}

bool Node::Bool() const {
  if (!node || !node.IsScalar()) throw YamlError(path, "expected true or false");
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    throw YamlError(path, "expected true or false, got '" + node.Scalar() + "'");
  }
}

std::string Node::String() const {
  if (!node || !node.IsScalar()) throw YamlError(path, "expected a string");
  return node.Scalar();
}

std::vector<double> Node::Doubles() const {
  const size_t n = Size();
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = At(i).Double();
  return v;
}

std::vector<double> Node::Doubles(size_t n) const {
  const size_t got = Size();
  if (got != n) {
    throw YamlError(path, "expected " + std::to_string(n) + " numbers, got " + std::to_string(got));
  }
  return Doubles();
}

Eigen::Vector2d Node::Vector2() const {
  const auto v = Doubles(2);
  return Eigen::Vector2d(v[0], v[1]);
}

Eigen::Vector3d Node::Vector3() const {
  const auto v = Doubles(3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Rigid3d Node::Pose() const {
  const Node r = Child("rotation");
  if (r.Size() != 3) throw YamlError(r.path, "expected 3 rows");
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i) {
    const auto row = r.At(i).Doubles(3);
    for (int j = 0; j < 3; ++j) m(i, j) = row[j];
  }
  const double err = OrthonormalityError(m);
  if (!(err <= 1e-6)) {
    std::ostringstream s;
    s << "rotation not orthonormal to 1e-6 (|R^T R - I| or |det R - 1| = " << err << ")";
    throw YamlError(r.path, s.str());
  }
  return Rigid3d(ProjectToRotation(m), Child("translation").Vector3());
}

Node LoadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw YamlError("(file)", "cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) throw YamlError("(file)", "is empty");
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) throw YamlError("(top level)", "expected a map of keys");
    return Node{root, ""};
  } catch (const YAML::ParserException& e) {
    throw YamlError("(file)", std::string("malformed YAML/JSON: ") + e.what());
  }
}

void EmitVector(YAML::Emitter& out, const double* values, int n) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < n; ++i) out << values[i];
  out << YAML::EndSeq;
}

void EmitPose(YAML::Emitter& out, const Rigid3d& pose) {
  const Eigen::Matrix3d r = pose.RotationMatrix();
  out << YAML::BeginMap << YAML::Key << "rotation" << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) {
    const double row[3] = {r(i, 0), r(i, 1), r(i, 2)};
    EmitVector(out, row, 3);
  }
  out << YAML::EndSeq << YAML::Key << "translation" << YAML::Value;
  EmitVector(out, pose.translation.data(), 3);
  out << YAML::EndMap;
}

}  // namespace activecal::yaml
