#include "estimation/dataset/camera_formats.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <sstream>
#include <utility>

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include "estimation/io/input_guard.h"
#include "estimation/dataset/pose_formats.h"
#include "estimation/io/strict_number.h"
#include "estimation/io/yaml_reader.h"

namespace activecal {

StatusOr<std::optional<std::array<double, 5>>> VispCameraXml(const std::string& path, std::string xml) {
  for (size_t open = xml.find("<!--"); open != std::string::npos; open = xml.find("<!--", open)) {
    const size_t close = xml.find("-->", open + 4);
    if (close == std::string::npos) return Status::Error(path + ": an XML comment is not closed");
    xml.erase(open, close + 3 - open);
  }
  const auto count = [&xml](const std::string& what) {
    size_t n = 0;
    for (size_t at = xml.find(what); at != std::string::npos; at = xml.find(what, at + 1)) ++n;
    return n;
  };
  if (count("<px>") == 0) return std::optional<std::array<double, 5>>();
  if (count("<camera>") > 1)
    return Status::Error(path + ": " + std::to_string(count("<camera>")) +
                         " camera models in one file; keep the one for these images");
  std::array<double, 5> v = {0, 0, 0, 0, 0};
  const char* names[5] = {"px", "py", "u0", "v0", "kud"};
  for (int i = 0; i < 5; ++i) {
    const std::string open = std::string("<") + names[i] + ">", close = std::string("</") + names[i] + ">";
    const size_t n = count(open);
    if (n == 0 && i == 4) break;  // no distortion given
    if (n != 1)
      return Status::Error(path + ": <" + names[i] + "> " + (n ? "given " + std::to_string(n) + " times" : "missing"));
    const size_t start = xml.find(open) + open.size(), end = xml.find(close, start);
    if (end == std::string::npos) return Status::Error(path + ": <" + names[i] + "> is not closed");
    std::string text = xml.substr(start, end - start);
    const size_t first = text.find_first_not_of(" \t\r\n"), last = text.find_last_not_of(" \t\r\n");
    text = first == std::string::npos ? "" : text.substr(first, last - first + 1);
    double value = 0.0;
    if (const NumberSyntax syntax = ParseDecimalNumber(text, &value); syntax != NumberSyntax::kOk)
      return Status::Error(path + ": <" + names[i] + ">: " + NumberSyntaxMessage(syntax, text, "number"));
    v[i] = value;
  }
  return std::optional<std::array<double, 5>>(v);
}

std::array<double, 5> FitOpenCvDistortion(BrownConradyVariant variant, const std::array<double, 5>& c, double fx,
                                          double fy, double cx, double cy, int width, int height, double* worst_px) {
  // The Brown-Conrady polynomial on normalised (x, y), OpenCV's coefficient
  // order (k1, k2, p1, p2, k3); `modified` takes the tangential terms at the
  // radially scaled point with the unscaled radius (librealsense's
  // rs2_project_point_to_pixel).
  const auto apply = [&c](double x, double y, bool modified) {
    const double r2 = x * x + y * y;
    const double f = 1 + c[0] * r2 + c[1] * r2 * r2 + c[4] * r2 * r2 * r2;
    const double sx = x * f, sy = y * f;
    const double tx = modified ? sx : x, ty = modified ? sy : y;
    return Eigen::Vector2d(sx + 2 * c[2] * tx * ty + c[3] * (r2 + 2 * tx * tx),
                           sy + 2 * c[3] * tx * ty + c[2] * (r2 + 2 * ty * ty));
  };
  const double w = width > 0 ? width : 2 * cx + 1, h = height > 0 ? height : 2 * cy + 1;
  constexpr int kGrid = 25;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> pairs;  // (undistorted, distorted)
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const Eigen::Vector2d p((i * (w - 1) / (kGrid - 1) - cx) / fx, (j * (h - 1) / (kGrid - 1) - cy) / fy);
      if (variant == BrownConradyVariant::kInverse) {
        pairs.emplace_back(apply(p.x(), p.y(), false), p);  // p is where a point is seen
      } else {
        pairs.emplace_back(p, apply(p.x(), p.y(), true));  // p is where it would be without the lens
      }
    }
  }
  // OpenCV's model is linear in its coefficients given the undistorted point:
  // d - u = u (k1 r^2 + k2 r^4 + k3 r^6) + tangential(p1, p2); rows in pixels.
  Eigen::MatrixXd a(2 * pairs.size(), 5);
  Eigen::VectorXd b(2 * pairs.size());
  for (size_t n = 0; n < pairs.size(); ++n) {
    const double x = pairs[n].first.x(), y = pairs[n].first.y(), r2 = x * x + y * y;
    a.row(2 * n) << fx * x * r2, fx * x * r2 * r2, fx * 2 * x * y, fx * (r2 + 2 * x * x), fx * x * r2 * r2 * r2;
    a.row(2 * n + 1) << fy * y * r2, fy * y * r2 * r2, fy * (r2 + 2 * y * y), fy * 2 * x * y, fy * y * r2 * r2 * r2;
    b(2 * n) = fx * (pairs[n].second.x() - x);
    b(2 * n + 1) = fy * (pairs[n].second.y() - y);
  }
  const Eigen::VectorXd k = a.colPivHouseholderQr().solve(b);
  const Eigen::VectorXd e = a * k - b;
  double worst = 0.0;
  for (size_t n = 0; n < pairs.size(); ++n) worst = std::max(worst, std::hypot(e(2 * n), e(2 * n + 1)));
  if (worst_px != nullptr) *worst_px = worst;
  return {k(0), k(1), k(2), k(3), k(4)};
}

