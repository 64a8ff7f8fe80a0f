// Fuzzes the dataset reader: any bytes as dataset.yaml must give a dataset or
// a Status, never a crash, an abort, an uncaught exception or a sanitizer
// report.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "estimation/dataset/dataset_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = [] {
    const std::string d = std::filesystem::temp_directory_path().string() + "/activecal-fuzz-" +
                          std::to_string(getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  {
    std::ofstream out(dir + "/dataset.yaml", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  activecal::DatasetReadOptions options;
  options.check_images = false;
  // Writing back is left to the round-trip tests: the atomic writer's fsync
  // would cut the fuzzer's rate tenfold.
  auto dataset = activecal::ReadDataset(dir, options);
  (void)dataset;
  return 0;
}
