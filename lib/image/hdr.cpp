// Radiance .hdr, decoded here (why: below).
#include <cmath>
#include <cstring>
#include <vector>

#include "core/error.hpp"
#include "image/internal.hpp"

namespace prt::image_detail {
namespace {

// ---- Radiance .hdr ----------------------------------------------------------------------
//
// Decoded here rather than with stbi_loadf: stb_image reads zeros past the end of a file, so a
// truncated flat file "loads" with black rows and a truncated run-length file never returns
// (a zero run count makes no progress). The pixel formula is stb_image's,
// R * 2^(E - 136), so valid files decode to the same bits as stbi_loadf gives (the tests
// check this), and the supported layouts are stb_image's too ("-Y h +X w" only).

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

}  // namespace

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

}  // namespace prt::image_detail
