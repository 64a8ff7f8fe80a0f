#include "estimation/io/yaml_reader.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <optional>
#include <sstream>
#include <system_error>

#include <unordered_map>
#include <vector>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include "estimation/io/strict_number.h"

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

std::string Printable(const std::string& value) { return PrintableValue(value); }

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

Node::Node(std::shared_ptr<const PlainTree> tree, uint32_t index, std::string path, NonFinite non_finite)
    : tree_(std::move(tree)), index_(index), path_(std::move(path)), non_finite_(non_finite) {}

YAML::Node Node::yaml() const { return tree_ ? ToYamlCpp(*tree_, index_) : node_; }

YAML::NodeType::value Node::Type() const {
  if (!tree_) return node_.Type();
  switch (tree_->at(index_).kind) {
    case PlainNode::Kind::kNull:
      return YAML::NodeType::Null;
    case PlainNode::Kind::kScalar:
      return YAML::NodeType::Scalar;
    case PlainNode::Kind::kSequence:
      return YAML::NodeType::Sequence;
    case PlainNode::Kind::kMap:
      return YAML::NodeType::Map;
  }
  return YAML::NodeType::Undefined;
}

std::string Node::Scalar() const {
  if (!tree_) return node_.Scalar();
  // yaml-cpp's Scalar() of a collection or null is empty.
  return tree_->at(index_).kind == PlainNode::Kind::kScalar ? std::string(tree_->Scalar(index_)) : std::string();
}

size_t Node::size() const {
  if (!tree_) return node_.size();
  const PlainNode& n = tree_->at(index_);
  if (n.kind == PlainNode::Kind::kSequence) return n.size;
  if (n.kind == PlainNode::Kind::kMap) return n.size / 2;
  return 0;
}

std::string Node::Describe() const {
  switch (Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      return "'" + Printable(Scalar()) + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
  }
  return "something else";
}

namespace {

// What yaml-cpp's const operator[] gives for a key a node does not have: a
// node that is not there, whose use throws YAML::InvalidNode naming the key.
template <typename Key>
YAML::Node Missing(const Key& key) {
  const YAML::Node empty(YAML::NodeType::Map);
  return empty[key];
}

}  // namespace

Node Node::ByKey(const char* key, std::string path) const {
  if (!tree_) return Child(node_[key], std::move(path));
  const PlainNode& n = tree_->at(index_);
  switch (n.kind) {
    case PlainNode::Kind::kMap:
      if (const std::optional<uint32_t> child = tree_->Find(index_, key)) {
        return Node(tree_, *child, std::move(path), non_finite_);
      }
      return Child(Missing(key), std::move(path));
    case PlainNode::Kind::kNull:
    case PlainNode::Kind::kSequence:
      return Child(Missing(key), std::move(path));
    case PlainNode::Kind::kScalar:
      break;
  }
  // yaml-cpp throws here (BadSubscript): let it.
  const YAML::Node converted = yaml();
  return Child(converted[key], std::move(path));
}

Node Node::ByIndex(size_t i, std::string path) const {
  if (!tree_) return Child(node_[i], std::move(path));
  const PlainNode& n = tree_->at(index_);
  switch (n.kind) {
    case PlainNode::Kind::kSequence:
      if (i < n.size) return Node(tree_, tree_->Child(index_, i), std::move(path), non_finite_);
      return Child(Missing(i), std::move(path));
    case PlainNode::Kind::kNull:
      return Child(Missing(i), std::move(path));
    case PlainNode::Kind::kScalar:  // yaml-cpp throws (BadSubscript)
    case PlainNode::Kind::kMap:     // yaml-cpp looks for a key that reads as i
      break;
  }
  const YAML::Node converted = yaml();
  return Child(converted[i], std::move(path));
}

void Node::RequireMap() const {
  if (IsMap()) return;
  if (path_.empty()) Fail("", "expected a mapping at the top level, got " + Describe());
  Fail(path_, "expected a mapping, got " + Describe());
}

void Node::RequireSequence() const {
  if (!IsSequence()) Fail(path_, "expected a list, got " + Describe());
}

void Node::RequireLength(size_t n, const std::string& expected) const {
  if (!IsSequence()) Fail(path_, expected + ", got " + Describe());
  if (size() != n) Fail(path_, expected + ", got " + std::to_string(size()));
}

