// Readers of dataset sections (datasets/FORMAT.md) that other files share: a
// scenario file's camera, landmark and robot have a dataset's keys
// (estimation/simulation/simulate.h). Each fails with a yaml::ParseError
// naming the key path, as every reader of estimation/io/yaml_reader.h.
#ifndef ACTIVECAL_ESTIMATION_DATASET_SECTION_READERS_H_
#define ACTIVECAL_ESTIMATION_DATASET_SECTION_READERS_H_

#include <string>
#include <vector>

#include "estimation/dataset/dataset.h"
#include "estimation/dataset/target_description.h"
#include "estimation/io/yaml_reader.h"
#include "geometry/camera.h"
#include "kinematics/dh_arm.h"

namespace activecal {

// camera.image_size: [width, height], integers, both positive, each side at
// most limits::kMaxImageSide and width x height at most
// limits::kMaxImagePixels (estimation/io/input_guard.h).
void ParseImageSize(const yaml::Node& size, int* width, int* height);
// The contract's poses (datasets/FORMAT.md, "Conventions": Poses):
// {rotation: 3 rows, translation} or {quaternion_wxyz: [w, x, y, z] |
// quaternion_xyzw: [x, y, z, w], translation}. A rotation (or quaternion
// norm) off by more than 1e-6 but at most 1e-3 is re-orthonormalised and
// counted, so that a file written with rounded numbers reads with one
// warning instead of being refused; beyond 1e-3 it is refused.
class PoseReader {
 public:
  Rigid3d Read(const yaml::Node& node);
  // One line naming the count and the first such pose, or nothing.
  std::vector<std::string> Warnings(const std::string& file) const;

 private:
  int repaired_ = 0;
  std::string first_;  // "key: what"
};

// camera.pixel_pitch: [dx, dy] in m/px, both positive.
void ParsePixelPitch(const yaml::Node& pitch, Camera* camera);

// A landmark's listed features, appended to `landmark`: points, segments
// (two different ids among all its points so far), circles (non-zero normal,
// kept as given) and spheres. Absent lists are empty.
void ParseLandmarkFeatures(const yaml::Node& node, LandmarkSection* landmark);

// One row of robot.arm_dh (standard DH, optional [min, max] limits with
// min <= max); theta_offset may be left out (0) where the file allows it.
DhJoint ParseDhJoint(const yaml::Node& node, bool theta_offset_optional = false);

// landmark.target (datasets/FORMAT.md, "Extensions"): {type, rows, cols,
// square, marker, radius, dictionary, first_id} with the keys its type needs,
// checked by ValidateTarget (estimation/dataset/target_layout.h).
TargetDescription ParseTargetDescription(const yaml::Node& node);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_DATASET_SECTION_READERS_H_
