#include "estimation/detection/image_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <mutex>
#include <vector>

#include <opencv2/core.hpp>

#include "estimation/io/image_codec.h"
#include "estimation/io/input_guard.h"

namespace activecal {
namespace {

// Byte readers that never read past the end (they return false instead).
class Bytes {
 public:
  explicit Bytes(const std::string& s) : s_(s) {}
  size_t size() const { return s_.size(); }
  bool Has(size_t at, size_t n) const { return at <= s_.size() && n <= s_.size() - at; }
  uint8_t U8(size_t at) const { return static_cast<uint8_t>(s_[at]); }
  bool Be16(size_t at, uint32_t* v) const {
    if (!Has(at, 2)) return false;
    *v = (U8(at) << 8) | U8(at + 1);
    return true;
  }
  bool Le16(size_t at, uint32_t* v) const {
    if (!Has(at, 2)) return false;
    *v = U8(at) | (U8(at + 1) << 8);
    return true;
  }
  bool Be32(size_t at, uint32_t* v) const {
    if (!Has(at, 4)) return false;
    *v = (uint32_t(U8(at)) << 24) | (U8(at + 1) << 16) | (U8(at + 2) << 8) | U8(at + 3);
    return true;
  }
  bool Le32(size_t at, uint32_t* v) const {
    if (!Has(at, 4)) return false;
    *v = U8(at) | (U8(at + 1) << 8) | (U8(at + 2) << 16) | (uint32_t(U8(at + 3)) << 24);
    return true;
  }
  bool Starts(const char* magic, size_t n, size_t at = 0) const {
    return Has(at, n) && s_.compare(at, n, magic, n) == 0;
  }

