// An eye-in-hand calibration from arrays with the public API: per image the
// chessboard's corners in its own frame (m) and in the image (px), and the
// flange's pose the controller reported. Here the arrays are made up from a
// known camera and hand-eye, so the answer can be checked; yours come from
// a corner detector and the robot.
#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Geometry>
#include <activecal/activecal.h>

namespace ac = activecal::api;

int main() {
  const Eigen::Isometry3d hand_from_camera(Eigen::Translation3d(0.03, -0.05, 0.11) *
                                           Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  const Eigen::Isometry3d base_from_target(Eigen::Translation3d(0.6, 0.0, 0.0));
  std::mt19937 rng(1);
  std::normal_distribution<double> noise_px(0.0, 0.3);
  ac::DatasetInput input;
  input.image_width = 1280;
  input.image_height = 1024;
  for (int v = 0; v < 12; ++v) {  // the camera 0.5 m above the board, tilted 20 deg, around it
    const double a = 2.0 * M_PI * v / 12;
    const Eigen::Isometry3d target_from_camera(
        Eigen::Translation3d(0.1 + 0.17 * std::cos(a), 0.06 + 0.17 * std::sin(a), -0.47) *
        Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitX()) *
        Eigen::AngleAxisd(-a, Eigen::Vector3d::UnitZ()));
    const Eigen::Isometry3d base_from_hand = base_from_target * target_from_camera * hand_from_camera.inverse();
    ac::View view;
    view.base_from_hand.emplace();
    for (int i = 0; i < 16; ++i) (*view.base_from_hand)[i] = base_from_hand.matrix()(i / 4, i % 4);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 9; ++c) {
        const Eigen::Vector3d p(0.025 * c, 0.025 * r, 0.0), q = target_from_camera.inverse() * p;
        view.object_points.push_back({p.x(), p.y(), p.z()});
        view.image_points.push_back({640 + 1400 * q.x() / q.z() + noise_px(rng),
                                     512 + 1400 * q.y() / q.z() + noise_px(rng)});
      }
    input.views.push_back(view);
  }
  ac::Dataset dataset;
  ac::Result result;
  ac::Status status = ac::MakeDataset(input, &dataset);
  if (status.ok()) status = ac::Calibrate(dataset, ac::CalibrateOptions(), &result);
  if (!status.ok()) {
    std::fprintf(stderr, "calibration failed: %s\n", status.message.c_str());
    return status.code_number();
  }
  const ac::PoseEstimate& x = result.hand_eye;
  std::printf("%s translation (mm): %.2f %.2f %.2f  sigma %.2f %.2f %.2f  (truth 30 -50 110)\n", x.name.c_str(),
              1e3 * x.a_from_b[3], 1e3 * x.a_from_b[7], 1e3 * x.a_from_b[11], x.translation_sigma_mm[0],
              x.translation_sigma_mm[1], x.translation_sigma_mm[2]);
  std::printf("fx %.1f fy %.1f px, reprojection RMS %.3f px, noise %.3f px; verdict: %s (%s)\n",
              result.intrinsics.fx, result.intrinsics.fy, result.reprojection_rms_px, result.noise_sigma_px,
              result.verdict.c_str(), result.verdict_headline.c_str());
  const double error_mm = 1e3 * (Eigen::Vector3d(x.a_from_b[3], x.a_from_b[7], x.a_from_b[11]) -
                                 hand_from_camera.translation()).norm();
  return error_mm < 2.0 ? 0 : 1;
}
