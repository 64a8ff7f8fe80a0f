// activecal's Python module (`import activecal`; python/activecal/__init__.py
// wraps this extension, _activecal): the public API (activecal/activecal.h)
// with numpy arrays, options as keyword arguments named as the programs'
// flags, and a failed Status raised as activecal.Error (its `code` the
// programs' exit code). The GIL is released while a dataset is imported or
// calibrated, so that other Python threads run meanwhile.
//
// pybind11 (Debian's pybind11-dev) and numpy; nothing else is needed at run
// time beside the module but OpenCV's image codecs module, found as for the
// programs (estimation/io/image_codec.h) or through
// $ACTIVECAL_IMAGE_CODEC_MODULE, which __init__.py sets.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <variant>

#include "activecal/activecal.h"
#include "estimation/io/image_codec.h"

namespace py = pybind11;

namespace activecal::api {
namespace {

// A failed Status as a C++ exception, translated to activecal.Error.
struct StatusError : std::runtime_error {
  StatusError(const Status& s) : std::runtime_error(s.message), code(s.code_number()) {}
  int code;
};

void Check(const Status& s) {
  if (!s.ok()) throw StatusError(s);
}

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// An (n, k) array of doubles (a (n, 1, k) one too, as OpenCV's functions
// give), checked; `what` names it in errors.
Array Rows(const py::handle& object, py::ssize_t k, const std::string& what) {
  Array a = Array::ensure(object);
  if (!a) throw py::value_error(what + ": expected an array of numbers");
  if (a.ndim() == 3 && a.shape(1) == 1) a = a.reshape({a.shape(0), a.shape(2)});
  if (a.ndim() == 3 && a.shape(0) == 1) a = a.reshape({a.shape(1), a.shape(2)});
  if (a.ndim() == 1 && a.shape(0) == k) a = a.reshape({py::ssize_t(1), k});
  if (a.ndim() != 2 || a.shape(1) != k)
    throw py::value_error(what + ": expected shape (n, " + std::to_string(k) + ")");
  return a;
}

Matrix4 ToMatrix4(const py::handle& object, const std::string& what) {
  Array a = Array::ensure(object);
  if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
    throw py::value_error(what + ": expected a 4 x 4 matrix");
  Matrix4 m;
  const double* p = a.data();
  for (int i = 0; i < 16; ++i) m[i] = p[i];
  return m;
}

py::array_t<double> FromMatrix4(const Matrix4& m) {
  py::array_t<double> a({4, 4});
  for (int i = 0; i < 16; ++i) a.mutable_data()[i] = m[i];
  return a;
}

py::array_t<double> Vector3(const std::array<double, 3>& v) {
  py::array_t<double> a(3);
  for (int i = 0; i < 3; ++i) a.mutable_data()[i] = v[i];
  return a;
}

// Keyword arguments onto a struct's fields, by name and type; an unknown
// name is an error naming it and the known ones.
template <typename T>
struct Fields {
  using Field = std::variant<std::string T::*, double T::*, int T::*, bool T::*>;
  std::map<std::string, Field> fields;

