#include "apps/common/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <glog/logging.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/common/plot.h"
#include "estimation/dataset/dataset_io.h"

namespace activecal::app {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// world_from_camera of observation i under an estimate: eq. 6-8's chain.
Rigid3d WorldFromCamera(const Dataset& d, const CalibrationEstimate& e, const Observation& o) {
  const Eigen::VectorXd* offsets = e.joint_offsets.size() > 0 ? &e.joint_offsets : nullptr;
  return e.world_from_base[o.station] * ObservationBaseFromHand(d.robot.model, o, offsets) * e.hand_from_camera;
}

Camera EstimateCamera(const Dataset& d, const CalibrationEstimate& e) {
  Camera c = e.camera;
  c.width = d.camera.width;
  c.height = d.camera.height;
  return c;
}

// --- The scene: line segments in world coordinates, by group --------------

struct Line3 {
  Eigen::Vector3d a, b;
};
struct Scene {
  std::vector<Line3> landmark, axes_x, axes_y, axes_z, stations, cameras;
  std::vector<Eigen::Vector3d> landmark_points;
};

// A camera as a pyramid: apex at the centre, base the image's corners
// unprojected to depth `size` (pinhole part of the model).
void AddPyramid(const Rigid3d& world_from_camera, const Camera& c, double size, std::vector<Line3>* out) {
  const double fx = c.scale_x * c.focal_length / c.pixel_pitch_x, fy = c.focal_length / c.pixel_pitch_y;
  const double w = c.width > 0 ? c.width : 2.0 * c.cx, h = c.height > 0 ? c.height : 2.0 * c.cy;
  const Eigen::Vector2d px[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  Eigen::Vector3d corner[4];
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d ray((px[i].x() - c.cx) / fx, (px[i].y() - c.cy) / fy, 1.0);
    corner[i] = world_from_camera * Eigen::Vector3d(size * ray);
  }
  const Eigen::Vector3d apex = world_from_camera.translation;
  for (int i = 0; i < 4; ++i) {
    out->push_back({apex, corner[i]});
    out->push_back({corner[i], corner[(i + 1) % 4]});
  }
  // A tick on the top edge tells up from down.
  out->push_back({0.5 * (corner[0] + corner[1]), 0.5 * (corner[0] + corner[1]) +
                                                    0.3 * (corner[0] - corner[3])});
}

Scene BuildScene(const Dataset& d, const CalibrationEstimate& e) {
  Scene s;
  const Rigid3d& wl = e.world_from_landmark;
  for (const auto& p : d.landmark.points) s.landmark_points.push_back(wl * p);
  for (const auto& [a, b] : d.landmark.segments) s.landmark.push_back({wl * d.landmark.points[a], wl * d.landmark.points[b]});
  for (const Circle3d& c : d.landmark.circles) {
    const Eigen::Vector3d n = c.normal.normalized();
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    for (int i = 0; i < 24; ++i) {
      const double t0 = 2 * kPi * i / 24, t1 = 2 * kPi * (i + 1) / 24;
      s.landmark.push_back({wl * (c.center + c.radius * (std::cos(t0) * u + std::sin(t0) * v)),
                            wl * (c.center + c.radius * (std::cos(t1) * u + std::sin(t1) * v))});
    }
  }
  for (const Sphere3d& sp : d.landmark.spheres) {
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Vector3d u = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
      u[axis] = 1.0;
      v[(axis + 1) % 3] = 1.0;
      for (int i = 0; i < 24; ++i) {
        const double t0 = 2 * kPi * i / 24, t1 = 2 * kPi * (i + 1) / 24;
        s.landmark.push_back({wl * (sp.center + sp.radius * (std::cos(t0) * u + std::sin(t0) * v)),
                              wl * (sp.center + sp.radius * (std::cos(t1) * u + std::sin(t1) * v))});
      }
    }
  }
  // Scene size sets the glyphs' size.
  Eigen::AlignedBox3d box;
  for (const auto& p : s.landmark_points) box.extend(p);
  for (const auto& b : e.world_from_base) box.extend(b.translation);
  const Camera cam = EstimateCamera(d, e);
  std::vector<Rigid3d> cameras;
  for (const Observation& o : d.observations) {
    if (o.station < 0 || o.station >= static_cast<int>(e.world_from_base.size())) continue;
    cameras.push_back(WorldFromCamera(d, e, o));
    box.extend(cameras.back().translation);
  }
  const double extent = box.isEmpty() ? 1.0 : std::max(0.2, box.diagonal().norm());
  const double axis = 0.08 * extent, glyph = 0.03 * extent;
  s.axes_x.push_back({Eigen::Vector3d::Zero(), Eigen::Vector3d(axis, 0, 0)});
  s.axes_y.push_back({Eigen::Vector3d::Zero(), Eigen::Vector3d(0, axis, 0)});
  s.axes_z.push_back({Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, axis)});
  for (const Rigid3d& b : e.world_from_base) {
    // The base as a triangle pointing along its x axis, and its z axis.
    const Eigen::Vector3d tip = b * Eigen::Vector3d(1.5 * glyph, 0, 0),
                          left = b * Eigen::Vector3d(-glyph, 0.8 * glyph, 0),
                          right = b * Eigen::Vector3d(-glyph, -0.8 * glyph, 0);
    s.stations.push_back({tip, left});
    s.stations.push_back({left, right});
    s.stations.push_back({right, tip});
    s.stations.push_back({b.translation, b * Eigen::Vector3d(0, 0, glyph)});
  }
  for (const Rigid3d& c : cameras) AddPyramid(c, cam, glyph, &s.cameras);
  return s;
}

