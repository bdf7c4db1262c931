// Image decoding (see image.hpp). OpenEXR goes through Imf::InputFile with FLOAT slices, so
// every compression (DWAB included) decodes and FLOAT data keeps full precision. PNG and JPEG
// go through stb_image (its implementation lives in Debian's libstb); Radiance .hdr is read
// here, see load_radiance for why.
#include "image/image.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>

#include "common/read_file.hpp"
#include "common/text.hpp"
#include "core/error.hpp"
#include "image/internal.hpp"

namespace prt {
namespace image_detail {

size_t checked_float_count(const std::string& what, long long width, long long height) {
  if (width <= 0 || height <= 0) {
    fail(PRT_ERROR_BAD_INPUT, what + ": image is " + std::to_string(width) + "x" +
                                  std::to_string(height) + " pixels (expected a non-empty image)");
  }
  const size_t limit = std::vector<float>().max_size();
  size_t w = size_t(width), h = size_t(height);
  if (w > limit / 3 || h > limit / 3 / w) {
    fail(PRT_ERROR_OVERFLOW, what + ": image size " + std::to_string(width) + "x" +
                                 std::to_string(height) + " overflows");
  }
  return w * h * 3;
}

Image make_image(const std::string& what, long long width, long long height) {
  Image img;
  size_t count = checked_float_count(what, width, height);
  img.width = int(width);
  img.height = int(height);
  img.rgb.assign(count, 0.0f);
  return img;
}

void validate_and_clamp(Image& img, const std::string& what, bool grey) {
  float* v = img.rgb.data();
  const size_t n = img.rgb.size();
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) {
      size_t p = i / 3;
      const char* channel = grey ? "Y" : (i % 3 == 0 ? "R" : i % 3 == 1 ? "G" : "B");
      const char* kind = std::isnan(v[i]) ? "NaN" : v[i] > 0 ? "Inf" : "-Inf";
      fail(PRT_ERROR_BAD_INPUT, what + ": pixel (" + std::to_string(p % size_t(img.width)) + ", " +
                                    std::to_string(p / size_t(img.width)) + ") channel " + channel +
                                    " is " + kind);
    }
    if (!(v[i] > 0.0f)) v[i] = 0.0f;
  }
}

std::string read_all(const std::string& path, std::FILE* f) {
  std::string bytes;
  if (!read_to_end(f, bytes)) {
    fail(PRT_ERROR_IO, path + ": cannot read file (" + std::strerror(errno) + ")");
  }
  return bytes;
}

}  // namespace image_detail

