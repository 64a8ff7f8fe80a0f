#include "estimation/detection/image_detection.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset_io.h"
#include "estimation/dataset/json_emit.h"
#include "estimation/dataset/yaml_writer.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

// What a cached record was detected with: the same image detected with
// another target or other settings is not the same detection.
std::string DetectorSignature(const TargetDescription& t, const ImageDetectionOptions& o, bool undistort) {
  std::ostringstream s;
  s.precision(17);
  s << TargetTypeName(t.type) << " " << t.rows << "x" << t.cols << " " << t.square << " " << t.marker << " "
    << t.radius << " " << t.dictionary << " " << t.first_id << " cb" << static_cast<int>(o.detect.chessboard_detector)
    << (o.detect.chessboard_fallback ? "f" : "") << " seg" << o.detect.segments << " con" << o.detect.conics
    << " edge" << o.detect.conic_edge_points << " und" << undistort;
  return s.str();
}

// Silences stderr while it lives. OpenCV's PNG and JPEG readers let libpng
// and libjpeg print their own errors ("libpng error: ...") before returning
// an empty image; our warning already names the image and the reason, and a
// program's stderr must stay one line per problem.
class QuietStderr {
 public:
  QuietStderr() {
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, 2);
    if (null >= 0) ::close(null);
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, 2);
      ::close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

std::string ResolveImage(const std::string& dataset_dir, const std::string& image) {
  const fs::path p(image);
  return (p.is_absolute() ? p : fs::path(dataset_dir) / p).string();
}

// One image, whose file hash the caller has taken: read, check, detect.
// Never throws.
ImageDetectionRecord DetectOne(const std::string& path, const std::string& name, const std::string& hash,
                               const CameraSection& camera, const TargetDescription& target,
                               const TargetDetectOptions& detect) {
  ImageDetectionRecord r;
  r.image = name;
  r.hash = hash;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    r.reason = "cannot be read";
    return r;
  }
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) {
    r.reason = "empty file";
    return r;
  }
  cv::Mat image;
  try {
    const QuietStderr quiet;
    image = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    r.reason = std::string("cannot be decoded (") + e.err + ")";
    return r;
  }
  if (image.empty()) {
    r.reason = "cannot be decoded (not an image, or truncated)";
    return r;
  }
  if (image.cols != camera.width || image.rows != camera.height) {
    r.reason = "is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) + ", camera.image_size says " +
               std::to_string(camera.width) + "x" + std::to_string(camera.height);
    return r;
  }
  StatusOr<TargetDetection> found = Status::Error("not run");
  try {
    found = DetectTarget(image, target, detect);
  } catch (const cv::Exception& e) {
    found = Status::Error(std::string("detector failed (") + e.err + ")");
  }
  if (!found.ok()) {
    r.reason = found.message();
    return r;
  }
  r.found = true;
  r.detector = found->detector;
  r.points = std::move(found->points);
  r.segments = std::move(found->segments);
  r.conics = std::move(found->conics);
  return r;
}

using yaml::FlowNode;

YAML::Node RecordNode(const ImageDetectionRecord& r) {
  YAML::Node n;
  n["image"] = r.image;
  n["hash"] = r.hash;
  n["found"] = r.found;
  n["reason"] = r.reason;
  n["detector"] = r.detector;
  YAML::Node points(YAML::NodeType::Sequence), segments(YAML::NodeType::Sequence),
      conics(YAML::NodeType::Sequence);
  for (const auto& p : r.points) {
    YAML::Node e;
    e.push_back(p.id);
    e.push_back(p.uv.x());
    e.push_back(p.uv.y());
    points.push_back(FlowNode(e));
  }
  for (const auto& s : r.segments) {
    YAML::Node e;
    e.push_back(s.id);
    for (double v : {s.uv1.x(), s.uv1.y(), s.uv2.x(), s.uv2.y()}) e.push_back(v);
    segments.push_back(FlowNode(e));
  }
  for (const auto& c : r.conics) {
    YAML::Node e;
    e["kind"] = c.kind == ConicObservation::Kind::kCircle ? "circle" : "sphere";
    e["id"] = c.id;
    YAML::Node edge(YAML::NodeType::Sequence);
    for (const auto& q : c.edge) {
      YAML::Node uv;
      uv.push_back(q.x());
      uv.push_back(q.y());
      edge.push_back(FlowNode(uv));
    }
    e["edge"] = edge;
    conics.push_back(e);
  }
  n["points"] = points;
  n["segments"] = segments;
  n["conics"] = conics;
  return n;
}

// Reads a cache record; throws YAML::Exception (or std::exception) on a
// malformed one, which the caller turns into a warning.
ImageDetectionRecord ParseRecord(const YAML::Node& n) {
  ImageDetectionRecord r;
  r.image = n["image"].as<std::string>();
  r.hash = n["hash"].as<std::string>();
  r.found = n["found"].as<bool>();
  r.reason = n["reason"].as<std::string>();
  r.detector = n["detector"].as<std::string>();
  for (const auto& e : n["points"]) {
    if (e.size() != 3) throw std::runtime_error("point record needs [id, u, v]");
    r.points.push_back({e[0].as<int>(), Eigen::Vector2d(e[1].as<double>(), e[2].as<double>())});
  }
  for (const auto& e : n["segments"]) {
    if (e.size() != 5) throw std::runtime_error("segment record needs [id, u1, v1, u2, v2]");
    r.segments.push_back({e[0].as<int>(), Eigen::Vector2d(e[1].as<double>(), e[2].as<double>()),
                          Eigen::Vector2d(e[3].as<double>(), e[4].as<double>())});
  }
  for (const auto& e : n["conics"]) {
    ConicObservation c;
    c.kind = e["kind"].as<std::string>() == "sphere" ? ConicObservation::Kind::kSphere
                                                     : ConicObservation::Kind::kCircle;
    c.id = e["id"].as<int>();
    for (const auto& q : e["edge"]) c.edge.emplace_back(q[0].as<double>(), q[1].as<double>());
    r.conics.push_back(std::move(c));
  }
  return r;
}

