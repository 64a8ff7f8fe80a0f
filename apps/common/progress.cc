#include "apps/common/progress.h"

#include <cstdio>

#include <unistd.h>

#include "apps/common/user_stderr.h"

namespace activecal::app {

Progress::Progress(std::string label, bool quiet, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), quiet_(quiet), terminal_(isatty(UserStderrFd()) == 1),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

std::string Progress::Line(int done, int total) const {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0.0 ? done / elapsed : 0.0;
  const double left = rate > 0.0 ? (total - done) / rate : 0.0;
  const int width = 30;
  const int filled = total > 0 ? width * done / total : width;
  std::string bar(filled, '#');
  bar += std::string(width - filled, '.');
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%s [%s] %d/%d %s, %.1f/s, %.0f s left", label_.c_str(),
                bar.c_str(), done, total, unit_.c_str(), rate, left);
  return buf;
}

void Progress::Update(int done, int total) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (terminal_) {
    if (done < total && now - last_draw_ < std::chrono::milliseconds(100)) return;
    WriteUserStderr("\r" + Line(done, total) + "\033[K");
  } else {
    const int decile = total > 0 ? 10 * done / total : 10;
    if (decile == last_decile_ && now - last_draw_ < std::chrono::seconds(10)) return;
    last_decile_ = decile;
    WriteUserStderr(Line(done, total) + "\n");
  }
  last_draw_ = now;
}

void Progress::Finish(int done, int total) {
  if (quiet_) return;
  if (terminal_) {
    WriteUserStderr("\r" + Line(done, total) + "\033[K\n");
  } else if (last_decile_ != 10) {
    WriteUserStderr(Line(done, total) + "\n");
  }
}

}  // namespace activecal::app
