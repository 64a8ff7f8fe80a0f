#include "estimation/dataset/dataset.h"

#include <glog/logging.h>

namespace activecal {

Camera NominalCamera(int width, int height) {
  Camera camera;
  camera.focal_length = width;
  camera.scale_x = 1.0;
  camera.cx = 0.5 * (width - 1);
  camera.cy = 0.5 * (height - 1);
  camera.pixel_pitch_x = camera.pixel_pitch_y = 1.0;
  camera.width = width;
  camera.height = height;
  return camera;
}

bool ValidFrameName(const std::string& name) {
  if (name.empty() || name.size() > 255) return false;
  const auto letter = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); };
  if (!letter(name[0]) && name[0] != '_' && name[0] != '/') return false;
  for (char c : name)
    if (!letter(c) && !(c >= '0' && c <= '9') && c != '_' && c != '/') return false;
  return true;
}

const char* HandEyeSetupName(HandEyeSetup setup) {
  return setup == HandEyeSetup::kEyeToHand ? "eye_to_hand" : "eye_in_hand";
}

Rigid3d ObservationBaseFromHand(const RobotModel& robot, const Observation& observation,
                                const Eigen::VectorXd* joint_offsets) {
  if (observation.base_from_hand) return *observation.base_from_hand;
  CHECK(observation.joints.has_value()) << "observation has neither joints nor base_from_hand";
  if (joint_offsets != nullptr) return BaseFromHand(robot, *observation.joints, *joint_offsets);
  return BaseFromHand(robot, *observation.joints);
}

}  // namespace activecal
