#include "apps/common/run_info.h"

#include <cstdint>
#include <cstdio>
#include <fstream>

#ifndef ACTIVECAL_GIT_REVISION
#define ACTIVECAL_GIT_REVISION "unknown"
#endif

namespace activecal::app {

std::string GitRevision() { return ACTIVECAL_GIT_REVISION; }

std::string HashFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "missing";
  uint64_t h = 1469598103934665603ULL;
  char buf[65536];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ULL;
    }
  }
  char out[17];
  std::snprintf(out, sizeof(out), "%016llx", static_cast<unsigned long long>(h));
  return out;
}

}  // namespace activecal::app
