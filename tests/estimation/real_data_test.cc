// Real image sets (../shared/datasets/real/, see each SOURCE.md) against
// published results: our importer's detections fed to OpenCV's calibration,
// printed as rows "ours, theirs, difference". Skips with a message when the
// sets are absent. The joint refinement's comparisons (hand_from_camera, base
// pose) live with the refinement.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "estimation/real_import.h"

namespace activecal {
namespace {

namespace fs = std::filesystem;
const std::string kRealDir = ACTIVECAL_SOURCE_DIR "/../shared/datasets/real";

// ViSP's copy of OpenCV's left*.jpg against left_intrinsics.yml (nframes 13,
// CALIB_FIX_ASPECT_RATIO). The published file came from an older OpenCV and
// its own corner detector, so the intrinsics agree to a pixel or two.
constexpr double kLeftFocal = 535.91573396163199;
constexpr double kLeftCx = 342.28315473308373;
constexpr double kLeftCy = 235.57082909788173;
constexpr double kLeftRms = 0.39259098975581364;
constexpr double kLeftFocalTolerancePx = 2.0;
constexpr double kLeftCenterTolerancePx = 2.0;
constexpr double kLeftRmsTolerancePx = 0.05;

// Tabb Dataset 1, authors' intrinsics (details.txt / cali.txt, all 88 images).
constexpr double kTabbFx = 1081.59, kTabbFy = 1083.49, kTabbCx = 317.249, kTabbCy = 245.791;
constexpr double kTabbK1 = -0.223875, kTabbK2 = 0.164635;
constexpr double kTabbFocalTolerancePx = 2.0;
constexpr double kTabbCenterTolerancePx = 2.0;
constexpr double kTabbK1Tolerance = 0.005;

bool HaveRealData(const std::string& sub) {
  return fs::is_directory(fs::path(kRealDir) / sub);
}

struct Calibration {
  cv::Mat k, dist;
  double rms = 0.0;
  std::vector<cv::Mat> rvecs, tvecs;
};

Calibration Calibrate(const RealImportResult& r, int flags) {
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  for (size_t i = 0; i < r.dataset.observations.size(); ++i) {
    const auto& o = r.dataset.observations[i];
    std::vector<cv::Point3f> ov;
    std::vector<cv::Point2f> iv;
    for (const auto& p : o.points) {
      const Eigen::Vector3d& x = r.dataset.landmark.points[p.id];
      ov.emplace_back(x.x(), x.y(), x.z());
      iv.emplace_back(p.uv.x(), p.uv.y());
    }
    obj.push_back(ov);
    img.push_back(iv);
  }
  Calibration c;
  c.k = cv::Mat::eye(3, 3, CV_64F);
  c.rms = cv::calibrateCamera(obj, img, cv::Size(r.dataset.camera.width, r.dataset.camera.height), c.k, c.dist,
                              c.rvecs, c.tvecs, flags);
  return c;
}

void Row(const char* name, double ours, double theirs) {
  std::printf("  %-26s ours %12.5f   theirs %12.5f   difference %+10.5f\n", name, ours, theirs, ours - theirs);
}

RealImportOptions WithDetector(ChessboardDetector d) {
  RealImportOptions o;
  o.detect.chessboard_detector = d;
  return o;
}

TEST(RealData, VispChessboardIntrinsicsMatchOpenCvPublished) {
  if (!HaveRealData("visp_intrinsic/chessboard")) GTEST_SKIP() << "no " << kRealDir << "/visp_intrinsic/chessboard";
  for (const ChessboardDetector d : {ChessboardDetector::kClassic, ChessboardDetector::kSectorBased}) {
    const bool classic = d == ChessboardDetector::kClassic;
    const auto r = ImportRealSet(RealSource::kVispChessboard, kRealDir + "/visp_intrinsic/chessboard", WithDetector(d));
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_EQ(r->images_used, 13);
    const Calibration c = Calibrate(*r, cv::CALIB_FIX_ASPECT_RATIO);
    std::printf("ViSP chessboard (OpenCV left*.jpg), %d images, detector %s, calibrateCamera(FIX_ASPECT_RATIO) "
                "vs left_intrinsics.yml:\n", r->images_used,
                classic ? "findChessboardCorners+cornerSubPix (importer default)" : "findChessboardCornersSB");
    Row("fx = fy (px)", c.k.at<double>(0, 0), kLeftFocal);
    Row("cx (px)", c.k.at<double>(0, 2), kLeftCx);
    Row("cy (px)", c.k.at<double>(1, 2), kLeftCy);
    Row("k1", c.dist.at<double>(0), -0.26637260909660682);
    Row("k3", c.dist.at<double>(4), 0.23839153080878486);
    Row("RMS reprojection (px)", c.rms, kLeftRms);
    EXPECT_DOUBLE_EQ(c.k.at<double>(0, 0), c.k.at<double>(1, 1));
    if (!classic) continue;  // SB's rows are printed for comparison only
    EXPECT_NEAR(c.k.at<double>(0, 0), kLeftFocal, kLeftFocalTolerancePx);
    EXPECT_NEAR(c.k.at<double>(0, 2), kLeftCx, kLeftCenterTolerancePx);
    EXPECT_NEAR(c.k.at<double>(1, 2), kLeftCy, kLeftCenterTolerancePx);
    EXPECT_NEAR(c.rms, kLeftRms, kLeftRmsTolerancePx);
  }
}

TEST(RealData, TabbIntrinsicsMatchAuthors) {
  if (!HaveRealData("tabb_rwhec_dataset1")) GTEST_SKIP() << "no " << kRealDir << "/tabb_rwhec_dataset1";
  // The importer's default (classic) detector; ACTIVECAL_REAL_SB=1 adds
  // findChessboardCornersSB's rows (another ~30 s of CPU).
  std::vector<ChessboardDetector> detectors = {ChessboardDetector::kClassic};
  if (std::getenv("ACTIVECAL_REAL_SB") != nullptr) detectors.push_back(ChessboardDetector::kSectorBased);
  for (const ChessboardDetector d : detectors) {
    const bool classic = d == ChessboardDetector::kClassic;
    const auto r = ImportRealSet(RealSource::kTabb, kRealDir + "/tabb_rwhec_dataset1", WithDetector(d));
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_EQ(r->images_used, 88);
    const Calibration c = Calibrate(*r, 0);
    std::printf("Tabb Dataset 1, %d images, detector %s, calibrateCamera (5 coefficients) vs the authors' "
                "intrinsics:\n", r->images_used, classic ? "findChessboardCorners+cornerSubPix" : "findChessboardCornersSB");
    Row("fx (px)", c.k.at<double>(0, 0), kTabbFx);
    Row("fy (px)", c.k.at<double>(1, 1), kTabbFy);
    Row("cx (px)", c.k.at<double>(0, 2), kTabbCx);
    Row("cy (px)", c.k.at<double>(1, 2), kTabbCy);
    Row("k1", c.dist.at<double>(0), kTabbK1);
    Row("k2", c.dist.at<double>(1), kTabbK2);
    std::printf("  %-26s ours %12.5f   (the authors publish a summed error only)\n", "RMS reprojection (px)", c.rms);
    std::printf("  views whose corner order was reversed to agree with the robot: %d\n", r->boards_flipped);
    if (!classic) continue;
    EXPECT_NEAR(c.k.at<double>(0, 0), kTabbFx, kTabbFocalTolerancePx);
    EXPECT_NEAR(c.k.at<double>(1, 1), kTabbFy, kTabbFocalTolerancePx);
    EXPECT_NEAR(c.k.at<double>(0, 2), kTabbCx, kTabbCenterTolerancePx);
    EXPECT_NEAR(c.k.at<double>(1, 2), kTabbCy, kTabbCenterTolerancePx);
    EXPECT_NEAR(c.dist.at<double>(0), kTabbK1, kTabbK1Tolerance);
  }
}

}  // namespace
}  // namespace activecal
