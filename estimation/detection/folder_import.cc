#include "estimation/detection/folder_import.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "estimation/dataset/dataset_io.h"
#include "estimation/io/input_guard.h"
#include "estimation/dataset/section_readers.h"
#include "estimation/dataset/target_layout.h"
#include "estimation/io/yaml_reader.h"
#include "estimation/detection/image_file.h"
#include "estimation/detection/real_import.h"
#include "kinematics/frame_chain.h"
#include "kinematics/urdf_chain.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool IsImageFile(const fs::path& p) {
  static const char* kExtensions[] = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm"};
  const std::string ext = Lower(p.extension().string());
  for (const char* e : kExtensions)
    if (ext == e) return true;
  return false;
}

// Regular, visible files of a folder that `keep` accepts, in natural order.
StatusOr<std::vector<fs::path>> ListFiles(const std::string& dir, const char* what, bool (*keep)(const fs::path&)) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return Status::Error(dir + ": " + what + " folder not found");
  if (!fs::is_directory(dir, ec)) return Status::Error(dir + ": not a folder (" + what + " are read from a folder)");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::error_code e2;
    if (!fs::is_regular_file(entry.path(), e2)) continue;
    if (keep(entry.path())) files.push_back(entry.path());
  }
  if (ec) return Status::Error(dir + ": cannot list: " + ec.message());
  std::sort(files.begin(), files.end(),
            [](const fs::path& a, const fs::path& b) { return NaturalLess(a.filename().string(), b.filename().string()); });
  return files;
}

bool AnyFile(const fs::path&) { return true; }

// The images below `dir` when it holds none itself (one folder per pose:
// pose_00/image.png, ...): visible regular files at most kMaxImageDepth
// folders down, hidden folders and links to folders not entered, in natural
// order of their paths below `dir` (pose_2/ before pose_10/).
constexpr int kMaxImageDepth = 3;
StatusOr<std::vector<fs::path>> ListImagesBelow(const std::string& dir) {
  std::error_code ec;
  std::vector<fs::path> files;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    const std::string name = p.filename().string();
    std::error_code e2;
    if (name.empty() || name[0] == '.' || it.depth() >= kMaxImageDepth) {
      if (it->is_directory(e2)) it.disable_recursion_pending();
      continue;
    }
    if (fs::is_regular_file(p, e2) && IsImageFile(p) && it.depth() > 0) files.push_back(p);
  }
  if (ec) return Status::Error(dir + ": cannot list: " + ec.message());
  std::sort(files.begin(), files.end(), [&dir](const fs::path& a, const fs::path& b) {
    return NaturalLess(a.lexically_relative(dir).string(), b.lexically_relative(dir).string());
  });
  return files;
}

// Pose files are these (an image's folder may hold other files).
bool IsPoseFileName(const fs::path& p) {
  static const char* kExtensions[] = {".json", ".yaml", ".yml", ".txt", ".csv", ".xml", ".dat"};
  const std::string ext = Lower(p.extension().string());
  for (const char* e : kExtensions)
    if (ext == e) return true;
  return false;
}

// The pose file of an image in its own folder (pose_07/image.png with
// pose_07/pose.json, or with the file of its stem among several): the
// folder's path below the images' root, under the poses folder.
StatusOr<fs::path> PoseFileByFolder(const fs::path& image, const std::string& images_root, const std::string& dir) {
  const fs::path folder = fs::path(dir) / image.parent_path().lexically_relative(images_root);
  auto files = ListFiles(folder.string(), "pose", AnyFile);
  if (!files.ok()) return files.status();
  std::vector<fs::path> candidates;
  for (const fs::path& p : *files) {
    if (IsPoseFileName(p)) candidates.push_back(p);
  }
  for (const fs::path& p : candidates) {
    if (p.stem() == image.stem()) return p;
  }
  if (candidates.size() == 1) return candidates.front();
  if (candidates.empty()) return fs::path();
  std::string names;
  for (const fs::path& p : candidates) names += (names.empty() ? "" : ", ") + p.filename().string();
  return Status::Error(folder.string() + ": " + std::to_string(candidates.size()) + " pose files (" + names +
                       ") beside " + image.filename().string() + " and none of its stem: keep one");
}

// The last run of digits in a file stem, or -1 ("image_07" -> 7).
long LastNumber(const std::string& stem) {
  size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  if (begin == end || end - begin > 9) return -1;
  return std::stol(stem.substr(begin, end - begin));
}

// One pose file per image: by the same stem, else by the same last number
// in the stem (ViSP's franka_image-3.png with franka_pose_rPe_3.yaml).
// The arm whose joint angles the poses are (FolderImportOptions::urdf,
// dh_table), with what the dataset keeps of it.
struct JointArm {
  RobotModel model;  // spatial base at identity, the arm
  std::string urdf_xml, base_link, tip_link;  // a URDF arm (modified DH: generated)
};

