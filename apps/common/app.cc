#include "apps/common/app.h"

#include <iostream>

#include <gflags/gflags.h>
#include <glog/logging.h>

namespace activecal::app {
namespace {
std::string g_program = "activecal";
}

void Init(int* argc, char*** argv, const std::string& usage) {
  const std::string path = (*argc > 0) ? (*argv)[0] : "activecal";
  g_program = path.substr(path.find_last_of('/') + 1);
  gflags::SetUsageMessage(usage);
  gflags::ParseCommandLineFlags(argc, argv, true);
  FLAGS_logtostderr = true;
  // The programs speak through their own one-line messages; Ceres' internal
  // warnings (e.g. a Levenberg-Marquardt step it retries with more damping
  // while refining a poor seed) would only be noise on stderr. Errors and
  // CHECK failures still print; --minloglevel=0 shows everything.
  if (gflags::GetCommandLineFlagInfoOrDie("minloglevel").is_default) FLAGS_minloglevel = google::GLOG_ERROR;
  google::InitGoogleLogging(g_program.c_str());
}

const std::string& ProgramName() { return g_program; }

int Fail(const std::string& message) {
  std::cerr << g_program << ": error: " << message << std::endl;
  return 1;
}

}  // namespace activecal::app
