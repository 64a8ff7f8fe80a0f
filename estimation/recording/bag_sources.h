// The containers a recording comes in, as one stream of messages for
// estimation/recording/bag_import.h:
//
//   ROS 1 bag      `#ROSBAG V2.0`, read with Debian's librosbag-storage
//                  (rosbag::Bag, rosbag::View), its chunks and index checked
//                  first (rosbag trusts a bag's offsets);
//   ROS 2 .db3     rosbag2's SQLite storage (a .db3 file, or the bag folder
//                  holding metadata.yaml and its .db3 files, read in the
//                  natural order of their names, as rosbag2 numbers them:
//                  name_0.db3, name_1.db3, ...; metadata.yaml itself only
//                  marks the folder), through Debian's libsqlite3: the
//                  topics table, then the messages in timestamp order, one
//                  row at a time;
//   MCAP           the ROS 2 default since Iron: its records read here (no
//                  Debian package reads MCAP; the format is a flat sequence
//                  of length-prefixed records), chunks decompressed with
//                  Debian's libzstd and liblz4 (LZ4 frames).
//
// ROS 2 messages are CDR (little-endian, XCDR1 alignment), ROS 1 messages
// ROS 1's serialization; the parsers (bag_import.cc) read either from the
// `cdr` flag. Types are named as ROS 1 does (sensor_msgs/Image; a ROS 2
// "sensor_msgs/msg/Image" is read as that). Every length a container
// declares is checked against the bytes there before it is used, and a
// chunk or message over 1 GiB is refused.
#ifndef ACTIVECAL_ESTIMATION_RECORDING_BAG_SOURCES_H_
#define ACTIVECAL_ESTIMATION_RECORDING_BAG_SOURCES_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "geometry/status.h"

namespace activecal {

struct SourceMessage {
  std::string topic;
  double time_s = 0.0;  // the container's time of the message (receive or log time)
  bool cdr = false;     // ROS 2 CDR, else ROS 1 serialization
  // The message's bytes (read when called: a ROS 1 image is not copied
  // until it is needed). Valid while the source lives.
  std::function<std::vector<uint8_t>()> bytes;
};

class MessageSource {
 public:
  virtual ~MessageSource() = default;
  // "ROS 1 bag V2.0", "ROS 2 bag (SQLite .db3)", "MCAP (ros2)".
  virtual std::string format() const = 0;
  // The topics and their types (ROS 1 spelling), known before any message
  // is read (MCAP: from its summary, else from a first pass over its
  // records).
  virtual const std::map<std::string, std::string>& topics() const = 0;
  // Every message of `topics`, in the container's order (time order for
  // ROS 1 and .db3; an MCAP file's record order, which its writers keep in
  // log time). `each` returning an error stops the stream with it.
  virtual Status ForEach(const std::set<std::string>& topics,
                         const std::function<Status(const SourceMessage&)>& each) = 0;
};

// The container at `path` (a file, or a rosbag2 folder), recognised by its
// first bytes; errors name the path and the reason.
StatusOr<std::unique_ptr<MessageSource>> OpenMessageSource(const std::string& path);

// A ROS 2 type name in ROS 1's spelling ("sensor_msgs/msg/Image" ->
// "sensor_msgs/Image").
std::string Ros1TypeName(const std::string& type);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_RECORDING_BAG_SOURCES_H_
