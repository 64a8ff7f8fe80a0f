// Real image sets (../shared/datasets/real/, see each SOURCE.md) against
// published results: our importer's detections fed to OpenCV's calibration,
// printed as rows "ours, theirs, difference", and our joint refinement
// (estimation/refine/calibration.h) on the same detections. Skips with a message
// when the sets are absent.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "estimation/refine/problem.h"
#include "estimation/refine/seeds.h"
#include "estimation/refine/calibration.h"
#include "estimation/detection/real_import.h"
#include "geometry/rigid3.h"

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

// The authors' X (base -> world: board_from_base) and Z (gripper -> camera:
// camera_from_hand), SOURCE.md, in metres.
const Rigid3d kTabbX(
    ProjectToRotation((Eigen::Matrix3d() << 0.00471733, 0.00619057, 0.99997, -0.038563, 0.999238, -0.00600412,
                       -0.999245, -0.0385335, 0.00495246).finished()),
    Eigen::Vector3d(-0.382141, 0.0447342, -2.20157));
const Rigid3d kTabbZ(
    ProjectToRotation((Eigen::Matrix3d() << 0.997365, -0.0725279, 0.00171889, 0.072544, 0.997283, -0.0128158,
                       -0.000784715, 0.0129068, 0.999916).finished()),
    Eigen::Vector3d(0.00898549, 0.029718, -0.00296242));
constexpr double kTabbHandEyeRotationTolerance = 1.0 * M_PI / 180.0;
constexpr double kTabbHandEyeTranslationTolerance = 0.050;

// ViSP's published eMc (hand_from_camera) for the eye-in-hand set.
const Rigid3d kVispEmc = Rigid3d::FromAngleAxis(Eigen::Vector3d(0.001783530191, 0.009173747947, 1.581782359),
                                                Eigen::Vector3d(0.05771519632, -0.03392488515, -0.04227690244));
constexpr double kVispHandEyeTranslationTolerance = 0.001;        // m
constexpr double kVispHandEyeRotationTolerance = 0.1 * M_PI / 180.0;

cv::Mat ToCv(const Eigen::Matrix3d& r) {
  cv::Mat m(3, 3, CV_64F);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) m.at<double>(a, b) = r(a, b);
  return m;
}
cv::Mat ToCv(const Eigen::Vector3d& t) { return (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z()); }
Rigid3d FromCv(const cv::Mat& r, const cv::Mat& t) {
  cv::Mat rm = r;
  if (r.total() == 3) cv::Rodrigues(r, rm);
  Eigen::Matrix3d e;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) e(a, b) = rm.at<double>(a, b);
  return Rigid3d(ProjectToRotation(e), Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
}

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
    // OpenCV's robot-world hand-eye (Shah) on the same detections and views:
    // A_i X = Z B_i with A_i = camera_from_board (calibrateCamera's poses),
    // B_i = hand_from_base (Tabb's B_i), X = board_from_base, Z = camera_from_hand.
    std::vector<cv::Mat> rb, tb;
    for (const auto& o : r->dataset.observations) {
      const Rigid3d hand_from_base = o.base_from_hand->Inverse();
      rb.push_back(ToCv(hand_from_base.RotationMatrix()));
      tb.push_back(ToCv(hand_from_base.translation));
    }
    cv::Mat rx, tx, rz, tz;
    cv::calibrateRobotWorldHandEye(c.rvecs, c.tvecs, rb, tb, rx, tx, rz, tz, cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH);
    const Rigid3d x = FromCv(rx, tx), z = FromCv(rz, tz);
    std::printf("  calibrateRobotWorldHandEye (Shah) on our detections vs the authors' X and Z:\n");
    std::printf("  %-26s ours (%8.1f %8.1f %8.1f) mm  theirs (%8.1f %8.1f %8.1f) mm  difference %6.1f mm, %5.2f deg\n",
                "X = board_from_base", 1e3 * x.translation.x(), 1e3 * x.translation.y(), 1e3 * x.translation.z(),
                1e3 * kTabbX.translation.x(), 1e3 * kTabbX.translation.y(), 1e3 * kTabbX.translation.z(),
                1e3 * (x.translation - kTabbX.translation).norm(),
                RotationAngleBetween(x.rotation, kTabbX.rotation) * 180 / M_PI);
    std::printf("  %-26s ours (%8.1f %8.1f %8.1f) mm  theirs (%8.1f %8.1f %8.1f) mm  difference %6.1f mm, %5.2f deg\n",
                "Z = camera_from_hand", 1e3 * z.translation.x(), 1e3 * z.translation.y(), 1e3 * z.translation.z(),
                1e3 * kTabbZ.translation.x(), 1e3 * kTabbZ.translation.y(), 1e3 * kTabbZ.translation.z(),
                1e3 * (z.translation - kTabbZ.translation).norm(),
                RotationAngleBetween(z.rotation, kTabbZ.rotation) * 180 / M_PI);
    if (!classic) continue;
    // OpenCV's own regression test accepts Shah/Li within 1 deg and 50 mm.
    EXPECT_LT(RotationAngleBetween(x.rotation, kTabbX.rotation), kTabbHandEyeRotationTolerance);
    EXPECT_LT(RotationAngleBetween(z.rotation, kTabbZ.rotation), kTabbHandEyeRotationTolerance);
    EXPECT_LT((x.translation - kTabbX.translation).norm(), kTabbHandEyeTranslationTolerance);
    EXPECT_LT((z.translation - kTabbZ.translation).norm(), kTabbHandEyeTranslationTolerance);
    EXPECT_NEAR(c.k.at<double>(0, 0), kTabbFx, kTabbFocalTolerancePx);
    EXPECT_NEAR(c.k.at<double>(1, 1), kTabbFy, kTabbFocalTolerancePx);
    EXPECT_NEAR(c.k.at<double>(0, 2), kTabbCx, kTabbCenterTolerancePx);
    EXPECT_NEAR(c.k.at<double>(1, 2), kTabbCy, kTabbCenterTolerancePx);
    EXPECT_NEAR(c.dist.at<double>(0), kTabbK1, kTabbK1Tolerance);
  }
}