namespace {

// Keys compared without case, '_', '-' or spaces: "cameraMatrix",
// "camera_matrix" and "CameraMatrix" are one name.
std::string Normalised(const std::string& key) {
  std::string out;
  for (const char ch : key) {
    if (ch == '_' || ch == '-' || ch == ' ') continue;
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  }
  return out;
}

bool OneOf(const std::string& normalised, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    if (normalised == n) return true;
  }
  return false;
}

const std::initializer_list<const char*> kMatrixKeys = {
    "cameramatrix", "k", "m", "mtx", "intrinsic", "intrinsics", "intrinsicmatrix", "kmatrix", "cammatrix"};
const std::initializer_list<const char*> kDistortionKeys = {
    "distortioncoefficients", "distortioncoeffs", "distortioncoeff", "distcoeffs", "distcoeff", "distortion",
    "dist", "d", "coeffs", "distortionparameters"};
constexpr const char* kExpected =
    "expected an OpenCV FileStorage camera matrix (camera_matrix, cameraMatrix, K, M, mtx, Intrinsic), ROS "
    "camera_info, a Kalibr camchain (cam0: intrinsics [fu, fv, pu, pv]), RealSense JSON (fx, fy, ppx, ppy) or fx, "
    "fy, cx, cy";

// One camera as a file describes it, before conversion.
struct Found {
  std::string where;   // key path of its mapping ("" the top level)
  std::string format;  // what it was read as
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;  // as given
  std::string distortion_key;      // where, for messages
  std::string model;               // the distortion model as given ("" absent)
  std::string model_key;
  int width = 0, height = 0;
};

