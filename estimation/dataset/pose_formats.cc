#include "estimation/dataset/pose_formats.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <exception>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/io/input_guard.h"
#include "estimation/io/yaml_reader.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

std::string Short(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

double Radians(double a, bool degrees) { return degrees ? a * M_PI / 180.0 : a; }

Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// A strict number: the whole token, finite.
bool ParseNumber(const std::string& token, double* v) {
  if (token.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size() && errno != ERANGE && std::isfinite(*v);
}

// Tokens of one line: separators are blanks, commas and semicolons;
// brackets (as printed matrices and lists have) are dropped.
std::vector<std::string> Tokens(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ' ' || c == '\t' || c == ',' || c == ';' || c == '\r' || c == '[' || c == ']' || c == '(' ||
        c == ')') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

bool IsComment(const std::string& line) {
  const size_t i = line.find_first_not_of(" \t");
  if (i == std::string::npos) return true;  // blank
  return line[i] == '#' || line[i] == '%' || line.compare(i, 2, "//") == 0;
}

// Through the input guard (input_guard.h): a regular file within the pose
// file limit, its text normalised (byte-order mark, CR line breaks).
StatusOr<std::string> ReadWholeFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return Status::Error(path + ": is a folder, not a pose file");
  StatusOr<std::string> text = ReadInputFile(path, InputKind::kPoseFile);
  if (!text.ok()) return Status::Error(path + ": " + text.message());
  if (text->find_first_not_of(" \t\r\n") == std::string::npos) return Status::Error(path + ": file is empty");
  return text;
}

// A pose file's YAML (or JSON) tree through the project's reader (the event
// pass: a duplicate key refused, never its first value kept; aliases and
// nodes bounded before anything is expanded; one document); nullopt where
// the text is no YAML at all (plain numbers, read below as such).
StatusOr<std::optional<YAML::Node>> StructuredYaml(const std::string& text, const std::string& path) {
  try {
    return std::optional<YAML::Node>(yaml::ParseText(text, path));
  } catch (const yaml::ParseError& e) {
    if (e.key.empty() && e.reason.rfind("malformed", 0) == 0) return std::optional<YAML::Node>();
    return Status::Error(path + ": " + (e.key.empty() ? "" : e.key + ": ") + e.reason);
  }
}

bool LooksLikeFileStorage(const std::string& text) {
  return text.rfind("%YAML:1.0", 0) == 0 || text.rfind("%YAML 1.0", 0) == 0 ||
         text.find("!!opencv-matrix") != std::string::npos || text.find("<opencv_storage>") != std::string::npos;
}

// Re-orthonormalisation notices, one line per file rather than per pose.
struct Repairs {
  int count = 0;
  std::string first;  // "where: what"
  void Note(const std::string& warning, const std::string& where) {
    if (warning.empty()) return;
    if (count++ == 0) first = where + ": " + warning;
  }
  std::string Line(const std::string&) const {
    return std::to_string(count) + (count == 1 ? " pose's rotation" : " poses' rotations") +
           " re-orthonormalised (not orthonormal to 1e-6, within 1e-3), the first at " + first;
  }
};

// geometry_msgs-like {x, y, z} and {x, y, z, w} mappings.
bool HasKeys(const YAML::Node& n, std::initializer_list<const char*> keys) {
  if (!n.IsMap()) return false;
  for (const char* k : keys)
    if (!n[k]) return false;
  return true;
}

StatusOr<double> YamlNumber(const YAML::Node& n, const std::string& where) {
  double v = 0.0;
  if (!n.IsScalar() || n.Tag() == "!" || !ParseNumber(n.Scalar(), &v)) {
    return Status::Error(where + ": expected a finite number");
  }
  return v;
}

// Every number of a (nested) YAML list, in order.
Status FlattenNumbers(const YAML::Node& n, const std::string& where, std::vector<double>* out) {
  if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i) {
      if (Status s = FlattenNumbers(n[i], where, out); !s.ok()) return s;
    }
    return Status::Ok();
  }
  auto v = YamlNumber(n, where);
  if (!v.ok()) return v.status();
  out->push_back(*v);
  return Status::Ok();
}

StatusOr<Rigid3d> NamedQuaternionPose(const YAML::Node& xyz, const YAML::Node& quat, bool quat_keys_prefixed,
                                      const PoseConvention& c, const std::string& where, std::string* warning) {
  double t[3], q[4];
  const char* tk[3] = {"x", "y", "z"};
  const char* qk[4] = {"w", "x", "y", "z"};
  const char* qpk[4] = {"qw", "qx", "qy", "qz"};
  for (int i = 0; i < 3; ++i) {
    auto v = YamlNumber(xyz[tk[i]], where + ": " + tk[i]);
    if (!v.ok()) return v.status();
    t[i] = *v * c.metres_per_unit;
  }
  for (int i = 0; i < 4; ++i) {
    const char* key = quat_keys_prefixed ? qpk[i] : qk[i];
    auto v = YamlNumber(quat[key], where + ": " + key);
    if (!v.ok()) return v.status();
    q[i] = *v;
  }
  auto rotation = CheckedQuaternion(Eigen::Vector4d(q[0], q[1], q[2], q[3]), warning);
  if (!rotation.ok()) return Status::Error(where + ": " + rotation.message());
  return Rigid3d(*rotation, Eigen::Vector3d(t[0], t[1], t[2]));
}

// A pose from a YAML/JSON node (named fields, ViSP's data list, the
// contract's pose, or a list of numbers in the convention's format).
StatusOr<Rigid3d> PoseFromYaml(const YAML::Node& n, const PoseConvention& c, const std::string& where,
                               std::string* warning, int depth = 0);

// The keys of a mapping, for messages ("a, b, c").
std::string KeyList(const YAML::Node& n) {
  std::string out;
  for (auto it = n.begin(); it != n.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    out += (out.empty() ? "" : ", ") + PrintableValue(it->first.Scalar());
  }
  return out;
}

// Whether every number of a (nested) list is one, and how many.
size_t CountNumbers(const YAML::Node& n) {
  if (n.IsSequence()) {
    size_t total = 0;
    for (size_t i = 0; i < n.size(); ++i) {
      const size_t k = CountNumbers(n[i]);
      if (k == 0) return 0;
      total += k;
    }
    return total;
  }
  double v = 0.0;
  return n.IsScalar() && n.Tag() != "!" && ParseNumber(n.Scalar(), &v) ? 1 : 0;
}