namespace {

using namespace image_detail;

struct FileCloser {
  void operator()(FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<FILE, FileCloser>;

std::string lower_extension(const std::string& path) {
  size_t slash = path.find_last_of("/\\");
  size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return to_lower(path.substr(dot));
}

// Opens the file and reads its first bytes, so that a missing or unreadable file is an IO
// error before any decoder sees it, and so that the signature can be checked. The stream is
// rewound for the decoder.
File open_checked(const std::string& path, unsigned char* head, size_t head_size, size_t* got) {
  errno = 0;
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) fail(PRT_ERROR_IO, path + ": cannot open file (" + std::strerror(errno) + ")");
  *got = std::fread(head, 1, head_size, f.get());
  if (std::ferror(f.get())) {  // e.g. a directory: fopen succeeds, reading fails
    fail(PRT_ERROR_IO, path + ": cannot read file (" + std::strerror(errno) + ")");
  }
  std::rewind(f.get());
  return f;
}

bool starts_with(const unsigned char* head, size_t got, const char* magic, size_t n) {
  return got >= n && std::memcmp(head, magic, n) == 0;
}

// stb_image sniffs the format from the content, and some of its detectors (TGA) accept almost
// anything, so garbage could "decode". The signature is checked against the extension first.
void check_signature(const std::string& path, const std::string& ext, const unsigned char* head,
                     size_t got) {
  bool ok;
  const char* name;
  if (ext == ".exr") {
    ok = starts_with(head, got, "\x76\x2f\x31\x01", 4);
    name = "an OpenEXR";
  } else if (ext == ".hdr") {
    ok = starts_with(head, got, "#?RADIANCE", 10) || starts_with(head, got, "#?RGBE", 6);
    name = "a Radiance .hdr";
  } else {
    // .png/.jpg/.jpeg take either format: a mislabelled PNG or JPEG still decodes correctly.
    ok =
        starts_with(head, got, "\x89PNG\r\n\x1a\n", 8) || starts_with(head, got, "\xff\xd8\xff", 3);
    name = "a PNG or JPEG";
  }
  if (!ok) fail(PRT_ERROR_BAD_INPUT, path + ": not " + std::string(name) + " file (bad signature)");
}

Image load_by_extension(const std::string& path, const std::string& ext, prt_ldr_decode ldr) {
  const bool known =
      ext == ".exr" || ext == ".hdr" || ext == ".png" || ext == ".jpg" || ext == ".jpeg";
  if (!known) {
    fail(PRT_ERROR_UNSUPPORTED,
         path + ": unsupported image extension '" + ext + "' (expected .exr, .hdr, .png, .jpg)");
  }
  unsigned char head[16];
  size_t got = 0;
  File f = open_checked(path, head, sizeof head, &got);
  check_signature(path, ext, head, got);
  if (ext == ".exr") {
    f.reset();  // OpenEXR opens the file itself
    return load_exr(path);
  }
  if (ext == ".hdr") return load_radiance(path, f.get());
  return load_ldr(path, f.get(), ldr);
}

// ---- views -----------------------------------------------------------------------------

// Checks every field of a caller's view; returns the row stride in bytes.
size_t checked_stride(const prt_image& view, const std::string& what) {
  if (!view.pixels) fail(PRT_ERROR_INVALID_ARGUMENT, what + ": pixels is NULL");
  if (view.width <= 0) {
    fail(PRT_ERROR_INVALID_ARGUMENT,
         what + ": width is " + std::to_string(view.width) + " (expected > 0)");
  }
  if (view.height <= 0) {
    fail(PRT_ERROR_INVALID_ARGUMENT,
         what + ": height is " + std::to_string(view.height) + " (expected > 0)");
  }
  if (view.channels != 1 && view.channels != 3 && view.channels != 4) {
    fail(PRT_ERROR_INVALID_ARGUMENT,
         what + ": channels is " + std::to_string(view.channels) + " (expected 1, 3 or 4)");
  }
  const size_t max = std::numeric_limits<size_t>::max();
  const size_t packed_elems = size_t(view.width) * size_t(view.channels);  // cannot overflow
  if (packed_elems > max / sizeof(float)) {
    fail(PRT_ERROR_OVERFLOW, what + ": row size overflows");
  }
  const size_t packed = packed_elems * sizeof(float);
  if (view.row_stride == 0) return packed;
  if (view.row_stride < packed) {
    fail(PRT_ERROR_INVALID_ARGUMENT, what + ": row_stride is " + std::to_string(view.row_stride) +
                                         " bytes (expected 0 or >= " + std::to_string(packed) +
                                         " = width * channels * 4)");
  }
  // Rows are read as floats, so a stride that is not a whole number of floats would make
  // misaligned (undefined) reads.
  if (view.row_stride % sizeof(float) != 0) {
    fail(PRT_ERROR_INVALID_ARGUMENT, what + ": row_stride is " + std::to_string(view.row_stride) +
                                         " bytes (expected a multiple of 4)");
  }
  if (size_t(view.height - 1) > max / view.row_stride) {
    fail(PRT_ERROR_OVERFLOW, what + ": height * row_stride overflows");
  }
  return view.row_stride;
}

template <int Channels>
void copy_rows(const prt_image& view, size_t stride, Image& img) {
  const char* bytes = reinterpret_cast<const char*>(view.pixels);
  float* out = img.rgb.data();
  for (int y = 0; y < img.height; ++y) {
    const float* row = reinterpret_cast<const float*>(bytes + size_t(y) * stride);
    for (int x = 0; x < img.width; ++x, out += 3) {
      const float* p = row + size_t(x) * Channels;
      out[0] = p[0];
      out[1] = p[Channels == 1 ? 0 : 1];
      out[2] = p[Channels == 1 ? 0 : 2];
    }
  }
}

}  // namespace

Image load_image(const std::string& path, prt_ldr_decode ldr) {
  try {
    return load_by_extension(path, lower_extension(path), ldr);
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    fail(PRT_ERROR_OUT_OF_MEMORY, path + ": out of memory while decoding");
  } catch (const std::exception& e) {  // OpenEXR's Iex::BaseExc derives from std::exception
    fail(PRT_ERROR_BAD_INPUT, path + ": cannot decode image (" + e.what() + ")");
  } catch (...) {
    fail(PRT_ERROR_BAD_INPUT, path + ": cannot decode image (unknown decoder exception)");
  }
}

Image image_from_view(const prt_image& view, const std::string& what) {
  const size_t stride = checked_stride(view, what);
  try {
    Image img = make_image(what, view.width, view.height);
    switch (view.channels) {
      case 1:
        copy_rows<1>(view, stride, img);
        break;
      case 3:
        copy_rows<3>(view, stride, img);
        break;
      default:  // 4: alpha is dropped
        copy_rows<4>(view, stride, img);
        break;
    }
    validate_and_clamp(img, what, view.channels == 1);
    return img;
  } catch (const std::bad_alloc&) {
    fail(PRT_ERROR_OUT_OF_MEMORY, what + ": out of memory copying the image");
  }
}

}  // namespace prt
