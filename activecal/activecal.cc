#include "activecal/activecal.h"

#include <atomic>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "activecal/calibrate_job.h"
#include "activecal/calibrate_settings.h"
#include "activecal/import_settings.h"
#include "estimation/dataset/dataset.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/dataset/pose_formats.h"
#include "estimation/io/input_guard.h"
#include "estimation/detection/folder_import.h"
#include "estimation/refine/convention_check.h"
#include "estimation/refine/exports.h"
#include "estimation/refine/result.h"
#include "estimation/report/plot.h"
#include "estimation/report/report.h"
#include "estimation/report/report_model.h"
#include "kinematics/urdf_chain.h"

#ifndef ACTIVECAL_VERSION
#error "ACTIVECAL_VERSION is set by activecal/CMakeLists.txt"
#endif

namespace activecal::api {

struct Dataset::Impl {
  activecal::Dataset dataset;
  std::string folder;  // images are relative to it
  std::vector<std::string> warnings;
  // MakeDataset's: the dataset.yaml text `dataset` was read from, which
  // WriteDataset writes as it is (the program then reads this very dataset).
  std::string text;
};

struct Result::Impl {
  std::shared_ptr<const CalibrateJob> job;
  std::string dataset_folder;
};

namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 180.0 / M_PI;

Status Invalid(std::string message) { return Status::Error(StatusCode::kInvalidInput, std::move(message)); }

// The header's promise: no exception leaves an API function. Whatever a
// library below throws (std::filesystem, an allocation, a worker thread's
// exception rethrown) becomes one Status naming the function.
template <typename F>
Status Guarded(const char* function, F&& body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return Invalid(std::string(function) + ": out of memory");
  } catch (const std::exception& e) {
    return Invalid(std::string(function) + ": " + e.what());
  } catch (...) {
    return Invalid(std::string(function) + ": an unknown error");
  }
}

// An absolute, normal path without throwing (a removed working folder
// leaves the path as given).
std::string Absolute(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::absolute(path, ec);
  return ec ? path : p.lexically_normal().string();
}
Status FromInternal(const activecal::Status& s) { return s.ok() ? Status::Ok() : Invalid(s.message()); }

Matrix4 ToMatrix4(const Rigid3d& pose) {
  const Eigen::Matrix4d m = pose.Matrix();
  Matrix4 out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[4 * r + c] = m(r, c);
  return out;
}

// A rigid transform from 16 numbers, refused unless it is one (finite, the
// last row 0 0 0 1, the rotation orthonormal with determinant +1 to 1e-6).
StatusOr<Rigid3d> FromMatrix4(const Matrix4& m, const std::string& field,
                              std::vector<std::string>* warnings = nullptr) {
  Eigen::Matrix4d e;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      e(r, c) = m[4 * r + c];
      if (!std::isfinite(e(r, c))) return activecal::Status::Error(field + ": a number is not finite");
    }
  if ((e.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
    return activecal::Status::Error(field + ": the last row is not 0 0 0 1");
  // As the dataset reader and the pose readers: kept to 1e-6, the nearest
  // rotation within 1e-3 (a warning), refused beyond.
  std::string warning;
  auto r = CheckedRotation(Eigen::Matrix3d(e.topLeftCorner<3, 3>()), &warning);
  if (!r.ok()) return activecal::Status::Error(field + ": " + r.message());
  if (!warning.empty() && warnings != nullptr) warnings->push_back(field + ": " + warning);
  return Rigid3d(*r, e.topRightCorner<3, 1>());
}

Intrinsics ToIntrinsics(const Camera& c, int width, int height) {
  Intrinsics out;
  out.width = width;
  out.height = height;
  out.fx = c.fx();
  out.fy = c.fy();
  out.cx = c.cx;
  out.cy = c.cy;
  for (int i = 0; i < 5; ++i) out.distortion[i] = c.distortion[i];
  return out;
}

std::array<double, 3> Scaled(const Eigen::Vector3d& v, double scale) {
  return {scale * v.x(), scale * v.y(), scale * v.z()};
}

PoseEstimate ToPoseEstimate(const std::string& name, const Rigid3d& pose, const PoseSigma* sigma) {
  PoseEstimate out;
  out.name = name;
  out.a_from_b = ToMatrix4(pose);
  const std::array<double, 3> none = {kNaN, kNaN, kNaN};
  out.translation_sigma_mm = out.rotation_sigma_deg = none;
  out.jackknife_translation_sigma_mm = out.jackknife_rotation_sigma_deg = none;
  if (sigma != nullptr && sigma->has_sigma) {
    out.translation_sigma_mm = Scaled(sigma->translation_sigma_m, 1e3);
    out.rotation_sigma_deg = Scaled(sigma->rotation_sigma_rad, kDeg);
    if (sigma->has_resampled) {
      out.jackknife_translation_sigma_mm = Scaled(sigma->resampled_translation_sigma_m, 1e3);
      out.jackknife_rotation_sigma_deg = Scaled(sigma->resampled_rotation_sigma_rad, kDeg);
    }
  }
  return out;
}

}  // namespace

