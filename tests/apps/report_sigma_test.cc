// One source of truth for the sigmas: activecal_calibrate --report on a
// bundled dataset, then every sigma of the result file's
// refined.uncertainty found on report.html as printed (the page's own
// rounding: two significant figures), and the noise the sigmas hold at on
// the page. A page that recomputed its sigmas (at the assumed sigma_px,
// without the quaternion tangent's factor 2) fails here.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

// The page's sigma cell: two significant figures (apps/common/report_html.cc).
std::string PrintedSigma(double v) {
  const int digits = std::clamp(1 - static_cast<int>(std::floor(std::log10(std::abs(v)))), 0, 8);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return std::string("&plusmn;&thinsp;") + buf;
}

void ExpectSigmasOnPage(const std::string& dataset) {
  TempDir tmp("activecal_report_sigma");
  const std::string result = tmp.Sub("result.yaml"), report = tmp.Sub("report");
  const Result r = RunProgram("activecal_calibrate", "--dataset=" + Quote(dataset) + " --out=" + Quote(result) +
                                                         " --report=" + Quote(report));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = ReadAll(report + "/report.html");
  ASSERT_FALSE(html.empty());
  const YAML::Node u = YAML::LoadFile(result)["refined"]["uncertainty"];
  ASSERT_TRUE(u.IsMap());
  int checked = 0;
  const auto expect = [&](double v, const std::string& what) {
    if (!(v > 0.0)) return;
    ++checked;
    EXPECT_NE(html.find(PrintedSigma(v)), std::string::npos) << dataset << ": " << what << " " << PrintedSigma(v);
  };
  const YAML::Node h = u["hand_from_camera"];
  for (int i = 0; i < 3; ++i) {
    expect(h["translation_sigma_mm"][i].as<double>(), "hand-eye translation sigma " + std::to_string(i));
    expect(h["rotation_sigma_deg"][i].as<double>(), "hand-eye rotation sigma " + std::to_string(i));
  }
  for (const YAML::Node& s : u["stations"]) {
    if (s["x_sigma_mm"]) {
      expect(s["x_sigma_mm"].as<double>(), "station x sigma");
      expect(s["y_sigma_mm"].as<double>(), "station y sigma");
      expect(s["theta_sigma_deg"].as<double>(), "station theta sigma");
    }
  }
  EXPECT_GT(checked, 6);
  // The noise the sigmas hold at is on the page.
  char noise[64];
  std::snprintf(noise, sizeof(noise), "pixel noise %.3f px", u["noise"]["sigma_px"].as<double>());
  EXPECT_NE(html.find(noise), std::string::npos) << noise;
}

TEST(ReportSigmas, ThePageShowsTheResultFilesSigmas) {
  ExpectSigmasOnPage(ACTIVECAL_SOURCE_DIR "/datasets/corridor");
}

}  // namespace
}  // namespace activecal::apptest
