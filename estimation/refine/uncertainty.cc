#include "estimation/refine/uncertainty.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <ceres/covariance.h>

#include "estimation/refine/covariance.h"
#include "estimation/refine/problem.h"
#include "kinematics/urdf_chain.h"

namespace activecal {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

// The problem the refinement ended on: its options with the parameters
// the observability check held, at the refined estimate.
StatusOr<std::unique_ptr<BundleProblem>> RebuildProblem(const Dataset& dataset, const RefineResult& result,
                                                        const RefineOptions& options) {
  RefineOptions o = options;
  for (RefineParameter p : result.fixed_by_observability) o.parameters.Set(p, false);
  for (const std::string& name : result.fixed_distortion_by_observability) {
    for (int k = 0; k < kNumDistortionCoefficients; ++k) {
      if (name == DistortionCoefficientName(k)) o.parameters.distortion_held[k] = true;
    }
  }
  return BuildProblem(dataset, result.summary.estimate, o);
}

std::string Format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

}  // namespace

Status UncertaintyOptions::Validate() const {
  if (given_sigma_px && !(*given_sigma_px > 0.0)) return Status::Error("the given sigma_px must be positive");
  if (!(outlier_sigmas > 0.0) || !(flag_image_sigmas > 0.0)) return Status::Error("sigma multiples must be positive");
  if (!(flag_floor_px >= 0.0) || !std::isfinite(flag_floor_px))
    return Status::Error("flag_floor_px must be finite and >= 0");
  return Status::Ok();
}

