#include "estimation/experiments/parallel_trials.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

#include <opencv2/core/utility.hpp>

namespace activecal {

void RunTrials(int total, int threads, const std::function<void(int)>& trial,
               const std::function<bool()>& should_stop, const std::function<void(int, int)>& progress) {
  const int opencv_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  std::atomic<int> next{0};
  std::mutex progress_mutex;
  int done = 0;
  auto worker = [&]() {
    for (int job = next++; job < total; job = next++) {
      if (should_stop && should_stop()) break;
      trial(job);
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(++done, total);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, total); ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  cv::setNumThreads(opencv_threads);
}

}  // namespace activecal