// The pose under the convention's key (a dotted path), or an error naming
// the keys there are.
StatusOr<Rigid3d> PoseUnderKey(const YAML::Node& n, const PoseConvention& c, const std::string& where,
                               std::string* warning) {
  YAML::Node at = n;
  std::string path;
  size_t start = 0;
  while (start <= c.key.size()) {
    const size_t dot = c.key.find('.', start);
    const std::string part = c.key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    const YAML::Node& here = at;  // const: a lookup never inserts
    if (!here.IsMap() || !here[part]) {
      return Status::Error(where + ": no key '" + PrintableValue(path.empty() ? part : path + "." + part) +
                           "' (--pose_key; " + (at.IsMap() ? "keys here: " + KeyList(at) : "not a mapping") + ")");
    }
    at.reset(here[part]);  // rebinds (operator= would write into the tree)
    path += (path.empty() ? "" : ".") + part;
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  PoseConvention inner = c;
  inner.key.clear();
  return PoseFromYaml(at, inner, where + ": " + c.key, warning, 2);
}

// A mapping of a tool's own keys: the one key holding a 4 x 4 matrix (16
// numbers, flat or 4 rows), or lists of a position and an orientation
// beside each other (ee_position, ee_orientation) when the format says the
// orientation's kind and order. nullopt when there is neither.
std::optional<StatusOr<Rigid3d>> PoseAmongKeys(const YAML::Node& n, const PoseConvention& c, const std::string& where,
                                               std::string* warning) {
  if (!n.IsMap()) return std::nullopt;
  std::vector<std::string> matrices;
  std::string position, orientation;
  const auto has = [](std::string k, const char* word) {
    for (char& ch : k) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return k.find(word) != std::string::npos;
  };
  for (auto it = n.begin(); it != n.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    const std::string key = it->first.Scalar();
    const size_t count = CountNumbers(it->second);
    if (!it->second.IsSequence() || count == 0) continue;
    if (count == 16) matrices.push_back(key);
    if (count == 3 && (has(key, "position") || has(key, "translation"))) position = key;
    if ((count == 3 || count == 4) && (has(key, "orientation") || has(key, "quaternion") || has(key, "rotation")))
      orientation = key;
  }
  if (matrices.size() > 1) {
    std::string names;
    for (const std::string& m : matrices) names += (names.empty() ? "" : ", ") + PrintableValue(m);
    return StatusOr<Rigid3d>(Status::Error(where + ": " + std::to_string(matrices.size()) +
                                           " keys hold a 4 x 4 matrix (" + names +
                                           "): name the robot's pose with --pose_key"));
  }
  if (matrices.size() == 1) {
    PoseConvention keyed = c;
    keyed.key = matrices.front();
    return PoseUnderKey(n, keyed, where, warning);
  }
  if (!position.empty() && !orientation.empty()) {
    const size_t k = CountNumbers(n[orientation]);
    const bool quaternion = k == 4;
    if (!c.format || PoseFormatSize(*c.format) != static_cast<int>(3 + k) ||
        (quaternion != (*c.format == PoseFormat::kXyzQuatXyzw || *c.format == PoseFormat::kXyzQuatWxyz))) {
      return StatusOr<Rigid3d>(Status::Error(
          where + ": '" + PrintableValue(position) + "' and '" + PrintableValue(orientation) + "' (" +
          std::to_string(k) + " numbers) found: say what the orientation is with --pose_format (" +
          (quaternion ? "xyz_quat_xyzw or xyz_quat_wxyz" : "xyz_rotvec or xyz_rpy") + ")"));
    }
    std::vector<double> numbers;
    if (Status s = FlattenNumbers(n[position], where + ": " + position, &numbers); !s.ok()) return StatusOr<Rigid3d>(s);
    if (Status s = FlattenNumbers(n[orientation], where + ": " + orientation, &numbers); !s.ok())
      return StatusOr<Rigid3d>(s);
    auto pose = PoseFromNumbers(numbers, c, warning);
    if (!pose.ok()) return StatusOr<Rigid3d>(Status::Error(where + ": " + position + ", " + orientation + ": " +
                                                           pose.message()));
    return pose;
  }
  return std::nullopt;
}

StatusOr<Rigid3d> PoseFromYaml(const YAML::Node& n, const PoseConvention& c, const std::string& where,
                               std::string* warning, int depth) {
  if (!c.key.empty() && depth == 0) return PoseUnderKey(n, c, where, warning);
  if (HasKeys(n, {"x", "y", "z", "qx", "qy", "qz", "qw"})) {
    return NamedQuaternionPose(n, n, true, c, where, warning);
  }
  if (HasKeys(n, {"position", "orientation"}) && HasKeys(n["position"], {"x", "y", "z"}) &&
      HasKeys(n["orientation"], {"x", "y", "z", "w"})) {
    return NamedQuaternionPose(n["position"], n["orientation"], false, c, where, warning);
  }
  if (HasKeys(n, {"translation", "rotation"}) && HasKeys(n["translation"], {"x", "y", "z"}) &&
      HasKeys(n["rotation"], {"x", "y", "z", "w"})) {
    return NamedQuaternionPose(n["translation"], n["rotation"], false, c, where, warning);
  }
  if (HasKeys(n, {"translation", "rotation"}) && n["rotation"].IsSequence()) {
    // The dataset contract's {rotation: 3 rows, translation: [x, y, z]}.
    std::vector<double> r, t;
    if (Status s = FlattenNumbers(n["rotation"], where + ": rotation", &r); !s.ok()) return s;
    if (Status s = FlattenNumbers(n["translation"], where + ": translation", &t); !s.ok()) return s;
    if (r.size() != 9 || t.size() != 3) {
      return Status::Error(where + ": expected rotation as 3 rows of 3 numbers and translation as 3 numbers");
    }
    Eigen::Matrix3d m;
    for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = r[i];
    auto rotation = CheckedRotation(m, warning);
    if (!rotation.ok()) return Status::Error(where + ": rotation: " + rotation.message());
    return Rigid3d(*rotation, Eigen::Vector3d(t[0], t[1], t[2]) * c.metres_per_unit);
  }
  if (n.IsMap() && depth < 2) {
    for (const char* key : {"pose", "transform", "transformation"}) {
      if (n[key]) return PoseFromYaml(n[key], c, where, warning, depth + 1);
    }
  }
  std::vector<double> numbers;
  if (n.IsMap() && n["data"]) {
    // ViSP's vpPoseVector / vpHomogeneousMatrix (rows, cols, data) and
    // OpenCV-like {rows, cols, data}.
    if (Status s = FlattenNumbers(n["data"], where + ": data", &numbers); !s.ok()) return s;
  } else if (n.IsSequence()) {
    if (Status s = FlattenNumbers(n, where, &numbers); !s.ok()) return s;
  } else {
    if (depth < 2) {
      if (auto among = PoseAmongKeys(n, c, where, warning)) return *among;
    }
    return Status::Error(where + ": no pose found (expected x, y, z with qx, qy, qz, qw; position and "
                                 "orientation; translation and rotation; data: [...]; a list of numbers; or one key "
                                 "holding a 4 x 4 matrix, or --pose_key" +
                         (n.IsMap() ? "; its keys: " + KeyList(n) : std::string()) + ")");
  }
  if (!c.format && (numbers.size() == 16 || numbers.size() == 12)) {
    // 16 (or 12) numbers are a 4 x 4 (3 x 4) matrix in no other format.
    PoseConvention matrix = c;
    matrix.format = PoseFormat::kMatrix4x4;
    auto pose = PoseFromNumbers(numbers, matrix, warning);
    if (!pose.ok()) return Status::Error(where + ": " + pose.message());
    return pose;
  }
  if (!c.format) {
    return Status::Error(where + ": the pose is " + std::to_string(numbers.size()) +
                         " plain numbers: give --pose_format (" + kPoseFormatNames + ")");
  }
  auto pose = PoseFromNumbers(numbers, c, warning);
  if (!pose.ok()) return Status::Error(where + ": " + pose.message());
  return pose;
}

// Lines of numbers (see the header comment for the layouts).
StatusOr<PoseList> PosesFromText(const std::string& text, const std::string& path, const PoseConvention& c) {
  struct Line {
    int number;
    std::vector<double> values;
  };
  std::vector<Line> lines;
  std::vector<std::string> header;
  std::istringstream in(text);
  std::string raw;
  int line_number = 0;
  while (std::getline(in, raw)) {
    ++line_number;
    if (IsComment(raw)) continue;
    const std::vector<std::string> tokens = Tokens(raw);
    if (tokens.empty()) continue;
    Line line{line_number, {}};
    std::string bad;
    for (const std::string& t : tokens) {
      double v = 0.0;
      if (ParseNumber(t, &v)) {
        line.values.push_back(v);
      } else if (bad.empty()) {
        bad = t;
      }
    }
    if (!bad.empty()) {
      // A first line with no number at all names the columns.
      if (lines.empty() && header.empty() && line.values.empty()) {
        header = tokens;
        continue;
      }
      return Status::Error(path + ":" + std::to_string(line_number) + ": '" + bad.substr(0, 40) +
                           "' is not a finite number");
    }
    lines.push_back(std::move(line));
  }
  if (lines.empty()) return Status::Error(path + ": no numbers found");
  if (!c.format) {
    return Status::Error(path + ": the poses are plain numbers: give --pose_format (" +
                         std::string(kPoseFormatNames) + ")");
  }
  const int n = PoseFormatSize(*c.format);
  const std::string fields = PoseFormatFields(*c.format);
  // A header that names the quaternion's components must agree with the
  // order the format says (the common xyzw / wxyz mix-up).
  if (!header.empty() && (*c.format == PoseFormat::kXyzQuatXyzw || *c.format == PoseFormat::kXyzQuatWxyz)) {
    for (size_t i = 0; i < header.size(); ++i) {
      std::string h = header[i];
      for (char& ch : h) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      if (h != "qw" && h != "w" && h != "rw") continue;
      const size_t from_end = header.size() - i;
      const bool says_wxyz = from_end == 4, says_xyzw = from_end == 1;
      if ((says_wxyz && *c.format == PoseFormat::kXyzQuatXyzw) ||
          (says_xyzw && *c.format == PoseFormat::kXyzQuatWxyz)) {
        return Status::Error(path + ": the header names the quaternion " +
                             std::string(says_wxyz ? "w, x, y, z" : "x, y, z, w") + " but --pose_format=" +
                             PoseFormatName(*c.format) + " says the other order: give --pose_format=" +
                             (says_wxyz ? "xyz_quat_wxyz" : "xyz_quat_xyzw"));
      }
    }
  }
  PoseList list;
  Repairs repairs;
  const auto add = [&](const std::vector<double>& values, const std::string& where) -> Status {
    std::string warning;
    auto pose = PoseFromNumbers(values, c, &warning);
    if (!pose.ok()) return Status::Error(where + ": " + pose.message());
    repairs.Note(warning, where);
    list.poses.push_back(WrittenPose{*pose, where});
    return Status::Ok();
  };
  const auto per_line = [&](size_t k) {
    for (const Line& l : lines) {
      const int size = static_cast<int>(l.values.size());
      if (size != static_cast<int>(k) && !(k == 16 && size == 12)) return false;
    }
    return true;
  };
  if (per_line(n)) {
    list.layout = "one pose per line (" + fields + ")";
    for (const Line& l : lines) {
      if (Status s = add(l.values, path + ":" + std::to_string(l.number)); !s.ok()) return s;
    }
  } else if (per_line(n + 1)) {
    // A leading index or time stamp column, when it only increases.
    bool increasing = true;
    for (size_t i = 1; i < lines.size(); ++i) increasing = increasing && lines[i].values[0] > lines[i - 1].values[0];
    if (!increasing || lines.size() < 2) {
      return Status::Error(path + ":" + std::to_string(lines[0].number) + ": expected " + std::to_string(n) +
                           " numbers per line (" + fields + ", --pose_format=" + PoseFormatName(*c.format) +
                           "), got " + std::to_string(n + 1));
    }
    list.layout = "one pose per line after an index or time stamp column (" + fields + ")";
    list.warnings.push_back(path + ": every line has " + std::to_string(n + 1) + " numbers and the first column only increases: read as an index or time stamp and dropped");
    for (const Line& l : lines) {
      std::vector<double> v(l.values.begin() + 1, l.values.end());
      if (Status s = add(v, path + ":" + std::to_string(l.number)); !s.ok()) return s;
    }
  } else {
    // All numbers in a row, optionally after their count (Tabb's
    // robot_cali.txt: the count, then 4x4 matrices over four lines each).
    std::vector<double> all;
    for (const Line& l : lines)
      for (double v : l.values) all.push_back(v);
    size_t first = 0;
    const size_t total = all.size();
    if (total % n != 0 && (total - 1) % n == 0 && all[0] == static_cast<double>((total - 1) / n)) first = 1;
    if ((total - first) % n != 0) {
      // Name the first line whose length is off.
      for (const Line& l : lines) {
        if (static_cast<int>(l.values.size()) != n) {
          return Status::Error(path + ":" + std::to_string(l.number) + ": expected " + std::to_string(n) +
                               " numbers per pose (" + fields + ", --pose_format=" + PoseFormatName(*c.format) +
                               "), got " + std::to_string(l.values.size()) + " on this line and " +
                               std::to_string(total) + " in the file, which is not a multiple of " +
                               std::to_string(n));
        }
      }
    }
    list.layout = std::string("numbers in a row, ") + std::to_string(n) + " per pose (" + fields + ")" +
                  (first ? ", after their count" : "");
    for (size_t k = first, index = 0; k + n <= total; k += n, ++index) {
      std::vector<double> v(all.begin() + static_cast<long>(k), all.begin() + static_cast<long>(k + n));
      if (Status s = add(v, path + ": pose " + std::to_string(index)); !s.ok()) return s;
    }
  }
  if (repairs.count > 0) list.warnings.push_back(repairs.Line(path));
  return list;
}

// Matrices of an OpenCV FileStorage file, in file order (top-level entries
// and the items of top-level lists). OpenCV's parser reads only the XML.
StatusOr<std::vector<std::pair<std::string, cv::Mat>>> FileStorageMatrices(const std::string& path) {
  std::vector<std::pair<std::string, cv::Mat>> out;
  // The bytes through the input guard, their nesting bounded, then parsed
  // from memory (FileStorage itself would open any path, and recurses per
  // level).
  StatusOr<std::string> text = ReadWholeFile(path);
  if (!text.ok()) return text.status();
  if (Status ok = CheckFileStorageText(*text); !ok.ok()) return Status::Error(path + ": " + ok.message());
  const size_t first = text->find_first_not_of(" \t\n");
  if (first != std::string::npos && (*text)[first] != '<') {
    // YAML and JSON FileStorage through the project's YAML reader, not
    // OpenCV's parser (which loops forever on some text yaml-cpp reads:
    // pose_file_fuzzer): a matrix is {rows, cols, data} (its !!opencv-matrix
    // tag or JSON type_id aside), at the top level or in a top-level list.
    YAML::Node root;
    try {
      root = yaml::ParseText(FileStorageYamlBody(*text), path);
    } catch (const yaml::ParseError& e) {
      return Status::Error(path + ": " + (e.key.empty() ? "" : e.key + ": ") + e.reason);
    }
    const auto take = [&](const YAML::Node& node, const std::string& name) -> Status {
      if (!node.IsMap() || !node["rows"] || !node["cols"] || !node["data"]) return Status::Ok();
      double r = 0.0, c = 0.0;
      if (!node["rows"].IsScalar() || !node["cols"].IsScalar() || !ParseNumber(node["rows"].Scalar(), &r) ||
          !ParseNumber(node["cols"].Scalar(), &c) || r != std::floor(r) || c != std::floor(c) || r < 1 || c < 1 ||
          r * c > 64) {
        return Status::Error(path + ": " + name + ": rows and cols must be whole numbers of a matrix of at most 64 "
                                                  "elements (a pose is 4 x 4)");
      }
      std::vector<double> v;
      if (Status st = FlattenNumbers(node["data"], path + ": " + name + ": data", &v); !st.ok()) return st;
      if (v.size() != static_cast<size_t>(r * c))
        return Status::Error(path + ": " + name + ": data holds " + std::to_string(v.size()) + " numbers, rows x cols " +
                             std::to_string(static_cast<int>(r * c)));
      cv::Mat m(static_cast<int>(r), static_cast<int>(c), CV_64F);
      for (size_t i = 0; i < v.size(); ++i) m.at<double>(static_cast<int>(i / c), static_cast<int>(i) % static_cast<int>(c)) = v[i];
      out.emplace_back(name, m);
      return Status::Ok();
    };
    if (!root.IsMap()) return Status::Error(path + ": expected a mapping of matrices at the top level");
    for (auto it = root.begin(); it != root.end(); ++it) {
      if (!it->first.IsScalar()) continue;
      const std::string name = it->first.Scalar();
      const YAML::Node node = it->second;
      if (node.IsSequence()) {
        for (size_t i = 0; i < node.size(); ++i) {
          if (Status st = take(node[i], name + "[" + std::to_string(i) + "]"); !st.ok()) return st;
        }
      } else if (Status st = take(node, name); !st.ok()) {
        return st;
      }
    }
    return out;
  }
  try {
    cv::FileStorage fs(*text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) return Status::Error(path + ": cannot be read as an OpenCV FileStorage file");
    const cv::FileNode root = fs.root();
    const auto take = [&](const cv::FileNode& node, const std::string& name) {
      // Poses are 4 x 4 (or 3 x 4) at most: 64 elements bounds any matrix read.
      if (!node.isMap() || node["data"].empty() || !SmallFileStorageMatrix(node, 64)) return;
      cv::Mat m;
      node >> m;
      if (!m.empty()) {
        cv::Mat d;
        m.convertTo(d, CV_64F);
        out.emplace_back(name, d);
      }
    };
    for (cv::FileNodeIterator it = root.begin(); it != root.end(); ++it) {
      const cv::FileNode node = *it;
      const std::string name = node.name();
      if (node.isSeq()) {
        int i = 0;
        for (cv::FileNodeIterator jt = node.begin(); jt != node.end(); ++jt, ++i) {
          take(*jt, name + "[" + std::to_string(i) + "]");
        }
      } else {
        take(node, name);
      }
    }
  } catch (const cv::Exception& e) {
    return Status::Error(path + ": not a readable OpenCV FileStorage file: " + e.msg);
  } catch (const std::exception& e) {
    // OpenCV's parser also throws the standard library's own (a
    // std::length_error on a malformed matrix, found by pose_file_fuzzer).
    return Status::Error(path + ": not a readable OpenCV FileStorage file (" + std::string(e.what()) + ")");
  }
  return out;
}

StatusOr<WrittenPose> PoseFromMatrix(const cv::Mat& m, const std::string& where, const PoseConvention& c,
                                     std::string* warning) {
  std::vector<double> v;
  for (int i = 0; i < m.rows; ++i)
    for (int j = 0; j < m.cols; ++j) v.push_back(m.at<double>(i, j));
  PoseConvention matrix = c;
  if ((m.rows == 4 && m.cols == 4) || (m.rows == 3 && m.cols == 4)) {
    matrix.format = PoseFormat::kMatrix4x4;
  } else if (!c.format || PoseFormatSize(*c.format) != static_cast<int>(v.size())) {
    return Status::Error(where + ": a " + std::to_string(m.rows) + "x" + std::to_string(m.cols) +
                         " matrix is not a pose (expected 4x4 or 3x4, or as many numbers as --pose_format "
                         "says)");
  }
  auto pose = PoseFromNumbers(v, matrix, warning);
  if (!pose.ok()) return Status::Error(where + ": " + pose.message());
  return WrittenPose{*pose, where};
}

// easy_handeye2's samples file (`name.samples`): robot and tracking
// transforms per sample; for calibration_type eye_in_hand the robot one is
// base_from_effector, for eye_on_base effector_from_base.
StatusOr<PoseList> EasyHandeyeSamples(const YAML::Node& root, const std::string& path, const PoseConvention& c) {
  PoseList list;
  list.layout = "easy_handeye2 samples (robot transforms)";
  const YAML::Node params = root["parameters"];
  if (params && params.IsMap()) {
    std::string type;
    if (params["calibration_type"] && params["calibration_type"].IsScalar()) type = params["calibration_type"].Scalar();
    std::optional<bool> eye_on_hand;
    if (type == "eye_in_hand") eye_on_hand = true;
    if (type == "eye_on_base") eye_on_hand = false;
    if (!eye_on_hand && params["eye_on_hand"] && params["eye_on_hand"].IsScalar()) {
      const std::string v = params["eye_on_hand"].Scalar();
      if (v == "true" || v == "True") eye_on_hand = true;
      if (v == "false" || v == "False") eye_on_hand = false;
    }
    if (eye_on_hand) {
      list.facts.setup = *eye_on_hand ? HandEyeSetup::kEyeInHand : HandEyeSetup::kEyeToHand;
      list.facts.direction = *eye_on_hand ? PoseDirection::kBaseFromHand : PoseDirection::kHandFromBase;
    }
    FrameNames frames;
    bool any = false;
    const auto name = [&](const char* key, std::string* out) {
      if (params[key] && params[key].IsScalar() && !params[key].Scalar().empty()) {
        *out = params[key].Scalar();
        any = true;
      }
    };
    name("robot_base_frame", &frames.base);
    name("robot_effector_frame", &frames.hand);
    name("tracking_base_frame", &frames.camera);
    name("tracking_marker_frame", &frames.landmark);
    if (any) list.facts.frames = frames;
  }
  const YAML::Node samples = root["samples"];
  if (!samples.IsSequence()) return Status::Error(path + ": samples: expected a list");
  Repairs repairs;
  for (size_t i = 0; i < samples.size(); ++i) {
    const std::string where = path + ": samples[" + std::to_string(i) + "].robot";
    const YAML::Node robot = samples[i]["robot"];
    if (!robot) return Status::Error(where + ": missing");
    std::string warning;
    auto pose = PoseFromYaml(robot, c, where, &warning);
    if (!pose.ok()) return pose.status();
    repairs.Note(warning, where);
    list.poses.push_back(WrittenPose{*pose, where});
  }
  if (list.poses.empty()) return Status::Error(path + ": samples: the list is empty");
  if (repairs.count > 0) list.warnings.push_back(repairs.Line(path));
  return list;
}

Rigid3d Transposed(const Rigid3d& p) {
  return Rigid3d(Eigen::Matrix3d(p.RotationMatrix().transpose()), p.translation);
}

StatusOr<PoseList> ReadPoseListAsWritten(const std::string& path, const PoseConvention& convention);

}  // namespace

