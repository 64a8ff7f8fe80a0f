// What a calibration target is, as the dataset's `landmark: target: {...}`
// describes it (datasets/FORMAT.md). Kept apart from estimation/targets.h
// (the detectors) so that the dataset structs can hold one without pulling
// in OpenCV's aruco module.
#ifndef ACTIVECAL_ESTIMATION_TARGET_DESCRIPTION_H_
#define ACTIVECAL_ESTIMATION_TARGET_DESCRIPTION_H_

namespace activecal {

// kIrl2001 is the paper's landmark (estimation/render.h, Irl2001Landmark);
// the others are OpenCV's standard targets (estimation/targets.h).
enum class TargetType { kChessboard, kCharuco, kAprilTag, kCircleGrid, kIrl2001 };

struct TargetDescription {
  TargetType type = TargetType::kChessboard;
  int rows = 0, cols = 0;  // see estimation/targets.h for what they count
  double square = 0.0;     // square side or centre spacing, m
  double marker = 0.0;     // charuco marker side / apriltag tag side, m
  double radius = 0.0;     // circle_grid circle radius, m
  int dictionary = 0;      // charuco: OpenCV aruco dictionary id (0 = DICT_4X4_50)
  int first_id = 0;        // apriltag: id of the first tag
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_TARGET_DESCRIPTION_H_