Node Node::Required(const char* key) const {
  RequireMap();
  Node child = ByKey(key, Join(path_, key));
  if (!child) Fail(child.path(), "missing required key");
  return child;
}

Node Node::Optional(const char* key) const { return ByKey(key, Join(path_, key)); }

bool Node::Has(const char* key) const {
  if (!*this || !IsMap()) return false;
  const Node child = ByKey(key, "");
  return child && !child.IsNull();
}

std::vector<std::string> Node::Keys() const {
  std::vector<std::string> out;
  if (!*this || !IsMap()) return out;
  if (!tree_) {
    for (const auto& kv : node_) out.push_back(kv.first.IsScalar() ? kv.first.Scalar() : std::string("?"));
    return out;
  }
  const PlainNode& n = tree_->at(index_);
  for (uint32_t k = 0; k + 1 < n.size; k += 2) out.emplace_back(tree_->Scalar(tree_->Child(index_, k)));
  return out;
}

void Node::RefuseUnknownKeys(std::initializer_list<const char*> known) const {
  for (const std::string& key : Keys()) {
    bool found = false;
    for (const char* k : known) found = found || key == k;
    if (found) continue;
    std::string names;
    for (const char* k : known) names += (names.empty() ? "" : ", ") + std::string(k);
    Fail(Join(path_, Printable(key)), "unknown key (known: " + names + ")");
  }
}

Node Node::OptionalList(const char* key) const {
  const Node list = Optional(key);
  if (list && !list.IsNull()) list.RequireSequence();
  return list;
}

size_t Node::ListSize() const { return (*this && IsSequence()) ? size() : 0; }

size_t Node::Size() const {
  RequireSequence();
  return size();
}

Node Node::operator[](size_t i) const { return ByIndex(i, Index(path_, i)); }

// ---------------------------------------------------------------------------
// Scalars.

// A number, an integer or a boolean is a bare scalar: a quoted one ("0.5" in
// JSON or YAML) is a string (datasets/FORMAT.md, Conventions: Numbers), and
// so is one with an explicit tag (!!str 5; yaml-cpp gives plain scalars the
// tag "?" and quoted ones "!"; a plain tree has no tags).
void Node::RequireBareScalar(const std::string& expected) const {
  if (Type() != YAML::NodeType::Scalar) Fail(path_, expected + ", got " + Describe());
  if (tree_) {
    if (tree_->at(index_).quoted) Fail(path_, expected + ", got the string " + Describe());
    return;
  }
  if (node_.Tag() == "!") Fail(path_, expected + ", got the string " + Describe());
  if (node_.Tag() != "?" && !node_.Tag().empty()) {
    Fail(path_, expected + ", got " + Describe() + " tagged " + Printable(node_.Tag()));
  }
}

double Node::Number() const {
  RequireBareScalar("expected a number");
  double v = 0.0;
  const NumberSyntax syntax = ParseDecimalNumber(Scalar(), &v);
  switch (syntax) {
    case NumberSyntax::kOk:
      return v;
    case NumberSyntax::kNaN:
    case NumberSyntax::kInf:
      if (non_finite_ == NonFinite::kMustBeFinite) Fail(path_, "must be finite, got " + Describe());
      Fail(path_, syntax == NumberSyntax::kNaN ? "NaN is not allowed (every number must be finite)"
                                               : "Inf is not allowed (every number must be finite)");
    case NumberSyntax::kOutOfRange:
      Fail(path_, "number out of range of a double: " + Describe());
    case NumberSyntax::kLeadingZero:
      Fail(path_, NumberSyntaxMessage(syntax, Scalar(), "number"));
    case NumberSyntax::kNotANumber:
      break;
  }
  Fail(path_, "not a number: " + Describe());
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
  RequireBareScalar("expected an integer");
  int64_t v = 0;
  const NumberSyntax syntax = ParseDecimalInteger(Scalar(), &v);
  if (syntax == NumberSyntax::kLeadingZero) Fail(path_, NumberSyntaxMessage(syntax, Scalar(), "integer"));
  if (syntax == NumberSyntax::kOutOfRange || (syntax == NumberSyntax::kOk && (v < INT32_MIN || v > INT32_MAX))) {
    Fail(path_, "integer out of range: " + Describe());
  }
  if (syntax != NumberSyntax::kOk) Fail(path_, "not an integer: " + Describe());
  return static_cast<int>(v);
}

