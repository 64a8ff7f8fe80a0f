#include "estimation/report/report_scene.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "geometry/conic.h"

namespace activecal::report {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kCircleSegments = 48;
// Glyphs as fractions of the frame's diagonal.
constexpr double kGlyphOfExtent = 0.03;
constexpr double kAxisOfExtent = 0.08;
constexpr double kEllipseOfExtent = 0.05;  // the largest ellipse is drawn about this big

void AddCircle(const Eigen::Vector3d& c, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double r,
               const Rigid3d& world_from_local, std::vector<Segment3>* out) {
  for (int i = 0; i < kCircleSegments; ++i) {
    const double t0 = 2 * kPi * i / kCircleSegments, t1 = 2 * kPi * (i + 1) / kCircleSegments;
    out->push_back({world_from_local * Eigen::Vector3d(c + r * (std::cos(t0) * u + std::sin(t0) * v)),
                    world_from_local * Eigen::Vector3d(c + r * (std::cos(t1) * u + std::sin(t1) * v))});
  }
}

// A camera as a pyramid: apex at the centre, base the image's corners
// unprojected to depth `size` (the model's pinhole part), and a tick on the
// top edge that tells up from down.
void AddPyramid(const Rigid3d& world_from_camera, const Camera& c, int width, int height, double size,
                std::vector<Segment3>* out) {
  const double fx = c.scale_x * c.focal_length / c.pixel_pitch_x, fy = c.focal_length / c.pixel_pitch_y;
  const double w = width > 0 ? width : 2.0 * c.cx, h = height > 0 ? height : 2.0 * c.cy;
  const Eigen::Vector2d px[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  Eigen::Vector3d corner[4];
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d ray((px[i].x() - c.cx) / fx, (px[i].y() - c.cy) / fy, 1.0);
    corner[i] = world_from_camera * Eigen::Vector3d(size * ray / ray.norm());
  }
  const Eigen::Vector3d apex = world_from_camera.translation;
  for (int i = 0; i < 4; ++i) {
    out->push_back({apex, corner[i]});
    out->push_back({corner[i], corner[(i + 1) % 4]});
  }
  const Eigen::Vector3d top = 0.5 * (corner[0] + corner[1]);
  out->push_back({top, top + 0.3 * (corner[0] - corner[3])});
}

// A base as a triangle pointing along its x axis, and its z axis.
void AddStation(const Rigid3d& b, double glyph, std::vector<Segment3>* out) {
  const Eigen::Vector3d tip = b * Eigen::Vector3d(1.5 * glyph, 0, 0), left = b * Eigen::Vector3d(-glyph, 0.8 * glyph, 0),
                        right = b * Eigen::Vector3d(-glyph, -0.8 * glyph, 0);
  out->push_back({tip, left});
  out->push_back({left, right});
  out->push_back({right, tip});
  out->push_back({b.translation, b * Eigen::Vector3d(0, 0, glyph)});
}

std::vector<Rigid3d> Cameras(const Dataset& d, const CalibrationEstimate& e) {
  std::vector<Rigid3d> out;
  for (const Observation& o : d.observations) {
    if (o.station < 0 || o.station >= static_cast<int>(e.world_from_base.size())) continue;
    const Rigid3d c = WorldFromCamera(d, e, o);
    if (c.translation.allFinite()) out.push_back(c);
  }
  return out;
}

SceneLayer Layer(const std::string& legend, const char* colour, double width, bool dashed = false) {
  SceneLayer l;
  l.legend = legend;
  l.colour = colour;
  l.line_width = width;
  l.dashed = dashed;
  return l;
}

}  // namespace