const char* PoseFormatName(PoseFormat format) {
  switch (format) {
    case PoseFormat::kMatrix4x4:
      return "matrix4x4";
    case PoseFormat::kXyzQuatXyzw:
      return "xyz_quat_xyzw";
    case PoseFormat::kXyzQuatWxyz:
      return "xyz_quat_wxyz";
    case PoseFormat::kXyzRotvec:
      return "xyz_rotvec";
    case PoseFormat::kXyzRpy:
      return "xyz_rpy";
  }
  return "?";
}

StatusOr<PoseFormat> ParsePoseFormat(const std::string& name) {
  for (PoseFormat f : {PoseFormat::kMatrix4x4, PoseFormat::kXyzQuatXyzw, PoseFormat::kXyzQuatWxyz,
                       PoseFormat::kXyzRotvec, PoseFormat::kXyzRpy}) {
    if (name == PoseFormatName(f)) return f;
  }
  return Status::Error("unknown pose format '" + name + "' (known: " + kPoseFormatNames + ")");
}

int PoseFormatSize(PoseFormat format) {
  switch (format) {
    case PoseFormat::kMatrix4x4:
      return 16;
    case PoseFormat::kXyzQuatXyzw:
    case PoseFormat::kXyzQuatWxyz:
      return 7;
    case PoseFormat::kXyzRotvec:
    case PoseFormat::kXyzRpy:
      return 6;
  }
  return 0;
}

