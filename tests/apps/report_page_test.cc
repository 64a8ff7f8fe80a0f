// report.html in a real browser: activecal_calibrate --report on the bundled
// corridor image set, on a conics dataset (datasets/round) and on a
// fixed-arm real set (ViSP's eye-in-hand images, when ../shared/datasets/real
// is present), then Debian's chromium, headless, loads each page. It must
// load every image it shows (checked in the page by a probe script on a copy:
// the report itself has none) with nothing on the browser's console, link no
// network resource and no missing or partial file; a full-page screenshot and
// one of the top are written to build/tests/report_screens/<set>_{top,full}.png
// for a person to look at. Skips when chromium is not installed.
//
// ACTIVECAL_REPORT_TABB=1 adds Tabb's 88-image chessboard set (about a
// minute more).
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "estimation/report/plot.h"
#include "tests/apps/app_runner.h"

namespace activecal::apptest {
namespace {

const std::string kScreens = ACTIVECAL_BINARY_DIR "/tests/report_screens";
const std::string kReal = ACTIVECAL_SOURCE_DIR "/../shared/datasets/real";
constexpr int kWindowWidth = 1400;
constexpr int kTopHeight = 1300;
constexpr int kMaxHeight = 16000;  // chromium's largest screenshot
// A screenshot with less grey-level spread than this is blank.
constexpr double kBlankStddev = 5.0;

std::string FindChromium() {
  if (const char* env = std::getenv("ACTIVECAL_CHROMIUM")) return fs::exists(env) ? env : "";
  for (const char* name : {"chromium", "chromium-browser"}) {
    if (std::system(("command -v " + std::string(name) + " >/dev/null 2>&1").c_str()) == 0) return name;
  }
  return "";
}

// Headless chromium with a fresh profile (tests run in parallel), no
// network services, console messages on stderr.
Result Chromium(const std::string& chromium, const std::string& args) {
  TempDir profile("activecal_chromium");
  const std::string out = profile.Sub("stdout"), err = profile.Sub("stderr");
  const std::string command =
      "timeout 180 " + Quote(chromium) +
      " --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run --disable-extensions"
      " --disable-background-networking --disable-sync --disable-component-update --disable-default-apps"
      " --user-data-dir=" + Quote(profile.Sub("profile")) + " --enable-logging=stderr --v=0 " + args + " >" +
      Quote(out) + " 2>" + Quote(err);
  return FromWaitStatus(std::system(command.c_str()), out, err);
}

// The browser's console lines (chromium logs them as INFO:CONSOLE).
std::vector<std::string> ConsoleLines(const std::string& log) {
  std::vector<std::string> lines;
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line))
    if (line.find(":CONSOLE") != std::string::npos || line.find("ERR_FILE_NOT_FOUND") != std::string::npos)
      lines.push_back(line);
  return lines;
}