StatusOr<std::vector<PosedImage>> PairWithPoseFiles(const std::vector<fs::path>& images, const std::string& dir,
                                                    const std::string& images_root, bool by_folder,
                                                    const PoseConvention& convention, const JointArm* arm,
                                                    std::vector<std::string>* warnings) {
  auto files = by_folder ? StatusOr<std::vector<fs::path>>(std::vector<fs::path>()) : ListFiles(dir, "pose", AnyFile);
  if (!files.ok()) return files.status();
  // Images in the same folder as the poses are not pose files.
  std::vector<fs::path> poses;
  for (const fs::path& p : *files)
    if (!IsImageFile(p)) poses.push_back(p);
  if (poses.empty() && !by_folder) return Status::Error(dir + ": no pose files in the folder");
  std::map<std::string, fs::path> by_stem;
  std::map<long, std::vector<fs::path>> by_number;
  for (const fs::path& p : poses) {
    by_stem[p.stem().string()] = p;
    by_number[LastNumber(p.stem().string())].push_back(p);
  }
  std::vector<PosedImage> pairs;
  int repaired = 0;
  std::string first_repair;
  for (const fs::path& image : images) {
    const std::string stem = image.stem().string();
    fs::path pose;
    if (by_folder) {
      auto found = PoseFileByFolder(image, images_root, dir);
      if (!found.ok()) return found.status();
      pose = *found;
    } else if (by_stem.count(stem)) {
      pose = by_stem[stem];
    } else {
      const long n = LastNumber(stem);
      const auto it = by_number.find(n);
      if (n >= 0 && it != by_number.end() && it->second.size() == 1) pose = it->second.front();
    }
    if (pose.empty()) {
      warnings->push_back((by_folder ? image.lexically_relative(images_root).string() : image.filename().string()) +
                          (by_folder ? ": no pose file in its folder, left out"
                                     : ": no pose file with its stem or number in " + dir + ", left out"));
      continue;
    }
    if (arm != nullptr) {
      auto q = ReadJointFile(pose.string(), arm->model.arm.num_joints(), convention.degrees, convention.key);
      if (!q.ok()) return q.status();
      pairs.push_back(PosedImage{image.string(), q->where, BaseFromHand(arm->model, q->q), q->q});
      continue;
    }
    std::string warning;
    auto written = ReadPoseFile(pose.string(), convention, &warning);
    if (!written.ok()) return written.status();
    if (!warning.empty() && repaired++ == 0) first_repair = pose.string() + ": " + warning;
    pairs.push_back(PosedImage{image.string(), pose.string(), written->pose, std::nullopt});
  }
  if (repaired > 0) {
    warnings->push_back(std::to_string(repaired) + " pose files' rotations re-orthonormalised (not orthonormal "
                        "to 1e-6, within 1e-3), the first " + first_repair);
  }
  if (pairs.empty()) {
    return Status::Error(dir + ": no pose file matches an image (pose files are matched by the image's stem, or "
                               "by the last number in it)");
  }
  return pairs;
}

// The corners of a detection that one homography from the board's plane
// explains (RANSAC, within 1 % of the image diagonal): a board described
// with the wrong layout (a ChArUco board's rows and cols swapped) yields
// corners, but not where one plane puts them.
int ConsistentCorners(const StatusOr<TargetDetection>& d, const TargetDescription& t, const cv::Size& size) {
  if (!d.ok() || d->points.size() < 4) return 0;
  const LandmarkSection l = TargetLandmark(t);
  std::vector<cv::Point2f> board, image;
  for (const auto& p : d->points) {
    if (p.id < 0 || static_cast<size_t>(p.id) >= l.points.size()) continue;
    board.emplace_back(static_cast<float>(l.points[p.id].x()), static_cast<float>(l.points[p.id].y()));
    image.emplace_back(static_cast<float>(p.uv.x()), static_cast<float>(p.uv.y()));
  }
  if (board.size() < 4) return 0;
  std::vector<unsigned char> inliers;
  const double threshold = 0.01 * std::hypot(size.width, size.height);
  const cv::Mat h = cv::findHomography(board, image, cv::RANSAC, threshold, inliers);
  if (h.empty()) return 0;
  return static_cast<int>(std::count(inliers.begin(), inliers.end(), 1));
}

// The corners of `t` in `image` that one plane explains. Alternatives are
// searched with the classic detector's quick pass only: a wrong chessboard
// size would otherwise cost the full search's slow failure on every image.
int ConsistentCornersFound(const cv::Mat& image, const TargetDescription& t, const TargetDetectOptions& o) {
  if (!ValidateTarget(t).ok()) return 0;
  return ConsistentCorners(DetectTarget(image, t, o), t, image.size());
}

// Whether the target reads poorly in the first images: in none, or with
// under half its corners where one plane puts them.
bool ReadsPoorly(const std::vector<cv::Mat>& images, const std::vector<StatusOr<TargetDetection>>& found,
                 const TargetDescription& t) {
  const int board = t.type == TargetType::kCharuco ? (t.rows - 1) * (t.cols - 1) : t.rows * t.cols;
  int consistent = 0;
  for (size_t i = 0; i < found.size(); ++i) consistent += ConsistentCorners(found[i], t, images[i].size());
  return 2 * consistent < board * static_cast<int>(found.size());
}