// OpenCV's hand-eye (Park) on our detections: solvePnP with the set's
// nominal (factory) intrinsics, as ViSP's tutorial run used them.
TEST(RealData, VispEyeInHandOpenCvHandEyeMatchesViSP) {
  if (!HaveRealData("visp_hand_eye/eye_in_hand")) GTEST_SKIP() << "no " << kRealDir << "/visp_hand_eye/eye_in_hand";
  const auto r = ImportRealSet(RealSource::kVispEyeInHand, kRealDir + "/visp_hand_eye/eye_in_hand", {});
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->images_used, 8);
  const Camera& cam = r->dataset.camera.camera;
  EXPECT_NEAR(cam.fx(), 607.5931396484375, 1e-9);
  const cv::Mat k = cv::Mat(ToOpenCvCameraMatrix(cam));
  const std::vector<double> dist = ToOpenCvDistortion(cam);
  std::vector<cv::Mat> rg, tg, rt, tt;
  for (const auto& o : r->dataset.observations) {
    std::vector<cv::Point3f> obj;
    std::vector<cv::Point2f> img;
    for (const auto& p : o.points) {
      const Eigen::Vector3d& x = r->dataset.landmark.points[p.id];
      obj.emplace_back(x.x(), x.y(), x.z());
      img.emplace_back(p.uv.x(), p.uv.y());
    }
    cv::Mat rvec, tvec;
    ASSERT_TRUE(cv::solvePnP(obj, img, k, dist, rvec, tvec));
    rt.push_back(rvec);
    tt.push_back(tvec);
    rg.push_back(ToCv(o.base_from_hand->RotationMatrix()));
    tg.push_back(ToCv(o.base_from_hand->translation));
  }
  cv::Mat rc, tc;
  cv::calibrateHandEye(rg, tg, rt, tt, rc, tc, cv::CALIB_HAND_EYE_PARK);
  const Rigid3d hand_from_camera = FromCv(rc, tc);
  const double dt = (hand_from_camera.translation - kVispEmc.translation).norm();
  const double dr = RotationAngleBetween(hand_from_camera.rotation, kVispEmc.rotation);
  std::printf("ViSP eye-in-hand, 8 images, calibrateHandEye (Park) on our detections vs ViSP's eMc:\n");
  std::printf("  %-26s ours (%8.3f %8.3f %8.3f) mm  theirs (%8.3f %8.3f %8.3f) mm  difference %.3f mm, %.3f deg\n",
              "hand_from_camera t", 1e3 * hand_from_camera.translation.x(), 1e3 * hand_from_camera.translation.y(),
              1e3 * hand_from_camera.translation.z(), 1e3 * kVispEmc.translation.x(), 1e3 * kVispEmc.translation.y(),
              1e3 * kVispEmc.translation.z(), 1e3 * dt, dr * 180 / M_PI);
  EXPECT_LT(dt, kVispHandEyeTranslationTolerance);
  EXPECT_LT(dr, kVispHandEyeRotationTolerance);
}

