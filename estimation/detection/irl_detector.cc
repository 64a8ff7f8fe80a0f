#include "estimation/detection/irl_detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "estimation/dataset/target_layout.h"
#include "estimation/detection/grey_image.h"
#include "estimation/detection/subpixel_edges.h"

namespace activecal {
namespace {

using Quad = std::array<Eigen::Vector2d, 4>;

struct Line2 {
  Eigen::Vector2d n;  // unit normal
  double c = 0.0;     // n . x = c
};

// Edge profiles keep this far (px) from the adjacent side: 3 sigma of a
// 0.8 px blur plus half a pixel.
constexpr double kCornerClearancePx = 3.0;


struct QuadCandidate {
  Quad corners;  // clockwise in the image (positive shoelace sum with v down)
  double area = 0.0;
  Eigen::Vector2d centroid;
};

double Shoelace(const Quad& q) {
  double s = 0.0;
  for (int i = 0; i < 4; ++i) {
    const auto& a = q[i];
    const auto& b = q[(i + 1) % 4];
    s += a.x() * b.y() - b.x() * a.y();
  }
  return s;
}

std::optional<Line2> FitLine(std::vector<Eigen::Vector2d> pts);

// Better initial corners than approxPolyDP's vertices (which are contour
// points, often on a corner's blurred chamfer): lines fitted to the contour
// points of each side's middle part, intersected. Keeps the vertices where a
// side has too few points.
Quad CornersFromContour(const std::vector<cv::Point>& contour, const Quad& vertices) {
  std::array<std::optional<Line2>, 4> lines;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d a = vertices[k], b = vertices[(k + 1) % 4];
    const double len = (b - a).norm();
    if (len < 1e-9) return vertices;
    const Eigen::Vector2d t = (b - a) / len;
    std::vector<Eigen::Vector2d> pts;
    for (const auto& p : contour) {
      const Eigen::Vector2d x(p.x, p.y);
      const double s = (x - a).dot(t);
      const double d = std::abs((x - a).x() * t.y() - (x - a).y() * t.x());
      if (s > 0.15 * len && s < 0.85 * len && d < 1.5) pts.push_back(x);
    }
    if (pts.size() >= 3) lines[k] = FitLine(pts);
  }
  Quad q = vertices;
  for (int k = 0; k < 4; ++k) {
    const auto& l1 = lines[(k + 3) % 4];
    const auto& l2 = lines[k];
    if (!l1 || !l2) continue;
    Eigen::Matrix2d m;
    m << l1->n.transpose(), l2->n.transpose();
    if (std::abs(m.determinant()) < 1e-3) continue;
    const Eigen::Vector2d x = m.inverse() * Eigen::Vector2d(l1->c, l2->c);
    if ((x - vertices[k]).norm() < 0.25 * (vertices[(k + 1) % 4] - vertices[k]).norm() + 1.0) q[k] = x;
  }
  return q;
}

// Dark outer contours that reduce to convex quadrilaterals.
std::vector<QuadCandidate> FindQuads(const cv::Mat& binary, const IrlDetectorOptions& options,
                                     int* cut_off) {
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(binary, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  std::vector<QuadCandidate> quads;
  for (size_t i = 0; i < contours.size(); ++i) {
    if (hierarchy[i][3] != -1) continue;  // a hole's boundary, not a dark region's
    const auto& c = contours[i];
    // The contour runs through the boundary pixels' centres; half the
    // perimeter (plus one) brings its area to the region's pixel count, which
    // matters for the area ratio of small squares.
    const double area = cv::contourArea(c) + 0.5 * cv::arcLength(c, true) + 1.0;
    if (area < options.min_small_area_px) continue;
    // A small square's pixelated contour may need a coarser approximation to
    // come down to four vertices; the quadrilateral must then still cover
    // the contour (a blob of another shape does not).
    std::vector<cv::Point> poly;
    const double perimeter = cv::arcLength(c, true);
    bool is_quad = false;
    for (double f : {0.04, 0.02, 0.06, 0.09}) {
      cv::approxPolyDP(c, poly, std::max(f * perimeter, 0.7), true);
      VLOG(2) << "contour area " << area << " -> " << poly.size() << " vertices at " << f;
      if (poly.size() == 4 && cv::isContourConvex(poly) &&
          std::abs(cv::contourArea(poly) - cv::contourArea(c)) < 0.1 * cv::contourArea(c) + 0.25 * perimeter) {
        is_quad = true;
        break;
      }
    }
    if (!is_quad) continue;
    bool touches = false;
    for (const auto& p : c) {
      if (p.x < options.border_px || p.y < options.border_px ||
          p.x >= binary.cols - options.border_px || p.y >= binary.rows - options.border_px) {
        touches = true;
        break;
      }
    }
    if (touches) {
      ++*cut_off;
      continue;
    }
    QuadCandidate q;
    for (int k = 0; k < 4; ++k) q.corners[k] = Eigen::Vector2d(poly[k].x, poly[k].y);
    q.corners = CornersFromContour(c, q.corners);
    if (Shoelace(q.corners) < 0) std::reverse(q.corners.begin(), q.corners.end());
    q.area = area;
    q.centroid = Eigen::Vector2d::Zero();
    for (const auto& p : q.corners) q.centroid += p / 4.0;
    quads.push_back(q);
  }
  return quads;
}

// Rotates q so that side `k` (corners k, k+1) becomes side `target`.
Quad RotateSide(const Quad& q, int k, int target) {
  Quad r;
  for (int i = 0; i < 4; ++i) r[(i - k + target + 8) % 4] = q[i];
  return r;
}

int SideNearest(const Quad& q, const Eigen::Vector2d& p) {
  int best = 0;
  double best_d = 1e300;
  for (int k = 0; k < 4; ++k) {
    const double d = (0.5 * (q[k] + q[(k + 1) % 4]) - p).norm();
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

// Largest residual (px) of the homography from the landmark's plane to the
// eight corners.
double HomographyResidual(const std::array<Eigen::Vector2d, 8>& corners) {
  const LandmarkSection model = Irl2001Landmark();
  std::vector<cv::Point2d> src, dst;
  for (int i = 0; i < 8; ++i) {
    src.emplace_back(model.points[i].x(), model.points[i].y());
    dst.emplace_back(corners[i].x(), corners[i].y());
  }
  const cv::Mat h = cv::findHomography(src, dst, 0);
  if (h.empty()) return 1e300;
  double worst = 0.0;
  for (int i = 0; i < 8; ++i) {
    const cv::Mat x = h * (cv::Mat_<double>(3, 1) << src[i].x, src[i].y, 1.0);
    const double w = x.at<double>(2);
    if (std::abs(w) < 1e-12) return 1e300;
    worst = std::max(worst, std::hypot(x.at<double>(0) / w - dst[i].x, x.at<double>(1) / w - dst[i].y));
  }
  return worst;
}

// Total least squares line, with one pass rejecting points beyond 3 robust sigmas.
std::optional<Line2> FitLine(std::vector<Eigen::Vector2d> pts) {
  for (int pass = 0; pass < 2; ++pass) {
    if (pts.size() < 3) return std::nullopt;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= pts.size();
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    Line2 l;
    l.n = es.eigenvectors().col(0);
    l.c = l.n.dot(mean);
    if (pass == 1) return l;
    std::vector<double> r;
    for (const auto& p : pts) r.push_back(std::abs(l.n.dot(p) - l.c));
    std::vector<double> sorted = r;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit = 3.0 * 1.4826 * sorted[sorted.size() / 2] + 1e-12;
    std::vector<Eigen::Vector2d> kept;
    for (size_t i = 0; i < pts.size(); ++i)
      if (r[i] <= limit) kept.push_back(pts[i]);
    pts = kept;
  }
  return std::nullopt;
}

// Sub-pixel edge refinement of one dark quadrilateral (kEdgeLines).
std::optional<Quad> RefineByEdgeLines(const cv::Mat& img, const Quad& initial,
                                      const IrlDetectorOptions& options, int* edge_points) {
  Quad q = initial;
  for (int iteration = 0; iteration < std::max(1, options.refinement_iterations); ++iteration) {
    double shortest = 1e300;
    for (int k = 0; k < 4; ++k) shortest = std::min(shortest, (q[(k + 1) % 4] - q[k]).norm());
    // Half-length of the profile across the edge: long enough to reach both
    // plateaus, short enough not to reach the opposite side.
    const double h = std::clamp(0.35 * shortest, 1.5, 3.0);
    std::array<Line2, 4> lines;
    int used = 0;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d a = q[k], b = q[(k + 1) % 4];
      const double len = (b - a).norm();
      const Eigen::Vector2d t = (b - a) / len;
      // Outward normal (towards the white) of a clockwise quad with v down.
      const Eigen::Vector2d n(t.y(), -t.x());
      // Stay clear of the corners, where the neighbouring side's blur enters:
      // the profile's inner end must stay kCornerClearance px from the
      // adjacent side, which at a corner of angle alpha takes s sin(alpha).
      const auto clearance = [&](const Eigen::Vector2d& corner, const Eigen::Vector2d& other) {
        const Eigen::Vector2d d = (other - corner).normalized();
        const double sin_alpha = std::max(0.3, std::abs(d.x() * t.y() - d.y() * t.x()));
        // Tiny squares (a side under 15 px) cannot afford the full clearance.
        return std::min(kCornerClearancePx, 0.2 * len) / sin_alpha;
      };
      const double margin_a = std::min(0.4 * len, clearance(a, q[(k + 3) % 4]));
      const double margin_b = std::min(0.4 * len, clearance(b, q[(k + 2) % 4]));
      std::vector<Eigen::Vector2d> pts;
      for (double s = margin_a; s <= len - margin_b; s += 0.25) {
        const Eigen::Vector2d p = a + s * t;
        const auto e = StepEdgeOffset(img, p, n, h);
        if (!e) continue;
        pts.push_back(p + *e * n);
      }
      used += static_cast<int>(pts.size());
      if (options.camera) {
        for (auto& p : pts) {
          const auto xn = PixelToNormalized(*options.camera, p);
          if (!xn) return std::nullopt;
          p = *xn;
        }
      }
      const auto line = FitLine(pts);
      if (!line) return std::nullopt;
      lines[k] = *line;
    }
    Quad refined;
    for (int k = 0; k < 4; ++k) {
      const Line2& l1 = lines[(k + 3) % 4];  // side ending at corner k
      const Line2& l2 = lines[k];            // side starting at corner k
      Eigen::Matrix2d m;
      m << l1.n.transpose(), l2.n.transpose();
      if (std::abs(m.determinant()) < 1e-9) return std::nullopt;
      const Eigen::Vector2d x = m.inverse() * Eigen::Vector2d(l1.c, l2.c);
      refined[k] = options.camera ? options.camera->NormalizedToPixel(x.x(), x.y()) : x;
    }
    q = refined;
    *edge_points = used;
  }
  return q;
}

Quad RefineByCornerSubPix(const cv::Mat& grey, const Quad& initial) {
  double shortest = 1e300;
  for (int k = 0; k < 4; ++k) shortest = std::min(shortest, (initial[(k + 1) % 4] - initial[k]).norm());
  const int half = std::clamp(static_cast<int>(std::lround(0.3 * shortest)), 2, 6);
  std::vector<cv::Point2f> pts;
  for (const auto& p : initial) pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  cv::cornerSubPix(grey, pts, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
  Quad q;
  for (int k = 0; k < 4; ++k) q[k] = Eigen::Vector2d(pts[k].x, pts[k].y);
  return q;
}

struct Candidate {
  int big = -1, small = -1;
  std::array<Eigen::Vector2d, 8> corners;
  double residual = 0.0;
  double big_area = 0.0;
};

}  // namespace

StatusOr<IrlDetection> DetectIrlLandmark(const cv::Mat& image, const IrlDetectorOptions& options) {
  auto converted = GreyImage(image);
  if (!converted.ok()) return converted.status();
  const cv::Mat grey = std::move(converted).value();

  // Segmentations tried in turn; the first that yields exactly one landmark wins.
  std::vector<cv::Mat> binaries;
  {
    cv::Mat b;
    cv::threshold(grey, b, 0, 255, cv::THRESH_BINARY_INV | cv::THRESH_OTSU);
    binaries.push_back(b);
    const int min_dim = std::min(grey.cols, grey.rows);
    for (int block : {min_dim / 8, min_dim / 3}) {
      block = std::max(3, block | 1);
      cv::adaptiveThreshold(grey, b, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY_INV, block, 10);
      binaries.push_back(b.clone());
    }
  }

  int cut_off = 0, quads_seen = 0, pairs_seen = 0;
  double best_failed_residual = 1e300;
  std::vector<Candidate> found;
  for (const cv::Mat& binary : binaries) {
    const std::vector<QuadCandidate> quads = FindQuads(binary, options, &cut_off);
    quads_seen += static_cast<int>(quads.size());
    found.clear();
    for (size_t i = 0; i < quads.size(); ++i) {
      for (size_t j = 0; j < quads.size(); ++j) {
        if (i == j) continue;
        const QuadCandidate& big = quads[i];
        const QuadCandidate& small = quads[j];
        const double ratio = big.area / small.area;
        VLOG(2) << "pair " << i << "," << j << ": ratio " << ratio;
        if (ratio < options.min_area_ratio || ratio > options.max_area_ratio) continue;
        const double dist = (big.centroid - small.centroid).norm() / std::sqrt(big.area);
        VLOG(2) << "pair " << i << "," << j << ": centre distance " << dist;
        if (dist < options.min_center_distance || dist > options.max_center_distance) continue;
        ++pairs_seen;
        const Quad b = RotateSide(big.corners, SideNearest(big.corners, small.centroid), 1);
        const Quad s = RotateSide(small.corners, SideNearest(small.corners, big.centroid), 3);
        Candidate c;
        c.big = static_cast<int>(i);
        c.small = static_cast<int>(j);
        c.big_area = big.area;
        for (int k = 0; k < 4; ++k) {
          c.corners[k] = b[k];
          c.corners[4 + k] = s[k];
        }
        c.residual = HomographyResidual(c.corners);
        const double tolerance =
            std::max(options.homography_tolerance_px, options.homography_tolerance_rel * std::sqrt(big.area));
        VLOG(2) << "pair " << i << "," << j << ": homography residual " << c.residual;
        if (c.residual > tolerance) {
          best_failed_residual = std::min(best_failed_residual, c.residual);
          continue;
        }
        found.push_back(c);
      }
    }
    if (!found.empty()) break;
  }

  if (found.empty()) {
    std::ostringstream why;
    why << "landmark not found: ";
    if (pairs_seen > 0) {
      why << "no big/small square pair passed the homography check (best residual "
          << best_failed_residual << " px)";
    } else if (quads_seen == 0 && cut_off > 0) {
      why << "the only dark quadrilaterals are cut off by the image border";
    } else if (quads_seen == 0) {
      why << "no dark convex quadrilaterals";
    } else {
      why << "no pair of dark quadrilaterals with area ratio about 4"
          << (cut_off > 0 ? " (some are cut off by the image border)" : "");
    }
    return Status::Error(why.str());
  }
  if (found.size() > 1) {
    std::ostringstream why;
    why << "landmark ambiguous: " << found.size() << " big/small square pairs fit";
    return Status::Error(why.str());
  }

  const Candidate& c = found.front();
  IrlDetection det;
  std::array<Eigen::Vector2d, 8> corners = c.corners;
  if (options.refinement != CornerRefinement::kNone) {
    cv::Mat grey_f;
    grey.convertTo(grey_f, CV_32F);
    for (int sq = 0; sq < 2; ++sq) {
      Quad initial;
      for (int k = 0; k < 4; ++k) initial[k] = c.corners[4 * sq + k];
      Quad refined;
      if (options.refinement == CornerRefinement::kEdgeLines) {
        int edge_points = 0;
        const auto r = RefineByEdgeLines(grey_f, initial, options, &edge_points);
        if (!r) return Status::Error("landmark found but its edges could not be fitted");
        refined = *r;
        det.edge_points += edge_points;
      } else {
        refined = RefineByCornerSubPix(grey, initial);
      }
      for (int k = 0; k < 4; ++k) {
        if ((refined[k] - initial[k]).norm() >
            std::max(options.max_refinement_shift_px,
                     options.max_refinement_shift_rel * (initial[(k + 1) % 4] - initial[k]).norm()))
          return Status::Error("landmark found but the refinement moved corner " + std::to_string(4 * sq + k) +
                               " implausibly far (" + std::to_string((refined[k] - initial[k]).norm()) + " px)");
        corners[4 * sq + k] = refined[k];
      }
    }
  }
  if (options.refinement != CornerRefinement::kNone) {
    // Final check on the refined corners (undistorted when the camera is
    // known, so that lens distortion does not count as a misfit).
    std::array<Eigen::Vector2d, 8> check = corners;
    if (options.camera) {
      const double f = options.camera->fx();
      for (auto& p : check) {
        const auto xn = PixelToNormalized(*options.camera, p);
        if (!xn) return Status::Error("landmark found but its corners cannot be undistorted");
        p = f * *xn;
      }
    }
    const double residual = HomographyResidual(check);
    const double tolerance = std::max(options.refined_tolerance_px,
                                      options.refined_tolerance_rel * std::sqrt(found.front().big_area));
    det.homography_max_residual_px = residual;
    if (residual > tolerance) {
      std::ostringstream why;
      why << "landmark not found: the refined corners fail the homography check (residual " << residual
          << " px, tolerance " << tolerance << " px)";
      return Status::Error(why.str());
    }
  }
  for (int i = 0; i < 8; ++i) det.points.push_back({i, corners[i]});
  for (int i = 0; i < 8; ++i) {
    const int sq = i / 4, k = i % 4;
    det.segments.push_back({i, corners[4 * sq + k], corners[4 * sq + (k + 1) % 4]});
  }
  return det;
}

}  // namespace activecal