bool Node::Bool() const {
  RequireBareScalar("expected true or false");
  const std::string s = Scalar();
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  Fail(path_, "expected true or false, got " + Describe());
}

std::string Node::String() const {
  if (Type() != YAML::NodeType::Scalar) Fail(path_, "expected a string, got " + Describe());
  return Scalar();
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
  if (!IsSequence()) Fail(path_, expected + ", got " + Describe());
  if (size() != 3) Fail(path_, expected + ", got " + Plural(size(), "row"));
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
  if (!IsSequence()) Fail(path_, "expected [x, y, theta], got " + Describe());
  const Eigen::VectorXd v = Numbers(3, "x, y, theta");
  return Pose2d{v[0], v[1], v[2]};
}

int Node::Distortion(std::array<double, 5>* out) const {
  if (!IsSequence() || (size() != 2 && size() != 5)) {
    Fail(path_, "expected 2 numbers (k1, k2) or 5 (k1, k2, p1, p2, k3), got " +
                    (IsSequence() ? std::to_string(size()) : Describe()));
  }
  out->fill(0.0);
  for (size_t i = 0; i < size(); ++i) (*out)[i] = (*this)[i].Number();
  return static_cast<int>(size());
}

// ---------------------------------------------------------------------------
// Files.

void CheckFormat(const Node& root, const char* expected) {
  const std::string format = root.Required("format").String();
  if (format != expected) {
    Fail("format", "expected '" + std::string(expected) + "', got '" + Printable(format) + "'");
  }
}

std::string ReadText(const std::string& path, InputKind kind) {
  StatusOr<std::string> text = ReadInputFile(path, kind);
  if (!text.ok()) Fail("", text.message());
  if (text->find_first_not_of(" \t\r\n") == std::string::npos) Fail("", "file is empty");
  return std::move(*text);
}

namespace {

// Files at least this large are parsed on two threads (ParseText).
constexpr size_t kParallelParseBytes = 64 * 1024;

// The event pass before the tree is built (see the header): duplicate keys,
// documents, nodes and alias expansion. Each collection is a frame holding
// its key path and, for a mapping, the keys seen so far.
class StructureCheck : public YAML::EventHandler {
 public:
  StructureCheck(bool json, const std::string& text) : json_(json), text_(text) {}

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1) {
      Fail("", "holds more than one YAML document (a second one starts at line " +
                   std::to_string(mark.line + 1) + "); give one");
    }
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { Leaf(mark, anchor, "~"); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto it = expanded_.find(anchor);
    const size_t size = it == expanded_.end() ? 1 : it->second;
    alias_nodes_ += size;
    if (alias_nodes_ > limits::kMaxAliasNodes) {
      Fail("", "aliases expand to more than " + std::to_string(limits::kMaxAliasNodes) +
                   " nodes (at line " + std::to_string(mark.line + 1) +
                   "; datasets/FORMAT.md, Limits): write the values out, or fewer");
    }
    Count(mark, size);
    // An alias used as a key is not a name that can be compared.
    Value(mark, nullptr);
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                const std::string& value) override {
    CheckClosed(mark);
    Leaf(mark, anchor, value);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    Open(mark, anchor, false);
  }
  void OnSequenceEnd() override { Close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    Open(mark, anchor, true);
  }
  void OnMapEnd() override { Close(); }

  // The top-level mapping's keys in order, and the length of each of its
  // values that is a list (for LoadSplit's result to be checked against).
  const std::vector<std::string>& top_keys() const { return top_keys_; }
  const std::unordered_map<std::string, size_t>& top_list_sizes() const { return top_list_sizes_; }

 private:
  struct Frame {
    bool map = false;
    std::string path;
    size_t index = 0;              // sequences: the next item's index
    bool expect_key = true;        // mappings: the next node is a key
    std::string key;               // mappings: the current key ("" when not a name)
    std::unordered_map<std::string, int> lines;  // mappings: key -> line (1-based)
    YAML::anchor_t anchor = YAML::NullAnchor;
    size_t first_node = 0;         // nodes_ before this collection began
  };