// One data block of segments as "x y z dx dy dz" rows, drawn `with vectors
// nohead` (splot would mesh consecutive two-point scans drawn with lines).
void WriteLines(std::ostream& out, const std::vector<Line3>& lines) {
  for (const Line3& l : lines) {
    const Eigen::Vector3d d = l.b - l.a;
    out << l.a.x() << ' ' << l.a.y() << ' ' << l.a.z() << ' ' << d.x() << ' ' << d.y() << ' ' << d.z() << '\n';
  }
  if (lines.empty()) out << "nan nan nan nan nan nan\n";  // keeps the block indices
  out << "\n\n";
}

std::string SceneScript(const std::string& data, const std::string& png, const std::string& title,
                        const std::string& view) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1000,800 noenhanced font 'Sans,11'\n"
     << "set output " << GnuplotQuote(png) << "\n"
     << "set title " << GnuplotQuote(title) << "\n"
     << "set xlabel 'world x (m)'\nset ylabel 'world y (m)'\nset zlabel 'world z (m)' rotate parallel\n"
     << "set view " << view << "\nset view equal xyz\nset grid\nset key top right box opaque\n"
     << (view == "0, 0" ? "unset zlabel\nunset ztics\n" : "")
     << "v = 'using 1:2:3:4:5:6 with vectors nohead'\n"
     << "splot " << GnuplotQuote(data) << " index 0 @v lw 2 lc rgb '#d62728' title 'landmark', "
     << "'' index 1 @v lw 2 lc rgb '#ff0000' title 'world x', "
     << "'' index 2 @v lw 2 lc rgb '#00a000' title 'world y', "
     << "'' index 3 @v lw 2 lc rgb '#0000ff' title 'world z', "
     << "'' index 4 @v lw 2 lc rgb '#000000' title 'station bases (refined)', "
     << "'' index 5 @v lw 1 lc rgb '#1f77b4' title 'cameras (refined)'\n";
  return gp.str();
}

// --- cameras.ply ------------------------------------------------------------

std::string Ply(const Scene& s) {
  struct Group {
    const std::vector<Line3>* lines;
    int r, g, b;
  };
  const Group groups[] = {{&s.landmark, 214, 39, 40}, {&s.axes_x, 255, 0, 0},     {&s.axes_y, 0, 160, 0},
                          {&s.axes_z, 0, 0, 255},     {&s.stations, 0, 0, 0},     {&s.cameras, 31, 119, 180}};
  size_t edges = 0;
  for (const Group& g : groups) edges += g.lines->size();
  std::ostringstream out;
  out.precision(9);
  out << "ply\nformat ascii 1.0\ncomment activecal calibration scene: landmark, world frame, stations, cameras\n"
      << "element vertex " << 2 * edges << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "element edge " << edges << "\nproperty int vertex1\nproperty int vertex2\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  for (const Group& g : groups) {
    for (const Line3& l : *g.lines) {
      for (const Eigen::Vector3d& p : {l.a, l.b})
        out << p.x() << ' ' << p.y() << ' ' << p.z() << ' ' << g.r << ' ' << g.g << ' ' << g.b << '\n';
    }
  }
  size_t v = 0;
  for (const Group& g : groups) {
    for (size_t i = 0; i < g.lines->size(); ++i, v += 2)
      out << v << ' ' << v + 1 << ' ' << g.r << ' ' << g.g << ' ' << g.b << '\n';
  }
  return out.str();
}

