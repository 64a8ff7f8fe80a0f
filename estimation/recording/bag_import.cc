#include "estimation/recording/bag_import.h"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <console_bridge/console.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>

#include "estimation/dataset/target_layout.h"
#include "estimation/recording/bag_sources.h"
#include "estimation/detection/targets.h"
#include "estimation/io/image_codec.h"
#include "estimation/io/input_guard.h"

namespace activecal {
namespace {

constexpr uint32_t kMaxImageSide = 1u << 15;
constexpr uint32_t kMaxTransformsPerMessage = 1u << 16;

// The bytes of one serialized message, read field by field; every length is
// checked against the bytes left before it is used. Two encodings: ROS 1's
// (packed, strings without a terminator) and ROS 2's CDR (a 4-byte
// encapsulation header, then each primitive aligned to its size from the
// byte after it, strings counting their terminating NUL); both
// little-endian, as the hosts we build for. Debian's libfastcdr-dev
// (eprosima::fastcdr::Cdr 1.0) reads the same CDR primitives and checks a
// sequence's count against the bytes left; it is not used because the
// parsers below read a message type once for both encodings (only the
// header and the alignment differ), and because fastcdr copies a uint8[]
// sequence (an image's pixels) into a vector where this hands out a
// pointer into the message's bytes.
class Cursor {
 public:
  Cursor(const uint8_t* data, size_t size, bool cdr) : data_(data), size_(size), cdr_(cdr) {
    if (cdr_) {
      // CDR_LE (0x0001) only: a big-endian message is refused as damaged.
      if (size_ < 4 || data_[0] != 0 || data_[1] != 1) {
        size_ = 0;
      } else {
        at_ = origin_ = 4;
      }
    }
  }
  bool cdr() const { return cdr_; }
  bool U8(uint8_t* v) { return Take(v, 1); }
  bool U32(uint32_t* v) { return Take(v, 4); }
  bool F64(double* v) { return Take(v, 8); }
  bool String(std::string* s) {
    uint32_t n = 0;
    if (!U32(&n) || n > left()) return false;
    size_t length = n;
    if (cdr_ && n > 0 && data_[at_ + n - 1] == 0) --length;  // the terminator
    s->assign(reinterpret_cast<const char*>(data_ + at_), length);
    at_ += n;
    return true;
  }
  // A uint8[] array: its bytes in place.
  bool Bytes(const uint8_t** p, uint32_t* n) {
    if (!U32(n) || *n > left()) return false;
    *p = data_ + at_;
    at_ += *n;
    return true;
  }
  size_t left() const { return size_ - at_; }

