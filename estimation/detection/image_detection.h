// From an image dataset to a feature dataset: the detector runs on every
// observation that names an image but gives no features, and the features
// it finds fill the observation in. The target to look for is the
// dataset's `landmark.target` (datasets/FORMAT.md): irl2001 (the paper's
// landmark, estimation/detection/irl_detector.h) or an OpenCV target
// (estimation/detection/targets.h).
//
// Bad images (unreadable, empty, a size other than camera.image_size, target
// absent or cut off by the border) are left out of the dataset, each with one
// warning naming the image and the reason; the count is in the summary. Only
// when no observation is left is it an error.
//
// Every image is read through the input guard and its header checked before
// it is decoded (estimation/detection/image_file.h).
//
// Detections are cached in a JSON file (detections.json beside the result):
// one record per image with the FNV-1a hash of its bytes. A later run reuses
// a record whose image path and hash agree and which was made with the same
// target, detector settings, camera.image_size (and nominal camera, when it
// undistorts), after validating it as the dataset's observations are
// (datasets/FORMAT.md, "Image datasets"); it detects the rest.
#ifndef ACTIVECAL_ESTIMATION_DETECTION_IMAGE_DETECTION_H_
#define ACTIVECAL_ESTIMATION_DETECTION_IMAGE_DETECTION_H_

#include <functional>
#include <string>
#include <vector>

#include "estimation/dataset/dataset.h"
#include "estimation/detection/targets.h"
#include "geometry/status.h"

namespace activecal {

inline constexpr const char* kDetectionsFormat = "activecal-detections/1";

struct ImageDetectionOptions {
  TargetDetectOptions detect;  // detector settings (chessboard detector, segments, ...)
  // irl2001: undistort edge points with the dataset's nominal camera before
  // fitting lines (removes the bias of straight lines on curved edges).
  bool undistort_with_nominal_camera = true;
  std::string cache_path;      // detections.json to read and write; empty: no cache
  // Write the cache to cache_path when every image is done. A program that
  // writes its outputs together (apps/common/output_transaction.h) turns
  // this off and writes ImageDetectionSummary::cache_json itself.
  bool write_cache = true;
  // Images read, decoded and detected side by side (>= 1). The result
  // (features, records, warnings and their order) is the same for any
  // count; each thread holds one decoded image at a time.
  int threads = 1;
  // Polled before each image, from one thread at a time; true stops with the
  // error "interrupted" (the images in progress finish first).
  std::function<bool()> should_stop;
  // Called after each image with the images done and the total, from one
  // thread at a time (a program's progress bar); may be empty.
  std::function<void(int done, int total)> progress;

  Status Validate() const;  // threads >= 1
};

struct ImageDetectionRecord {
  std::string image;  // as the dataset names it
  std::string hash;   // FNV-1a of the file's bytes ("missing" when unreadable)
  bool found = false;
  std::string reason;  // why it was left out; empty when found
  std::string detector;
  std::vector<PointObservation> points;
  std::vector<SegmentObservation> segments;
  std::vector<ConicObservation> conics;
};

struct ImageDetectionSummary {
  int images_total = 0;     // observations that asked for detection
  int images_detected = 0;  // of which the target was found
  int images_left_out = 0;  // of which it was not (removed from the dataset)
  int reused = 0;           // records taken from the cache instead of detected
  bool cache_written = false;
  std::string cache_json;  // the cache's new contents (when cache_path is set)
  std::vector<std::string> warnings;           // one line per image left out, and cache problems
  std::vector<ImageDetectionRecord> records;   // every image that asked, in dataset order
  // For every observation kept, its index in the dataset before images were
  // left out (so reports can find the image of observation i).
  std::vector<int> kept_from;
};

// True when some observation names an image and gives no features.
bool NeedsDetection(const Dataset& dataset);

// Detects the target in every such observation of `dataset` (images relative
// to `dataset_dir`), fills in the features found, and removes the
// observations whose image failed. Errors: options that do not validate, no
// landmark.target, or no observation left (then no cache is written
// either). A cache that cannot be read is a warning, one that cannot be
// written an error (a half-written cache would be reused).
StatusOr<ImageDetectionSummary> DetectDatasetImages(Dataset* dataset, const std::string& dataset_dir,
                                                    const ImageDetectionOptions& options);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DETECTION_IMAGE_DETECTION_H_
