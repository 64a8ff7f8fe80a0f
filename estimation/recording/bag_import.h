// A recording as hand-eye data: the still frames of a ROS 1 bag, a ROS 2
// bag (.db3) or an MCAP file (estimation/recording/bag_sources.h), each
// with the hand's pose looked up in /tf at its stamp.
//
//   ExtractStillFrames  reads the recording's image topic (sensor_msgs/Image:
//                       mono8, mono16 / 16UC1, bgr8, rgb8, bgra8, rgba8;
//                       sensor_msgs/CompressedImage: JPEG, PNG), its
//                       camera_info topic (sensor_msgs/CameraInfo) and
//                       /tf, /tf_static (tf2_msgs/TFMessage) in one pass,
//                       looks base_from_hand up at each image's stamp plus
//                       the time offset (tf2::BufferCore, interpolated),
//                       keeps one still frame per still period (where
//                       /tf is dense enough around it: max_tf_gap_s)
//                       (estimation/recording/still_frames.h) and writes the
//                       kept images into a folder, lossless (raw images as
//                       PNG, compressed ones as their own bytes), with the
//                       poses and the camera as text the folder importer
//                       reads (estimation/detection/folder_import.h).
//
// The containers are read by bag_sources.h; the messages' bytes (ROS 1
// serialization or CDR) are parsed here, every length checked against the
// bytes left before anything is allocated, since rosbag's generated
// deserializers resize to whatever a length field claims; the poses are
// tf2's BufferCore lookups. Memory holds
// the transforms of the last `tf_cache_s` seconds and the images whose
// window is not yet covered by /tf, whatever the bag's length.
//
// Times are seconds on the bags' clocks; `time_offset_s` is added to each
// image's stamp to give the robot's time of the exposure (a camera whose
// stamps are 30 ms late has an offset of -0.030 s).
#ifndef ACTIVECAL_ESTIMATION_RECORDING_BAG_IMPORT_H_
#define ACTIVECAL_ESTIMATION_RECORDING_BAG_IMPORT_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimation/dataset/dataset.h"
#include "estimation/recording/still_frames.h"
#include "estimation/recording/time_offset.h"
#include "geometry/camera.h"
#include "kinematics/urdf_chain.h"
#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal {

struct BagImportOptions {
  std::string bag;                 // the .bag, .db3 (or rosbag2 folder) or .mcap
  std::string image_topic;         // required
  std::string camera_info_topic;   // optional: nominal intrinsics from its first message
  std::string base_frame;          // the TF frames of base_from_hand (required without `arm`)
  std::string hand_frame;
  // Or the hand's pose through this arm's chain from `joint_states_topic`
  // (sensor_msgs/JointState, matched by the chain's joint names, positions
  // interpolated linearly between messages; radians, metres): /tf is then
  // not read, and the kept frames' joint angles are returned too.
  std::shared_ptr<const UrdfChain> arm;
  std::string joint_states_topic = "/joint_states";
  double time_offset_s = 0.0;      // added to image stamps (robot time of the exposure)
  StillFrameOptions still;
  // The offset estimated too (estimation/recording/time_offset.h), around
  // time_offset_s: needs the target, and decodes the frames in which the
  // hand turns. The camera: `camera`, else the camera_info topic's, else
  // f = image width and the centre.
  bool estimate_time_offset = false;
  TimeOffsetOptions offset;
  std::optional<TargetDescription> target;
  std::optional<Camera> camera;
  double tf_cache_s = 30.0;        // transforms kept behind the newest, s
  // The longest interval between the /tf samples of the moving transforms
  // of base_frame -> hand_frame around a frame's window: beyond it the pose
  // is interpolated over a gap in which the hand may have moved unseen,
  // and the frame is left out.
  double max_tf_gap_s = 0.1;
  // The sharpness a kept frame needs: the variance of its grey image's
  // Laplacian (grey levels squared; 0: not checked). A blurred first
  // still frame is passed over for the next still frame of the same stop.
  double min_sharpness = 0.0;
  Status Validate() const;
};

// What became of one image message.
struct BagFrame {
  double stamp_s = 0.0;      // the image's header stamp
  bool kept = false;
  std::string file;          // the written image's name in the frames folder (kept)
  double moved_m = 0.0;      // the hand's largest move over the window
  double turned_rad = 0.0;
  double tf_gap_s = 0.0;     // the longest interval between /tf samples of the chain over its window
  double sharpness = -1.0;   // the Laplacian's variance, where measured (min_sharpness > 0)
  std::string reason;        // why left out
};

struct BagExtraction {
  std::string format;               // "ROS 1 bag V2.0", "ROS 2 bag (SQLite .db3)", "MCAP"
  std::vector<BagFrame> frames;     // every image message, in the bag's order
  std::vector<Rigid3d> base_from_hand;  // of the kept frames, in order
  std::string poses_text;           // base_from_hand, matrix4x4 row by row, one kept frame per line
  std::string joints_text;          // with an arm: the kept frames' joint angles, one row each (chain order)
  std::string camera_info_text;     // the CameraInfo as echoed (K, D, width, height); "" without one
  std::string image_encoding;       // of the first image ("mono8", "jpeg")
  int kept = 0;
  double bag_seconds = 0.0;         // the span of the image stamps
  std::optional<TimeOffsetEstimate> time_offset;  // when estimated
  int offset_frames_decoded = 0;    // images decoded for the estimate
};

// Reads `options.bag` and writes the kept images into `frames_dir` (which
// exists) as 000000.png, 000001.jpg, ... in stamp order. Errors name the
// bag, the topic or the message and the reason; no still frame at all is an
// error naming the first frame's reason and the frames /tf knows.
StatusOr<BagExtraction> ExtractStillFrames(const BagImportOptions& options, const std::string& frames_dir);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_RECORDING_BAG_IMPORT_H_