// The hand-eye runs hold f, S and the principal point at the dataset's
// values (the published runs' intrinsics, or calibrateCamera's).
void HoldIntrinsics(CalibrationOptions* options) {
  for (RefineParameter p : {RefineParameter::kFocalLength, RefineParameter::kScaleX, RefineParameter::kPrincipalPoint})
    options->refine.parameters.Set(p, false);
}

void PoseRow(const char* name, const Rigid3d& ours, const Rigid3d& theirs) {
  std::printf("  %-26s ours (%8.2f %8.2f %8.2f) mm  theirs (%8.2f %8.2f %8.2f) mm  difference %6.2f mm, %5.2f deg\n",
              name, 1e3 * ours.translation.x(), 1e3 * ours.translation.y(), 1e3 * ours.translation.z(),
              1e3 * theirs.translation.x(), 1e3 * theirs.translation.y(), 1e3 * theirs.translation.z(),
              1e3 * (ours.translation - theirs.translation).norm(),
              RotationAngleBetween(ours.rotation, theirs.rotation) * 180 / M_PI);
}

// Our joint refinement on Tabb Dataset 1: one spatial station (the fixed
// robot base), 88 views tied by the robot's poses. The robot's poses and the
// images disagree by about a pixel, and with the intrinsics free the chain
// pulls them (k2 changes sign), so, as a user would, the intrinsics come
// from the images alone first (cv::calibrateCamera, 5 coefficients) and are
// held while the refinement estimates the base pose and the hand-eye. Judged
// by OpenCV's own regression criterion for this set (1 deg, 50 mm from the
// authors' X and Z); the free-intrinsics run is printed beside it.
TEST(RealData, TabbJointRefinementMatchesAuthors) {
  if (!HaveRealData("tabb_rwhec_dataset1")) GTEST_SKIP() << "no " << kRealDir << "/tabb_rwhec_dataset1";
  auto r = ImportRealSet(RealSource::kTabb, kRealDir + "/tabb_rwhec_dataset1", {});
  ASSERT_TRUE(r.ok()) << r.message();
  const Calibration c = Calibrate(*r, 0);
  Dataset d = r->dataset;
  const auto camera = FromOpenCv(cv::Matx33d(c.k), c.dist, d.camera.camera.pixel_pitch_x,
                                 d.camera.camera.pixel_pitch_y, d.camera.width, d.camera.height);
  ASSERT_TRUE(camera.has_value());
  d.camera.camera = *camera;
  d.camera.num_distortion = 5;
  CalibrationOptions options;
  options.refine.measurement.sigma_px = 0.5;
  HoldIntrinsics(&options);
  auto run = CalibrateDataset(d, options);
  ASSERT_TRUE(run.ok()) << run.message();
  const RefineSummary& s = run->refine.summary;
  const Rigid3d x = s.estimate.world_from_base[0];         // board_from_base: the authors' X
  const Rigid3d z = s.estimate.hand_from_camera.Inverse();  // camera_from_hand: the authors' Z
  std::printf("Tabb Dataset 1, our joint refinement (intrinsics from calibrateCamera, held; seed %s, RMS %.3f px) "
              "vs the authors' X and Z:\n", run->refine.seed.c_str(), s.reprojection_rms_px);
  PoseRow("X = board_from_base", x, kTabbX);
  PoseRow("Z = camera_from_hand", z, kTabbZ);
  EXPECT_LT(RotationAngleBetween(x.rotation, kTabbX.rotation), kTabbHandEyeRotationTolerance);
  EXPECT_LT(RotationAngleBetween(z.rotation, kTabbZ.rotation), kTabbHandEyeRotationTolerance);
  EXPECT_LT((x.translation - kTabbX.translation).norm(), kTabbHandEyeTranslationTolerance);
  EXPECT_LT((z.translation - kTabbZ.translation).norm(), kTabbHandEyeTranslationTolerance);

  // Everything free (k1, k2 only: k3 and the tangential terms are not
  // observable here), printed for the record: ACTIVECAL_REAL_FREE=1 (another
  // ~25 s of CPU).
  if (std::getenv("ACTIVECAL_REAL_FREE") == nullptr) return;
  Dataset free = r->dataset;
  free.camera.num_distortion = 2;
  CalibrationOptions all;
  all.refine.measurement.sigma_px = 0.5;
  all.refine.parameters.Set(RefineParameter::kDistortion, true);
  auto joint = CalibrateDataset(free, all);
  ASSERT_TRUE(joint.ok()) << joint.message();
  const RefineSummary& j = joint->refine.summary;
  std::printf("  with the intrinsics free too (RMS %.3f px):\n", j.reprojection_rms_px);
  Row("fx (px)", j.estimate.camera.fx(), kTabbFx);
  Row("fy (px)", j.estimate.camera.fy(), kTabbFy);
  Row("cx (px)", j.estimate.camera.cx, kTabbCx);
  Row("cy (px)", j.estimate.camera.cy, kTabbCy);
  Row("k1", j.estimate.camera.distortion[0], kTabbK1);
  Row("k2", j.estimate.camera.distortion[1], kTabbK2);
  PoseRow("X = board_from_base", j.estimate.world_from_base[0], kTabbX);
  PoseRow("Z = camera_from_hand", j.estimate.hand_from_camera.Inverse(), kTabbZ);
}

