#include "estimation/detection/image_detection.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset_io.h"
#include "estimation/io/input_guard.h"
#include "estimation/io/json_emit.h"
#include "estimation/dataset/threads.h"
#include "estimation/io/yaml_reader.h"
#include "estimation/io/yaml_writer.h"
#include "estimation/detection/image_file.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

// Classic with its fallback used to be classic alone (the fallback went
// from SB to classic only): such a record may say "not found" where SB now
// finds the board, so the tag differs from those caches' "f".
const char* FallbackTag(ChessboardDetector detector) {
  return detector == ChessboardDetector::kClassic ? "fsb" : "f";
}

// What a cached record was detected with: the same image detected with
// another target, other settings, another camera.image_size (the size
// check) or, when edge points are undistorted, another nominal camera is
// not the same detection.
std::string DetectorSignature(const TargetDescription& t, const ImageDetectionOptions& o, bool undistort,
                              const CameraSection& camera) {
  std::ostringstream s;
  s.precision(17);
  s << TargetTypeName(t.type) << " " << t.rows << "x" << t.cols << " " << t.square << " " << t.marker << " "
    << t.radius << " " << t.dictionary << " " << t.first_id << " cb" << static_cast<int>(o.detect.chessboard_detector)
    << (o.detect.chessboard_fallback ? FallbackTag(o.detect.chessboard_detector) : "") << " seg" << o.detect.segments << " con" << o.detect.conics
    << " edge" << o.detect.conic_edge_points << " und" << undistort << " size " << camera.width << "x"
    << camera.height;
  if (undistort) {
    const Camera& c = camera.camera;
    s << " cam " << c.focal_length << " " << c.scale_x << " " << c.cx << " " << c.cy << " " << c.pixel_pitch_x
      << " " << c.pixel_pitch_y;
    for (double k : c.distortion) s << " " << k;
  }
  return s.str();
}

std::string ResolveImage(const std::string& dataset_dir, const std::string& image) {
  const fs::path p(image);
  return (p.is_absolute() ? p : fs::path(dataset_dir) / p).string();
}