// The usual description mistakes, tried on `images` (the first few of the
// set): a description whose corners one plane explains clearly more often
// than the one given's (half as many again and 6 more at least) is named
// with its flags.
void AdviseTarget(const std::vector<cv::Mat>& images, const std::vector<StatusOr<TargetDetection>>& found,
                  const TargetDescription& given, const TargetDetectOptions& options, FolderImportResult* result) {
  struct Alternative {
    TargetDescription t;
    std::string flags, what;
  };
  std::vector<Alternative> alternatives;
  const auto rows_cols = [](const TargetDescription& t) {
    return "--target_rows=" + std::to_string(t.rows) + " --target_cols=" + std::to_string(t.cols);
  };
  if (given.type == TargetType::kCharuco) {
    TargetDescription swapped = given;
    std::swap(swapped.rows, swapped.cols);
    alternatives.push_back({swapped, rows_cols(swapped), "with rows and cols swapped"});
    for (int id = 0; id <= kMaxArucoDictionaryId; ++id) {
      if (id == given.dictionary) continue;
      for (const bool swap : {false, true}) {
        TargetDescription d = swap ? swapped : given;
        d.dictionary = id;
        alternatives.push_back({d,
                                std::string("--target_dictionary=") + ArucoDictionaryName(id) +
                                    (swap ? " " + rows_cols(d) : std::string()),
                                std::string("as ") + ArucoDictionaryName(id) + (swap ? ", rows and cols swapped" : "")});
      }
    }
  } else if (given.type == TargetType::kChessboard) {
    // Squares counted instead of inner corners (a chessboard's rows and
    // cols are its inner corners: one fewer than its squares), or the other
    // way round.
    TargetDescription inner = given;
    inner.rows -= 1;
    inner.cols -= 1;
    alternatives.push_back({inner, rows_cols(inner), "counting inner corners (one fewer than the squares)"});
    TargetDescription outer = given;
    outer.rows += 1;
    outer.cols += 1;
    alternatives.push_back({outer, rows_cols(outer), "counting one more corner each way"});
  } else {
    return;
  }
  TargetDetectOptions quick = options;
  quick.chessboard_detector = ChessboardDetector::kClassic;
  quick.chessboard_fallback = false;
  quick.chessboard_quick_only = true;
  int as_given = 0;
  for (size_t i = 0; i < found.size(); ++i) as_given += ConsistentCorners(found[i], given, images[i].size());
  std::vector<int> counts(alternatives.size(), 0);
  int best_count = 0;
  for (size_t a = 0; a < alternatives.size(); ++a) {
    for (const cv::Mat& image : images) counts[a] += ConsistentCornersFound(image, alternatives[a].t, quick);
    best_count = std::max(best_count, counts[a]);
  }
  if (!(best_count >= as_given * 3 / 2 + 6)) return;
  // Dictionaries that share their first markers (DICT_5X5_50 is the start
  // of DICT_5X5_100) read a board alike: all are named.
  std::vector<const Alternative*> best;
  for (size_t a = 0; a < alternatives.size(); ++a) {
    if (counts[a] != best_count) continue;
    const Alternative& first = best.empty() ? alternatives[a] : *best.front();
    const bool another_dictionary = first.t.dictionary != given.dictionary && alternatives[a].t.rows == first.t.rows &&
                                    alternatives[a].t.cols == first.t.cols;
    if (best.empty() || another_dictionary) best.push_back(&alternatives[a]);
  }
  std::ostringstream s;
  s << "the board reads " << best.front()->what << " (" << best_count << " corners on one plane in the first "
    << images.size() << " images, " << as_given << " as given)";
  if (best.size() > 1) {
    s << "; as well:";
    for (size_t i = 1; i < best.size(); ++i) s << (i > 1 ? "," : "") << " " << best[i]->flags;
  }
  result->target_advice_flags = best.front()->flags;
  result->target_advice = s.str();
}

StatusOr<std::optional<JointArm>> LoadJointArm(const FolderImportOptions& o) {
  if (o.urdf.empty() && o.dh_table.empty()) return std::optional<JointArm>();
  if (!o.urdf.empty() && !o.dh_table.empty()) return Status::Error("--urdf and --dh: give one arm, not both");
  if (!o.dh_table.empty()) {
    auto table = ReadDhTable(o.dh_table);
    if (!table.ok()) return Status::Error("--dh: " + table.message());
    JointArm arm;
    arm.model.base = BaseType::kSpatial;
    arm.model.arm = table->arm;
    arm.urdf_xml = table->urdf_xml;
    arm.base_link = table->base_link;
    arm.tip_link = table->tip_link;
    return std::optional<JointArm>(std::move(arm));
  }
  auto urdf = ReadUrdfArm(o.urdf, o.base_link, o.tip_link);
  if (!urdf.ok()) return urdf.status();
  JointArm arm;
  arm.model.base = BaseType::kSpatial;
  arm.urdf_xml = urdf->xml;
  arm.base_link = o.base_link;
  arm.tip_link = o.tip_link;
  arm.model.arm = DhArm(urdf->chain);
  return std::optional<JointArm>(std::move(arm));
}

// The base_from_hand an observation gives for `setup` (see the header).
Rigid3d ObservedBaseFromHand(const Rigid3d& written, PoseDirection direction, HandEyeSetup setup) {
  const Rigid3d base_from_hand = ToBaseFromHand(written, direction);
  return setup == HandEyeSetup::kEyeInHand ? base_from_hand : base_from_hand.Inverse();
}

