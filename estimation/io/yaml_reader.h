// The one YAML (and JSON) reading layer: a yaml-cpp node together with the
// key path that led to it (e.g. "observations[3].joints"), whose readers
// convert and validate, so that a bad file gets one message "FILE: KEY:
// reason" naming what was found (datasets/FORMAT.md, "Errors"). Used by the
// dataset and ground-truth reader (estimation/dataset/dataset_io.h), the
// section readers they share with scenario files
// (estimation/dataset/section_readers.h) and the scenario reader
// (estimation/simulation/simulate.h).
//
// A problem is thrown as ParseError and turned into a Status by Guarded at
// the public boundary, together with anything yaml-cpp or the standard
// library may throw, so that no exception leaves a library's readers.
//
// Files come through the input guard (estimation/io/input_guard.h:
// regular files within a size limit). Text in the plain subset that tools
// write is read by our own parser into a compact tree
// (estimation/io/plain_yaml.h, which says what it accepts); a Node reads
// it exactly as it reads yaml-cpp's. Any other text, and every text with a
// mistake in it, goes to yaml-cpp, through a pass over the parser's events
// that must accept the file before its tree is used (a large file's tree is
// built beside it, on a second thread): a key given twice in one mapping is
// refused (yaml-cpp would keep the first silently), so are a second YAML
// document, more than limits::kMaxYamlNodes nodes and aliases that add more
// than limits::kMaxAliasNodes (a small file of nested aliases expands to
// billions). Scalars are read strictly (estimation/io/strict_number.h):
// decimal numbers as YAML 1.2 and JSON read them, true or false.
#ifndef ACTIVECAL_ESTIMATION_IO_YAML_READER_H_
#define ACTIVECAL_ESTIMATION_IO_YAML_READER_H_

#include <array>
#include <cstddef>
#include <exception>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "estimation/io/input_guard.h"
#include "estimation/io/plain_yaml.h"
#include "estimation/io/strict_number.h"
#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal::yaml {

// A problem at a key; `key` is empty for the whole file.
struct ParseError {
  std::string key;
  std::string reason;
};

[[noreturn]] void Fail(const std::string& key, const std::string& reason);

// Key paths: Join("robot", "arm_dh") is "robot.arm_dh", Index("stations", 2)
// is "stations[2]"; an empty parent is the top level.
std::string Join(const std::string& parent, const std::string& key);
std::string Index(const std::string& parent, size_t i);

// Pieces of messages: a number in 6 significant digits, a value quoted on one
// line and at most 40 characters, what a node is ("nothing", "'abc'", "a
// list", "a mapping"), "1 point" / "3 points".
std::string ShortNumber(double v);
std::string Printable(const std::string& value);
std::string Describe(const YAML::Node& node);
std::string Plural(size_t n, const char* word);

// How a NaN or an infinity is refused. Dataset and ground-truth files, which
// tools write, name the value ("NaN is not allowed (every number must be
// finite)"); scenario files, written by hand, say it as their range checks
// do ("must be finite, got '.nan'", beside "must be positive, got -1").
enum class NonFinite { kNotAllowed, kMustBeFinite };

// A node and its key path. Children inherit the path and the NonFinite rule.
// Every reader fails with ParseError{path, reason}. The node is yaml-cpp's or
// a plain tree's (plain_yaml.h); both read the same, the same text giving the
// same values and the same messages, including yaml-cpp's own exceptions
// for what yaml-cpp refuses (a key looked up in a scalar, a node used after a
// missing key), which a plain tree's node raises by handing the operation to
// yaml-cpp.
class Node {
 public:
  Node(YAML::Node node, std::string path, NonFinite non_finite = NonFinite::kNotAllowed);
  Node(std::shared_ptr<const PlainTree> tree, uint32_t index, std::string path,
       NonFinite non_finite = NonFinite::kNotAllowed);

  // As a yaml-cpp node (a plain tree's node converted: a copy).
  YAML::Node yaml() const;
  const std::string& path() const { return path_; }

  // Present in the file (a null value is present).
  explicit operator bool() const { return tree_ != nullptr || static_cast<bool>(node_); }
  bool IsNull() const { return Type() == YAML::NodeType::Null; }
  bool IsMap() const { return Type() == YAML::NodeType::Map; }
  bool IsSequence() const { return Type() == YAML::NodeType::Sequence; }
  size_t size() const;
  // What the node is, as Describe(YAML::Node) says it.
  std::string Describe() const;

  // "expected a mapping, got X" (at the top level: "expected a mapping at the
  // top level, got X"); "expected a list, got X".
  void RequireMap() const;
  void RequireSequence() const;
  // A list of exactly n items, or "<expected>, got 3" (the length found) or
  // "<expected>, got a mapping" (what stands there instead).
  void RequireLength(size_t n, const std::string& expected) const;

