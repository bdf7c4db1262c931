// Image decoding (see image.hpp). OpenEXR goes through Imf::InputFile with FLOAT slices, so
// every compression (DWAB included) decodes and FLOAT data keeps full precision. Radiance
// .hdr, PNG and JPEG go through stb_image, whose implementation lives in Debian's libstb.
#include "image/image.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <new>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <stb_image.h>

#include "core/error.hpp"

namespace prt {
namespace {

// ---- small helpers ---------------------------------------------------------------------

struct FileCloser {
  void operator()(FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<FILE, FileCloser>;

struct StbFree {
  void operator()(void* p) const { stbi_image_free(p); }
};

std::string lower_extension(const std::string& path) {
  size_t slash = path.find_last_of('/');
  size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  for (char& c : ext) {
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  }
  return ext;
}

// Width * height * 3 as a size_t. A file's header can claim any size, so a product that does
// not fit (or could never be allocated) is an overflow error rather than a bad_alloc.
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

// Rejects NaN/Inf (the first one, in file order, names its pixel) and clamps negative values
// (lossy DWAB leaves some slightly below 0) to 0. `grey` names the one channel of a grey
// source "Y" rather than "R". -0 becomes +0 too, so sums downstream never see a negative sign.
void validate_and_clamp(Image& img, const std::string& what, bool grey) {
  float* v = img.rgb.data();
  const size_t n = img.rgb.size();
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) {
      size_t p = i / 3;
      const char* channel = grey ? "Y" : (i % 3 == 0 ? "R" : i % 3 == 1 ? "G" : "B");
      const char* kind = std::isnan(v[i]) ? "NaN" : v[i] > 0 ? "Inf" : "-Inf";
      fail(PRT_ERROR_BAD_INPUT, what + ": pixel (" + std::to_string(p % size_t(img.width)) + ", " +
                                    std::to_string(p / size_t(img.width)) + ") channel " +
                                    channel + " is " + kind);
    }
    if (!(v[i] > 0.0f)) v[i] = 0.0f;
  }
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

// stb_image sniffs the format from the content and some of its detectors (TGA) accept almost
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
  } else if (ext == ".png") {
    ok = starts_with(head, got, "\x89PNG\r\n\x1a\n", 8);
    name = "a PNG";
  } else {
    ok = starts_with(head, got, "\xff\xd8\xff", 3);
    name = "a JPEG";
  }
  if (!ok) fail(PRT_ERROR_BAD_INPUT, path + ": not " + std::string(name) + " file (bad signature)");
}

[[noreturn]] void fail_stb(const std::string& path) {
  const char* reason = stbi_failure_reason();
  fail(PRT_ERROR_BAD_INPUT,
       path + ": cannot decode image (" + (reason ? reason : "unknown stb_image error") + ")");
}

// ---- OpenEXR ---------------------------------------------------------------------------

std::string channel_names(const Imf::ChannelList& channels) {
  std::string names;
  for (auto it = channels.begin(); it != channels.end(); ++it) {
    names += names.empty() ? "" : ", ";
    names += it.name();
  }
  return names.empty() ? "none" : names;
}

// Fails unless the channel is stored at full resolution: a subsampled channel would need a
// subsampled slice and an upsampling step that nothing here needs yet.
void require_full_resolution(const std::string& path, const Imf::Channel& channel,
                             const char* name) {
  if (channel.xSampling != 1 || channel.ySampling != 1) {
    fail(PRT_ERROR_UNSUPPORTED, path + ": channel " + name + " is subsampled (" +
                                    std::to_string(channel.xSampling) + "x" +
                                    std::to_string(channel.ySampling) + "), not supported");
  }
}

Image load_exr(const std::string& path) {
  Imf::InputFile file(path.c_str());
  const Imf::Header& header = file.header();
  const Imath::Box2i window = header.dataWindow();
  const Imf::ChannelList& channels = header.channels();

  const Imf::Channel* r = channels.findChannel("R");
  const Imf::Channel* g = channels.findChannel("G");
  const Imf::Channel* b = channels.findChannel("B");
  const Imf::Channel* y = channels.findChannel("Y");
  const bool rgb = r && g && b;
  if (!rgb && !y) {
    fail(PRT_ERROR_BAD_INPUT, path + ": no R, G, B or Y channels (the file has: " +
                                  channel_names(channels) + ")");
  }

  Image img = make_image(path, (long long)window.max.x - window.min.x + 1,
                         (long long)window.max.y - window.min.y + 1);
  // Slice::Make offsets the base pointer by the data window origin without forming an
  // out-of-range pointer; the buffer itself is packed RGB, row 0 = the window's top row.
  const size_t x_stride = 3 * sizeof(float);
  const size_t y_stride = x_stride * size_t(img.width);
  char* base = reinterpret_cast<char*>(img.rgb.data());
  Imf::FrameBuffer fb;
  if (rgb) {
    const char* names[3] = {"R", "G", "B"};
    const Imf::Channel* found[3] = {r, g, b};
    for (int c = 0; c < 3; ++c) {
      require_full_resolution(path, *found[c], names[c]);
      fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, base + c * sizeof(float), window,
                                           x_stride, y_stride));
    }
  } else {
    // Luminance only: read Y into the R slot and copy it to G and B below.
    require_full_resolution(path, *y, "Y");
    fb.insert("Y", Imf::Slice::Make(Imf::FLOAT, base, window, x_stride, y_stride));
  }
  file.setFrameBuffer(fb);
  file.readPixels(window.min.y, window.max.y);

  if (!rgb) {
    for (size_t i = 0; i < img.rgb.size(); i += 3) img.rgb[i + 1] = img.rgb[i + 2] = img.rgb[i];
  }
  validate_and_clamp(img, path, !rgb);
  return img;
}

