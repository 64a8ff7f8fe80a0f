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
  google::InitGoogleLogging(g_program.c_str());
}

const std::string& ProgramName() { return g_program; }

int Fail(const std::string& message) {
  std::cerr << g_program << ": error: " << message << std::endl;
  return 1;
}

}  // namespace activecal::app
