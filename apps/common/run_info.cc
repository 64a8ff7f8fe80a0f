#include "apps/common/run_info.h"

#include "estimation/dataset/dataset_io.h"
#include "git_revision.h"  // generated at every build (apps/common/git_revision.cmake)

#ifndef ACTIVECAL_GIT_REVISION
#define ACTIVECAL_GIT_REVISION "unknown"
#endif
#ifndef ACTIVECAL_VERSION
#define ACTIVECAL_VERSION "unknown"
#endif

namespace activecal::app {

std::string GitRevision() { return ACTIVECAL_GIT_REVISION; }

std::string ProjectVersion() { return ACTIVECAL_VERSION; }

std::string HashFile(const std::string& path) { return activecal::HashFile(path); }

}  // namespace activecal::app