// --- Residuals --------------------------------------------------------------

// Every residual component of the refined problem in pixels (whitened
// residual times its sigma), by feature kind; no loss applied.
std::map<std::string, std::vector<double>> Residuals(const Dataset& d, const CalibrationEstimate& e,
                                                     const RefineOptions& options, std::string* warning) {
  std::map<std::string, std::vector<double>> out;
  RefineOptions plain = options;
  plain.measurement.SetAllLosses(LossType::kNone, 1.0);
  auto problem = BuildProblem(d, e, plain);
  if (!problem.ok()) {
    *warning = "residual histograms not drawn: " + problem.message();
    return out;
  }
  for (const FeatureBlock& f : (*problem)->features()) {
    std::vector<double> r(f.num_residuals);
    double cost = 0.0;
    if (!(*problem)->problem().EvaluateResidualBlock(f.residual_block, false, &cost, r.data(), nullptr)) continue;
    for (double x : r) out[f.kind].push_back(x * f.sigma_px);
  }
  return out;
}

std::string HistogramScript(const std::vector<double>& values, const std::string& kind, const std::string& data,
                            const std::string& png, double sigma_px) {
  double rms = 0.0, max_abs = 0.0;
  for (double v : values) {
    rms += v * v;
    max_abs = std::max(max_abs, std::abs(v));
  }
  rms = std::sqrt(rms / std::max<size_t>(1, values.size()));
  const int bins = std::clamp(static_cast<int>(std::sqrt(values.size())), 5, 60);
  const double half = std::max(max_abs, 1e-9) * 1.05, width = 2.0 * half / bins;
  std::vector<int> counts(bins, 0);
  for (double v : values) counts[std::clamp(static_cast<int>((v + half) / width), 0, bins - 1)]++;
  std::ofstream out(data);
  for (int i = 0; i < bins; ++i) out << -half + (i + 0.5) * width << ' ' << counts[i] << '\n';
  out.close();
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,600 noenhanced font 'Sans,11'\n"
     << "set output " << GnuplotQuote(png) << "\n"
     << "set title " << GnuplotQuote(kind + " residuals after refinement: " + std::to_string(values.size()) +
                                     " components, RMS " + Fixed(rms, 3) + " px (sigma_px " + Fixed(sigma_px, 3) + ")")
     << "\nset xlabel 'residual (px)'\nset ylabel 'count'\nset grid\nset style fill solid 0.6 border -1\n"
     << "set boxwidth " << width * 0.95 << "\nset key outside right top\n"
     << "plot " << GnuplotQuote(data) << " using 1:2 with boxes lc rgb '#1f77b4' title '" << kind << " residuals'\n";
  return gp.str();
}

// --- Image overlays ---------------------------------------------------------

cv::Point2f Cv(const Eigen::Vector2d& p) { return {static_cast<float>(p.x()), static_cast<float>(p.y())}; }