// Detects the target in every paired image and builds the dataset.
StatusOr<FolderImportResult> BuildDataset(std::vector<PosedImage> pairs, const FolderImportOptions& options,
                                          const TargetDescription& target, HandEyeSetup setup,
                                          PoseDirection direction, std::optional<Rigid3d> hand_from_camera_guess,
                                          FolderImportResult result, const JointArm* arm = nullptr) {
  result.target = target;
  result.setup = setup;
  result.poses_are = direction;
  result.images_total = static_cast<int>(pairs.size());
  std::vector<TargetDetection> detections;
  std::vector<PosedImage> used;
  cv::Size size;
  // The images left out with why: a warning each, and they travel in the
  // dataset (left_out).
  std::vector<std::pair<std::string, std::string>> left_out;
  const auto leave_out = [&](const std::string& file, const std::string& name, const std::string& why) {
    result.warnings.push_back(name + ": " + why + ", left out");
    left_out.emplace_back(file, why);
  };
  // Every image decoded and searched whatever its size; the set's size is
  // then the one most images have (a tie: the intrinsics' size, else the
  // first image's), so one odd image -- a 1 x 1 thumbnail sorting first --
  // is left out by name instead of every other image.
  struct Seen {
    std::string name;
    cv::Size size;
    StatusOr<TargetDetection> detection = Status::Error("not decoded");
    bool decoded = false;
  };
  std::vector<Seen> seen(pairs.size());
  TargetDetectOptions detect = options.detect;
  // The first images and their detections, for the target check
  // (check_target).
  constexpr size_t kTargetCheckImages = 3;
  std::vector<cv::Mat> sample;
  std::vector<StatusOr<TargetDetection>> sample_found;
  bool target_checked = false;
  std::map<std::pair<int, int>, int> sizes;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const PosedImage& p = pairs[i];
    Seen& v = seen[i];
    v.name = fs::path(p.image).filename().string();
    // Through the input guard (a size limit before a byte is read) and the
    // quiet decoder, as every image a program reads.
    StatusOr<std::string> bytes = ReadInputFile(p.image, InputKind::kImage);
    StatusOr<cv::Mat> decoded = bytes.ok() ? DecodeGreyImage(*bytes) : StatusOr<cv::Mat>(bytes.status());
    if (!decoded.ok()) {
      v.detection = decoded.status();
      continue;
    }
    v.decoded = true;
    v.size = decoded->size();
    if (sample.size() < kTargetCheckImages) sample.push_back(*decoded);
    ++sizes[{v.size.width, v.size.height}];
    if (options.progress) options.progress(static_cast<int>(i), static_cast<int>(pairs.size()));
    v.detection = DetectTarget(*decoded, target, detect);
    if (sample_found.size() < sample.size()) sample_found.push_back(v.detection);
    // The first images read poorly: the usual description mistakes tried
    // now, before the rest of the set pays for the wrong description.
    if (options.check_target && !target_checked &&
        (sample_found.size() == kTargetCheckImages || i + 1 == pairs.size())) {
      target_checked = true;
      if (ReadsPoorly(sample, sample_found, target)) {
        AdviseTarget(sample, sample_found, target, options.detect, &result);
        if (!result.target_advice.empty()) return result;
      }
    }
    // A set whose boards need the inverse image (framed, inverted): the
    // later images try it first (TargetDetectOptions).
    if (v.detection.ok() && v.detection->detector.find("(inverted image)") != std::string::npos)
      detect.chessboard_inverted_first = true;
  }
  int most = 0;
  for (const Seen& v : seen) {
    if (!v.decoded) continue;
    const int n = sizes[{v.size.width, v.size.height}];
    const bool intrinsics_size = options.intrinsics && options.intrinsics->width == v.size.width &&
                                 options.intrinsics->height == v.size.height;
    const bool size_is_intrinsics = options.intrinsics && options.intrinsics->width == size.width &&
                                    options.intrinsics->height == size.height;
    if (n > most || (n == most && intrinsics_size && !size_is_intrinsics)) {
      most = n;
      size = v.size;
    }
  }
  int decoded_count = 0;
  for (const Seen& v : seen) decoded_count += v.decoded ? 1 : 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Seen& v = seen[i];
    if (!v.decoded) {
      leave_out(pairs[i].image, v.name, v.detection.message());
      continue;
    }
    if (v.size != size) {
      std::ostringstream why;
      why << "size " << v.size.width << "x" << v.size.height << " differs from the set's " << size.width << "x"
          << size.height << " (" << most << " of " << decoded_count << " images)";
      leave_out(pairs[i].image, v.name, why.str());
      continue;
    }
    if (!v.detection.ok()) {
      leave_out(pairs[i].image, v.name, v.detection.message());
      continue;
    }
    detections.push_back(*v.detection);
    used.push_back(pairs[i]);
    result.observation_pairs.push_back(i);
  }
  if (used.empty()) {
    std::ostringstream s;
    s << "the target (" << TargetTypeName(target.type) << " " << target.rows << " x " << target.cols
      << ") was found in none of the " << pairs.size() << " images; check --target_rows and --target_cols "
      << "(a chessboard counts inner corners, a ChArUco board squares)";
    if (!left_out.empty()) {
      s << "; " << fs::path(left_out.front().first).filename().string() << ": " << left_out.front().second;
      if (left_out.size() > 1) s << " (and " << left_out.size() - 1 << " more left out)";
    }
    return Status::Error(s.str());
  }
  result.images_used = static_cast<int>(used.size());
  if (options.disambiguate_symmetric_boards && IsHalfTurnSymmetric(target) && used.size() >= 3) {
    std::vector<Rigid3d> base_from_hand;
    for (const PosedImage& p : used) base_from_hand.push_back(ObservedBaseFromHand(p.written_pose, direction, setup));
    result.boards_flipped = DisambiguateSymmetricBoards(target, base_from_hand, size, &detections);
  }
  result.pairs = std::move(pairs);

  Dataset& d = result.dataset;
  d.name = options.name;
  d.camera.width = size.width;
  d.camera.height = size.height;
  d.camera.has_pixel_pitch = false;
  d.camera.num_distortion = 5;
  Camera camera;
  std::optional<Camera> nominal = options.intrinsics;
  if (!nominal && !options.intrinsics_file.empty()) {
    CameraFileOptions read;
    read.image_width = size.width;
    read.image_height = size.height;
    read.key = options.intrinsics_key;
    auto file = ReadCameraFile(options.intrinsics_file, read);
    if (!file.ok()) return Status::Error("--intrinsics: " + file.message());
    nominal = file->camera;
    result.intrinsics_layout = file->format;
    for (const std::string& note : file->notes) result.warnings.push_back(options.intrinsics_file + ": " + note);
  }
  if (nominal) {
    camera = *nominal;
    // A camera file made for another resolution (camera_info's
    // image_width / image_height, FileStorage's) does not describe these
    // images: refused rather than used.
    if (camera.width > 0 && camera.height > 0 && (camera.width != size.width || camera.height != size.height)) {
      std::ostringstream s;
      s << "the intrinsics are for " << camera.width << "x" << camera.height << " images, these are " << size.width
        << "x" << size.height << " (a camera file for another resolution or binning)";
      return Status::Error(s.str());
    }
  } else {
    camera = NominalCamera(size.width, size.height);
  }
  camera.pixel_pitch_x = camera.pixel_pitch_y = 1.0;
  camera.width = size.width;
  camera.height = size.height;
  d.camera.camera = camera;
  d.landmark = TargetLandmark(target);
  d.landmark.target = target;
  d.robot.model.base = BaseType::kSpatial;
  d.robot.setup = setup;
  if (options.frames) {
    d.robot.has_frames = true;
    d.robot.frames = *options.frames;
  }
  if (hand_from_camera_guess) d.robot.model.hand_from_camera = *hand_from_camera_guess;
  // Eye-to-hand, the chain's robot pose is hand_from_base: the joints'
  // forward kinematics, inverted, go into the dataset as poses (a chain
  // through the joints runs base to hand only, estimation/refine/chain.h).
  const bool joints_as_poses = arm != nullptr && setup == HandEyeSetup::kEyeToHand;
  if (joints_as_poses) {
    result.pose_layout += ", turned into the hand's poses by the arm's forward kinematics";
    result.warnings.push_back("eye_to_hand: the joint angles are in the dataset as the hand's poses (the arm's "
                              "forward kinematics); joint offsets are not refined");
  }
  if (arm != nullptr && !joints_as_poses) {
    // The arm whose joints the observations give (a URDF goes beside the
    // dataset as robot.urdf: WriteDataset writes its text there).
    d.robot.model.arm = arm->model.arm;
    if (!arm->urdf_xml.empty()) {
      d.robot.urdf = "robot.urdf";
      d.robot.urdf_xml = arm->urdf_xml;
      d.robot.base_link = arm->base_link;
      d.robot.tip_link = arm->tip_link;
    }
  }
  d.stations.resize(1);
  const fs::path out_dir = fs::absolute(options.dataset_dir.empty() ? "." : options.dataset_dir);
  for (size_t i = 0; i < used.size(); ++i) {
    Observation o;
    o.station = 0;
    // Joint angles come with direction base_from_hand (ImportFolder refuses
    // --poses_are with them): eye-to-hand they go in as poses like the rest.
    if (used[i].joints && !joints_as_poses) {
      o.joints = *used[i].joints;
    } else {
      o.base_from_hand = ObservedBaseFromHand(used[i].written_pose, direction, setup);
    }
    o.image = DatasetImagePath(used[i].image, out_dir.string(), options.absolute_image_paths);
    o.points = detections[i].points;
    o.segments = detections[i].segments;
    o.conics = detections[i].conics;
    d.observations.push_back(std::move(o));
  }
  for (const auto& [image, why] : left_out)
    d.left_out.push_back({DatasetImagePath(image, out_dir.string(), options.absolute_image_paths), why});
  return result;
}

