// A progress bar on stderr: trials done, rate and time left. Redrawn in place
// on a terminal; plain periodic lines when stderr is not a terminal (CI logs).
#ifndef ACTIVECAL_APPS_COMMON_PROGRESS_H_
#define ACTIVECAL_APPS_COMMON_PROGRESS_H_

#include <chrono>
#include <string>

namespace activecal::app {

class Progress {
 public:
  // `quiet` silences it; `label` prefixes every line; `unit` names what is
  // counted.
  Progress(std::string label, bool quiet, std::string unit = "trials");
  // Reports `done` of `total`; cheap to call often (redraws at most 10 times
  // a second on a terminal, every 10 % or 10 s otherwise).
  void Update(int done, int total);
  // Ends the bar with a final line.
  void Finish(int done, int total);

 private:
  std::string Line(int done, int total) const;

  std::string label_;
  std::string unit_;
  bool quiet_ = false;
  bool terminal_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
  int last_decile_ = -1;
};

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_PROGRESS_H_