// Our joint refinement on ViSP's eye-in-hand set, with the factory
// intrinsics held fixed as in ViSP's tutorial run. The robot's poses and the
// images disagree by a few pixels (ViSP reports 0.46 deg and 5.4 mm of
// residual per view), so the reprojection optimum and ViSP's AX = XB
// solution differ: we check that ours reprojects better than ViSP's own
// solution on the same detections, and that the two eMc agree loosely.
constexpr double kVispJointTranslationTolerance = 0.010;  // m
constexpr double kVispJointRotationTolerance = 5.0 * M_PI / 180.0;

TEST(RealData, VispEyeInHandJointRefinement) {
  if (!HaveRealData("visp_hand_eye/eye_in_hand")) GTEST_SKIP() << "no " << kRealDir << "/visp_hand_eye/eye_in_hand";
  auto r = ImportRealSet(RealSource::kVispEyeInHand, kRealDir + "/visp_hand_eye/eye_in_hand", {});
  ASSERT_TRUE(r.ok()) << r.message();
  const Dataset& d = r->dataset;
  CalibrationOptions options;
  options.refine.measurement.sigma_px = 3.0;
  HoldIntrinsics(&options);
  auto run = CalibrateDataset(d, options);
  ASSERT_TRUE(run.ok()) << run.message();
  const RefineSummary& s = run->refine.summary;
  // ViSP's published solution, evaluated on the same problem.
  CalibrationEstimate visp = NominalCalibration(d);
  visp.hand_from_camera = kVispEmc;
  visp.world_from_base = {Rigid3d::FromAngleAxis(Eigen::Vector3d(2.22636085, -2.213916548, 0.02071766945),
                                                 Eigen::Vector3d(0.5364858483, 0.123945742, 0.09155742609))
                              .Inverse()};
  RefineOptions plain = options.refine;
  auto problem = BuildProblem(d, visp, plain);
  ASSERT_TRUE(problem.ok()) << problem.message();
  const double visp_rms = (*problem)->ReprojectionRmsPx();
  std::printf("ViSP eye-in-hand, our joint refinement (seed %s, factory intrinsics fixed) vs ViSP's eMc:\n",
              run->refine.seed.c_str());
  PoseRow("hand_from_camera", s.estimate.hand_from_camera, kVispEmc);
  std::printf("  %-26s ours %8.3f px   at ViSP's eMc and rMo %8.3f px\n", "reprojection RMS", s.reprojection_rms_px,
              visp_rms);
  EXPECT_LT(s.reprojection_rms_px, visp_rms);
  EXPECT_LT((s.estimate.hand_from_camera.translation - kVispEmc.translation).norm(), kVispJointTranslationTolerance);
  EXPECT_LT(RotationAngleBetween(s.estimate.hand_from_camera.rotation, kVispEmc.rotation), kVispJointRotationTolerance);
}