  void Count(const YAML::Mark& mark, size_t n) {
    nodes_ += n;
    if (nodes_ > limits::kMaxYamlNodes) {
      Fail("", std::string("more than ") + std::to_string(limits::kMaxYamlNodes) + " " + (json_ ? "JSON" : "YAML") +
                   " nodes (at line " + std::to_string(mark.line + 1) + "; datasets/FORMAT.md, Limits)");
    }
  }

  // The key path of the node about to start, and the key bookkeeping of
  // its parent mapping. `scalar` is the node's text when it is a scalar.
  std::string Value(const YAML::Mark& mark, const std::string* scalar) {
    if (frames_.empty()) return "";
    Frame& f = frames_.back();
    if (!f.map) return Index(f.path, f.index++);
    if (f.expect_key) {
      f.expect_key = false;
      f.key = scalar ? *scalar : "";
      if (frames_.size() == 1) top_keys_.push_back(scalar ? *scalar : "?");
      if (scalar) {
        const auto [it, inserted] = f.lines.emplace(*scalar, mark.line + 1);
        if (!inserted) {
          Fail(Join(f.path, Printable(*scalar)), "duplicate key (at lines " + std::to_string(it->second) +
                                                     " and " + std::to_string(mark.line + 1) +
                                                     "); give each key once");
        }
      }
      return "";  // a key, not a value
    }
    f.expect_key = true;
    return Join(f.path, f.key.empty() ? "?" : Printable(f.key));
  }

  void Leaf(const YAML::Mark& mark, YAML::anchor_t anchor, const std::string& value) {
    Count(mark, 1);
    Value(mark, &value);
    if (anchor != YAML::NullAnchor) expanded_[anchor] = 1;
  }

  void Open(const YAML::Mark& mark, YAML::anchor_t anchor, bool map) {
    Count(mark, 1);
    Frame f;
    f.map = map;
    f.path = Value(mark, nullptr);
    f.anchor = anchor;
    f.first_node = nodes_ - 1;
    frames_.push_back(std::move(f));
  }

  void Close() {
    if (frames_.empty()) return;
    const Frame& f = frames_.back();
    if (frames_.size() == 2 && !f.map && frames_[0].map) top_list_sizes_[frames_[0].key] = f.index;
    if (f.anchor != YAML::NullAnchor) expanded_[f.anchor] = nodes_ - f.first_node;
    frames_.pop_back();
  }

  bool json_;
  const std::string& text_;

  // yaml-cpp ends a quoted scalar whose closing quote is missing at the end
  // of the stream, taking the rest of the file into one string (a file with
  // `name: "corridor` then read as having no camera key). A scalar that
  // starts with a quote must close it.
  void CheckClosed(const YAML::Mark& mark) const {
    if (mark.pos < 0 || static_cast<size_t>(mark.pos) >= text_.size()) return;
    const char q = text_[static_cast<size_t>(mark.pos)];
    if (q != '"' && q != '\'') return;
    for (size_t i = static_cast<size_t>(mark.pos) + 1; i < text_.size(); ++i) {
      const char c = text_[i];
      if (q == '"' && c == '\\') {
        ++i;
      } else if (c == q) {
        if (q == '\'' && i + 1 < text_.size() && text_[i + 1] == '\'') {
          ++i;
          continue;
        }
        return;
      }
    }
    Fail("", "malformed " + std::string(json_ ? "JSON" : "YAML") + " at line " + std::to_string(mark.line + 1) +
                 ", column " + std::to_string(mark.column + 1) + ": a quoted string is never closed (its closing " +
                 (q == '"' ? "\"" : "'") + " is missing)");
  }
  int documents_ = 0;
  size_t nodes_ = 0, alias_nodes_ = 0;
  std::vector<Frame> frames_;
  std::unordered_map<YAML::anchor_t, size_t> expanded_;  // anchor -> nodes it expands to
  std::vector<std::string> top_keys_;
  std::unordered_map<std::string, size_t> top_list_sizes_;
};

// Files at least this large whose bulk is one top-level block list are
// built in two halves on two threads (LoadSplit).
constexpr size_t kSplitParseBytes = 256 * 1024;

// A line of the text: [begin, end), end at its newline (or the text's end).
struct Line {
  size_t begin = 0, end = 0;
};

std::vector<Line> Lines(const std::string& text) {
  std::vector<Line> out;
  for (size_t b = 0; b < text.size();) {
    const size_t e = std::min(text.find('\n', b), text.size());
    out.push_back({b, e});
    b = e + 1;
  }
  return out;
}