  void Apply(const py::kwargs& kwargs, T* out, const std::string& function) const {
    for (const auto& [key, value] : kwargs) {
      const std::string name = py::cast<std::string>(key);
      const auto it = fields.find(name);
      if (it == fields.end()) {
        std::string known;
        for (const auto& f : fields) known += (known.empty() ? "" : ", ") + f.first;
        throw py::type_error(function + "() got an unexpected keyword argument '" + name + "' (known: " + known + ")");
      }
      try {
        std::visit(
            [&](auto member) {
              using V = std::remove_reference_t<decltype(out->*member)>;
              // numpy's bool_ is a bool; a bool is not a number.
              const bool is_bool = py::isinstance<py::bool_>(value) ||
                                   py::str(py::type::of(value).attr("__name__")).cast<std::string>() == "bool_";
              if constexpr (std::is_same_v<V, bool>) {
                if (!is_bool) throw py::type_error("expected True or False");
                out->*member = PyObject_IsTrue(value.ptr()) == 1;
              } else {
                if (is_bool) throw py::type_error("expected a " + std::string(std::is_same_v<V, std::string> ? "string" : "number") + ", got a bool");
                out->*member = py::cast<V>(value);
              }
            },
            it->second);
      } catch (const py::cast_error&) {
        throw py::type_error(function + "(): " + name + ": wrong type");
      } catch (const py::type_error& e) {
        throw py::type_error(function + "(): " + name + ": " + e.what());
      }
    }
  }
};

const Fields<CalibrateOptions>& CalibrateFields() {
  using O = CalibrateOptions;
  static const Fields<O> f{{
      {"sigma_px", &O::sigma_px},
      {"free", &O::free},
      {"fix", &O::fix},
      {"loss", &O::loss},
      {"loss_scale_px", &O::loss_scale_px},
      {"robot_noise", &O::robot_noise},
      {"robot_sigma_mm", &O::robot_sigma_mm},
      {"robot_sigma_deg", &O::robot_sigma_deg},
      {"robot_weights", &O::robot_weights},
      {"jackknife", &O::jackknife},
      {"search", &O::search},
      {"distortion_trial", &O::distortion_trial},
      {"check_conventions", &O::check_conventions},
      {"fix_unobservable", &O::fix_unobservable},
      {"allow_poor_fit", &O::allow_poor_fit},
      {"max_rms_px", &O::max_rms_px},
      {"max_outlier_fraction", &O::max_outlier_fraction},
      {"max_iterations", &O::max_iterations},
      {"threads", &O::threads},
      {"odometry_sigma_xy_m", &O::odometry_sigma_xy_m},
      {"odometry_sigma_theta_rad", &O::odometry_sigma_theta_rad},
      {"floor_sigma_m", &O::floor_sigma_m},
      {"floor_sigma_rad", &O::floor_sigma_rad},
      {"floor_height_m", &O::floor_height_m},
      {"camera_link", &O::camera_link},
      {"camera_link_from_optical", &O::camera_link_from_optical},
  }};
  return f;
}

const Fields<ImportOptions>& ImportFields() {
  using O = ImportOptions;
  static const Fields<O> f{{
      {"images", &O::images},
      {"poses", &O::poses},
      {"pose_format", &O::pose_format},
      {"pose_units", &O::pose_units},
      {"pose_angle_units", &O::pose_angle_units},
      {"rpy_order", &O::rpy_order},
      {"pose_rotations_transposed", &O::pose_rotations_transposed},
      {"matrix_order", &O::matrix_order},
      {"pose_key", &O::pose_key},
      {"poses_are", &O::poses_are},
      {"setup", &O::setup},
      {"urdf", &O::urdf},
      {"base_link", &O::base_link},
      {"tip_link", &O::tip_link},
      {"dh", &O::dh},
      {"target", &O::target},
      {"target_rows", &O::target_rows},
      {"target_cols", &O::target_cols},
      {"target_square_m", &O::target_square_m},
      {"target_marker_m", &O::target_marker_m},
      {"target_dictionary", &O::target_dictionary},
      {"target_radius_m", &O::target_radius_m},
      {"target_first_id", &O::target_first_id},
      {"target_file", &O::target_file},
      {"chessboard_detector", &O::chessboard_detector},
      {"intrinsics", &O::intrinsics},
      {"intrinsics_key", &O::intrinsics_key},
      {"base_frame", &O::base_frame},
      {"hand_frame", &O::hand_frame},
      {"camera_frame", &O::camera_frame},
      {"target_frame", &O::target_frame},
      {"name", &O::name},
      {"check_conventions", &O::check_conventions},
  }};
  return f;
}

Dataset MakeDatasetPy(const py::sequence& object_points, const py::sequence& image_points, const py::object& base_from_hand,
                      const py::object& joints, const std::pair<int, int>& image_size, const std::string& setup,
                      const py::object& camera_matrix, const py::object& dist_coeffs,
                      const py::object& initial_hand_from_camera, const std::string& name, const std::string& urdf_xml,
                      const std::string& base_link, const std::string& tip_link, const py::object& images) {
  DatasetInput in;
  in.name = name;
  if (setup == "eye_in_hand") {
    in.setup = Setup::kEyeInHand;
  } else if (setup == "eye_to_hand") {
    in.setup = Setup::kEyeToHand;
  } else {
    throw py::value_error("setup: expected eye_in_hand or eye_to_hand, got '" + setup + "'");
  }
  in.image_width = image_size.first;
  in.image_height = image_size.second;
  if (object_points.size() != image_points.size())
    throw py::value_error("object_points and image_points: " + std::to_string(object_points.size()) + " and " +
                          std::to_string(image_points.size()) + " views");
  const size_t n = object_points.size();
  const py::list poses = base_from_hand.is_none() ? py::list() : py::list(base_from_hand);
  const py::list angles = joints.is_none() ? py::list() : py::list(joints);
  if (!base_from_hand.is_none() && poses.size() != n)
    throw py::value_error("base_from_hand: " + std::to_string(poses.size()) + " poses for " + std::to_string(n) +
                          " views");
  if (!joints.is_none() && angles.size() != n)
    throw py::value_error("joints: " + std::to_string(angles.size()) + " rows for " + std::to_string(n) + " views");
  const py::list files = images.is_none() ? py::list() : py::list(images);
  if (!images.is_none() && files.size() != n)
    throw py::value_error("images: " + std::to_string(files.size()) + " files for " + std::to_string(n) + " views");
  for (size_t v = 0; v < n; ++v) {
    const std::string at = "[" + std::to_string(v) + "]";
    View view;
    Array obj = Rows(object_points[v], 3, "object_points" + at);
    Array img = Rows(image_points[v], 2, "image_points" + at);
    for (py::ssize_t i = 0; i < obj.shape(0); ++i) view.object_points.push_back({obj.at(i, 0), obj.at(i, 1), obj.at(i, 2)});
    for (py::ssize_t i = 0; i < img.shape(0); ++i) view.image_points.push_back({img.at(i, 0), img.at(i, 1)});
    if (!base_from_hand.is_none()) view.base_from_hand = ToMatrix4(poses[v], "base_from_hand" + at);
    if (!joints.is_none()) {
      try {
        view.joints = py::cast<std::vector<double>>(angles[v]);
      } catch (const py::cast_error&) {
        throw py::value_error("joints" + at + ": expected a sequence of numbers (rad)");
      }
    }
    if (v < files.size()) view.image = py::cast<std::string>(files[v]);
    in.views.push_back(std::move(view));
  }
  if (!camera_matrix.is_none()) {
    Array k = Array::ensure(camera_matrix);
    if (!k || k.ndim() != 2 || k.shape(0) != 3 || k.shape(1) != 3)
      throw py::value_error("camera_matrix: expected a 3 x 3 matrix");
    const double* p = k.data();
    // [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]: no skew (the model has none).
    if (p[1] != 0.0 || p[3] != 0.0 || p[6] != 0.0 || p[7] != 0.0 || p[8] != 1.0)
      throw py::value_error("camera_matrix: expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (no skew)");
    Intrinsics intrinsics;
    intrinsics.fx = p[0];
    intrinsics.cx = p[2];
    intrinsics.fy = p[4];
    intrinsics.cy = p[5];
    if (!dist_coeffs.is_none()) {
      Array dist = Array::ensure(dist_coeffs);
      if (!dist || dist.size() > 5 || (dist.size() != 4 && dist.size() != 5 && dist.size() != 0))
        throw py::value_error("dist_coeffs: expected 4 or 5 numbers (k1, k2, p1, p2[, k3])");
      for (py::ssize_t i = 0; i < dist.size(); ++i) intrinsics.distortion[i] = dist.data()[i];
    }
    in.initial_intrinsics = intrinsics;
  } else if (!dist_coeffs.is_none()) {
    throw py::value_error("dist_coeffs: given without camera_matrix");
  }
  if (!initial_hand_from_camera.is_none())
    in.initial_hand_from_camera = ToMatrix4(initial_hand_from_camera, "initial_hand_from_camera");
  in.urdf_xml = urdf_xml;
  in.base_link = base_link;
  in.tip_link = tip_link;
  Dataset out;
  Check(MakeDataset(in, &out));
  return out;
}

}  // namespace
}  // namespace activecal::api

