#include "estimation/dataset/yaml_reader.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include <yaml-cpp/depthguard.h>

namespace activecal::yaml {
namespace {

namespace fs = std::filesystem;

// Tolerance on |R^T R - I| and |det R - 1| for rotations in files
// (datasets/FORMAT.md, Conventions: Poses).
constexpr double kRotationTolerance = 1e-6;

}  // namespace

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

// ---------------------------------------------------------------------------
// Structure.

Node::Node(YAML::Node node, std::string path, NonFinite non_finite)
    : node_(node), path_(std::move(path)), non_finite_(non_finite) {}

void Node::RequireMap() const {
  if (node_.IsMap()) return;
  if (path_.empty()) Fail("", "expected a mapping at the top level, got " + Describe(node_));
  Fail(path_, "expected a mapping, got " + Describe(node_));
}

void Node::RequireSequence() const {
  if (!node_.IsSequence()) Fail(path_, "expected a list, got " + Describe(node_));
}

void Node::RequireLength(size_t n, const std::string& expected) const {
  if (!node_.IsSequence()) Fail(path_, expected + ", got " + Describe(node_));
  if (node_.size() != n) Fail(path_, expected + ", got " + std::to_string(node_.size()));
}

Node Node::Required(const char* key) const {
  RequireMap();
  const YAML::Node child = node_[key];
  if (!child) Fail(Join(path_, key), "missing required key");
  return Child(child, Join(path_, key));
}

Node Node::Optional(const char* key) const { return Child(node_[key], Join(path_, key)); }

bool Node::Has(const char* key) const {
  if (!node_ || !node_.IsMap()) return false;
  const YAML::Node child = node_[key];
  return child && !child.IsNull();
}

Node Node::OptionalList(const char* key) const {
  const Node list = Optional(key);
  if (list && !list.IsNull()) list.RequireSequence();
  return list;
}

size_t Node::ListSize() const { return (node_ && node_.IsSequence()) ? node_.size() : 0; }

size_t Node::Size() const {
  RequireSequence();
  return node_.size();
}

Node Node::operator[](size_t i) const { return Child(node_[i], Index(path_, i)); }

// ---------------------------------------------------------------------------
// Scalars.

namespace {

// A number, an integer or a boolean is a bare scalar: a quoted one ("0.5" in
// JSON or YAML) is a string (datasets/FORMAT.md, Conventions: Numbers).
void RequireBareScalar(const YAML::Node& node, const std::string& path, const std::string& expected) {
  if (!node.IsScalar()) Fail(path, expected + ", got " + Describe(node));
  if (node.Tag() == "!") Fail(path, expected + ", got the string " + Describe(node));
}

// node.as<T>() of a bare scalar, or "<refusal><what was found>".
template <typename T>
T BareScalarAs(const YAML::Node& node, const std::string& path, const std::string& expected,
               const std::string& refusal) {
  RequireBareScalar(node, path, expected);
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    Fail(path, refusal + Describe(node));
  }
}

}  // namespace

double Node::Number() const {
  RequireBareScalar(node_, path_, "expected a number");
  double v = 0.0;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    // yaml-cpp refuses decimals beyond a double's range (1e999); say so.
    const std::string& s = node_.Scalar();
    char* end = nullptr;
    errno = 0;
    const double parsed = std::strtod(s.c_str(), &end);
    if (end != s.c_str() && *end == '\0' && errno == ERANGE && std::isinf(parsed)) {
      Fail(path_, "number out of range of a double: " + Describe(node_));
    }
    Fail(path_, "not a number: " + Describe(node_));
  }
  if (std::isfinite(v)) return v;
  if (non_finite_ == NonFinite::kMustBeFinite) Fail(path_, "must be finite, got " + Describe(node_));
  if (std::isnan(v)) Fail(path_, "NaN is not allowed (every number must be finite)");
  Fail(path_, "Inf is not allowed (every number must be finite)");
}

double Node::PositiveNumber() const {
  const double v = Number();
  if (!(v > 0.0)) Fail(path_, "must be positive, got " + ShortNumber(v));
  return v;
}