 private:
  bool Take(void* v, size_t n) {
    if (cdr_ && n > 1) {
      const size_t pad = (n - (at_ - origin_) % n) % n;
      if (pad > left()) return false;
      at_ += pad;
    }
    if (n > left()) return false;
    std::memcpy(v, data_ + at_, n);
    at_ += n;
    return true;
  }
  const uint8_t* data_;
  size_t size_;
  bool cdr_;
  size_t at_ = 0;
  size_t origin_ = 0;
};

struct Header {
  double stamp_s = 0.0;
  std::string frame_id;
};

// ROS 1: seq, time (sec, nsec); ROS 2: builtin_interfaces/Time (int32 sec,
// uint32 nanosec).
bool ReadHeader(Cursor* c, Header* h) {
  uint32_t seq = 0, sec = 0, nsec = 0;
  if (!c->cdr() && !c->U32(&seq)) return false;
  if (!c->U32(&sec) || !c->U32(&nsec)) return false;
  if (nsec >= 1000000000u || (c->cdr() && static_cast<int32_t>(sec) < 0)) return false;
  h->stamp_s = sec + 1e-9 * nsec;
  return c->String(&h->frame_id);
}

std::string Seconds(double s) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.6f s", s);
  return text;
}

// One image message: the pixels (raw images, or compressed ones once
// decoded) and what is written for it: PNG bytes, or a compressed image's
// own bytes.
struct ImageBytes {
  cv::Mat image;                 // BGR, BGRA, 8- or 16-bit grey (empty until decoded for a compressed one)
  std::vector<uint8_t> encoded;  // the file's bytes (raw images: filled by Encode)
  std::string extension;
  std::string encoding;
};

StatusOr<ImageBytes> RawImage(Cursor* c, const std::string& where) {
  uint32_t height = 0, width = 0, step = 0;
  uint8_t bigendian = 0;
  std::string encoding;
  const uint8_t* data = nullptr;
  uint32_t size = 0;
  if (!c->U32(&height) || !c->U32(&width) || !c->String(&encoding) || !c->U8(&bigendian) || !c->U32(&step) ||
      !c->Bytes(&data, &size)) {
    return Status::Error(where + ": not a sensor_msgs/Image (its fields overrun the message)");
  }
  if (width == 0 || height == 0 || width > kMaxImageSide || height > kMaxImageSide)
    return Status::Error(where + ": image size " + std::to_string(width) + " x " + std::to_string(height) +
                         " (expected 1 to " + std::to_string(kMaxImageSide) + " pixels a side)");
  int type = 0, channels = 1, bytes_per_channel = 1;
  const std::string& e = encoding;
  if (e == "mono8" || e == "8UC1") {
    type = CV_8UC1;
  } else if (e == "mono16" || e == "16UC1") {
    type = CV_16UC1;
    bytes_per_channel = 2;
  } else if (e == "bgr8" || e == "rgb8" || e == "8UC3") {
    type = CV_8UC3;
    channels = 3;
  } else if (e == "bgra8" || e == "rgba8" || e == "8UC4") {
    type = CV_8UC4;
    channels = 4;
  } else {
    return Status::Error(where + ": image encoding '" + encoding +
                         "' is not read (mono8, mono16, 16UC1, bgr8, rgb8, bgra8, rgba8)");
  }
  const uint64_t row = static_cast<uint64_t>(width) * channels * bytes_per_channel;
  if (step < row || static_cast<uint64_t>(step) * height > size) {
    return Status::Error(where + ": image data of " + std::to_string(size) + " bytes, step " + std::to_string(step) +
                         ", do not hold " + std::to_string(width) + " x " + std::to_string(height) + " " + encoding +
                         " pixels");
  }
  cv::Mat view(static_cast<int>(height), static_cast<int>(width), type, const_cast<uint8_t*>(data), step);
  ImageBytes out;
  out.image = view.clone();
  if (bytes_per_channel == 2 && bigendian != 0) {
    for (int r = 0; r < out.image.rows; ++r) {
      auto* p = out.image.ptr<uint16_t>(r);
      for (int x = 0; x < out.image.cols; ++x) p[x] = static_cast<uint16_t>((p[x] >> 8) | (p[x] << 8));
    }
  }
  if (e == "rgb8") cv::cvtColor(out.image, out.image, cv::COLOR_RGB2BGR);
  if (e == "rgba8") cv::cvtColor(out.image, out.image, cv::COLOR_RGBA2BGRA);
  out.extension = ".png";
  out.encoding = encoding;
  return out;
}

StatusOr<ImageBytes> CompressedImage(Cursor* c, const std::string& where) {
  std::string format;
  const uint8_t* data = nullptr;
  uint32_t size = 0;
  if (!c->String(&format) || !c->Bytes(&data, &size))
    return Status::Error(where + ": not a sensor_msgs/CompressedImage (its fields overrun the message)");
  ImageBytes out;
  if (size >= 8 && std::memcmp(data, "\x89PNG\r\n\x1a\n", 8) == 0) {
    out.extension = ".png";
    out.encoding = "png";
  } else if (size >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF) {
    out.extension = ".jpg";
    out.encoding = "jpeg";
  } else {
    return Status::Error(where + ": compressed image of format '" + format +
                         "' is neither JPEG nor PNG (its first bytes)");
  }
  out.encoded.assign(data, data + size);
  return out;
}

// An image message's header and image.
StatusOr<ImageBytes> ReadImage(const std::vector<uint8_t>& bytes, bool cdr, bool compressed, const std::string& where) {
  Cursor c(bytes.data(), bytes.size(), cdr);
  Header h;
  if (!ReadHeader(&c, &h)) return Status::Error(where + ": its header does not read");
  return compressed ? CompressedImage(&c, where) : RawImage(&c, where);
}

// 8-bit grey pixels for the detector.
StatusOr<cv::Mat> GreyPixels(const ImageBytes& image, const std::string& where) {
  cv::Mat grey;
  if (image.image.empty()) {
    auto decoded = DecodeImage(std::string(image.encoded.begin(), image.encoded.end()), DecodeAs::kGrey);
    if (!decoded.ok()) return Status::Error(where + ": its " + image.encoding + " bytes " + decoded.message());
    return decoded;
  }
  if (image.image.depth() == CV_16U) {
    cv::normalize(image.image, grey, 0, 255, cv::NORM_MINMAX, CV_8U);
  } else if (image.image.channels() == 3) {
    cv::cvtColor(image.image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.image.channels() == 4) {
    cv::cvtColor(image.image, grey, cv::COLOR_BGRA2GRAY);
  } else {
    grey = image.image;
  }
  return grey;
}

// A CameraInfo's fields as the camera file reader takes an echoed message.
StatusOr<std::string> CameraInfoText(Cursor* c, const std::string& where, std::optional<cv::Matx33d>* k_out) {
  Header h;
  uint32_t height = 0, width = 0, n_d = 0;
  std::string model;
  if (!ReadHeader(c, &h) || !c->U32(&height) || !c->U32(&width) || !c->String(&model) || !c->U32(&n_d) ||
      n_d > 64 || static_cast<size_t>(n_d) * 8 > c->left())
    return Status::Error(where + ": not a sensor_msgs/CameraInfo (its fields overrun the message)");
  std::vector<double> d(n_d), k(9);
  for (double& v : d) c->F64(&v);
  for (double& v : k) {
    if (!c->F64(&v)) return Status::Error(where + ": not a sensor_msgs/CameraInfo (K is cut)");
  }
  if (k[0] > 0.0 && k[4] > 0.0 && std::isfinite(k[2]) && std::isfinite(k[5]))
    *k_out = cv::Matx33d(k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7], k[8]);
  std::ostringstream y;
  y.precision(17);
  y << "header:\n  frame_id: \"" << h.frame_id << "\"\nheight: " << height << "\nwidth: " << width
    << "\ndistortion_model: \"" << model << "\"\nD: [";
  for (size_t i = 0; i < d.size(); ++i) y << (i ? ", " : "") << d[i];
  y << "]\nK: [";
  for (size_t i = 0; i < k.size(); ++i) y << (i ? ", " : "") << k[i];
  y << "]\n";
  return y.str();
}

// /tf and /tf_static messages into the buffer; the newest dynamic stamp.
// The stamps of each moving transform (by child frame), sorted, as far back
// as the transform cache.
using SampleTimes = std::map<std::string, std::deque<double>>;

void AddSample(SampleTimes* samples, const std::string& child, double t, double keep_after) {
  std::deque<double>& times = (*samples)[child];
  if (times.empty() || t > times.back()) {
    times.push_back(t);
  } else if (t != times.back()) {
    times.insert(std::upper_bound(times.begin(), times.end(), t), t);
  }
  while (!times.empty() && times.front() < keep_after) times.pop_front();
}

// The longest interval between consecutive samples of `times` that
// reaches into [from, to] (infinite when the samples do not cover it).
double LongestGap(const std::deque<double>& times, double from, double to) {
  if (times.empty() || times.front() > from || times.back() < to) return std::numeric_limits<double>::infinity();
  auto it = std::upper_bound(times.begin(), times.end(), from);
  --it;  // the last sample at or before `from`
  double gap = 0.0;
  for (; std::next(it) != times.end() && *it < to; ++it) gap = std::max(gap, *std::next(it) - *it);
  return gap;
}

Status AddTransforms(Cursor* c, bool is_static, const std::string& where, tf2::BufferCore* buffer,
                     double* newest_s, std::set<std::string>* frames, SampleTimes* samples, double cache_s) {
  uint32_t n = 0;
  // Each TransformStamped takes at least 76 bytes.
  if (!c->U32(&n) || n > kMaxTransformsPerMessage || static_cast<uint64_t>(n) * 76 > c->left())
    return Status::Error(where + ": not a tf2_msgs/TFMessage (its transform count overruns the message)");
  for (uint32_t i = 0; i < n; ++i) {
    Header h;
    std::string child;
    double t[3], q[4];
    if (!ReadHeader(c, &h) || !c->String(&child) || !c->F64(&t[0]) || !c->F64(&t[1]) || !c->F64(&t[2]) ||
        !c->F64(&q[0]) || !c->F64(&q[1]) || !c->F64(&q[2]) || !c->F64(&q[3])) {
      return Status::Error(where + ": not a tf2_msgs/TFMessage (transform " + std::to_string(i) +
                           " overruns the message)");
    }
    const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    bool finite = std::isfinite(qn);
    for (double v : t) finite = finite && std::isfinite(v);
    if (!finite || std::abs(qn - 1.0) > 1e-3) {
      return Status::Error(where + ": transform " + h.frame_id + " -> " + child +
                           (finite ? ": its quaternion's norm is not 1" : ": not finite"));
    }
    if (h.frame_id.empty() || child.empty() || h.frame_id == child)
      return Status::Error(where + ": transform '" + h.frame_id + "' -> '" + child + "' names no two frames");
    geometry_msgs::TransformStamped msg;
    msg.header.stamp.fromNSec(static_cast<uint64_t>(std::llround(h.stamp_s * 1e9)));
    msg.header.frame_id = h.frame_id;
    msg.child_frame_id = child;
    msg.transform.translation.x = t[0];
    msg.transform.translation.y = t[1];
    msg.transform.translation.z = t[2];
    msg.transform.rotation.x = q[0] / qn;
    msg.transform.rotation.y = q[1] / qn;
    msg.transform.rotation.z = q[2] / qn;
    msg.transform.rotation.w = q[3] / qn;
    buffer->setTransform(msg, "bag", is_static);
    frames->insert(h.frame_id);
    frames->insert(child);
    if (!is_static) {
      *newest_s = std::max(*newest_s, h.stamp_s);
      AddSample(samples, child, h.stamp_s, *newest_s - cache_s);
    }
  }
  return Status::Ok();
}

// A JointState's positions of `names` (in that order); false when the
// message does not read. `missing` names a joint it lacks.
bool JointPositions(Cursor* c, const std::vector<std::string>& names, double* stamp_s, Eigen::VectorXd* q,
                    std::string* missing) {
  Header h;
  uint32_t n = 0;
  if (!ReadHeader(c, &h) || !c->U32(&n) || n > 10000 || static_cast<uint64_t>(n) * 4 > c->left()) return false;
  std::vector<std::string> joint(n);
  for (std::string& name : joint) {
    if (!c->String(&name)) return false;
  }
  uint32_t m = 0;
  if (!c->U32(&m) || m != n || static_cast<uint64_t>(m) * 8 > c->left()) return false;
  std::vector<double> position(m);
  for (double& v : position) c->F64(&v);
  *stamp_s = h.stamp_s;
  q->resize(static_cast<int>(names.size()));
  for (size_t i = 0; i < names.size(); ++i) {
    const auto it = std::find(joint.begin(), joint.end(), names[i]);
    if (it == joint.end()) {
      *missing = names[i];
      return true;
    }
    (*q)(static_cast<int>(i)) = position[static_cast<size_t>(it - joint.begin())];
    if (!std::isfinite((*q)(static_cast<int>(i)))) {
      *missing = names[i] + " (not finite)";
      return true;
    }
  }
  return true;
}

std::string FrameFile(int index, const std::string& extension) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d", index);
  return name + extension;
}

