#include "estimation/report/report_overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "estimation/io/image_codec.h"
#include "estimation/detection/image_file.h"

namespace activecal::report {
namespace {

namespace fs = std::filesystem;

// Overlays wider than this are drawn scaled down (the insets keep the full
// resolution).
constexpr int kMaxOverlayWidth = 1600;
// The worst feature's inset: a crop of about 1/16 of the image's shorter
// side, shown at about 0.4 of it.
constexpr double kWorstCropOfSide = 1.0 / 16.0;
constexpr double kInsetOfSide = 0.4;
// The landmark gets its own inset when it spans less than this of the image.
constexpr double kSmallLandmark = 0.3;

const cv::Scalar kGreen(0, 200, 0), kRed(40, 40, 255), kYellow(0, 215, 255), kWhite(255, 255, 255),
    kFlagRed(40, 39, 214);

cv::Point2f Cv(const Eigen::Vector2d& p) { return {static_cast<float>(p.x()), static_cast<float>(p.y())}; }

std::string Num(double v, int digits) { return FormatFixed(v, digits); }

std::string Short(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

// Draws onto `canvas` through p -> (p - origin) * scale, so that one drawing
// serves the image and each inset. `vector_scale` magnifies the residuals.
class Painter {
 public:
  Painter(const ReportInput& in, const ReportModel& m, const Observation& o, const std::vector<int>& features)
      : in_(in), m_(m), o_(o), features_(features), model_(*in.dataset, in.refined->summary.estimate, o) {}

  // `vector_scale`: how many times its length a residual is drawn, in image
  // pixels (the insets draw it as long on screen as the full image does).
  void Draw(cv::Mat& canvas, const Eigen::Vector2d& origin, double scale, double thickness, double vector_scale) const {
    const auto at = [&](const Eigen::Vector2d& p) { return Cv((p - origin) * scale); };
    const int t = std::max(1, static_cast<int>(std::lround(thickness)));
    const double glyph = std::max(3.0, 3.0 * thickness) * std::clamp(scale, 1.0, 2.5);
    for (const SegmentObservation& s : o_.segments) {
      cv::line(canvas, at(s.uv1), at(s.uv2), kGreen, t, cv::LINE_AA);
      Polyline(canvas, model_.SegmentLine(s.id, 0.0), false, at, t);
    }
    for (const ConicObservation& c : o_.conics) {
      for (const auto& q : c.edge) cv::circle(canvas, at(q), t, kGreen, cv::FILLED, cv::LINE_AA);
      Polyline(canvas, c.kind == ConicObservation::Kind::kCircle ? model_.CircleOutline(c.id)
                                                                 : model_.SphereOutline(c.id),
               true, at, t);
    }
    for (const PointObservation& p : o_.points) {
      cv::circle(canvas, at(p.uv), static_cast<int>(glyph + 1), kGreen, t, cv::LINE_AA);
      Eigen::Vector2d uv;
      if (model_.Point(p.id, &uv))
        cv::drawMarker(canvas, at(uv), kRed, cv::MARKER_CROSS, static_cast<int>(2 * glyph + 1), t, cv::LINE_AA);
    }
    for (int f : features_) {
      const FeatureResidual& fr = m_.features[f];
      for (const ResidualVector& v : fr.vectors) {
        const cv::Point2f a = at(v.at), b = at(Eigen::Vector2d(v.at + vector_scale * v.offset));
        if (cv::norm(b - a) >= 1.0) cv::arrowedLine(canvas, a, b, kYellow, t, cv::LINE_AA, 0, 0.25);
      }
      if (fr.outlier && !fr.vectors.empty())
        cv::circle(canvas, at(fr.vectors.front().at), static_cast<int>(4 * glyph), kFlagRed, t + 1, cv::LINE_AA);
    }
  }

 private:
  template <typename At>
  void Polyline(cv::Mat& canvas, const std::vector<Eigen::Vector2d>& poly, bool closed, const At& at, int t) const {
    if (poly.size() < 2) return;
    std::vector<cv::Point> pts;
    // Sub-pixel coordinates in 8 fractional bits.
    for (const auto& p : poly) {
      const cv::Point2f q = at(p);
      pts.emplace_back(static_cast<int>(std::lround(q.x * 256)), static_cast<int>(std::lround(q.y * 256)));
    }
    cv::polylines(canvas, pts, closed, kRed, t, cv::LINE_AA, 8);
  }

  const ReportInput& in_;
  const ReportModel& m_;
  const Observation& o_;
  const std::vector<int>& features_;
  ModelProjector model_;
};

void Text(cv::Mat& img, const std::string& s, cv::Point at, double size, const cv::Scalar& colour) {
  const int thickness = std::max(1, static_cast<int>(std::lround(size * 1.6)));
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, size, cv::Scalar(0, 0, 0), thickness + 2, cv::LINE_AA);
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, size, colour, thickness, cv::LINE_AA);
}

// The image corners ordered by distance from `p`, farthest first.
std::vector<int> CornersAwayFrom(const Eigen::Vector2d& p, int w, int h) {
  std::vector<int> c = {0, 1, 2, 3};  // top-left, top-right, bottom-left, bottom-right
  const auto corner = [&](int k) { return Eigen::Vector2d(k & 1 ? w : 0, k & 2 ? h : 0); };
  std::sort(c.begin(), c.end(), [&](int a, int b) { return (corner(a) - p).norm() > (corner(b) - p).norm(); });
  return c;
}

cv::Rect InsetRect(int corner, int side_w, int side_h, int w, int h) {
  return cv::Rect(corner & 1 ? w - side_w : 0, corner & 2 ? h - side_h : 0, side_w, side_h);
}

// Copies a magnified crop of `raw` around `box` (image pixels) into `img` at
// `where`, draws the model on it and frames both.
void Inset(const cv::Mat& raw, cv::Mat& img, const cv::Rect& box, const cv::Rect& where, double display,
           double vector_scale, const Painter& painter, const std::string& label, double text) {
  if (box.area() <= 0 || where.area() <= 0) return;
  const double scale = std::min(double(where.width) / box.width, double(where.height) / box.height);
  cv::Mat inset;
  cv::resize(raw(box), inset, cv::Size(where.width, where.height), 0, 0, cv::INTER_LINEAR);
  // Pixel j of the crop covers [j - 0.5, j + 0.5] of the image, so the
  // inset's origin is box.tl - 0.5.
  painter.Draw(inset, Eigen::Vector2d(box.x - 0.5, box.y - 0.5), scale, 1.0, vector_scale * display / scale);
  inset.copyTo(img(where));
  cv::rectangle(img, where, kWhite, 2);
  const cv::Rect shown(static_cast<int>(box.x * display), static_cast<int>(box.y * display),
                       std::max(1, static_cast<int>(box.width * display)),
                       std::max(1, static_cast<int>(box.height * display)));
  cv::rectangle(img, shown, kWhite, 1);
  const cv::Point from(shown.x + shown.width / 2, shown.y + shown.height / 2);
  const cv::Point to(std::clamp(from.x, where.x, where.x + where.width), std::clamp(from.y, where.y, where.y + where.height));
  cv::line(img, from, to, kWhite, 1, cv::LINE_AA);
  // The label inside the inset's top edge, on a dark band.
  const int band = static_cast<int>(18 * text);
  cv::Mat top = img(cv::Rect(where.x, where.y, where.width, std::min(band, where.height)));
  top = 0.35 * top;
  double size = 0.42 * text;
  int baseline = 0;
  while (size > 0.25 && cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, size, 2, &baseline).width > where.width - 8)
    size *= 0.9;
  Text(img, label, cv::Point(where.x + 4, where.y + band - static_cast<int>(5 * text)), size, kWhite);
}

}  // namespace