// The direction and setup to use: the poses file's when it says, the
// flags' otherwise; a flag that contradicts the file is an error.
Status Resolve(const FolderImportOptions& options, const PoseFileFacts& facts, const std::string& file,
               PoseDirection* direction, HandEyeSetup* setup) {
  if (facts.direction && options.poses_are && *facts.direction != *options.poses_are) {
    return Status::Error("--poses_are=" + std::string(PoseDirectionName(*options.poses_are)) + " contradicts " +
                         file + ", whose poses are " + PoseDirectionName(*facts.direction));
  }
  if (facts.setup && options.setup && *facts.setup != *options.setup) {
    return Status::Error("--setup=" + std::string(HandEyeSetupName(*options.setup)) + " contradicts " + file +
                         ", a " + HandEyeSetupName(*facts.setup) + " calibration");
  }
  *direction = facts.direction ? *facts.direction : options.poses_are.value_or(PoseDirection::kBaseFromHand);
  if (!facts.setup && !options.setup) {
    return Status::Error("--setup: missing: eye_in_hand (the camera on the hand, the target fixed) or eye_to_hand "
                         "(the camera fixed, the target on the hand)");
  }
  *setup = facts.setup ? *facts.setup : *options.setup;
  return Status::Ok();
}

StatusOr<Rigid3d> GuessPose(const yaml::Node& node) {
  // {x, y, z, qx, qy, qz, qw}, as cal_data.yaml writes its guesses.
  const Eigen::Vector3d t(node.Required("x").Number(), node.Required("y").Number(), node.Required("z").Number());
  const Eigen::Vector4d q(node.Required("qw").Number(), node.Required("qx").Number(), node.Required("qy").Number(),
                          node.Required("qz").Number());
  auto rotation = CheckedQuaternion(q, nullptr);
  if (!rotation.ok()) yaml::Fail(node.path(), rotation.message());
  return Rigid3d(*rotation, t);
}

}  // namespace