// Feature ids must name landmark features: a cache edited by hand (or from
// another landmark) must not smuggle in a wrong correspondence.
bool IdsValid(const ImageDetectionRecord& r, const LandmarkSection& l) {
  for (const auto& p : r.points)
    if (p.id < 0 || p.id >= static_cast<int>(l.points.size())) return false;
  for (const auto& s : r.segments)
    if (s.id < 0 || s.id >= static_cast<int>(l.segments.size())) return false;
  for (const auto& c : r.conics) {
    const size_t n = c.kind == ConicObservation::Kind::kCircle ? l.circles.size() : l.spheres.size();
    if (c.id < 0 || c.id >= static_cast<int>(n)) return false;
  }
  return true;
}

}  // namespace

bool NeedsDetection(const Dataset& dataset) {
  for (const Observation& o : dataset.observations) {
    if (!o.image.empty() && o.points.empty() && o.segments.empty() && o.conics.empty()) return true;
  }
  return false;
}

StatusOr<ImageDetectionSummary> DetectDatasetImages(Dataset* dataset, const std::string& dataset_dir,
                                                    const ImageDetectionOptions& options) {
  ImageDetectionSummary summary;
  if (!NeedsDetection(*dataset)) {
    for (size_t i = 0; i < dataset->observations.size(); ++i) summary.kept_from.push_back(static_cast<int>(i));
    return summary;
  }
  if (!dataset->landmark.target) {
    return Status::Error("landmark.target: missing (observations give images without features, so the "
                         "detector must know the target: add landmark.target, see datasets/FORMAT.md)");
  }
  const TargetDescription& target = *dataset->landmark.target;
  TargetDetectOptions detect = options.detect;
  const bool undistort = options.undistort_with_nominal_camera && target.type == TargetType::kIrl2001;
  if (undistort) detect.camera = dataset->camera.camera;
  const std::string signature = DetectorSignature(target, options, undistort);

  // The cache: records by image name, kept only when made with this detector.
  std::map<std::string, ImageDetectionRecord> cached;
  if (!options.cache_path.empty() && fs::exists(options.cache_path)) {
    try {
      const YAML::Node root = YAML::LoadFile(options.cache_path);
      if (root["format"].as<std::string>() == kDetectionsFormat &&
          root["detector"].as<std::string>() == signature) {
        for (const auto& n : root["images"]) {
          ImageDetectionRecord r = ParseRecord(n);
          if (IdsValid(r, dataset->landmark)) cached[r.image] = std::move(r);
        }
      }
    } catch (const std::exception& e) {
      summary.warnings.push_back(options.cache_path + ": unreadable detection cache, detecting again (" +
                                 std::string(e.what()).substr(0, 80) + ")");
      cached.clear();
    }
  }

  std::vector<Observation> kept;
  for (size_t i = 0; i < dataset->observations.size(); ++i) {
    Observation& o = dataset->observations[i];
    const bool asks = !o.image.empty() && o.points.empty() && o.segments.empty() && o.conics.empty();
    if (!asks) {
      kept.push_back(std::move(o));
      summary.kept_from.push_back(static_cast<int>(i));
      continue;
    }
    ++summary.images_total;
    const std::string path = ResolveImage(dataset_dir, o.image);
    ImageDetectionRecord record;
    const std::string hash = HashFile(path);  // "missing" when unreadable
    const auto hit = cached.find(o.image);
    if (hit != cached.end() && hit->second.hash == hash) {
      record = hit->second;
      ++summary.reused;
    } else {
      record = DetectOne(path, o.image, hash, dataset->camera, target, detect);
    }
    if (record.found) {
      ++summary.images_detected;
      o.points = record.points;
      o.segments = record.segments;
      o.conics = record.conics;
      kept.push_back(std::move(o));
      summary.kept_from.push_back(static_cast<int>(i));
    } else {
      ++summary.images_left_out;
      summary.warnings.push_back("observations[" + std::to_string(i) + "]: " + path + ": " + record.reason +
                                 "; left out");
    }
    summary.records.push_back(std::move(record));
  }

  if (!options.cache_path.empty()) {
    YAML::Node root;
    root["format"] = kDetectionsFormat;
    root["detector"] = signature;
    YAML::Node images(YAML::NodeType::Sequence);
    for (const auto& r : summary.records) images.push_back(RecordNode(r));
    root["images"] = images;
    const Status written = WriteFileAtomically(options.cache_path, ToJson(root) + "\n");
    if (!written.ok()) return written;
    summary.cache_written = true;
  }

  if (kept.empty()) {
    return Status::Error("no usable image: the target was found in none of the " +
                         std::to_string(summary.images_total) + " images (first: " +
                         (summary.records.empty() ? std::string("?") : summary.records.front().image + ": " + summary.records.front().reason) + ")");
  }
  // Stations with no observation left keep their index (the estimators
  // report them as unobserved rather than renumbering them).
  dataset->observations = std::move(kept);
  return summary;
}

}  // namespace activecal
