// Image decoding (see image.hpp). OpenEXR goes through Imf::InputFile with FLOAT slices, so
// every compression (DWAB included) decodes and FLOAT data keeps full precision. PNG and JPEG
// go through stb_image (its implementation lives in Debian's libstb); Radiance .hdr is read
// here, see load_radiance for why.
#include "image/image.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <new>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <stb_image.h>

#include "common/read_file.hpp"
#include "common/text.hpp"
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
  size_t slash = path.find_last_of("/\\");
  size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return to_lower(path.substr(dot));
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
                                    std::to_string(p / size_t(img.width)) + ") channel " + channel +
                                    " is " + kind);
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
    fail(PRT_ERROR_BAD_INPUT,
         path + ": no R, G, B or Y channels (the file has: " + channel_names(channels) + ")");
  }

  // A header can claim any size. Before allocating for it: every chunk must be in the file
  // (a truncated file's line offset table cannot be), and the pixels it claims must fit in the
  // file at a compression ratio its codec cannot reach: 1 without compression, 128 for RLE
  // (runs of at most 128 bytes in 2), 2^16 otherwise (deflate, which ZIP and DWA end with, stops
  // at 1032:1; 2^16 leaves room for DWA's DCT before it). Else a 300-byte file would make prt
  // allocate and clear gigabytes, and OpenEXR "read" it as black (found by fuzz/fuzz_exr).
  const long long w = (long long)window.max.x - window.min.x + 1;
  const long long h = (long long)window.max.y - window.min.y + 1;
  if (w > 0 && h > 0) {
    if (!file.isComplete())
      fail(PRT_ERROR_BAD_INPUT, path + ": incomplete file (missing or truncated pixel data for its " +
                                    std::to_string(w) + "x" + std::to_string(h) + " pixels)");
    unsigned long long bytes_per_pixel = 0;
    for (auto it = channels.begin(); it != channels.end(); ++it)
      if (it.channel().xSampling == 1 && it.channel().ySampling == 1)
        bytes_per_pixel += it.channel().type == Imf::HALF ? 2 : 4;
    std::error_code ec;
    const unsigned long long file_bytes = std::filesystem::file_size(path, ec);
    const double stored = double(w) * double(h) * double(bytes_per_pixel);
    const double ratio = header.compression() == Imf::NO_COMPRESSION    ? 1.0
                         : header.compression() == Imf::RLE_COMPRESSION ? 128.0
                                                                        : 65536.0;
    if (!ec && stored > ratio * double(file_bytes) + 4096.0)
      fail(PRT_ERROR_BAD_INPUT, path + ": " + std::to_string(w) + "x" + std::to_string(h) +
                                    " pixels cannot be stored in " + std::to_string(file_bytes) +
                                    " bytes (corrupt header)");
  }
  Image img = make_image(path, w, h);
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
      fb.insert(names[c],
                Imf::Slice::Make(Imf::FLOAT, base + c * sizeof(float), window, x_stride, y_stride));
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

// ---- Radiance .hdr ----------------------------------------------------------------------
//
// Decoded here rather than with stbi_loadf: stb_image reads zeros past the end of a file, so a
// truncated flat file "loads" with black rows and a truncated run-length file never returns
// (a zero run count makes no progress). The pixel formula is stb_image's,
// R * 2^(E - 136), so valid files decode to the same bits as stbi_loadf gives (the tests
// check this), and the supported layouts are stb_image's too ("-Y h +X w" only).

// The rest of f, from where it stands.
std::string read_all(const std::string& path, FILE* f) {
  std::string bytes;
  if (!read_to_end(f, bytes)) {
    fail(PRT_ERROR_IO, path + ": cannot read file (" + std::strerror(errno) + ")");
  }
  return bytes;
}

struct Cursor {
  const unsigned char* p;
  const unsigned char* end;
  size_t left() const { return size_t(end - p); }
};