// Our refinement as a plain intrinsic calibration: every image its own
// station (world_from_base per view), hand_from_camera held (it is a gauge
// freedom there), the OpenCV 5-coefficient distortion free.
constexpr double kOursLeftFocalTolerancePx = 1.0;
constexpr double kOursLeftCenterTolerancePx = 1.0;

TEST(RealData, VispChessboardOurRefinementMatchesOpenCvPublished) {
  if (!HaveRealData("visp_intrinsic/chessboard")) GTEST_SKIP() << "no " << kRealDir << "/visp_intrinsic/chessboard";
  auto r = ImportRealSet(RealSource::kVispChessboard, kRealDir + "/visp_intrinsic/chessboard", {});
  ASSERT_TRUE(r.ok()) << r.message();
  CalibrationOptions options;
  options.refine.measurement.sigma_px = 0.4;
  options.refine.parameters.Set(RefineParameter::kHandFromCamera, false);
  options.refine.parameters.Set(RefineParameter::kDistortion, true);
  auto run = CalibrateDataset(r->dataset, options);
  ASSERT_TRUE(run.ok()) << run.message();
  const Camera& c = run->refine.summary.estimate.camera;
  std::printf("OpenCV's left*.jpg (ViSP copy), %d images, our refinement (points and segments) vs left_intrinsics.yml:\n",
              r->images_used);
  Row("fx (px)", c.fx(), kLeftFocal);
  Row("fy (px)", c.fy(), kLeftFocal);
  Row("cx (px)", c.cx, kLeftCx);
  Row("cy (px)", c.cy, kLeftCy);
  Row("RMS reprojection (px)", run->refine.summary.reprojection_rms_px, kLeftRms);
  EXPECT_NEAR(c.fx(), kLeftFocal, kOursLeftFocalTolerancePx);
  EXPECT_NEAR(c.fy(), kLeftFocal, kOursLeftFocalTolerancePx);
  EXPECT_NEAR(c.cx, kLeftCx, kOursLeftCenterTolerancePx);
  EXPECT_NEAR(c.cy, kLeftCy, kOursLeftCenterTolerancePx);
  EXPECT_LT(run->refine.summary.reprojection_rms_px, kLeftRms);
}

// ViSP's circle grid (5 images, 320 x 240): the circles as conics (ellipse
// edge points) and their imaged centres, k1 and k2 free, against ViSP's
// published calibration with distortion (its kud plays OpenCV's k1).
constexpr double kVispCirclesPx = 272.3968612, kVispCirclesPy = 268.6672142;
constexpr double kVispCirclesU0 = 163.1810262, kVispCirclesV0 = 112.9659689;
constexpr double kVispCirclesFocalTolerancePx = 3.0;   // about 1%
constexpr double kVispCirclesCenterTolerancePx = 1.0;

