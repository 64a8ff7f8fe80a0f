// The one gate for every file a program reads: dataset and ground-truth
// files, scenario files, the detection cache, flag files, the importers'
// pose and camera files, and images (datasets/FORMAT.md, "Limits").
//
// A path must name a regular file (a symlink to one is fine): a FIFO would
// block the reader forever, /dev/zero or /dev/urandom would feed it without
// end, a folder has no bytes. Each kind of file has a size limit, checked
// before a byte is read (a 10 GB sparse image is refused at once, not hashed
// and decoded), and the read itself stops at the limit (a /proc file reports
// size 0 and has content). The counts a file can declare (YAML nodes, alias
// expansion, stations, observations, image pixels) have limits too, listed
// here so that every reader and FORMAT.md quote the same numbers.
#ifndef ACTIVECAL_ESTIMATION_IO_INPUT_GUARD_H_
#define ACTIVECAL_ESTIMATION_IO_INPUT_GUARD_H_

#include <cstddef>
#include <cstdint>
#include <string>

#include "geometry/status.h"

namespace activecal {

enum class InputKind {
  kDataset,     // dataset.yaml/.json, ground_truth.yaml/.json
  kScenario,    // activecal_simulate and activecal_experiment --scenario
  kDetections,  // the detection cache, detections.json
  kFlagFile,    // --flagfile
  kPoseFile,    // the importers' robot pose files (robot_cali.txt, franka_pose_rPe_N.yaml)
  kCameraFile,  // the importers' camera files (franka_camera.xml)
  kImage,       // images of image datasets and of the importers
  kScratch,     // the programs' own scratch files read back (gnuplot's log)
  kBag,         // a recording (ROS 1 bag): checked here, then read in place by offsets, never whole
};

// "dataset file", "scenario file", ..., "image".
const char* InputKindName(InputKind kind);
// The size limit of a kind, bytes.
uint64_t MaxInputBytes(InputKind kind);

// Limits on what a file may declare (datasets/FORMAT.md, "Limits").
namespace limits {
// YAML and JSON files: nodes after alias expansion (yaml-cpp holds about
// 500 bytes a node, so 2 million nodes is about 1 GB), and nodes that aliases
// add (a small file of nested aliases would otherwise expand to billions).
inline constexpr size_t kMaxYamlNodes = 2'000'000;
inline constexpr size_t kMaxAliasNodes = 100'000;
// Datasets and scenarios.
inline constexpr size_t kMaxStations = 10'000;
inline constexpr size_t kMaxObservations = 100'000;
inline constexpr int kMaxConicEdgePoints = 10'000;  // per simulated circle or sphere
// Images: each side, and width x height (a 100 Mpx grey image is 100 MB
// decoded, a colour one 300 MB before its conversion to grey).
inline constexpr int kMaxImageSide = 65'535;
inline constexpr int64_t kMaxImagePixels = 100'000'000;
}  // namespace limits

// Checks that `path` names a regular file within the kind's size limit, and
// returns its size. The message is the reason alone ("file not found", "is a
// FIFO (named pipe), not a regular file", "is 10.0 GiB, above the 512 MiB
// limit for an image"); callers prefix the path.
StatusOr<uint64_t> CheckInputFile(const std::string& path, InputKind kind);

// The file's bytes, after the checks above; the file is opened without
// blocking (a FIFO that appears after the check does not hang the reader)
// and checked again on the open descriptor, and no more than the limit is
// read. The message is the reason alone, as above.
StatusOr<std::string> ReadInputFile(const std::string& path, InputKind kind);

// Text as every reader expects it, applied by ReadInputFile to every kind
// but images: a leading UTF-8 byte-order mark dropped, CR LF and lone CR
// line breaks written as LF, and in a JSON document (first character { or
// [) each UTF-16 surrogate pair escape (\uD83D\uDE00) written as the one
// \U escape of its character. Meaning is unchanged: YAML and JSON treat all
// three alike.
void NormalizeInputText(std::string* text);

// Refuses text nested deeper than `max_depth` levels, counting brackets
// ([ and {, outside quotes), XML elements (<a> without </a> or />) and
// block indentation (every two leading spaces a level): parsers that
// recurse per level (OpenCV's FileStorage) run out of stack on a small file
// nested 100,000 deep. The message is the reason alone.
Status CheckNesting(const std::string& text, int max_depth = 256);

// Refuses a NUL byte in what must be text: OpenCV's FileStorage XML parser
// dereferences null on one (pose_file_fuzzer), and no text format holds one.
// The message is the reason alone ("holds a NUL byte at offset 17: not a
// text file").
Status CheckNoNulBytes(const std::string& text);

// Whether `a` and `b` are the same file (same device and inode, symlinks
// followed); false when either does not exist.
bool SameFile(const std::string& a, const std::string& b);

// "512 MiB", "10.0 GiB", "17 bytes".
std::string ByteCount(uint64_t bytes);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_IO_INPUT_GUARD_H_