StatusOr<UncertaintySummary> AnalyzeUncertainty(const Dataset& dataset, const RefineResult& result,
                                                const RefineOptions& options, const UncertaintyOptions& u) {
  if (Status s = u.Validate(); !s.ok()) return s;
  auto built = RebuildProblem(dataset, result, options);
  if (!built.ok()) return built.status();
  BundleProblem& bp = **built;
  UncertaintySummary out;
  const double assumed = options.measurement.sigma_px;

  // Residuals: the variance factor and the per-image table.
  std::set<std::pair<int, std::string>> outlier_set;
  for (const OutlierReport& o : result.summary.outliers) outlier_set.insert({o.observation, o.feature});
  const bool robust = options.measurement.point_loss.type != LossType::kNone ||
                      options.measurement.segment_loss.type != LossType::kNone ||
                      options.measurement.conic_loss.type != LossType::kNone;
  double whitened_ss = 0.0;
  int residuals = 0;
  struct PerImage {
    int features = 0, residuals = 0;
    double ss_px = 0.0, worst = 0.0;
    std::string worst_label;
    std::vector<double> rms;
  };
  std::map<int, PerImage> per_image;
  const std::vector<double> feature_rms = bp.FeatureRmsPx();
  for (size_t k = 0; k < bp.features().size(); ++k) {
    const FeatureBlock& f = bp.features()[k];
    const double rms = feature_rms[k];
    if (!std::isfinite(rms)) continue;
    PerImage& pi = per_image[f.observation];
    ++pi.features;
    pi.residuals += f.num_residuals;
    pi.ss_px += rms * rms * f.num_residuals;
    pi.rms.push_back(rms);
    if (rms > pi.worst) {
      pi.worst = rms;
      pi.worst_label = f.label();
    }
    if (robust && outlier_set.count({f.observation, f.label()})) continue;
    whitened_ss += (rms / f.sigma_px) * (rms / f.sigma_px) * f.num_residuals;
    residuals += f.num_residuals;
  }
  NoiseEstimate& noise = out.noise;
  noise.assumed_sigma_px = assumed;
  noise.residuals = residuals;
  noise.parameters = static_cast<int>(bp.columns().size());
  const int redundancy = residuals - noise.parameters;
  if (u.given_sigma_px) {
    noise.a_posteriori = false;
    noise.sigma_px = *u.given_sigma_px;
    noise.variance_factor = (*u.given_sigma_px / assumed) * (*u.given_sigma_px / assumed);
  } else if (redundancy > 0) {
    noise.a_posteriori = true;
    noise.variance_factor = whitened_ss / redundancy;
    noise.sigma_px = assumed * std::sqrt(noise.variance_factor);
  } else {
    noise.a_posteriori = false;
    noise.sigma_px = assumed;
    noise.variance_factor = 1.0;
    out.warnings.push_back("as many parameters as residuals: the noise cannot be measured, sigmas are at sigma_px " +
                           Format("%.3g", assumed));
  }
  const double scale = std::sqrt(noise.variance_factor);  // multiplies every sigma

  for (const auto& [i, pi] : per_image) {
    ImageResidual r;
    r.observation = i;
    r.image = dataset.observations[i].image;
    r.station = dataset.observations[i].station;
    r.features = pi.features;
    r.rms_px = pi.residuals > 0 ? std::sqrt(pi.ss_px / pi.residuals) : 0.0;
    r.worst_px = pi.worst;
    r.worst_feature = pi.worst_label;
    const double feature_limit = std::max(u.outlier_sigmas * noise.sigma_px, u.flag_floor_px);
    const double image_limit = std::max(u.flag_image_sigmas * noise.sigma_px, u.flag_floor_px);
    // "4 times the noise (0.3 px)", or "the 0.25 px floor (noise 0.02 px)"
    // where the floor decides.
    const auto above = [&](double sigmas, double limit) {
      return limit > sigmas * noise.sigma_px
                 ? "the " + Format("%.3g", limit) + " px floor (noise " + Format("%.3g", noise.sigma_px) + " px)"
                 : Format("%.3g", sigmas) + " times the noise (" + Format("%.3g", noise.sigma_px) + " px)";
    };
    for (double rms : pi.rms) r.outliers += rms > feature_limit ? 1 : 0;
    if (r.rms_px > image_limit) {
      r.flagged = true;
      r.why = "RMS " + Format("%.3g", r.rms_px) + " px is above " + above(u.flag_image_sigmas, image_limit);
    } else if (r.outliers > 0) {
      r.flagged = true;
      r.why = std::to_string(r.outliers) + (r.outliers == 1 ? " feature" : " features") + " above " +
              above(u.outlier_sigmas, feature_limit) + ", the worst " + r.worst_feature + " at " +
              Format("%.3g", r.worst_px) + " px";
    }
    out.images.push_back(r);
  }

  // Covariance: every global block with every other, each station with itself.
  const std::vector<double*>& blocks = bp.free_blocks();
  std::vector<int> block_offset(blocks.size(), 0), block_size(blocks.size(), 0);
  for (size_t b = 0, offset = 0; b < blocks.size(); ++b) {
    block_offset[b] = static_cast<int>(offset);
    block_size[b] = bp.problem().ParameterBlockTangentSize(blocks[b]);
    offset += static_cast<size_t>(block_size[b]);
  }
  std::vector<int> globals;
  for (size_t b = 0; b < blocks.size(); ++b)
    if (bp.free_block_station()[b] < 0) globals.push_back(static_cast<int>(b));
  std::vector<std::pair<const double*, const double*>> pairs;
  for (size_t i = 0; i < globals.size(); ++i)
    for (size_t j = i; j < globals.size(); ++j) pairs.emplace_back(blocks[globals[i]], blocks[globals[j]]);
  for (size_t b = 0; b < blocks.size(); ++b)
    if (bp.free_block_station()[b] >= 0) pairs.emplace_back(blocks[b], blocks[b]);
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  co.num_threads = options.solver.threads;
  ceres::Covariance covariance(co);
  const std::vector<ParameterColumn>& columns = bp.columns();
  // The global columns' covariance (intrinsics, hand-eye, offsets,
  // landmark), at the measured noise.
  std::vector<int> global_columns;
  for (int b : globals)
    for (int c = 0; c < block_size[b]; ++c) global_columns.push_back(block_offset[b] + c);
  Eigen::MatrixXd global_cov = Eigen::MatrixXd::Zero(global_columns.size(), global_columns.size());
  std::map<int, Eigen::MatrixXd> station_cov;
  // The normal equations' where they are as exact (covariance.h), else
  // SPARSE_QR's.
  const std::optional<Eigen::MatrixXd> dense = blocks.empty() ? std::nullopt : NormalEquationsCovariance(&bp);
  const auto block_of = [&](int a, int b, Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>* c) {
    if (dense) {
      *c = dense->block(block_offset[a], block_offset[b], block_size[a], block_size[b]);
    } else {
      covariance.GetCovarianceBlockInTangentSpace(blocks[a], blocks[b], c->data());
    }
  };
  if (blocks.empty()) {
    out.covariance_message = "no free parameters";
  } else if (!dense && !covariance.Compute(pairs, &bp.problem())) {
    out.covariance_message = "covariance not computed: the Jacobian is rank deficient at the solution";
  } else {
    out.has_covariance = true;
    std::map<int, int> global_start;  // block -> first row in global_cov
    for (size_t i = 0, row = 0; i < globals.size(); ++i) {
      global_start[globals[i]] = static_cast<int>(row);
      row += static_cast<size_t>(block_size[globals[i]]);
    }
    for (size_t i = 0; i < globals.size(); ++i) {
      for (size_t j = i; j < globals.size(); ++j) {
        const int a = globals[i], b = globals[j];
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(block_size[a], block_size[b]);
        block_of(a, b, &c);
        global_cov.block(global_start[a], global_start[b], block_size[a], block_size[b]) = c;
        global_cov.block(global_start[b], global_start[a], block_size[b], block_size[a]) = c.transpose();
      }
    }
    global_cov *= noise.variance_factor;
    for (size_t b = 0; b < blocks.size(); ++b) {
      const int k = bp.free_block_station()[b];
      if (k < 0) continue;
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(block_size[b], block_size[b]);
      block_of(static_cast<int>(b), static_cast<int>(b), &c);
      station_cov[k] = Eigen::MatrixXd(c) * noise.variance_factor;
    }
  }
  // Position of a named column in global_cov, or -1.
  const auto global_index = [&](const std::string& name) {
    for (size_t g = 0; g < global_columns.size(); ++g) {
      if (columns[global_columns[g]].name == name) return static_cast<int>(g);
    }
    return -1;
  };
  const auto sigma_of = [&](const std::string& name) {
    const int g = global_index(name);
    return (out.has_covariance && g >= 0) ? std::sqrt(std::max(0.0, global_cov(g, g))) : 0.0;
  };

  // Intrinsics.
  const CalibrationEstimate& e = result.summary.estimate;
  const Camera& cam = e.camera;
  const std::string f_unit = dataset.camera.has_pixel_pitch ? "m" : "px";
  const auto add = [&](const std::string& name, const std::string& unit, double value) {
    ParameterSigma p{name, unit, value, sigma_of(name), global_index(name) >= 0};
    out.intrinsics.push_back(p);
  };
  add("focal_length", f_unit, cam.focal_length);
  add("scale_x", "", cam.scale_x);
  add("principal_point.cx", "px", cam.cx);
  add("principal_point.cy", "px", cam.cy);
  for (int k = 0; k < (e.num_distortion == 5 ? 5 : 2); ++k) {
    add(std::string("distortion.") + DistortionCoefficientName(k), "", cam.distortion[k]);
  }
  {
    // fx = S f / dx, fy = f / dy, from the (f, S) covariance.
    const int gf = global_index("focal_length"), gs = global_index("scale_x");
    const double dx = cam.pixel_pitch_x, dy = cam.pixel_pitch_y;
    double vf = 0, vs = 0, cfs = 0;
    if (out.has_covariance && gf >= 0) vf = global_cov(gf, gf);
    if (out.has_covariance && gs >= 0) vs = global_cov(gs, gs);
    if (out.has_covariance && gf >= 0 && gs >= 0) cfs = global_cov(gf, gs);
    const double a = cam.scale_x / dx, b = cam.focal_length / dx;
    out.intrinsics.push_back(
        ParameterSigma{"fx", "px", cam.fx(), std::sqrt(std::max(0.0, a * a * vf + b * b * vs + 2 * a * b * cfs)),
                       gf >= 0 || gs >= 0});
    out.intrinsics.push_back(ParameterSigma{"fy", "px", cam.fy(), std::sqrt(std::max(0.0, vf)) / dy, gf >= 0});
  }

  // Poses: translations straight from the tangent, rotations twice the
  // quaternion tangent (see the header).
  const auto pose_sigma = [&](const Eigen::MatrixXd& c, PoseSigma* p) {
    for (int i = 0; i < 3; ++i) {
      p->rotation_sigma_rad[i] = 2.0 * std::sqrt(std::max(0.0, c(i, i)));
      p->translation_sigma_m[i] = std::sqrt(std::max(0.0, c(3 + i, 3 + i)));
    }
    p->has_sigma = true;
  };
  out.hand_eye.name = "hand_from_camera";
  out.hand_eye.pose = e.hand_from_camera;
  const int h0 = global_index("hand_from_camera.rotation[0]");
  if (out.has_covariance && h0 >= 0) pose_sigma(global_cov.block(h0, h0, 6, 6), &out.hand_eye);
  for (size_t k = 0; k < e.world_from_base.size(); ++k) {
    PoseSigma s;
    s.name = "stations[" + std::to_string(k) + "]";
    s.pose = e.world_from_base[k];
    s.planar = dataset.robot.model.base == BaseType::kPlanar;
    const auto it = station_cov.find(static_cast<int>(k));
    if (it != station_cov.end()) {
      if (s.planar) {
        for (int i = 0; i < 3; ++i) s.planar_sigma[i] = std::sqrt(std::max(0.0, it->second(i, i)));
        s.has_sigma = true;
      } else {
        pose_sigma(it->second, &s);
      }
    }
    out.stations.push_back(s);
  }

  // Correlations.
  if (out.has_covariance) {
    const int gf = global_index("focal_length");
    const int gt = global_index("hand_from_camera.translation.x");
    if (gf >= 0 && gt >= 0) {
      // The hand-eye translation along the camera's optical axis (its z,
      // expressed in the hand frame) against f: both scale a target seen
      // face on.
      const Eigen::Vector3d d = e.hand_from_camera.RotationMatrix().col(2);
      const Eigen::Matrix3d ctt = global_cov.block(gt, gt, 3, 3);
      const Eigen::Vector3d ctf = global_cov.block(gt, gf, 3, 1);
      const double var_d = d.dot(ctt * d), var_f = global_cov(gf, gf);
      if (var_d > 0.0 && var_f > 0.0) {
        out.correlations.push_back(Correlation{
            "hand_from_camera translation along the optical axis", "focal_length", d.dot(ctf) / std::sqrt(var_d * var_f),
            "a camera moved along its axis and a focal length scaled to match give the same image of a target seen "
            "face on: near +-1, the hand-eye's depth is only as good as f"});
      }
    }
    // The strongest other pairs.
    struct Pair {
      int a, b;
      double rho;
    };
    std::vector<Pair> strongest;
    for (size_t i = 0; i < global_columns.size(); ++i) {
      for (size_t j = i + 1; j < global_columns.size(); ++j) {
        const double v = global_cov(i, i) * global_cov(j, j);
        if (!(v > 0.0)) continue;
        strongest.push_back(Pair{static_cast<int>(i), static_cast<int>(j), global_cov(i, j) / std::sqrt(v)});
      }
    }
    std::sort(strongest.begin(), strongest.end(),
              [](const Pair& x, const Pair& y) { return std::abs(x.rho) > std::abs(y.rho); });
    for (size_t k = 0; k < strongest.size() && k < 3; ++k) {
      out.correlations.push_back(Correlation{columns[global_columns[strongest[k].a]].name,
                                             columns[global_columns[strongest[k].b]].name, strongest[k].rho,
                                             "among the strongest correlations of the calibrated parameters"});
    }
  } else {
    out.warnings.push_back(out.covariance_message);
  }
  (void)scale;
  return out;
}

