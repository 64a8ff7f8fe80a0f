// End to end: activecal_import turns ViSP's eye-in-hand set into a dataset
// that activecal_check accepts (skipped when ../shared/datasets/real is
// absent), and rejects bad flags with exit 1 and one stderr line.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace {

namespace fs = std::filesystem;
const std::string kRealDir = ACTIVECAL_SOURCE_DIR "/../shared/datasets/real";

struct Result {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

Result RunProgram(const std::string& program, const std::string& args) {
  const char* bin = std::getenv("ACTIVECAL_BIN");
  const std::string dir = bin ? bin : ACTIVECAL_BINARY_DIR "/bin";
  const std::string cmd = dir + "/" + program + " " + args + " 2>&1";
  Result r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string ReadText(const std::string& path) {
  std::string text;
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (f == nullptr) return text;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  std::fclose(f);
  return text;
}

std::string TempDir() {
  std::string templ = (fs::temp_directory_path() / "activecal_import_XXXXXX").string();
  EXPECT_NE(::mkdtemp(templ.data()), nullptr);
  return templ;
}

TEST(Import, VispEyeInHandBecomesAValidDataset) {
  const std::string input = kRealDir + "/visp_hand_eye/eye_in_hand";
  if (!fs::is_directory(input)) GTEST_SKIP() << "no " << input;
  const std::string out = TempDir() + "/visp";
  const Result r = RunProgram("activecal_import", "--source=visp_eye_in_hand --input=" + input + " --out=" + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("8 used, 0 left out (of 8)"), std::string::npos) << r.output;
  const Result check = RunProgram("activecal_check", "--dataset=" + out);
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(check.output.find("base spatial"), std::string::npos) << check.output;
  fs::remove_all(fs::path(out).parent_path());
}

// Bad images (unreadable, empty, wrong size, target absent or cut off) each
// give a warning and are left out; the rest is imported.
TEST(Import, BadImagesAreLeftOutWithWarnings) {
  const std::string input = kRealDir + "/visp_hand_eye/eye_in_hand";
  if (!fs::is_directory(input)) GTEST_SKIP() << "no " << input;
  const std::string dir = TempDir();
  for (int n = 1; n <= 7; ++n) {
    fs::copy_file(input + "/franka_pose_rPe_" + std::to_string(n) + ".yaml",
                  dir + "/franka_pose_rPe_" + std::to_string(n) + ".yaml");
  }
  for (int n : {1, 2, 3}) {
    fs::copy_file(input + "/franka_image-" + std::to_string(n) + ".png",
                  dir + "/franka_image-" + std::to_string(n) + ".png");
  }
  { std::FILE* f = std::fopen((dir + "/franka_image-4.png").c_str(), "w"); std::fputs("not a png", f); std::fclose(f); }
  { std::FILE* f = std::fopen((dir + "/franka_image-5.png").c_str(), "w"); std::fclose(f); }
  cv::imwrite(dir + "/franka_image-6.png", cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)));
  // Target cut off: the left 60% of image 1 only.
  cv::Mat cut = cv::imread(input + "/franka_image-1.png", cv::IMREAD_GRAYSCALE);
  cut(cv::Rect(cut.cols * 6 / 10, 0, cut.cols - cut.cols * 6 / 10, cut.rows)).setTo(255);
  cv::imwrite(dir + "/franka_image-7.png", cut);
  const Result r = RunProgram("activecal_import", "--source=visp_eye_in_hand --input=" + dir + " --out=" + dir + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("3 used, 4 left out (of 7)"), std::string::npos) << r.output;
  for (const char* name : {"franka_image-4.png: cannot be decoded: not an image", "franka_image-5.png: empty file",
                           "franka_image-6.png: size 320x240", "franka_image-7.png: chessboard not found"})
    EXPECT_NE(r.output.find(name), std::string::npos) << name << "\n" << r.output;
  EXPECT_EQ(RunProgram("activecal_check", "--dataset=" + dir + "/out").exit_code, 0);
  // The images left out travel with the dataset, each with why, and the
  // calibration's report and result list them.
  const std::string yaml = ReadText(dir + "/out/dataset.yaml");
  const size_t section = yaml.find("\nleft_out:");
  ASSERT_NE(section, std::string::npos) << yaml.substr(0, 2000);
  for (const char* name : {"franka_image-4.png", "franka_image-5.png", "franka_image-6.png", "franka_image-7.png",
                           "chessboard not found", "empty file", "size 320x240"})
    EXPECT_NE(yaml.find(name, section), std::string::npos) << name;
  const Result cal = RunProgram("activecal_calibrate",
                                "--dataset=" + dir + "/out --out=" + dir + "/result.yaml --report=" + dir + "/report");
  EXPECT_NE(cal.output.find("images left out at import: 4"), std::string::npos) << cal.output;
  if (cal.exit_code == 0) {
    const std::string html = ReadText(dir + "/report/report.html");
    EXPECT_NE(html.find("franka_image-7.png: chessboard not found"), std::string::npos);
    EXPECT_NE(html.find("4 of 7 images left out"), std::string::npos);
    EXPECT_EQ(html.find("Verdict: Good"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(Import, BadFlagsFailWithOneLine) {
  const std::string out = TempDir();
  const Result bogus = RunProgram("activecal_import", "--source=bogus --input=/nonexistent --out=" + out + "/x");
  EXPECT_EQ(bogus.exit_code, 1);
  EXPECT_NE(bogus.output.find("unknown source 'bogus'"), std::string::npos) << bogus.output;
  const Result missing = RunProgram("activecal_import", "--source=tabb --input=/nonexistent --out=" + out + "/x");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("not a folder"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(out + "/x"));
  // A folder without the source's files: no abort, one message.
  const Result empty = RunProgram("activecal_import", "--source=visp_eye_in_hand --input=" + out + " --out=" + out + "/x");
  EXPECT_EQ(empty.exit_code, 1);
  EXPECT_NE(empty.output.find("no images"), std::string::npos) << empty.output;
  fs::remove_all(out);
}

}  // namespace
