// Fuzzes the readers of a user's own robot and camera files (the
// importers' own inputs, datasets/FORMAT.md): a pose list (lines of numbers in any of the five formats,
// a YAML/JSON list, easy_handeye2 samples, an OpenCV FileStorage list), a
// one-pose file, and a camera file (FileStorage, ROS camera_info, ViSP
// XML). The first byte picks the reader, the file's extension and the
// convention; the rest is the file. Every input must give a result or a
// Status, never a crash, an abort, an uncaught exception, a hang or a
// sanitizer report (FileStorage nested 100,000 deep segfaulted, a pose YAML
// of nested aliases ran for minutes).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "estimation/dataset/pose_formats.h"
#include "estimation/detection/folder_import.h"

namespace {

namespace fs = std::filesystem;

void Write(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("activecal-fuzz-pose-" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  const uint8_t pick = data[0];
  static const char* const kExtensions[4] = {".yml", ".json", ".txt", ".xml"};
  const fs::path path = dir / (std::string("input") + kExtensions[(pick >> 2) % 4]);
  Write(path, std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  activecal::PoseConvention convention;
  if (pick & 0x10) convention.format = static_cast<activecal::PoseFormat>((pick >> 5) % 5);
  convention.degrees = (pick & 0x20) != 0;
  convention.transpose_rotations = (pick & 0x40) != 0;
  convention.metres_per_unit = (pick & 0x80) ? 1e-3 : 1.0;
  std::string warning;
  switch (pick % 4) {
    case 0:
    case 1:
      (void)activecal::ReadPoseList(path.string(), convention);
      break;
    case 2:
      (void)activecal::ReadPoseFile(path.string(), convention, &warning);
      break;
    default:
      (void)activecal::ReadIntrinsicsFile(path.string());
      break;
  }
  return 0;
}