Scene BuildScene(const ReportInput& in, const ReportModel& m) {
  const Dataset& d = *in.dataset;
  const CalibrationEstimate& r = in.refined->summary.estimate;
  std::optional<CalibrationEstimate> truth;
  if (in.truth) truth = EstimateFromTruth(d, *in.truth);
  Scene s;

  SceneLayer landmark = Layer("landmark", "#000000", 2.0);
  const Rigid3d& wl = r.world_from_landmark;
  std::vector<bool> on_segment(d.landmark.points.size(), false);
  for (const auto& [a, b] : d.landmark.segments) {
    landmark.lines.push_back({wl * d.landmark.points[a], wl * d.landmark.points[b]});
    on_segment[a] = on_segment[b] = true;
  }
  for (const Circle3d& c : d.landmark.circles) {
    const Eigen::Vector3d n = c.normal.normalized(), u = n.unitOrthogonal(), v = n.cross(u);
    AddCircle(c.center, u, v, c.radius, wl, &landmark.lines);
  }
  for (const Sphere3d& sp : d.landmark.spheres) {
    for (int axis = 0; axis < 3; ++axis) {
      AddCircle(sp.center, Eigen::Vector3d::Unit(axis), Eigen::Vector3d::Unit((axis + 1) % 3), sp.radius, wl,
                &landmark.lines);
    }
  }
  for (size_t i = 0; i < d.landmark.points.size(); ++i)
    if (!on_segment[i]) landmark.points.push_back(wl * d.landmark.points[i]);

  // The frame: the landmark, the refined and the true scene.
  for (const Segment3& l : landmark.lines) s.frame.extend(l.a), s.frame.extend(l.b);
  for (const auto& p : d.landmark.points) s.frame.extend(wl * p);
  const std::vector<Rigid3d> refined_cameras = Cameras(d, r);
  for (const Rigid3d& b : r.world_from_base) s.frame.extend(b.translation);
  for (const Rigid3d& c : refined_cameras) s.frame.extend(c.translation);
  std::vector<Rigid3d> truth_cameras;
  if (truth) {
    truth_cameras = Cameras(d, *truth);
    for (const Rigid3d& b : truth->world_from_base) s.frame.extend(b.translation);
    for (const Rigid3d& c : truth_cameras) s.frame.extend(c.translation);
  }
  if (s.frame.isEmpty()) s.frame.extend(Eigen::Vector3d::Zero());
  const double extent = std::max(0.2, s.frame.diagonal().norm());
  s.glyph = kGlyphOfExtent * extent;

  SceneLayer axes = Layer("world axes (x, y, z at the tips)", "#7f7f7f", 1.5);
  const double axis = kAxisOfExtent * extent;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d tip = axis * Eigen::Vector3d::Unit(k);
    axes.lines.push_back({Eigen::Vector3d::Zero(), tip});
    s.labels.push_back({std::string(1, "xyz"[k]), 1.15 * tip});
  }

  // Truth under the estimates (drawn first, wider), the closed form, then
  // the refinement on top.
  if (truth) {
    SceneLayer bases = Layer("truth: station bases", kTruthColour, 4.0);
    for (const Rigid3d& b : truth->world_from_base) AddStation(b, s.glyph, &bases.lines);
    SceneLayer centres = Layer("truth: camera centres", kTruthColour, 1.0);
    for (const Rigid3d& c : truth_cameras) centres.points.push_back(c.translation);
    s.layers.push_back(bases);
    s.layers.push_back(centres);
  }
  {
    Eigen::AlignedBox3d wide = s.frame;
    const Eigen::Vector3d pad = Eigen::Vector3d::Constant(0.1 * extent);
    wide.extend(Eigen::Vector3d(s.frame.min() - pad));
    wide.extend(Eigen::Vector3d(s.frame.max() + pad));
    SceneLayer bases = Layer("closed form: station bases", kClosedColour, 2.0);
    for (const Rigid3d& b : in.closed->world_from_base) {
      if (!b.translation.allFinite()) continue;
      AddStation(b, s.glyph, &bases.lines);
      s.closed_outside += !wide.contains(b.translation);
    }
    SceneLayer centres = Layer("closed form: camera centres", kClosedColour, 1.0);
    for (const Rigid3d& c : Cameras(d, *in.closed)) {
      centres.points.push_back(c.translation);
      s.closed_outside += !wide.contains(c.translation);
    }
    s.layers.push_back(bases);
    s.layers.push_back(centres);
  }
  s.layers.push_back(landmark);
  s.layers.push_back(axes);

  // 3-sigma horizontal position ellipses at each base's height, magnified
  // by one 1-2-5 factor so that the largest is visible.
  double largest = 0.0;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Matrix2d>> axes_of(m.stations.size());
  for (size_t k = 0; k < m.stations.size(); ++k) {
    const StationReadout& st = m.stations[k];
    if (!st.has_covariance) continue;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(st.horizontal_covariance);
    const Eigen::Vector2d semi = 3.0 * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    axes_of[k] = {semi, eig.eigenvectors()};
    largest = std::max(largest, semi.maxCoeff());
  }
  if (largest > 0.0 && std::isfinite(largest))
    s.ellipse_magnification = std::max(1.0, RoundDown125(kEllipseOfExtent * extent / largest));
  std::ostringstream name;
  name << "refined: 3-sigma position ellipses";
  if (s.ellipse_magnification > 1.0) name << " (x" << s.ellipse_magnification << ")";
  SceneLayer ellipses = Layer(name.str(), kRefinedColour, 2.0, true);
  for (size_t k = 0; k < m.stations.size(); ++k) {
    if (!m.stations[k].has_covariance || !(axes_of[k].first.maxCoeff() > 0.0)) continue;
    const Eigen::Vector3d c = m.stations[k].refined.translation;
    const Eigen::Matrix2d& v = axes_of[k].second;
    const Eigen::Vector2d semi = s.ellipse_magnification * axes_of[k].first;
    const auto at = [&](double t) {
      const Eigen::Vector2d p = v * Eigen::Vector2d(semi.x() * std::cos(t), semi.y() * std::sin(t));
      return Eigen::Vector3d(c.x() + p.x(), c.y() + p.y(), c.z());
    };
    for (int i = 0; i < kCircleSegments; ++i)
      ellipses.lines.push_back({at(2 * kPi * i / kCircleSegments), at(2 * kPi * (i + 1) / kCircleSegments)});
  }
  SceneLayer bases = Layer("refined: station bases", kRefinedColour, 2.5);
  for (const Rigid3d& b : r.world_from_base) AddStation(b, s.glyph, &bases.lines);
  SceneLayer cameras = Layer("refined: cameras", kRefinedColour, 1.0);
  Camera cam = r.camera;
  for (const Rigid3d& c : refined_cameras) AddPyramid(c, cam, d.camera.width, d.camera.height, s.glyph, &cameras.lines);
  if (!ellipses.lines.empty()) s.layers.push_back(ellipses);
  s.layers.push_back(bases);
  s.layers.push_back(cameras);
  return s;
}