TEST(RealData, VispCirclesOurRefinementMatchesViSP) {
  if (!HaveRealData("visp_intrinsic/circles")) GTEST_SKIP() << "no " << kRealDir << "/visp_intrinsic/circles";
  auto r = ImportRealSet(RealSource::kVispCircles, kRealDir + "/visp_intrinsic/circles", {});
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->images_used, 5);
  Dataset d = r->dataset;
  d.camera.num_distortion = 2;
  size_t conics = 0;
  for (const Observation& o : d.observations) conics += o.conics.size();
  EXPECT_EQ(conics, 5u * 36u);
  CalibrationOptions options;
  options.refine.measurement.sigma_px = 0.3;
  options.refine.parameters.Set(RefineParameter::kHandFromCamera, false);
  options.refine.parameters.Set(RefineParameter::kDistortion, true);
  auto run = CalibrateDataset(d, options);
  ASSERT_TRUE(run.ok()) << run.message();
  const Camera& c = run->refine.summary.estimate.camera;
  std::printf("ViSP circle grid, 5 images, our refinement (conics and centres) vs ViSP's published calibration:\n");
  Row("px = fx (px)", c.fx(), kVispCirclesPx);
  Row("py = fy (px)", c.fy(), kVispCirclesPy);
  Row("u0 = cx (px)", c.cx, kVispCirclesU0);
  Row("v0 = cy (px)", c.cy, kVispCirclesV0);
  Row("k1 (vs kud)", c.distortion[0], 0.03120756464);
  std::printf("  %-26s ours %12.5f   theirs %12.5f (their global error)\n", "RMS reprojection (px)",
              run->refine.summary.reprojection_rms_px, 0.3008977558);
  EXPECT_NEAR(c.fx(), kVispCirclesPx, kVispCirclesFocalTolerancePx);
  EXPECT_NEAR(c.fy(), kVispCirclesPy, kVispCirclesFocalTolerancePx);
  EXPECT_NEAR(c.cx, kVispCirclesU0, kVispCirclesCenterTolerancePx);
  EXPECT_NEAR(c.cy, kVispCirclesV0, kVispCirclesCenterTolerancePx);
}

// ViSP's eye-to-hand set through the importer's duality (real_import.h):
// our hand_from_camera is ViSP's rMc. ViSP's published run used its own
// calibrated intrinsics (quoted in SOURCE.md), held here as there.
const Rigid3d kVispRmc = Rigid3d::FromAngleAxis(Eigen::Vector3d(-1.104108108, -1.112745553, 1.289540899),
                                                Eigen::Vector3d(0.9540358034, -0.05123574465, 0.4762201018));
constexpr double kVispEyeToHandTranslationTolerance = 0.010;  // m
constexpr double kVispEyeToHandRotationTolerance = 2.0 * M_PI / 180.0;

TEST(RealData, VispEyeToHandJointRefinement) {
  if (!HaveRealData("visp_hand_eye/eye_to_hand")) GTEST_SKIP() << "no " << kRealDir << "/visp_hand_eye/eye_to_hand";
  auto r = ImportRealSet(RealSource::kVispEyeToHand, kRealDir + "/visp_hand_eye/eye_to_hand", {});
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->images_used, 8);
  Dataset d = r->dataset;
  Camera& c = d.camera.camera;
  c.focal_length = 602.4186662;
  c.scale_x = 601.0670294 / 602.4186662;
  c.cx = 321.3921431;
  c.cy = 236.8025954;
  c.distortion = {0.05663697965, 0.0, 0.0, 0.0, 0.0};  // kud as k1
  CalibrationOptions options;
  options.refine.measurement.sigma_px = 0.5;
  HoldIntrinsics(&options);
  auto run = CalibrateDataset(d, options);
  ASSERT_TRUE(run.ok()) << run.message();
  const RefineSummary& s = run->refine.summary;
  std::printf("ViSP eye-to-hand (tag id %d), our joint refinement (seed %s, RMS %.3f px) vs ViSP's rMc:\n",
              r->target.first_id, run->refine.seed.c_str(), s.reprojection_rms_px);
  PoseRow("rMc = our hand_from_camera", s.estimate.hand_from_camera, kVispRmc);
  EXPECT_LT((s.estimate.hand_from_camera.translation - kVispRmc.translation).norm(), kVispEyeToHandTranslationTolerance);
  EXPECT_LT(RotationAngleBetween(s.estimate.hand_from_camera.rotation, kVispRmc.rotation),
            kVispEyeToHandRotationTolerance);
}

}  // namespace
}  // namespace activecal