std::string PoseLine(const Rigid3d& p) {
  const Eigen::Matrix3d r = p.RotationMatrix();
  std::string line;
  char v[40];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      std::snprintf(v, sizeof(v), "%.17g ", j < 3 ? r(i, j) : p.translation(i));
      line += v;
    }
  }
  line += "0 0 0 1\n";
  return line;
}

}  // namespace

Status BagImportOptions::Validate() const {
  if (bag.empty()) return Status::Error("the bag: missing");
  if (image_topic.empty()) return Status::Error("the image topic: missing");
  if (arm == nullptr) {
    if (base_frame.empty() || hand_frame.empty()) return Status::Error("the base and hand frames: missing");
    if (base_frame == hand_frame) return Status::Error("the base and hand frames are the same frame");
  } else if (joint_states_topic.empty()) {
    return Status::Error("the joint_states topic: missing");
  }
  if (!std::isfinite(time_offset_s) || std::abs(time_offset_s) > 10.0)
    return Status::Error("the time offset: expected -10 to 10 s");
  if (!(tf_cache_s >= 1.0 && tf_cache_s <= 3600.0)) return Status::Error("the transform cache: expected 1 to 3600 s");
  if (!(max_tf_gap_s > 0.0 && max_tf_gap_s <= 10.0)) return Status::Error("the largest /tf gap: expected more than 0 to 10 s");
  if (!(min_sharpness >= 0.0 && std::isfinite(min_sharpness))) return Status::Error("the sharpness: expected 0 or more");
  if (estimate_time_offset) {
    if (Status s = offset.Validate(); !s.ok()) return s;
    if (!target.has_value()) return Status::Error("the time offset's estimate needs the target");
    if (Status s = ValidateTarget(*target); !s.ok()) return Status::Error("the target: " + s.message());
    if (tf_cache_s < 2.0 * (offset.search_s + still.window_s) + 1.0)
      return Status::Error("the transform cache is shorter than the offset search needs");
  }
  return still.Validate();
}