// A 3 x 3 camera matrix: {rows: 3, cols: 3, data: [9]} (OpenCV FileStorage,
// camera_info), 9 numbers, or 3 rows of 3.
Eigen::Matrix3d Matrix3(const yaml::Node& n) {
  Eigen::Matrix3d k;
  if (n.IsMap()) {
    // rows and cols, where given, say what the data are: 3 x 3 here.
    for (const char* key : {"rows", "cols"}) {
      if (!n.Has(key)) continue;
      const yaml::Node d = n.Required(key);
      if (d.Integer() != 3) yaml::Fail(d.path(), "must be 3 (a 3 x 3 camera matrix), got " + std::to_string(d.Integer()));
    }
    const Eigen::VectorXd data = n.Required("data").Numbers(9, "a 3 x 3 matrix");
    for (int i = 0; i < 9; ++i) k(i / 3, i % 3) = data(i);
    return k;
  }
  n.RequireSequence();
  if (n.Size() == 3 && n[0].IsSequence()) {
    for (int r = 0; r < 3; ++r) k.row(r) = n[r].Numbers(3, "3 rows of 3 numbers").transpose();
    return k;
  }
  const Eigen::VectorXd data = n.Numbers(9, "a 3 x 3 matrix (9 numbers, 3 rows of 3 or {rows, cols, data})");
  for (int i = 0; i < 9; ++i) k(i / 3, i % 3) = data(i);
  return k;
}

// fx, fy, cx, cy from a camera matrix; a transposed one (the principal
// point in the bottom row) and one with skew named.
void FromMatrix(const Eigen::Matrix3d& k, const std::string& key, Found* f) {
  if (k(2, 0) != 0.0 || k(2, 1) != 0.0 || k(2, 2) != 1.0) {
    const bool transposed = k(0, 2) == 0.0 && k(1, 2) == 0.0 && k(2, 2) == 1.0;
    yaml::Fail(key, transposed ? "its last row is not 0 0 1 but its last column is: the matrix is written column by "
                                 "column (transpose it)"
                               : "not a camera matrix (its last row must be 0 0 1)");
  }
  if (k(1, 0) != 0.0 || k(0, 1) != 0.0) yaml::Fail(key, "a camera matrix with skew is not supported (K[0][1] must be 0)");
  f->fx = k(0, 0);
  f->fy = k(1, 1);
  f->cx = k(0, 2);
  f->cy = k(1, 2);
}

// The mapping's keys by normalised name; two keys of one name refused.
std::vector<std::pair<std::string, std::string>> KeysOf(const yaml::Node& m) {
  std::vector<std::pair<std::string, std::string>> out;  // (normalised, as written)
  for (const std::string& key : m.Keys()) {
    const std::string n = Normalised(key);
    for (const auto& [other_n, other] : out) {
      if (other_n == n)
        yaml::Fail(yaml::Join(m.path(), key), "given twice, also as '" + PrintableValue(other) + "' (the same name)");
    }
    out.emplace_back(n, key);
  }
  return out;
}

bool IsScalar(const std::optional<yaml::Node>& n) { return n && !n->IsMap() && !n->IsSequence() && !n->IsNull(); }