// ---- stb_image -------------------------------------------------------------------------

Image load_radiance(const std::string& path, FILE* f) {
  int w = 0, h = 0, n = 0;
  std::unique_ptr<float, StbFree> data(stbi_loadf_from_file(f, &w, &h, &n, 3));
  if (!data) fail_stb(path);
  Image img = make_image(path, w, h);
  std::memcpy(img.rgb.data(), data.get(), img.rgb.size() * sizeof(float));
  validate_and_clamp(img, path, false);
  return img;
}

double decode_ldr(prt_ldr_decode ldr, double c) {
  switch (ldr) {
    case PRT_LDR_SRGB:
      return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
    case PRT_LDR_GAMMA22:
      return std::pow(c, 2.2);
    case PRT_LDR_LINEAR:
      break;
  }
  return c;
}

// Code value -> linear float, computed in double once per (curve, bit depth) and kept: the
// 16-bit tables cost 65536 pow() calls each. Function-local statics are thread-safe to build.
template <int Bits>
const std::vector<float>& ldr_table(prt_ldr_decode ldr) {
  auto build = [](prt_ldr_decode mode) {
    constexpr int max_code = (1 << Bits) - 1;
    std::vector<float> t(size_t(max_code) + 1);
    for (int i = 0; i <= max_code; ++i) t[size_t(i)] = float(decode_ldr(mode, double(i) / max_code));
    return t;
  };
  static const std::vector<float> srgb = build(PRT_LDR_SRGB);
  static const std::vector<float> gamma22 = build(PRT_LDR_GAMMA22);
  static const std::vector<float> linear = build(PRT_LDR_LINEAR);
  return ldr == PRT_LDR_SRGB ? srgb : ldr == PRT_LDR_GAMMA22 ? gamma22 : linear;
}

template <int Bits, typename Code>
Image decode_codes(const std::string& path, const Code* codes, int w, int h, prt_ldr_decode ldr) {
  Image img = make_image(path, w, h);
  const float* table = ldr_table<Bits>(ldr).data();
  for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = table[codes[i]];
  return img;  // table entries are finite and >= 0: no validation pass needed
}

// PNG/JPEG through stb_image's integer loaders, never stbi_loadf, whose LDR->HDR conversion
// would apply its own gamma. 16-bit PNGs keep their 16 bits.
Image load_ldr(const std::string& path, FILE* f, prt_ldr_decode ldr) {
  if (ldr != PRT_LDR_SRGB && ldr != PRT_LDR_GAMMA22 && ldr != PRT_LDR_LINEAR) {
    fail(PRT_ERROR_INVALID_ARGUMENT,
         path + ": unknown LDR decode mode " + std::to_string(int(ldr)));
  }
  int w = 0, h = 0, n = 0;
  if (stbi_is_16_bit_from_file(f)) {
    std::unique_ptr<stbi_us, StbFree> data(stbi_load_from_file_16(f, &w, &h, &n, 3));
    if (!data) fail_stb(path);
    return decode_codes<16>(path, data.get(), w, h, ldr);
  }
  std::unique_ptr<stbi_uc, StbFree> data(stbi_load_from_file(f, &w, &h, &n, 3));
  if (!data) fail_stb(path);
  return decode_codes<8>(path, data.get(), w, h, ldr);
}

Image load_by_extension(const std::string& path, const std::string& ext, prt_ldr_decode ldr) {
  const bool known = ext == ".exr" || ext == ".hdr" || ext == ".png" || ext == ".jpg" ||
                     ext == ".jpeg";
  if (!known) {
    fail(PRT_ERROR_UNSUPPORTED, path + ": unsupported image extension '" + ext +
                                    "' (expected .exr, .hdr, .png, .jpg)");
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
    fail(PRT_ERROR_INVALID_ARGUMENT,
         what + ": row_stride is " + std::to_string(view.row_stride) + " bytes (expected 0 or >= " +
             std::to_string(packed) + " = width * channels * 4)");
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
      case 1: copy_rows<1>(view, stride, img); break;
      case 3: copy_rows<3>(view, stride, img); break;
      default: copy_rows<4>(view, stride, img); break;  // alpha dropped
    }
    validate_and_clamp(img, what, view.channels == 1);
    return img;
  } catch (const std::bad_alloc&) {
    fail(PRT_ERROR_OUT_OF_MEMORY, what + ": out of memory copying the image");
  }
}

}  // namespace prt
