// The calibration scene of the report (estimation/report/report.h) as coloured 3-D
// line layers in world coordinates: the landmark, the world axes, and each
// estimate's station bases and cameras (eqs. 6-8's chain) — refined (camera
// pyramids, 3-sigma position ellipses), closed form and, when known, the
// truth (camera centres). The 3-D views and cameras.ply draw the same layers.
#ifndef ACTIVECAL_ESTIMATION_REPORT_REPORT_SCENE_H_
#define ACTIVECAL_ESTIMATION_REPORT_REPORT_SCENE_H_

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimation/report/report_model.h"

namespace activecal::report {

struct Segment3 {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
};

struct SceneLayer {
  std::string legend;    // e.g. "refined cameras"
  std::string colour;    // "#rrggbb"
  double line_width = 1.0;
  bool dashed = false;
  std::vector<Segment3> lines;
  std::vector<Eigen::Vector3d> points;  // drawn as crosses
};

struct Scene {
  std::vector<SceneLayer> layers;  // in drawing order: later layers on top
  // The frame of the views: landmark, refined and truth (a closed form far
  // off is left outside it rather than shrinking everything else).
  Eigen::AlignedBox3d frame;
  double glyph = 0.1;                  // station glyph size, m
  double ellipse_magnification = 1.0;  // the ellipses are drawn this many times their size
  std::vector<std::pair<std::string, Eigen::Vector3d>> labels;  // "x", "y", "z" at the axes' tips
  int closed_outside = 0;  // closed-form stations and cameras outside the frame
};

// The colours every picture of the report uses for the three estimates.
inline constexpr const char* kRefinedColour = "#1f77b4";  // blue
inline constexpr const char* kClosedColour = "#ff7f0e";   // orange
inline constexpr const char* kTruthColour = "#2ca02c";    // green
inline constexpr const char* kFlaggedColour = "#d62728";  // red: an image or feature that stands out

Scene BuildScene(const ReportInput& input, const ReportModel& model);

// The scene's segments as PLY vertices and edges with colours, for any viewer.
std::string ScenePly(const Scene& scene);

}  // namespace activecal::report

#endif  // ACTIVECAL_ESTIMATION_REPORT_REPORT_SCENE_H_