const char* Version() { return ACTIVECAL_VERSION; }

Matrix4 Identity4() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

// ------------------------------------------------------------- datasets --

Dataset::Dataset() = default;
Dataset::Dataset(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
int Dataset::num_views() const { return impl_ ? static_cast<int>(impl_->dataset.observations.size()) : 0; }
int Dataset::num_points() const { return impl_ ? static_cast<int>(impl_->dataset.landmark.points.size()) : 0; }
std::string Dataset::name() const { return impl_ ? impl_->dataset.name : std::string(); }
std::vector<std::string> Dataset::warnings() const { return impl_ ? impl_->warnings : std::vector<std::string>(); }
bool Dataset::empty() const { return impl_ == nullptr; }

namespace {

Status MakeDatasetUnguarded(const DatasetInput& input, Dataset* out) {
  if (out == nullptr) return Invalid("MakeDataset: no output dataset");
  if (input.image_width <= 0 || input.image_height <= 0 || input.image_width > limits::kMaxImageSide ||
      input.image_height > limits::kMaxImageSide)
    return Invalid("image_width, image_height: must be pixel counts in [1, " +
                   std::to_string(limits::kMaxImageSide) + "]");
  if (input.views.empty()) return Invalid("views: none given");
  if (input.views.size() > limits::kMaxObservations)
    return Invalid("views: " + std::to_string(input.views.size()) + ", at most " +
                   std::to_string(limits::kMaxObservations));
  auto impl = std::make_shared<Dataset::Impl>();
  activecal::Dataset& d = impl->dataset;
  d.name = input.name.empty() ? "dataset" : input.name;
  d.camera.width = input.image_width;
  d.camera.height = input.image_height;
  d.camera.has_pixel_pitch = false;
  d.camera.num_distortion = 5;
  Camera camera;
  if (input.initial_intrinsics) {
    const Intrinsics& k = *input.initial_intrinsics;
    bool finite = std::isfinite(k.fx) && std::isfinite(k.fy) && std::isfinite(k.cx) && std::isfinite(k.cy);
    for (double v : k.distortion) finite = finite && std::isfinite(v);
    if (!finite || !(k.fx > 0.0) || !(k.fy > 0.0))
      return Invalid("initial_intrinsics: fx and fy must be positive and every number finite");
    if ((k.width != 0 || k.height != 0) && (k.width != input.image_width || k.height != input.image_height))
      return Invalid("initial_intrinsics: for " + std::to_string(k.width) + "x" + std::to_string(k.height) +
                     " images, these are " + std::to_string(input.image_width) + "x" +
                     std::to_string(input.image_height));
    // fx = S f / dx, fy = f / dy with dx = dy = 1 (eqs. 1-5).
    camera.focal_length = k.fy;
    camera.scale_x = k.fx / k.fy;
    camera.cx = k.cx;
    camera.cy = k.cy;
    for (int i = 0; i < 5; ++i) camera.distortion[i] = k.distortion[i];
  } else {
    camera = NominalCamera(input.image_width, input.image_height);
  }
  camera.pixel_pitch_x = camera.pixel_pitch_y = 1.0;
  camera.width = input.image_width;
  camera.height = input.image_height;
  d.camera.camera = camera;
  d.robot.model.base = BaseType::kSpatial;
  d.robot.setup = input.setup == Setup::kEyeInHand ? HandEyeSetup::kEyeInHand : HandEyeSetup::kEyeToHand;
  d.robot.has_frames = true;
  d.robot.frames = {input.base_frame, input.hand_frame, input.camera_frame, input.target_frame};
  for (const std::string* name : {&input.base_frame, &input.hand_frame, &input.camera_frame, &input.target_frame})
    if (!ValidFrameName(*name)) return Invalid("frame name '" + *name + "' is not a ROS frame name");
  if (input.initial_hand_from_camera) {
    auto guess = FromMatrix4(*input.initial_hand_from_camera, "initial_hand_from_camera", &impl->warnings);
    if (!guess.ok()) return Invalid(guess.message());
    d.robot.model.hand_from_camera = *guess;
  }
  int joints = -1;
  if (!input.urdf_xml.empty()) {
    auto chain = ParseUrdfChain(input.urdf_xml, input.base_link, input.tip_link);
    if (!chain.ok()) return Invalid("urdf_xml: " + chain.message());
    d.robot.model.arm = DhArm(std::make_shared<const UrdfChain>(std::move(chain).value()));
    d.robot.urdf = "robot.urdf";
    d.robot.urdf_xml = input.urdf_xml;
    d.robot.base_link = input.base_link;
    d.robot.tip_link = input.tip_link;
    joints = d.robot.model.arm.num_joints();
  }
  d.landmark.world_from_landmark = Rigid3d::Identity();
  d.stations.resize(1);
  // Points at the same target coordinates are one landmark point.
  std::map<std::array<double, 3>, int> ids;
  for (size_t v = 0; v < input.views.size(); ++v) {
    const View& view = input.views[v];
    const std::string at = "views[" + std::to_string(v) + "]";
    Observation o;
    o.station = 0;
    if (view.base_from_hand.has_value() == !view.joints.empty())
      return Invalid(at + ": give exactly one of base_from_hand and joints");
    if (view.base_from_hand) {
      auto pose = FromMatrix4(*view.base_from_hand, at + ".base_from_hand", &impl->warnings);
      if (!pose.ok()) return Invalid(pose.message());
      // eye_to_hand: the chain read backwards, observations give hand_from_base.
      o.base_from_hand = input.setup == Setup::kEyeInHand ? *pose : pose->Inverse();
    } else {
      if (joints < 0) return Invalid(at + ".joints: given without urdf_xml");
      if (static_cast<int>(view.joints.size()) != joints)
        return Invalid(at + ".joints: " + std::to_string(view.joints.size()) + " angles for a chain of " +
                       std::to_string(joints) + " joints");
      if (input.setup != Setup::kEyeInHand) return Invalid(at + ".joints: joint angles need setup eye_in_hand");
      Eigen::VectorXd q(joints);
      for (int j = 0; j < joints; ++j) {
        if (!std::isfinite(view.joints[j])) return Invalid(at + ".joints: a number is not finite");
        q[j] = view.joints[j];
      }
      o.joints = q;
    }
    if (view.object_points.size() != view.image_points.size())
      return Invalid(at + ".image_points: " + std::to_string(view.image_points.size()) + " points for " +
                     std::to_string(view.object_points.size()) + " object points");
    if (view.object_points.empty()) return Invalid(at + ": no points");
    for (size_t i = 0; i < view.object_points.size(); ++i) {
      const auto& p = view.object_points[i];
      const auto& uv = view.image_points[i];
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]) || !std::isfinite(uv[0]) ||
          !std::isfinite(uv[1]))
        return Invalid(at + ": point " + std::to_string(i) + " is not finite");
      auto [it, added] = ids.emplace(p, static_cast<int>(d.landmark.points.size()));
      if (added) d.landmark.points.emplace_back(p[0], p[1], p[2]);
      o.points.push_back({it->second, Eigen::Vector2d(uv[0], uv[1])});
    }
    if (!view.image.empty()) o.image = Absolute(view.image);
    d.observations.push_back(std::move(o));
  }
  // Through the dataset reader: the contract checked in full, and the same
  // dataset to the bit as activecal_calibrate reads from its written file.
  auto canonical = CanonicalDataset(d, ".", "the dataset from arrays", &impl->text);
  if (!canonical.ok()) return Invalid(canonical.message());
  impl->dataset = std::move(*canonical);
  *out = Dataset(std::move(impl));
  return Status::Ok();
}

}  // namespace

