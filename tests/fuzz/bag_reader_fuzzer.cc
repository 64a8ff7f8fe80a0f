// Fuzzes the recording reader (estimation/recording/bag_import.h
// ExtractStillFrames) on whole files: the containers (a ROS 1 bag's chunks
// and index, read by Debian's librosbag-storage after the project's checks;
// a ROS 2 .db3 through SQLite; an MCAP file's records), the messages'
// bytes (ROS 1 serialization, CDR) parsed here, the /tf lookups and the still-frame choice, with the time
// offset's estimate on for the first input byte's low bit (the images
// decoded and searched for a 3 x 4 chessboard). Every input must give the
// frames or a Status, never a crash, an abort, an uncaught exception or a
// sanitizer report. Seeds: tests/fuzz/make_bag_seeds.py (ROS 1, by
// python3-rosbag) and tests/data/ros2_bags/generate.mjs --small (MCAP by
// @mcap/core, .db3 through SQLite).
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "estimation/recording/bag_import.h"

namespace {

namespace fs = std::filesystem;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("activecal-fuzz-bag-" + std::to_string(getpid()));
    fs::create_directories(d / "frames");
    return d;
  }();
  const fs::path bag = dir / "input.bag";
  {
    std::ofstream out(bag, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  activecal::BagImportOptions options;
  options.bag = bag.string();
  // The ROS 2 seeds' images are compressed, on image_transport's topic.
  const bool ros2 = size >= 8 && (std::memcmp(data, "SQLite f", 8) == 0 || std::memcmp(data, "\x89MCAP0\r\n", 8) == 0);
  options.image_topic = ros2 ? "/camera/image_raw/compressed" : "/camera/image_raw";
  options.camera_info_topic = size > 0 && (data[size - 1] & 1) ? "/camera/camera_info" : "";
  options.base_frame = "base_link";
  options.hand_frame = "tool0";
  options.estimate_time_offset = size > 0 && (data[size - 1] & 2);
  // Few lookups per frame: the fuzzer's time goes to the inputs.
  options.still.samples = 5;
  options.offset.search_s = 0.02;
  options.offset.step_s = 0.005;
  activecal::TargetDescription target;
  target.type = activecal::TargetType::kChessboard;
  target.rows = 3;
  target.cols = 4;
  target.square = 0.01;
  options.target = target;
  (void)activecal::ExtractStillFrames(options, (dir / "frames").string());
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir / "frames", ec)) fs::remove(entry.path(), ec);
  return 0;
}