PYBIND11_MODULE(_activecal, m) {
  using namespace activecal::api;
  m.doc() = "activecal: hand-eye and camera calibration of a robot, with every sigma (activecal/activecal.h)";
  static py::exception<StatusError> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const StatusError& e) {
      py::object type = py::reinterpret_borrow<py::object>(error.ptr());
      py::object instance = type(e.what());
      instance.attr("code") = e.code;
      PyErr_SetObject(error.ptr(), instance.ptr());
    }
  });
  m.attr("__version__") = Version();
  m.def("_add_codec_candidate", &activecal::AddImageCodecModuleCandidate, py::arg("path"),
        "where to look first for OpenCV's image codecs module (the package's own install)");

  py::class_<Dataset>(m, "Dataset", "a dataset ready to calibrate (datasets/FORMAT.md)")
      .def_property_readonly("num_views", &Dataset::num_views)
      .def_property_readonly("num_points", &Dataset::num_points)
      .def_property_readonly("name", &Dataset::name)
      .def_property_readonly("warnings", &Dataset::warnings,
                             "what was repaired or left out on the way in, one line each")
      .def("__repr__", [](const Dataset& d) {
        return "<activecal.Dataset '" + d.name() + "': " + std::to_string(d.num_views()) + " views, " +
               std::to_string(d.num_points()) + " points>";
      });

  py::class_<Result>(m, "Result", "a calibration's answer, sigmas and verdict")
      .def_property_readonly("camera_matrix",
                             [](const Result& r) {
                               py::array_t<double> k({3, 3});
                               double* p = k.mutable_data();
                               const Intrinsics& i = r.intrinsics;
                               const double values[9] = {i.fx, 0, i.cx, 0, i.fy, i.cy, 0, 0, 1};
                               for (int j = 0; j < 9; ++j) p[j] = values[j];
                               return k;
                             })
      .def_property_readonly("dist_coeffs",
                             [](const Result& r) {
                               py::array_t<double> d(5);
                               for (int j = 0; j < 5; ++j) d.mutable_data()[j] = r.intrinsics.distortion[j];
                               return d;
                             })
      .def_property_readonly("image_size",
                             [](const Result& r) { return std::make_pair(r.intrinsics.width, r.intrinsics.height); })
      .def_property_readonly("hand_eye_name", [](const Result& r) { return r.hand_eye.name; })
      .def_property_readonly("hand_from_camera", [](const Result& r) { return FromMatrix4(r.hand_eye.a_from_b); })
      .def_property_readonly("hand_eye_translation_sigma_mm",
                             [](const Result& r) { return Vector3(r.hand_eye.translation_sigma_mm); })
      .def_property_readonly("hand_eye_rotation_sigma_deg",
                             [](const Result& r) { return Vector3(r.hand_eye.rotation_sigma_deg); })
      .def_property_readonly("world_from_base",
                             [](const Result& r) {
                               py::list out;
                               for (const PoseEstimate& s : r.stations) out.append(FromMatrix4(s.a_from_b));
                               return out;
                             })
      .def_readonly("reprojection_rms_px", &Result::reprojection_rms_px)
      .def_readonly("noise_sigma_px", &Result::noise_sigma_px)
      .def_readonly("noise_measured", &Result::noise_measured)
      .def_readonly("robot_sigma_mm", &Result::robot_sigma_mm)
      .def_readonly("robot_sigma_deg", &Result::robot_sigma_deg)
      .def_readonly("closed_form_method", &Result::closed_form_method)
      .def_readonly("closed_form_rms_px", &Result::closed_form_rms_px)
      .def_property_readonly("closed_form_hand_from_camera",
                             [](const Result& r) { return FromMatrix4(r.closed_form_hand_eye); })
      .def_readonly("verdict", &Result::verdict)
      .def_readonly("verdict_headline", &Result::verdict_headline)
      .def_readonly("verdict_reasons", &Result::verdict_reasons)
      .def_readonly("warnings", &Result::warnings)
      .def_readonly("result_yaml", &Result::result_yaml)
      .def_readonly("result_json", &Result::result_json)
      .def_readonly("camera_yaml", &Result::camera_yaml)
      .def_readonly("exports_yaml", &Result::exports_yaml)
      .def_readonly("exports_urdf", &Result::exports_urdf)
      .def_readonly("camera_info_yaml", &Result::camera_info_yaml)
      .def_readonly("easy_handeye_yaml", &Result::easy_handeye_yaml)
      .def("write", [](const Result& r, const std::string& path) { Check(WriteResult(r, path)); }, py::arg("path"),
           "writes the result file (.yaml or .json) and the files beside it, as activecal_calibrate does")
      .def("write_report",
           [](const Result& r, const std::string& folder) {
             py::gil_scoped_release release;
             Check(WriteReport(r, folder));
           },
           py::arg("folder"), "writes report.html and its figures into folder");

  m.def("make_dataset", &MakeDatasetPy, py::arg("object_points"), py::arg("image_points"),
        py::arg("base_from_hand") = py::none(), py::arg("joints") = py::none(), py::arg("image_size"),
        py::arg("setup") = "eye_in_hand", py::arg("camera_matrix") = py::none(), py::arg("dist_coeffs") = py::none(),
        py::arg("initial_hand_from_camera") = py::none(), py::arg("name") = "dataset", py::arg("urdf_xml") = "",
        py::arg("base_link") = "", py::arg("tip_link") = "", py::arg("images") = py::none(),
        "a dataset from arrays: per view the target's points (n, 3) in its frame (m) and (n, 2) in the image (px), "
        "and the robot's base_from_hand (4 x 4, m) or joint angles");
  m.def(
      "read_dataset",
      [](const std::string& folder) {
        Dataset d;
        Check(ReadDataset(folder, &d));
        return d;
      },
      py::arg("folder"));
  m.def(
      "write_dataset", [](const Dataset& d, const std::string& folder) { Check(WriteDataset(d, folder)); },
      py::arg("dataset"), py::arg("folder"));
  m.def(
      "import_folder",
      [](py::kwargs kwargs) {
        ImportOptions options;
        ImportFields().Apply(kwargs, &options, "import_folder");
        // Units given are units stated (a file's own distance_unit then yields).
        options.pose_units_stated = kwargs.contains("pose_units");
        options.pose_angle_units_stated = kwargs.contains("pose_angle_units");
        Dataset d;
        Status s;
        {
          py::gil_scoped_release release;
          s = ImportFolder(options, &d);
        }
        Check(s);
        return d;
      },
      "a folder of images and the robot's poses, as activecal_import --source=folder (keyword arguments named as "
      "its flags: images, poses, setup, target, target_rows, ...)");
  m.def(
      "calibrate",
      [](const Dataset& dataset, py::kwargs kwargs) {
        CalibrateOptions options;
        CalibrateFields().Apply(kwargs, &options, "calibrate");
        // Ctrl-C in Python stops the job: the calling thread (the only one
        // Python delivers signals to) looks at most every 50 ms, taking the
        // GIL; once a signal was seen every poll, on any thread, says stop.
        struct Stop {
          std::thread::id caller = std::this_thread::get_id();
          std::atomic<bool> stopped{false};
          std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();
        };
        auto stop = std::make_shared<Stop>();
        options.should_stop = [stop] {
          if (stop->stopped.load()) return true;
          if (std::this_thread::get_id() != stop->caller) return false;
          const auto now = std::chrono::steady_clock::now();
          if (now - stop->last < std::chrono::milliseconds(50)) return false;
          stop->last = now;
          py::gil_scoped_acquire acquire;
          if (PyErr_CheckSignals() != 0) stop->stopped.store(true);
          return stop->stopped.load();
        };
        Result r;
        Status s;
        {
          py::gil_scoped_release release;
          s = Calibrate(dataset, options, &r);
        }
        if (PyErr_Occurred()) throw py::error_already_set();
        Check(s);
        return r;
      },
      py::arg("dataset"),
      "the closed form, then one refinement, the uncertainty and the checks, as activecal_calibrate (keyword "
      "arguments named as its flags)");
}