StatusOr<std::string> RenderOverlay(const ReportInput& in, const ReportModel& m, size_t i,
                                    const std::vector<int>& features) {
  const Dataset& d = *in.dataset;
  const Observation& o = d.observations[i];
  const fs::path path = fs::path(o.image).is_absolute() ? fs::path(o.image) : fs::path(in.dataset_dir) / o.image;
  // Through the input guard and the header check (a feature dataset's image
  // was never read before).
  const StatusOr<cv::Mat> read = ReadGreyImageFile(path.string(), d.camera.width, d.camera.height);
  if (!read.ok()) return Status::Error(path.string() + ": " + read.message() + ", overlay left out");
  const cv::Mat& grey = *read;
  cv::Mat raw;
  cv::cvtColor(grey, raw, cv::COLOR_GRAY2BGR);
  const int w = raw.cols, h = raw.rows;
  const double display = std::min(1.0, double(kMaxOverlayWidth) / w);
  cv::Mat img;
  if (display < 1.0) {
    cv::resize(raw, img, cv::Size(), display, display, cv::INTER_AREA);
  } else {
    img = raw.clone();
  }
  const double text = std::max(1.0, img.cols / 640.0);
  const Painter painter(in, m, o, features);
  // Pixel u of the image lands on (u + 0.5) display - 0.5 of the picture.
  painter.Draw(img, Eigen::Vector2d::Constant(-0.5 + 0.5 / display), display, text, m.vector_scale);

  // The worst feature's inset, in the corner farthest from it.
  const ImageResidual& ir = m.images[i];
  Eigen::Vector2d worst_at(w / 2.0, h / 2.0);
  std::string worst_label;
  if (ir.worst_feature >= 0 && !m.features[ir.worst_feature].vectors.empty()) {
    const FeatureResidual& f = m.features[ir.worst_feature];
    const ResidualVector* v = &f.vectors.front();
    for (const ResidualVector& x : f.vectors)
      if (x.offset.norm() > v->offset.norm()) v = &x;
    worst_at = v->at;
    worst_label = "worst: " + f.label + ", " + Num(f.rms_px, 3) + " px";
  }
  std::vector<Eigen::Vector2d> extent;
  for (const auto& s : o.segments) extent.push_back(s.uv1), extent.push_back(s.uv2);
  for (const auto& c : o.conics) extent.insert(extent.end(), c.edge.begin(), c.edge.end());
  for (const auto& p : o.points) extent.push_back(p.uv);
  const int side = std::min(w, h);
  const int inset_side = static_cast<int>(kInsetOfSide * std::min(img.cols, img.rows));
  std::vector<int> corners = CornersAwayFrom(worst_at * display, img.cols, img.rows);
  if (!worst_label.empty()) {
    const int crop = std::clamp(static_cast<int>(std::lround(kWorstCropOfSide * side)), 16, 96);
    cv::Rect box(static_cast<int>(std::lround(worst_at.x())) - crop / 2,
                 static_cast<int>(std::lround(worst_at.y())) - crop / 2, crop, crop);
    box &= cv::Rect(0, 0, w, h);
    const double mag = double(inset_side) / crop;
    Inset(raw, img, box, InsetRect(corners[0], inset_side, inset_side, img.cols, img.rows), display,
          m.vector_scale, painter, worst_label + ", x" + Num(mag, 1), text);
  }
  // The whole landmark, when it is small in the image, in the next corner.
  if (!extent.empty()) {
    Eigen::Vector2d lo = extent.front(), hi = extent.front();
    for (const auto& p : extent) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const Eigen::Vector2d size = hi - lo;
    if (size.x() < kSmallLandmark * w && size.y() < kSmallLandmark * h) {
      const double margin = std::max(6.0, size.maxCoeff() / 6);
      cv::Rect box(static_cast<int>(lo.x() - margin), static_cast<int>(lo.y() - margin),
                   static_cast<int>(size.x() + 2 * margin), static_cast<int>(size.y() + 2 * margin));
      box &= cv::Rect(0, 0, w, h);
      if (box.area() > 0) {
        const double aspect = double(box.width) / box.height;
        const int iw = aspect >= 1 ? inset_side : static_cast<int>(inset_side * aspect);
        const int ih = aspect >= 1 ? static_cast<int>(inset_side / aspect) : inset_side;
        const double mag = double(iw) / box.width;
        if (mag > 1.5) {
          const int corner = worst_label.empty() ? corners[0] : corners[1];
          Inset(raw, img, box, InsetRect(corner, iw, ih, img.cols, img.rows), display, m.vector_scale, painter,
                "landmark, x" + Num(mag, 1), text);
        }
      }
    }
  }
  if (ir.flagged) cv::rectangle(img, cv::Rect(0, 0, img.cols, img.rows), kFlagRed, std::max(3, int(3 * text)));

  // The strip below: what this image is, and what the colours mean.
  const int line = static_cast<int>(22 * text);
  cv::Mat canvas(img.rows + 2 * line + 8, img.cols, CV_8UC3, cv::Scalar(40, 40, 40));
  img.copyTo(canvas(cv::Rect(0, 0, img.cols, img.rows)));
  std::string first = "#" + std::to_string(i) + "  " + fs::path(o.image).filename().string() + "  station " +
                      std::to_string(o.station) + "  RMS " + Num(ir.rms_px, 3) + " px";
  if (ir.flagged) first += "  stands out: " + ir.why_short;
  Text(canvas, first, cv::Point(6, img.rows + line - 4), 0.5 * text, ir.flagged ? cv::Scalar(90, 90, 255) : kWhite);
  // The scale bar at the right end of the second line, its legend before it.
  const double bar = RoundDown125(0.1 * img.cols / (m.vector_scale * display));
  const int bar_px = static_cast<int>(std::lround(bar * m.vector_scale * display));
  const std::string legend = "green: detected  red: refined model  yellow: residual x" + Short(m.vector_scale) +
                             ", bar " + Short(bar) + " px:";
  const int y2 = img.rows + 2 * line;
  Text(canvas, legend, cv::Point(6, y2 - 2), 0.5 * text, kWhite);
  int baseline = 0;
  const int text_width = cv::getTextSize(legend, cv::FONT_HERSHEY_SIMPLEX, 0.5 * text,
                                         std::max(1, static_cast<int>(std::lround(0.8 * text))) + 2, &baseline)
                             .width;
  const int x0 = std::min(canvas.cols - bar_px - 6, 14 + text_width);
  cv::line(canvas, cv::Point(x0, y2 - line / 3), cv::Point(x0 + bar_px, y2 - line / 3), kYellow,
           std::max(2, static_cast<int>(2 * text)));
  // No parameters: OpenCV's fast path (the Sub filter at zlib's best speed),
  // twice as fast as any explicit compression level and the bulk of an
  // overlay's time.
  const StatusOr<std::vector<unsigned char>> png = EncodeImage(".png", canvas);
  if (!png.ok())
    return Status::Error("overlay of observation " + std::to_string(i) + " cannot be encoded: " + png.message());
  return std::string(png->begin(), png->end());
}

}  // namespace activecal::report