std::string PoseFormatFields(PoseFormat format) {
  switch (format) {
    case PoseFormat::kMatrix4x4:
      return "a 4x4 matrix row by row";
    case PoseFormat::kXyzQuatXyzw:
      return "x y z qx qy qz qw";
    case PoseFormat::kXyzQuatWxyz:
      return "x y z qw qx qy qz";
    case PoseFormat::kXyzRotvec:
      return "x y z rx ry rz";
    case PoseFormat::kXyzRpy:
      return "x y z and three angles";
  }
  return "";
}

const char* RpyOrderName(RpyOrder order) {
  switch (order) {
    case RpyOrder::kRollPitchYaw:
      return "rpy";
    case RpyOrder::kYawPitchRoll:
      return "ypr";
    case RpyOrder::kXyzIntrinsic:
      return "xyz_intrinsic";
  }
  return "?";
}

StatusOr<RpyOrder> ParseRpyOrder(const std::string& name) {
  for (RpyOrder o : {RpyOrder::kRollPitchYaw, RpyOrder::kYawPitchRoll, RpyOrder::kXyzIntrinsic}) {
    if (name == RpyOrderName(o)) return o;
  }
  return Status::Error("unknown angle order '" + name +
                       "' (known: rpy = roll pitch yaw with R = Rz(yaw) Ry(pitch) Rx(roll); ypr = the same R, yaw "
                       "first, as KUKA's A B C; xyz_intrinsic = R = Rx(a) Ry(b) Rz(c))");
}