// The camera a mapping describes itself, or nullopt when it names none.
std::optional<Found> CameraAt(const yaml::Node& m) {
  const auto keys = KeysOf(m);
  const auto find = [&](std::initializer_list<const char*> names) -> std::optional<yaml::Node> {
    for (const auto& [n, key] : keys) {
      if (OneOf(n, names)) return m.Optional(key.c_str());
    }
    return std::nullopt;
  };
  // The projection first: another model's numbers are not a pinhole's.
  // (A device's name under camera_model, "D435", is no projection: ignored.)
  if (const auto model = find({"cameramodel", "projectionmodel"}); IsScalar(model)) {
    if (OneOf(Normalised(model->String()), {"omni", "ds", "eucm", "doublesphere", "fisheye", "equidistant",
                                            "kannalabrandt", "kannalabrandt4", "fov", "mei", "unified", "ocam",
                                            "scaramuzza", "equirectangular", "spherical"}))
      yaml::Fail(model->path(), "'" + PrintableValue(model->String()) +
                                   "' is not supported (pinhole; an omnidirectional or fisheye projection is not "
                                   "the paper's camera)");
  }
  Found f;
  f.where = m.path();
  std::string matrix_key;
  for (const auto& [n, key] : keys) {
    if (!OneOf(n, kMatrixKeys)) continue;
    const yaml::Node v = m.Optional(key.c_str());
    if (!v.IsMap() && !v.IsSequence()) continue;  // a gain called K, a scalar
    if (v.IsMap() && !v.Has("data")) continue;    // a mapping of fx, fy, ... (found below it)
    if (!matrix_key.empty())
      yaml::Fail(v.path(), "a second camera matrix (also '" + PrintableValue(matrix_key) + "'): keep one");
    matrix_key = key;
    if (v.IsSequence() && v.Size() == 4 && (n == "intrinsics" || n == "intrinsic")) {
      // Kalibr: [fu, fv, pu, pv].
      const Eigen::VectorXd p = v.Numbers(4);
      f.fx = p(0);
      f.fy = p(1);
      f.cx = p(2);
      f.cy = p(3);
      f.format = "Kalibr camchain";
    } else {
      FromMatrix(Matrix3(v), v.path(), &f);
      f.format = n == "cameramatrix" && v.IsMap() && find({"distortionmodel"}).has_value() ? "ROS camera_info"
                                                                                 : "camera matrix '" + key + "'";
    }
  }
  if (matrix_key.empty()) {
    const auto fx = find({"fx", "fu"}), fy = find({"fy", "fv"}), cx = find({"cx", "ppx", "u0", "pu", "cu"}),
               cy = find({"cy", "ppy", "v0", "pv"});
    if (!IsScalar(fx) || !IsScalar(fy)) return std::nullopt;
    if (!cx || !cy) yaml::Fail(m.path(), "fx and fy given without the principal point (cx, cy or ppx, ppy)");
    f.fx = fx->Number();
    f.fy = fy->Number();
    f.cx = cx->Number();
    f.cy = cy->Number();
    f.format = find({"ppx"}) ? "RealSense JSON (fx, fy, ppx, ppy)" : "fx, fy, cx, cy";
  }
  if (const auto model = find({"distortionmodel", "model"}); IsScalar(model)) {
    f.model = model->String();
    f.model_key = model->path();
  }
  // Distortion: a list (or {data}) under one of the usual keys, or named
  // coefficients k1, k2, p1, p2, k3 (k4-k6 must then be 0).
  for (const auto& [n, key] : keys) {
    if (!OneOf(n, kDistortionKeys)) continue;
    const yaml::Node v = m.Optional(key.c_str());
    if (v.IsNull()) continue;
    if (!f.distortion_key.empty())
      yaml::Fail(v.path(), "distortion given twice (also '" + PrintableValue(f.distortion_key) + "'): keep one");
    f.distortion_key = v.path();
    f.distortion = v.IsMap() ? v.Required("data").NumberList() : v.NumberList();
  }
  if (const auto k1 = find({"k1"}); IsScalar(k1)) {
    if (!f.distortion_key.empty())
      yaml::Fail(k1->path(), "distortion given twice (also as '" + PrintableValue(f.distortion_key) + "'): keep one");
    f.distortion_key = m.path().empty() ? "k1, k2, p1, p2, k3" : m.path() + ".k1";
    f.distortion.assign(8, 0.0);
    const char* names[8] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
    for (int i = 0; i < 8; ++i) {
      if (const auto v = find({names[i]}); IsScalar(v)) f.distortion[i] = v->Number();
    }
  }
  if (const auto w = find({"width", "imagewidth"}); IsScalar(w)) f.width = w->Integer();
  if (const auto h = find({"height", "imageheight"}); IsScalar(h)) f.height = h->Integer();
  if (const auto r = find({"resolution", "imagesize"}); r && r->IsSequence()) {
    const Eigen::VectorXd wh = r->Numbers(2, "width and height");
    if (!(wh.minCoeff() >= 1 && wh.maxCoeff() <= 1e6)) yaml::Fail(r->path(), "width and height must be 1 to 10^6 pixels");
    f.width = static_cast<int>(wh(0));
    f.height = static_cast<int>(wh(1));
    if (wh(0) != f.width || wh(1) != f.height) yaml::Fail(r->path(), "width and height must be whole numbers");
  }
  return f;
}

