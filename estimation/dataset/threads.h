// Work spread over a few threads: the closed form's searches
// (estimation/closed_form/chain_closed_form.cc) and the detection of a
// dataset's images (estimation/detection/image_detection.cc). Each caller
// writes into its own slot per index and assembles in index order, so its
// result does not depend on the thread count.
#ifndef ACTIVECAL_ESTIMATION_DATASET_THREADS_H_
#define ACTIVECAL_ESTIMATION_DATASET_THREADS_H_

#include <cstddef>
#include <functional>

namespace activecal {

// Calls work(i) for every i in [0, n), on up to `threads` threads (this one
// among them; fewer when the system gives no more). An exception in any is
// rethrown here after all have ended (the lowest thread's first); the
// indices not yet started when it was thrown are still run by the others.
void ForEachOnThreads(size_t n, int threads, const std::function<void(size_t)>& work);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DATASET_THREADS_H_
