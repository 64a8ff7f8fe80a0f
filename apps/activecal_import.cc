// activecal_import --source=tabb|visp_eye_in_hand|visp_eye_to_hand|visp_chessboard|visp_circles --input=DIR
// --out=DIR: turns one of the real image sets (../shared/datasets/real/*, see
// each SOURCE.md and estimation/detection/real_import.h) into a dataset in our format:
// the target's landmark points and segments, one spatial station (a fixed
// arm) or one per image (no robot), and per image its base_from_hand, its
// path and the detected features. Images that cannot be used are reported
// one line each on stderr and left out; the summary counts them.
#include <cstdio>
#include <filesystem>
#include <string>

#include <gflags/gflags.h>

#include "apps/common/app.h"
#include "apps/common/interrupt.h"
#include "apps/common/output_transaction.h"
#include "estimation/dataset/dataset_io.h"
#include "estimation/detection/real_import.h"

DEFINE_string(source, "", "tabb, visp_eye_in_hand, visp_eye_to_hand, visp_chessboard or visp_circles (required)");
DEFINE_string(input, "", "the source's folder, e.g. ../shared/datasets/real/tabb_rwhec_dataset1 (required)");
DEFINE_string(out, "", "output dataset folder (created; required)");
DEFINE_string(chessboard_detector, "classic",
              "classic: findChessboardCorners + cornerSubPix (reproduces the published calibrations); sb: "
              "cv::findChessboardCornersSB (lower reprojection RMS, but see estimation/detection/real_import.h)");
DEFINE_bool(absolute_image_paths, false,
            "write absolute image paths (default: relative to --out, so the images may stay where they are)");

namespace activecal {
namespace {

int Run() {
  if (FLAGS_source.empty()) return app::Fail("--source is required (tabb, visp_eye_in_hand, visp_eye_to_hand, visp_chessboard, visp_circles)");
  if (FLAGS_input.empty()) return app::Fail("--input is required: the source's folder");
  if (FLAGS_out.empty()) return app::Fail("--out is required: the dataset folder to write");
  const auto source = ParseRealSource(FLAGS_source);
  if (!source.ok()) return app::Fail("--source: " + source.message());
  RealImportOptions options;
  if (FLAGS_chessboard_detector == "sb") {
    options.detect.chessboard_detector = ChessboardDetector::kSectorBased;
  } else if (FLAGS_chessboard_detector != "classic") {
    return app::Fail("--chessboard_detector: expected sb or classic, got '" + FLAGS_chessboard_detector + "'");
  }
  options.dataset_dir = FLAGS_out;
  options.absolute_image_paths = FLAGS_absolute_image_paths;
  options.should_stop = app::StopRequested();
  const std::string dataset_path = FLAGS_out + "/dataset.yaml";
  app::SetInterruptedOutputs(dataset_path);
  // dataset.yaml is written at the end (apps/common/output_transaction.h),
  // never over a file of the source folder.
  app::OutputTransaction outputs;
  if (Status s = outputs.Declare(dataset_path, "the dataset"); !s.ok()) return app::Fail("--out: " + s.message());
  const auto result = ImportRealSet(*source, FLAGS_input, options);
  if (app::Interrupted()) return app::FailInterrupted(dataset_path);
  if (!result.ok()) return app::Fail(result.message());
  for (const std::string& w : result->warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  for (const std::string& f : result->image_files) outputs.AddInput(f);
  const auto staged = outputs.StageFile(dataset_path);
  if (!staged.ok()) return app::Fail(staged.message());
  const std::string staged_dir = std::filesystem::path(*staged).parent_path().string();
  if (Status s = WriteDataset(result->dataset, staged_dir); !s.ok()) return app::Fail(outputs.Describe(s.message()));
  // Read it back as every tool will: the written dataset must be valid, and
  // its image paths must lead from --out to the images.
  DatasetReadOptions no_images;
  no_images.check_images = false;
  const auto check = ReadDataset(staged_dir, no_images);
  if (!check.ok()) {
    return app::Fail("the written dataset does not read back: " + outputs.Describe(check.message()));
  }
  for (const Observation& o : check->observations) {
    // Lexically: --out may not exist yet (it is made at the commit).
    const std::filesystem::path image =
        (std::filesystem::path(o.image).is_absolute() ? std::filesystem::path(o.image)
                                                      : std::filesystem::absolute(FLAGS_out) / o.image)
            .lexically_normal();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(image, ec)) {
      return app::Fail("the written dataset does not read back: image " + image.string() + " not found from --out");
    }
  }
  if (Status s = outputs.Commit(); !s.ok()) {
    if (app::Interrupted()) return app::FailInterrupted(dataset_path);
    return app::Fail(outputs.Describe(s.message()));
  }
  size_t points = 0, segments = 0;
  for (const auto& o : result->dataset.observations) {
    points += o.points.size();
    segments += o.segments.size();
  }
  std::printf("source:       %s (%s %dx%d, square %g m)\n", FLAGS_source.c_str(),
              TargetTypeName(result->target.type), result->target.cols, result->target.rows,
              result->target.square);
  std::printf("images:       %d used, %d left out (of %d)\n", result->images_used,
              result->images_total - result->images_used, result->images_total);
  if (result->boards_flipped > 0)
    std::printf("corner order: reversed in %d views to agree with the robot poses\n", result->boards_flipped);
  std::printf("features:     %zu points, %zu segments\n", points, segments);
  std::printf("dataset:      %s/dataset.yaml\n", FLAGS_out.c_str());
  return 0;
}

}  // namespace
}  // namespace activecal

int main(int argc, char** argv) {
  activecal::app::Init(&argc, &argv,
                       "activecal_import --source=tabb|visp_eye_in_hand|visp_eye_to_hand|visp_chessboard|visp_circles --input=DIR --out=DIR");
  return activecal::Run();
}
