// A recorded robot as a ROS 1 bag, written by Debian's rosbag library
// (rosbag::Bag::write with the generated sensor_msgs and tf2_msgs types),
// not by the project's reader: the hand stops at each view's pose for
// `still_s`, then moves to the next over `move_s` (a smooth start and stop);
// /tf carries base_link -> tool0 at `tf_hz`, /tf_static world -> base_link
// and tool0 -> camera; the camera publishes at `camera_hz` the view it sees
// (while moving, the last view's image: stale pixels with a changing pose,
// which a kept moving frame would pair wrongly; or every frame rendered at
// its exposure's pose), each image's stamp
// `stamp_late_s` after its exposure, with camera_info, and joint_states.
#ifndef ACTIVECAL_TESTS_ESTIMATION_RECORDING_ROS1_BAG_WRITER_H_
#define ACTIVECAL_TESTS_ESTIMATION_RECORDING_ROS1_BAG_WRITER_H_

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>

#include "geometry/camera.h"
#include "geometry/rigid3.h"

namespace activecal::testing {

struct RecordedRobot {
  std::vector<cv::Mat> views;           // 8-bit grey images, one per view
  std::vector<std::vector<uint8_t>> png;  // the same as PNG files' bytes (compressed topics)
  std::vector<Rigid3d> base_from_hand;  // per view
  Camera camera;
  double start_s = 100.0;
  double still_s = 0.8;
  double move_s = 0.6;
  double tf_hz = 100.0;
  double camera_hz = 5.0;
  double camera_phase_s = 0.033;  // the first exposure after start_s
  double stamp_late_s = 0.0;
  bool compressed = false;        // sensor_msgs/CompressedImage (PNG) instead of Image
  // When set, every frame is rendered at the hand's true pose at its
  // exposure (moving frames too) instead of showing the last view.
  std::function<cv::Mat(const Rigid3d& base_from_hand)> render;
  // When set, applied to each frame's image (its exposure's index): a
  // blur, say.
  std::function<cv::Mat(const cv::Mat& image, int exposure)> filter;
  // When set, /joint_states carries these joints' positions at each tick
  // (else one placeholder joint holding the view's number).
  std::vector<std::string> joint_names;
  std::function<std::vector<double>(double t)> joints_at;
  std::string image_topic = "/camera/image_raw";
};

// The hand's true pose at time t, and whether it is at rest (in a still
// interval); `view` the view whose image the camera sees.
inline Rigid3d HandAt(const RecordedRobot& r, double t, bool* still, int* view) {
  const double period = r.still_s + r.move_s;
  const int n = static_cast<int>(r.base_from_hand.size());
  double u = (t - r.start_s) / period;
  int k = static_cast<int>(std::floor(u));
  if (k < 0) k = 0;
  if (k >= n - 1) {
    *still = true;
    *view = n - 1;
    return r.base_from_hand[n - 1];
  }
  const double in = t - r.start_s - k * period;
  *view = k;
  if (in <= r.still_s) {
    *still = true;
    return r.base_from_hand[k];
  }
  *still = false;
  const double s = (in - r.still_s) / r.move_s;
  const double w = s * s * (3.0 - 2.0 * s);
  const Rigid3d& a = r.base_from_hand[k];
  const Rigid3d& b = r.base_from_hand[k + 1];
  return Rigid3d(a.rotation.slerp(w, b.rotation), (1.0 - w) * a.translation + w * b.translation);
}

inline double RecordingEnd(const RecordedRobot& r) {
  return r.start_s + (r.still_s + r.move_s) * (static_cast<double>(r.base_from_hand.size()) - 1.0) + r.still_s;
}

inline geometry_msgs::TransformStamped Stamped(const std::string& parent, const std::string& child, double t,
                                               const Rigid3d& p) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = ros::Time(t);
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform.translation.x = p.translation.x();
  m.transform.translation.y = p.translation.y();
  m.transform.translation.z = p.translation.z();
  m.transform.rotation.x = p.rotation.x();
  m.transform.rotation.y = p.rotation.y();
  m.transform.rotation.z = p.rotation.z();
  m.transform.rotation.w = p.rotation.w();
  return m;
}

