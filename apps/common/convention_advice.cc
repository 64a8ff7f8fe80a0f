#include "apps/common/convention_advice.h"

namespace activecal::app {
namespace {

const char* Other(PoseDirection d) {
  return d == PoseDirection::kBaseFromHand ? "hand_from_base" : "base_from_hand";
}
const char* Other(HandEyeSetup s) { return s == HandEyeSetup::kEyeInHand ? "eye_to_hand" : "eye_in_hand"; }

}  // namespace

std::string ImportAdvice(const ConventionCheckSummary& check, const ImportReading& r) {
  if (r.from_joints) {
    switch (check.fix) {
      case ConventionFix::kPoseDirection:
      case ConventionFix::kSetup:
        // The arm fixes the direction: poses that fit only inverted are the
        // other setup's.
        return std::string("the setup looks like ") + Other(r.setup) + ": pass --setup=" + Other(r.setup);
      case ConventionFix::kDirectionAndMillimetres:
        return std::string("the setup looks like ") + Other(r.setup) + " and the arm's lengths like millimetres: " +
               "pass --setup=" + Other(r.setup) + " and give the URDF or DH table in metres";
      case ConventionFix::kMillimetres:
        return "the arm's lengths look like millimetres: give the URDF or DH table in metres";
      case ConventionFix::kMetres:
        return "the arm's lengths look 1000 times too small: give the URDF or DH table in metres";
      case ConventionFix::kTransposed:
        return "the arm's rotations look transposed: check the DH table's convention (standard or modified) or "
               "the URDF's joint axes";
      case ConventionFix::kJointsInDegrees:
        return "the joint angles look like degrees: pass --pose_angle_units=deg";
      default:
        break;
    }
  }
  switch (check.fix) {
    case ConventionFix::kNone:
      return "";
    case ConventionFix::kPoseDirection:
      return std::string("poses look like ") + Other(r.poses_are) + ": pass --poses_are=" + Other(r.poses_are);
    case ConventionFix::kSetup:
      return std::string("the setup looks like ") + Other(r.setup) + ": pass --setup=" + Other(r.setup);
    case ConventionFix::kTransposed:
      return std::string("the rotations look transposed (written column by column): pass "
                         "--pose_rotations_transposed=") + (r.transposed ? "false" : "true");
    case ConventionFix::kMillimetres:
      return "the translations look like millimetres: pass --pose_units=mm";
    case ConventionFix::kMetres:
      return "the translations look like metres: pass --pose_units=m";
    case ConventionFix::kDirectionAndMillimetres:
      return std::string("poses look like ") + Other(r.poses_are) + " in millimetres: pass --poses_are=" +
             Other(r.poses_are) + " --pose_units=mm";
    case ConventionFix::kJointsInDegrees:
      return "the joint angles look like degrees: give them in radians";
    case ConventionFix::kReread:
      return "the poses' numbers look read the wrong way: pass " + check.reread_flags;
  }
  return "";
}

std::string DatasetAdvice(const ConventionCheckSummary& check, const Dataset& dataset) {
  const char* setup = HandEyeSetupName(dataset.robot.setup);
  switch (check.fix) {
    case ConventionFix::kNone:
      return "";
    case ConventionFix::kPoseDirection:
      return "the observations' poses look inverted: re-import with the other --poses_are (base_from_hand <-> "
             "hand_from_base), or invert every observations[i].base_from_hand";
    case ConventionFix::kSetup:
      return std::string("the setup looks like ") + Other(dataset.robot.setup) + ", not " + setup +
             ": re-import with --setup=" + Other(dataset.robot.setup);
    case ConventionFix::kTransposed:
      return "the observations' rotations look transposed: re-import with --pose_rotations_transposed=true, or "
             "transpose every observations[i].base_from_hand.rotation";
    case ConventionFix::kMillimetres:
      return "the observations' translations look like millimetres: re-import with --pose_units=mm, or divide "
             "every observations[i].base_from_hand.translation by 1000 (the contract is in metres)";
    case ConventionFix::kMetres:
      return "the observations' translations look 1000 times too small: re-import with --pose_units=m";
    case ConventionFix::kDirectionAndMillimetres:
      return "the observations' poses look inverted and in millimetres: re-import with the other --poses_are and "
             "--pose_units=mm";
    case ConventionFix::kJointsInDegrees:
      return "the observations' joint angles look like degrees: the contract is in radians (multiply by pi/180)";
    case ConventionFix::kReread:
      return "the observations' poses look read the wrong way: re-import with " + check.reread_flags;
  }
  return "";
}

}  // namespace activecal::app