Status MakeDataset(const DatasetInput& input, Dataset* out) {
  return Guarded("MakeDataset", [&] { return MakeDatasetUnguarded(input, out); });
}

Status ReadDataset(const std::string& folder, Dataset* out) {
  return Guarded("ReadDataset", [&]() -> Status {
    if (out == nullptr) return Invalid("ReadDataset: no output dataset");
    std::vector<std::string> warnings;
    auto d = activecal::ReadDataset(folder, {}, &warnings);
    if (!d.ok()) return Invalid(d.message());
    auto impl = std::make_shared<Dataset::Impl>();
    impl->warnings = std::move(warnings);
    impl->dataset = std::move(*d);
    impl->folder = folder;
    *out = Dataset(std::move(impl));
    return Status::Ok();
  });
}

Status WriteDataset(const Dataset& dataset, const std::string& folder) {
  return Guarded("WriteDataset", [&]() -> Status {
    if (dataset.empty()) return Invalid("WriteDataset: an empty dataset");
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) return Invalid(folder + ": cannot be created (" + ec.message() + ")");
    if (!dataset.impl()->text.empty()) {
      // From arrays: the very text it was read from (its image paths are
      // absolute), the arm's URDF beside it.
      const activecal::Dataset& d = dataset.impl()->dataset;
      if (d.robot.model.arm.is_urdf())
        if (activecal::Status s = WriteFileAtomically((fs::path(folder) / d.robot.urdf).string(), d.robot.urdf_xml);
            !s.ok())
          return Invalid(s.message());
      return FromInternal(WriteFileAtomically((fs::path(folder) / "dataset.yaml").string(), dataset.impl()->text));
    }
    activecal::Dataset d = dataset.impl()->dataset;
    // Image paths relative to the old folder stay valid from the new one.
    if (!dataset.impl()->folder.empty())
      for (Observation& o : d.observations)
        if (!o.image.empty() && fs::path(o.image).is_relative())
          o.image = fs::absolute(fs::path(dataset.impl()->folder) / o.image).lexically_normal().string();
    return FromInternal(activecal::WriteDataset(d, folder));
  });
}

