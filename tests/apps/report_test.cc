// The calibration report's parts (apps/common/report*.h, plot.h) on a
// simulated corridor with exact ground truth and 0.3 px noise: the answer in
// mm / deg / px is the estimate and its covariance converted, the per-image
// residuals add up to the refinement's own RMS and agree with its costs, the
// verdict names a spoiled image and refuses an unconverged run, every figure
// has a title, axes with units and a legend, strings reach gnuplot and the
// page only quoted and escaped, and only whole PNGs are kept.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "estimation/report/plot.h"
#include "estimation/report/report.h"
#include "estimation/report/report_figures.h"
#include "estimation/report/report_html.h"
#include "estimation/report/report_model.h"
#include "estimation/report/report_scene.h"
#include "estimation/refine/calibration.h"
#include "estimation/refine/result.h"
#include "estimation/refine/uncertainty.h"
#include "estimation/simulation/simulate.h"
#include "tests/apps/app_runner.h"

namespace activecal::report {
namespace {

namespace fs = std::filesystem;
using apptest::ReadAll;
using apptest::TempDir;

constexpr double kNoisePx = 0.3;
constexpr int kPostures = 3;
constexpr double kDeg = 180.0 / M_PI;
// Conversions and re-derivations are exact up to rounding.
constexpr double kExact = 1e-9;
// A displaced image: every feature moved this far (px), many sigmas.
const Eigen::Vector2d kDisplacementPx(1.5, -1.0);

// One calibrated scene shared by the tests: the corridor, 3 postures a
// station, seed 1.
struct Scene {
  Simulation sim;
  RefineOptions options;
  CalibrationRun run;
  CalibrationResult result;
};

const Scene& Corridor() {
  static Scene* scene = [] {
    auto* s = new Scene;
    auto scenario = ReadScenario(ACTIVECAL_SOURCE_DIR "/datasets/scenarios/corridor.yaml");
    EXPECT_TRUE(scenario.ok()) << scenario.message();
    scenario->postures_per_station = kPostures;
    scenario->noise_px = kNoisePx;
    auto sim = Simulate(*scenario, 1);
    EXPECT_TRUE(sim.ok()) << sim.message();
    s->sim = std::move(*sim);
    CalibrationOptions calibration;
    calibration.refine.measurement.sigma_px = kNoisePx;
    s->options = calibration.refine;
    auto run = CalibrateDataset(s->sim.dataset, calibration);
    EXPECT_TRUE(run.ok()) << run.message();
    s->run = std::move(*run);
    ResultInput in;
    in.dataset = &s->sim.dataset;
    in.dataset_path = "corridor";
    in.run = &s->run;
    in.options = &s->options;
    in.truth = &s->sim.truth;
    auto result = BuildCalibrationResult(in);
    EXPECT_TRUE(result.ok()) << result.message();
    s->result = std::move(*result);
    return s;
  }();
  return *scene;
}

ReportInput Input(const Scene& s, const Dataset* dataset = nullptr, const RefineResult* refined = nullptr) {
  ReportInput in;
  in.dataset = dataset ? dataset : &s.sim.dataset;
  in.dataset_dir = "corridor";
  in.closed_method = s.result.closed_method;
  in.closed = s.result.closed;
  in.closed_rms_px = s.result.closed_rms_px;
  in.refined = refined ? refined : &s.run.refine;
  in.options = &s.options;
  in.truth = &s.sim.truth;
  return in;
}

ReportModel Model(const ReportInput& in) {
  auto m = BuildReportModel(in);
  EXPECT_TRUE(m.ok()) << m.message();
  return m.ok() ? *m : ReportModel();
}

Eigen::Matrix3d FromRollPitchYawDeg(const Eigen::Vector3d& rpy) {
  const Eigen::Vector3d r = rpy / kDeg;
  return (Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

TEST(ReportModel, HandEyeIsTheEstimateInMmAndDegWithItsCovariance) {
  const Scene& s = Corridor();
  const ReportModel m = Model(Input(s));
  const RefineSummary& summary = s.run.refine.summary;
  const Rigid3d& he = summary.estimate.hand_from_camera;
  ASSERT_TRUE(summary.has_covariance);
  EXPECT_TRUE(m.hand_eye_free);
  EXPECT_LT((FromRollPitchYawDeg(m.hand_eye.rpy_deg) - he.RotationMatrix()).norm(), kExact);
  const Eigen::Vector4d& q = m.hand_eye.wxyz;
  EXPECT_GE(q[0], 0.0);
  EXPECT_LT((Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix() - he.RotationMatrix()).norm(), kExact);
  EXPECT_LT((m.hand_eye.translation_mm - 1e3 * he.translation).norm(), kExact);
  EXPECT_LT((m.hand_eye.matrix.topRightCorner<3, 1>() - he.translation).norm(), kExact);
  const char* xyz[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const double rot = ColumnSigma(summary, "hand_from_camera.rotation[" + std::to_string(k) + "]");
    const double t = ColumnSigma(summary, std::string("hand_from_camera.translation.") + xyz[k]);
    ASSERT_TRUE(std::isfinite(rot) && rot > 0.0) << k;
    ASSERT_TRUE(std::isfinite(t) && t > 0.0) << k;
    EXPECT_NEAR(m.hand_eye.sigma_rotation_deg[k], rot * kDeg, kExact * rot * kDeg);
    EXPECT_NEAR(m.hand_eye.sigma_translation_mm[k], 1e3 * t, kExact * 1e3 * t);
  }
  // The truth's hand-eye lies within a few sigmas of the refined one.
  EXPECT_LT(m.hand_eye_error_mm, 5.0 * m.hand_eye.sigma_translation_mm.norm());
}

TEST(ReportModel, StationSigmasAreTheCovarianceInMmAndDeg) {
  const Scene& s = Corridor();
  const ReportModel m = Model(Input(s));
  const RefineSummary& summary = s.run.refine.summary;
  ASSERT_EQ(m.stations.size(), s.sim.dataset.stations.size());
  for (size_t k = 0; k < m.stations.size(); ++k) {
    const StationReadout& st = m.stations[k];
    const Eigen::MatrixXd& c = summary.station_covariance[k];
    EXPECT_TRUE(st.planar);
    EXPECT_NEAR(st.sigma_position_mm.x(), 1e3 * std::sqrt(c(0, 0)), kExact);
    EXPECT_NEAR(st.sigma_position_mm.y(), 1e3 * std::sqrt(c(1, 1)), kExact);
    EXPECT_NEAR(st.sigma_rotation_deg.z(), std::sqrt(c(2, 2)) * kDeg, kExact);
    EXPECT_NEAR(st.position_m.x(), Rigid3ToPlanar(summary.estimate.world_from_base[k]).x, kExact);
    // Refined within a few of its own sigmas of the truth.
    EXPECT_LT(st.refined_error_m, 5.0 * st.position_sigma_m) << k;
  }
}

TEST(ReportModel, SpatialStationSigmasComeFromTheTangentCovariance) {
  const Scene& s = Corridor();
  Dataset spatial = s.sim.dataset;
  spatial.robot.model.base = BaseType::kSpatial;
  RefineResult refined = s.run.refine;
  Eigen::VectorXd diag(6);
  diag << 1e-6, 4e-6, 9e-6, 1e-4, 4e-4, 9e-4;  // rad^2 about world x, y, z, then m^2
  for (Eigen::MatrixXd& c : refined.summary.station_covariance) c = diag.asDiagonal();
  const ReportModel m = Model(Input(s, &spatial, &refined));
  ASSERT_FALSE(m.stations.empty());
  for (const StationReadout& st : m.stations) {
    EXPECT_FALSE(st.planar);
    EXPECT_LT((st.sigma_rotation_deg - Eigen::Vector3d(1e-3, 2e-3, 3e-3) * kDeg).norm(), kExact);
    EXPECT_LT((st.sigma_position_mm - Eigen::Vector3d(10, 20, 30)).norm(), kExact);
    EXPECT_NEAR(st.position_sigma_m, std::sqrt(1e-4 + 4e-4 + 9e-4), kExact);
    EXPECT_LT((FromRollPitchYawDeg(st.angles_deg) - st.refined.RotationMatrix()).norm(), kExact);
  }
}

TEST(ReportModel, EveryColumnInItsDisplayUnit) {
  struct Case {
    const char* column;
    double sigma, value;
    const char* unit;
  };
  const double pitch = 1e-5;
  for (const Case& c : std::vector<Case>{{"stations[2].x", 0.004, 4.0, "mm"},
                                         {"stations[2].theta", 0.01, 0.01 * kDeg, "deg"},
                                         {"stations[0].rotation[1]", 0.02, 0.02 * kDeg, "deg"},
                                         {"stations[0].translation.z", 0.003, 3.0, "mm"},
                                         {"hand_from_camera.rotation[2]", 1e-4, 1e-4 * kDeg, "deg"},
                                         {"hand_from_camera.translation.y", 2e-4, 0.2, "mm"},
                                         {"landmark.translation.x", 0.01, 10.0, "mm"},
                                         {"focal_length", 2e-6, 0.2, "px"},
                                         {"principal_point.cx", 0.3, 0.3, "px"},
                                         {"principal_point.cy", 0.4, 0.4, "px"},
                                         {"scale_x", 1e-5, 1e-5, ""},
                                         {"distortion.k1", 1e-3, 1e-3, ""},
                                         {"joint_offsets[3]", 1e-3, 1e-3 * kDeg, "deg"}}) {
    const DisplaySigma d = ToDisplayUnits(c.column, c.sigma, pitch);
    EXPECT_NEAR(d.value, c.value, kExact * std::abs(c.value)) << c.column;
    EXPECT_EQ(d.unit, c.unit) << c.column;
  }
}

TEST(ReportModel, ImageResidualsAddUpToTheRefinementsRmsAndMatchItsCosts) {
  const Scene& s = Corridor();
  const ReportModel m = Model(Input(s));
  ASSERT_TRUE(m.residual_message.empty()) << m.residual_message;
  double sum = 0.0;
  int components = 0;
  for (const ImageResidual& i : m.images) {
    ASSERT_GT(i.components, 0);
    sum += i.rms_px * i.rms_px * i.components;
    components += i.components;
  }
  EXPECT_NEAR(std::sqrt(sum / components), s.run.refine.summary.reprojection_rms_px,
              kExact * s.run.refine.summary.reprojection_rms_px);
  // A point's drawn vector is its reprojection error: as long as the
  // refinement's own two residual components.
  int points = 0;
  for (const FeatureResidual& f : m.features) {
    if (f.kind != "point") continue;
    ASSERT_EQ(f.vectors.size(), 1u);
    EXPECT_NEAR(f.vectors[0].offset.norm(), std::sqrt(2.0) * f.rms_px, 1e-6) << f.label;
    ++points;
  }
  EXPECT_GT(points, 0);
}

TEST(ReportModel, GoodOnTheSimulatedCorridor) {
  const ReportModel m = Model(Input(Corridor()));
  EXPECT_EQ(m.verdict.level, VerdictLevel::kGood) << m.verdict.headline;
  EXPECT_TRUE(m.verdict.flagged_images.empty());
  EXPECT_EQ(m.verdict.headline.rfind("Good", 0), 0u) << m.verdict.headline;
}

// The simulated corridor's uncertainty summary, to edit in a test.
UncertaintySummary CorridorUncertainty() {
  const Scene& s = Corridor();
  auto u = AnalyzeUncertainty(s.sim.dataset, s.run.refine, s.options, UncertaintyOptions());
  EXPECT_TRUE(u.ok()) << u.message();
  return u.ok() ? *u : UncertaintySummary();
}

// The jackknife disagreeing with the model makes the verdict "Check",
// with its line among the reasons.
TEST(ReportModel, ASigmaTheJackknifeDisputesIsCheck) {
  UncertaintySummary u = CorridorUncertainty();
  ReportInput in = Input(Corridor());
  in.uncertainty = &u;
  // This corridor's postures turn the hand mostly about its z: the weak
  // motion line is there (tests/estimation/refine/motion_strength_test.cc);
  // without it the verdict is "Good", with the jackknife's line "Check".
  EXPECT_FALSE(u.motion_warnings.empty());
  u.motion_warnings.clear();
  EXPECT_EQ(Model(in).verdict.level, VerdictLevel::kGood) << Model(in).verdict.headline;
  const std::string line = "hand_from_camera translation y: the model's sigma is 1 mm, leaving one view out moves it 3";
  u.resampling_warnings.push_back(line);
  const ReportModel m = Model(in);
  EXPECT_EQ(m.verdict.level, VerdictLevel::kCheck) << m.verdict.headline;
  EXPECT_NE(std::find(m.verdict.reasons.begin(), m.verdict.reasons.end(), "sigmas: " + line), m.verdict.reasons.end());
}

// A degenerate solution (sigmas the size of the scene: every feature on one
// pixel gave 5-88 m) is "Unusable", never "Good".
TEST(ReportModel, AStationTheDataDoNotLocateIsUnusable) {
  UncertaintySummary u = CorridorUncertainty();
  ReportInput in = Input(Corridor());
  in.uncertainty = &u;
  ASSERT_NE(Model(in).verdict.level, VerdictLevel::kUnusable) << Model(in).verdict.headline;
  ASSERT_TRUE(u.stations[2].planar);
  u.stations[2].planar_sigma = Eigen::Vector3d(5.0, 4.0, 0.3);
  const ReportModel m = Model(in);
  EXPECT_EQ(m.verdict.level, VerdictLevel::kUnusable) << m.verdict.headline;
  EXPECT_NE(m.verdict.headline.find("station 2's position sigma 6.4"), std::string::npos) << m.verdict.headline;
  EXPECT_NE(m.verdict.headline.find("the data do not locate it"), std::string::npos) << m.verdict.headline;
}

TEST(ReportModel, ADisplacedImageIsNamed) {
  const Scene& s = Corridor();
  constexpr int kSpoiled = 4;
  Dataset spoiled = s.sim.dataset;
  Observation& o = spoiled.observations[kSpoiled];
  for (PointObservation& p : o.points) p.uv += kDisplacementPx;
  for (SegmentObservation& g : o.segments) g.uv1 += kDisplacementPx, g.uv2 += kDisplacementPx;
  const ReportModel m = Model(Input(s, &spoiled));
  EXPECT_EQ(m.verdict.level, VerdictLevel::kCheck) << m.verdict.headline;
  EXPECT_EQ(m.verdict.flagged_images, std::vector<int>{kSpoiled});
  EXPECT_NE(m.verdict.headline.find("#" + std::to_string(kSpoiled)), std::string::npos) << m.verdict.headline;
  EXPECT_TRUE(m.images[kSpoiled].flagged);
  EXPECT_FALSE(m.images[kSpoiled].why.empty());
}

TEST(ReportModel, UnusableWithoutConvergenceOrCovariance) {
  const Scene& s = Corridor();
  RefineResult unconverged = s.run.refine;
  unconverged.summary.converged = false;
  unconverged.summary.termination = "NO_CONVERGENCE: Maximum number of iterations reached.";
  const ReportModel a = Model(Input(s, nullptr, &unconverged));
  EXPECT_EQ(a.verdict.level, VerdictLevel::kUnusable);
  EXPECT_NE(a.verdict.headline.find("did not converge"), std::string::npos) << a.verdict.headline;

  RefineResult no_covariance = s.run.refine;
  no_covariance.summary.has_covariance = false;
  no_covariance.summary.covariance_message = "rank deficient";
  const ReportModel b = Model(Input(s, nullptr, &no_covariance));
  EXPECT_EQ(b.verdict.level, VerdictLevel::kUnusable);
  EXPECT_NE(b.verdict.headline.find("rank deficient"), std::string::npos) << b.verdict.headline;
  EXPECT_FALSE(b.hand_eye.sigma_translation_mm.allFinite());
  EXPECT_TRUE(b.sigmas.empty());
}

TEST(ReportModel, RefusesInvalidOptions) {
  ReportInput in = Input(Corridor());
  in.report.image_rms_over_median = -1.0;
  const auto m = BuildReportModel(in);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.message().find("image_rms_over_median"), std::string::npos) << m.message();
}

// --- Figures ------------------------------------------------------------------

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

bool HasUnit(const std::string& label) {
  return std::regex_search(label, std::regex(R"(\([^()]+\)$)"));
}

TEST(ReportFigures, EveryFigureHasATitleAxesWithUnitsAndALegend) {
  const ReportInput in = Input(Corridor());
  const ReportModel m = Model(in);
  const std::vector<FigureSpec> figures = ReportFigures(m, BuildScene(in, m));
  std::set<std::string> files;
  for (const FigureSpec& f : figures) {
    SCOPED_TRACE(f.file);
    files.insert(f.file);
    EXPECT_FALSE(f.title.empty());
    EXPECT_TRUE(HasUnit(f.x_label)) << f.x_label;
    EXPECT_TRUE(HasUnit(f.y_label)) << f.y_label;
    if (f.commands.find("splot ") != std::string::npos) {
      EXPECT_TRUE(HasUnit(f.z_label)) << f.z_label;
    }
    EXPECT_FALSE(f.caption.empty());
    ASSERT_FALSE(f.legend.empty());
    // Each element the plot titles is a legend entry, and each entry is one.
    EXPECT_EQ(Count(f.commands, " title '"), static_cast<int>(f.legend.size()));
    for (const std::string& e : f.legend) EXPECT_NE(f.commands.find(" title " + GnuplotQuote(e)), std::string::npos) << e;
  }
  for (const char* expected : {"scene_oblique.png", "scene_top.png", "residual_vectors.png", "image_rms.png",
                               "residuals_point.png", "residuals_segment.png", "stations_position.png",
                               "stations_rotation.png"})
    EXPECT_EQ(files.count(expected), 1u) << expected;
  // The scene tells the three estimates apart, each in its own colour.
  const FigureSpec& scene = figures.front();
  for (const char* who : {"refined: ", "closed form: ", "truth: "}) {
    bool found = false;
    for (const std::string& e : scene.legend) found |= e.rfind(who, 0) == 0;
    EXPECT_TRUE(found) << who;
  }
  EXPECT_EQ(std::set<std::string>({kRefinedColour, kClosedColour, kTruthColour}).size(), 3u);
}

TEST(ReportFigures, DrawnAsWholePngsOfTheirSize) {
  const std::string gnuplot = FindGnuplot();
  if (gnuplot.empty()) GTEST_SKIP() << "gnuplot not installed: figures not drawn";
  const ReportInput in = Input(Corridor());
  const ReportModel m = Model(in);
  const std::vector<FigureSpec> figures = ReportFigures(m, BuildScene(in, m));
  TempDir dir("activecal_figures_test");
  const std::vector<std::string> warnings = DrawFigures(figures, dir.path(), gnuplot);
  ASSERT_EQ(warnings.size(), figures.size());
  for (size_t i = 0; i < figures.size(); ++i) {
    SCOPED_TRACE(figures[i].file);
    EXPECT_EQ(warnings[i], "");
    int w = 0, h = 0;
    EXPECT_TRUE(CheckPng(ReadAll(dir.Sub(figures[i].file)), &w, &h).ok());
    EXPECT_EQ(w, figures[i].width);
    EXPECT_EQ(h, figures[i].height);
    const cv::Mat grey = cv::imread(dir.Sub(figures[i].file), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty());
    // Nothing reaches the canvas's edge: a key box, label or tick label cut
    // off by the frame would (gnuplot draws them in black or dark grey).
    constexpr int kEdgePx = 3;
    constexpr int kDark = 100;
    int lowest = 255, at_x = -1, at_y = -1;
    for (int y = 0; y < grey.rows; ++y)
      for (int x = 0; x < grey.cols; ++x)
        if ((x < kEdgePx || y < kEdgePx || x >= grey.cols - kEdgePx || y >= grey.rows - kEdgePx) &&
            grey.at<uchar>(y, x) < lowest) {
          lowest = grey.at<uchar>(y, x);
          at_x = x;
          at_y = y;
        }
    EXPECT_GT(lowest, kDark) << "something drawn is cut off at the figure's edge, at pixel (" << at_x << ", "
                             << at_y << ") of " << grey.cols << " x " << grey.rows;
  }
  // Nothing but the figures is left behind.
  EXPECT_EQ(apptest::ListTree(dir.path()).size(), figures.size());
}

// --- plot.h -------------------------------------------------------------------

FigureSpec Tiny(const std::string& file, const std::string& title) {
  FigureSpec f;
  f.file = file;
  f.title = title;
  f.x_label = "x (m)";
  f.y_label = "y (m)";
  f.width = 320;
  f.height = 240;
  f.legend = {"line"};
  f.commands = "plot x title 'line'\n";
  return f;
}

TEST(Plot, QuotedStringsRunNoShellCommand) {
  const std::string gnuplot = FindGnuplot();
  if (gnuplot.empty()) GTEST_SKIP() << "gnuplot not installed";
  TempDir tmp("activecal_quote");
  const std::string marker = tmp.Sub("ran"), folder = tmp.Sub("a`touch " + marker + "`$(touch " + marker + ")b");
  FigureSpec f = Tiny("f.png", "`touch " + marker + "` $(touch " + marker + ") it's \"quoted\"\nsecond line");
  f.legend = {"`touch " + marker + "`"};
  f.commands = "plot x title " + GnuplotQuote(f.legend[0]) + "\n";
  const auto w = DrawFigures({f}, folder, gnuplot);
  EXPECT_EQ(w.front(), "");
  EXPECT_TRUE(CheckPng(ReadAll(folder + "/f.png")).ok());
  EXPECT_FALSE(fs::exists(marker));
  EXPECT_EQ(GnuplotQuote("it's"), "'it''s'");
  EXPECT_EQ(GnuplotQuote("a\nb"), "'a b'");
}

TEST(Plot, OneBadFigureIsAWarningTheOthersAreDrawn) {
  const std::string gnuplot = FindGnuplot();
  if (gnuplot.empty()) GTEST_SKIP() << "gnuplot not installed";
  TempDir tmp("activecal_bad_figure");
  FigureSpec bad = Tiny("bad.png", "bad");
  bad.commands = "plot no_such_function(x) title 'line'\n";
  const auto w = DrawFigures({Tiny("a.png", "a"), bad, Tiny("c.png", "c")}, tmp.path(), gnuplot);
  EXPECT_EQ(w[0], "");
  EXPECT_NE(w[1].find("bad.png"), std::string::npos) << w[1];
  EXPECT_EQ(w[1].find('\n'), std::string::npos) << w[1];
  EXPECT_EQ(w[2], "");
  EXPECT_TRUE(fs::exists(tmp.Sub("a.png")));
  EXPECT_FALSE(fs::exists(tmp.Sub("bad.png")));
  EXPECT_TRUE(fs::exists(tmp.Sub("c.png")));
}

TEST(Plot, CheckPngRefusesTruncatedAndForeignBytes) {
  std::vector<uchar> buf;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(30, 40, CV_8UC3, cv::Scalar(10, 20, 30)), buf));
  const std::string png(buf.begin(), buf.end());
  int w = 0, h = 0;
  EXPECT_TRUE(CheckPng(png, &w, &h).ok());
  EXPECT_EQ(w, 40);
  EXPECT_EQ(h, 30);
  for (size_t cut : {size_t{0}, size_t{7}, size_t{20}, png.size() / 2, png.size() - 1})
    EXPECT_FALSE(CheckPng(png.substr(0, cut)).ok()) << cut;
  EXPECT_FALSE(CheckPng(png + "x").ok());
  EXPECT_FALSE(CheckPng("GIF89a" + png).ok());
}

// --- report.html ----------------------------------------------------------------

std::vector<std::string> Links(const std::string& html) {
  std::vector<std::string> out;
  const std::regex link(R"re((?:src|href)="([^"]*)")re");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), link); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1]);
  return out;
}

TEST(ReportHtml, HostileNamesAreEscaped) {
  const Scene& s = Corridor();
  Dataset hostile = s.sim.dataset;
  hostile.name = "<script>alert(1)</script> & 'x'";
  for (Observation& o : hostile.observations) o.image = "\"><img src=x onerror=alert(2)>.png";
  ReportInput in = Input(s, &hostile);
  in.dataset_dir = "/data/<b>folder</b>";
  const ReportModel m = Model(in);
  HtmlPage page;
  page.input = &in;
  page.model = &m;
  page.warnings = {"<i>warning</i>"};
  const std::string html = ReportHtml(page);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<img src=x"), std::string::npos);
  EXPECT_EQ(html.find("<b>folder"), std::string::npos);
  EXPECT_EQ(html.find("<i>warning"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt; &amp; &#39;x&#39;"), std::string::npos);
  EXPECT_EQ(HtmlEscape("a\x01<b"), "a&lt;b");
}

TEST(ReportHtml, NoScriptNoNetworkAndOnlyTheGivenFilesLinked) {
  const ReportInput in = Input(Corridor());
  const ReportModel m = Model(in);
  HtmlPage page;
  page.input = &in;
  page.model = &m;
  page.figures = {Tiny("scene_top.png", "top")};
  page.overlays = {{0, "overlays/obs_000.png"}};
  page.files = {"report.md", "cameras.ply"};
  const std::string html = ReportHtml(page);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("http:"), std::string::npos);
  EXPECT_EQ(html.find("https:"), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);
  std::set<std::string> files;
  for (const std::string& l : Links(html))
    if (l.empty() || l[0] != '#') files.insert(l);
  EXPECT_EQ(files, std::set<std::string>({"scene_top.png", "overlays/obs_000.png", "report.md", "cameras.ply"}));
  // Every picture says what it is without the picture.
  EXPECT_EQ(Count(html, "<img "), Count(html, "<img src=\"") );
  EXPECT_EQ(Count(html, "<img "), Count(html, "\" alt=\""));
  EXPECT_NE(html.find("id=\"verdict\""), std::string::npos);
}

}  // namespace
}  // namespace activecal::report