const char* PoseDirectionName(PoseDirection direction) {
  return direction == PoseDirection::kBaseFromHand ? "base_from_hand" : "hand_from_base";
}

StatusOr<PoseDirection> ParsePoseDirection(const std::string& name) {
  if (name == "base_from_hand") return PoseDirection::kBaseFromHand;
  if (name == "hand_from_base") return PoseDirection::kHandFromBase;
  return Status::Error("expected base_from_hand (the hand's pose in the base frame, what most controllers "
                       "report) or hand_from_base, got '" + name + "'");
}

StatusOr<HandEyeSetup> ParseHandEyeSetup(const std::string& name) {
  if (name == "eye_in_hand") return HandEyeSetup::kEyeInHand;
  if (name == "eye_to_hand") return HandEyeSetup::kEyeToHand;
  return Status::Error("expected eye_in_hand (the camera on the hand, the target fixed) or eye_to_hand (the "
                       "camera fixed, the target on the hand), got '" + name + "'");
}

Status PoseConvention::Validate() const {
  if (!(metres_per_unit > 0.0) || !std::isfinite(metres_per_unit)) {
    return Status::Error("metres_per_unit must be positive, got " + Short(metres_per_unit));
  }
  return Status::Ok();
}

StatusOr<Eigen::Matrix3d> CheckedRotation(const Eigen::Matrix3d& r, std::string* warning) {
  if (!r.allFinite()) return Status::Error("rotation is not finite");
  const double error = OrthonormalityError(r);
  if (error <= kRotationExactTolerance) return r;
  if (error <= kRotationNearTolerance) {
    if (warning != nullptr) {
      *warning = "rotation not orthonormal to 1e-6 (deviation " + Short(error) + "), re-orthonormalised";
    }
    return ProjectToRotation(r);
  }
  if (r.determinant() < 0.0 && OrthonormalityError(-r) <= kRotationNearTolerance) {
    return Status::Error("rotation is a reflection (det -1): a left-handed frame or a sign lost");
  }
  return Status::Error("rotation not orthonormal to 1e-3 (largest |R^T R - I| or |det R - 1| is " + Short(error) +
                       "): not a rotation matrix; is the format right (row by row, a 4x4 matrix)?");
}

StatusOr<Eigen::Quaterniond> CheckedQuaternion(const Eigen::Vector4d& wxyz, std::string* warning) {
  if (!wxyz.allFinite()) return Status::Error("quaternion is not finite");
  const double norm = wxyz.norm();
  const double error = std::abs(norm - 1.0);
  if (error > kRotationNearTolerance) {
    return Status::Error("quaternion norm " + Short(norm) +
                         " is not 1 (to 1e-3): not a unit quaternion; are the fields in the order the format says?");
  }
  if (error > kRotationExactTolerance && warning != nullptr) {
    *warning = "quaternion norm " + Short(norm) + " not 1 to 1e-6, normalised";
  }
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized();
}

Eigen::Matrix3d RotationFromAngles(const Eigen::Vector3d& a, RpyOrder order) {
  switch (order) {
    case RpyOrder::kRollPitchYaw:
      return Rz(a[2]) * Ry(a[1]) * Rx(a[0]);
    case RpyOrder::kYawPitchRoll:
      return Rz(a[0]) * Ry(a[1]) * Rx(a[2]);
    case RpyOrder::kXyzIntrinsic:
      return Rx(a[0]) * Ry(a[1]) * Rz(a[2]);
  }
  return Eigen::Matrix3d::Identity();
}

Eigen::Vector3d RotationToAngles(const Eigen::Matrix3d& r, RpyOrder order) {
  if (order == RpyOrder::kXyzIntrinsic) {
    // R = Rx(a) Ry(b) Rz(c): the first row is (cb cc, -cb sc, sb).
    const double c = std::atan2(-r(0, 1), r(0, 0));
    const Eigen::Matrix3d without_c = r * Rz(-c);
    const double b = std::atan2(without_c(0, 2), without_c(0, 0));
    // Rx(a) Ry(b): rows (cb, 0, sb), (sa sb, ca, -sa cb), (-ca sb, sa, ca cb).
    const double a = std::atan2(without_c(2, 1), without_c(1, 1));
    return Eigen::Vector3d(a, b, c);
  }
  // R = Rz(yaw) Ry(pitch) Rx(roll), yaw taken out first so that the angles
  // reproduce R to rounding near pitch = +-90 degrees too.
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  const Eigen::Matrix3d without_yaw = Rz(-yaw) * r;
  const double pitch = std::atan2(-without_yaw(2, 0), without_yaw(0, 0));
  const double roll = std::atan2(-without_yaw(1, 2), without_yaw(1, 1));
  return order == RpyOrder::kRollPitchYaw ? Eigen::Vector3d(roll, pitch, yaw) : Eigen::Vector3d(yaw, pitch, roll);
}

StatusOr<Rigid3d> PoseFromNumbers(const std::vector<double>& v, const PoseConvention& c, std::string* warning) {
  if (Status s = c.Validate(); !s.ok()) return s;
  if (!c.format) return Status::Error("no pose format given");
  const PoseFormat format = *c.format;
  const int n = PoseFormatSize(format);
  const bool three_by_four = format == PoseFormat::kMatrix4x4 && v.size() == 12;
  if (format == PoseFormat::kMatrix4x4 && c.column_major && (v.size() == 16 || three_by_four)) {
    // Column by column: element (i, j) is number rows * j + i.
    const size_t rows = v.size() / 4;
    std::vector<double> by_row(v.size());
    for (size_t i = 0; i < rows; ++i)
      for (size_t j = 0; j < 4; ++j) by_row[4 * i + j] = v[rows * j + i];
    PoseConvention row_major = c;
    row_major.column_major = false;
    return PoseFromNumbers(by_row, row_major, warning);
  }
  if (static_cast<int>(v.size()) != n && !three_by_four) {
    return Status::Error("expected " + std::to_string(n) + " numbers (" + PoseFormatFields(format) +
                         ", --pose_format=" + PoseFormatName(format) + "), got " + std::to_string(v.size()));
  }
  for (double x : v) {
    if (!std::isfinite(x)) return Status::Error("a number is not finite");
  }
  switch (format) {
    case PoseFormat::kMatrix4x4: {
      Eigen::Matrix3d r;
      Eigen::Vector3d t;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) r(i, j) = v[4 * i + j];
        t[i] = v[4 * i + 3];
      }
      if (!three_by_four) {
        const double bottom = std::abs(v[12]) + std::abs(v[13]) + std::abs(v[14]) + std::abs(v[15] - 1.0);
        if (bottom > 1e-6) {
          const bool transposed = std::abs(v[3]) + std::abs(v[7]) + std::abs(v[11]) + std::abs(v[15] - 1.0) <= 1e-6;
          return Status::Error(std::string("the last row of the 4x4 matrix is not 0 0 0 1") +
                               (transposed ? " but the last column is: the matrix is written column by column "
                                             "(--matrix_order=column_major reads it)"
                                           : ""));
        }
      }
      // The nearest rotation even within 1e-6, as a matrix's quaternion is
      // not the nearest one when the matrix is off by rounding.
      auto rotation = CheckedRotation(r, warning);
      if (!rotation.ok()) return rotation.status();
      return Rigid3d(ProjectToRotation(*rotation), t * c.metres_per_unit);
    }
    case PoseFormat::kXyzQuatXyzw:
    case PoseFormat::kXyzQuatWxyz: {
      const Eigen::Vector4d wxyz = format == PoseFormat::kXyzQuatXyzw ? Eigen::Vector4d(v[6], v[3], v[4], v[5])
                                                                      : Eigen::Vector4d(v[3], v[4], v[5], v[6]);
      auto q = CheckedQuaternion(wxyz, warning);
      if (!q.ok()) return q.status();
      return Rigid3d(*q, Eigen::Vector3d(v[0], v[1], v[2]) * c.metres_per_unit);
    }
    case PoseFormat::kXyzRotvec: {
      const Eigen::Vector3d w(Radians(v[3], c.degrees), Radians(v[4], c.degrees), Radians(v[5], c.degrees));
      return Rigid3d::FromAngleAxis(w, Eigen::Vector3d(v[0], v[1], v[2]) * c.metres_per_unit);
    }
    case PoseFormat::kXyzRpy: {
      const Eigen::Vector3d a(Radians(v[3], c.degrees), Radians(v[4], c.degrees), Radians(v[5], c.degrees));
      return Rigid3d(RotationFromAngles(a, c.rpy_order), Eigen::Vector3d(v[0], v[1], v[2]) * c.metres_per_unit);
    }
  }
  return Status::Error("unknown pose format");
}