// The image with detected (green) and reprojected (red) features, and a
// magnified inset of the landmark's neighbourhood in the top-left corner.
std::string Overlay(const Dataset& d, const std::string& dataset_dir, const CalibrationEstimate& e, size_t i,
                    const std::string& png) {
  const Observation& o = d.observations[i];
  const fs::path path = fs::path(o.image).is_absolute() ? fs::path(o.image) : fs::path(dataset_dir) / o.image;
  cv::Mat grey = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (grey.empty()) return path.string() + ": cannot be read, overlay left out";
  cv::Mat img;
  cv::cvtColor(grey, img, cv::COLOR_GRAY2BGR);
  const Camera cam = EstimateCamera(d, e);
  const Rigid3d camera_from_landmark = WorldFromCamera(d, e, o).Inverse() * e.world_from_landmark;
  const auto project = [&](const Eigen::Vector3d& p, Eigen::Vector2d* uv) {
    return cam.Project(Eigen::Vector3d(camera_from_landmark * p), uv);
  };
  const cv::Scalar green(0, 200, 0), red(0, 0, 255);
  // Draws every feature onto `canvas` through p -> (p - origin) * scale, so
  // the same drawing serves the full image and the magnified inset.
  const auto draw = [&](cv::Mat& canvas, const Eigen::Vector2d& origin, double scale) {
    const auto at = [&](const Eigen::Vector2d& p) { return Cv((p - origin) * scale); };
    const int glyph = static_cast<int>(std::lround(std::clamp(scale, 1.0, 3.0) * 3.0));
    for (const SegmentObservation& s : o.segments) {
      cv::line(canvas, at(s.uv1), at(s.uv2), green, 1, cv::LINE_AA);
      const auto& [a, b] = d.landmark.segments[s.id];
      Eigen::Vector2d pa, pb;
      if (project(d.landmark.points[a], &pa) && project(d.landmark.points[b], &pb))
        cv::line(canvas, at(pa), at(pb), red, 1, cv::LINE_AA);
    }
    for (const ConicObservation& c : o.conics) {
      for (const auto& q : c.edge) cv::circle(canvas, at(q), 1, green, cv::FILLED, cv::LINE_AA);
      if (c.kind != ConicObservation::Kind::kCircle) continue;
      const Circle3d& circle = d.landmark.circles[c.id];
      const Eigen::Vector3d n = circle.normal.normalized(), u = n.unitOrthogonal(), v = n.cross(u);
      std::vector<cv::Point> poly;
      for (int k = 0; k < 64; ++k) {
        const double t = 2 * kPi * k / 64;
        Eigen::Vector2d uv;
        if (project(circle.center + circle.radius * (std::cos(t) * u + std::sin(t) * v), &uv)) poly.push_back(at(uv));
      }
      if (poly.size() > 2) cv::polylines(canvas, poly, true, red, 1, cv::LINE_AA);
    }
    for (const PointObservation& p : o.points) {
      cv::circle(canvas, at(p.uv), glyph + 1, green, 1, cv::LINE_AA);
      Eigen::Vector2d uv;
      if (project(d.landmark.points[p.id], &uv))
        cv::drawMarker(canvas, at(uv), red, cv::MARKER_CROSS, 2 * glyph + 1, 1, cv::LINE_AA);
    }
  };
  std::vector<cv::Point2f> extent;
  for (const SegmentObservation& s : o.segments) {
    extent.push_back(Cv(s.uv1));
    extent.push_back(Cv(s.uv2));
  }
  for (const ConicObservation& c : o.conics)
    for (const auto& q : c.edge) extent.push_back(Cv(q));
  for (const PointObservation& p : o.points) extent.push_back(Cv(p.uv));
  const cv::Mat raw = img.clone();
  draw(img, Eigen::Vector2d::Zero(), 1.0);
  // The inset: the features' bounding box magnified to about a third of the
  // image width, in the corner away from the landmark, drawn at its own scale
  // so that sub-pixel agreement shows.
  if (!extent.empty()) {
    cv::Rect box = cv::boundingRect(extent);
    const int margin = std::max(6, box.width / 6);
    box.x -= margin;
    box.y -= margin;
    box.width += 2 * margin;
    box.height += 2 * margin;
    box &= cv::Rect(0, 0, img.cols, img.rows);
    const double scale = std::min(img.cols / 3.0 / std::max(1, box.width), img.rows / 2.0 / std::max(1, box.height));
    if (box.area() > 0 && scale > 1.5) {
      cv::Mat inset;
      cv::resize(raw(box), inset, cv::Size(), scale, scale, cv::INTER_NEAREST);
      // Pixel centres sit at integer coordinates: pixel j of the crop spans
      // [j - 0.5, j + 0.5] of the image, so the inset's origin is box.tl - 0.5.
      draw(inset, Eigen::Vector2d(box.x - 0.5, box.y - 0.5), scale);
      const bool left = box.x + box.width / 2 > img.cols / 2, top = box.y + box.height / 2 > img.rows / 2;
      const cv::Rect where(left ? 0 : img.cols - inset.cols, top ? 0 : img.rows - inset.rows - 24, inset.cols,
                           inset.rows);
      inset.copyTo(img(where));
      cv::rectangle(img, where, cv::Scalar(255, 255, 255), 1);
      cv::rectangle(img, box, cv::Scalar(255, 255, 255), 1);
    }
  }
  cv::putText(img, "green: detected   red: refined model", cv::Point(8, img.rows - 10), cv::FONT_HERSHEY_SIMPLEX,
              0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  bool written = false;
  try {
    written = cv::imwrite(png, img);
  } catch (const cv::Exception&) {
    written = false;
  }
  return written ? "" : png + ": cannot be written";
}

// --- report.md ----------------------------------------------------------------

double Sigma(const RefineSummary& s, size_t station, int k) {
  if (!s.has_covariance || station >= s.station_covariance.size()) return NAN;
  const Eigen::MatrixXd& c = s.station_covariance[station];
  if (c.rows() != 3 || k >= 3) return NAN;
  return std::sqrt(c(k, k));
}

// The header: what was calibrated, and both methods in one line each.
void MarkdownSummary(const ReportInput& in, std::ostringstream& md) {
  const Dataset& d = *in.dataset;
  const RefineSummary& s = in.refined->summary;
  const bool planar = d.robot.model.base == BaseType::kPlanar;
  md << "# Calibration report: " << (d.name.empty() ? in.dataset_dir : d.name) << "\n\n"
     << "- dataset: `" << in.dataset_dir << "`\n"
     << "- " << d.stations.size() << " stations, " << d.observations.size() << " observations, base "
     << (planar ? "planar" : "spatial") << "\n";
  if (in.images_total > 0)
    md << "- images: " << in.images_total << ", target found in " << in.images_total - in.images_left_out << ", "
       << in.images_left_out << " left out\n";
  md << "- closed form: " << in.closed_method << "; reprojection RMS " << Fixed(in.closed_rms_px, 3) << " px\n"
     << "- refined (from seed `" << in.refined->seed << "`): reprojection RMS " << Fixed(s.reprojection_rms_px, 3)
     << " px, " << s.iterations << " iterations, " << Fixed(s.solve_seconds, 3) << " s, " << s.outliers.size()
     << " outliers; " << s.termination << "\n"
     << "- Jacobian rank " << in.refined->observability.information.rank << " of "
     << in.refined->observability.information.num_columns << ", condition "
     << Fixed(in.refined->observability.information.condition, 1) << "\n";
  if (!in.refined->fixed_by_observability.empty()) {
    md << "- fixed as unobservable:";
    for (RefineParameter p : in.refined->fixed_by_observability) md << " " << RefineParameterName(p);
    md << "\n";
  }
  if (!s.covariance_message.empty()) md << "- covariance: " << s.covariance_message << "\n";
}

// Per station: both estimates, the refined sigmas and, with a truth, the
// truth and both errors.
void MarkdownStations(const ReportInput& in, std::ostringstream& md) {
  const RefineSummary& s = in.refined->summary;
  const CalibrationEstimate &c = *in.closed, &r = s.estimate;
  md << "\n## Stations\n\n";
  const bool truth = in.truth != nullptr;
  const EstimateErrors closed_errors = truth ? CompareWithTruth(c, *in.truth) : EstimateErrors();
  const EstimateErrors refined_errors = truth ? CompareWithTruth(r, *in.truth) : EstimateErrors();
  md << "| station | closed form x, y (m), theta (rad) | refined x, y (m), theta (rad) | refined sigma x, y (m), theta (rad) |"
     << (truth ? " truth x, y (m), theta (rad) | closed-form error (m) | refined error (m) |" : "") << "\n"
     << "|---|---|---|---|" << (truth ? "---|---|---|" : "") << "\n";
  for (size_t k = 0; k < r.world_from_base.size(); ++k) {
    const Pose2d pc = Rigid3ToPlanar(c.world_from_base[k]), pr = Rigid3ToPlanar(r.world_from_base[k]);
    md << "| " << k << " | " << Fixed(pc.x, 3) << ", " << Fixed(pc.y, 3) << ", " << Fixed(pc.theta, 4) << " | "
       << Fixed(pr.x, 4) << ", " << Fixed(pr.y, 4) << ", " << Fixed(pr.theta, 5) << " | " << Fixed(Sigma(s, k, 0), 4)
       << ", " << Fixed(Sigma(s, k, 1), 4) << ", " << Fixed(Sigma(s, k, 2), 5) << " |";
    if (truth && k < closed_errors.position_m.size() && k < refined_errors.position_m.size()) {
      const Pose2d pt = Rigid3ToPlanar(in.truth->WorldFromBase(k));
      md << " " << Fixed(pt.x, 4) << ", " << Fixed(pt.y, 4) << ", " << Fixed(pt.theta, 5) << " | "
         << Fixed(closed_errors.position_m[k], 4) << " | " << Fixed(refined_errors.position_m[k], 4) << " |";
    }
    md << "\n";
  }
  if (in.dataset->robot.model.base != BaseType::kPlanar)
    md << "\n(spatial bases: x, y, theta are the pose's floor projection; the result file has the full pose)\n";
}

// The camera (eqs. 1-5) and the hand-eye transform: closed form, refined
// and the truth when known, then the sigma of every free parameter.
void MarkdownCamera(const ReportInput& in, std::ostringstream& md) {
  const Dataset& d = *in.dataset;
  const RefineSummary& s = in.refined->summary;
  const CalibrationEstimate &c = *in.closed, &r = s.estimate;
  const bool truth = in.truth != nullptr;
  md << "\n## Camera and hand-eye\n\n| quantity | closed form | refined |" << (truth ? " truth |" : "") << "\n|---|---|---|"
     << (truth ? "---|" : "") << "\n";
  const auto row = [&](const std::string& name, double a, double b, double t, int digits) {
    md << "| " << name << " | " << Fixed(a, digits) << " | " << Fixed(b, digits) << " |"
       << (truth ? " " + Fixed(t, digits) + " |" : "") << "\n";
  };
  const Camera tc = truth ? in.truth->camera : Camera();
  const double pitch = d.camera.has_pixel_pitch ? d.camera.camera.pixel_pitch_y : 1.0;
  row("f / dy (px)", c.camera.focal_length / pitch, r.camera.focal_length / pitch, tc.focal_length / pitch, 2);
  row("S", c.camera.scale_x, r.camera.scale_x, tc.scale_x, 5);
  row("cx (px)", c.camera.cx, r.camera.cx, tc.cx, 2);
  row("cy (px)", c.camera.cy, r.camera.cy, tc.cy, 2);
  row("k1", c.camera.distortion[0], r.camera.distortion[0], tc.distortion[0], 5);
  row("k2", c.camera.distortion[1], r.camera.distortion[1], tc.distortion[1], 5);
  const Rigid3d th = truth ? in.truth->hand_from_camera : Rigid3d();
  for (int k = 0; k < 3; ++k)
    row(std::string("hand_from_camera t") + "xyz"[k] + " (mm)", 1e3 * c.hand_from_camera.translation[k],
        1e3 * r.hand_from_camera.translation[k], 1e3 * th.translation[k], 2);
  md << "| hand_from_camera rotation, closed form to refined (deg) | | "
     << Fixed(RotationAngleBetween(c.hand_from_camera.rotation, r.hand_from_camera.rotation) * 180 / kPi, 3) << " |"
     << (truth ? " refined to truth " +
                     Fixed(RotationAngleBetween(r.hand_from_camera.rotation, th.rotation) * 180 / kPi, 3) + " |"
               : "")
     << "\n";
  if (s.has_covariance && s.column_sigmas.size() > 0) {
    md << "\n<details><summary>sigma of every free parameter (refined)</summary>\n\n| parameter | sigma |\n|---|---|\n";
    for (int i = 0; i < s.column_sigmas.size() && i < static_cast<int>(s.column_names.size()); ++i)
      md << "| " << s.column_names[i] << " | " << s.column_sigmas[i] << " |\n";
    md << "\n</details>\n";
  }
}

std::string Markdown(const ReportInput& in, const std::vector<std::string>& figures,
                     const std::vector<std::string>& overlays, const std::vector<std::string>& warnings) {
  const RefineSummary& s = in.refined->summary;
  std::ostringstream md;
  MarkdownSummary(in, md);
  MarkdownStations(in, md);
  MarkdownCamera(in, md);
  if (!in.extra_markdown.empty()) md << "\n" << in.extra_markdown;
  if (!s.outliers.empty()) {
    md << "\n## Outliers\n\n| observation | feature | residual (px) |\n|---|---|---|\n";
    for (const OutlierReport& o : s.outliers)
      md << "| " << o.observation << " | " << o.feature << " | " << Fixed(o.residual_px, 2) << " |\n";
  }
  md << "\n## Figures\n\n";
  for (const std::string& f : figures) md << "![" << f << "](" << f << ")\n\n";
  if (!overlays.empty()) {
    md << "## Images\n\nDetected features in green, the refined model's reprojection in red; the inset magnifies the "
          "landmark.\n\n";
    for (const std::string& f : overlays) md << "![" << f << "](" << f << ")\n";
    md << "\n";
  }
  md << "3-D scene for any viewer: [cameras.ply](cameras.ply)\n";
  if (!warnings.empty()) {
    md << "\n## Warnings\n\n";
    for (const std::string& w : warnings) md << "- " << w << "\n";
  }
  return md.str();
}

}  // namespace