// One header line without its '\n'; false when the file ends first.
bool next_line(Cursor& in, std::string& line) {
  const void* nl = std::memchr(in.p, '\n', in.left());
  if (!nl) return false;
  const unsigned char* e = static_cast<const unsigned char*>(nl);
  line.assign(reinterpret_cast<const char*>(in.p), size_t(e - in.p));
  in.p = e + 1;
  return true;
}

// Parses "-Y <height> +X <width>", the one orientation stb_image (and this reader) accepts.
bool parse_resolution(const std::string& line, long long* width, long long* height) {
  const char* s = line.c_str();
  char* e = nullptr;
  if (std::strncmp(s, "-Y ", 3) != 0) return false;
  *height = std::strtoll(s + 3, &e, 10);
  while (*e == ' ') ++e;
  if (std::strncmp(e, "+X ", 3) != 0) return false;
  *width = std::strtoll(e + 3, &e, 10);
  while (*e == ' ' || *e == '\r') ++e;
  return *e == 0;
}

// Reads the header; leaves `in` at the first scanline.
void read_radiance_header(const std::string& path, Cursor& in, long long* width,
                          long long* height) {
  std::string line;
  if (!next_line(in, line) || (line != "#?RADIANCE" && line != "#?RGBE")) {
    fail(PRT_ERROR_BAD_INPUT, path + ": not a Radiance .hdr file (bad signature line)");
  }
  while (true) {
    if (!next_line(in, line)) fail(PRT_ERROR_BAD_INPUT, path + ": truncated header");
    if (line.empty()) break;
    // A missing FORMAT line means RGBE (Radiance's default); XYZE and others are refused.
    if (line.compare(0, 7, "FORMAT=") == 0 && line != "FORMAT=32-bit_rle_rgbe") {
      fail(PRT_ERROR_UNSUPPORTED,
           path + ": unsupported Radiance " + line + " (expected FORMAT=32-bit_rle_rgbe)");
    }
  }
  if (!next_line(in, line)) fail(PRT_ERROR_BAD_INPUT, path + ": truncated header");
  if (!parse_resolution(line, width, height)) {
    fail(PRT_ERROR_UNSUPPORTED, path + ": unsupported Radiance resolution line '" + line +
                                    "' (expected '-Y <height> +X <width>')");
  }
}

// Decodes one scanline into `rgbe` (width * 4 bytes, interleaved). Like stb_image, widths in
// [8, 32768) may use the new run-length encoding (a 2, 2, width-hi, width-lo marker, then
// each component's runs); otherwise, or without the marker, the scanline is flat.
// Returns an error text, or nullptr.
const char* read_scanline(Cursor& in, int width, unsigned char* rgbe) {
  const unsigned char* p = in.p;
  const bool rle =
      width >= 8 && width < 32768 && in.left() >= 4 && p[0] == 2 && p[1] == 2 && (p[2] & 0x80) == 0;
  if (!rle) {
    if (in.left() < size_t(width) * 4) return "truncated";
    std::memcpy(rgbe, p, size_t(width) * 4);
    in.p += size_t(width) * 4;
    return nullptr;
  }
  if (((p[2] << 8) | p[3]) != width) return "run-length scanline width does not match";
  in.p += 4;
  for (int k = 0; k < 4; ++k) {
    for (int i = 0; i < width;) {
      if (in.left() < 1) return "truncated";
      int count = *in.p++;
      const bool run = count > 128;
      if (run) count -= 128;
      if (count == 0 || count > width - i) return "corrupt run-length data";
      if (in.left() < (run ? 1 : size_t(count))) return "truncated";
      for (int z = 0; z < count; ++z, ++i) rgbe[size_t(i) * 4 + size_t(k)] = run ? *in.p : in.p[z];
      in.p += run ? 1 : size_t(count);
    }
  }
  return nullptr;
}