// Every camera in the tree: a mapping that describes one, else its child
// mappings (a camchain's cam0, cam1; camera_params), three levels deep.
void Collect(const yaml::Node& node, int depth, std::vector<Found>* out) {
  if (!node.IsMap()) return;
  if (std::optional<Found> f = CameraAt(node)) {
    out->push_back(std::move(*f));
    return;
  }
  if (depth >= 3) return;
  for (const std::string& key : node.Keys()) Collect(node.Optional(key.c_str()), depth + 1, out);
}

std::string Describe(const Found& f) {
  std::string s = f.where.empty() ? "the top level" : "'" + f.where + "'";
  if (f.width > 0) s += " (" + std::to_string(f.width) + "x" + std::to_string(f.height) + ")";
  return s;
}

// One camera of those found, as the options choose.
Found Choose(std::vector<Found> found, const CameraFileOptions& options, const std::string& top_keys,
             std::vector<std::string>* notes) {
  if (found.empty()) yaml::Fail("", std::string("no camera found (") + kExpected + "; its keys: " + top_keys + ")");
  std::string all;
  for (const Found& f : found) all += (all.empty() ? "" : ", ") + Describe(f);
  if (!options.key.empty()) {
    for (const Found& f : found) {
      if (f.where == options.key || (f.where.size() > options.key.size() &&
                                     f.where.compare(f.where.size() - options.key.size() - 1, std::string::npos,
                                                     "." + options.key) == 0))
        return f;
    }
    yaml::Fail("", "no camera under '" + PrintableValue(options.key) + "' (cameras at " + all + ")");
  }
  if (found.size() == 1) return found.front();
  if (options.image_width > 0) {
    std::vector<Found> sized;
    for (const Found& f : found) {
      if (f.width == options.image_width && f.height == options.image_height) sized.push_back(f);
    }
    if (sized.size() == 1) {
      notes->push_back("the camera at " + Describe(sized.front()) + " chosen of " + std::to_string(found.size()) +
                       ": its resolution is the images'");
      return sized.front();
    }
  }
  yaml::Fail("", std::to_string(found.size()) + " cameras in one file (at " + all +
                     "): name the one for these images (--intrinsics_key)");
}