Status ImportFolder(const ImportOptions& options, Dataset* out) {
  return Guarded("ImportFolder", [&]() -> Status {
    if (out == nullptr) return Invalid("ImportFolder: no output dataset");
    if (options.images.empty()) return Invalid("images: missing (the images' folder)");
    auto target = TargetFrom(options, "");
    if (!target.ok()) return Invalid(target.message());
    auto folder = FolderOptionsFrom(options, "");
    if (!folder.ok()) return Invalid(folder.message());
    folder->target = *target;
    folder->name = options.name.empty() ? fs::path(options.images).filename().string() : options.name;
    if (folder->name.empty()) folder->name = "folder";
    folder->absolute_image_paths = true;
    auto result = activecal::ImportFolder(*folder);
    if (!result.ok()) return Invalid(result.message());
    if (!result->target_advice.empty())
      return Status::Error(StatusCode::kPoseConvention, "the target description looks wrong: use " +
                                                            result->target_advice_flags + ": " + result->target_advice);
    auto impl = std::make_shared<Dataset::Impl>();
    impl->warnings = result->warnings;
    if (options.check_conventions) {
      auto check = CheckConventions(result->dataset, ConventionCheckOptions(), RereadPoses(*folder, *result));
      if (check.ok() && check->mistake_found())
        return Status::Error(StatusCode::kPoseConvention, "the poses fit the images only read another way: " +
                                                              check->finding);
      if (!check.ok()) impl->warnings.push_back("convention check not run: " + check.message());
      if (check.ok() && !check->finding.empty()) impl->warnings.push_back(check->finding);
    }
    impl->dataset = std::move(result->dataset);
    *out = Dataset(std::move(impl));
    return Status::Ok();
  });
}

// ---------------------------------------------------------- calibration --

Status CalibrateOptions::Validate() const {
  return Guarded("CalibrateOptions::Validate", [&]() -> Status {
    auto job = JobOptionsFrom(*this, "");
    return job.ok() ? Status::Ok() : Invalid(job.message());
  });
}

