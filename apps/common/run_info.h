// What a program's output folder records about the run that made it:
// the git revision of the source tree (at build time) and input hashes.
#ifndef ACTIVECAL_APPS_COMMON_RUN_INFO_H_
#define ACTIVECAL_APPS_COMMON_RUN_INFO_H_

#include <string>

namespace activecal::app {

// The source tree's git revision when the program was built ("-modified"
// when tracked files differed from it), or "unknown".
std::string GitRevision();

// The project's version (CMake's PROJECT_VERSION).
std::string ProjectVersion();

// FNV-1a 64-bit hash of a file's bytes as 16 hex digits, or "missing".
std::string HashFile(const std::string& path);

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_RUN_INFO_H_