std::string ScenePly(const Scene& s) {
  const auto rgb = [](const std::string& hex) {
    const unsigned long v = std::stoul(hex.substr(1), nullptr, 16);
    return std::to_string((v >> 16) & 255) + " " + std::to_string((v >> 8) & 255) + " " + std::to_string(v & 255);
  };
  // Points become small three-axis crosses, so every layer is edges.
  std::vector<std::pair<Segment3, std::string>> edges;
  for (const SceneLayer& layer : s.layers) {
    const std::string c = rgb(layer.colour);
    for (const Segment3& l : layer.lines) edges.push_back({l, c});
    const double h = 0.25 * s.glyph;
    for (const Eigen::Vector3d& p : layer.points)
      for (int k = 0; k < 3; ++k)
        edges.push_back({{p - h * Eigen::Vector3d::Unit(k), p + h * Eigen::Vector3d::Unit(k)}, c});
  }
  std::ostringstream out;
  out.precision(9);
  out << "ply\nformat ascii 1.0\ncomment activecal calibration scene:";
  for (const SceneLayer& layer : s.layers) out << " " << layer.legend << " " << layer.colour << ";";
  out << "\nelement vertex " << 2 * edges.size() << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "element edge " << edges.size() << "\nproperty int vertex1\nproperty int vertex2\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  for (const auto& [l, c] : edges)
    for (const Eigen::Vector3d& p : {l.a, l.b}) out << p.x() << ' ' << p.y() << ' ' << p.z() << ' ' << c << '\n';
  for (size_t i = 0; i < edges.size(); ++i) out << 2 * i << ' ' << 2 * i + 1 << ' ' << edges[i].second << '\n';
  return out.str();
}

}  // namespace activecal::report