std::string FileStorageYamlBody(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return std::string();
  std::string body = text.substr(first);
  if (body.rfind("%YAML", 0) == 0) {
    const size_t eol = body.find('\n');
    body = eol == std::string::npos ? std::string() : body.substr(eol + 1);
  }
  return body;
}

Status CheckFileStorageText(const std::string& text) {
  if (Status nesting = CheckNesting(text); !nesting.ok()) return nesting;
  if (Status nul = CheckNoNulBytes(text); !nul.ok()) return nul;
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return Status::Ok();
  if (text[first] != '<') {
    // YAML (or JSON): only what a strict YAML reader accepts, OpenCV's
    // "%YAML:1.0" directive line set aside (its parser loops forever on some
    // malformed YAML: pose_file_fuzzer).
    try {
      (void)yaml::ParseText(FileStorageYamlBody(text), text[first] == '{' ? "filestorage.json" : "filestorage.yml");
    } catch (const yaml::ParseError& e) {
      return Status::Error((e.key.empty() ? "" : e.key + ": ") + e.reason);
    }
    return Status::Ok();
  }
  size_t body = first;
  if (text.compare(first, 5, "<?xml") == 0) {
    const size_t end = text.find("?>", first);
    const std::string declaration = end == std::string::npos ? "" : text.substr(first, end - first);
    if (end == std::string::npos ||
        (declaration.find("version=\"") == std::string::npos && declaration.find("version='") == std::string::npos)) {
      return Status::Error("an XML declaration that is not complete (<?xml version=\"1.0\"?>)");
    }
    body = text.find_first_not_of(" \t\r\n", end + 2);
  }
  if (body == std::string::npos || text.compare(body, 16, "<opencv_storage>") != 0 ||
      text.find("</opencv_storage>", body) == std::string::npos) {
    return Status::Error("XML that is not an OpenCV FileStorage document (<opencv_storage> ... </opencv_storage>)");
  }
  return Status::Ok();
}

bool SmallFileStorageMatrix(const cv::FileNode& node, int max_elements) {
  if (!node.isMap()) return false;
  const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
  if (!rows.isInt() || !cols.isInt() || !data.isSeq()) return false;
  const int r = static_cast<int>(rows), c = static_cast<int>(cols);
  if (r < 1 || c < 1 || r > max_elements || c > max_elements || r * c > max_elements) return false;
  return data.size() == static_cast<size_t>(r) * static_cast<size_t>(c);
}

StatusOr<PoseList> ReadPoseList(const std::string& path, const PoseConvention& convention) {
  auto list = ReadPoseListAsWritten(path, convention);
  if (list.ok() && convention.transpose_rotations) {
    for (WrittenPose& p : list->poses) p.pose = Transposed(p.pose);
  }
  return list;
}