  // this[key] of a mapping, or "KEY: missing required key".
  Node Required(const char* key) const;
  // this[key], not present when absent; this must be a mapping.
  Node Optional(const char* key) const;
  // Whether this is a mapping whose key has a value other than null (for
  // files where a null value means "use the default").
  bool Has(const char* key) const;
  // A mapping's keys in file order (empty for anything else).
  std::vector<std::string> Keys() const;
  // Refuses a key of this mapping outside `known`: "KEY: unknown key (known:
  // a, b, c)", the key printable; files whose every key the program reads
  // (scenarios) use it, so that a misspelt key is never silently ignored.
  void RefuseUnknownKeys(std::initializer_list<const char*> known) const;
  // An optional list: absent or null is empty, anything else must be a list.
  // ListSize() is its length, 0 when absent.
  Node OptionalList(const char* key) const;
  size_t ListSize() const;
  // The length of a list (this must be one).
  size_t Size() const;
  Node operator[](size_t i) const;

  // Scalars. A quoted scalar ("0.5" in JSON or YAML) or one tagged
  // otherwise (!!str 5) is a string, not a number; numbers are decimal
  // (strict_number.h) and finite; integers fit an int; booleans are true or
  // false (YAML 1.2: not yes, no, on or off).
  double Number() const;
  double PositiveNumber() const;
  double NonNegativeNumber() const;
  int Integer() const;
  bool Bool() const;
  std::string String() const;
  // An id that must index a table of `count` entries called `what`, which
  // `owner` holds ("unknown point id 9 (landmark.points has 8 points)").
  int Id(size_t count, const char* what, const char* owner) const;

  // Lists of numbers: exactly n (`why` explains n in the message when given),
  // or any length.
  Eigen::VectorXd Numbers(size_t n, const std::string& why = "") const;
  std::vector<double> NumberList() const;
  Eigen::Vector2d Vector2() const;
  Eigen::Vector3d Vector3() const;

  // The contract's value forms (datasets/FORMAT.md): a rotation is three rows
  // of three numbers, orthonormal to 1e-6 with det +1; a pose is {rotation,
  // translation}; a planar pose is [x, y, theta]; distortion is 2 numbers
  // (the paper's k1, k2) or 5 (OpenCV's k1, k2, p1, p2, k3), filled into
  // `out` with zeros and returned as the count given.
  Eigen::Matrix3d Rotation() const;
  Rigid3d Pose() const;
  Pose2d PlanarPose() const;
  int Distortion(std::array<double, 5>* out) const;

 private:
  Node Child(YAML::Node node, std::string path) const { return Node(node, std::move(path), non_finite_); }
  // yaml-cpp's NodeType (a yaml-cpp node after a missing key throws, as
  // yaml-cpp does).
  YAML::NodeType::value Type() const;
  std::string Scalar() const;
  // this[key] and this[i] as yaml-cpp's const operator[] gives them.
  Node ByKey(const char* key, std::string path) const;
  Node ByIndex(size_t i, std::string path) const;
  void RequireBareScalar(const std::string& expected) const;

  YAML::Node node_;                         // when tree_ is null
  std::shared_ptr<const PlainTree> tree_;  // else this node is tree_->at(index_)
  uint32_t index_ = 0;
  std::string path_;
  NonFinite non_finite_;
};

inline std::string Describe(const Node& node) { return node.Describe(); }

// The top-level `format` key must be `expected`.
void CheckFormat(const Node& root, const char* expected);

// A whole file through the input guard (estimation/io/input_guard.h); a
// missing, unreadable, non-regular, too large or empty file is a ParseError
// on the file.
std::string ReadText(const std::string& path, InputKind kind = InputKind::kDataset);
// Parses YAML, or JSON when `path` ends in .json (the message says which),
// after the event pass described above; a syntax error or a duplicate key
// names its line and column.
YAML::Node ParseText(const std::string& text, const std::string& path);
// The top-level node of `text`: a plain tree's where the text is in the
// plain subset (plain_yaml.h), else ParseText's.
Node ParseDocument(const std::string& text, const std::string& path, NonFinite non_finite = NonFinite::kNotAllowed);
// ParseDocument(ReadText(path, kind), path) (key path "").
Node LoadFile(const std::string& path, NonFinite non_finite = NonFinite::kNotAllowed,
              InputKind kind = InputKind::kDataset);

// Runs `body`, turning every failure into a Status "FILE: KEY: reason".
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
    return message("", "YAML error: " + PrintableValue(e.msg, 200));
  } catch (const std::bad_alloc&) {
    return message("", "out of memory");
  } catch (const std::exception& e) {
    return message("", std::string("error: ") + PrintableValue(e.what(), 200));
  } catch (...) {
    return message("", "unexpected error");
  }
}

}  // namespace activecal::yaml

#endif  // ACTIVECAL_ESTIMATION_IO_YAML_READER_H_