Status Calibrate(const Dataset& dataset, const CalibrateOptions& options, Result* out) {
  return Guarded("Calibrate", [&]() -> Status {
    if (out == nullptr) return Invalid("Calibrate: no output result");
    if (dataset.empty()) return Invalid("Calibrate: an empty dataset (MakeDataset, ReadDataset or ImportFolder fills one)");
    auto job_options = JobOptionsFrom(options, "");
    if (!job_options.ok()) return Invalid(job_options.message());
    // Cancelled when the predicate ever said stop (it may say so once).
    auto stopped = std::make_shared<std::atomic<bool>>(false);
    if (options.should_stop) {
      const auto latched = [inner = options.should_stop, stopped] {
        if (stopped->load()) return true;
        if (!inner()) return false;
        stopped->store(true);
        return true;
      };
      job_options->should_stop = latched;
      job_options->refine.driver.should_stop = latched;
    }
    const std::string& folder = dataset.impl()->folder;
    auto solved = RunCalibrateJob(dataset.impl()->dataset, folder, *job_options);
    if (stopped->load()) return Status::Error(StatusCode::kCancelled, "stopped: no result");
    if (!solved.ok()) return Invalid(solved.message());
    std::shared_ptr<const CalibrateJob> job(std::move(*solved));
    // What the program prints beside the result.
    std::vector<std::string> notes;
    if (job->detections)
      for (const std::string& w : job->detections->warnings) notes.push_back(w);
    const ConventionsOutcome conventions = DescribeConventions(*job);
    if (!conventions.warning.empty()) notes.push_back(conventions.warning);
    if (!job->error.empty()) {
      std::string message = job->error;
      for (const std::string& n : notes) message += "; " + n;
      return Invalid(message);
    }
    if (job->outcome != JobOutcome::kConventionRefused && !job->uncertainty)
      notes.push_back("no uncertainty: " + job->uncertainty_message);
    if (job->outcome == JobOutcome::kConventionRefused)
      return Status::Error(StatusCode::kPoseConvention,
                           "the robot's poses fit the images only read another way: " + conventions.refusal);
    if (job->outcome == JobOutcome::kPoorFit && !options.allow_poor_fit) {
      std::string why;
      for (const std::string& w : job->poor_fit) why += (why.empty() ? "" : "; ") + w;
      return Status::Error(StatusCode::kPoorFit, "unusable result: " + why + " (allow_poor_fit returns it anyway)");
    }
    if (!job->result)
      return Invalid(job->result_message.empty() ? "the result could not be built" : job->result_message);

    Result r;
    const CalibrationEstimate& e = job->run.refine.summary.estimate;
    const activecal::Dataset& d = job->dataset;
    const UncertaintySummary* u = job->uncertainty ? &*job->uncertainty : nullptr;
    r.intrinsics = ToIntrinsics(e.camera, d.camera.width, d.camera.height);
    if (u != nullptr) {
      for (const ParameterSigma& p : u->intrinsics)
        r.intrinsics_sigmas.push_back({p.name, p.unit, p.value, p.sigma, p.resampled_sigma, p.free});
      r.noise_sigma_px = u->noise.sigma_px;
      r.noise_measured = u->noise.a_posteriori;
      r.robot_sigma_mm = u->noise.robot_modelled ? 1e3 * u->noise.robot_sigma_translation_m : 0.0;
      r.robot_sigma_deg = u->noise.robot_modelled ? kDeg * u->noise.robot_sigma_rotation_rad : 0.0;
    }
    const std::string hand_eye_name =
        d.robot.setup == HandEyeSetup::kEyeInHand ? "hand_from_camera" : "base_from_camera";
    r.hand_eye = ToPoseEstimate(hand_eye_name, e.hand_from_camera, u ? &u->hand_eye : nullptr);
    for (size_t k = 0; k < e.world_from_base.size(); ++k) {
      const PoseSigma* s = u != nullptr && k < u->stations.size() ? &u->stations[k] : nullptr;
      r.stations.push_back(ToPoseEstimate("stations[" + std::to_string(k) + "]", e.world_from_base[k], s));
    }
    r.reprojection_rms_px = job->run.refine.summary.reprojection_rms_px;
    const CalibrationResult& result = *job->result;
    r.closed_form_method = result.closed_method;
    r.closed_form_rms_px = result.closed_rms_px;
    if (result.closed != nullptr) {
      r.closed_form_intrinsics = ToIntrinsics(result.closed->camera, d.camera.width, d.camera.height);
      r.closed_form_hand_eye = ToMatrix4(result.closed->hand_from_camera);
    }
    r.warnings = result.warnings;
    r.warnings.insert(r.warnings.end(), notes.begin(), notes.end());
    // The verdict as the report's page gives it.
    report::ReportInput in = JobReportInput(*job, folder, nullptr);
    auto model = report::BuildReportModel(in);
    if (model.ok()) {
      r.verdict = report::VerdictName(model->verdict.level);
      r.verdict_headline = model->verdict.headline;
      r.verdict_reasons = model->verdict.reasons;
    } else {
      r.verdict = "unknown";
      r.verdict_headline = "no verdict: " + model.message();
    }
    r.result_yaml = ResultText(result.document, ResultFormat::kYaml);
    r.result_json = ResultText(result.document, ResultFormat::kJson);
    r.camera_yaml = CameraFileText(e);
    r.exports_yaml = ResultText(ExportsDocument(job->exports), ResultFormat::kYaml);
    r.exports_urdf = ExportsUrdf(job->exports);
    r.camera_info_yaml = CameraInfoYaml(e.camera, d.robot.frames.camera);
    r.easy_handeye_yaml = ResultText(EasyHandeyeDocument(d, job->exports), ResultFormat::kYaml);
    auto impl = std::make_shared<Result::Impl>();
    impl->job = job;
    impl->dataset_folder = folder;
    r.impl = std::move(impl);
    *out = std::move(r);
    return Status::Ok();
  });
}