StatusOr<ReportSummary> WriteCalibrationReport(const ReportInput& in, const std::string& dir) {
  CHECK(in.dataset && in.closed && in.refined && in.options) << "report input incomplete";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) return Status::Error(dir + ": cannot create the report folder");
  ReportSummary summary;
  const Dataset& d = *in.dataset;
  const CalibrationEstimate& e = in.refined->summary.estimate;
  const auto path = [&](const std::string& name) { return (fs::path(dir) / name).string(); };
  const auto warn = [&](const std::string& w) {
    if (!w.empty()) summary.warnings.push_back(w);
  };

  const Scene scene = BuildScene(d, e);
  if (Status s = WriteFileAtomically(path("cameras.ply"), Ply(scene)); !s.ok()) return s;
  summary.files.push_back("cameras.ply");

  std::vector<std::string> figures;
  if (in.gnuplot.empty()) {
    warn("gnuplot not found: the report's figures are not drawn");
  } else {
    const std::string data = path("scene.dat");
    {
      std::ofstream out(data);
      out.precision(9);
      for (const auto* g : {&scene.landmark, &scene.axes_x, &scene.axes_y, &scene.axes_z, &scene.stations,
                            &scene.cameras})
        WriteLines(out, *g);
    }
    const std::pair<const char*, const char*> views[] = {{"scene_oblique.png", "62, 35"}, {"scene_top.png", "0, 0"}};
    for (const auto& [name, view] : views) {
      const std::string w = RunGnuplot(
          SceneScript(data, path(name), std::string("landmark, stations and cameras (") +
                                            (std::string(view) == "0, 0" ? "from above" : "oblique") + ")",
                      view),
          path(name), in.gnuplot);
      if (w.empty()) figures.push_back(name);
      warn(w);
    }
    fs::remove(data, ec);

    std::string residual_warning;
    const auto residuals = Residuals(d, e, *in.options, &residual_warning);
    warn(residual_warning);
    for (const auto& [kind, values] : residuals) {
      if (values.empty()) continue;
      const std::string name = "residuals_" + kind + ".png", hist = path(name + ".dat");
      const std::string w =
          RunGnuplot(HistogramScript(values, kind, hist, path(name), in.options->measurement.sigma_px), path(name), in.gnuplot);
      fs::remove(hist, ec);
      if (w.empty()) figures.push_back(name);
      warn(w);
    }
  }
  for (const std::string& f : figures) summary.files.push_back(f);

  std::vector<std::string> overlays;
  for (size_t i = 0; i < d.observations.size(); ++i) {
    if (d.observations[i].image.empty()) continue;
    if (overlays.empty()) fs::create_directories(path("overlays"), ec);
    char name[40];
    std::snprintf(name, sizeof(name), "overlays/obs_%03zu.png", i);
    const std::string w = Overlay(d, in.dataset_dir, e, i, path(name));
    if (w.empty()) {
      overlays.push_back(name);
      summary.files.push_back(name);
    }
    warn(w);
  }

  if (Status s = WriteFileAtomically(path("report.md"), Markdown(in, figures, overlays, summary.warnings)); !s.ok())
    return s;
  summary.files.insert(summary.files.begin(), "report.md");
  return summary;
}

}  // namespace activecal::app
