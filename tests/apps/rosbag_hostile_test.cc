// Broken bags and flags for `activecal_import --source=rosbag`: each case
// exits 1 with one message naming the bag (or the flag) and the reason, and
// writes nothing. The bags are written by Debian's rosbag library
// (tests/estimation/recording/ros1_bag_writer.h), the damaged ones then cut
// or patched; the messages whose fields lie (lengths past their end, counts
// of billions) go in through a raw message type that rosbag writes as given.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <sys/stat.h>

#include <gtest/gtest.h>
#include <ros/message_traits.h>
#include <ros/serialization.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <tf2_msgs/TFMessage.h>

#include "tests/apps/app_runner.h"
#include "tests/estimation/recording/ros1_bag_writer.h"

namespace activecal::apptest {

// Bytes written under another message's type and checksum.
struct RawRosMessage {
  std::string datatype, md5, definition;
  std::vector<uint8_t> bytes;
};

}  // namespace activecal::apptest

namespace ros::message_traits {
template <>
struct MD5Sum<activecal::apptest::RawRosMessage> {
  static const char* value(const activecal::apptest::RawRosMessage& m) { return m.md5.c_str(); }
  static const char* value() { return "*"; }
};
template <>
struct DataType<activecal::apptest::RawRosMessage> {
  static const char* value(const activecal::apptest::RawRosMessage& m) { return m.datatype.c_str(); }
  static const char* value() { return "*"; }
};
template <>
struct Definition<activecal::apptest::RawRosMessage> {
  static const char* value(const activecal::apptest::RawRosMessage& m) { return m.definition.c_str(); }
};
}  // namespace ros::message_traits

namespace ros::serialization {
template <>
struct Serializer<activecal::apptest::RawRosMessage> {
  template <typename Stream>
  inline static void write(Stream& stream, const activecal::apptest::RawRosMessage& m) {
    std::memcpy(stream.advance(static_cast<uint32_t>(m.bytes.size())), m.bytes.data(), m.bytes.size());
  }
  inline static uint32_t serializedLength(const activecal::apptest::RawRosMessage& m) {
    return static_cast<uint32_t>(m.bytes.size());
  }
};
}  // namespace ros::serialization

namespace activecal::apptest {
namespace {

using testing::ExposureTimes;
using testing::HandAt;
using testing::RecordedRobot;
using testing::Stamped;
using testing::WriteRos1Bag;

// A small recording (3 views of noise, 64 x 48): every case fails before
// any detection.
RecordedRobot SmallRobot() {
  RecordedRobot r;
  r.camera.focal_length = 60.0;
  r.camera.cx = 32.0;
  r.camera.cy = 24.0;
  for (int k = 0; k < 3; ++k) {
    cv::Mat image(48, 64, CV_8UC1);
    cv::randu(image, 0, 255);
    r.views.push_back(image);
    r.png.push_back({});
    r.base_from_hand.push_back(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * k, Eigen::Vector3d::UnitZ())),
                                       Eigen::Vector3d(0.4, 0.1 * k, 0.3)));
  }
  return r;
}

// A message's bytes as rosbag serializes it.
template <typename M>
RawRosMessage Raw(const M& m) {
  RawRosMessage raw;
  raw.datatype = ros::message_traits::datatype(m);
  raw.md5 = ros::message_traits::md5sum(m);
  raw.definition = ros::message_traits::definition(m);
  raw.bytes.resize(ros::serialization::serializationLength(m));
  ros::serialization::OStream s(raw.bytes.data(), static_cast<uint32_t>(raw.bytes.size()));
  ros::serialization::serialize(s, m);
  return raw;
}

void PutU32(std::vector<uint8_t>* bytes, size_t at, uint32_t v) { std::memcpy(bytes->data() + at, &v, 4); }

sensor_msgs::Image TinyImage(double t) {
  sensor_msgs::Image m;
  m.header.stamp = ros::Time(t);
  m.height = 4;
  m.width = 4;
  m.encoding = "mono8";
  m.step = 4;
  m.data.assign(16, 7);
  return m;
}

tf2_msgs::TFMessage HandTf(double t) {
  tf2_msgs::TFMessage m;
  m.transforms.push_back(Stamped("base_link", "tool0", t, Rigid3d::Identity()));
  return m;
}

