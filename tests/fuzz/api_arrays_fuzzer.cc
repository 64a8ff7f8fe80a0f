// Fuzzes the public API's way in from arrays (activecal/activecal.h
// MakeDataset, CalibrateOptions::Validate): any numbers a caller's arrays
// hold -- NaN, infinities, huge or denormal values, poses that are no
// rotation, mismatched counts, duplicate points -- must give a dataset or a
// Status, never a crash, an abort, an uncaught exception or a sanitizer
// report. The bytes are read as a small header, then per view a pose (raw
// 16 numbers, or built from a rotation vector and a translation) and its
// points (raw numbers, or on a grid so that views share points).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "activecal/activecal.h"

namespace {

struct ApiArrayBytes {
  const uint8_t* data;
  size_t size;
  size_t at = 0;
  uint8_t Byte() { return at < size ? data[at++] : 0; }
  uint16_t Short() { return static_cast<uint16_t>(Byte() | (Byte() << 8)); }
  double Number() {
    uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits |= static_cast<uint64_t>(Byte()) << (8 * i);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
};

activecal::api::Matrix4 ApiArrayPose(ApiArrayBytes* in) {
  activecal::api::Matrix4 m = activecal::api::Identity4();
  if (in->Byte() % 2 == 0) {
    for (double& v : m) v = in->Number();
    return m;
  }
  // A rotation vector (Rodrigues) and a translation: a valid pose whenever
  // the numbers are finite.
  double w[3], t[3];
  for (double& v : w) v = std::fmod(in->Number(), 7.0);
  for (double& v : t) v = in->Number();
  const double angle = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  const double k[3] = {angle > 0 ? w[0] / angle : 1, angle > 0 ? w[1] / angle : 0, angle > 0 ? w[2] / angle : 0};
  const double c = std::cos(angle), s = std::sin(angle), v = 1 - c;
  const double r[9] = {c + k[0] * k[0] * v,        k[0] * k[1] * v - k[2] * s, k[0] * k[2] * v + k[1] * s,
                       k[1] * k[0] * v + k[2] * s, c + k[1] * k[1] * v,        k[1] * k[2] * v - k[0] * s,
                       k[2] * k[0] * v - k[1] * s, k[2] * k[1] * v + k[0] * s, c + k[2] * k[2] * v};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[4 * i + j] = r[3 * i + j];
    m[4 * i + 3] = t[i];
  }
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace api = activecal::api;
  ApiArrayBytes in{data, size};
  const uint8_t flags = in.Byte();
  api::DatasetInput input;
  input.setup = flags & 1 ? api::Setup::kEyeToHand : api::Setup::kEyeInHand;
  input.image_width = static_cast<int>(in.Short()) - 8;  // some non-positive
  input.image_height = static_cast<int>(in.Short()) - 8;
  if (flags & 2) {
    api::Intrinsics k;
    k.width = flags & 16 ? input.image_width : 0;
    k.height = flags & 16 ? input.image_height : 0;
    k.fx = in.Number();
    k.fy = in.Number();
    k.cx = in.Number();
    k.cy = in.Number();
    for (double& d : k.distortion) d = in.Number();
    input.initial_intrinsics = k;
  }
  if (flags & 4) input.initial_hand_from_camera = ApiArrayPose(&in);
  if (flags & 8) input.base_frame = flags & 32 ? "base link" : "$(reboot)";
  const int views = in.Byte() % 9;
  for (int v = 0; v < views; ++v) {
    api::View view;
    const uint8_t kind = in.Byte();
    if (kind % 5 != 0) view.base_from_hand = ApiArrayPose(&in);
    if (kind % 7 == 0) view.joints = {in.Number(), in.Number()};
    const int points = in.Byte() % 65;
    const bool grid = kind & 64;
    for (int i = 0; i < points; ++i) {
      if (grid) {
        const uint8_t g = in.Byte();
        view.object_points.push_back({0.01 * (g % 16), 0.01 * (g / 16), 0.0});
        view.image_points.push_back({static_cast<double>(in.Short() % 2048), static_cast<double>(in.Short() % 2048)});
      } else {
        view.object_points.push_back({in.Number(), in.Number(), in.Number()});
        view.image_points.push_back({in.Number(), in.Number()});
      }
    }
    if (kind & 128 && !view.image_points.empty()) view.image_points.pop_back();  // counts that differ
    input.views.push_back(std::move(view));
  }
  api::Dataset dataset;
  const api::Status made = api::MakeDataset(input, &dataset);
  if (made.ok() && dataset.num_views() != views) __builtin_trap();
  if (!made.ok() && made.message.empty()) __builtin_trap();
  api::CalibrateOptions options;
  options.sigma_px = in.Number();
  options.robot_sigma_mm = in.Number();
  options.max_rms_px = in.Number();
  options.loss_scale_px = in.Number();
  static const char* const kLosses[] = {"none", "huber", "cauchy", "tukey", "l1", ""};
  options.loss = kLosses[in.Byte() % 6];
  (void)options.Validate();
  return 0;
}