// The true exposure times of the camera's frames, in order.
inline std::vector<double> ExposureTimes(const RecordedRobot& r) {
  std::vector<double> times;
  for (int j = 0;; ++j) {
    const double t = r.start_s + r.camera_phase_s + j / r.camera_hz;
    if (t > RecordingEnd(r)) break;
    times.push_back(t);
  }
  return times;
}

inline void WriteRos1Bag(const RecordedRobot& r, const std::string& path,
                         uint32_t compression = rosbag::compression::Uncompressed) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(static_cast<rosbag::CompressionType>(compression));
  const double end = RecordingEnd(r);
  {
    tf2_msgs::TFMessage statics;
    statics.transforms.push_back(Stamped("world", "base_link", r.start_s, Rigid3d::Identity()));
    statics.transforms.push_back(
        Stamped("tool0", "camera", r.start_s, Rigid3d(Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5), {0.0, 0.0, 0.1})));
    bag.write("/tf_static", ros::Time(r.start_s), statics);
  }
  const std::vector<double> exposures = ExposureTimes(r);
  size_t next_image = 0;
  const int ticks = static_cast<int>(std::floor((end - r.start_s) * r.tf_hz)) + 1;
  for (int i = 0; i <= ticks; ++i) {
    const double t = r.start_s + i / r.tf_hz;
    // The camera's messages due before this tick, in receive order.
    while (next_image < exposures.size() && exposures[next_image] + r.stamp_late_s <= t) {
      const double exposure = exposures[next_image];
      bool still = false;
      int view = 0;
      const Rigid3d exposed = HandAt(r, exposure, &still, &view);
      const ros::Time stamp(exposure + r.stamp_late_s);
      cv::Mat image = r.render ? r.render(exposed) : r.views[view];
      if (r.filter) image = r.filter(image, static_cast<int>(next_image));
      if (r.compressed) {
        sensor_msgs::CompressedImage m;
        m.header.stamp = stamp;
        m.header.frame_id = "camera";
        m.format = "png";
        if (r.render || r.filter) {
          cv::imencode(".png", image, m.data);
        } else {
          m.data = r.png[view];
        }
        bag.write(r.image_topic, stamp, m);
      } else {
        sensor_msgs::Image m;
        m.header.stamp = stamp;
        m.header.frame_id = "camera";
        m.height = image.rows;
        m.width = image.cols;
        m.encoding = "mono8";
        m.step = image.cols;
        m.data.assign(image.data, image.data + image.total());
        bag.write(r.image_topic, stamp, m);
      }
      sensor_msgs::CameraInfo info;
      info.header.stamp = stamp;
      info.header.frame_id = "camera";
      info.width = image.cols;
      info.height = image.rows;
      info.distortion_model = "plumb_bob";
      info.D = {0.0, 0.0, 0.0, 0.0, 0.0};
      const cv::Matx33d k = ToOpenCvCameraMatrix(r.camera);
      info.K = {k(0, 0), k(0, 1), k(0, 2), k(1, 0), k(1, 1), k(1, 2), k(2, 0), k(2, 1), k(2, 2)};
      info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
      info.P = {k(0, 0), 0.0, k(0, 2), 0.0, 0.0, k(1, 1), k(1, 2), 0.0, 0.0, 0.0, 1.0, 0.0};
      bag.write("/camera/camera_info", stamp, info);
      ++next_image;
    }
    bool still = false;
    int view = 0;
    const Rigid3d hand = HandAt(r, t, &still, &view);
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(Stamped("base_link", "tool0", t, hand));
    bag.write("/tf", ros::Time(t), tf);
    sensor_msgs::JointState joints;
    joints.header.stamp = ros::Time(t);
    if (r.joints_at) {
      joints.name = r.joint_names;
      joints.position = r.joints_at(t);
    } else {
      joints.name = {"joint_1"};
      joints.position = {static_cast<double>(view)};
    }
    bag.write("/joint_states", ros::Time(t), joints);
  }
  bag.close();
}

}  // namespace activecal::testing

#endif  // ACTIVECAL_TESTS_ESTIMATION_RECORDING_ROS1_BAG_WRITER_H_