// A bag of /tf at 100 Hz from 10 to 12 s with `images` on /camera/image_raw.
void WriteBag(const std::string& path, const std::function<void(rosbag::Bag&)>& images, bool tf = true) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  if (tf) {
    for (int i = 0; i <= 200; ++i) bag.write("/tf", ros::Time(10.0 + 0.01 * i), HandTf(10.0 + 0.01 * i));
  }
  images(bag);
  bag.close();
}

std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void WriteBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// The offset of a bag header field's value ("index_pos=") in the first record.
size_t HeaderField(const std::vector<uint8_t>& bytes, const std::string& name) {
  const std::string key = name + "=";
  for (size_t i = 13; i + key.size() < std::min<size_t>(bytes.size(), 4096); ++i) {
    if (std::memcmp(bytes.data() + i, key.data(), key.size()) == 0) return i + key.size();
  }
  ADD_FAILURE() << "no " << name << " in the bag header";
  return 13;
}

struct Case {
  std::string name;
  std::function<void(const std::string& bag)> make;  // writes the bag (not called when null)
  std::string flags;    // more flags (or replacing the defaults' values)
  std::string expect;   // in the message
};

TEST(RosbagHostile, EveryCaseExitsOneWithAMessageAndWritesNothing) {
  TempDir tmp("activecal_rosbag_hostile");
  const RecordedRobot robot = SmallRobot();
  const std::string good = tmp.Sub("good.bag");
  WriteRos1Bag(robot, good);
  const std::vector<uint8_t> good_bytes = ReadBytes(good);
  // A one-joint arm whose joint the bag's /joint_states does not name.
  const std::string urdf = tmp.Sub("arm.urdf");
  WriteText(urdf,
            "<robot name=\"one\"><link name=\"base_link\"/><link name=\"tool0\"/><joint name=\"shoulder\" "
            "type=\"continuous\"><parent link=\"base_link\"/><child link=\"tool0\"/><axis xyz=\"0 0 1\"/>"
            "</joint></robot>\n");
  const std::string arm = " --urdf=" + Quote(urdf) + " --base_link=base_link --tip_link=tool0";
  auto patched = [&](const std::function<void(std::vector<uint8_t>*)>& patch) {
    return [&good_bytes, patch](const std::string& bag) {
      std::vector<uint8_t> bytes = good_bytes;
      patch(&bytes);
      WriteBytes(bag, bytes);
    };
  };
  auto text = [](const std::string& contents) {
    return [contents](const std::string& bag) { WriteBytes(bag, std::vector<uint8_t>(contents.begin(), contents.end())); };
  };
  auto with_images = [](const std::function<void(rosbag::Bag&)>& images, bool tf = true) {
    return [images, tf](const std::string& bag) { WriteBag(bag, images, tf); };
  };
  // The MCAP fixture (tests/data/ros2_bags, @mcap/core's), cut or patched:
  // its first chunk record's fields.
  const std::vector<uint8_t> mcap = ReadBytes(std::string(ACTIVECAL_SOURCE_DIR) + "/tests/data/ros2_bags/recording.mcap");
  auto first_chunk = [](const std::vector<uint8_t>& b) {
    for (size_t at = 8; at + 9 <= b.size();) {
      uint64_t len = 0;
      std::memcpy(&len, b.data() + at + 1, 8);
      if (b[at] == 0x06) return at;
      at += 9 + len;
    }
    ADD_FAILURE() << "no chunk in the MCAP fixture";
    return size_t{8};
  };
  auto patched_mcap = [&mcap](const std::function<void(std::vector<uint8_t>*)>& patch) {
    return [&mcap, patch](const std::string& bag) {
      std::vector<uint8_t> bytes = mcap;
      patch(&bytes);
      WriteBytes(bag, bytes);
    };
  };
  const auto cut_mcap = patched_mcap([](std::vector<uint8_t>* b) { b->resize(b->size() / 2); });
  // Chunk content: start, end, uncompressed size (u64 at +16), crc, compression.
  const auto mcap_chunk_claim = patched_mcap([&first_chunk](std::vector<uint8_t>* b) {
    const uint64_t huge = 100ull << 30;
    std::memcpy(b->data() + first_chunk(*b) + 9 + 16, &huge, 8);
  });
  const auto mcap_compression = patched_mcap([&first_chunk](std::vector<uint8_t>* b) {
    uint8_t* compression = b->data() + first_chunk(*b) + 9 + 28 + 4;  // after its length, "lz4"
    compression[2] = '5';
  });
  // A top-level message record after the first chunk, of channel 999.
  const auto mcap_channel = patched_mcap([&first_chunk](std::vector<uint8_t>* b) {
    std::vector<uint8_t> record(9 + 22, 0);
    record[0] = 0x05;
    const uint64_t len = 22;
    std::memcpy(record.data() + 1, &len, 8);
    const uint16_t channel = 999;
    std::memcpy(record.data() + 9, &channel, 2);
    b->insert(b->begin() + static_cast<long>(first_chunk(*b)), record.begin(), record.end());
    // The footer's summary offsets move with the records after it.
    for (size_t field : {b->size() - 8 - 29 + 9, b->size() - 8 - 29 + 17}) {
      uint64_t offset = 0;
      std::memcpy(&offset, b->data() + field, 8);
      if (offset != 0) offset += record.size();
      std::memcpy(b->data() + field, &offset, 8);
    }
  });
  // An Image whose fields are rewritten after serialization.
  auto raw_image = [](const std::function<void(std::vector<uint8_t>*)>& patch) {
    return [patch](rosbag::Bag& bag) {
      for (int j = 0; j < 5; ++j) {
        RawRosMessage raw = Raw(TinyImage(10.5 + 0.1 * j));
        patch(&raw.bytes);
        bag.write("/camera/image_raw", ros::Time(10.5 + 0.1 * j), raw);
      }
    };
  };
  // The Image's layout: header 4 + 8 + 4 (empty frame id), then height,
  // width, encoding, is_bigendian, step, data.
  constexpr size_t kHeight = 16, kWidth = 20, kEncoding = 24;
  const std::vector<Case> cases = {
      {"empty file", text(""), "", "not a ROS 1 bag"},
      {"a text file", text("hello, this is not a bag\n"), "", "not a ROS 1 bag (no #ROSBAG V2.0 line), a ROS 2 .db3 or an MCAP file"},
      {"a damaged SQLite file", text(std::string("SQLite format 3\0", 16) + std::string(100, '\0')), "",
       "not a rosbag2 SQLite bag"},
      {"an MCAP file of zeros", text(std::string("\x89MCAP0\r\n", 8) + std::string(100, '\0')), "",
       "truncated MCAP file"},
      {"an MCAP file cut in half", cut_mcap, "", "truncated MCAP file"},
      {"an MCAP chunk claiming 100 GB", mcap_chunk_claim, "--image_topic=/camera/image_raw/compressed",
       "a chunk claims"},
      {"an MCAP chunk's compression unknown", mcap_compression, "--image_topic=/camera/image_raw/compressed",
       "compressed with 'lz5'"},
      {"an MCAP summary start outside the file",
       patched_mcap([](std::vector<uint8_t>* b) {
         const uint64_t far = b->size() * 2;
         std::memcpy(b->data() + b->size() - 8 - 29 + 9, &far, 8);
       }),
       "", "summary start lies outside the file"},
      {"an MCAP message of an unknown channel", mcap_channel, "--image_topic=/camera/image_raw/compressed",
       "unknown channel"},
      {"a SQLite file that is not a rosbag2 bag",
       [](const std::string& bag) {
         ASSERT_EQ(std::system(("/usr/bin/python3 -c \"import sqlite3; db = sqlite3.connect('" + bag +
                                "'); db.execute('CREATE TABLE other(x)'); db.commit()\"").c_str()),
                   0);
       },
       "", "not a rosbag2 SQLite bag (no such table: topics)"},
      {"a rosbag2 folder of zstd files",
       [](const std::string& bag) {
         fs::create_directories(bag);
         WriteText(bag + "/metadata.yaml", "rosbag2_bagfile_information: {}\n");
         WriteText(bag + "/recording_0.db3.zstd", "x");
       },
       "", "zstd-compressed"},
      {"bag version 1.2", text("#ROSBAG V1.2\n" + std::string(100, '\0')), "", "version 1.2"},
      {"cut in the header", patched([](std::vector<uint8_t>* b) { b->resize(20); }), "", "truncated"},
      {"cut in half", patched([](std::vector<uint8_t>* b) { b->resize(b->size() / 2); }), "", "truncated"},
      {"index claimed at 100 GB",
       patched([](std::vector<uint8_t>* b) {
         const uint64_t far = 100ull << 30;
         std::memcpy(b->data() + HeaderField(*b, "index_pos"), &far, 8);
       }),
       "", "index is said to start"},
      {"no index (recording not closed)",
       patched([](std::vector<uint8_t>* b) {
         const uint64_t zero = 0;
         std::memcpy(b->data() + HeaderField(*b, "index_pos"), &zero, 8);
       }),
       "", "no index"},
      {"two billion connections claimed",
       patched([](std::vector<uint8_t>* b) { PutU32(b, HeaderField(*b, "conn_count"), 2000000000u); }), "", "claims"},
      {"two billion chunks claimed",
       patched([](std::vector<uint8_t>* b) { PutU32(b, HeaderField(*b, "chunk_count"), 2000000000u); }), "", "claims"},
      {"the index overwritten",
       patched([](std::vector<uint8_t>* b) {
         uint64_t index = 0;
         std::memcpy(&index, b->data() + HeaderField(*b, "index_pos"), 8);
         for (size_t i = index; i < b->size(); ++i) (*b)[i] = static_cast<uint8_t>(0xA5 ^ i);
       }),
       "", "damaged ROS bag"},
      {"no such file", nullptr, "--bag=/nonexistent/recording.bag", "file not found"},
      {"a FIFO", [](const std::string& bag) { ASSERT_EQ(mkfifo(bag.c_str(), 0600), 0); }, "", "FIFO"},
      {"a folder", [](const std::string& bag) { fs::create_directories(bag); }, "", "is a folder, not a file"},
      {"no such image topic", nullptr, "--image_topic=/camera/color", "no topic /camera/color"},
      {"the image topic holds transforms", nullptr, "--image_topic=/tf", "holds tf2_msgs/TFMessage"},
      {"camera_info topic holds images", nullptr, "--camera_info_topic=/camera/image_raw", "sensor_msgs/CameraInfo"},
      {"the hand frame is not in /tf", nullptr, "--hand_frame=flange", "frames in /tf"},
      {"no /tf at all", with_images([](rosbag::Bag& bag) { bag.write("/camera/image_raw", ros::Time(10.5), TinyImage(10.5)); }, false),
       "", "no /tf or /tf_static"},
      {"image stamps go backwards",
       with_images([](rosbag::Bag& bag) {
         bag.write("/camera/image_raw", ros::Time(10.6), TinyImage(10.6));
         bag.write("/camera/image_raw", ros::Time(10.61), TinyImage(10.4));
       }),
       "", "go backwards"},
      {"an unknown encoding",
       with_images([](rosbag::Bag& bag) {
         sensor_msgs::Image m = TinyImage(10.5);
         m.encoding = "yuv422";
         bag.write("/camera/image_raw", ros::Time(10.5), m);
       }),
       "", "encoding 'yuv422'"},
      {"image data shorter than its rows",
       with_images([](rosbag::Bag& bag) {
         sensor_msgs::Image m = TinyImage(10.5);
         m.data.resize(10);
         bag.write("/camera/image_raw", ros::Time(10.5), m);
       }),
       "", "do not hold"},
      {"an image of 100000 x 100000 pixels claimed",
       with_images(raw_image([](std::vector<uint8_t>* b) {
         PutU32(b, kHeight, 100000);
         PutU32(b, kWidth, 100000);
       })),
       "", "image size 100000 x 100000"},
      {"an encoding's length past the message",
       with_images(raw_image([](std::vector<uint8_t>* b) { PutU32(b, kEncoding, 0xFFFFFFF0u); })), "",
       "overrun the message"},
      {"a compressed image that is neither JPEG nor PNG",
       [](const std::string& bag) {
         WriteBag(bag, [](rosbag::Bag& b) {
           sensor_msgs::CompressedImage m;
           m.header.stamp = ros::Time(10.5);
           m.format = "jpeg";
           m.data.assign(64, 1);
           b.write("/camera/image_raw", ros::Time(10.5), m);
         });
       },
       "", "neither JPEG nor PNG"},
      {"a transform count of four billion",
       [](const std::string& bag) {
         rosbag::Bag b(bag, rosbag::bagmode::Write);
         RawRosMessage raw = Raw(HandTf(10.0));
         PutU32(&raw.bytes, 0, 0xFFFFFFFFu);
         b.write("/tf", ros::Time(10.0), raw);
         b.write("/camera/image_raw", ros::Time(10.5), TinyImage(10.5));
         b.close();
       },
       "", "transform count overruns"},
      {"a transform that is not finite",
       [](const std::string& bag) {
         rosbag::Bag b(bag, rosbag::bagmode::Write);
         tf2_msgs::TFMessage m = HandTf(10.0);
         m.transforms[0].transform.translation.x = std::nan("");
         b.write("/tf", ros::Time(10.0), m);
         b.write("/camera/image_raw", ros::Time(10.5), TinyImage(10.5));
         b.close();
       },
       "", "not finite"},
      {"a quaternion of norm 2",
       [](const std::string& bag) {
         rosbag::Bag b(bag, rosbag::bagmode::Write);
         tf2_msgs::TFMessage m = HandTf(10.0);
         m.transforms[0].transform.rotation.w = 2.0;
         b.write("/tf", ros::Time(10.0), m);
         b.write("/camera/image_raw", ros::Time(10.5), TinyImage(10.5));
         b.close();
       },
       "", "norm is not 1"},
      {"the hand never still",
       [&robot](const std::string& bag) {
         RecordedRobot moving = robot;
         moving.still_s = 0.0;
         moving.move_s = 1.0;
         moving.camera_phase_s = 0.5;  // every window inside the recording
         WriteRos1Bag(moving, bag);
       },
       "", "moving"},
      {"a camera_info whose distortion count overruns",
       [](const std::string& bag) {
         WriteBag(bag, [](rosbag::Bag& b) {
           sensor_msgs::CameraInfo info;
           info.header.stamp = ros::Time(10.5);
           RawRosMessage raw = Raw(info);
           // header 16 bytes, height, width, distortion_model (empty), then D's count.
           PutU32(&raw.bytes, 16 + 4 + 4 + 4, 0x7FFFFFFFu);
           b.write("/camera/camera_info", ros::Time(10.5), raw);
           b.write("/camera/image_raw", ros::Time(10.5), TinyImage(10.5));
         });
       },
       "--camera_info_topic=/camera/camera_info", "not a sensor_msgs/CameraInfo"},
      {"/tf at 2 Hz",
       [](const std::string& bag) {
         rosbag::Bag b(bag, rosbag::bagmode::Write);
         for (int i = 0; i <= 6; ++i) b.write("/tf", ros::Time(10.0 + 0.5 * i), HandTf(10.0 + 0.5 * i));
         for (int j = 0; j < 5; ++j) b.write("/camera/image_raw", ros::Time(10.6 + 0.3 * j), TinyImage(10.6 + 0.3 * j));
         b.close();
       },
       "", "may have moved unseen"},
      {"a joint the joint_states do not name", nullptr, arm, "no position for the arm's joint shoulder"},
      {"no such joint_states topic", nullptr, arm + " --joint_states_topic=/arm/joint_states",
       "no topic /arm/joint_states"},
      {"joint angles in degrees asked for", nullptr, arm + " --pose_angle_units=deg",
       "--pose_angle_units: not used with --source=rosbag"},
      {"a negative still window", nullptr, "--still_window_s=-1", "--still_window_s"},
      {"a time offset of a day", nullptr, "--time_offset_s=86400", "--time_offset_s"},
      {"poses given as well", nullptr, "--poses=poses.txt", "--poses: not used with --source=rosbag"},
  };
  ASSERT_GE(cases.size(), 20u);
  int i = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string bag = c.make ? tmp.Sub("case_" + std::to_string(i) + ".bag") : good;
    if (c.make) c.make(bag);
    const std::string out = tmp.Sub("out_" + std::to_string(i++));
    const Result r = RunProgram("activecal_import",
                                "--source=rosbag --bag=" + Quote(bag) +
                                    " --image_topic=/camera/image_raw --base_frame=base_link --hand_frame=tool0 --setup=eye_in_hand"
                                    " --target=chessboard --target_rows=6 --target_cols=9 --target_square_m=0.04 " +
                                    c.flags + " --out=" + Quote(out));
    std::printf("%-48s exit %d: %s", c.name.c_str(), r.exit_code, r.err.c_str());
    EXPECT_FALSE(r.signaled) << r.err;
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << "something was written";
    // One message: the error line, nothing from the libraries.
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

}  // namespace
}  // namespace activecal::apptest