// One image, whose bytes the caller has read (and hashed): header, decode,
// check, detect. Never throws.
ImageDetectionRecord DetectOne(const std::string& bytes, const std::string& name, const std::string& hash,
                               const CameraSection& camera, const TargetDescription& target,
                               const TargetDetectOptions& detect) {
  ImageDetectionRecord r;
  r.image = name;
  r.hash = hash;
  if (bytes.empty()) {
    r.reason = "empty file";
    return r;
  }
  // The header before a pixel is decoded (estimation/detection/image_file.h).
  const StatusOr<ImageHeader> header = CheckImageHeader(bytes, camera.width, camera.height);
  if (!header.ok()) {
    r.reason = header.message();
    return r;
  }
  StatusOr<cv::Mat> decoded = DecodeGreyImage(bytes);
  if (!decoded.ok()) {
    r.reason = decoded.message();
    return r;
  }
  const cv::Mat& image = *decoded;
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
  } catch (const std::exception& e) {
    found = Status::Error(std::string("detector failed (") + e.what() + ")");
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
  // Strings marked as such (estimation/io/json_emit.h): an all-digit
  // hash or an image named 00012 stays a string in the JSON.
  YAML::Node n;
  n["image"] = StringNode(r.image);
  n["hash"] = StringNode(r.hash);
  n["found"] = r.found;
  n["reason"] = StringNode(r.reason);
  n["detector"] = StringNode(r.detector);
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
    e["kind"] = StringNode(c.kind == ConicObservation::Kind::kCircle ? "circle" : "sphere");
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

// A record as the cache's images list holds it (4 spaces deep).
std::string RecordJson(const ImageDetectionRecord& r) { return ToJson(RecordNode(r), 4); }

// An image point of a cached record: two finite numbers inside the image
// (pixel centres at integers, datasets/FORMAT.md Conventions: Pixels).
Eigen::Vector2d CachedPoint(const yaml::Node& u, const yaml::Node& v, const CameraSection& camera) {
  const Eigen::Vector2d uv(u.Number(), v.Number());
  if (!(uv.x() >= -0.5 && uv.x() <= camera.width - 0.5 && uv.y() >= -0.5 && uv.y() <= camera.height - 0.5)) {
    yaml::Fail(u.path(), "image point (" + yaml::ShortNumber(uv.x()) + ", " + yaml::ShortNumber(uv.y()) +
                             ") outside the " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                             " image");
  }
  return uv;
}

// A cache record, validated as the dataset's observations are
// (estimation/dataset/dataset_io.cc): finite numbers, ids of the landmark's
// features each seen once, two different points per segment, at least 5
// edge points per conic, every point inside the image. A record that does
// not validate is a ParseError naming its key; the caller detects that
// image again.
ImageDetectionRecord ParseRecord(const yaml::Node& n, const Dataset& d) {
  n.RequireMap();
  const LandmarkSection& l = d.landmark;
  ImageDetectionRecord r;
  r.image = n.Required("image").String();
  r.hash = n.Required("hash").String();
  r.found = n.Required("found").Bool();
  r.reason = n.Required("reason").String();
  r.detector = n.Required("detector").String();
  std::set<int> seen_points, seen_segments, seen_circles, seen_spheres;
  const auto once = [](std::set<int>* seen, const yaml::Node& id, int value, const char* what) {
    if (!seen->insert(value).second) {
      yaml::Fail(id.path(), std::string(what) + " id " + std::to_string(value) + " appears more than once");
    }
  };
  const yaml::Node points = n.OptionalList("points");
  for (size_t i = 0; i < points.ListSize(); ++i) {
    const yaml::Node e = points[i];
    e.RequireLength(3, "expected [id, u, v]");
    const int id = e[0].Id(l.points.size(), "point", "landmark.points");
    once(&seen_points, e[0], id, "point");
    r.points.push_back({id, CachedPoint(e[1], e[2], d.camera)});
  }
  const yaml::Node segments = n.OptionalList("segments");
  for (size_t i = 0; i < segments.ListSize(); ++i) {
    const yaml::Node e = segments[i];
    e.RequireLength(5, "expected [id, u1, v1, u2, v2]");
    const int id = e[0].Id(l.segments.size(), "segment", "landmark.segments");
    once(&seen_segments, e[0], id, "segment");
    const Eigen::Vector2d a = CachedPoint(e[1], e[2], d.camera), b = CachedPoint(e[3], e[4], d.camera);
    if (a == b) yaml::Fail(e.path(), "the two image points are the same, so they define no line");
    r.segments.push_back({id, a, b});
  }
  const yaml::Node conics = n.OptionalList("conics");
  for (size_t i = 0; i < conics.ListSize(); ++i) {
    const yaml::Node e = conics[i];
    e.RequireMap();
    ConicObservation c;
    const yaml::Node kind = e.Required("kind");
    const std::string k = kind.String();
    if (k != "circle" && k != "sphere") {
      yaml::Fail(kind.path(), "expected circle or sphere, got '" + yaml::Printable(k) + "'");
    }
    c.kind = k == "sphere" ? ConicObservation::Kind::kSphere : ConicObservation::Kind::kCircle;
    const yaml::Node id = e.Required("id");
    c.id = c.kind == ConicObservation::Kind::kCircle ? id.Id(l.circles.size(), "circle", "landmark.circles")
                                                     : id.Id(l.spheres.size(), "sphere", "landmark.spheres");
    once(c.kind == ConicObservation::Kind::kCircle ? &seen_circles : &seen_spheres, id, c.id, k.c_str());
    const yaml::Node edge = e.Required("edge");
    const size_t m = edge.Size();
    if (m < 5) yaml::Fail(edge.path(), "expected at least 5 edge points, got " + std::to_string(m));
    for (size_t j = 0; j < m; ++j) {
      const yaml::Node q = edge[j];
      q.RequireLength(2, "expected [u, v]");
      c.edge.push_back(CachedPoint(q[0], q[1], d.camera));
    }
    r.conics.push_back(std::move(c));
  }
  if (r.found && r.points.empty() && r.segments.empty() && r.conics.empty()) {
    yaml::Fail(n.path(), "found, but no feature");
  }
  return r;
}

// The cache's records by image, those made with `signature` only. A cache
// that cannot be read at all is one warning; a record that does not
// validate is one warning, and its image is detected again.
std::map<std::string, ImageDetectionRecord> ReadCache(const std::string& path, const std::string& signature,
                                                      const Dataset& d, std::vector<std::string>* warnings) {
  std::map<std::string, ImageDetectionRecord> cached;
  std::error_code ec;
  if (path.empty() || !fs::exists(path, ec)) return cached;
  const StatusOr<bool> read = yaml::Guarded<bool>(path, [&]() {
    const yaml::Node root = yaml::LoadFile(path, yaml::NonFinite::kNotAllowed, InputKind::kDetections);
    root.RequireMap();
    if (root.Required("format").String() != kDetectionsFormat || root.Required("detector").String() != signature) {
      return true;  // another format or other settings: not this run's detections
    }
    const yaml::Node images = root.Required("images");
    for (size_t i = 0; i < images.Size(); ++i) {
      StatusOr<ImageDetectionRecord> r =
          yaml::Guarded<ImageDetectionRecord>(path, [&]() { return ParseRecord(images[i], d); });
      if (!r.ok()) {
        warnings->push_back(r.message() + "; that image is detected again");
      } else if (!cached.emplace(r->image, *r).second) {
        warnings->push_back(path + ": " + images[i].path() + ": a second record of " + yaml::Printable(r->image) +
                            ", ignored");
      }
    }
    return true;
  });
  if (!read.ok()) {
    warnings->push_back(read.message() + "; unreadable detection cache, detecting again");
    cached.clear();
  }
  return cached;
}

}  // namespace