namespace {

std::string Lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

// What a file's own rot_type says: the pose format (and the angles' order).
StatusOr<PoseFormat> StatedRotation(const std::string& stated, RpyOrder* order) {
  const std::string s = Lower(stated);
  const auto has = [&s](const char* w) { return s.find(w) != std::string::npos; };
  if (has("matrix") || has("homogeneous")) return PoseFormat::kMatrix4x4;
  if (has("vector") || has("rotvec") || has("axis")) return PoseFormat::kXyzRotvec;
  if (has("quat")) {
    if (has("wxyz")) return PoseFormat::kXyzQuatWxyz;
    if (has("xyzw")) return PoseFormat::kXyzQuatXyzw;
    return Status::Error("'" + PrintableValue(stated) + "' does not say the quaternion's order (--pose_format="
                         "xyz_quat_xyzw or xyz_quat_wxyz)");
  }
  if (has("rpy") || has("roll")) {
    *order = RpyOrder::kRollPitchYaw;
    return PoseFormat::kXyzRpy;
  }
  if (has("ypr") || has("zyx") || has("yaw")) {
    *order = RpyOrder::kYawPitchRoll;
    return PoseFormat::kXyzRpy;
  }
  if (has("xyz") && has("intrinsic")) {
    *order = RpyOrder::kXyzIntrinsic;
    return PoseFormat::kXyzRpy;
  }
  if (has("xyz") && has("extrinsic")) {
    *order = RpyOrder::kRollPitchYaw;
    return PoseFormat::kXyzRpy;
  }
  return Status::Error("'" + PrintableValue(stated) +
                       "' is not a rotation kind read here (rotation vector, quaternion wxyz / xyzw, rpy, ypr, xyz "
                       "intrinsic, matrix)");
}

// A list that states its own conventions: pose1 ... poseN (any one prefix
// and a number; lists of numbers or matrices) beside num_of_poses, rot_type,
// distance_unit and angle_unit, as an OpenCV FileStorage or plain YAML file
// (a robot vendor's hand-eye sample format). The file's statements are
// used; one that contradicts what the user stated is an error. nullopt when
// the file is not laid out so.
std::optional<StatusOr<PoseList>> SelfDescribedPoses(const std::string& text, const std::string& path,
                                                     const PoseConvention& given) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || text[first] == '<') return std::nullopt;
  YAML::Node root;
  try {
    root = yaml::ParseText(FileStorageYamlBody(text), path);
  } catch (const yaml::ParseError&) {
    return std::nullopt;  // the other readers name what is wrong
  }
  if (!root.IsMap()) return std::nullopt;
  struct Numbered {
    long number;
    std::string key;
  };
  std::map<std::string, std::vector<Numbered>> groups;  // by lower-case prefix
  // yaml-cpp's default node is a defined null: absence is kept apart
  // (emplace: a Node's operator= would write into the tree).
  std::optional<YAML::Node> rot, distance, angle, count;
  bool plain_lists = false;
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    const std::string key = it->first.Scalar(), lower = Lower(key);
    if (lower == "rot_type" || lower == "rotation_type" || lower == "rotation") rot.emplace(it->second);
    if (lower == "distance_unit" || lower == "translation_unit" || lower == "length_unit" || lower == "unit")
      distance.emplace(it->second);
    if (lower == "angle_unit") angle.emplace(it->second);
    if (lower == "num_of_poses" || lower == "num_poses" || lower == "pose_count" || lower == "count") count.emplace(it->second);
    size_t digits = key.size();
    while (digits > 0 && std::isdigit(static_cast<unsigned char>(key[digits - 1]))) --digits;
    if (digits == 0 || digits == key.size() || key.size() - digits > 9) continue;
    const YAML::Node v = it->second;
    if (!v.IsSequence() && !(v.IsMap() && v["data"])) continue;
    if (v.IsSequence()) plain_lists = true;
    groups[Lower(key.substr(0, digits))].push_back(Numbered{std::stol(key.substr(digits)), key});
  }
  const bool states = rot.has_value() || distance.has_value() || angle.has_value();
  if (groups.empty() || (!states && !plain_lists)) return std::nullopt;
  if (groups.size() > 1) {
    std::string names;
    for (const auto& [prefix, items] : groups) names += (names.empty() ? "" : ", ") + prefix + "N";
    return StatusOr<PoseList>(Status::Error(path + ": numbered keys of " + std::to_string(groups.size()) +
                                            " kinds (" + names + "): keep the poses' only"));
  }
  std::vector<Numbered> items = groups.begin()->second;
  std::sort(items.begin(), items.end(), [](const Numbered& a, const Numbered& b) { return a.number < b.number; });
  PoseConvention c = given;
  std::string stated;
  const auto scalar = [&path](const YAML::Node& n, const char* what) -> StatusOr<std::string> {
    if (!n.IsScalar()) return Status::Error(path + ": " + what + ": expected a word, got " + yaml::Describe(n));
    return n.Scalar();
  };
  if (rot) {
    auto word = scalar(*rot, "rot_type");
    if (!word.ok()) return StatusOr<PoseList>(word.status());
    RpyOrder order = c.rpy_order;
    auto format = StatedRotation(*word, &order);
    if (!format.ok()) return StatusOr<PoseList>(Status::Error(path + ": rot_type: " + format.message()));
    if (given.format && *given.format != *format)
      return StatusOr<PoseList>(Status::Error(path + ": rot_type: the file says '" + PrintableValue(*word) +
                                              "', --pose_format says " + PoseFormatName(*given.format)));
    c.format = *format;
    c.rpy_order = order;
    stated += "rot_type: " + *word;
  }
  // A unit the file states: its word's value, refused when unknown or when
  // the user stated another.
  struct UnitWord {
    const char* word;
    double value;
  };
  const auto unit = [&](const YAML::Node& n, const char* key, std::initializer_list<UnitWord> words, const char* known,
                        bool user_stated, double user_value, const char* flag) -> StatusOr<double> {
    auto word = scalar(n, key);
    if (!word.ok()) return word.status();
    const std::string u = Lower(*word);
    for (const UnitWord& w : words) {
      if (u != w.word) continue;
      if (user_stated && user_value != w.value)
        return Status::Error(path + ": " + key + ": the file says '" + PrintableValue(*word) + "', " + flag +
                             " says otherwise");
      stated += std::string(stated.empty() ? "" : ", ") + key + ": " + *word;
      return w.value;
    }
    return Status::Error(path + ": " + key + ": '" + PrintableValue(*word) + "' is not a unit read here (" + known + ")");
  };
  if (distance) {
    auto metres = unit(*distance, "distance_unit",
                       {{"m", 1.0}, {"meter", 1.0}, {"meters", 1.0}, {"metre", 1.0}, {"metres", 1.0},
                        {"cm", 1e-2}, {"centimeter", 1e-2}, {"centimeters", 1e-2}, {"centimetre", 1e-2},
                        {"centimetres", 1e-2}, {"mm", 1e-3}, {"millimeter", 1e-3}, {"millimeters", 1e-3},
                        {"millimetre", 1e-3}, {"millimetres", 1e-3}},
                       "m, cm, mm", given.units_stated, given.metres_per_unit, "--pose_units");
    if (!metres.ok()) return StatusOr<PoseList>(metres.status());
    c.metres_per_unit = *metres;
  }
  if (angle) {
    auto degrees = unit(*angle, "angle_unit",
                        {{"rad", 0.0}, {"radian", 0.0}, {"radians", 0.0}, {"deg", 1.0}, {"degree", 1.0},
                         {"degrees", 1.0}},
                        "radian, degree", given.angles_stated, given.degrees ? 1.0 : 0.0, "--pose_angle_units");
    if (!degrees.ok()) return StatusOr<PoseList>(degrees.status());
    c.degrees = *degrees == 1.0;
  }
  if (count) {
    double n = 0.0;
    if (!count->IsScalar() || !ParseNumber(count->Scalar(), &n) || n != static_cast<double>(items.size()))
      return StatusOr<PoseList>(Status::Error(path + ": num_of_poses says " + (count->IsScalar() ? count->Scalar() : "?") +
                                              ", the file has " + std::to_string(items.size()) + " numbered poses"));
  }
  PoseList list;
  list.layout = items.front().key + " ... " + items.back().key +
                (stated.empty() ? std::string() : ", as the file states (" + stated + ")");
  Repairs repairs;
  for (const Numbered& item : items) {
    const std::string where = path + ": " + item.key;
    const YAML::Node v = root[item.key];
    std::vector<double> numbers;
    if (Status st = FlattenNumbers(v.IsMap() ? v["data"] : v, where, &numbers); !st.ok()) return StatusOr<PoseList>(st);
    PoseConvention one = c;
    if (numbers.size() == 16 || numbers.size() == 12) one.format = PoseFormat::kMatrix4x4;
    if (!one.format)
      return StatusOr<PoseList>(Status::Error(where + ": " + std::to_string(numbers.size()) +
                                              " plain numbers and no rot_type: give --pose_format (" +
                                              kPoseFormatNames + ")"));
    std::string warning;
    auto pose = PoseFromNumbers(numbers, one, &warning);
    if (!pose.ok()) return StatusOr<PoseList>(Status::Error(where + ": " + pose.message()));
    repairs.Note(warning, where);
    list.poses.push_back(WrittenPose{*pose, where});
  }
  if (repairs.count > 0) list.warnings.push_back(repairs.Line(path));
  return StatusOr<PoseList>(std::move(list));
}

StatusOr<PoseList> ReadPoseListAsWritten(const std::string& path, const PoseConvention& convention) {
  if (Status s = convention.Validate(); !s.ok()) return s;
  auto text = ReadWholeFile(path);
  if (!text.ok()) return text.status();
  if (auto stated = SelfDescribedPoses(*text, path, convention)) return std::move(*stated);
  if (LooksLikeFileStorage(*text)) {
    auto matrices = FileStorageMatrices(path);
    if (!matrices.ok()) return matrices.status();
    if (matrices->empty()) return Status::Error(path + ": no matrices in this OpenCV FileStorage file");
    PoseList list;
    list.layout = "OpenCV FileStorage matrices";
    Repairs repairs;
    for (const auto& [name, m] : *matrices) {
      std::string warning;
      auto pose = PoseFromMatrix(m, path + ": " + name, convention, &warning);
      if (!pose.ok()) return pose.status();
      repairs.Note(warning, pose->where);
      list.poses.push_back(*pose);
    }
    if (repairs.count > 0) list.warnings.push_back(repairs.Line(path));
    return list;
  }
  auto parsed = StructuredYaml(*text, path);
  if (!parsed.ok()) return parsed.status();
  YAML::Node root;
  bool structured = false;
  if (*parsed) {
    root = **parsed;
    structured = root.IsMap() || root.IsSequence();  // else: lines of numbers
  }
  if (structured && root.IsMap() && root["samples"]) return EasyHandeyeSamples(root, path, convention);
  if (structured) {
    // A YAML/JSON list of poses: each item a pose as ReadPoseFile reads one,
    // or the whole file a list of lists of numbers.
    const YAML::Node items = root.IsMap() && root["poses"] ? root["poses"] : root;
    if (items.IsSequence() && items.size() > 0 && (items[0].IsMap() || items[0].IsSequence())) {
      PoseList list;
      list.layout = "a YAML/JSON list of poses";
      Repairs repairs;
      for (size_t i = 0; i < items.size(); ++i) {
        const std::string where = path + ": [" + std::to_string(i) + "]";
        std::string warning;
        auto pose = PoseFromYaml(items[i], convention, where, &warning);
        if (!pose.ok()) return pose.status();
        repairs.Note(warning, where);
        list.poses.push_back(WrittenPose{*pose, where});
      }
      if (repairs.count > 0) list.warnings.push_back(repairs.Line(path));
      return list;
    }
    if (root.IsMap()) {
      return Status::Error(path + ": a mapping with no list of poses (expected easy_handeye2's samples, a list "
                                  "under poses:, or one pose per line)");
    }
  }
  return PosesFromText(*text, path, convention);
}

