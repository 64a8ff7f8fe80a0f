// Fuzzes the detection cache reader (estimation/detection/image_detection.h):
// any bytes as detections.json must be reused only as valid records, or be
// a warning, never a crash; the features that come out must satisfy the
// dataset's own rules (finite, ids in range, inside the image).
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "estimation/dataset/dataset_io.h"
#include "estimation/detection/image_detection.h"

namespace {

namespace fs = std::filesystem;

const char kDataset[] = R"(format: activecal-dataset/1
name: cache_fuzz
camera: {image_size: [64, 48], focal_length: 60, scale_x: 1, principal_point: [32, 24], distortion: [0, 0]}
landmark:
  world_from_landmark: {rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], translation: [0, 0, 1]}
  target: {type: irl2001}
robot:
  base: spatial
  base_from_arm: {rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], translation: [0, 0, 0]}
  arm_dh: []
  hand_from_camera: {rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], translation: [0, 0, 0]}
stations: [{}]
observations:
  - {station: 0, base_from_hand: {rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], translation: [0, 0, 0]}, image: a.png}
)";

void CheckFeature(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("activecal-fuzz-cache-" + std::to_string(getpid()));
    fs::create_directories(d);
    std::ofstream(d / "dataset.yaml") << kDataset;
    cv::imwrite((d / "a.png").string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(110)));
    return d;
  }();
  static const activecal::Dataset dataset = [] {
    auto d = activecal::ReadDataset(dir.string());
    CheckFeature(d.ok());
    return *d;
  }();
  {
    std::ofstream out(dir / "detections.json", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  activecal::Dataset d = dataset;
  activecal::ImageDetectionOptions options;
  options.cache_path = (dir / "detections.json").string();
  options.write_cache = false;
  auto found = activecal::DetectDatasetImages(&d, dir.string(), options);
  if (!found.ok()) return 0;
  for (const auto& o : d.observations) {
    for (const auto& p : o.points) {
      CheckFeature(p.id >= 0 && p.id < static_cast<int>(d.landmark.points.size()));
      CheckFeature(std::isfinite(p.uv.x()) && std::isfinite(p.uv.y()));
      CheckFeature(p.uv.x() >= -0.5 && p.uv.x() <= 63.5 && p.uv.y() >= -0.5 && p.uv.y() <= 47.5);
    }
    for (const auto& s : o.segments) {
      CheckFeature(s.id >= 0 && s.id < static_cast<int>(d.landmark.segments.size()));
      CheckFeature(s.uv1 != s.uv2);
    }
  }
  return 0;
}
