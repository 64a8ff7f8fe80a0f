#include "estimation/io/image_codec.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "estimation/io/image_codec_module.h"

#if !defined(ACTIVECAL_IMAGE_CODEC_MODULE) || !defined(ACTIVECAL_INSTALLED_IMAGE_CODEC_MODULE) || \
    !defined(ACTIVECAL_INSTALL_LIBDIR)
#error "the module's paths in the build and the install are set by estimation/io/CMakeLists.txt"
#endif

namespace activecal {
namespace {

namespace fs = std::filesystem;

constexpr const char* kModuleFile = "libactivecal_image_codec.so";

struct Loaded {
  const ActivecalImageCodecApi* api = nullptr;
  std::string path;   // the module loaded
  std::string error;  // why api is null
};

// The running program's folder, empty where /proc is not mounted.
std::string ProgramFolder() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : self.parent_path().string();
}

// Where the module may be, in order: where $ACTIVECAL_IMAGE_CODEC_MODULE
// says; the places added by AddImageCodecModuleCandidate (the Python
// package's install); beside the
// program (a build's bin/, or a program copied with its module); the
// installed layout seen from the program (PREFIX/bin/../LIBDIR/activecal/,
// so that an installed tree still works when moved); the install prefix
// this build was configured for; this build's own bin/.
std::mutex& ExtraMutex() {
  static std::mutex m;
  return m;
}
std::vector<std::string>& ExtraCandidates() {
  static std::vector<std::string> extra;
  return extra;
}

std::vector<std::string> Candidates(const std::string& folder) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("ACTIVECAL_IMAGE_CODEC_MODULE"); env != nullptr && *env != '\0')
    candidates.push_back(env);
  {
    std::lock_guard<std::mutex> lock(ExtraMutex());
    candidates.insert(candidates.end(), ExtraCandidates().begin(), ExtraCandidates().end());
  }
  if (!folder.empty()) {
    candidates.push_back((fs::path(folder) / kModuleFile).string());
    candidates.push_back(
        (fs::path(folder) / ".." / ACTIVECAL_INSTALL_LIBDIR / "activecal" / kModuleFile).lexically_normal().string());
  }
  candidates.push_back(ACTIVECAL_INSTALLED_IMAGE_CODEC_MODULE);
  candidates.push_back(ACTIVECAL_IMAGE_CODEC_MODULE);
  return candidates;
}

Loaded Load() {
  const std::string folder = ProgramFolder();
  const std::vector<std::string> candidates = Candidates(folder);
  Loaded out;
  for (const std::string& path : candidates) {
    std::error_code ec;
    if (!fs::exists(path, ec)) continue;
    // Kept loaded for the life of the program: never dlclose'd.
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* why = ::dlerror();
      out.error = path + ": " + (why ? why : "dlopen failed");
      continue;
    }
    using Entry = const ActivecalImageCodecApi* (*)();
    const auto entry = reinterpret_cast<Entry>(::dlsym(handle, kActivecalImageCodecSymbol));
    const ActivecalImageCodecApi* api = entry ? entry() : nullptr;
    if (api == nullptr || api->version != kActivecalImageCodecVersion) {
      out.error = path + ": not this build's image codec module";
      continue;
    }
    out.api = api;
    out.path = path;
    out.error.clear();
    return out;
  }
  if (out.error.empty()) {
    out.error = std::string(kModuleFile) + " is neither next to the program" +
                (folder.empty() ? std::string() : " (" + folder + ")") + " nor at " +
                ACTIVECAL_INSTALLED_IMAGE_CODEC_MODULE + " or " + ACTIVECAL_IMAGE_CODEC_MODULE +
                " ($ACTIVECAL_IMAGE_CODEC_MODULE names it)";
  }
  return out;
}

// Loaded once, by whichever thread asks first (a function-local static's
// initialisation is thread-safe).
const Loaded& Module() {
  static const Loaded loaded = Load();
  return loaded;
}

Status ModuleMissing() {
  return Status::Error("OpenCV's image codecs cannot be loaded (" + Module().error +
                       "); rebuild, or keep the module beside the program");
}

}  // namespace

void AddImageCodecModuleCandidate(const std::string& path) {
  std::lock_guard<std::mutex> lock(ExtraMutex());
  ExtraCandidates().push_back(path);
}

StatusOr<std::string> ImageCodecModulePath() {
  if (Module().api == nullptr) return ModuleMissing();
  return Module().path;
}

StatusOr<cv::Mat> DecodeImage(const std::string& bytes, DecodeAs as) {
  // OpenCV picks its decoder by signature, and its DICOM decoder (GDCM)
  // asserts on a malformed file, aborting the process. No format read here
  // is DICOM: bytes with its signature ("DICM" at byte 128) are refused
  // before OpenCV sees them, whatever their first bytes claim (a fuzzed
  // WebP header took that path).
  if (bytes.size() >= 132 && bytes.compare(128, 4, "DICM") == 0) {
    return Status::Error("cannot be decoded (it carries a DICOM signature at byte 128; DICOM is not read here)");
  }
  const ActivecalImageCodecApi* api = Module().api;
  if (api == nullptr) return Status::Error("cannot be decoded: " + ModuleMissing().message());
  cv::Mat image;
  std::string error;
  if (!api->decode(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), as == DecodeAs::kGrey ? 1 : 0,
                   &image, &error)) {
    return Status::Error("cannot be decoded (" + error + ")");
  }
  return image;
}

StatusOr<std::vector<unsigned char>> EncodeImage(const std::string& extension, const cv::Mat& image) {
  const ActivecalImageCodecApi* api = Module().api;
  if (api == nullptr) return ModuleMissing();
  std::vector<unsigned char> out;
  std::string error;
  if (!api->encode(extension.c_str(), &image, &out, &error)) return Status::Error(error);
  return out;
}

Status WriteImageFile(const std::string& path, const cv::Mat& image) {
  const std::string extension = fs::path(path).extension().string();
  if (extension.empty()) return Status::Error(path + ": cannot write the image (no extension names its format)");
  StatusOr<std::vector<unsigned char>> bytes = EncodeImage(extension, image);
  if (!bytes.ok()) return Status::Error(path + ": cannot write the image (" + bytes.message() + ")");
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out) out.write(reinterpret_cast<const char*>(bytes->data()), static_cast<std::streamsize>(bytes->size()));
  out.close();
  if (!out) return Status::Error(path + ": cannot write the image (the file cannot be written)");
  return Status::Ok();
}

}  // namespace activecal
