#include "estimation/report/report_figures.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace activecal::report {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The oblique view: elevation (gnuplot's rot_x; 90 looks straight down) and
// how far the line of sight turns away from the landmark-to-cameras
// direction, so that both their spread and their distance show.
constexpr double kObliqueRotX = 62.0;
constexpr double kObliqueAcrossDeg = 55.0;
// The share of the plot area the fitted 3-D view fills (tick labels need the rest).
constexpr double kObliqueFill = 0.8;
// Pixel budget: the longer side of a plot area, the key column, margins.
constexpr int kSceneSide = 760;
constexpr int kLeft = 100, kBottom = 68, kTop = 44;
constexpr int kObliqueLeft = 120;  // the x axis label leans out to the left
// Flagged images labelled in the RMS chart.
constexpr int kBarLabels = 30;

std::string Q(const std::string& s) { return GnuplotQuote(s); }
std::string N(double v) { return GnuplotNumber(v); }

std::string Fixed(double v, int digits) { return FormatFixed(v, digits); }

// A short form of a 1-2-5 value ("0.05", "200").
std::string Short(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Builds one plot command: every element named in the legend.
class PlotCommand {
 public:
  PlotCommand(std::string verb, FigureSpec* spec) : verb_(std::move(verb)), spec_(spec) {}
  void Add(const std::string& element, const std::string& legend) {
    parts_.push_back(element + " title " + Q(legend));
    spec_->legend.push_back(legend);
  }
  void AddUnlabelled(const std::string& element) { parts_.push_back(element + " notitle"); }
  std::string str() const {
    if (parts_.empty()) return "";
    std::string out = verb_ + " ";
    for (size_t i = 0; i < parts_.size(); ++i) out += (i ? ", \\\n  " : "") + parts_[i];
    return out + "\n";
  }
  bool empty() const { return parts_.empty(); }

 private:
  std::string verb_;
  FigureSpec* spec_;
  std::vector<std::string> parts_;
};

// Tick step for at most about `count` ticks over `range`: the 1-2-5 value
// at or above range / count.
double TickStep(double range, double count) {
  const double raw = std::max(range, 1e-9) / count, down = RoundDown125(raw);
  if (down >= raw * (1 - 1e-9)) return down;
  const double p = std::pow(10.0, std::floor(std::log10(down)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string Margins(int left, int right, int bottom, int top, int width, int height) {
  std::ostringstream gp;
  gp << "set lmargin at screen " << N(double(left) / width) << "\nset rmargin at screen "
     << N(double(width - right) / width) << "\nset bmargin at screen " << N(double(bottom) / height)
     << "\nset tmargin at screen " << N(double(height - top) / height) << "\n";
  return gp.str();
}

int KeyWidth(const std::vector<std::string>& entries);

// A 2-D figure's frame: the plot area wp x hp inside the tick labels'
// margins and the title, the key to its right as wide as its longest entry.
void Layout2d(FigureSpec* f, int wp, int hp, const std::string& body) {
  const int key = KeyWidth(f->legend);
  f->width = kLeft + wp + key;
  f->height = kBottom + hp + kTop;
  std::ostringstream gp;
  gp << Margins(kLeft, key, kBottom, kTop, f->width, f->height) << "set key at screen "
     << N(double(kLeft + wp + 12) / f->width) << ", " << N(double(f->height - kTop) / f->height)
     << " left top Left reverse box opaque samplen 2 height 0.6\n"
     << body;
  f->commands = gp.str();
}

// gnuplot's 3-D view (graph3d.c): row vectors times Rz(rot_z) then Rx(rot_x);
// the screen's x and y are the first two components.
Eigen::Vector2d ProjectView(const Eigen::Vector3d& p, double rot_x_deg, double rot_z_deg) {
  const double z = rot_z_deg * kPi / 180, x = rot_x_deg * kPi / 180;
  const double x1 = p.x() * std::cos(z) + p.y() * std::sin(z), y1 = -p.x() * std::sin(z) + p.y() * std::cos(z);
  return Eigen::Vector2d(x1, y1 * std::cos(x) + p.z() * std::sin(x));
}

// The scene's layers as data blocks and plot elements, in 3-D (splot) or
// projected on the floor (plot).
void SceneElements(const Scene& s, bool three_d, std::ostringstream& gp, PlotCommand* plot) {
  for (size_t i = 0; i < s.layers.size(); ++i) {
    const SceneLayer& l = s.layers[i];
    const std::string style = " lw " + N(l.line_width) + " lc rgb " + Q(l.colour) + (l.dashed ? " dt 2" : "");
    if (!l.lines.empty()) {
      gp << "$L" << i << " << EOD\n";
      for (const Segment3& g : l.lines) {
        const Eigen::Vector3d d = g.b - g.a;
        gp << N(g.a.x()) << ' ' << N(g.a.y()) << ' ' << (three_d ? N(g.a.z()) + " " : "") << N(d.x()) << ' '
           << N(d.y()) << (three_d ? " " + N(d.z()) : "") << '\n';
      }
      gp << "EOD\n";
      plot->Add("$L" + std::to_string(i) + (three_d ? " using 1:2:3:4:5:6" : " using 1:2:3:4") +
                    " with vectors nohead" + style,
                l.legend);
    }
    if (!l.points.empty()) {
      gp << "$P" << i << " << EOD\n";
      for (const Eigen::Vector3d& p : l.points)
        gp << N(p.x()) << ' ' << N(p.y()) << (three_d ? " " + N(p.z()) : "") << '\n';
      gp << "EOD\n";
      const std::string element = "$P" + std::to_string(i) + (three_d ? " using 1:2:3" : " using 1:2") +
                                  " with points pt 1 ps 1.2 lw 1.5 lc rgb " + Q(l.colour);
      if (l.lines.empty()) {
        plot->Add(element, l.legend);
      } else {
        plot->AddUnlabelled(element);  // the layer's line entry names it
      }
    }
  }
  for (const auto& [text, at] : s.labels) {
    gp << "set label " << Q(text) << " at " << N(at.x()) << "," << N(at.y()) << (three_d ? "," + N(at.z()) : "")
       << " center tc rgb '#555555' font 'Sans,12'\n";
  }
}

// The key column: as wide as gnuplot sizes the key's box, which it does
// from the byte count, not the glyphs: 9 px a byte for Sans 11 in pngcairo
// (GPVAL_TERM_HCHAR) plus 43 px for the sample and padding (measured on
// gnuplot 5.4), beside the key's offset from the plot and a margin.
int KeyWidth(const std::vector<std::string>& entries) {
  size_t longest = 0;
  for (const std::string& e : entries) longest = std::max(longest, e.size());
  return std::max(200, 9 * static_cast<int>(longest) + 43 + 12 + 16);
}

int KeyWidth(const Scene& s) {
  std::vector<std::string> entries;
  for (const SceneLayer& l : s.layers) entries.push_back(l.legend);
  return KeyWidth(entries);
}

std::string SceneCaption(const Scene& s) {
  std::string c = "Blue: refined, orange: closed form, green: ground truth (when known); black: the landmark.";
  if (s.ellipse_magnification > 1.0)
    c += " The 3-sigma position ellipses are magnified " + Short(s.ellipse_magnification) + " times to be seen.";
  if (s.closed_outside > 0)
    c += " " + std::to_string(s.closed_outside) + " closed-form station or camera positions lie outside the frame.";
  return c;
}

// The direction the oblique view looks along: across the line from the
// landmark to the stations and cameras.
double ObliqueRotZ(const Scene& s) {
  Eigen::Vector3d landmark = Eigen::Vector3d::Zero(), rest = Eigen::Vector3d::Zero();
  int nl = 0, nr = 0;
  for (const SceneLayer& l : s.layers) {
    const bool is_landmark = l.legend == "landmark";
    if (l.legend.rfind("refined", 0) != 0 && !is_landmark) continue;
    for (const Segment3& g : l.lines) {
      (is_landmark ? landmark : rest) += g.a;
      (is_landmark ? nl : nr) += 1;
    }
  }
  if (nl == 0 || nr == 0) return 30.0;
  Eigen::Vector2d a = (rest / nr - landmark / nl).head<2>();
  if (a.norm() < 1e-3 * std::max(1.0, s.frame.diagonal().norm())) return 30.0;
  a.normalize();
  // The line of sight d = (-sin rot_z, cos rot_z) at kObliqueAcrossDeg from a.
  const double t = kObliqueAcrossDeg * kPi / 180;
  const Eigen::Vector2d d(a.x() * std::cos(t) - a.y() * std::sin(t), a.x() * std::sin(t) + a.y() * std::cos(t));
  return std::atan2(-d.x(), d.y()) * 180 / kPi;
}

FigureSpec SceneOblique(const Scene& s) {
  FigureSpec f;
  f.file = "scene_oblique.png";
  f.title = "landmark, stations and cameras (oblique view, equal axes)";
  f.x_label = "world x (m)";
  f.y_label = "world y (m)";
  f.z_label = "world z (m)";
  f.caption = "The scene in 3-D: each station's base (triangle along its x axis) and every camera pose as a "
              "pyramid. " + SceneCaption(s);
  const Eigen::Vector3d c = s.frame.center();
  const Eigen::Vector3d half =
      (0.5 * s.frame.sizes() * 1.08).cwiseMax(Eigen::Vector3d::Constant(0.02 * s.frame.diagonal().norm() + 1e-3));
  const double r = half.maxCoeff();
  double rot_z = ObliqueRotZ(s);
  if (rot_z < 0) rot_z += 360.0;
  // The box's projected half-extent in gnuplot's normalised units (the
  // largest range spans [-1, 1] under `set view equal xyz`).
  double px = 0, py = 0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner((k & 1 ? 1 : -1) * half.x() / r, (k & 2 ? 1 : -1) * half.y() / r,
                                 (k & 4 ? 1 : -1) * half.z() / r);
    const Eigen::Vector2d p = ProjectView(corner, kObliqueRotX, rot_z);
    px = std::max(px, std::abs(p.x()));
    py = std::max(py, std::abs(p.y()));
  }
  const double aspect = std::clamp(px / std::max(py, 1e-6), 0.7, 1.8);
  const int wp = aspect >= 1 ? kSceneSide : static_cast<int>(kSceneSide * aspect);
  const int hp = aspect >= 1 ? static_cast<int>(kSceneSide / aspect) : kSceneSide;
  const int key = KeyWidth(s);
  f.width = kObliqueLeft + wp + key;
  f.height = kBottom + hp + kTop;
  // gnuplot maps the normalised cube through `set view`'s scale times
  // min(2/7 w - 8, 2/7 h - 21.6) pixels per unit for a plot area of w x h
  // with zero margins (measured on gnuplot 5.4's pngcairo; screen margins
  // would ignore the scale). The area sits between the tick labels' margins
  // and the key.
  const double unit = std::min(2.0 / 7.0 * wp - 8.0, 2.0 / 7.0 * hp - 21.6);
  const double scale = kObliqueFill * std::min(wp / (2 * px * unit), hp / (2 * py * unit));
  std::ostringstream gp;
  gp << "set margins 0,0,0,0\nset size " << N(double(wp) / f.width) << "," << N(double(hp) / f.height)
     << "\nset origin " << N(double(kObliqueLeft) / f.width) << "," << N(double(kBottom) / f.height)
     << "\nset view equal xyz\nset view " << N(kObliqueRotX) << ", " << N(rot_z) << ", " << N(scale)
     << "\nset xyplane relative 0\n";
  for (int k = 0; k < 3; ++k) {
    const char axis = "xyz"[k];
    gp << "set " << axis << "range [" << N(c[k] - half[k]) << ":" << N(c[k] + half[k]) << "]\n"
       << "set " << axis << "tics " << N(TickStep(2 * half[k], k == 2 ? 3 : 6)) << " out nomirror\n";
  }
  // Axis labels along their axes, next to the tick labels.
  gp << "set xlabel rotate parallel offset 0,-0.5\nset ylabel rotate parallel offset 0,-0.5\n";
  gp << "set grid x y z\nset border 4095 lc rgb '#999999'\n"
     << "set key at screen " << N(double(kObliqueLeft + wp + 8) / f.width) << ", " << N(double(f.height - kTop) / f.height)
     << " left top Left reverse box opaque samplen 2 height 0.6\n";
  PlotCommand plot("splot", &f);
  SceneElements(s, true, gp, &plot);
  gp << plot.str();
  f.commands = gp.str();
  return f;
}

FigureSpec SceneTop(const Scene& s) {
  FigureSpec f;
  f.file = "scene_top.png";
  f.title = "landmark, stations and cameras from above (equal axes)";
  f.x_label = "world x (m)";
  f.y_label = "world y (m)";
  f.caption = "The floor plan: where each station stood and where its cameras were. " + SceneCaption(s);
  const Eigen::Vector2d c = s.frame.center().head<2>();
  Eigen::Vector2d half = (0.5 * s.frame.sizes().head<2>() * 1.1)
                             .cwiseMax(Eigen::Vector2d::Constant(0.03 * s.frame.diagonal().norm() + 1e-3));
  // The plot area takes the data's aspect, within limits; beyond them the
  // shorter range grows, so no area is left blank.
  const double aspect = half.x() / half.y(), clamped = std::clamp(aspect, 0.6, 2.2);
  if (aspect < clamped) half.x() = half.y() * clamped;
  if (aspect > clamped) half.y() = half.x() / clamped;
  const int wp = clamped >= 1 ? kSceneSide : static_cast<int>(kSceneSide * clamped);
  const int hp = clamped >= 1 ? static_cast<int>(kSceneSide / clamped) : kSceneSide;
  std::ostringstream gp;
  gp << "set size ratio -1\n";
  for (int k = 0; k < 2; ++k) {
    const char axis = "xy"[k];
    gp << "set " << axis << "range [" << N(c[k] - half[k]) << ":" << N(c[k] + half[k]) << "]\n"
       << "set " << axis << "tics " << N(TickStep(2 * half[k], 6)) << " out nomirror\n";
  }
  gp << "set grid\n";
  PlotCommand plot("plot", &f);
  Scene floor = s;
  floor.labels.erase(std::remove_if(floor.labels.begin(), floor.labels.end(),
                                    [](const auto& l) { return l.first == "z"; }),
                     floor.labels.end());
  SceneElements(floor, false, gp, &plot);
  gp << plot.str();
  Layout2d(&f, wp, hp, gp.str());
  return f;
}

FigureSpec ResidualVectors(const ReportModel& m) {
  FigureSpec f;
  f.file = "residual_vectors.png";
  const double k = m.vector_scale;
  f.title = "residuals over the image, magnified x" + Short(k) + " (" + std::to_string(m.num_features) +
            " features, " + std::to_string(m.images.size()) + " images)";
  f.x_label = "u (px)";
  f.y_label = "v (px)";
  f.caption = "Every feature's residual (from the detection to the refined model) drawn " + Short(k) +
              " times its length at the detection, all images in one frame. Vectors that turn together "
              "across the image point at a model error (distortion, principal point); long red ones at the images "
              "listed below.";
  const double w = m.image_width > 0 ? m.image_width : 640, h = m.image_height > 0 ? m.image_height : 480;
  const double aspect = w / h;
  const int wp = aspect >= 1 ? 820 : static_cast<int>(820 * aspect);
  const int hp = aspect >= 1 ? static_cast<int>(820 / aspect) : 820;
  std::ostringstream gp;
  gp << "set size ratio -1\n"
     << "set xrange [-0.5:" << N(w - 0.5) << "]\nset yrange [" << N(h - 0.5) << ":-0.5]\n"
     << "set xtics " << N(TickStep(w, 8)) << " out nomirror\nset ytics " << N(TickStep(h, 8)) << " out nomirror\n"
     << "set grid\n";
  std::ostringstream normal, flagged;
  int n_normal = 0, n_flagged = 0;
  for (const FeatureResidual& fr : m.features) {
    const bool bad = m.images[fr.observation].flagged;
    for (const ResidualVector& v : fr.vectors) {
      (bad ? flagged : normal) << N(v.at.x()) << ' ' << N(v.at.y()) << ' ' << N(k * v.offset.x()) << ' '
                               << N(k * v.offset.y()) << '\n';
      (bad ? n_flagged : n_normal) += 1;
    }
  }
  PlotCommand plot("plot", &f);
  const std::string head = " with vectors head size screen 0.005,25 filled lw 1 lc rgb ";
  if (n_normal > 0) {
    gp << "$N << EOD\n" << normal.str() << "EOD\n";
    plot.Add("$N using 1:2:3:4" + head + Q(kRefinedColour), "residual x" + Short(k) + ", images within the noise");
  }
  if (n_flagged > 0) {
    gp << "$F << EOD\n" << flagged.str() << "EOD\n";
    plot.Add("$F using 1:2:3:4" + head + Q(kFlaggedColour), "residual x" + Short(k) + ", images that stand out");
  }
  // The scale bar: a residual of `bar` px drawn at the same scale.
  const double bar = RoundDown125(0.12 * w / k);
  const double x0 = 0.04 * w, y0 = 0.95 * h;
  gp << "$B << EOD\n" << N(x0) << ' ' << N(y0) << ' ' << N(bar * k) << " 0\nEOD\n";
  gp << "set label " << Q(Short(bar) + " px") << " at " << N(x0 + 0.5 * bar * k) << "," << N(y0 - 0.02 * h)
     << " center front font 'Sans,11'\n";
  plot.Add("$B using 1:2:3:4 with vectors nohead lw 4 lc rgb '#000000'",
           "scale bar: a residual of " + Short(bar) + " px");
  gp << plot.str();
  Layout2d(&f, wp, hp, gp.str());
  return f;
}

FigureSpec ImageRms(const ReportModel& m) {
  FigureSpec f;
  f.file = "image_rms.png";
  int flagged = 0;
  double top = m.sigma_px;
  for (const ImageResidual& i : m.images) {
    flagged += i.flagged;
    if (std::isfinite(i.rms_px)) top = std::max(top, i.rms_px);
  }
  if (std::isfinite(m.image_flag_threshold_px)) top = std::max(top, m.image_flag_threshold_px);
  f.title = "reprojection RMS per image after refinement (" + std::to_string(m.images.size()) + " images, " +
            std::to_string(flagged) + " stand out)";
  f.x_label = "observation (index among those calibrated)";
  f.y_label = "RMS (px)";
  f.caption = "Each image's reprojection RMS. Red bars are the images that stand out (RMS above the dashed red "
              "line, or an outlier feature): check those first.";
  const int n = static_cast<int>(m.images.size());
  std::ostringstream gp, normal, bad;
  for (const ImageResidual& i : m.images) {
    if (!std::isfinite(i.rms_px)) continue;
    (i.flagged ? bad : normal) << i.observation << ' ' << N(i.rms_px) << '\n';
  }
  gp << "set xrange [-0.8:" << N(n - 0.2)
     << "]\nset yrange [0:" << N(1.18 * top) << "]\nset xtics " << N(std::max(1.0, TickStep(n, 15)))
     << " out nomirror\nset ytics out nomirror\nset grid y\nset style fill solid 0.8 noborder\nset boxwidth 0.8\n";
  int labels = 0;
  for (const ImageResidual& i : m.images) {
    if (!i.flagged || !std::isfinite(i.rms_px) || labels++ >= kBarLabels) continue;
    gp << "set label " << Q("#" + std::to_string(i.observation)) << " at " << i.observation << "," << N(i.rms_px)
       << " center offset 0,0.7 tc rgb " << Q(kFlaggedColour) << " font 'Sans,9'\n";
  }
  PlotCommand plot("plot", &f);
  if (!normal.str().empty()) {
    gp << "$N << EOD\n" << normal.str() << "EOD\n";
    plot.Add("$N using 1:2 with boxes lc rgb " + Q(kRefinedColour), "images within the noise");
  }
  if (!bad.str().empty()) {
    gp << "$F << EOD\n" << bad.str() << "EOD\n";
    plot.Add("$F using 1:2 with boxes lc rgb " + Q(kFlaggedColour), "images that stand out");
  }
  if (std::isfinite(m.image_flag_threshold_px))
    plot.Add(N(m.image_flag_threshold_px) + " with lines dt 2 lw 2 lc rgb " + Q(kFlaggedColour),
             "flag threshold " + Fixed(m.image_flag_threshold_px, 3) + " px");
  plot.Add(N(m.sigma_px) + " with lines dt 3 lw 2 lc rgb '#555555'", "sigma_px " + Fixed(m.sigma_px, 3) + " px");
  gp << plot.str();
  Layout2d(&f, std::clamp(24 * n, 700, 1100), 360, gp.str());
  return f;
}

FigureSpec Histogram(const std::string& kind, const std::vector<double>& values, double sigma_px) {
  FigureSpec f;
  f.file = "residuals_" + kind + ".png";
  f.x_label = "residual (px)";
  f.y_label = "count (components per bin)";
  double rms = 0.0, max_abs = 0.0;
  for (double v : values) {
    rms += v * v;
    max_abs = std::max(max_abs, std::abs(v));
  }
  rms = std::sqrt(rms / std::max<size_t>(1, values.size()));
  std::vector<double> abs_dev;
  for (double v : values) abs_dev.push_back(std::abs(v));
  std::nth_element(abs_dev.begin(), abs_dev.begin() + abs_dev.size() / 2, abs_dev.end());
  const double robust = 1.4826 * abs_dev[abs_dev.size() / 2];
  // Far outliers would squeeze the body into one bar: beyond 8 robust sigmas
  // the range stops at 6 and the rest is counted in the end bars.
  double half = std::max(max_abs, 1e-9) * 1.05;
  bool clipped = false;
  if (robust > 0.0 && max_abs > 8.0 * robust) {
    half = 6.0 * robust;
    clipped = true;
  }
  const int bins = std::clamp(static_cast<int>(std::sqrt(values.size())), 10, 60);
  const double width = 2.0 * half / bins;
  std::vector<int> counts(bins, 0);
  int outside = 0;
  for (double v : values) {
    outside += std::abs(v) > half;
    counts[std::clamp(static_cast<int>(std::floor((v + half) / width)), 0, bins - 1)]++;
  }
  const int peak = *std::max_element(counts.begin(), counts.end());
  const double n = static_cast<double>(values.size());
  const double normal_peak = sigma_px > 0 ? n * width / (sigma_px * std::sqrt(2 * kPi)) : 0.0;
  // The bars always fit; the curve may leave the frame only when it is far
  // above them (sigma_px much smaller than the residuals).
  const double top = 1.15 * std::max<double>(peak, std::min(normal_peak, 3.0 * peak));
  f.title = kind + " residuals after refinement: " + std::to_string(values.size()) + " components, RMS " +
            Fixed(rms, 3) + " px";
  if (clipped)
    f.title += "; " + std::to_string(outside) + " beyond +-" + Fixed(half, 3) + " px (up to " + Fixed(max_abs, 2) +
               " px) in the end bars";
  f.caption = "The " + kind + " residual components against the normal density of the assumed noise (sigma_px = " +
              Fixed(sigma_px, 3) + " px): a histogram much wider than the curve means the data are noisier than "
              "assumed or the model is off.";
  std::ostringstream gp;
  gp << "$H << EOD\n";
  for (int i = 0; i < bins; ++i) gp << N(-half + (i + 0.5) * width) << ' ' << counts[i] << '\n';
  gp << "EOD\n"
     << "set xrange [" << N(-half) << ":" << N(half)
     << "]\nset yrange [0:" << N(top) << "]\nset xtics out nomirror\nset ytics out nomirror\nset grid\n"
     << "set style fill solid 0.6 border -1\nset boxwidth " << N(width * 0.95) << "\nset samples 400\n"
     << "normal(x) = " << N(n * width) << " / (" << N(sigma_px) << " * sqrt(2 * pi)) * exp(-0.5 * (x / "
     << N(sigma_px) << ")**2)\n";
  PlotCommand plot("plot", &f);
  plot.Add("$H using 1:2 with boxes lc rgb " + Q(kRefinedColour), kind + " residual components");
  if (sigma_px > 0)
    plot.Add("normal(x) with lines lw 2 lc rgb '#000000'",
             "normal density, sigma_px = " + Fixed(sigma_px, 3) + " px (assumed noise)");
  gp << plot.str();
  Layout2d(&f, 700, 420, gp.str());
  return f;
}

// Closed form against refined per station, with the refined sigma and the
// truth's errors: distances (m) or angles (deg), log scale.
FigureSpec StationBars(const ReportModel& m, bool rotation) {
  FigureSpec f;
  f.file = rotation ? "stations_rotation.png" : "stations_position.png";
  const std::string what = rotation ? (m.planar ? "heading" : "rotation") : "position";
  const std::string unit = rotation ? "deg" : "m";
  f.title = "stations: closed form against refined, " + what;
  f.x_label = "station (index in the dataset)";
  f.y_label = (rotation ? (m.planar ? "heading difference" : "rotation angle") : std::string("distance")) + " (" +
              unit + ", log scale)";
  f.caption = "Per station, how far the closed form is from the refinement, beside the refinement's own 3-sigma" +
              std::string(m.stations.empty() || !m.stations.front().truth ? "" : " and both methods' errors against the "
                                                                              "ground truth") +
              ". A refined-to-truth bar above the 3-sigma bar means the sigma is too optimistic.";
  struct Series {
    std::string legend, colour, fill;
    std::vector<double> v;
  };
  std::vector<Series> series = {{"closed form to refined", kClosedColour, "solid 0.85", {}},
                                {"refined 3-sigma", kRefinedColour, "solid 0.85", {}},
                                {"refined to truth", kTruthColour, "solid 0.85", {}},
                                {"closed form to truth", kClosedColour, "pattern 4", {}}};
  for (const StationReadout& st : m.stations) {
    if (rotation) {
      const double sigma = st.planar ? st.sigma_rotation_deg.z() : st.sigma_rotation_deg.norm();
      series[0].v.push_back(st.closed_to_refined_deg);
      series[1].v.push_back(3.0 * sigma);
      series[2].v.push_back(st.refined_error_deg);
      series[3].v.push_back(st.closed_error_deg);
    } else {
      series[0].v.push_back(st.closed_to_refined_m);
      series[1].v.push_back(3.0 * st.position_sigma_m);
      series[2].v.push_back(st.refined_error_m);
      series[3].v.push_back(st.closed_error_m);
    }
  }
  double lo = 1e300, hi = 0.0;
  std::vector<Series> shown;
  for (Series& s : series) {
    bool any = false;
    for (double& v : s.v) {
      if (!(v > 0.0) || !std::isfinite(v)) {
        v = NAN;
        continue;
      }
      any = true;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (any) shown.push_back(s);
  }
  if (shown.empty()) {
    lo = 1e-3;
    hi = 1.0;
  }
  const int n = static_cast<int>(m.stations.size());
  const double group = 0.8, w = group / std::max<size_t>(1, shown.size());
  std::ostringstream gp;
  gp << "set logscale y\nset yrange ["
     << N(std::pow(10.0, std::floor(std::log10(lo)))) << ":" << N(std::pow(10.0, std::ceil(std::log10(hi)) + 0.3))
     << "]\nset xrange [-0.6:" << N(n - 0.4) << "]\nset xtics 1 out nomirror\nset ytics out nomirror\n"
     << "set format y '%g'\nset grid y\nset boxwidth " << N(w * 0.95) << "\n";
  PlotCommand plot("plot", &f);
  for (size_t j = 0; j < shown.size(); ++j) {
    gp << "$S" << j << " << EOD\n";
    for (int k = 0; k < n; ++k) gp << N(k - group / 2 + (j + 0.5) * w) << ' ' << N(shown[j].v[k]) << '\n';
    gp << "EOD\n";
    plot.Add("$S" + std::to_string(j) + " using 1:2 with boxes fs " + shown[j].fill + " border lc rgb " +
                 Q(shown[j].colour) + " lc rgb " + Q(shown[j].colour),
             shown[j].legend + " (" + unit + ")");
  }
  gp << plot.str();
  Layout2d(&f, std::clamp(120 * n, 560, 1100), 360, gp.str());
  return f;
}

}  // namespace

std::vector<FigureSpec> ReportFigures(const ReportModel& m, const Scene& scene) {
  std::vector<FigureSpec> out = {SceneOblique(scene), SceneTop(scene)};
  if (m.num_features > 0) {
    out.push_back(ResidualVectors(m));
    out.push_back(ImageRms(m));
  }
  for (const auto& [kind, values] : m.residuals_by_kind)
    if (!values.empty()) out.push_back(Histogram(kind, values, kind == "conic" ? m.conic_sigma_px : m.sigma_px));
  if (!m.stations.empty()) {
    out.push_back(StationBars(m, false));
    out.push_back(StationBars(m, true));
  }
  return out;
}

}  // namespace activecal::report
