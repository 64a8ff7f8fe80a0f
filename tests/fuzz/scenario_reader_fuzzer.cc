// Fuzzes the scenario reader (estimation/simulation/simulate.h ReadScenario,
// through the input guard and the YAML layer's event pass): any bytes as a
// scenario file must give a scenario or a Status, never a crash, an abort,
// an uncaught exception, a hang or a sanitizer report.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "estimation/simulation/simulate.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = [] {
    const std::string d = std::filesystem::temp_directory_path().string() + "/activecal-fuzz-scenario-" +
                          std::to_string(getpid());
    std::filesystem::create_directories(d);
    return d + "/scenario.yaml";
  }();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  auto scenario = activecal::ReadScenario(path);
  (void)scenario;
  return 0;
}