double Node::NonNegativeNumber() const {
  const double v = Number();
  if (v < 0.0) Fail(path_, "must not be negative, got " + ShortNumber(v));
  return v;
}

int Node::Integer() const {
  return BareScalarAs<int>(node_, path_, "expected an integer", "not an integer: ");
}

bool Node::Bool() const {
  return BareScalarAs<bool>(node_, path_, "expected true or false", "expected true or false, got ");
}

std::string Node::String() const {
  if (!node_.IsScalar()) Fail(path_, "expected a string, got " + Describe(node_));
  return node_.Scalar();
}

int Node::Id(size_t count, const char* what, const char* owner) const {
  const int id = Integer();
  if (id < 0 || static_cast<size_t>(id) >= count) {
    Fail(path_, "unknown " + std::string(what) + " id " + std::to_string(id) + " (" + owner + " has " +
                    Plural(count, what) + ")");
  }
  return id;
}

// ---------------------------------------------------------------------------
// Lists of numbers and the contract's value forms.

Eigen::VectorXd Node::Numbers(size_t n, const std::string& why) const {
  RequireLength(n, "expected " + Plural(n, "number") + (why.empty() ? "" : " (" + why + ")"));
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n; ++i) v[static_cast<Eigen::Index>(i)] = (*this)[i].Number();
  return v;
}

std::vector<double> Node::NumberList() const {
  const size_t n = Size();
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = (*this)[i].Number();
  return v;
}

Eigen::Vector2d Node::Vector2() const { return Numbers(2); }

Eigen::Vector3d Node::Vector3() const { return Numbers(3); }

Eigen::Matrix3d Node::Rotation() const {
  const std::string expected = "expected a 3x3 rotation [[r11, r12, r13], [r21, ...], [r31, ...]]";
  if (!node_.IsSequence()) Fail(path_, expected + ", got " + Describe(node_));
  if (node_.size() != 3) Fail(path_, expected + ", got " + Plural(node_.size(), "row"));
  Eigen::Matrix3d r;
  for (size_t i = 0; i < 3; ++i) r.row(static_cast<Eigen::Index>(i)) = (*this)[i].Vector3();
  const double error = OrthonormalityError(r);
  if (!(error <= kRotationTolerance)) {
    Fail(path_, "rotation not orthonormal to 1e-6 (largest |R^T R - I| or |det R - 1| is " +
                    ShortNumber(error) + ")");
  }
  return r;
}

Rigid3d Node::Pose() const {
  RequireMap();
  const Eigen::Matrix3d r = Required("rotation").Rotation();
  const Eigen::Vector3d t = Required("translation").Vector3();
  return Rigid3d(r, t);
}

Pose2d Node::PlanarPose() const {
  if (!node_.IsSequence()) Fail(path_, "expected [x, y, theta], got " + Describe(node_));
  const Eigen::VectorXd v = Numbers(3, "x, y, theta");
  return Pose2d{v[0], v[1], v[2]};
}

int Node::Distortion(std::array<double, 5>* out) const {
  if (!node_.IsSequence() || (node_.size() != 2 && node_.size() != 5)) {
    Fail(path_, "expected 2 numbers (k1, k2) or 5 (k1, k2, p1, p2, k3), got " +
                    (node_.IsSequence() ? std::to_string(node_.size()) : Describe(node_)));
  }
  out->fill(0.0);
  for (size_t i = 0; i < node_.size(); ++i) (*out)[i] = (*this)[i].Number();
  return static_cast<int>(node_.size());
}

// ---------------------------------------------------------------------------
// Files.

void CheckFormat(const Node& root, const char* expected) {
  const std::string format = root.Required("format").String();
  if (format != expected) {
    Fail("format", "expected '" + std::string(expected) + "', got '" + Printable(format) + "'");
  }
}

std::string ReadText(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) Fail("", "cannot be read: file not found");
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
      where = " at line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1);
    }
    Fail("", std::string("malformed ") + (json ? "JSON" : "YAML") + where + ": " + e.msg);
  }
}

Node LoadFile(const std::string& path, NonFinite non_finite) {
  return Node(ParseText(ReadText(path), path), "", non_finite);
}

}  // namespace activecal::yaml