size_t IndentOf(const std::string& text, const Line& l) {
  size_t i = l.begin;
  while (i < l.end && text[i] == ' ') ++i;
  return i - l.begin;
}

bool BlankOrComment(const std::string& text, const Line& l) {
  const size_t i = l.begin + IndentOf(text, l);
  return i == l.end || text[i] == '#';
}

// "- ..." or "-" at column `indent`.
bool ItemAt(const std::string& text, const Line& l, size_t indent) {
  const size_t i = l.begin + indent;
  return IndentOf(text, l) == indent && i < l.end && text[i] == '-' && (i + 1 == l.end || text[i + 1] == ' ');
}

// "name:" alone at column 0 (a comment may follow): the name, else "".
std::string KeyAlone(const std::string& text, const Line& l) {
  size_t i = l.begin;
  while (i < l.end && (std::isalnum(static_cast<unsigned char>(text[i])) || text[i] == '_')) ++i;
  if (i == l.begin || i >= l.end || text[i] != ':') return "";
  const std::string name = text.substr(l.begin, i - l.begin);
  for (++i; i < l.end && text[i] == ' ';) ++i;
  return i == l.end || text[i] == '#' ? name : "";
}

// A plain block-style document whose largest part is one top-level list
// (a dataset's observations) built as three documents, the list's two
// halves on two threads: the text before and after the list (the key's
// value left empty), then the halves' items appended in order. Nullopt
// where the text is not so simple (anchors, aliases, tags, directives,
// complex keys, tabs, carriage returns, document markers, no such list) or
// a part does not parse as expected: the caller then loads the whole text.
// What it builds is checked against the event pass (ParseText) before use.
struct SplitTree {
  YAML::Node root;
  std::string key;  // the list's
};

std::optional<SplitTree> LoadSplit(const std::string& text) {
  if (text.find_first_of("&*!%\t\r") != std::string::npos) return std::nullopt;
  const std::vector<Line> lines = Lines(text);
  for (const Line& l : lines) {
    const size_t i = l.begin + IndentOf(text, l);
    if (i < l.end && text[i] == '?') return std::nullopt;
    if (text.compare(l.begin, 3, "---") == 0 || text.compare(l.begin, 3, "...") == 0) return std::nullopt;
  }
  // The top-level block list spanning the most bytes: items from line
  // first_item to line end (exclusive), each starting "- " at `indent`.
  std::string key;
  size_t best_bytes = 0, first_item = 0, end = 0;
  std::vector<size_t> items;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string name = KeyAlone(text, lines[i]);
    if (name.empty()) continue;
    size_t j = i + 1;
    while (j < lines.size() && BlankOrComment(text, lines[j])) ++j;
    if (j == lines.size()) break;
    const size_t indent = IndentOf(text, lines[j]);
    if (!ItemAt(text, lines[j], indent)) continue;
    std::vector<size_t> starts;
    size_t k = j;
    for (; k < lines.size(); ++k) {
      if (BlankOrComment(text, lines[k])) continue;
      const size_t ind = IndentOf(text, lines[k]);
      if (ind < indent) break;
      if (ind == indent) {
        if (!ItemAt(text, lines[k], indent)) {
          if (indent == 0) break;  // the next top-level key
          return std::nullopt;     // not a plain block list
        }
        starts.push_back(k);
      }
    }
    const size_t bytes = (k < lines.size() ? lines[k].begin : text.size()) - lines[j].begin;
    if (bytes > best_bytes && starts.size() >= 2) {
      best_bytes = bytes;
      key = name;
      first_item = j;
      end = k;
      items = starts;
    }
    i = k - 1;
  }
  if (key.empty() || best_bytes < text.size() / 2) return std::nullopt;
  const size_t list_begin = lines[first_item].begin;
  const size_t list_end = end < lines.size() ? lines[end].begin : text.size();
  // The second half starts at the item nearest the list's middle byte.
  size_t middle = items[1];
  for (size_t s : items) {
    if (s == items.front()) continue;
    if (lines[s].begin <= list_begin + (list_end - list_begin) / 2) middle = s;
  }
  const size_t half = lines[middle].begin;
  const std::string head = text.substr(0, list_begin) + text.substr(list_end);
  std::future<YAML::Node> second;
  try {
    second = std::async(std::launch::async, [&text, half, list_end] {
      return YAML::Load(text.substr(half, list_end - half));
    });
  } catch (const std::system_error&) {
    return std::nullopt;
  }
  try {
    YAML::Node first = YAML::Load(text.substr(list_begin, half - list_begin));
    YAML::Node root = YAML::Load(head);
    YAML::Node rest = second.get();
    const YAML::Node& read = root;
    if (!root.IsMap() || !first.IsSequence() || !rest.IsSequence() || !read[key] || !read[key].IsNull()) {
      return std::nullopt;
    }
    YAML::Node list(YAML::NodeType::Sequence);
    for (const YAML::Node& item : first) list.push_back(item);
    for (const YAML::Node& item : rest) list.push_back(item);
    root[key] = list;
    return SplitTree{root, key};
  } catch (...) {
    if (second.valid()) second.wait();
    return std::nullopt;
  }
}