std::string UncertaintyMarkdown(const UncertaintySummary& s, const Dataset& dataset) {
  std::ostringstream md;
  md.setf(std::ios::fixed);
  const NoiseEstimate& n = s.noise;
  md << "## Uncertainty\n\n";
  md.precision(3);
  md << "Pixel noise " << n.sigma_px << " px, "
     << (n.a_posteriori ? "measured from the residuals (a-posteriori variance factor " : "as given (variance factor ")
     << n.variance_factor << ", " << n.residuals << " residuals, " << n.parameters
     << " free parameters); every sigma below holds at this noise.\n\n";
  if (!s.has_covariance) md << "No covariance: " << s.covariance_message << "\n\n";
  md << "| intrinsic | value | sigma | unit |\n| --- | --- | --- | --- |\n";
  md.precision(6);
  for (const ParameterSigma& p : s.intrinsics) {
    md << "| " << p.name << " | " << p.value << " | ";
    if (p.free) {
      md << p.sigma;
    } else {
      md << "held";
    }
    md << " | " << p.unit << " |\n";
  }
  const bool eye_to_hand = dataset.robot.setup == HandEyeSetup::kEyeToHand;
  const auto pose_rows = [&](const PoseSigma& p, const std::string& label) {
    const Eigen::Vector3d t = p.pose.translation * 1e3;
    const Eigen::Vector3d rpy = UrdfRpy(p.pose.RotationMatrix()) * kDegPerRad;
    md.precision(2);
    md << "| " << label << " | " << t.x() << ", " << t.y() << ", " << t.z() << " | ";
    if (p.has_sigma && !p.planar) {
      md << p.translation_sigma_m.x() * 1e3 << ", " << p.translation_sigma_m.y() * 1e3 << ", "
         << p.translation_sigma_m.z() * 1e3;
    } else if (p.has_sigma) {
      md << p.planar_sigma.x() * 1e3 << ", " << p.planar_sigma.y() * 1e3 << ", -";
    } else {
      md << "-";
    }
    md.precision(3);
    md << " | " << rpy.x() << ", " << rpy.y() << ", " << rpy.z() << " | ";
    if (p.has_sigma && !p.planar) {
      md << p.rotation_sigma_rad.x() * kDegPerRad << ", " << p.rotation_sigma_rad.y() * kDegPerRad << ", "
         << p.rotation_sigma_rad.z() * kDegPerRad;
    } else if (p.has_sigma) {
      md << "yaw " << p.planar_sigma.z() * kDegPerRad;
    } else {
      md << "-";
    }
    md << " |\n";
  };
  md << "\n| pose | translation (mm) | sigma (mm) | roll, pitch, yaw (deg; R = Rz Ry Rx) | sigma about x, y, z (deg) "
        "|\n| --- | --- | --- | --- | --- |\n";
  pose_rows(s.hand_eye, eye_to_hand ? "base_from_camera (our hand_from_camera, eye-to-hand)" : "hand_from_camera");
  for (const PoseSigma& p : s.stations) pose_rows(p, p.name + " world_from_base");
  if (!s.correlations.empty()) {
    md << "\n| correlation | rho | why it matters |\n| --- | --- | --- |\n";
    md.precision(3);
    for (const Correlation& c : s.correlations) md << "| " << c.a << " / " << c.b << " | " << c.rho << " | " << c.meaning << " |\n";
  }
  md << "\n| observation | image | features | RMS (px) | worst (px) | worst feature | outliers | flagged |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  md.precision(3);
  for (const ImageResidual& r : s.images) {
    md << "| " << r.observation << " | " << (r.image.empty() ? "-" : r.image) << " | " << r.features << " | "
       << r.rms_px << " | " << r.worst_px << " | " << r.worst_feature << " | " << r.outliers << " | "
       << (r.flagged ? r.why : "") << " |\n";
  }
  return md.str();
}

}  // namespace activecal
