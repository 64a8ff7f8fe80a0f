// Trials of a Monte Carlo experiment run on `threads` workers, each taking
// the next trial index; a trial's result depends on its index alone (its
// seed derives from it), so the thread count never changes a number.
#ifndef ACTIVECAL_ESTIMATION_EXPERIMENTS_PARALLEL_TRIALS_H_
#define ACTIVECAL_ESTIMATION_EXPERIMENTS_PARALLEL_TRIALS_H_

#include <functional>

namespace activecal {

// Runs trial(0) .. trial(total - 1). `should_stop` (may be empty) is polled
// before each trial: once it fires no further trial starts. `progress(done,
// total)` (may be empty) is called after each trial, under a lock.
// OpenCV's own thread pool is held at one thread meanwhile: it splits
// reductions by the threads it finds free, so with trials already in
// parallel its results could depend on the load.
void RunTrials(int total, int threads, const std::function<void(int)>& trial,
               const std::function<bool()>& should_stop, const std::function<void(int, int)>& progress);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_EXPERIMENTS_PARALLEL_TRIALS_H_