// The distortion as OpenCV's 5 coefficients, models converted or refused.
std::array<double, 5> Distortion(const Found& f, std::vector<std::string>* notes) {
  std::vector<double> d = f.distortion;
  const size_t n = d.size();
  if (n != 0 && n != 2 && n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    yaml::Fail(f.distortion_key, "expected 4 or 5 coefficients (k1, k2, p1, p2[, k3]; OpenCV's 8, 12 or 14 with the "
                                 "rest 0), got " + std::to_string(n));
  for (size_t i = 5; i < n; ++i) {
    if (d[i] != 0.0)
      yaml::Fail(f.distortion_key, "distortion coefficients beyond k1, k2, p1, p2, k3 are not supported (coefficient " +
                                       std::to_string(i + 1) + " is " + yaml::ShortNumber(d[i]) + ")");
  }
  d.resize(5, 0.0);
  std::array<double, 5> c = {d[0], d[1], d[2], d[3], d[4]};
  std::string model = Normalised(f.model);
  for (const char* prefix : {"rs2distortion", "distortion"}) {
    if (model.rfind(prefix, 0) == 0 && model.size() > std::string(prefix).size()) model = model.substr(std::string(prefix).size());
  }
  if (model.empty() || OneOf(model, {"plumbbob", "radtan", "radialtangential", "brownconrady", "brown", "opencv",
                                     "pinhole", "none", "rationalpolynomial"})) {
    return c;
  }
  if (model == "inversebrownconrady" || model == "modifiedbrownconrady") {
    if (std::all_of(c.begin(), c.end(), [](double v) { return v == 0.0; })) return c;
    double worst = 0.0;
    const BrownConradyVariant v =
        model == "inversebrownconrady" ? BrownConradyVariant::kInverse : BrownConradyVariant::kModified;
    c = FitOpenCvDistortion(v, c, f.fx, f.fy, f.cx, f.cy, f.width, f.height, &worst);
    std::ostringstream s;
    s << "distortion model '" << f.model << "' converted to OpenCV's k1, k2, p1, p2, k3 by a least-squares fit over "
      << "the image (worst " << yaml::ShortNumber(worst) << " px); the refinement estimates it";
    notes->push_back(s.str());
    return c;
  }
  yaml::Fail(f.model_key, "'" + PrintableValue(f.model) +
                              "' is not supported (plumb_bob, radtan, brown_conrady, rational_polynomial, "
                              "inverse_brown_conrady or modified_brown_conrady; an equidistant or fisheye lens's "
                              "k1-k4 are not k1, k2, p1, p2)");
}

// FileStorage XML (YAML and JSON FileStorage go through the YAML reader):
// the top-level matrices under the usual keys.
Found FileStorageXml(const std::string& text) {
  if (Status s = CheckFileStorageText(text); !s.ok()) yaml::Fail("", s.message());
  Found f;
  f.format = "OpenCV FileStorage XML";
  std::string keys;
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) yaml::Fail("", "not a readable OpenCV FileStorage file");
    const cv::FileNode root = fs.root();
    bool have_matrix = false;
    for (cv::FileNodeIterator it = root.begin(); it != root.end(); ++it) {
      const cv::FileNode node = *it;
      const std::string name = node.name(), n = Normalised(name);
      keys += (keys.empty() ? "" : ", ") + PrintableValue(name);
      // At most 3 x 3 and 1 x 14 (OpenCV's longest distortion): a matrix
      // node declaring more is not read (>> allocates what it declares).
      if (OneOf(n, kMatrixKeys) && node.isMap()) {
        if (!SmallFileStorageMatrix(node, 9)) yaml::Fail(name, "expected a 3 x 3 matrix");
        if (have_matrix) yaml::Fail(name, "a second camera matrix: keep one");
        cv::Mat k, k64;
        node >> k;
        k.convertTo(k64, CV_64F);
        if (k64.rows != 3 || k64.cols != 3) yaml::Fail(name, "expected a 3 x 3 matrix");
        Eigen::Matrix3d m;
        for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = k64.at<double>(i / 3, i % 3);
        FromMatrix(m, name, &f);
        have_matrix = true;
      } else if (OneOf(n, kDistortionKeys) && node.isMap()) {
        if (!SmallFileStorageMatrix(node, 14)) yaml::Fail(name, "expected at most 14 coefficients");
        cv::Mat d, d64;
        node >> d;
        d.convertTo(d64, CV_64F);
        f.distortion.assign(d64.begin<double>(), d64.end<double>());
        f.distortion_key = name;
      } else if (OneOf(n, {"width", "imagewidth"}) && node.isInt()) {
        f.width = static_cast<int>(node);
      } else if (OneOf(n, {"height", "imageheight"}) && node.isInt()) {
        f.height = static_cast<int>(node);
      }
    }
    if (!have_matrix) yaml::Fail("", std::string("no camera found (") + kExpected + "; its keys: " + keys + ")");
  } catch (const cv::Exception& e) {
    yaml::Fail("", "not a readable OpenCV FileStorage file: " + PrintableValue(e.msg, 200));
  }
  return f;
}

}  // namespace