StatusOr<WrittenPose> ReadPoseFileAsWritten(const std::string& path, const PoseConvention& convention,
                                            std::string* warning);

}  // namespace

namespace {

// Rows of numbers from lines (see ReadJointList), or an error naming the line.
StatusOr<std::vector<WrittenJoints>> JointRowsFromText(const std::string& text, const std::string& path, int count,
                                                       bool degrees) {
  std::vector<WrittenJoints> rows;
  std::istringstream in(text);
  std::string raw;
  int line_number = 0;
  bool header_seen = false;
  while (std::getline(in, raw)) {
    ++line_number;
    if (IsComment(raw)) continue;
    const std::vector<std::string> tokens = Tokens(raw);
    if (tokens.empty()) continue;
    std::vector<double> v;
    for (const std::string& t : tokens) {
      double x = 0.0;
      if (!ParseNumber(t, &x)) {
        if (rows.empty() && !header_seen && v.empty()) break;  // a header line
        return Status::Error(path + ":" + std::to_string(line_number) + ": '" + PrintableValue(t) +
                             "' is not a finite number");
      }
      v.push_back(x);
    }
    if (v.empty()) {
      header_seen = true;
      continue;
    }
    WrittenJoints w;
    w.where = path + ":" + std::to_string(line_number);
    w.q = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
    rows.push_back(std::move(w));
  }
  if (rows.empty()) return Status::Error(path + ": no joint angles found");
  // A leading column that only increases (an index, a time stamp) beside
  // `count` joints is dropped.
  bool index = true;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].q.size() != count + 1 || (i > 0 && !(rows[i].q[0] > rows[i - 1].q[0]))) index = false;
  }
  for (WrittenJoints& r : rows) {
    if (index) r.q = Eigen::VectorXd(r.q.tail(count));
    if (r.q.size() != count)
      return Status::Error(r.where + ": expected " + std::to_string(count) + " joint angles (the arm's joints), got " +
                           std::to_string(r.q.size()));
    if (degrees) r.q *= M_PI / 180.0;
  }
  return rows;
}

// A YAML/JSON list of numbers as one pose's joints.
StatusOr<WrittenJoints> JointsFromYaml(const YAML::Node& n, const std::string& where, int count, bool degrees) {
  std::vector<double> v;
  if (Status s = FlattenNumbers(n, where, &v); !s.ok()) return s;
  if (static_cast<int>(v.size()) != count)
    return Status::Error(where + ": expected " + std::to_string(count) + " joint angles (the arm's joints), got " +
                         std::to_string(v.size()));
  WrittenJoints w;
  w.where = where;
  w.q = Eigen::Map<const Eigen::VectorXd>(v.data(), count);
  if (degrees) w.q *= M_PI / 180.0;
  return w;
}

}  // namespace

StatusOr<std::vector<WrittenJoints>> ReadJointList(const std::string& path, int count, bool degrees) {
  auto text = ReadWholeFile(path);
  if (!text.ok()) return text.status();
  auto parsed = StructuredYaml(*text, path);
  if (!parsed.ok()) return parsed.status();
  if (*parsed && ((*parsed)->IsMap() || (*parsed)->IsSequence())) {
    const YAML::Node root = **parsed;
    const YAML::Node items = root.IsMap() && root["joints"] ? root["joints"] : root;
    if (!items.IsSequence() || items.size() == 0)
      return Status::Error(path + ": expected a list of joint rows (at the top or under joints:)");
    std::vector<WrittenJoints> rows;
    for (size_t i = 0; i < items.size(); ++i) {
      auto row = JointsFromYaml(items[i], path + ": [" + std::to_string(i) + "]", count, degrees);
      if (!row.ok()) return row.status();
      rows.push_back(std::move(*row));
    }
    return rows;
  }
  return JointRowsFromText(*text, path, count, degrees);
}

StatusOr<WrittenJoints> ReadJointFile(const std::string& path, int count, bool degrees, const std::string& key) {
  auto text = ReadWholeFile(path);
  if (!text.ok()) return text.status();
  auto parsed = StructuredYaml(*text, path);
  if (!parsed.ok()) return parsed.status();
  if (*parsed && (*parsed)->IsMap()) {
    const YAML::Node& root = **parsed;
    if (!key.empty()) {
      if (!root[key]) return Status::Error(path + ": no key '" + PrintableValue(key) + "' (keys: " + KeyList(root) + ")");
      return JointsFromYaml(root[key], path + ": " + key, count, degrees);
    }
    for (const char* k : {"joints", "joint_pose", "joint_positions", "joint_angles", "q", "position"}) {
      if (root[k]) return JointsFromYaml(root[k], path + ": " + k, count, degrees);
    }
    return Status::Error(path + ": no joint angles found (expected joints, joint_pose, joint_positions, "
                                "joint_angles, q or position, or --pose_key; its keys: " +
                         KeyList(root) + ")");
  }
  if (*parsed && (*parsed)->IsSequence()) return JointsFromYaml(**parsed, path, count, degrees);
  auto rows = JointRowsFromText(*text, path, count, degrees);
  if (!rows.ok()) return rows.status();
  if (rows->size() != 1) return Status::Error(path + ": expected one row of joint angles, got " + std::to_string(rows->size()));
  return rows->front();
}

StatusOr<WrittenPose> ReadPoseFile(const std::string& path, const PoseConvention& convention,
                                   std::string* warning) {
  auto pose = ReadPoseFileAsWritten(path, convention, warning);
  if (pose.ok() && convention.transpose_rotations) pose->pose = Transposed(pose->pose);
  return pose;
}

namespace {

StatusOr<WrittenPose> ReadPoseFileAsWritten(const std::string& path, const PoseConvention& convention,
                                   std::string* warning) {
  if (Status s = convention.Validate(); !s.ok()) return s;
  auto text = ReadWholeFile(path);
  if (!text.ok()) return text.status();
  if (LooksLikeFileStorage(*text)) {
    auto matrices = FileStorageMatrices(path);
    if (!matrices.ok()) return matrices.status();
    if (matrices->size() != 1) {
      return Status::Error(path + ": expected one matrix (a pose), got " + std::to_string(matrices->size()));
    }
    return PoseFromMatrix(matrices->front().second, path, convention, warning);
  }
  auto parsed = StructuredYaml(*text, path);
  if (!parsed.ok()) return parsed.status();
  if (*parsed && ((*parsed)->IsMap() || (*parsed)->IsSequence())) {
    auto pose = PoseFromYaml(**parsed, convention, path, warning);
    if (!pose.ok()) return pose.status();
    return WrittenPose{*pose, path};
  }
  // Not YAML: plain numbers below.
  auto list = PosesFromText(*text, path, convention);
  if (!list.ok()) return list.status();
  if (list->poses.size() != 1) {
    return Status::Error(path + ": expected one pose, got " + std::to_string(list->poses.size()));
  }
  if (warning != nullptr && !list->warnings.empty()) *warning = list->warnings.front();
  return list->poses.front();
}

}  // namespace

}  // namespace activecal