 private:
  const std::string& s_;
};

Status Truncated(const char* format) { return Status::Error(std::string("truncated ") + format + " header"); }

StatusOr<ImageHeader> Header(const char* format, int64_t width, int64_t height, bool may_rotate = false) {
  ImageHeader h;
  h.format = format;
  h.width = width;
  h.height = height;
  h.may_rotate = may_rotate;
  return h;
}

StatusOr<ImageHeader> Png(const Bytes& b) {
  uint32_t w = 0, h = 0;
  if (!b.Starts("IHDR", 4, 12) || !b.Be32(16, &w) || !b.Be32(20, &h)) return Truncated("PNG");
  return Header("PNG", w, h);
}

// Markers up to the first start of frame (SOF0-SOF15 but DHT, JPG and DAC).
StatusOr<ImageHeader> Jpeg(const Bytes& b) {
  size_t at = 2;
  while (b.Has(at, 2)) {
    if (b.U8(at) != 0xff) return Status::Error("malformed JPEG header (no marker where one must be)");
    uint8_t marker = b.U8(at + 1);
    ++at;
    while (marker == 0xff && b.Has(at, 2)) marker = b.U8(++at);  // fill bytes
    ++at;
    if (marker == 0xd8 || marker == 0x01 || (marker >= 0xd0 && marker <= 0xd7)) continue;  // no length
    if (marker == 0xd9 || marker == 0xda) break;  // end of image, or scan data before any frame
    uint32_t length = 0;
    if (!b.Be16(at, &length) || length < 2) return Truncated("JPEG");
    const bool sof = marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
    if (sof) {
      uint32_t h = 0, w = 0;
      if (!b.Be16(at + 3, &h) || !b.Be16(at + 5, &w)) return Truncated("JPEG");
      if (h == 0) return Status::Error("JPEG without its height in the frame header (DNL), not supported");
      return Header("JPEG", w, h, /*may_rotate=*/true);
    }
    at += length;
  }
  return Truncated("JPEG");
}

StatusOr<ImageHeader> Bmp(const Bytes& b) {
  uint32_t dib = 0;
  if (!b.Le32(14, &dib)) return Truncated("BMP");
  if (dib == 12) {  // OS/2 BITMAPCOREHEADER: 16-bit sizes
    uint32_t w = 0, h = 0;
    if (!b.Le16(18, &w) || !b.Le16(20, &h)) return Truncated("BMP");
    return Header("BMP", w, h);
  }
  uint32_t w = 0, h = 0;
  if (!b.Le32(18, &w) || !b.Le32(22, &h)) return Truncated("BMP");
  // Signed: a negative height is a top-down bitmap.
  const int64_t width = static_cast<int32_t>(w), height = static_cast<int32_t>(h);
  return Header("BMP", width < 0 ? -width : width, height < 0 ? -height : height);
}

// The first IFD's ImageWidth (256) and ImageLength (257).
StatusOr<ImageHeader> Tiff(const Bytes& b) {
  const bool le = b.Starts("II", 2);
  uint32_t version = 0;
  if (!(le ? b.Le16(2, &version) : b.Be16(2, &version))) return Truncated("TIFF");
  const bool big = version == 43;
  const auto u16 = [&](size_t at, uint32_t* v) { return le ? b.Le16(at, v) : b.Be16(at, v); };
  const auto u32 = [&](size_t at, uint32_t* v) { return le ? b.Le32(at, v) : b.Be32(at, v); };
  const auto u64 = [&](size_t at, uint64_t* v) {
    uint32_t lo = 0, hi = 0;
    if (!u32(at, le ? &lo : &hi) || !u32(at + 4, le ? &hi : &lo)) return false;
    *v = (uint64_t(hi) << 32) | lo;
    return true;
  };
  uint64_t ifd = 0, count = 0;
  if (big) {
    if (!u64(8, &ifd)) return Truncated("TIFF");
  } else {
    uint32_t o = 0;
    if (!u32(4, &o)) return Truncated("TIFF");
    ifd = o;
  }
  if (big) {
    if (!u64(ifd, &count)) return Truncated("TIFF");
  } else {
    uint32_t c = 0;
    if (!u16(ifd, &c)) return Truncated("TIFF");
    count = c;
  }
  const size_t entry = big ? 20 : 12, first = ifd + (big ? 8 : 2);
  int64_t width = -1, height = -1;
  for (uint64_t i = 0; i < count && i < 4096; ++i) {
    const size_t at = first + i * entry;
    uint32_t tag = 0, type = 0;
    if (!u16(at, &tag) || !u16(at + 2, &type)) return Truncated("TIFF");
    if (tag != 256 && tag != 257) continue;
    const size_t value = at + (big ? 12 : 8);
    uint32_t v = 0;
    if (type == 3) {  // SHORT
      if (!u16(value, &v)) return Truncated("TIFF");
    } else if (type == 4) {  // LONG
      if (!u32(value, &v)) return Truncated("TIFF");
    } else if (type == 16 && big) {  // LONG8
      uint64_t v64 = 0;
      if (!u64(value, &v64)) return Truncated("TIFF");
      v = v64 > 0xffffffffu ? 0xffffffffu : static_cast<uint32_t>(v64);
    } else {
      return Status::Error("malformed TIFF header (image size of an unexpected type)");
    }
    (tag == 256 ? width : height) = v;
  }
  if (width < 0 || height < 0) return Status::Error("malformed TIFF header (no image width or length)");
  return Header("TIFF", width, height);
}

// P1-P6 and PFM: width and height are the first two header tokens (# starts
// a comment); P7 (PAM): WIDTH and HEIGHT lines up to ENDHDR.
StatusOr<ImageHeader> Pnm(const std::string& s) {
  const size_t end = std::min<size_t>(s.size(), 4096);
  size_t at = 2;
  const auto token = [&]() {
    std::string t;
    while (at < end) {
      if (s[at] == '#') {
        while (at < end && s[at] != '\n') ++at;
      } else if (std::isspace(static_cast<unsigned char>(s[at]))) {
        if (!t.empty()) break;
        ++at;
      } else {
        t += s[at++];
      }
    }
    return t;
  };
  const auto number = [](const std::string& t, int64_t* v) {
    if (t.empty() || t.size() > 12) return false;
    for (char c : t)
      if (c < '0' || c > '9') return false;
    *v = std::stoll(t);
    return true;
  };
  int64_t w = -1, h = -1;
  if (s[1] == '7') {
    for (std::string t = token(); !t.empty() && t != "ENDHDR"; t = token()) {
      if (t == "WIDTH" && !number(token(), &w)) return Truncated("PAM");
      if (t == "HEIGHT" && !number(token(), &h)) return Truncated("PAM");
    }
    if (w < 0 || h < 0) return Truncated("PAM");
    return Header("PAM", w, h);
  }
  if (!number(token(), &w) || !number(token(), &h)) return Truncated("PNM");
  return Header("PNM", w, h);
}

StatusOr<ImageHeader> WebP(const Bytes& b) {
  uint32_t v = 0;
  if (b.Starts("VP8X", 4, 12)) {
    if (!b.Has(24, 6)) return Truncated("WebP");
    const int64_t w = 1 + (b.U8(24) | (b.U8(25) << 8) | (b.U8(26) << 16));
    const int64_t h = 1 + (b.U8(27) | (b.U8(28) << 8) | (b.U8(29) << 16));
    return Header("WebP", w, h);
  }
  if (b.Starts("VP8L", 4, 12)) {
    if (!b.Has(20, 5) || b.U8(20) != 0x2f || !b.Le32(21, &v)) return Truncated("WebP");
    return Header("WebP", 1 + (v & 0x3fff), 1 + ((v >> 14) & 0x3fff));
  }
  if (b.Starts("VP8 ", 4, 12)) {
    uint32_t w = 0, h = 0;
    if (!b.Has(23, 3) || b.U8(23) != 0x9d || b.U8(24) != 0x01 || b.U8(25) != 0x2a || !b.Le16(26, &w) ||
        !b.Le16(28, &h)) {
      return Truncated("WebP");
    }
    return Header("WebP", w & 0x3fff, h & 0x3fff);
  }
  return Status::Error("malformed WebP header (no VP8, VP8L or VP8X chunk)");
}

// Silences stderr while it lives. OpenCV's PNG and JPEG readers let libpng
// and libjpeg print their own errors ("libpng error: ...") before returning
// an empty image; our warning already names the image and the reason, and a
// program's stderr must stay one line per problem.
//
// fd 2 is the process's, so the silencing is shared: the first of any
// number of concurrent readers (the report's overlays decode on several
// threads) redirects it, the last one restores it. Without the count, two
// overlapping readers would save each other's /dev/null and leave the
// program's stderr silenced for good.
class QuietStderr {
 public:
  QuietStderr() {
    std::lock_guard<std::mutex> lock(Mutex());
    if (Users()++ > 0) return;
    std::fflush(stderr);
    Saved() = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (Saved() >= 0 && null >= 0) ::dup2(null, 2);
    if (null >= 0) ::close(null);
  }
  ~QuietStderr() {
    std::lock_guard<std::mutex> lock(Mutex());
    if (--Users() > 0) return;
    std::fflush(stderr);
    if (Saved() >= 0) {
      ::dup2(Saved(), 2);
      ::close(Saved());
      Saved() = -1;
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  static std::mutex& Mutex() {
    static std::mutex m;
    return m;
  }
  static int& Users() {
    static int n = 0;
    return n;
  }
  static int& Saved() {
    static int fd = -1;
    return fd;
  }
};

}  // namespace

StatusOr<ImageHeader> ReadImageHeader(const std::string& bytes) {
  const Bytes b(bytes);
  if (b.Starts("\x89PNG\r\n\x1a\n", 8)) return Png(b);
  if (b.Has(0, 3) && b.U8(0) == 0xff && b.U8(1) == 0xd8 && b.U8(2) == 0xff) return Jpeg(b);
  if (b.Starts("BM", 2)) return Bmp(b);
  if (b.Starts("II*\0", 4) || b.Starts("MM\0*", 4) || b.Starts("II+\0", 4) || b.Starts("MM\0+", 4)) return Tiff(b);
  if (b.Has(0, 3) && bytes[0] == 'P' &&
      ((bytes[1] >= '1' && bytes[1] <= '7') || bytes[1] == 'f' || bytes[1] == 'F') &&
      std::isspace(static_cast<unsigned char>(bytes[2]))) {
    return Pnm(bytes);
  }
  if (b.Starts("RIFF", 4) && b.Starts("WEBP", 4, 8)) return WebP(b);
  if (b.Starts("\x59\xa6\x6a\x95", 4)) {
    uint32_t w = 0, h = 0;
    if (!b.Be32(4, &w) || !b.Be32(8, &h)) return Truncated("Sun raster");
    return Header("Sun raster", w, h);
  }
  if (b.Starts("\x00\x00\x00\x0cjP  ", 8) || b.Starts("\xff\x4f\xff\x51", 4)) {
    return Status::Error("JPEG 2000 is not supported (its size cannot be checked before decoding; use PNG)");
  }
  if (b.Starts("\x76\x2f\x31\x01", 4)) return Status::Error("OpenEXR is not supported (8-bit images only)");
  if (b.Starts("#?", 2)) return Status::Error("Radiance HDR is not supported (8-bit images only)");
  if (bytes.empty()) return Status::Error("empty file");
  return Status::Error("not an image (no PNG, JPEG, BMP, TIFF, PNM, WebP or Sun raster signature)");
}

StatusOr<ImageHeader> CheckImageHeader(const std::string& bytes, int expected_width, int expected_height) {
  StatusOr<ImageHeader> header = ReadImageHeader(bytes);
  if (!header.ok()) return Status::Error("cannot be decoded: " + header.message());
  const ImageHeader& h = *header;
  const std::string size = std::to_string(h.width) + "x" + std::to_string(h.height);
  if (h.width <= 0 || h.height <= 0) return Status::Error("is " + size + " by its " + h.format + " header");
  if (h.width > limits::kMaxImageSide || h.height > limits::kMaxImageSide ||
      h.width * h.height > limits::kMaxImagePixels) {
    return Status::Error("is " + size + " by its " + h.format + " header, above the limit of " +
                         std::to_string(limits::kMaxImageSide) + " px a side and " +
                         std::to_string(limits::kMaxImagePixels) + " pixels (datasets/FORMAT.md, Limits)");
  }
  if (expected_width > 0) {
    const bool same = h.width == expected_width && h.height == expected_height;
    const bool turned = h.may_rotate && h.width == expected_height && h.height == expected_width;
    if (!same && !turned) {
      return Status::Error("is " + size + ", camera.image_size says " + std::to_string(expected_width) + "x" +
                           std::to_string(expected_height));
    }
  }
  return header;
}

StatusOr<cv::Mat> DecodeGreyImage(const std::string& bytes) {
  const QuietStderr quiet;
  return DecodeImage(bytes, DecodeAs::kGrey);
}

StatusOr<cv::Mat> ReadGreyImageFile(const std::string& path, int expected_width, int expected_height) {
  StatusOr<std::string> bytes = ReadInputFile(path, InputKind::kImage);
  if (!bytes.ok()) return bytes.status();
  if (bytes->empty()) return Status::Error("empty file");
  StatusOr<ImageHeader> header = CheckImageHeader(*bytes, expected_width, expected_height);
  if (!header.ok()) return header.status();
  return DecodeGreyImage(*bytes);
}

}  // namespace activecal
