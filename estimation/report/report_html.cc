#include "estimation/report/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "estimation/io/strict_number.h"

namespace activecal::report {
namespace {

std::string E(const std::string& s) { return HtmlEscape(s); }

std::string Num(double v, int digits) { return std::isfinite(v) ? FormatFixed(v, digits) : "&ndash;"; }

// A sigma cell: the value, or why there is none (held fixed, or estimated
// without a covariance).
std::string SigmaCell(double v, int digits, bool free) {
  if (std::isfinite(v)) return "&plusmn;&thinsp;" + Num(v, digits);
  return free ? "<span class=\"na\">none</span>" : "<span class=\"na\">fixed</span>";
}

// Digits that show a sigma to two significant figures.
int SigmaDigits(double v) {
  const double a = std::abs(v);
  if (!(a > 0.0) || !std::isfinite(a)) return 3;
  return std::clamp(1 - static_cast<int>(std::floor(std::log10(a))), 0, 8);
}

const char kStyle[] = R"css(
:root { --good: #1e7b34; --check: #b35c00; --bad: #b3261e; --refined: #1f77b4; --closed: #ff7f0e; --truth: #2ca02c; }
* { box-sizing: border-box; }
body { font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; font-size: 15px; line-height: 1.4;
       color: #1d1d1d; background: #fafafa; margin: 0; }
main { max-width: 1500px; margin: 0 auto; padding: 16px 24px 48px; }
h1 { font-size: 26px; margin: 8px 0 4px; }
h2 { font-size: 21px; margin: 28px 0 10px; border-bottom: 2px solid #ddd; padding-bottom: 4px; }
h3 { font-size: 16px; margin: 0 0 8px; }
p.meta { color: #555; margin: 0 0 12px; }
code { font-family: "DejaVu Sans Mono", monospace; font-size: 13px; background: #eee; padding: 0 3px; border-radius: 3px; }
.verdict { border-radius: 8px; padding: 12px 18px; color: #fff; }
.verdict h2 { border: none; margin: 0 0 4px; font-size: 24px; color: #fff; }
.verdict ul { margin: 6px 0 0 0; padding-left: 22px; }
.verdict.good { background: var(--good); } .verdict.check { background: var(--check); }
.verdict.unusable { background: var(--bad); }
.split { display: flex; flex-wrap: wrap; gap: 24px; align-items: flex-start; }
.split > div { flex: 0 0 auto; }
.split > div.notes { max-width: 34em; }
.cards { display: flex; flex-wrap: wrap; gap: 16px; align-items: flex-start; }
.card { background: #fff; border: 1px solid #ddd; border-radius: 8px; padding: 12px 14px; }
table { border-collapse: collapse; font-variant-numeric: tabular-nums; }
th, td { padding: 3px 9px; border-bottom: 1px solid #e4e4e4; text-align: right; white-space: nowrap; }
th { background: #f0f0f0; font-weight: 600; }
td.l, th.l { text-align: left; }
table.matrix td { border: none; padding: 1px 8px; font-family: "DejaVu Sans Mono", monospace; font-size: 13px; }
table.matrix { border-left: 2px solid #333; border-right: 2px solid #333; margin: 4px 0 10px; }
.na { color: #999; font-style: italic; }
.note { color: #555; font-size: 13px; margin: 4px 0; white-space: normal; }
.refined { color: var(--refined); font-weight: 600; } .closed { color: var(--closed); } .truth { color: var(--truth); }
.wide { overflow-x: auto; background: #fff; border: 1px solid #ddd; border-radius: 8px; padding: 8px; }
.figures { display: flex; flex-wrap: wrap; gap: 16px; align-items: flex-start; }
figure { margin: 0; background: #fff; border: 1px solid #ddd; border-radius: 8px; padding: 8px; max-width: 100%; }
figure img { display: block; max-width: 100%; height: auto; }
figcaption { font-size: 13px; color: #444; margin-top: 6px; max-width: 60em; }
.gallery { display: grid; grid-template-columns: repeat(auto-fill, minmax(330px, 1fr)); gap: 12px; }
.gallery figure.flagged { border: 3px solid var(--bad); }
tr.flagged td { background: #fdecea; }
)css";

void Header(const HtmlPage& p, std::ostringstream& h) {
  const ReportInput& in = *p.input;
  const ReportModel& m = *p.model;
  const Dataset& d = *in.dataset;
  h << "<header>\n<h1>Calibration report: " << E(m.name) << "</h1>\n<p class=\"meta\">dataset <code>"
    << E(in.dataset_dir) << "</code> &middot; " << d.stations.size() << " station" << (d.stations.size() == 1 ? "" : "s")
    << ", " << d.observations.size() << " observations, base " << (m.planar ? "planar" : "spatial");
  if (in.images_total > 0)
    h << " &middot; images: " << in.images_total << ", target found in " << in.images_total - in.images_left_out
      << ", " << in.images_left_out << " left out";
  h << " &middot; sigma_px " << Num(m.sigma_px, 3) << " px";
  if (m.has_noise) {
    h << " &middot; pixel noise " << Num(m.noise_sigma_px, 3) << " px (" << (m.noise_measured ? "measured" : "given")
      << ")";
    if (m.robot_modelled) {
      h << " &middot; robot noise " << Num(m.robot_sigma_mm, 3) << " mm, " << Num(m.robot_sigma_deg, 3)
        << " deg per view (" << (m.robot_estimated ? "estimated" : "given") << ")";
    } else if (!m.robot_message.empty()) {
      h << " &middot; robot noise not modelled: " << E(m.robot_message);
    }
    h << " &middot; every &sigma; holds at " << (m.robot_modelled ? "these" : "this");
    if (m.jackknife_views > 0) h << "; checked by leaving out one of " << m.jackknife_views << " views at a time";
  }
  if (in.truth) h << " &middot; ground truth present";
  h << "</p>\n</header>\n";
}

void VerdictSection(const ReportModel& m, std::ostringstream& h) {
  const Verdict& v = m.verdict;
  const char* name = VerdictName(v.level);
  const char* title = v.level == VerdictLevel::kGood ? "Good" : v.level == VerdictLevel::kCheck ? "Check" : "Unusable";
  h << "<section class=\"verdict " << name << "\" id=\"verdict\">\n<h2>Verdict: " << title << "</h2>\n<p>"
    << E(v.headline) << "</p>\n";
  if (!v.reasons.empty()) {
    h << "<ul>\n";
    for (const std::string& r : v.reasons) h << "<li>" << E(r) << "</li>\n";
    h << "</ul>\n";
  }
  h << "</section>\n";
}

void Matrix4(const Eigen::Matrix4d& t, std::ostringstream& h) {
  h << "<table class=\"matrix\">\n";
  for (int r = 0; r < 4; ++r) {
    h << "<tr>";
    for (int c = 0; c < 4; ++c) h << "<td>" << Num(t(r, c), c == 3 && r < 3 ? 5 : 6) << "</td>";
    h << "</tr>\n";
  }
  h << "</table>\n";
}

void HandEye(const HtmlPage& p, std::ostringstream& h) {
  const ReportModel& m = *p.model;
  const PoseReadout &r = m.hand_eye, &c = m.hand_eye_closed;
  const bool truth = m.hand_eye_truth.has_value();
  const bool cov = m.hand_eye_free;
  h << "<div class=\"card\" id=\"hand-eye\">\n<h3>Hand-eye: <code>" << E(m.hand_eye_name) << "</code></h3>\n"
    << "<p class=\"note\">" << E(m.hand_eye_meaning) << " "
    << (m.hand_eye_free ? "Estimated by the refinement." : "<b>Held fixed</b> in the refinement (not estimated).")
    << "</p>\n<div class=\"split\">\n<div>\n";
  h << "<table>\n<tr><th class=\"l\">quantity</th><th class=\"refined\">refined</th><th>&sigma;</th>"
    << "<th class=\"closed\">closed form</th>" << (truth ? "<th class=\"truth\">truth</th>" : "") << "</tr>\n";
  const char* xyz[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    h << "<tr><td class=\"l\">translation " << xyz[k] << " (mm)</td><td>" << Num(r.translation_mm[k], 2) << "</td><td>"
      << SigmaCell(r.sigma_translation_mm[k], SigmaDigits(r.sigma_translation_mm[k]), cov) << "</td><td>"
      << Num(c.translation_mm[k], 2) << "</td>" << (truth ? "<td>" + Num(m.hand_eye_truth->translation_mm[k], 2) + "</td>" : "")
      << "</tr>\n";
  }
  const char* rpy[3] = {"roll (about x)", "pitch (about y)", "yaw (about z)"};
  for (int k = 0; k < 3; ++k) {
    h << "<tr><td class=\"l\">" << rpy[k] << " (deg)</td><td>" << Num(r.rpy_deg[k], 4)
      << "</td><td><span class=\"na\">see below</span></td><td>" << Num(c.rpy_deg[k], 4) << "</td>"
      << (truth ? "<td>" + Num(m.hand_eye_truth->rpy_deg[k], 4) + "</td>" : "") << "</tr>\n";
  }
  const char* axes[3] = {"x", "y", "z"};
  const char* parent = m.eye_to_hand ? "base" : "hand";
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(r.jackknife_translation_mm[k])) continue;
    h << "<tr><td class=\"l\">translation " << xyz[k] << " &sigma;, jackknife (mm)</td><td></td><td>"
      << SigmaCell(r.jackknife_translation_mm[k], SigmaDigits(r.jackknife_translation_mm[k]), cov)
      << "</td><td></td>" << (truth ? "<td></td>" : "") << "</tr>\n";
  }
  for (int k = 0; k < 3; ++k) {
    h << "<tr><td class=\"l\">small rotation about " << parent << " " << axes[k] << " (deg)</td><td></td><td>"
      << SigmaCell(r.sigma_rotation_deg[k], SigmaDigits(r.sigma_rotation_deg[k]), cov) << "</td><td></td>"
      << (truth ? "<td></td>" : "") << "</tr>\n";
  }
  const auto quat = [](const Eigen::Vector4d& q) {
    return Num(q[0], 6) + "<br>" + Num(q[1], 6) + "<br>" + Num(q[2], 6) + "<br>" + Num(q[3], 6);
  };
  h << "<tr><td class=\"l\">quaternion<br>(w, x, y, z)</td><td>" << quat(r.wxyz) << "</td><td></td><td>" << quat(c.wxyz)
    << "</td>" << (truth ? "<td>" + quat(m.hand_eye_truth->wxyz) + "</td>" : "") << "</tr>\n</table>\n</div>\n<div class=\"notes\">\n"
    << "<p class=\"note\">4&times;4, refined (translation column in m):</p>\n";
  Matrix4(r.matrix, h);
  h << "<p class=\"note\">Roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll). The rotation's &sigma; is that of a small "
       "rotation about the parent frame's axes (the refinement's tangent space), not of the three angles.</p>\n"
    << "<p class=\"note\">Closed form to refined: " << Num(m.hand_eye_closed_to_refined_deg, 3) << " deg, "
    << Num(m.hand_eye_closed_to_refined_mm, 2) << " mm.";
  if (truth)
    h << " Refined to truth: " << Num(m.hand_eye_error_deg, 4) << " deg, " << Num(m.hand_eye_error_mm, 3) << " mm.";
  h << "</p>\n</div>\n</div>\n</div>\n";
}

void Intrinsics(const HtmlPage& p, std::ostringstream& h) {
  const ReportModel& m = *p.model;
  const bool truth = p.input->truth != nullptr;
  h << "<div class=\"card\" id=\"intrinsics\">\n<h3>Camera (eqs. 1-5)</h3>\n<table>\n<tr><th class=\"l\">quantity</th>"
    << "<th class=\"refined\">refined</th><th>&sigma;</th><th class=\"closed\">closed form</th>"
    << (truth ? "<th class=\"truth\">truth</th>" : "") << "</tr>\n";
  for (const Quantity& q : m.intrinsics) {
    h << "<tr title=\"" << E(q.note) << "\"><td class=\"l\">" << E(q.name) << (q.unit.empty() ? "" : " (" + E(q.unit) + ")")
      << "</td><td>" << Num(q.refined, q.digits) << "</td><td>"
      << (q.note.rfind("derived", 0) == 0 ? "<span class=\"na\">derived</span>" : SigmaCell(q.sigma, std::max(q.digits, SigmaDigits(q.sigma)), q.free))
      << "</td><td>" << Num(q.closed, q.digits) << "</td>" << (truth ? "<td>" + Num(q.truth, q.digits) + "</td>" : "")
      << "</tr>\n";
  }
  h << "</table>\n<p class=\"note\">Image " << m.image_width << " &times; " << m.image_height << " px.</p>\n</div>\n";
}

void Reprojection(const HtmlPage& p, std::ostringstream& h) {
  const ReportInput& in = *p.input;
  const ReportModel& m = *p.model;
  const RefineSummary& s = in.refined->summary;
  const auto& info = in.refined->observability.information;
  h << "<div class=\"card\" id=\"reprojection\">\n<h3>Reprojection and solve</h3>\n<table>\n"
    << "<tr><td class=\"l\">refined RMS</td><td><b>" << Num(s.reprojection_rms_px, 3) << " px</b> ("
    << Num(s.reprojection_rms_px / m.sigma_px, 2) << " &times; sigma_px)</td></tr>\n"
    << "<tr><td class=\"l\">closed form RMS</td><td>" << Num(in.closed_rms_px, 3) << " px</td></tr>\n"
    << "<tr><td class=\"l\">closed form</td><td>" << E(in.closed_method) << "</td></tr>\n"
    << "<tr><td class=\"l\">features</td><td>" << m.num_features << " (" << m.num_outliers << " outliers)</td></tr>\n"
    << "<tr><td class=\"l\">median image RMS</td><td>" << Num(m.image_rms_median_px, 3) << " px</td></tr>\n"
    << "<tr><td class=\"l\">refinement</td><td>from seed <code>" << E(in.refined->seed) << "</code>, " << s.iterations
    << " iterations, " << Num(s.solve_seconds, 2) << " s</td></tr>\n"
    << "<tr><td class=\"l\">termination</td><td style=\"white-space:normal;max-width:24em;text-align:left\">"
    << E(s.termination) << "</td></tr>\n"
    << "<tr><td class=\"l\">Jacobian</td><td>rank " << info.rank << " of " << info.num_columns << ", condition "
    << Num(info.condition, 1) << "</td></tr>\n</table>\n</div>\n";
}

void Stations(const HtmlPage& p, std::ostringstream& h) {
  const ReportModel& m = *p.model;
  const bool truth = p.input->truth != nullptr;
  const bool cov = m.stations.empty() || m.stations.front().free;
  h << "<h3 id=\"stations\">Stations: <code>" << E(m.station_name) << "</code></h3>\n<div class=\"wide\">\n<table>\n<tr>"
    << "<th>station</th><th>images</th>";
  if (m.planar) {
    h << "<th class=\"refined\">x (m)</th><th class=\"refined\">y (m)</th><th class=\"refined\">&theta; (deg)</th>"
      << "<th>&sigma;x (mm)</th><th>&sigma;y (mm)</th><th>&sigma;&theta; (deg)</th>"
      << "<th class=\"closed\">closed form x, y (m), &theta; (deg)</th>";
  } else {
    h << "<th class=\"refined\">x, y, z (m)</th><th class=\"refined\">roll, pitch, yaw (deg)</th>"
      << "<th>&sigma; x, y, z (mm)</th><th>&sigma; rotation about world x, y, z (deg)</th>"
      << "<th class=\"closed\">closed form x, y, z (m)</th>";
  }
  h << "<th>closed form to refined</th>";
  if (truth) h << "<th class=\"truth\">refined to truth</th><th>error / &sigma;</th><th class=\"truth\">closed form to truth</th>";
  h << "</tr>\n";
  for (const StationReadout& st : m.stations) {
    h << "<tr><td>" << st.index << "</td><td>" << st.observations << "</td>";
    if (st.planar) {
      h << "<td>" << Num(st.position_m.x(), 4) << "</td><td>" << Num(st.position_m.y(), 4) << "</td><td>"
        << Num(st.angles_deg.z(), 3) << "</td>";
      for (double v : {st.sigma_position_mm.x(), st.sigma_position_mm.y()})
        h << "<td>" << SigmaCell(v, SigmaDigits(v), cov) << "</td>";
      h << "<td>" << SigmaCell(st.sigma_rotation_deg.z(), SigmaDigits(st.sigma_rotation_deg.z()), cov) << "</td>"
        << "<td>" << Num(st.closed_position_m.x(), 3) << ", " << Num(st.closed_position_m.y(), 3) << ", "
        << Num(st.closed_angles_deg.z(), 2) << "</td>";
    } else {
      const auto three = [](const Eigen::Vector3d& v, int digits) {
        return Num(v.x(), digits) + ", " + Num(v.y(), digits) + ", " + Num(v.z(), digits);
      };
      const auto sigmas = [&](const Eigen::Vector3d& v) {
        if (!v.allFinite()) return SigmaCell(kNaN, 0, cov);
        return "&plusmn;&thinsp;" + Num(v.x(), SigmaDigits(v.x())) + ", " + Num(v.y(), SigmaDigits(v.y())) + ", " +
               Num(v.z(), SigmaDigits(v.z()));
      };
      h << "<td>" << three(st.position_m, 4) << "</td><td>" << three(st.angles_deg, 3) << "</td><td>"
        << sigmas(st.sigma_position_mm) << "</td><td>" << sigmas(st.sigma_rotation_deg) << "</td><td>"
        << three(st.closed_position_m, 3) << "</td>";
    }
    h << "<td>" << Num(st.closed_to_refined_m, 4) << " m, " << Num(st.closed_to_refined_deg, 3) << " deg</td>";
    if (truth) {
      h << "<td>" << Num(st.refined_error_m, 4) << " m, " << Num(st.refined_error_deg, 3) << " deg</td><td>"
        << Num(st.refined_error_m / st.position_sigma_m, 1) << "</td><td>" << Num(st.closed_error_m, 4) << " m, "
        << Num(st.closed_error_deg, 3) << " deg</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n</div>\n<p class=\"note\">"
    << (m.planar ? "Planar bases: x, y on the floor and the heading &theta; about z."
                 : "Spatial bases: the full pose; roll, pitch, yaw as for the hand-eye; the rotation's &sigma; is "
                   "about the world axes.")
    << " Distances between two poses: " << (m.planar ? "horizontal" : "3-D")
    << "; angles: " << (m.planar ? "heading difference" : "the rotation angle between them") << ".</p>\n";
  // Eye-to-hand: the station is the hand in the target's frame; what a user
  // mounts and compares is its inverse, the target on the hand.
  if (m.eye_to_hand && !m.planar) {
    h << "<p>Eye-to-hand: the target on the hand, <code>hand_from_target</code> (the inverse of "
         "<code>landmark_from_hand</code> above):</p>\n<ul>\n";
    for (const StationReadout& st : m.stations) {
      const Rigid3d hand_from_target = st.refined.Inverse();
      const Eigen::Vector3d t = 1e3 * hand_from_target.translation;
      const Eigen::Vector3d rpy = RollPitchYawDeg(hand_from_target.RotationMatrix());
      h << "<li>station " << st.index << ": translation " << Num(t.x(), 4) << ", " << Num(t.y(), 4) << ", "
        << Num(t.z(), 4) << " mm; roll, pitch, yaw " << Num(rpy.x(), 4) << ", " << Num(rpy.y(), 4) << ", "
        << Num(rpy.z(), 4) << " deg</li>\n";
    }
    h << "</ul>\n";
  }
}

void Figures(const HtmlPage& p, std::ostringstream& h) {
  if (p.figures.empty()) {
    h << "<h2 id=\"pictures\">Pictures</h2>\n<p>No figure was drawn (see the warnings below).</p>\n";
    return;
  }
  h << "<h2 id=\"pictures\">Pictures</h2>\n<div class=\"figures\">\n";
  for (const FigureSpec& f : p.figures) {
    h << "<figure id=\"" << E(f.file) << "\"><a href=\"" << E(f.file) << "\"><img src=\"" << E(f.file) << "\" alt=\""
      << E(f.title) << "\" width=\"" << f.width << "\" height=\"" << f.height << "\"></a>\n<figcaption>" << E(f.caption)
      << "</figcaption></figure>\n";
  }
  h << "</div>\n";
}

void Images(const HtmlPage& p, std::ostringstream& h) {
  const ReportModel& m = *p.model;
  h << "<h2 id=\"images\">Images</h2>\n";
  std::vector<const ImageResidual*> flagged;
  for (const ImageResidual& i : m.images)
    if (i.flagged) flagged.push_back(&i);
  std::sort(flagged.begin(), flagged.end(), [](const ImageResidual* a, const ImageResidual* b) {
    return (std::isfinite(a->rms_px) ? a->rms_px : 0.0) > (std::isfinite(b->rms_px) ? b->rms_px : 0.0);
  });
  if (flagged.empty()) {
    h << "<p>No image stands out: every image's RMS is within " << Num(m.image_flag_threshold_px, 3)
      << " px and no feature is an outlier.</p>\n";
  } else {
    h << "<p>" << flagged.size() << " of " << m.images.size() << " images stand out (RMS above "
      << Num(m.image_flag_threshold_px, 3) << " px, that is above " << Num(p.input->report.image_rms_over_median, 1)
      << " times the median image and " << Num(p.input->report.image_rms_over_sigma, 1)
      << " sigma_px, or an outlier feature), worst first:</p>\n<div class=\"wide\">\n<table>\n<tr><th>#</th><th>station</th>"
      << "<th class=\"l\">image</th><th>RMS (px)</th><th>max |residual| (px)</th><th>outliers</th><th class=\"l\">why</th></tr>\n";
    for (const ImageResidual* i : flagged) {
      h << "<tr class=\"flagged\"><td><a href=\"#obs" << i->observation << "\">" << i->observation << "</a></td><td>"
        << i->station << "</td><td class=\"l\">" << E(i->image) << "</td><td>" << Num(i->rms_px, 3) << "</td><td>"
        << Num(i->max_px, 3) << "</td><td>" << i->outliers << "</td><td class=\"l\">" << E(i->why) << "</td></tr>\n";
    }
    h << "</table>\n</div>\n";
  }
  if (!p.input->left_out.empty()) {
    h << "<p>" << p.input->left_out.size() << " image" << (p.input->left_out.size() == 1 ? "" : "s")
      << " left out before the calibration, each with why (the observation numbers below count only the images "
         "used):</p>\n<ul>\n";
    for (const std::string& l : p.input->left_out) h << "<li>" << E(l) << "</li>\n";
    h << "</ul>\n";
  }
  if (p.overlays.empty()) return;
  h << "<p>Each image with the detected features in <b style=\"color:#0a0\">green</b>, the refined model in "
       "<b style=\"color:#d22\">red</b> and the residuals magnified " << m.vector_scale
    << " times in <b style=\"color:#b8860b\">yellow</b> (scale bar in the strip below each); the insets magnify the "
       "worst feature and a small landmark. Images that stand out come first, framed in red. Click for full size.</p>\n"
    << "<div class=\"gallery\">\n";
  std::vector<std::pair<int, std::string>> order = p.overlays;
  std::stable_sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
    const ImageResidual &ia = m.images[a.first], &ib = m.images[b.first];
    if (ia.flagged != ib.flagged) return ia.flagged;
    if (ia.flagged) return (std::isfinite(ia.rms_px) ? ia.rms_px : 0.0) > (std::isfinite(ib.rms_px) ? ib.rms_px : 0.0);
    return a.first < b.first;
  });
  for (const auto& [obs, file] : order) {
    const ImageResidual& i = m.images[obs];
    h << "<figure id=\"obs" << obs << "\"" << (i.flagged ? " class=\"flagged\"" : "") << "><a href=\"" << E(file)
      << "\"><img src=\"" << E(file) << "\" alt=\"observation " << obs << " overlay\"></a>\n<figcaption>#" << obs
      << " &middot; station " << i.station << " &middot; RMS " << Num(i.rms_px, 3) << " px"
      << (i.flagged ? " &middot; <b>" + E(i.why) + "</b>" : "") << "</figcaption></figure>\n";
  }
  h << "</div>\n";
}

void Details(const HtmlPage& p, std::ostringstream& h) {
  const ReportInput& in = *p.input;
  const ReportModel& m = *p.model;
  const RefineResult& r = *in.refined;
  h << "<h2 id=\"details\">Details</h2>\n<div class=\"cards\">\n";
  h << "<div class=\"card\"><h3>&sigma; of every free parameter</h3>\n";
  if (m.sigmas.empty()) {
    h << "<p>" << E(r.summary.covariance_message.empty() ? "No covariance." : r.summary.covariance_message) << "</p>\n";
  } else {
    h << "<table>\n<tr><th class=\"l\">parameter</th><th>&sigma;</th><th class=\"l\">unit</th></tr>\n";
    for (const auto& [name, sigma] : m.sigmas)
      h << "<tr><td class=\"l\"><code>" << E(name) << "</code></td><td>" << Num(sigma.value, SigmaDigits(sigma.value) + 1)
        << "</td><td class=\"l\">" << E(sigma.unit) << "</td></tr>\n";
    h << "</table>\n<p class=\"note\">Rotation columns: a small rotation about the named frame's axes (deg).</p>\n";
  }
  h << "</div>\n<div class=\"card\"><h3>Seeds of the refinement</h3>\n<table>\n<tr><th class=\"l\">seed</th><th>cost</th></tr>\n";
  for (const auto& [name, cost] : r.seed_costs)
    h << "<tr><td class=\"l\"><code>" << E(name) << "</code>" << (name == r.seed ? " (used)" : "") << "</td><td>"
      << Num(cost, 3) << "</td></tr>\n";
  h << "</table>\n";
  for (const std::string& s : r.rejected_seeds) h << "<p class=\"note\">rejected: " << E(s) << "</p>\n";
  if (!r.fixed_by_observability.empty()) {
    h << "<p class=\"note\">fixed as unobservable:";
    for (RefineParameter q : r.fixed_by_observability) h << " <code>" << E(RefineParameterName(q)) << "</code>";
    h << "</p>\n";
  }
  h << "</div>\n";
  if (!m.warnings.empty() || !p.warnings.empty() || !m.residual_message.empty()) {
    h << "<div class=\"card\"><h3>Warnings</h3>\n<ul>\n";
    for (const std::string& w : m.warnings) h << "<li>" << E(w) << "</li>\n";
    if (!m.residual_message.empty()) h << "<li>" << E(m.residual_message) << "</li>\n";
    for (const std::string& w : p.warnings) h << "<li>" << E(w) << "</li>\n";
    h << "</ul>\n</div>\n";
  }
  h << "<div class=\"card\"><h3>Files</h3>\n<ul>\n";
  for (const std::string& f : p.files) h << "<li><a href=\"" << E(f) << "\">" << E(f) << "</a></li>\n";
  h << "</ul>\n<p class=\"note\"><code>cameras.ply</code> holds the 3-D scene's segments for any viewer (MeshLab, "
       "CloudCompare).</p>\n</div>\n</div>\n";
}

}  // namespace

std::string HtmlEscape(const std::string& raw) {
  // The page is UTF-8 (its meta charset): bytes that are not, '?'.
  const std::string s = ValidUtf8(raw);
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') break;
        out += c;
    }
  }
  return out;
}

std::string ReportHtml(const HtmlPage& p) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>Calibration report: " << E(p.model->name) << "</title>\n<style>" << kStyle << "</style>\n</head>\n"
    << "<body>\n<main>\n";
  Header(p, h);
  VerdictSection(*p.model, h);
  h << "<h2 id=\"answer\">The answer</h2>\n<div class=\"cards\">\n";
  HandEye(p, h);
  Intrinsics(p, h);
  Reprojection(p, h);
  h << "</div>\n";
  Stations(p, h);
  Figures(p, h);
  Images(p, h);
  Details(p, h);
  h << "</main>\n</body>\n</html>\n";
  return h.str();
}

}  // namespace activecal::report