StatusOr<CameraFile> ReadCameraFile(const std::string& path, const CameraFileOptions& options) {
  // Through the input guard like every file a program reads: a regular
  // file within the camera file limit (no FIFO, device or /proc file).
  const StatusOr<std::string> bytes = ReadInputFile(path, InputKind::kCameraFile);
  if (!bytes.ok()) return Status::Error(path + ": " + bytes.message());
  if (Status nesting = CheckNesting(*bytes); !nesting.ok()) return Status::Error(path + ": " + nesting.message());
  if (Status nul = CheckNoNulBytes(*bytes); !nul.ok()) return Status::Error(path + ": " + nul.message());
  const size_t first = bytes->find_first_not_of(" \t\r\n");
  const bool xml = first != std::string::npos && (*bytes)[first] == '<';
  if (xml && bytes->find("opencv_storage") == std::string::npos) {
    auto visp = VispCameraXml(path, *bytes);
    if (!visp.ok()) return visp.status();
    if (!*visp) {
      return Status::Error(path + ": an XML file that is neither ViSP's camera XML (px, py, u0, v0) nor an OpenCV "
                                  "FileStorage document");
    }
    const std::array<double, 5>& v = **visp;
    CameraFile out;
    out.format = "ViSP camera XML";
    const auto camera = FromOpenCv(cv::Matx33d(v[0], 0, v[2], 0, v[1], v[3], 0, 0, 1), {v[4], 0, 0, 0, 0}, 1.0, 1.0);
    if (!camera) return Status::Error(path + ": px and py must be positive");
    out.camera = *camera;
    return out;
  }
  return yaml::Guarded<CameraFile>(path, [&]() -> CameraFile {
    CameraFile out;
    Found f;
    if (xml) {
      f = FileStorageXml(*bytes);
    } else {
      // OpenCV's "%YAML:1.0" directive is not YAML's: the line is set aside,
      // the rest (with its !!opencv-matrix tags) is YAML.
      const yaml::Node root = yaml::ParseDocument(FileStorageYamlBody(*bytes), path);
      if (!root.IsMap()) yaml::Fail("", std::string("not a camera file (") + kExpected + "; got " + root.Describe() + ")");
      std::vector<Found> found;
      Collect(root, 0, &found);
      std::string keys;
      for (const std::string& k : root.Keys()) keys += (keys.empty() ? "" : ", ") + PrintableValue(k);
      f = Choose(std::move(found), options, keys, &out.notes);
      if (f.format.rfind("camera matrix", 0) == 0 && !f.where.empty()) f.format += " at '" + f.where + "'";
      if (f.format == "Kalibr camchain" && !f.where.empty()) f.format += " (" + f.where + ")";
    }
    // A camera before its distortion is converted (the fit divides by fx, fy).
    if (!(f.fx > 0.0 && f.fy > 0.0 && f.fx < 1e9 && f.fy < 1e9 && std::abs(f.cx) < 1e9 && std::abs(f.cy) < 1e9))
      yaml::Fail(f.where, "not a camera (fx, fy must be positive and below 10^9 px, got " + yaml::ShortNumber(f.fx) +
                              ", " + yaml::ShortNumber(f.fy) + ")");
    const std::array<double, 5> d = Distortion(f, &out.notes);
    for (const double c : d) {
      if (!std::isfinite(c)) yaml::Fail(f.distortion_key, "the distortion could not be converted (not finite)");
    }
    const auto camera = FromOpenCv(cv::Matx33d(f.fx, 0, f.cx, 0, f.fy, f.cy, 0, 0, 1),
                                   std::vector<double>(d.begin(), d.end()), 1.0, 1.0, f.width, f.height);
    if (!camera) yaml::Fail(f.where, "not a camera (fx, fy must be positive, got " + yaml::ShortNumber(f.fx) + ", " +
                                         yaml::ShortNumber(f.fy) + ")");
    if (f.width < 0 || f.height < 0) yaml::Fail(f.where, "the image size must be positive");
    out.camera = *camera;
    out.format = f.format;
    return out;
  });
}

StatusOr<Camera> ReadIntrinsicsFile(const std::string& path) {
  auto file = ReadCameraFile(path);
  if (!file.ok()) return file.status();
  return file->camera;
}

}  // namespace activecal
