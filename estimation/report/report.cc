#include "estimation/report/report.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <thread>

#include <glog/logging.h>

#include "estimation/report/plot.h"
#include "estimation/report/report_figures.h"
#include "estimation/report/report_html.h"
#include "estimation/report/report_model.h"
#include "estimation/report/report_overlay.h"
#include "estimation/report/report_scene.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/io/strict_number.h"
#include "estimation/detection/image_file.h"

namespace activecal::report {
namespace {

namespace fs = std::filesystem;

// Overlays are encoded on up to this many threads while gnuplot draws the
// figures in its own process.
constexpr unsigned kOverlayThreads = 2;

std::string Fixed(double v, int digits) { return FormatFixed(v, digits); }

// --- report.md: the page's numbers for a Markdown viewer ---------------------

void MarkdownSummary(const ReportInput& in, const ReportModel& m, std::ostringstream& md) {
  const Dataset& d = *in.dataset;
  const RefineSummary& s = in.refined->summary;
  md << "# Calibration report: " << MarkdownText(m.name) << "\n\n"
     << "**Verdict: " << MarkdownText(m.verdict.headline) << "**\n\n";
  for (const std::string& r : m.verdict.reasons) md << "- " << MarkdownText(r) << "\n";
  if (!m.verdict.reasons.empty()) md << "\n";
  md << "The same report as one page: [report.html](report.html).\n\n"
     << "- dataset: `" << MarkdownCode(in.dataset_dir) << "`\n"
     << "- " << d.stations.size() << " stations, " << d.observations.size() << " observations, base "
     << (m.planar ? "planar" : "spatial") << "\n";
  if (in.images_total > 0)
    md << "- images: " << in.images_total << ", target found in " << in.images_total - in.images_left_out << ", "
       << in.images_left_out << " left out\n";
  for (const std::string& l : in.left_out) md << "  - " << MarkdownText(l) << "\n";
  md << "- closed form: " << in.closed_method << "; reprojection RMS " << Fixed(in.closed_rms_px, 3) << " px\n"
     << "- refined (from seed `" << in.refined->seed << "`): reprojection RMS " << Fixed(s.reprojection_rms_px, 3)
     << " px (sigma_px " << Fixed(m.sigma_px, 3) << "), " << s.iterations << " iterations, "
     << Fixed(s.solve_seconds, 3) << " s, " << s.outliers.size() << " outliers; " << s.termination << "\n"
     << "- Jacobian rank " << in.refined->observability.information.rank << " of "
     << in.refined->observability.information.num_columns << ", condition "
     << Fixed(in.refined->observability.information.condition, 1) << "\n";
  if (!s.covariance_message.empty()) md << "- covariance: " << MarkdownText(s.covariance_message) << "\n";
}

void MarkdownStations(const ReportModel& m, bool truth, std::ostringstream& md) {
  md << "\n## Stations\n\n";
  if (m.planar) {
    md << "| station | closed form x, y (m), theta (deg) | refined x, y (m), theta (deg) | refined sigma x, y (mm), "
          "theta (deg) |";
  } else {
    md << "| station | closed form x, y, z (m) | refined x, y, z (m), roll, pitch, yaw (deg) | refined sigma x, y, z "
          "(mm), rotation about world x, y, z (deg) |";
  }
  md << " closed form to refined (m, deg) |" << (truth ? " refined to truth (m, deg) | closed form to truth (m, deg) |" : "")
     << "\n|---|---|---|---|---|" << (truth ? "---|---|" : "") << "\n";
  for (const StationReadout& st : m.stations) {
    md << "| " << st.index << " | ";
    if (st.planar) {
      md << Fixed(st.closed_position_m.x(), 3) << ", " << Fixed(st.closed_position_m.y(), 3) << ", "
         << Fixed(st.closed_angles_deg.z(), 2) << " | " << Fixed(st.position_m.x(), 4) << ", "
         << Fixed(st.position_m.y(), 4) << ", " << Fixed(st.angles_deg.z(), 3) << " | "
         << Fixed(st.sigma_position_mm.x(), 2) << ", " << Fixed(st.sigma_position_mm.y(), 2) << ", "
         << Fixed(st.sigma_rotation_deg.z(), 4) << " |";
    } else {
      const auto three = [](const Eigen::Vector3d& v, int digits) {
        return Fixed(v.x(), digits) + ", " + Fixed(v.y(), digits) + ", " + Fixed(v.z(), digits);
      };
      md << three(st.closed_position_m, 3) << " | " << three(st.position_m, 4) << ", " << three(st.angles_deg, 3)
         << " | " << three(st.sigma_position_mm, 2) << ", " << three(st.sigma_rotation_deg, 4) << " |";
    }
    md << " " << Fixed(st.closed_to_refined_m, 4) << ", " << Fixed(st.closed_to_refined_deg, 3) << " |";
    if (truth)
      md << " " << Fixed(st.refined_error_m, 4) << ", " << Fixed(st.refined_error_deg, 3) << " | "
         << Fixed(st.closed_error_m, 4) << ", " << Fixed(st.closed_error_deg, 3) << " |";
    md << "\n";
  }
}

void MarkdownCamera(const ReportModel& m, bool truth, std::ostringstream& md) {
  md << "\n## Camera and hand-eye\n\n| quantity | closed form | refined | refined sigma |" << (truth ? " truth |" : "")
     << "\n|---|---|---|---|" << (truth ? "---|" : "") << "\n";
  for (const Quantity& q : m.intrinsics) {
    md << "| " << q.name << (q.unit.empty() ? "" : " (" + q.unit + ")") << " | " << Fixed(q.closed, q.digits) << " | "
       << Fixed(q.refined, q.digits) << " | " << Fixed(q.sigma, q.digits + 1) << " |"
       << (truth ? " " + Fixed(q.truth, q.digits) + " |" : "") << "\n";
  }
  const PoseReadout &r = m.hand_eye, &c = m.hand_eye_closed;
  const char* xyz[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
    md << "| hand_from_camera t" << xyz[k] << " (mm) | " << Fixed(c.translation_mm[k], 2) << " | "
       << Fixed(r.translation_mm[k], 2) << " | " << Fixed(r.sigma_translation_mm[k], 3) << " |"
       << (truth ? " " + Fixed(m.hand_eye_truth->translation_mm[k], 2) + " |" : "") << "\n";
  const char* rpy[3] = {"roll", "pitch", "yaw"};
  for (int k = 0; k < 3; ++k)
    md << "| hand_from_camera " << rpy[k] << " (deg) | " << Fixed(c.rpy_deg[k], 4) << " | " << Fixed(r.rpy_deg[k], 4)
       << " | |" << (truth ? " " + Fixed(m.hand_eye_truth->rpy_deg[k], 4) + " |" : "") << "\n";
  md << "| hand_from_camera rotation sigma about hand x, y, z (deg) | | | " << Fixed(r.sigma_rotation_deg[0], 4) << ", "
     << Fixed(r.sigma_rotation_deg[1], 4) << ", " << Fixed(r.sigma_rotation_deg[2], 4) << " |" << (truth ? " |" : "")
     << "\n| hand_from_camera quaternion (w, x, y, z) | " << Fixed(c.wxyz[0], 6) << ", " << Fixed(c.wxyz[1], 6) << ", "
     << Fixed(c.wxyz[2], 6) << ", " << Fixed(c.wxyz[3], 6) << " | " << Fixed(r.wxyz[0], 6) << ", "
     << Fixed(r.wxyz[1], 6) << ", " << Fixed(r.wxyz[2], 6) << ", " << Fixed(r.wxyz[3], 6) << " | |"
     << (truth ? " |" : "") << "\n\n"
     << "Roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll). Closed form to refined: "
     << Fixed(m.hand_eye_closed_to_refined_deg, 3) << " deg, " << Fixed(m.hand_eye_closed_to_refined_mm, 2) << " mm.";
  if (truth)
    md << " Refined to truth: " << Fixed(m.hand_eye_error_deg, 4) << " deg, " << Fixed(m.hand_eye_error_mm, 3) << " mm.";
  md << "\n";
  if (!m.sigmas.empty()) {
    md << "\n<details><summary>sigma of every free parameter (refined)</summary>\n\n| parameter | sigma | unit |\n"
          "|---|---|---|\n";
    for (const auto& [name, s] : m.sigmas) md << "| " << name << " | " << s.value << " | " << s.unit << " |\n";
    md << "\n</details>\n";
  }
}

std::string Markdown(const ReportInput& in, const ReportModel& m, const std::vector<FigureSpec>& figures,
                     const std::vector<std::pair<int, std::string>>& overlays, const std::vector<std::string>& warnings) {
  std::ostringstream md;
  MarkdownSummary(in, m, md);
  MarkdownStations(m, in.truth != nullptr, md);
  MarkdownCamera(m, in.truth != nullptr, md);
  if (!in.extra_markdown.empty()) md << "\n" << in.extra_markdown;
  const RefineSummary& s = in.refined->summary;
  if (!s.outliers.empty()) {
    md << "\n## Outliers\n\n| observation | feature | residual (px) |\n|---|---|---|\n";
    for (const OutlierReport& o : s.outliers)
      md << "| " << o.observation << " | " << o.feature << " | " << Fixed(o.residual_px, 2) << " |\n";
  }
  md << "\n## Figures\n\n";
  for (const FigureSpec& f : figures) md << "![" << f.title << "](" << f.file << ")\n\n";
  if (!overlays.empty()) {
    md << "## Images\n\nDetected features in green, the refined model in red, residuals magnified " << m.vector_scale
       << " times in yellow; the insets magnify the worst feature and a small landmark.\n\n";
    for (const auto& [obs, f] : overlays) md << "![" << f << "](" << f << ")\n";
    md << "\n";
  }
  md << "3-D scene for any viewer: [cameras.ply](cameras.ply)\n";
  if (!warnings.empty() || !m.warnings.empty()) {
    md << "\n## Warnings\n\n";
    for (const std::string& w : m.warnings) md << "- " << MarkdownText(w) << "\n";
    for (const std::string& w : warnings) md << "- " << MarkdownText(w) << "\n";
  }
  return md.str();
}

// Every overlay, on worker threads; each slot holds the file written or the
// warning.
struct OverlayResult {
  bool wanted = false, written = false;
  std::string file, warning;
};

std::vector<OverlayResult> WriteOverlays(const ReportInput& in, const ReportModel& m, const std::string& dir) {
  const Dataset& d = *in.dataset;
  std::vector<OverlayResult> out(d.observations.size());
  std::vector<std::vector<int>> features(d.observations.size());
  for (size_t f = 0; f < m.features.size(); ++f) features[m.features[f].observation].push_back(static_cast<int>(f));
  for (size_t i = 0; i < d.observations.size(); ++i) {
    if (d.observations[i].image.empty()) continue;
    out[i].wanted = true;
    char name[40];
    std::snprintf(name, sizeof(name), "overlays/obs_%03zu.png", i);
    out[i].file = name;
  }
  std::atomic<size_t> next{0};
  const auto work = [&]() {
    for (size_t i = next++; i < out.size(); i = next++) {
      if (!out[i].wanted) continue;
      // Drawing is a view of the result, never a reason to lose it: an
      // OpenCV exception (an odd image size) leaves this overlay out.
      StatusOr<std::string> png = Status::Error("");
      try {
        png = RenderOverlay(in, m, i, features[i]);
      } catch (const std::exception& ex) {
        png = Status::Error(out[i].file + ": overlay not drawn (" + ex.what() + ")");
      }
      if (!png.ok()) {
        out[i].warning = png.message();
        continue;
      }
      const Status s = WriteFileAtomically((fs::path(dir) / out[i].file).string(), *png);
      out[i].written = s.ok();
      if (!s.ok()) out[i].warning = s.message();
    }
  };
  const unsigned threads = std::max(1u, std::min(kOverlayThreads, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(work);
  for (std::thread& t : pool) t.join();
  return out;
}

}  // namespace

StatusOr<ReportSummary> WriteCalibrationReport(const ReportInput& in, const std::string& dir) {
  CHECK(in.dataset && in.closed && in.refined && in.options) << "report input incomplete";
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) return Status::Error(dir + ": cannot create the report folder");
  auto model = BuildReportModel(in);
  if (!model.ok()) return model.status();
  const ReportModel& m = *model;
  ReportSummary summary;
  summary.verdict = m.verdict.headline;
  const auto path = [&](const std::string& name) { return (fs::path(dir) / name).string(); };

  const Scene scene = BuildScene(in, m);
  if (Status s = WriteFileAtomically(path("cameras.ply"), ScenePly(scene)); !s.ok()) return s;

  // The overlays on worker threads while gnuplot draws the figures.
  std::vector<OverlayResult> overlay_results;
  std::thread overlays([&]() { overlay_results = WriteOverlays(in, m, dir); });
  std::vector<FigureSpec> figures = ReportFigures(m, scene), drawn;
  std::vector<std::string> warnings;
  if (in.gnuplot.empty()) {
    warnings.push_back("gnuplot not found: the report's figures are not drawn");
  } else {
    const std::vector<std::string> w = DrawFigures(figures, dir, in.gnuplot, in.should_stop);
    for (size_t i = 0; i < figures.size(); ++i) {
      if (w[i].empty()) {
        drawn.push_back(figures[i]);
      } else {
        warnings.push_back(w[i]);
      }
    }
  }
  overlays.join();
  std::vector<std::pair<int, std::string>> written_overlays;
  for (size_t i = 0; i < overlay_results.size(); ++i) {
    if (overlay_results[i].written) written_overlays.push_back({static_cast<int>(i), overlay_results[i].file});
    if (!overlay_results[i].warning.empty()) warnings.push_back(overlay_results[i].warning);
  }

  if (Status s = WriteFileAtomically(path("report.md"), Markdown(in, m, drawn, written_overlays, warnings)); !s.ok())
    return s;
  HtmlPage page;
  page.input = &in;
  page.model = &m;
  page.figures = drawn;
  page.overlays = written_overlays;
  page.files = {"report.md", "cameras.ply"};
  page.warnings = warnings;
  if (Status s = WriteFileAtomically(path("report.html"), ReportHtml(page)); !s.ok()) return s;

  summary.files = {"report.html", "report.md", "cameras.ply"};
  for (const FigureSpec& f : drawn) summary.files.push_back(f.file);
  for (const auto& [obs, f] : written_overlays) summary.files.push_back(f);
  summary.warnings = warnings;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace activecal::report