// A large file's tree: LoadSplit's where it applies (key set), else the
// whole text's (key empty).
SplitTree LoadLarge(const std::string& text) {
  if (std::optional<SplitTree> split = LoadSplit(text)) return std::move(*split);
  return SplitTree{YAML::Load(text), ""};
}

// LoadLarge's tree where it was not split or agrees with the event pass
// `check` (the same top-level keys, the list as long), else the whole
// text's.
YAML::Node Checked(const std::string& text, SplitTree tree, const StructureCheck& check) {
  if (tree.key.empty()) return tree.root;
  std::vector<std::string> keys;
  for (const auto& kv : tree.root) keys.push_back(kv.first.Scalar());
  const auto size = check.top_list_sizes().find(tree.key);
  if (keys == check.top_keys() && size != check.top_list_sizes().end() &&
      size->second == tree.root[tree.key].size()) {
    return tree.root;
  }
  return YAML::Load(text);
}

}  // namespace

YAML::Node ParseText(const std::string& text, const std::string& path) {
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  const std::string kind = json ? "JSON" : "YAML";
  StructureCheck check(json, text);
  const auto check_structure = [&text, &check] {
    std::istringstream in(text);
    YAML::Parser parser(in);
    while (parser.HandleNextDocument(check)) {
    }
  };
  try {
    // A large file's tree is built beside its event pass (a 28-view,
    // 400-corner dataset: 0.1 s beside 0.25 s, one after the other before),
    // and used only when the pass accepts the file. Building it first is
    // safe: yaml-cpp's tree shares aliases instead of expanding them, refuses
    // deep nesting and keeps a repeated key's first value, so its time and
    // memory are bounded by the file's size (input_guard.h's limit).
    // A very large one's tree is built in halves (LoadSplit), checked
    // against the pass.
    std::future<SplitTree> tree;
    if (text.size() >= kParallelParseBytes) {
      const bool split = text.size() >= kSplitParseBytes && !json;
      try {
        tree = std::async(std::launch::async, [&text, split] {
          return split ? LoadLarge(text) : SplitTree{YAML::Load(text), ""};
        });
      } catch (const std::system_error&) {
        // No thread to be had: one after the other.
      }
    }
    try {
      check_structure();
    } catch (...) {
      if (tree.valid()) tree.wait();  // it reads `text`; its result or failure is not wanted
      throw;
    }
    return tree.valid() ? Checked(text, tree.get(), check) : YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    Fail("", "malformed " + kind + " at line " + std::to_string(e.mark.line + 1) + ": nested too deeply");
  } catch (const YAML::Exception& e) {
    std::string where;
    if (!e.mark.is_null()) {
      where = " at line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1);
    }
    Fail("", "malformed " + kind + where + ": " + PrintableValue(e.msg, 200));
  }
}

Node ParseDocument(const std::string& text, const std::string& path, NonFinite non_finite) {
  std::optional<PlainTree> tree = ParsePlain(text);  // a copy: the tree keeps its text
  if (tree) return Node(std::make_shared<const PlainTree>(std::move(*tree)), 0, "", non_finite);
  return Node(ParseText(text, path), "", non_finite);
}

Node LoadFile(const std::string& path, NonFinite non_finite, InputKind kind) {
  return ParseDocument(ReadText(path, kind), path, non_finite);
}

}  // namespace activecal::yaml