Status WriteResult(const Result& result, const std::string& path) {
  return Guarded("WriteResult", [&]() -> Status {
    if (result.result_yaml.empty()) return Invalid("WriteResult: an empty result");
    const auto paths = ResultPathsFor(path);
    if (!paths.ok()) return Invalid(path + ": " + paths.message());
    const std::vector<std::pair<std::string, const std::string*>> files = {
        {paths->camera, &result.camera_yaml},
        {paths->exports_yaml, &result.exports_yaml},
        {paths->exports_urdf, &result.exports_urdf},
        {paths->camera_info, &result.camera_info_yaml},
        {paths->easy_handeye, &result.easy_handeye_yaml},
        {paths->result, paths->format == ResultFormat::kJson ? &result.result_json : &result.result_yaml}};
    // Never over a file of the calibrated dataset (as the programs' output
    // transaction refuses it).
    if (result.impl && result.impl->job) {
      const auto same = [](const std::string& a, const std::string& b) {
        std::error_code ec1, ec2;
        const fs::path x = fs::weakly_canonical(a, ec1), y = fs::weakly_canonical(b, ec2);
        return !ec1 && !ec2 && x == y;
      };
      std::vector<std::string> inputs;
      const std::string& dir = result.impl->dataset_folder;
      if (!dir.empty())
        for (const char* name : {"dataset.yaml", "dataset.json"}) inputs.push_back((fs::path(dir) / name).string());
      for (const Observation& o : result.impl->job->dataset.observations)
        if (!o.image.empty()) inputs.push_back(fs::path(o.image).is_absolute() ? o.image : (fs::path(dir) / o.image).string());
      for (const auto& [file, text] : files)
        for (const std::string& input : inputs)
          if (same(file, input)) return Invalid(file + ": is an input of the calibration (refusing to write over it)");
    }
    // The result last: on disk, it means the others are whole.
    for (const auto& [file, text] : files)
      if (activecal::Status s = WriteFileAtomically(file, *text); !s.ok()) return Invalid(s.message());
    return Status::Ok();
  });
}

Status WriteReport(const Result& result, const std::string& folder) {
  return Guarded("WriteReport", [&]() -> Status {
    if (!result.impl || !result.impl->job) return Invalid("WriteReport: an empty result");
    report::ReportInput in = JobReportInput(*result.impl->job, result.impl->dataset_folder, nullptr);
    in.gnuplot = report::FindGnuplot();
    auto written = report::WriteCalibrationReport(in, folder);
    return written.ok() ? Status::Ok() : Invalid(written.message());
  });
}

}  // namespace activecal::api
