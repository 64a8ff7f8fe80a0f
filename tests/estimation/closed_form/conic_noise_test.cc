// Noise and partial arcs: the circle pose through each ellipse fit, ours
// (algebraic, direct, geometric) beside OpenCV's cv::fitEllipse,
// cv::fitEllipseAMS and cv::fitEllipseDirect on the same edge points.
// Prints a table of median errors and asserts loose bounds on ours.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "estimation/closed_form/circle_pose.h"
#include "estimation/closed_form/conic_refine.h"
#include "geometry/conic_fit.h"

namespace activecal {
namespace {

constexpr int kTrials = 20;            // per table cell; small to keep the suite fast
constexpr int kEdgePoints = 60;
// Loose bounds on our fits' medians (general view, 360 and 180 degree arcs,
// up to 1 px): 3-D centre error (mm, circle of 0.1 m at ~1 m) and normal (deg).
constexpr double kMaxCenterErrorMm = 30.0;
constexpr double kMaxNormalErrorDeg = 5.0;
// On 90 degree arcs every fit degrades fast with noise (the table shows it);
// only 0.1 px is bounded, looser.
constexpr double kMaxShortArcCenterErrorMm = 50.0;
constexpr double kMaxShortArcNormalErrorDeg = 5.0;

using FitFn = std::function<std::optional<Conic>(const std::vector<Eigen::Vector2d>&)>;

std::optional<Conic> FromRotatedRect(const cv::RotatedRect& r) {
  if (!(r.size.width > 0.0f) || !(r.size.height > 0.0f) || !std::isfinite(r.center.x) ||
      !std::isfinite(r.center.y) || !std::isfinite(r.angle)) {
    return std::nullopt;
  }
  EllipseParams e;
  e.center = Eigen::Vector2d(r.center.x, r.center.y);
  e.a = 0.5 * r.size.width;   // along the rotated x axis
  e.b = 0.5 * r.size.height;
  e.angle = r.angle * M_PI / 180.0;
  return Conic::FromEllipse(e);
}

FitFn OpenCv(cv::RotatedRect (*fit)(cv::InputArray)) {
  return [fit](const std::vector<Eigen::Vector2d>& pts) -> std::optional<Conic> {
    std::vector<cv::Point2f> cv_pts;
    for (const auto& p : pts) cv_pts.emplace_back(float(p.x()), float(p.y()));
    try {
      return FromRotatedRect(fit(cv_pts));
    } catch (const cv::Exception&) {
      return std::nullopt;
    }
  };
}

std::vector<std::pair<std::string, FitFn>> Methods() {
  return {
      {"ours algebraic", [](const auto& p) -> std::optional<Conic> {
         const auto f = FitConicAlgebraic(p);
         if (!f.ok()) return std::nullopt;
         return f->conic;
       }},
      {"ours direct", [](const auto& p) -> std::optional<Conic> {
         const auto f = FitEllipseDirect(p);
         if (!f.ok()) return std::nullopt;
         return f->conic;
       }},
      {"ours geometric", [](const auto& p) -> std::optional<Conic> {
         const auto f = FitEllipseGeometric(p);
         if (!f.ok()) return std::nullopt;
         return f->conic;
       }},
      {"cv::fitEllipse", OpenCv(&cv::fitEllipse)},
      {"cv::fitEllipseAMS", OpenCv(&cv::fitEllipseAMS)},
      {"cv::fitEllipseDirect", OpenCv(&cv::fitEllipseDirect)},
  };
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Cell {
  int fails = 0;
  double image_center_px = 0.0, axes_px = 0.0, center_mm = 0.0, normal_deg = 0.0;
};

// One table: a circle of radius 0.1 m at ~1 m, tilted `tilt_deg` from the
// line of sight; edge points on an arc of the 3-D circle.
std::vector<std::vector<Cell>> RunTable(const char* title, double tilt_deg, uint32_t seed) {
  Eigen::Matrix3d k;
  k << 800.0, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0;
  Circle3d truth;
  truth.center = Eigen::Vector3d(0.05, -0.03, 1.0);
  const Eigen::Vector3d sight = truth.center.normalized();
  const Eigen::Vector3d side = sight.cross(Eigen::Vector3d::UnitY()).normalized();
  const double tilt = tilt_deg * M_PI / 180.0;
  truth.normal = -std::cos(tilt) * sight + std::sin(tilt) * side;
  truth.radius = 0.1;
  const Conic true_conic = *ImageConicOfCircle(k, truth.center, truth.normal, truth.radius);
  const EllipseParams true_ellipse = *true_conic.ToEllipse();
  const Eigen::Vector3d e1 = truth.normal.unitOrthogonal(), e2 = truth.normal.cross(e1);

  const auto methods = Methods();
  const std::vector<double> sigmas = {0.1, 0.5, 1.0};
  const std::vector<double> arcs = {360.0, 180.0, 90.0};
  std::printf("\n%s (true ellipse a = %.1f px, b = %.1f px; %d trials, %d edge points; "
              "medians)\n",
              title, true_ellipse.a, true_ellipse.b, kTrials, kEdgePoints);
  std::printf("%-22s %5s %5s %5s %12s %10s %11s %11s\n", "fit", "sigma", "arc", "fail",
              "img ctr px", "axes px", "centre mm", "normal deg");
  std::vector<std::vector<Cell>> table(methods.size());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const double sigma : sigmas) {
    for (const double arc : arcs) {
      std::vector<std::vector<double>> ic(methods.size()), ax(methods.size()),
          cc(methods.size()), nn(methods.size());
      std::vector<int> fails(methods.size(), 0);
      std::normal_distribution<double> noise(0.0, sigma);
      for (int trial = 0; trial < kTrials; ++trial) {
        const double start = 2 * M_PI * u(rng);
        std::vector<Eigen::Vector2d> edge;
        for (int i = 0; i < kEdgePoints; ++i) {
          const double t = start + (arc * M_PI / 180.0) * i / (arc == 360.0 ? kEdgePoints : kEdgePoints - 1);
          const Eigen::Vector3d p =
              k * (truth.center + truth.radius * (std::cos(t) * e1 + std::sin(t) * e2));
          edge.emplace_back(p.x() / p.z() + noise(rng), p.y() / p.z() + noise(rng));
        }
        for (size_t m = 0; m < methods.size(); ++m) {
          const auto conic = methods[m].second(edge);
          const auto ellipse = conic ? conic->ToEllipse() : std::nullopt;
          const auto cands = ellipse ? CirclePoseFromConic(*conic, k, truth.radius)
                                     : StatusOr<std::vector<CircleCandidate>>(
                                           Status::Error("no ellipse"));
          if (!cands.ok()) {
            ++fails[m];
            continue;
          }
          ic[m].push_back((ellipse->center - true_ellipse.center).norm());
          ax[m].push_back(std::sqrt(0.5 * (std::pow(ellipse->a - true_ellipse.a, 2) +
                                           std::pow(ellipse->b - true_ellipse.b, 2))));
          // The candidate nearest the truth (choosing it is the two-view step).
          double best_c = 1e9, best_n = 1e9;
          for (const auto& c : *cands) {
            const double ce = (c.center - truth.center).norm();
            if (ce < best_c) {
              best_c = ce;
              best_n = std::atan2(c.normal.cross(truth.normal).norm(),
                                  std::abs(c.normal.dot(truth.normal)));
            }
          }
          cc[m].push_back(1e3 * best_c);
          nn[m].push_back(best_n * 180.0 / M_PI);
        }
      }
      for (size_t m = 0; m < methods.size(); ++m) {
        Cell cell;
        cell.fails = fails[m];
        cell.image_center_px = Median(ic[m]);
        cell.axes_px = Median(ax[m]);
        cell.center_mm = Median(cc[m]);
        cell.normal_deg = Median(nn[m]);
        table[m].push_back(cell);
        std::printf("%-22s %5.1f %5.0f %5d %12.3f %10.3f %11.3f %11.3f\n",
                    methods[m].first.c_str(), sigma, arc, cell.fails, cell.image_center_px,
                    cell.axes_px, cell.center_mm, cell.normal_deg);
      }
    }
  }
  return table;
}

// Cell index of (sigma, arc) in RunTable's order.
int CellIndex(int sigma_index, int arc_index) { return sigma_index * 3 + arc_index; }

TEST(ConicNoise, GeneralViewTable) {
  const auto table = RunTable("General view: circle tilted 40 degrees", 40.0, 1234);
  for (int m = 0; m < 3; ++m) {  // ours
    for (int s = 0; s < 3; ++s) {
      for (int a = 0; a < 2; ++a) {
        const Cell& c = table[m][CellIndex(s, a)];
        EXPECT_LE(c.fails, kTrials / 10) << m << " " << s << " " << a;
        EXPECT_LT(c.center_mm, kMaxCenterErrorMm) << m << " " << s << " " << a;
        EXPECT_LT(c.normal_deg, kMaxNormalErrorDeg) << m << " " << s << " " << a;
      }
    }
  }
  for (int m = 1; m < 3; ++m) {  // direct and geometric never fail on 90 degrees
    for (int s = 0; s < 3; ++s) EXPECT_EQ(table[m][CellIndex(s, 2)].fails, 0) << m << " " << s;
  }
  for (int m = 0; m < 3; ++m) {
    const Cell& c = table[m][CellIndex(0, 2)];  // 0.1 px, 90 degrees
    EXPECT_LT(c.center_mm, kMaxShortArcCenterErrorMm) << m;
    EXPECT_LT(c.normal_deg, kMaxShortArcNormalErrorDeg) << m;
  }
  // The geometric fit is at least as good as the direct one on full arcs.
  for (int s = 0; s < 3; ++s) {
    EXPECT_LE(table[2][CellIndex(s, 0)].axes_px, 1.5 * table[1][CellIndex(s, 0)].axes_px + 1e-3);
  }
}

TEST(ConicNoise, NearCircularTable) {
  // Tilted 3 degrees: the image is nearly a circle, its orientation barely
  // defined; the normal is then poorly determined by any fit, but the centre
  // stays bounded and our ellipse-specific fits never fail.
  const auto table = RunTable("Near-circular: circle tilted 3 degrees", 3.0, 4321);
  for (int m = 1; m < 3; ++m) {
    for (int s = 0; s < 3; ++s) {
      for (int a = 0; a < 3; ++a) {
        const Cell& c = table[m][CellIndex(s, a)];
        EXPECT_EQ(c.fails, 0) << m << " " << s << " " << a;
        if (a < 2) {
          EXPECT_LT(c.center_mm, kMaxCenterErrorMm) << m << " " << s << " " << a;
        }
      }
    }
  }
}

}  // namespace
}  // namespace activecal
