// Image datasets end to end in the library: the `landmark.target` key, the
// rendered corridor (estimation/simulation/render_dataset.h), detection of every image
// against the truth, the detections.json cache, and bad images left out with
// one warning each (estimation/detection/image_detection.h).
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "estimation/dataset/dataset_io.h"
#include "estimation/detection/image_detection.h"
#include "estimation/simulation/render_dataset.h"
#include "estimation/simulation/simulate.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;

// Detected corners against the truth on renders (blur 0.8 px, noise 2 grey
// levels, landmark 20-70 px across at 5-8 m): the detector's accuracy is
// about 0.03 px (tests/estimation/detection/irl_detector_test.cc), so this is loose.
constexpr double kCornerRmsPx = 0.1;

class TempDir {
 public:
  TempDir() {
    std::string templ = (fs::temp_directory_path() / "activecal_images_XXXXXX").string();
    EXPECT_NE(::mkdtemp(templ.data()), nullptr);
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string Sub(const std::string& name) const { return (fs::path(path_) / name).string(); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

Scenario Corridor(int postures) {
  auto s = ReadScenario(ACTIVECAL_SOURCE_DIR "/datasets/scenarios/corridor.yaml");
  EXPECT_TRUE(s.ok()) << s.message();
  Scenario scenario = *s;
  scenario.postures_per_station = postures;
  scenario.noise_px = 0.0;  // the features kept for comparison are then the truth
  return scenario;
}

// A rendered corridor in `dir`, and the exact features of each observation.
struct Rendered {
  Dataset dataset;                      // as written: images, no features
  std::vector<Observation> truth;       // noise-free features, same order
};

Rendered RenderCorridor(const std::string& dir, int postures, uint64_t seed = 1) {
  auto sim = Simulate(Corridor(postures), seed);
  EXPECT_TRUE(sim.ok()) << sim.message();
  Rendered r;
  r.truth = sim->dataset.observations;
  DatasetRenderOptions options;
  auto rendered = RenderDatasetImages(&*sim, dir, options, seed);
  EXPECT_TRUE(rendered.ok()) << rendered.message();
  EXPECT_EQ(rendered->images, static_cast<int>(sim->dataset.observations.size()));
  EXPECT_TRUE(WriteDataset(sim->dataset, dir).ok());
  auto read = ReadDataset(dir);
  EXPECT_TRUE(read.ok()) << read.message();
  r.dataset = *read;
  return r;
}

double CornerRms(const std::vector<Observation>& detected, const std::vector<Observation>& truth) {
  double sum = 0.0;
  int n = 0;
  for (size_t i = 0; i < detected.size(); ++i) {
    for (const PointObservation& p : detected[i].points) {
      for (const PointObservation& t : truth[i].points) {
        if (t.id != p.id) continue;
        sum += (p.uv - t.uv).squaredNorm();
        ++n;
      }
    }
  }
  return n > 0 ? std::sqrt(sum / n) : INFINITY;
}

// --- landmark.target --------------------------------------------------------

std::string DatasetText(const Dataset& d, const TempDir& tmp) {
  EXPECT_TRUE(WriteDataset(d, tmp.path()).ok());
  std::ifstream in(tmp.Sub("dataset.yaml"));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Writes the dataset with its landmark section replaced by `landmark` (YAML).
std::string WithLandmark(const std::string& text, const std::string& landmark, const TempDir& tmp) {
  YAML::Node root = YAML::Load(text);
  root["landmark"] = YAML::Load(landmark);
  const std::string dir = tmp.Sub("edited");
  fs::create_directories(dir);
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << root;
  std::ofstream(dir + "/dataset.yaml") << e.c_str();
  return dir;
}

const char* kIdentity = "world_from_landmark: {rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], translation: [0, 0, 0]}";

TEST(LandmarkTarget, SimulatedIrlDatasetNamesItsTarget) {
  TempDir tmp;
  auto sim = Simulate(Corridor(1), 1);
  ASSERT_TRUE(sim.ok());
  ASSERT_TRUE(sim->dataset.landmark.target.has_value());
  EXPECT_EQ(sim->dataset.landmark.target->type, TargetType::kIrl2001);
  const std::string text = DatasetText(sim->dataset, tmp);
  EXPECT_NE(text.find("target: {type: irl2001}"), std::string::npos);
  // Written with its expansion beside it, and read back the same.
  auto back = ReadDataset(tmp.path());
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_TRUE(back->landmark.target.has_value());
  EXPECT_EQ(back->landmark.points.size(), 8u);
  EXPECT_EQ(back->landmark.segments.size(), 8u);
}

TEST(LandmarkTarget, TargetAloneExpands) {
  TempDir tmp;
  auto sim = Simulate(Corridor(1), 1);
  ASSERT_TRUE(sim.ok());
  const std::string text = DatasetText(sim->dataset, tmp);
  auto irl = ReadDataset(WithLandmark(text, std::string("{") + kIdentity + ", target: {type: irl2001}}", tmp));
  ASSERT_TRUE(irl.ok()) << irl.message();
  EXPECT_EQ(irl->landmark.points.size(), 8u);
  EXPECT_NEAR(irl->landmark.points[2].x(), 0.10, 1e-15);

  // A chessboard target: 4 x 4 corners, so observation ids 0-7 stay valid.
  auto board = ReadDataset(WithLandmark(
      text, std::string("{") + kIdentity + ", target: {type: chessboard, rows: 4, cols: 4, square: 0.03}}", tmp));
  ASSERT_TRUE(board.ok()) << board.message();
  EXPECT_EQ(board->landmark.points.size(), 16u);
  EXPECT_EQ(board->landmark.segments.size(), 8u);  // 4 rows and 4 columns
  EXPECT_NEAR(board->landmark.points[5].x(), 0.03, 1e-15);
  EXPECT_NEAR(board->landmark.points[5].y(), 0.03, 1e-15);
}

TEST(LandmarkTarget, BadTargetsNameTheKey) {
  TempDir tmp;
  auto sim = Simulate(Corridor(1), 1);
  ASSERT_TRUE(sim.ok());
  const std::string text = DatasetText(sim->dataset, tmp);
  const struct {
    std::string landmark, key;
  } cases[] = {
      {"target: {type: chessboard, cols: 4, square: 0.03}", "landmark.target.rows"},
      {"target: {type: dartboard}", "landmark.target.type"},
      {"target: {type: circle_grid, rows: 3, cols: 3, square: 0.03, radius: 0.02}", "landmark.target"},
      {"target: [1, 2]", "landmark.target"},
      {"target: {type: irl2001}, points: [[0, 0, 0], [1, 0, 0]]", "landmark.points"},
      {"target: {type: irl2001}, segments: [[0, 1]]", "landmark.segments"},
      {"target: {type: irl2001}, spheres: [{center: [0, 0, 0], radius: 1}]", "landmark.spheres"},
  };
  for (const auto& c : cases) {
    auto read = ReadDataset(WithLandmark(text, std::string("{") + kIdentity + ", " + c.landmark + "}", tmp));
    ASSERT_FALSE(read.ok()) << c.landmark;
    EXPECT_NE(read.message().find(c.key + ":"), std::string::npos) << read.message();
    EXPECT_EQ(read.message().find('\n'), std::string::npos) << read.message();
  }
}

// --- Rendering and detection --------------------------------------------------

TEST(ImageDetection, RenderedCorridorIsDetectedToTheTruth) {
  TempDir tmp;
  Rendered r = RenderCorridor(tmp.path(), 2);
  ASSERT_TRUE(NeedsDetection(r.dataset));
  for (const Observation& o : r.dataset.observations) {
    EXPECT_TRUE(o.points.empty());
    EXPECT_TRUE(fs::exists(tmp.Sub(o.image))) << o.image;
  }
  Dataset d = r.dataset;
  auto found = DetectDatasetImages(&d, tmp.path(), {});
  ASSERT_TRUE(found.ok()) << found.message();
  EXPECT_EQ(found->images_total, 12);
  EXPECT_EQ(found->images_detected, 12);  // the landmark is 20-70 px across: all found
  EXPECT_EQ(found->images_left_out, 0);
  EXPECT_TRUE(found->warnings.empty());
  ASSERT_EQ(d.observations.size(), 12u);
  for (const Observation& o : d.observations) {
    EXPECT_EQ(o.points.size(), 8u);
    EXPECT_EQ(o.segments.size(), 8u);
  }
  const double rms = CornerRms(d.observations, r.truth);
  std::printf("rendered corridor: corner RMS %.4f px over %zu images\n", rms, d.observations.size());
  EXPECT_LT(rms, kCornerRmsPx);
  EXPECT_FALSE(NeedsDetection(d));
}

TEST(ImageDetection, SameSeedSameImages) {
  TempDir a, b;
  RenderCorridor(a.path(), 1, 7);
  RenderCorridor(b.path(), 1, 7);
  for (int i = 0; i < 6; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "images/%03d.png", i);
    EXPECT_EQ(HashFile(a.Sub(name)), HashFile(b.Sub(name))) << name;
  }
}

TEST(ImageDetection, CacheIsReusedWhenHashesMatch) {
  TempDir tmp;
  Rendered r = RenderCorridor(tmp.path(), 1);
  ImageDetectionOptions options;
  options.cache_path = tmp.Sub("out/detections.json");
  fs::create_directories(tmp.Sub("out"));
  Dataset first = r.dataset;
  auto one = DetectDatasetImages(&first, tmp.path(), options);
  ASSERT_TRUE(one.ok()) << one.message();
  EXPECT_EQ(one->reused, 0);
  EXPECT_TRUE(one->cache_written);
  const YAML::Node cache = YAML::LoadFile(options.cache_path);  // JSON, read by yaml-cpp
  EXPECT_EQ(cache["format"].as<std::string>(), kDetectionsFormat);
  EXPECT_EQ(cache["images"].size(), 6u);

  Dataset second = r.dataset;
  auto two = DetectDatasetImages(&second, tmp.path(), options);
  ASSERT_TRUE(two.ok());
  EXPECT_EQ(two->reused, 6);
  for (size_t i = 0; i < first.observations.size(); ++i) {
    ASSERT_EQ(first.observations[i].points.size(), second.observations[i].points.size());
    for (size_t k = 0; k < first.observations[i].points.size(); ++k)  // the cache round-trips exactly
      EXPECT_EQ(first.observations[i].points[k].uv, second.observations[i].points[k].uv);
  }

  // A changed image is detected again; the others are reused.
  cv::Mat img = cv::imread(tmp.Sub(r.dataset.observations[3].image), cv::IMREAD_GRAYSCALE);
  img.at<uint8_t>(0, 0) ^= 1;
  ASSERT_TRUE(cv::imwrite(tmp.Sub(r.dataset.observations[3].image), img));
  Dataset third = r.dataset;
  auto three = DetectDatasetImages(&third, tmp.path(), options);
  ASSERT_TRUE(three.ok());
  EXPECT_EQ(three->reused, 5);

  // A corrupt cache is a warning and a fresh detection.
  std::ofstream(options.cache_path) << "{\"format\": \"activecal-detections/1\", \"images\": [{\"image\": ";
  Dataset fourth = r.dataset;
  auto four = DetectDatasetImages(&fourth, tmp.path(), options);
  ASSERT_TRUE(four.ok());
  EXPECT_EQ(four->reused, 0);
  ASSERT_EQ(four->warnings.size(), 1u);
  EXPECT_NE(four->warnings[0].find("detections.json"), std::string::npos);
}

// The cache is validated as the dataset is (datasets/FORMAT.md, "Image
// datasets"): a record edited into NaN, a repeated id, a segment of two equal
// points or a point outside the image is not reused but detected again, with
// a warning naming the record; a cache made for another camera.image_size is
// not reused at all, so a cached run refuses what a fresh run refuses.
TEST(ImageDetection, CacheRecordsAreValidatedBeforeReuse) {
  TempDir tmp;
  Rendered r = RenderCorridor(tmp.path(), 1);  // 6 images
  ImageDetectionOptions options;
  options.cache_path = tmp.Sub("detections.json");
  Dataset first = r.dataset;
  auto one = DetectDatasetImages(&first, tmp.path(), options);
  ASSERT_TRUE(one.ok()) << one.message();
  const std::string good = one->cache_json;
  ASSERT_FALSE(good.empty());
  // Strings are quoted: an all-digit hash stays a string.
  for (const ImageDetectionRecord& rec : one->records) {
    EXPECT_NE(good.find("\"hash\": \"" + rec.hash + "\""), std::string::npos) << rec.hash;
  }
  YAML::Node cache = YAML::Load(good);
  const auto tamper = [&](int record, const std::function<void(YAML::Node)>& edit) {
    YAML::Node copy = YAML::Clone(cache);
    edit(copy["images"][record]);
    // Plain YAML (which yaml-cpp reads as it reads JSON): .nan stays NaN.
    YAML::Emitter e;
    e << copy;
    std::ofstream(options.cache_path) << e.c_str();
  };
  const std::vector<std::pair<std::string, std::function<void(YAML::Node)>>> cases = {
      {"NaN", [](YAML::Node n) { n["points"][0][1] = ".nan"; }},
      {"appears more than once", [](YAML::Node n) { n["points"][1][0] = n["points"][0][0].as<int>(); }},
      {"the two image points are the same",
       [](YAML::Node n) {
         n["segments"][0][3] = n["segments"][0][1].as<double>();
         n["segments"][0][4] = n["segments"][0][2].as<double>();
       }},
      {"outside the 640x480 image", [](YAML::Node n) { n["points"][2][1] = 5000.0; }},
      {"unknown point id", [](YAML::Node n) { n["points"][0][0] = 99; }},
  };
  for (const auto& [reason, edit] : cases) {
    tamper(2, edit);
    Dataset d = r.dataset;
    auto found = DetectDatasetImages(&d, tmp.path(), options);
    ASSERT_TRUE(found.ok()) << reason << ": " << found.message();
    EXPECT_EQ(found->reused, 5) << reason;  // the tampered record is detected again
    EXPECT_EQ(found->images_detected, 6) << reason;
    ASSERT_EQ(found->warnings.size(), 1u) << reason;
    EXPECT_NE(found->warnings[0].find(reason), std::string::npos) << found->warnings[0];
    EXPECT_NE(found->warnings[0].find("images[2]"), std::string::npos) << found->warnings[0];
  }
  // Another camera.image_size: no record is reused, and every image is
  // refused as a fresh run refuses it.
  std::ofstream(options.cache_path) << good;
  Dataset resized = r.dataset;
  resized.camera.width = 320;
  resized.camera.camera.width = 320;
  auto found = DetectDatasetImages(&resized, tmp.path(), options);
  ASSERT_FALSE(found.ok());
  EXPECT_NE(found.message().find("camera.image_size says 320x480"), std::string::npos) << found.message();
}

TEST(ImageDetection, BadImagesAreLeftOutWithOneWarningEach) {
  TempDir tmp;
  Rendered r = RenderCorridor(tmp.path(), 2);  // 12 images
  const auto path = [&](int i) { return tmp.Sub(r.dataset.observations[i].image); };
  const cv::Mat good = cv::imread(path(0), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(good.empty());
  {  // 0: truncated
    std::ifstream in(path(0), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(path(0), std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  }
  std::ofstream(path(1), std::ios::binary).flush();  // 1: empty
  std::ofstream(path(2)) << "not an image\n";         // 2: not an image
  ASSERT_TRUE(cv::imwrite(path(3), cv::Mat(1, 1, CV_8UC1, cv::Scalar(128))));  // 3: 1 x 1
  ASSERT_TRUE(cv::imwrite(path(4), cv::Mat(20000, 20000, CV_8UC1, cv::Scalar(128))));  // 4: 20000 x 20000
  ASSERT_TRUE(cv::imwrite(path(5), cv::Mat(480, 640, CV_8UC1, cv::Scalar(110))));  // 5: landmark absent
  {  // 6: the landmark shifted until the image's left border cuts it
    const cv::Mat img = cv::imread(path(6), cv::IMREAD_GRAYSCALE);
    Eigen::Vector2d min(1e9, 1e9);
    for (const PointObservation& p : r.truth[6].points) min = min.cwiseMin(p.uv);
    const double shift = -(min.x() + 8.0);  // the big square's left corner ends 8 px outside
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, shift, 0, 1, 0);
    cv::Mat cut;
    cv::warpAffine(img, cut, m, img.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(110));
    ASSERT_TRUE(cv::imwrite(path(6), cut));
  }
  fs::remove(path(7));  // 7: deleted after the dataset was read
  Dataset d = r.dataset;
  auto found = DetectDatasetImages(&d, tmp.path(), {});
  ASSERT_TRUE(found.ok()) << found.message();
  EXPECT_EQ(found->images_total, 12);
  EXPECT_EQ(found->images_left_out, 8);
  EXPECT_EQ(found->images_detected, 4);
  EXPECT_EQ(d.observations.size(), 4u);
  ASSERT_EQ(found->warnings.size(), 8u);
  const char* reasons[] = {"truncated", "empty file", "cannot be decoded", "is 1x1",
                           "is 20000x20000", "not found", "", "cannot be read"};
  for (int i = 0; i < 8; ++i) {
    const std::string& w = found->warnings[i];
    EXPECT_NE(w.find("observations[" + std::to_string(i) + "]"), std::string::npos) << w;
    EXPECT_NE(w.find(reasons[i]), std::string::npos) << w;
    EXPECT_EQ(w.find('\n'), std::string::npos) << w;
  }
  std::printf("cut-off landmark: %s\n", found->warnings[6].c_str());
  EXPECT_EQ(found->kept_from, (std::vector<int>{8, 9, 10, 11}));
  EXPECT_LT(CornerRms(d.observations, {r.truth.begin() + 8, r.truth.end()}), kCornerRmsPx);
}

// Images read and detected on several threads give what one thread gives,
// to the bit and in the same order: features, records, warnings, the kept
// observations and the cache's contents, bad images included.
TEST(ImageDetection, ThreadCountDoesNotChangeTheResult) {
  TempDir tmp;
  Rendered r = RenderCorridor(tmp.path(), 2);  // 12 images
  const auto path = [&](int i) { return tmp.Sub(r.dataset.observations[i].image); };
  std::ofstream(path(2), std::ios::binary).flush();  // empty
  std::ofstream(path(5)) << "not an image\n";
  ASSERT_TRUE(cv::imwrite(path(8), cv::Mat(480, 640, CV_8UC1, cv::Scalar(110))));  // landmark absent
  fs::remove(path(9));
  const auto detect = [&](int threads, const std::string& cache, Dataset* d) {
    ImageDetectionOptions options;
    options.threads = threads;
    options.cache_path = cache;
    auto found = DetectDatasetImages(d, tmp.path(), options);
    EXPECT_TRUE(found.ok()) << found.message();
    return *found;
  };
  const auto expect_same = [](const ImageDetectionSummary& a, const Dataset& da, const ImageDetectionSummary& b,
                              const Dataset& db) {
    EXPECT_EQ(a.images_total, b.images_total);
    EXPECT_EQ(a.images_detected, b.images_detected);
    EXPECT_EQ(a.images_left_out, b.images_left_out);
    EXPECT_EQ(a.reused, b.reused);
    EXPECT_EQ(a.warnings, b.warnings);
    EXPECT_EQ(a.kept_from, b.kept_from);
    EXPECT_EQ(a.cache_json, b.cache_json);
    ASSERT_EQ(a.records.size(), b.records.size());
    for (size_t i = 0; i < a.records.size(); ++i) {
      const ImageDetectionRecord &x = a.records[i], &y = b.records[i];
      EXPECT_EQ(x.image, y.image);
      EXPECT_EQ(x.hash, y.hash);
      EXPECT_EQ(x.found, y.found);
      EXPECT_EQ(x.reason, y.reason);
      EXPECT_EQ(x.detector, y.detector);
    }
    ASSERT_EQ(da.observations.size(), db.observations.size());
    for (size_t i = 0; i < da.observations.size(); ++i) {
      const Observation &x = da.observations[i], &y = db.observations[i];
      EXPECT_EQ(x.image, y.image);
      ASSERT_EQ(x.points.size(), y.points.size());
      for (size_t k = 0; k < x.points.size(); ++k) {
        EXPECT_EQ(x.points[k].id, y.points[k].id);
        EXPECT_EQ(x.points[k].uv, y.points[k].uv);  // exactly
      }
      ASSERT_EQ(x.segments.size(), y.segments.size());
      for (size_t k = 0; k < x.segments.size(); ++k) {
        EXPECT_EQ(x.segments[k].id, y.segments[k].id);
        EXPECT_EQ(x.segments[k].uv1, y.segments[k].uv1);
        EXPECT_EQ(x.segments[k].uv2, y.segments[k].uv2);
      }
    }
  };
  Dataset one = r.dataset, three = r.dataset;
  const ImageDetectionSummary a = detect(1, tmp.Sub("one.json"), &one);
  const ImageDetectionSummary b = detect(3, tmp.Sub("three.json"), &three);
  EXPECT_EQ(a.images_detected, 8);
  EXPECT_EQ(a.warnings.size(), 4u);
  expect_same(a, one, b, three);
  // Reusing the cache: the same on either count too.
  Dataset one_again = r.dataset, three_again = r.dataset;
  const ImageDetectionSummary c = detect(1, tmp.Sub("one.json"), &one_again);
  const ImageDetectionSummary d = detect(3, tmp.Sub("one.json"), &three_again);
  EXPECT_EQ(c.reused, 11);  // every image still there, found or not
  expect_same(c, one_again, d, three_again);
}

TEST(ImageDetection, StopsOnAnyThreadCount) {
  TempDir tmp;
  Rendered r = RenderCorridor(tmp.path(), 1);  // 6 images
  for (int threads : {1, 3}) {
    int polls = 0;
    ImageDetectionOptions options;
    options.threads = threads;
    // Called from one thread at a time (ImageDetectionOptions::should_stop),
    // so a plain counter is enough: the stop comes before the third image.
    options.should_stop = [&polls]() { return ++polls > 6 + 2; };
    Dataset d = r.dataset;
    auto found = DetectDatasetImages(&d, tmp.path(), options);
    ASSERT_FALSE(found.ok()) << threads;
    EXPECT_EQ(found.message(), "interrupted");
  }
  ImageDetectionOptions zero;
  zero.threads = 0;
  Dataset d = r.dataset;
  auto found = DetectDatasetImages(&d, tmp.path(), zero);
  ASSERT_FALSE(found.ok());
  EXPECT_NE(found.message().find("threads"), std::string::npos) << found.message();
}

TEST(ImageDetection, NoUsableImageIsAnError) {
  TempDir tmp;
  Rendered r = RenderCorridor(tmp.path(), 1);
  for (const Observation& o : r.dataset.observations)
    ASSERT_TRUE(cv::imwrite(tmp.Sub(o.image), cv::Mat(480, 640, CV_8UC1, cv::Scalar(110))));
  Dataset d = r.dataset;
  auto found = DetectDatasetImages(&d, tmp.path(), {});
  ASSERT_FALSE(found.ok());
  EXPECT_NE(found.message().find("no usable image"), std::string::npos) << found.message();
  EXPECT_EQ(found.message().find('\n'), std::string::npos);
}

TEST(ImageDetection, ImagesWithoutATargetAreAnError) {
  TempDir tmp;
  Rendered r = RenderCorridor(tmp.path(), 1);
  Dataset d = r.dataset;
  d.landmark.target.reset();
  auto found = DetectDatasetImages(&d, tmp.path(), {});
  ASSERT_FALSE(found.ok());
  EXPECT_NE(found.message().find("landmark.target"), std::string::npos) << found.message();
}

TEST(RenderDataset, OnlyDrawableTargets) {
  TargetDescription grid;
  grid.type = TargetType::kCircleGrid;
  EXPECT_FALSE(TargetPattern(grid).ok());
  TargetDescription board;
  board.type = TargetType::kChessboard;
  board.rows = 3;
  board.cols = 4;
  board.square = 0.02;
  EXPECT_TRUE(TargetPattern(board).ok());
  auto sim = Simulate(Corridor(1), 1);
  ASSERT_TRUE(sim.ok());
  sim->dataset.landmark.target.reset();
  TempDir tmp;
  EXPECT_FALSE(RenderDatasetImages(&*sim, tmp.path(), {}, 1).ok());
}

}  // namespace
}  // namespace activecal