std::vector<std::string> Links(const std::string& html) {
  std::vector<std::string> out;
  const std::regex link(R"re((?:src|href)="([^"]*)")re");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), link); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1]);
  return out;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The page on disk: no script, nothing from the network, every link a whole
// file beside it. Returns the number of images it shows.
int CheckPageFiles(const std::string& dir) {
  const std::string html = ReadAll(dir + "/report.html");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  for (const char* remote : {"http:", "https:", "ftp:", "url(", "@import"})
    EXPECT_EQ(html.find(remote), std::string::npos) << remote;
  std::set<std::string> checked;
  for (const std::string& link : Links(html)) {
    if (link.empty() || link[0] == '#' || !checked.insert(link).second) continue;
    SCOPED_TRACE(link);
    EXPECT_NE(link[0], '/');
    EXPECT_EQ(link.find(".."), std::string::npos);
    EXPECT_EQ(link.find(':'), std::string::npos);
    const std::string path = dir + "/" + link;
    if (!fs::is_regular_file(path)) {
      ADD_FAILURE() << "missing: " << path;
      continue;
    }
    EXPECT_GT(fs::file_size(path), 0u);
    if (link.size() > 4 && link.compare(link.size() - 4, 4, ".png") == 0) {
      EXPECT_TRUE(report::CheckPng(ReadAll(path)).ok());
    }
  }
  // No temporary file is left beside the page.
  for (const std::string& name : ListTree(dir)) EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
  EXPECT_EQ(Count(html, "<img "), Count(html, "\" alt=\""));
  return Count(html, "<img ");
}

// Loads a copy of the page with a probe that lists the images the browser
// could not load, and the page's height.
struct Probe {
  int images = -1, broken = -1, height = 0;
  std::string broken_list;
};

Probe ProbePage(const std::string& chromium, const std::string& dir) {
  const std::string probe_path = dir + "/.probe.html";
  std::string html = ReadAll(dir + "/report.html");
  const std::string script =
      "<script>window.addEventListener('load', function () {"
      " var bad = []; for (var i = 0; i < document.images.length; ++i) { var m = document.images[i];"
      " if (!m.complete || m.naturalWidth === 0) bad.push(m.getAttribute('src')); }"
      " var out = document.createElement('pre'); out.id = 'probe';"
      " out.textContent = 'PROBE ' + document.images.length + ' ' + bad.length + ' ' +"
      " document.documentElement.scrollHeight + ' ' + bad.join(',');"
      " document.body.appendChild(out); });</script>";
  html.replace(html.rfind("</body>"), 7, script + "</body>");
  WriteText(probe_path, html);
  const Result r = Chromium(chromium, "--virtual-time-budget=20000 --window-size=" + std::to_string(kWindowWidth) +
                                          ",1000 --dump-dom " + Quote("file://" + probe_path));
  fs::remove(probe_path);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  Probe p;
  std::smatch m;
  const std::regex line(R"(PROBE (\d+) (\d+) (\d+) ?([^<]*))");
  if (std::regex_search(r.out, m, line)) {
    p.images = std::stoi(m[1]);
    p.broken = std::stoi(m[2]);
    p.height = std::stoi(m[3]);
    p.broken_list = m[4];
  }
  EXPECT_TRUE(ConsoleLines(r.err).empty()) << r.err;
  return p;
}

// The full page and its top as PNGs under kScreens.
void Screenshots(const std::string& chromium, const std::string& dir, const std::string& name, int height) {
  fs::create_directories(kScreens);
  const std::string full = kScreens + "/" + name + "_full.png", top = kScreens + "/" + name + "_top.png";
  fs::remove(full);
  fs::remove(top);
  const int h = std::clamp(height, kTopHeight, kMaxHeight);
  const Result r = Chromium(chromium, "--screenshot=" + Quote(full) + " --window-size=" + std::to_string(kWindowWidth) +
                                          "," + std::to_string(h) + " " + Quote("file://" + dir + "/report.html"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // Loading the report itself: nothing on the console.
  const std::vector<std::string> console = ConsoleLines(r.err);
  EXPECT_TRUE(console.empty()) << console.front();
  const cv::Mat shot = cv::imread(full, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(shot.empty()) << full;
  EXPECT_EQ(shot.cols, kWindowWidth);
  EXPECT_EQ(shot.rows, h);
  cv::Scalar mean, stddev;
  cv::meanStdDev(shot, mean, stddev);
  EXPECT_GT(stddev[0], kBlankStddev) << full << " is blank";
  ASSERT_TRUE(cv::imwrite(top, cv::imread(full)(cv::Rect(0, 0, kWindowWidth, kTopHeight))));
  std::cout << "screenshots: " << top << ", " << full << "\n";
}

// Calibrates with --report into kScreens/<name>/report and checks the page
// on disk and in the browser.
void ReportAndCheck(const std::string& name, const std::string& dataset, const std::string& flags) {
  const std::string chromium = FindChromium();
  const std::string out = kScreens + "/" + name;
  std::error_code ec;
  fs::remove_all(out + "/report", ec);
  const Result r = RunProgram("activecal_calibrate", "--dataset=" + Quote(dataset) + " --out=" +
                                                         Quote(out + "/result.yaml") + " --report=" +
                                                         Quote(out + "/report") + " " + flags);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("report: " + out + "/report/report.html ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nverdict: "), std::string::npos) << r.out;
  std::smatch m;
  if (std::regex_search(r.out, m, std::regex(R"(report: .*\n(verdict: [^\n]*))"))) std::cout << m[0] << "\n";
  const int images = CheckPageFiles(out + "/report");
  EXPECT_GT(images, 0);
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed: the page is not checked in a browser";
  const Probe p = ProbePage(chromium, out + "/report");
  EXPECT_EQ(p.images, images);
  EXPECT_EQ(p.broken, 0) << p.broken_list;
  EXPECT_GT(p.height, 0);
  Screenshots(chromium, out + "/report", name, p.height);
}

TEST(ReportPage, CorridorImageSet) {
  ReportAndCheck("corridor_images", ACTIVECAL_SOURCE_DIR "/datasets/corridor_images", "--sigma_px=0.05");
}

// The conics dataset's refinement does not converge within the iterations
// given here (nor at the default 200): the page must say so.
TEST(ReportPage, ConicsDataset) {
  ReportAndCheck("round", ACTIVECAL_SOURCE_DIR "/datasets/round", "--sigma_px=0.3 --max_iterations=40");
  const std::string html = ReadAll(kScreens + "/round/report/report.html");
  EXPECT_NE(html.find("class=\"verdict unusable\""), std::string::npos);
  EXPECT_NE(html.find("did not converge"), std::string::npos);
}

// A shared real set imported with `source`, then ReportAndCheck as `name`.
void ImportReportAndCheck(const std::string& name, const std::string& source, const std::string& input) {
  TempDir tmp("activecal_report_real");
  const Result imported =
      RunProgram("activecal_import", "--source=" + source + " --input=" + Quote(input) + " --out=" + Quote(tmp.Sub("set")));
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  ReportAndCheck(name, tmp.Sub("set"), "");
}

TEST(ReportPage, FixedArmRealSet) {
  const std::string input = kReal + "/visp_hand_eye/eye_in_hand";
  if (!fs::is_directory(input)) GTEST_SKIP() << "no " << input;
  ImportReportAndCheck("visp_eye_in_hand", "visp_eye_in_hand", input);
  // Real images: an overlay for each.
  EXPECT_EQ(ListTree(kScreens + "/visp_eye_in_hand/report/overlays").size(), 8u);
}

// Eye-to-hand named as such: the camera's pose is base_from_camera, the
// board's on the hand hand_from_target, never the eye-in-hand names.
TEST(ReportPage, EyeToHandRealSet) {
  const std::string input = kReal + "/visp_hand_eye/eye_to_hand";
  if (!fs::is_directory(input)) GTEST_SKIP() << "no " << input;
  ImportReportAndCheck("visp_eye_to_hand", "visp_eye_to_hand", input);
  const std::string html = ReadAll(kScreens + "/visp_eye_to_hand/report/report.html");
  EXPECT_NE(html.find("base_from_camera"), std::string::npos);
  EXPECT_NE(html.find("hand_from_target"), std::string::npos);
  EXPECT_EQ(html.find("the camera's pose in the hand (flange) frame"), std::string::npos);
}

TEST(ReportPage, TabbChessboardSet) {
  const std::string input = kReal + "/tabb_rwhec_dataset1";
  if (std::getenv("ACTIVECAL_REPORT_TABB") == nullptr) GTEST_SKIP() << "set ACTIVECAL_REPORT_TABB=1 to run";
  if (!fs::is_directory(input)) GTEST_SKIP() << "no " << input;
  ImportReportAndCheck("tabb", "tabb", input);
}

}  // namespace
}  // namespace activecal::apptest