Status ImageDetectionOptions::Validate() const {
  if (threads < 1) return Status::Error("detection threads must be >= 1, got " + std::to_string(threads));
  return Status::Ok();
}

bool NeedsDetection(const Dataset& dataset) {
  for (const Observation& o : dataset.observations) {
    if (!o.image.empty() && o.points.empty() && o.segments.empty() && o.conics.empty()) return true;
  }
  return false;
}

StatusOr<ImageDetectionSummary> DetectDatasetImages(Dataset* dataset, const std::string& dataset_dir,
                                                    const ImageDetectionOptions& options) {
  ImageDetectionSummary summary;
  if (Status valid = options.Validate(); !valid.ok()) return valid;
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
  const std::string signature = DetectorSignature(target, options, undistort, dataset->camera);

  // The cache: records by image name, kept only when made with this detector.
  std::map<std::string, ImageDetectionRecord> cached =
      ReadCache(options.cache_path, signature, *dataset, &summary.warnings);

  // The observations that ask for detection, in dataset order. Stopping is
  // polled here for every observation, as before images were read on
  // several threads, so a stop requested before the first image still stops.
  std::vector<size_t> asking;
  for (size_t i = 0; i < dataset->observations.size(); ++i) {
    if (options.should_stop && options.should_stop()) return Status::Error("interrupted");
    const Observation& o = dataset->observations[i];
    if (!o.image.empty() && o.points.empty() && o.segments.empty() && o.conics.empty()) asking.push_back(i);
  }

  // Read, hash and detect each image on up to options.threads threads. Each
  // image's record depends on its bytes and the settings alone and goes to
  // its own slot, and everything order-dependent (counts, warnings, the
  // dataset) is assembled afterwards in dataset order: the same result for
  // any thread count.
  struct Slot {
    ImageDetectionRecord record;
    bool reused = false;
    std::string json;  // the record as the cache writes it (RecordJson), made on the slot's thread
  };
  std::vector<Slot> slots(asking.size());
  std::atomic<bool> stopped{false};
  std::mutex stop_mutex;  // should_stop and progress are the caller's: called from one thread at a time
  int done = 0;
  ForEachOnThreads(asking.size(), options.threads, [&](size_t k) {
    if (stopped) return;
    if (options.should_stop) {
      const std::lock_guard<std::mutex> lock(stop_mutex);
      if (options.should_stop()) {
        stopped = true;
        return;
      }
    }
    try {
      const Observation& o = dataset->observations[asking[k]];
      const std::string path = ResolveImage(dataset_dir, o.image);
      Slot& slot = slots[k];
      // Read once through the input guard (a regular file within the image
      // size limit, before a byte is hashed), hashed and decoded from memory.
      StatusOr<std::string> bytes = ReadInputFile(path, InputKind::kImage);
      const std::string hash = bytes.ok() ? HashBytes(*bytes) : "missing";
      const auto hit = cached.find(o.image);
      if (!bytes.ok()) {
        slot.record.image = o.image;
        slot.record.hash = hash;
        slot.record.reason = bytes.message();
      } else if (hit != cached.end() && hit->second.hash == hash) {
        slot.record = hit->second;
        slot.reused = true;
      } else {
        slot.record = DetectOne(*bytes, o.image, hash, dataset->camera, target, detect);
      }
      if (!options.cache_path.empty()) slot.json = RecordJson(slot.record);
      if (options.progress) {
        const std::lock_guard<std::mutex> lock(stop_mutex);
        options.progress(++done, static_cast<int>(asking.size()));
      }
    } catch (...) {
      // The other threads start no new image; ForEachOnThreads rethrows it
      // on the calling thread, as the one-thread loop would throw.
      stopped = true;
      throw;
    }
  });
  if (stopped) return Status::Error("interrupted");

  std::vector<Observation> kept;
  std::vector<std::string> record_json;  // summary.records' cache text
  size_t k = 0;
  for (size_t i = 0; i < dataset->observations.size(); ++i) {
    Observation& o = dataset->observations[i];
    if (k >= asking.size() || asking[k] != i) {
      kept.push_back(std::move(o));
      summary.kept_from.push_back(static_cast<int>(i));
      continue;
    }
    ++summary.images_total;
    Slot& slot = slots[k++];
    ImageDetectionRecord& record = slot.record;
    if (slot.reused) ++summary.reused;
    if (record.found) {
      ++summary.images_detected;
      o.points = record.points;
      o.segments = record.segments;
      o.conics = record.conics;
      kept.push_back(std::move(o));
      summary.kept_from.push_back(static_cast<int>(i));
    } else {
      ++summary.images_left_out;
      summary.warnings.push_back("observations[" + std::to_string(i) + "]: " + ResolveImage(dataset_dir, o.image) +
                                 ": " + record.reason + "; left out");
    }
    summary.records.push_back(std::move(record));
    record_json.push_back(std::move(slot.json));
  }

  if (kept.empty()) {
    return Status::Error("no usable image: the target was found in none of the " +
                         std::to_string(summary.images_total) + " images (first: " +
                         (summary.records.empty() ? std::string("?") : summary.records.front().image + ": " + summary.records.front().reason) + ")");
  }
  if (!options.cache_path.empty()) {
    // ToJson's layout of {format, detector, images: [records]}, the
    // records' text made beside their detection (each a 400-corner list).
    std::string& out = summary.cache_json;
    out = "{\n  \"format\": " + ToJson(StringNode(kDetectionsFormat)) + ",\n  \"detector\": " +
          ToJson(StringNode(signature)) + ",\n  \"images\": [";
    for (size_t i = 0; i < record_json.size(); ++i) out += (i == 0 ? "\n    " : ",\n    ") + record_json[i];
    out += record_json.empty() ? "]\n}\n" : "\n  ]\n}\n";
    if (options.write_cache) {
      const Status written = WriteFileAtomically(options.cache_path, summary.cache_json);
      if (!written.ok()) return written;
      summary.cache_written = true;
    }
  }
  // Stations with no observation left keep their index (the estimators
  // report them as unobserved rather than renumbering them).
  dataset->observations = std::move(kept);
  return summary;
}

}  // namespace activecal