std::vector<PoseReread> RereadPoses(const FolderImportOptions& options, const FolderImportResult& result) {
  const PoseConvention& c = options.convention;
  std::vector<PoseReread> out;
  // Eye-to-hand joint angles are in the dataset as the poses their forward
  // kinematics give (BuildDataset): the other angle unit is the one other
  // reading of them (eye-in-hand, the dataset keeps the joints and the check
  // reads them as degrees when they exceed +-2 pi).
  if (result.setup == HandEyeSetup::kEyeToHand && !result.pairs.empty() && result.pairs.front().joints) {
    const auto arm = LoadJointArm(options);
    if (!arm.ok() || !arm->has_value()) return out;
    const double scale = c.degrees ? 180.0 / M_PI : M_PI / 180.0;
    PoseReread r{std::string("with the joint angles in ") + (c.degrees ? "radians" : "degrees"),
                 std::string("--pose_angle_units=") + (c.degrees ? "rad" : "deg"), {}};
    for (const size_t i : result.observation_pairs) {
      const Eigen::VectorXd q = *result.pairs[i].joints * scale;
      r.base_from_hand.push_back(
          ObservedBaseFromHand(BaseFromHand((*arm)->model, q), PoseDirection::kBaseFromHand, result.setup));
    }
    out.push_back(std::move(r));
    return out;
  }
  if (!c.format || result.pairs.empty()) return out;
  struct Way {
    std::string what, flags;
    PoseConvention convention;
  };
  std::vector<Way> ways;
  const auto other_unit = [&c](PoseConvention* x, std::string* what, std::string* flags) {
    x->degrees = !c.degrees;
    *what += std::string(what->empty() ? "with " : " and ") + "the angles in " + (x->degrees ? "degrees" : "radians");
    *flags += std::string(flags->empty() ? "" : " ") + "--pose_angle_units=" + (x->degrees ? "deg" : "rad");
  };
  const RpyOrder orders[] = {RpyOrder::kRollPitchYaw, RpyOrder::kYawPitchRoll, RpyOrder::kXyzIntrinsic};
  switch (*c.format) {
    case PoseFormat::kXyzRpy:
    case PoseFormat::kXyzRotvec: {
      const bool rpy = *c.format == PoseFormat::kXyzRpy;
      for (int unit = 0; unit < 2; ++unit) {
        // The other unit alone; angles in another order (or kind), in either unit.
        if (unit == 1) {
          Way w{"", "", c};
          other_unit(&w.convention, &w.what, &w.flags);
          ways.push_back(w);
        }
        for (const RpyOrder o : orders) {
          if (rpy && o == c.rpy_order) continue;
          Way w{std::string("with the angles read as ") + RpyOrderName(o) + " angles",
                std::string(rpy ? "" : "--pose_format=xyz_rpy ") + "--rpy_order=" + RpyOrderName(o), c};
          w.convention.format = PoseFormat::kXyzRpy;
          w.convention.rpy_order = o;
          if (unit == 1) other_unit(&w.convention, &w.what, &w.flags);
          ways.push_back(w);
        }
        if (rpy) {
          Way w{"with the angles read as a rotation vector", "--pose_format=xyz_rotvec", c};
          w.convention.format = PoseFormat::kXyzRotvec;
          if (unit == 1) other_unit(&w.convention, &w.what, &w.flags);
          ways.push_back(w);
        }
      }
      break;
    }
    case PoseFormat::kXyzQuatXyzw:
    case PoseFormat::kXyzQuatWxyz: {
      const bool xyzw = *c.format == PoseFormat::kXyzQuatXyzw;
      Way w{std::string("with the quaternion read as ") + (xyzw ? "qw qx qy qz" : "qx qy qz qw"),
            std::string("--pose_format=") + (xyzw ? "xyz_quat_wxyz" : "xyz_quat_xyzw"), c};
      w.convention.format = xyzw ? PoseFormat::kXyzQuatWxyz : PoseFormat::kXyzQuatXyzw;
      ways.push_back(w);
      break;
    }
    case PoseFormat::kMatrix4x4:
      return out;
  }
  for (const Way& w : ways) {
    std::vector<Rigid3d> written(result.pairs.size());
    bool read = true;
    if (result.poses_from_list) {
      auto list = ReadPoseList(options.poses, w.convention);
      read = list.ok() && list->poses.size() == result.pairs.size();
      for (size_t i = 0; read && i < written.size(); ++i) written[i] = list->poses[i].pose;
    } else {
      for (size_t i = 0; read && i < written.size(); ++i) {
        std::string warning;
        auto pose = ReadPoseFile(result.pairs[i].pose_where, w.convention, &warning);
        read = pose.ok();
        if (read) written[i] = pose->pose;
      }
    }
    if (!read) continue;
    PoseReread r{w.what, w.flags, {}};
    for (const size_t i : result.observation_pairs)
      r.base_from_hand.push_back(ObservedBaseFromHand(written[i], result.poses_are, result.setup));
    out.push_back(std::move(r));
  }
  return out;
}

StatusOr<UrdfArm> ReadUrdfArm(const std::string& urdf, const std::string& base_link, const std::string& tip_link) {
  if (base_link.empty() || tip_link.empty())
    return Status::Error("--urdf: give --base_link and --tip_link (the arm's first and last links)");
  StatusOr<std::string> xml = ReadInputFile(urdf, InputKind::kDataset);
  if (!xml.ok()) return Status::Error("--urdf: " + urdf + ": " + xml.message());
  auto chain = ParseUrdfChain(*xml, base_link, tip_link);
  if (!chain.ok()) return Status::Error("--urdf: " + urdf + ": " + chain.message());
  return UrdfArm{*xml, std::make_shared<const UrdfChain>(std::move(chain).value())};
}

bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i])), db = std::isdigit(static_cast<unsigned char>(b[j]));
    if (da && db) {
      size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      // Compare as numbers: strip leading zeros, then by length, then digits.
      size_t ia = i, jb = j;
      while (ia + 1 < ie && a[ia] == '0') ++ia;
      while (jb + 1 < je && b[jb] == '0') ++jb;
      if (ie - ia != je - jb) return ie - ia < je - jb;
      const int c = a.compare(ia, ie - ia, b, jb, je - jb);
      if (c != 0) return c < 0;
      if (ie - i != je - j) return ie - i < je - j;  // fewer leading zeros first
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

Status FolderImportOptions::Validate() const {
  if (Status s = convention.Validate(); !s.ok()) return s;
  return ValidateTarget(target);
}

// Modified (Craig) rows, T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i)
// TransZ(d_i), are one URDF joint each: origin RotX(alpha) TransX(a)
// RotZ(theta_offset) TransZ(d), axis z (TransZ commutes with the joint's
// rotation about z).
StatusOr<DhTableArm> ReadDhTable(const std::string& path) {
  struct Table {
    bool modified = false;
    std::vector<DhJoint> joints;
  };
  auto table = yaml::Guarded<Table>(path, [&]() {
    const yaml::Node root = yaml::LoadFile(path, yaml::NonFinite::kNotAllowed, InputKind::kDataset);
    root.RequireMap();
    Table t;
    if (const yaml::Node c = root.Optional("convention")) {
      const std::string name = c.String();
      if (name != "standard" && name != "modified")
        yaml::Fail(c.path(), "expected standard (the paper's eq. 7) or modified (Craig's), got '" +
                                 yaml::Printable(name) + "'");
      t.modified = name == "modified";
    }
    const yaml::Node rows = root.Required("arm_dh");
    rows.RequireSequence();
    if (rows.Size() == 0) yaml::Fail(rows.path(), "the list is empty");
    for (size_t i = 0; i < rows.Size(); ++i) t.joints.push_back(ParseDhJoint(rows[i], true));
    return t;
  });
  if (!table.ok()) return table.status();
  DhTableArm arm;
  if (!table->modified) {
    arm.arm = DhArm(table->joints);
    return arm;
  }
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\"?>\n<robot name=\"modified_dh_arm\">\n  <link name=\"base\"/>\n";
  for (size_t i = 0; i < table->joints.size(); ++i) {
    const DhJoint& j = table->joints[i];
    const Rigid3d origin = Rigid3d(Eigen::Matrix3d(Eigen::AngleAxisd(j.alpha, Eigen::Vector3d::UnitX())),
                                   Eigen::Vector3d(j.a, 0.0, 0.0)) *
                           Rigid3d(Eigen::Matrix3d(Eigen::AngleAxisd(j.theta_offset, Eigen::Vector3d::UnitZ())),
                                   Eigen::Vector3d(0.0, 0.0, j.d));
    x << "  <link name=\"link" << i + 1 << "\"/>\n  <joint name=\"joint" << i + 1 << "\" type=\""
      << (j.HasLimits() ? "revolute" : "continuous") << "\"><parent link=\"" << (i == 0 ? std::string("base") : "link" + std::to_string(i))
      << "\"/><child link=\"link" << i + 1 << "\"/><origin " << UrdfOriginAttributes(origin)
      << "/><axis xyz=\"0 0 1\"/>";
    if (j.HasLimits()) x << "<limit lower=\"" << j.min_angle << "\" upper=\"" << j.max_angle << "\" effort=\"0\" velocity=\"0\"/>";
    x << "</joint>\n";
  }
  x << "</robot>\n";
  arm.urdf_xml = x.str();
  arm.base_link = "base";
  arm.tip_link = "link" + std::to_string(table->joints.size());
  auto chain = ParseUrdfChain(arm.urdf_xml, arm.base_link, arm.tip_link);
  if (!chain.ok()) return Status::Error(path + ": " + chain.message());
  arm.arm = DhArm(std::make_shared<const UrdfChain>(std::move(chain).value()));
  return arm;
}

StatusOr<FolderImportResult> ImportFolder(const FolderImportOptions& options) {
  if (options.images.empty()) return Status::Error("--images: missing (the folder of images)");
  if (options.poses.empty()) return Status::Error("--poses: missing (a poses file, or a folder of one per image)");
  if (Status s = options.Validate(); !s.ok()) return Status::Error("--target: " + s.message());
  auto images = ListFiles(options.images, "image", IsImageFile);
  if (!images.ok()) return images.status();
  // None in the folder itself: one folder per pose below it.
  const bool nested = images->empty();
  if (nested) images = ListImagesBelow(options.images);
  if (!images.ok()) return images.status();
  if (images->empty()) {
    return Status::Error(options.images + ": no images (png, jpg, jpeg, bmp, tif, tiff, pgm, ppm) in the folder or " +
                         std::to_string(kMaxImageDepth - 1) + " folders below it");
  }
  FolderImportResult result;
  PoseFileFacts facts;
  std::vector<PosedImage> pairs;
  std::error_code ec;
  const auto arm = LoadJointArm(options);
  if (!arm.ok()) return arm.status();
  const JointArm* joint_arm = arm->has_value() ? &**arm : nullptr;
  if (joint_arm != nullptr) {
    // Joint angles give base_from_hand through the arm: the flags that say
    // how written poses read do not apply to them.
    if (options.poses_are && *options.poses_are != PoseDirection::kBaseFromHand)
      return Status::Error("--poses_are=hand_from_base: joint angles give base_from_hand through the arm (--urdf, "
                           "--dh); leave --poses_are out");
    if (options.convention.metres_per_unit != 1.0)
      return Status::Error("--pose_units: joint angles have no length unit (the arm's lengths are the URDF's or the "
                           "DH table's, in metres); leave --pose_units out");
    if (options.convention.transpose_rotations)
      return Status::Error("--pose_rotations_transposed: joint angles hold no rotation matrices; leave it out");
  }
  if (joint_arm != nullptr && !fs::is_directory(options.poses, ec)) {
    if (!fs::exists(options.poses, ec)) return Status::Error(options.poses + ": joints file not found");
    auto rows = ReadJointList(options.poses, joint_arm->model.arm.num_joints(), options.convention.degrees);
    if (!rows.ok()) return rows.status();
    if (rows->size() != images->size()) {
      return Status::Error(options.poses + ": " + std::to_string(rows->size()) + " rows of joint angles for " +
                           std::to_string(images->size()) + " images in " + options.images +
                           ": give one row per image, in the images' sorted order");
    }
    for (size_t i = 0; i < images->size(); ++i) {
      pairs.push_back(PosedImage{(*images)[i].string(), (*rows)[i].where, BaseFromHand(joint_arm->model, (*rows)[i].q),
                                 (*rows)[i].q});
    }
    result.pose_layout = "joint angles, one row per image (" + std::to_string(joint_arm->model.arm.num_joints()) +
                         " joints)";
    result.poses_from_list = true;
    HandEyeSetup setup = options.setup.value_or(HandEyeSetup::kEyeInHand);
    if (!options.setup)
      return Status::Error("--setup: missing: eye_in_hand (the camera on the hand, the target fixed) or eye_to_hand "
                           "(the camera fixed, the target on the hand)");
    return BuildDataset(std::move(pairs), options, options.target, setup, PoseDirection::kBaseFromHand, std::nullopt,
                        std::move(result), joint_arm);
  }
  if (fs::is_directory(options.poses, ec)) {
    auto paired = PairWithPoseFiles(*images, options.poses, options.images, nested, options.convention, joint_arm,
                                    &result.warnings);
    if (!paired.ok()) return paired.status();
    pairs = std::move(paired).value();
    result.pose_layout = nested ? "one folder per image, its pose file beside it" : "one pose file per image, matched by stem";
  } else {
    if (!fs::exists(options.poses, ec)) return Status::Error(options.poses + ": poses file not found");
    auto list = ReadPoseList(options.poses, options.convention);
    if (!list.ok()) return list.status();
    facts = list->facts;
    for (const std::string& w : list->warnings) result.warnings.push_back(w);
    result.pose_layout = list->layout;
    if (list->poses.size() != images->size()) {
      std::ostringstream s;
      s << options.poses << ": " << list->poses.size() << (list->poses.size() == 1 ? " pose" : " poses") << " ("
        << list->layout << ") for " << images->size() << " images in " << options.images
        << ": give one pose per image, in the images' sorted order (first " << images->front().filename().string()
        << ", last " << images->back().filename().string() << ")";
      return Status::Error(s.str());
    }
    for (size_t i = 0; i < images->size(); ++i) {
      pairs.push_back(PosedImage{(*images)[i].string(), list->poses[i].where, list->poses[i].pose, std::nullopt});
    }
    result.poses_from_list = true;
  }
  PoseDirection direction = PoseDirection::kBaseFromHand;
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;
  if (Status s = Resolve(options, facts, options.poses, &direction, &setup); !s.ok()) return s;
  FolderImportOptions with_frames = options;
  if (!with_frames.frames && facts.frames) with_frames.frames = facts.frames;
  return BuildDataset(std::move(pairs), with_frames, options.target, setup, direction, std::nullopt,
                      std::move(result), joint_arm);
}

StatusOr<FolderImportResult> ImportIndustrialCalibration(const std::string& cal_data,
                                                         const FolderImportOptions& options) {
  std::error_code ec;
  const fs::path file = fs::is_directory(cal_data, ec) ? fs::path(cal_data) / "cal_data.yaml" : fs::path(cal_data);
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  struct Parsed {
    std::vector<std::pair<std::string, std::string>> data;  // image, pose (relative to dir)
    TargetDescription target;
    std::optional<Camera> intrinsics;
    bool static_camera = false;
    std::optional<Rigid3d> camera_guess;
  };
  auto parsed = yaml::Guarded<Parsed>(file.string(), [&]() {
    const yaml::Node root = yaml::LoadFile(file.string());
    root.RequireMap();
    Parsed p;
    const yaml::Node data = root.Required("data");
    data.RequireSequence();
    for (size_t i = 0; i < data.size(); ++i) {
      p.data.emplace_back(data[i].Required("image").String(), data[i].Required("pose").String());
    }
    if (p.data.empty()) yaml::Fail("data", "the list is empty");
    const yaml::Node finder = root.Required("target_finder");
    const std::string type = finder.Required("type").String();
    if (type != "CharucoGridTargetFinder") {
      yaml::Fail("target_finder.type", "'" + yaml::Printable(type) +
                                           "' is not supported (supported: CharucoGridTargetFinder); import "
                                           "with --source=folder and --target=... instead");
    }
    // industrial_calibration's rows x cols are OpenCV's squaresY x squaresX.
    p.target.type = TargetType::kCharuco;
    p.target.rows = finder.Required("rows").Integer();
    p.target.cols = finder.Required("cols").Integer();
    p.target.square = finder.Required("chessboard_dim").PositiveNumber();
    p.target.marker = finder.Required("aruco_marker_dim").PositiveNumber();
    p.target.dictionary = finder.Required("dictionary").Integer();
    if (Status s = ValidateTarget(p.target); !s.ok()) yaml::Fail("target_finder", s.message());
    if (const yaml::Node k = root.Optional("intrinsics")) {
      Camera c;
      const double fx = k.Required("fx").PositiveNumber(), fy = k.Required("fy").PositiveNumber();
      c.focal_length = fy;
      c.scale_x = fx / fy;
      c.cx = k.Required("cx").Number();
      c.cy = k.Required("cy").Number();
      p.intrinsics = c;
    }
    if (const yaml::Node s = root.Optional("static_camera")) p.static_camera = s.Bool();
    // The camera guess: camera_mount is the base for a static camera, the
    // tool mount otherwise; either way our hand_from_camera. The target's
    // guess is not used: its frame depends on the detector's ChArUco board
    // convention (OpenCV before 4.6 turns the board 180 degrees about x),
    // and the refinement's other seeds place the target.
    if (const yaml::Node g = root.Optional("camera_mount_to_camera_guess")) p.camera_guess = *GuessPose(g);
    return p;
  });
  if (!parsed.ok()) return parsed.status();
  FolderImportResult result;
  std::vector<PosedImage> pairs;
  PoseConvention named = options.convention;
  int repaired = 0;
  for (const auto& [image, pose] : parsed->data) {
    const fs::path pose_path = dir / pose;
    std::string warning;
    auto written = ReadPoseFile(pose_path.string(), named, &warning);
    if (!written.ok()) return written.status();
    if (!warning.empty()) ++repaired;
    pairs.push_back(PosedImage{(dir / image).string(), pose_path.string(), written->pose, std::nullopt});
  }
  if (repaired > 0) result.warnings.push_back(std::to_string(repaired) + " pose files re-orthonormalised");
  result.pose_layout = "cal_data.yaml pairs, poses as x, y, z, qx, qy, qz, qw (the tool mount in the base frame)";
  FolderImportOptions o = options;
  if (parsed->intrinsics && !o.intrinsics && o.intrinsics_file.empty()) o.intrinsics = parsed->intrinsics;
  if (o.name == "folder") o.name = fs::absolute(dir).filename().string();
  const HandEyeSetup setup = parsed->static_camera ? HandEyeSetup::kEyeToHand : HandEyeSetup::kEyeInHand;
  if (options.setup && *options.setup != setup) {
    return Status::Error("--setup=" + std::string(HandEyeSetupName(*options.setup)) + " contradicts " +
                         file.string() + " (static_camera: " + (parsed->static_camera ? "true" : "false") + ")");
  }
  return BuildDataset(std::move(pairs), o, parsed->target, setup, PoseDirection::kBaseFromHand,
                      parsed->camera_guess, std::move(result));
}

}  // namespace activecal
