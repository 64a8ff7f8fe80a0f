#include "apps/common/run_info.h"

#include "estimation/dataset/dataset_io.h"

#ifndef ACTIVECAL_GIT_REVISION
#define ACTIVECAL_GIT_REVISION "unknown"
#endif

namespace activecal::app {

std::string GitRevision() { return ACTIVECAL_GIT_REVISION; }

std::string HashFile(const std::string& path) { return activecal::HashFile(path); }

}  // namespace activecal::app