Image load_radiance(const std::string& path, FILE* f) {
  const std::string text = read_all(path, f);
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  Cursor in{bytes, bytes + text.size()};
  long long width = 0, height = 0;
  read_radiance_header(path, in, &width, &height);
  checked_float_count(path, width, height);
  // Refuse a header whose size the data cannot hold before allocating for it: a run-length
  // scanline needs at least 4 + 8 * ceil(width / 127) bytes, a flat one 4 * width.
  const size_t min_row =
      (width >= 8 && width < 32768) ? 4 + 8 * ((size_t(width) + 126) / 127) : 4 * size_t(width);
  if (in.left() / min_row < size_t(height)) {
    fail(PRT_ERROR_BAD_INPUT, path + ": truncated (" + std::to_string(in.left()) +
                                  " bytes of pixel data cannot hold " + std::to_string(width) +
                                  "x" + std::to_string(height) + " pixels)");
  }
  Image img = make_image(path, width, height);
  std::vector<unsigned char> rgbe(size_t(width) * 4);
  float* out = img.rgb.data();
  for (int y = 0; y < img.height; ++y) {
    if (const char* error = read_scanline(in, img.width, rgbe.data())) {
      fail(PRT_ERROR_BAD_INPUT, path + ": " + error + " at row " + std::to_string(y) + " of " +
                                    std::to_string(img.height));
    }
    for (int x = 0; x < img.width; ++x, out += 3) {
      const unsigned char* q = &rgbe[size_t(x) * 4];
      const float scale = q[3] ? std::ldexp(1.0f, int(q[3]) - 136) : 0.0f;
      out[0] = float(q[0]) * scale;
      out[1] = float(q[1]) * scale;
      out[2] = float(q[2]) * scale;
    }
  }
  return img;  // RGBE values are finite and >= 0: no validation pass needed
}

// ---- PNG and JPEG (stb_image) ----------------------------------------------------------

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
    for (int i = 0; i <= max_code; ++i) {
      t[size_t(i)] = float(decode_ldr(mode, double(i) / max_code));
    }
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
  // stb_image trusts a PNG chunk's length: an IDAT claiming a gigabyte made it realloc 2 GB
  // before reading (found by fuzz/fuzz_ldr). Every chunk must lie within the file.
  unsigned char sig[8];
  if (std::fread(sig, 1, 8, f) == 8 && std::memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0) {
    const std::string text = read_all(path, f);  // after the signature
    const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
    const size_t size = text.size();
    size_t at = 0;
    for (int chunk = 0; at < size; ++chunk) {
      if (size - at < 12) break;  // a truncated tail: stb_image reports it
      const size_t len = (size_t(bytes[at]) << 24) | (size_t(bytes[at + 1]) << 16) |
                         (size_t(bytes[at + 2]) << 8) | size_t(bytes[at + 3]);
      if (len > size - at - 12)
        fail(PRT_ERROR_BAD_INPUT, path + ": cannot decode image (PNG chunk " + std::to_string(chunk) +
                                      " claims " + std::to_string(len) + " bytes, past the end of the file)");
      if (std::memcmp(&bytes[at + 4], "IEND", 4) == 0) break;
      at += 12 + len;
    }
  }
  std::rewind(f);
  int w = 0, h = 0, n = 0;
  // stb_image sizes its buffers from the header: a PNG of a few bytes claiming 16384 x 16384
  // 16-bit pixels made it ask for 2 GB while inflating (found by fuzz/fuzz_ldr). No codec gets
  // w * h * 3 bytes into less than 1/65536 of that (deflate stops at 1032:1 of the raw bytes,
  // 24768:1 counted in RGB for 1-bit images; baseline JPEG near 1000:1): refuse before decoding.
  if (stbi_info_from_file(f, &w, &h, &n)) {
    std::error_code ec;
    const double file_bytes = double(std::filesystem::file_size(path, ec));
    if (!ec && double(w) * double(h) * 3.0 > 65536.0 * file_bytes + 4096.0)
      fail(PRT_ERROR_BAD_INPUT, path + ": cannot decode image (" + std::to_string(w) + "x" +
                                    std::to_string(h) + " pixels cannot be stored in " +
                                    std::to_string((long long)file_bytes) + " bytes: corrupt header)");
  }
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