StatusOr<BagExtraction> ExtractStillFrames(const BagImportOptions& options, const std::string& frames_dir) {
  if (Status s = options.Validate(); !s.ok()) return s;
  // tf2 reports through console_bridge; its messages are ours to word.
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  BagExtraction out;
  try {
    auto opened = OpenMessageSource(options.bag);
    if (!opened.ok()) return opened.status();
    MessageSource& source = **opened;
    out.format = source.format();
    const std::string& bag_path = options.bag;
    // The topics, their types checked before any message is read.
    const std::map<std::string, std::string>& topics = source.topics();
    auto type_of = [&](const std::string& topic, const std::vector<std::string>& expected) -> Status {
      const auto it = topics.find(topic);
      if (it == topics.end()) return Status::Ok();
      if (std::find(expected.begin(), expected.end(), it->second) != expected.end()) return Status::Ok();
      std::string names;
      for (const auto& e : expected) names += (names.empty() ? "" : " or ") + e;
      return Status::Error(bag_path + ": topic " + topic + " holds " + it->second + ", expected " + names);
    };
    if (Status s = type_of(options.image_topic, {"sensor_msgs/Image", "sensor_msgs/CompressedImage"}); !s.ok())
      return s;
    if (!options.camera_info_topic.empty()) {
      if (Status s = type_of(options.camera_info_topic, {"sensor_msgs/CameraInfo"}); !s.ok()) return s;
    }
    if (Status s = type_of("/tf", {"tf2_msgs/TFMessage"}); !s.ok()) return s;
    if (Status s = type_of("/tf_static", {"tf2_msgs/TFMessage"}); !s.ok()) return s;
    if (options.arm != nullptr) {
      if (Status s = type_of(options.joint_states_topic, {"sensor_msgs/JointState"}); !s.ok()) return s;
    }
    const std::string image_type = topics.count(options.image_topic) ? topics.at(options.image_topic) : "";
    auto topic_list = [&topics]() {
      std::string names;
      for (const auto& t : topics) names += (names.empty() ? "" : ", ") + t.first;
      return names.empty() ? std::string("none") : names;
    };
    if (!topics.count(options.image_topic))
      return Status::Error(bag_path + ": no topic " + options.image_topic + " (the bag's topics: " + topic_list() + ")");
    if (!options.camera_info_topic.empty() && !topics.count(options.camera_info_topic))
      return Status::Error(bag_path + ": no topic " + options.camera_info_topic + " (the bag's topics: " +
                           topic_list() + ")");
    if (options.arm != nullptr) {
      if (!topics.count(options.joint_states_topic))
        return Status::Error(bag_path + ": no topic " + options.joint_states_topic + " (the bag's topics: " +
                             topic_list() + "): the arm's joint angles are read from it");
    } else if (!topics.count("/tf") && !topics.count("/tf_static")) {
      return Status::Error(bag_path + ": no /tf or /tf_static topic: the hand's poses are read from them");
    }

    std::vector<std::string> wanted = {options.image_topic};
    if (options.arm != nullptr) {
      wanted.push_back(options.joint_states_topic);
    } else {
      wanted.push_back("/tf");
      wanted.push_back("/tf_static");
    }
    if (!options.camera_info_topic.empty()) wanted.push_back(options.camera_info_topic);
    tf2::BufferCore buffer(ros::Duration(options.tf_cache_s));
    std::set<std::string> frames;
    SampleTimes samples;
    std::vector<std::string> chain;  // the frames from base to hand, once a lookup succeeds
    double newest_tf_s = -std::numeric_limits<double>::infinity();
    StillFrameSelector selector(options.still);
    struct Pending {
      std::function<std::vector<uint8_t>()> bytes;
      bool cdr;
      size_t frame;  // index into out.frames
      double robot_s;
    };
    std::deque<Pending> pending;
    double last_stamp = -std::numeric_limits<double>::infinity();
    std::optional<cv::Matx33d> camera_k;  // the camera_info's K
    double first_stamp = 0.0;
    const double half_window = 0.5 * options.still.window_s;
    // The arm's joint samples (time, angles), sorted, as far back as the cache.
    std::deque<std::pair<double, Eigen::VectorXd>> joint_samples;
    const std::vector<std::string> joint_names =
        options.arm != nullptr ? options.arm->JointNames() : std::vector<std::string>();
    auto joints_at = [&](double t) -> StatusOr<Eigen::VectorXd> {
      if (joint_samples.empty() || t < joint_samples.front().first || t > joint_samples.back().first)
        return Status::Error("time " + Seconds(t) + " is outside the recorded " + options.joint_states_topic);
      auto after = std::lower_bound(joint_samples.begin(), joint_samples.end(), t,
                                    [](const auto& sample, double time) { return sample.first < time; });
      if (after->first == t || after == joint_samples.begin()) return after->second;
      const auto before = std::prev(after);
      const double w = (t - before->first) / (after->first - before->first);
      return Eigen::VectorXd((1.0 - w) * before->second + w * after->second);
    };
    auto pose_at = [&](double t) -> StatusOr<Rigid3d> {
      if (!(t > 0.0)) return Status::Error("time " + Seconds(t) + " is before the bag's clock starts");
      if (options.arm != nullptr) {
        const auto q = joints_at(t);
        if (!q.ok()) return q.status();
        return options.arm->ArmFromHand(*q);
      }
      try {
        ros::Time when;
        when.fromNSec(static_cast<uint64_t>(std::llround(t * 1e9)));
        const auto tf = buffer.lookupTransform(options.base_frame, options.hand_frame, when);
        const auto& r = tf.transform.rotation;
        const auto& p = tf.transform.translation;
        return Rigid3d(Eigen::Quaterniond(r.w, r.x, r.y, r.z), Eigen::Vector3d(p.x, p.y, p.z));
      } catch (const tf2::TransformException& e) {
        return Status::Error(e.what());
      }
    };
    // The estimate of the offset: the previous frame, its camera's
    // rotation once decoded (camera_from_target).
    const bool compressed = image_type == "sensor_msgs/CompressedImage";
    std::optional<TimeOffsetEstimator> estimator;
    if (options.estimate_time_offset) estimator.emplace(options.offset, options.time_offset_s);
    struct Previous {
      Pending message;
      std::optional<Eigen::Quaterniond> camera_from_target;
      bool tried = false;  // decoded (camera_from_target empty: the target not found)
    };
    std::optional<Previous> previous;
    std::optional<LandmarkSection> landmark;
    if (options.target.has_value()) landmark = TargetLandmark(*options.target);
    TargetDetectOptions detect;
    detect.chessboard_fallback = false;  // a moving frame the classic detector misses is skipped, not searched for
    auto camera_rotation = [&](const ImageBytes& image, const std::string& where) -> std::optional<Eigen::Quaterniond> {
      ++out.offset_frames_decoded;
      const auto grey = GreyPixels(image, where);
      if (!grey.ok() || !landmark.has_value()) return std::nullopt;
      const auto found = DetectTarget(*grey, *options.target, detect);
      if (!found.ok() || found->points.size() < 4) return std::nullopt;
      std::vector<cv::Point3d> object;
      std::vector<cv::Point2d> pixels;
      for (const PointObservation& o : found->points) {
        if (o.id < 0 || o.id >= static_cast<int>(landmark->points.size())) continue;
        const Eigen::Vector3d& x = landmark->points[o.id];
        object.emplace_back(x.x(), x.y(), x.z());
        pixels.emplace_back(o.uv.x(), o.uv.y());
      }
      if (object.size() < 4) return std::nullopt;
      cv::Matx33d k;
      if (options.camera.has_value()) {
        k = ToOpenCvCameraMatrix(*options.camera);
      } else if (camera_k.has_value()) {
        k = *camera_k;
      } else {
        k = cv::Matx33d(grey->cols, 0, 0.5 * grey->cols, 0, grey->cols, 0.5 * grey->rows, 0, 0, 1);
      }
      cv::Mat rvec, tvec;
      if (!cv::solvePnP(object, pixels, k, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE)) return std::nullopt;
      const Eigen::Vector3d w(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
      const double angle = w.norm();
      return angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle)) : Eigen::Quaterniond::Identity();
    };
    // The pair (previous, this frame) into the estimate, decoding only when
    // the hand turns in it.
    auto image_where = [&](size_t frame) {
      return bag_path + ": " + options.image_topic + " message " + std::to_string(frame);
    };
    auto add_pair = [&](const Pending& p, std::optional<ImageBytes>* decoded) -> Status {
      if (!estimator.has_value()) return Status::Ok();
      Previous current{p, std::nullopt, false};
      std::vector<double> hand;
      if (previous.has_value() && estimator->HandTurns(previous->message.robot_s, p.robot_s, pose_at, &hand)) {
        if (!previous->tried) {
          const Pending& m = previous->message;
          auto image = ReadImage(m.bytes(), m.cdr, compressed, image_where(m.frame));
          if (!image.ok()) return image.status();
          previous->camera_from_target = camera_rotation(*image, image_where(m.frame));
          previous->tried = true;
        }
        if (!decoded->has_value()) {
          auto image = ReadImage(p.bytes(), p.cdr, compressed, image_where(p.frame));
          if (!image.ok()) return image.status();
          *decoded = std::move(*image);
        }
        current.camera_from_target = camera_rotation(**decoded, image_where(p.frame));
        current.tried = true;
        if (previous->camera_from_target.has_value() && current.camera_from_target.has_value()) {
          estimator->AddPair(previous->camera_from_target->angularDistance(*current.camera_from_target), hand);
        }
      }
      previous.emplace(current);
      return Status::Ok();
    };
    // Decides the pending images whose window /tf now covers (all of them
    // at the end of the bag), writing the kept ones.
    const double lookahead = std::max(half_window, options.estimate_time_offset ? options.offset.search_s : 0.0);
    auto decide = [&](bool at_end) -> Status {
      while (!pending.empty() && (at_end || pending.front().robot_s + lookahead < newest_tf_s)) {
        Pending p = pending.front();
        pending.pop_front();
        BagFrame& f = out.frames[p.frame];
        StillFrameVerdict v = selector.Decide(p.robot_s, pose_at);
        f.moved_m = v.moved_m;
        f.turned_rad = v.turned_rad;
        f.reason = v.reason;
        if (v.still) {
          // The /tf samples of the chain's moving transforms around the window.
          if (options.arm != nullptr) {
            chain = {"joint_states"};
          } else if (chain.empty()) {
            ros::Time when;
            when.fromNSec(static_cast<uint64_t>(std::llround(p.robot_s * 1e9)));
            try {
              buffer._chainAsVector(options.base_frame, when, options.hand_frame, when, options.base_frame, chain);
            } catch (const tf2::TransformException&) {
              chain.clear();
            }
          }
          for (const std::string& frame : chain) {
            const auto it = samples.find(frame);
            if (it == samples.end()) continue;
            f.tf_gap_s = std::max(f.tf_gap_s, LongestGap(it->second, p.robot_s - half_window, p.robot_s + half_window));
          }
          if (f.tf_gap_s > options.max_tf_gap_s) {
            char text[200];
            std::snprintf(text, sizeof(text), "the hand's %s samples are %.3g s apart around it (over the %.3g s "
                          "allowed): it may have moved unseen",
                          options.arm != nullptr ? options.joint_states_topic.c_str() : "/tf", f.tf_gap_s,
                          options.max_tf_gap_s);
            f.reason = text;
            v.new_period = false;
            selector.EndPeriod();
          }
        }
        std::optional<ImageBytes> image;
        if (Status s = add_pair(p, &image); !s.ok()) return s;
        if (!v.new_period) continue;
        const std::string where = image_where(p.frame);
        if (!image.has_value()) {
          auto read = ReadImage(p.bytes(), p.cdr, compressed, where);
          if (!read.ok()) return read.status();
          image = std::move(*read);
        }
        if (options.min_sharpness > 0.0) {
          // Motion blur or a defocused stop: the variance of the Laplacian.
          const auto grey = GreyPixels(*image, where);
          if (!grey.ok()) return grey.status();
          cv::Mat laplacian;
          cv::Laplacian(*grey, laplacian, CV_64F);
          cv::Scalar mean, deviation;
          cv::meanStdDev(laplacian, mean, deviation);
          f.sharpness = deviation[0] * deviation[0];
          if (f.sharpness < options.min_sharpness) {
            char text[160];
            std::snprintf(text, sizeof(text), "blurred: sharpness %.4g (the Laplacian's variance) under the %.4g asked",
                          f.sharpness, options.min_sharpness);
            f.reason = text;
            selector.EndPeriod();  // the next still frame of this stop is the candidate
            continue;
          }
        }
        if (image->encoded.empty()) {
          auto png = EncodeImage(".png", image->image);
          if (!png.ok()) return Status::Error(where + ": " + png.message());
          image->encoded = std::move(*png);
        }
        if (out.image_encoding.empty()) out.image_encoding = image->encoding;
        f.file = FrameFile(out.kept, image->extension);
        const std::string path = (std::filesystem::path(frames_dir) / f.file).string();
        std::ofstream file(path, std::ios::binary);
        file.write(reinterpret_cast<const char*>(image->encoded.data()),
                   static_cast<std::streamsize>(image->encoded.size()));
        file.close();
        if (!file) return Status::Error(path + ": cannot be written");
        f.kept = true;
        ++out.kept;
        out.base_from_hand.push_back(v.base_from_hand);
        out.poses_text += PoseLine(v.base_from_hand);
        if (options.arm != nullptr) {
          const auto q = joints_at(p.robot_s);
          if (!q.ok()) return q.status();
          char number[40];
          for (int i = 0; i < q->size(); ++i) {
            std::snprintf(number, sizeof(number), i == 0 ? "%.17g" : " %.17g", (*q)(i));
            out.joints_text += number;
          }
          out.joints_text += "\n";
        }
      }
      return Status::Ok();
    };
    const std::set<std::string> wanted_set(wanted.begin(), wanted.end());
    auto each = [&](const SourceMessage& m) -> Status {
      const std::string& topic = m.topic;
      const std::string where = bag_path + ": " + topic + " message at " + Seconds(m.time_s);
      if (topic == "/tf" || topic == "/tf_static") {
        const std::vector<uint8_t> bytes = m.bytes();
        Cursor c(bytes.data(), bytes.size(), m.cdr);
        if (Status s = AddTransforms(&c, topic == "/tf_static", where, &buffer, &newest_tf_s, &frames, &samples,
                                     options.tf_cache_s);
            !s.ok())
          return s;
      } else if (topic == options.image_topic) {
        // The stamp now; the image is decoded only if it is kept.
        const std::vector<uint8_t> bytes = m.bytes();
        Cursor c(bytes.data(), bytes.size(), m.cdr);
        Header h;
        if (!ReadHeader(&c, &h)) return Status::Error(where + ": its header does not read");
        if (h.stamp_s < last_stamp) {
          return Status::Error(where + ": image stamps go backwards (" + Seconds(h.stamp_s) + " after " +
                               Seconds(last_stamp) + "): the camera's clock or the recording is broken");
        }
        if (out.frames.empty()) first_stamp = h.stamp_s;
        last_stamp = h.stamp_s;
        BagFrame f;
        f.stamp_s = h.stamp_s;
        out.frames.push_back(f);
        pending.push_back({m.bytes, m.cdr, out.frames.size() - 1, h.stamp_s + options.time_offset_s});
      } else if (options.arm != nullptr && topic == options.joint_states_topic) {
        const std::vector<uint8_t> bytes = m.bytes();
        Cursor c(bytes.data(), bytes.size(), m.cdr);
        double stamp = 0.0;
        Eigen::VectorXd q;
        std::string missing;
        if (!JointPositions(&c, joint_names, &stamp, &q, &missing))
          return Status::Error(where + ": not a sensor_msgs/JointState (its names and positions do not read)");
        if (!missing.empty()) {
          return Status::Error(where + ": no position for the arm's joint " + missing + " (the URDF chain's joints: " +
                               [&] {
                                 std::string all;
                                 for (const auto& n : joint_names) all += (all.empty() ? "" : ", ") + n;
                                 return all;
                               }() + ")");
        }
        if (joint_samples.empty() || stamp > joint_samples.back().first) {
          joint_samples.emplace_back(stamp, q);
        } else if (stamp != joint_samples.back().first) {
          joint_samples.insert(std::upper_bound(joint_samples.begin(), joint_samples.end(), stamp,
                                                [](double time, const auto& sample) { return time < sample.first; }),
                               {stamp, q});
        }
        AddSample(&samples, "joint_states", stamp, stamp - options.tf_cache_s);
        newest_tf_s = std::max(newest_tf_s, stamp);
        while (!joint_samples.empty() && joint_samples.front().first < newest_tf_s - options.tf_cache_s)
          joint_samples.pop_front();
      } else if (topic == options.camera_info_topic && out.camera_info_text.empty()) {
        const std::vector<uint8_t> bytes = m.bytes();
        Cursor c(bytes.data(), bytes.size(), m.cdr);
        auto text = CameraInfoText(&c, where, &camera_k);
        if (!text.ok()) return text.status();
        out.camera_info_text = *text;
      }
      return decide(false);
    };
    if (Status s = source.ForEach(wanted_set, each); !s.ok()) return s;
    if (Status s = decide(true); !s.ok()) return s;
    if (estimator.has_value()) out.time_offset = estimator->Estimate();
    out.bag_seconds = out.frames.empty() ? 0.0 : last_stamp - first_stamp;
    if (out.frames.empty()) return Status::Error(bag_path + ": no message on " + options.image_topic);
    if (out.kept == 0) {
      std::string known;
      for (const auto& f : frames) known += (known.empty() ? "" : ", ") + f;
      if (options.arm != nullptr) {
        return Status::Error(bag_path + ": no still frame among " + std::to_string(out.frames.size()) +
                             " images (the first: " + out.frames.front().reason + ")");
      }
      return Status::Error(bag_path + ": no still frame among " + std::to_string(out.frames.size()) +
                           " images (the first: " + out.frames.front().reason + "); the frames in /tf: " +
                           (known.empty() ? std::string("none") : known));
    }
  } catch (const std::bad_alloc&) {
    return Status::Error(options.bag + ": damaged bag: a record claims more memory than there is");
  } catch (const std::exception& e) {
    // rosbag::BagException and tf2's exceptions are std::runtime_errors.
    return Status::Error(options.bag + ": damaged ROS bag: " + e.what());
  }
  return out;
}

}  // namespace activecal
