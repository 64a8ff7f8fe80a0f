// Fuzzes the importers of the real image sets (estimation/detection/
// real_import.h) on the files a user's folder holds: the first byte picks
// which file gets the rest of the input (Tabb's robot_cali.txt, a ViSP pose
// file, ViSP's camera XML, or an image), the other files being small valid
// ones. Every input must give a dataset or a Status, never a crash, an
// abort, an uncaught exception or a sanitizer report.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "estimation/detection/image_file.h"
#include "estimation/detection/real_import.h"

namespace {

namespace fs = std::filesystem;

void Write(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string SmallPng() {
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(48, 64, CV_8UC1, cv::Scalar(128)), png);
  return std::string(png.begin(), png.end());
}

const char kPose[] = "rows: 6\ncols: 1\ndata:\n  - [0.3]\n  - [0.0]\n  - [0.3]\n  - [3.0]\n  - [0.0]\n  - [0.4]\n";
const char kCamera[] = "<root><camera><px>600</px><py>600</py><u0>32</u0><v0>24</v0><kud>0</kud></camera></root>\n";
const char kTabb[] = "1\n1 0 0 0\n0 1 0 0\n0 0 1 500\n0 0 0 1\n";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("activecal-fuzz-import-" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  static const std::string png = SmallPng();
  const int mode = data[0] % 4;
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (mode == 3) {
    // An image whose header declares more than 4 Mpx is left to the header
    // fuzzer (decoding it would take the fuzzer's time).
    const auto header = activecal::CheckImageHeader(bytes);
    if (header.ok() && header->width * header->height > 4'000'000) return 0;
  }
  Write(dir / "robot_cali.txt", mode == 0 ? bytes : std::string(kTabb));
  Write(dir / "image00.png", png);
  Write(dir / "franka_pose_rPe_1.yaml", mode == 1 ? bytes : std::string(kPose));
  Write(dir / "franka_camera.xml", mode == 2 ? bytes : std::string(kCamera));
  Write(dir / "franka_image-1.png", mode == 3 ? bytes : png);
  activecal::RealImportOptions options;
  options.dataset_dir = dir.string();
  const activecal::RealSource source =
      mode == 0 ? activecal::RealSource::kTabb : activecal::RealSource::kVispEyeInHand;
  auto result = activecal::ImportRealSet(source, dir.string(), options);
  (void)result;
  return 0;
}
