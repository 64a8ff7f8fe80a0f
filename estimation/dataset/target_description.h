// What a calibration target is, as the dataset's `landmark: target: {...}`
// describes it (datasets/FORMAT.md). Only the description: its layout is in
// estimation/dataset/target_layout.h, its detectors in
// estimation/detection/targets.h.
#ifndef ACTIVECAL_ESTIMATION_TARGET_DESCRIPTION_H_
#define ACTIVECAL_ESTIMATION_TARGET_DESCRIPTION_H_

namespace activecal {

// kIrl2001 is the paper's landmark (Irl2001Landmark); the others are
// OpenCV's standard targets.
enum class TargetType { kChessboard, kCharuco, kAprilTag, kCircleGrid, kIrl2001 };

struct TargetDescription {
  TargetType type = TargetType::kChessboard;
  int rows = 0, cols = 0;  // see estimation/dataset/target_layout.h for what they count
  double square = 0.0;     // square side or centre spacing, m
  double marker = 0.0;     // charuco marker side / apriltag tag side, m
  double radius = 0.0;     // circle_grid circle radius, m
  int dictionary = 0;      // charuco: OpenCV aruco dictionary id (0 = DICT_4X4_50)
  int first_id = 0;        // apriltag: id of the first tag
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_TARGET_DESCRIPTION_H_
