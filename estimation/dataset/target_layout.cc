#include "estimation/dataset/target_layout.h"

#include <cctype>
#include <sstream>

#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/section_readers.h"
#include "estimation/io/strict_number.h"
#include "estimation/io/yaml_reader.h"

namespace activecal {

const char* TargetTypeName(TargetType type) {
  switch (type) {
    case TargetType::kChessboard:
      return "chessboard";
    case TargetType::kCharuco:
      return "charuco";
    case TargetType::kAprilTag:
      return "apriltag";
    case TargetType::kCircleGrid:
      return "circle_grid";
    case TargetType::kIrl2001:
      return "irl2001";
  }
  return "?";
}

namespace {

constexpr const char* kArucoDictionaryNames[kMaxArucoDictionaryId + 1] = {
    "DICT_4X4_50",  "DICT_4X4_100",  "DICT_4X4_250",  "DICT_4X4_1000",      "DICT_5X5_50",
    "DICT_5X5_100", "DICT_5X5_250",  "DICT_5X5_1000", "DICT_6X6_50",        "DICT_6X6_100",
    "DICT_6X6_250", "DICT_6X6_1000", "DICT_7X7_50",   "DICT_7X7_100",       "DICT_7X7_250",
    "DICT_7X7_1000", "DICT_ARUCO_ORIGINAL", "DICT_APRILTAG_16h5", "DICT_APRILTAG_25h9", "DICT_APRILTAG_36h10",
    "DICT_APRILTAG_36h11"};

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

const char* ArucoDictionaryName(int id) {
  return id >= 0 && id <= kMaxArucoDictionaryId ? kArucoDictionaryNames[id] : "?";
}

StatusOr<int> ParseArucoDictionary(const std::string& text) {
  int64_t id = 0;
  if (ParseDecimalInteger(text, &id) == NumberSyntax::kOk) {
    if (id < 0 || id > kMaxArucoDictionaryId)
      return Status::Error("dictionary id " + text + " is not an OpenCV aruco predefined dictionary (0 to " +
                           std::to_string(kMaxArucoDictionaryId) + ")");
    return static_cast<int>(id);
  }
  std::string name = Upper(text);
  if (name.rfind("DICT_", 0) != 0) name = "DICT_" + name;
  for (int i = 0; i <= kMaxArucoDictionaryId; ++i) {
    if (Upper(kArucoDictionaryNames[i]) == name) return i;
  }
  return Status::Error("'" + PrintableValue(text) +
                       "' is not an OpenCV aruco predefined dictionary (DICT_4X4_50 ... DICT_7X7_1000, "
                       "DICT_ARUCO_ORIGINAL, DICT_APRILTAG_16h5 ... DICT_APRILTAG_36h11, or its id 0 to 20)");
}

StatusOr<TargetDescription> ParseTarget(const YAML::Node& node, const std::string& key_path) {
  try {
    return ParseTargetDescription(yaml::Node(node, key_path));
  } catch (const yaml::ParseError& e) {
    return Status::Error((e.key.empty() ? "" : e.key + ": ") + e.reason);
  } catch (const YAML::Exception& e) {
    return Status::Error(key_path + ": " + e.msg);
  }
}

Status ValidateTarget(const TargetDescription& t) {
  if (t.type == TargetType::kIrl2001) return Status::Ok();
  // A chessboard of fewer than 3 inner corners a side is refused by
  // OpenCV's detectors (an uncaught cv::Exception), so here first.
  const int min_count = t.type == TargetType::kChessboard || t.type == TargetType::kCharuco ? 3
                        : t.type == TargetType::kCircleGrid                                ? 2
                                                                                           : 1;
  if (t.rows < min_count || t.cols < min_count) {
    std::ostringstream s;
    s << "rows and cols must be at least " << min_count << " for a " << TargetTypeName(t.type);
    return Status::Error(s.str());
  }
  if (!(t.square > 0.0)) return Status::Error("square must be positive");
  if (t.type == TargetType::kCharuco && !(t.marker > 0.0 && t.marker < t.square))
    return Status::Error("marker must be positive and smaller than square");
  if (t.type == TargetType::kAprilTag && !(t.marker > 0.0 && (t.rows * t.cols == 1 || t.marker < t.square)))
    return Status::Error("marker must be positive and smaller than the tag spacing square");
  if (t.type == TargetType::kCircleGrid && !(t.radius > 0.0 && 2.0 * t.radius < t.square))
    return Status::Error("radius must be positive and circles must not overlap (2 radius < square)");
  if (t.type == TargetType::kCharuco && (t.dictionary < 0 || t.dictionary > kMaxArucoDictionaryId))
    return Status::Error("dictionary is not an OpenCV aruco predefined dictionary id");
  if (t.first_id < 0) return Status::Error("first_id must not be negative");
  return Status::Ok();
}

namespace {

// Row and column segments of a grid of (rows x cols) point ids r * cols + c.
void AddGridSegments(int rows, int cols, LandmarkSection* l) {
  for (int r = 0; r < rows; ++r) l->segments.emplace_back(r * cols, r * cols + cols - 1);
  for (int c = 0; c < cols; ++c) l->segments.emplace_back(c, (rows - 1) * cols + c);
}

}  // namespace

LandmarkSection TargetLandmark(const TargetDescription& t) {
  CHECK(ValidateTarget(t).ok()) << ValidateTarget(t).message();
  LandmarkSection l;
  switch (t.type) {
    case TargetType::kChessboard:
    case TargetType::kCircleGrid:
      for (int r = 0; r < t.rows; ++r)
        for (int c = 0; c < t.cols; ++c) l.points.emplace_back(c * t.square, r * t.square, 0.0);
      if (t.type == TargetType::kChessboard) {
        AddGridSegments(t.rows, t.cols, &l);
      } else {
        for (const auto& p : l.points) l.circles.push_back({p, Eigen::Vector3d::UnitZ(), t.radius});
      }
      break;
    case TargetType::kCharuco: {
      // OpenCV's CharucoBoard: inner corner (r, c) is id r * (cols - 1) + c
      // at ((c + 1) square, (r + 1) square, 0), computed in float as OpenCV
      // stores it, so that detections and layout agree to the bit.
      const float side = static_cast<float>(t.square);
      for (int r = 0; r + 1 < t.rows; ++r)
        for (int c = 0; c + 1 < t.cols; ++c)
          l.points.emplace_back(static_cast<float>(c + 1) * side, static_cast<float>(r + 1) * side, 0.0f);
      AddGridSegments(t.rows - 1, t.cols - 1, &l);
      break;
    }
    case TargetType::kAprilTag: {
      const double h = 0.5 * t.marker;
      const double dx[4] = {-h, h, h, -h}, dy[4] = {-h, -h, h, h};
      for (int r = 0; r < t.rows; ++r)
        for (int c = 0; c < t.cols; ++c)
          for (int i = 0; i < 4; ++i) l.points.emplace_back(c * t.square + dx[i], r * t.square + dy[i], 0.0);
      for (int k = 0; k < t.rows * t.cols; ++k)
        for (int i = 0; i < 4; ++i) l.segments.emplace_back(4 * k + i, 4 * k + (i + 1) % 4);
      break;
    }
    case TargetType::kIrl2001:
      l = Irl2001Landmark();
      break;
  }
  return l;
}

bool IsHalfTurnSymmetric(const TargetDescription& t) {
  return t.type == TargetType::kChessboard && (t.rows + t.cols) % 2 == 0;
}

PlanarPattern Irl2001Pattern() {
  PlanarPattern p;
  const LandmarkSection l = Irl2001Landmark();
  p.black_polygons.push_back({l.points[0].head<2>(), l.points[1].head<2>(), l.points[2].head<2>(),
                              l.points[3].head<2>()});
  p.black_polygons.push_back({l.points[4].head<2>(), l.points[5].head<2>(), l.points[6].head<2>(),
                              l.points[7].head<2>()});
  p.board_min = Eigen::Vector2d(-0.05, -0.05);
  p.board_max = Eigen::Vector2d(0.25, 0.15);
  return p;
}

LandmarkSection Irl2001Landmark() {
  LandmarkSection l;
  const double b = kIrlBigSide, s = kIrlSmallSide;
  const double x0 = 0.15, y0 = 0.025;  // small square's top-left corner
  l.points = {{0, 0, 0},       {b, 0, 0},          {b, b, 0},          {0, b, 0},
              {x0, y0, 0},     {x0 + s, y0, 0},    {x0 + s, y0 + s, 0}, {x0, y0 + s, 0}};
  for (int sq = 0; sq < 2; ++sq)
    for (int k = 0; k < 4; ++k) l.segments.emplace_back(4 * sq + k, 4 * sq + (k + 1) % 4);
  return l;
}

PlanarPattern ChessboardPattern(int rows, int cols, double square, double margin, double frame) {
  CHECK_GT(rows, 0);
  CHECK_GT(cols, 0);
  CHECK_GT(square, 0.0);
  CHECK_GE(frame, 0.0);
  PlanarPattern p;
  if (frame > 0.0) {
    // Four bands around [-square, cols * square] x [-square, rows * square].
    const double x0 = -square, y0 = -square, x1 = cols * square, y1 = rows * square, w = frame * square;
    p.black_polygons.push_back({{x0 - w, y0 - w}, {x1 + w, y0 - w}, {x1 + w, y0}, {x0 - w, y0}});
    p.black_polygons.push_back({{x0 - w, y1}, {x1 + w, y1}, {x1 + w, y1 + w}, {x0 - w, y1 + w}});
    p.black_polygons.push_back({{x0 - w, y0}, {x0, y0}, {x0, y1}, {x0 - w, y1}});
    p.black_polygons.push_back({{x1, y0}, {x1 + w, y0}, {x1 + w, y1}, {x1, y1}});
  }
  for (int i = -1; i < rows; ++i) {
    for (int j = -1; j < cols; ++j) {
      if (((i + j) % 2 + 2) % 2 != 0) continue;
      const double x = j * square, y = i * square;
      p.black_polygons.push_back({{x, y}, {x + square, y}, {x + square, y + square}, {x, y + square}});
    }
  }
  p.board_min = Eigen::Vector2d(-square * (1.0 + frame + margin), -square * (1.0 + frame + margin));
  p.board_max = Eigen::Vector2d(square * (cols + frame + margin), square * (rows + frame + margin));
  return p;
}

}  // namespace activecal
