// PNG and JPEG through stb_image (its implementation lives in Debian's libstb).
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

#include <stb_image.h>

#include "core/error.hpp"
#include "image/internal.hpp"
#include "core/pmath.hpp"

namespace prt::image_detail {
namespace {

struct StbFree {
  void operator()(void* p) const { stbi_image_free(p); }
};

[[noreturn]] void fail_stb(const std::string& path) {
  const char* reason = stbi_failure_reason();
  fail(PRT_ERROR_BAD_INPUT,
       path + ": cannot decode image (" + (reason ? reason : "unknown stb_image error") + ")");
}

// ---- PNG and JPEG (stb_image) ----------------------------------------------------------

template <int Bits, typename Code>
Image decode_codes(const std::string& path, const Code* codes, int w, int h, prt_ldr_decode ldr) {
  Image img = make_image(path, w, h);
  const float* table = ldr_decode_table(ldr, Bits).data();
  for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = table[codes[i]];
  return img;  // table entries are finite and >= 0: no validation pass needed
}

// PNG/JPEG through stb_image's integer loaders, never stbi_loadf, whose LDR->HDR conversion
// would apply its own gamma. 16-bit PNGs keep their 16 bits.
}  // namespace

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

}  // namespace prt::image_detail

namespace prt {
namespace {

double decode_ldr(prt_ldr_decode ldr, double c) {
  switch (ldr) {
    case PRT_LDR_SRGB:
      return c <= 0.04045 ? c / 12.92 : pm::pow((c + 0.055) / 1.055, 2.4);
    case PRT_LDR_GAMMA22:
      return pm::pow(c, 2.2);
    case PRT_LDR_LINEAR:
      break;
  }
  return c;
}

// Computed in double once per (curve, bit depth) and kept: the 16-bit tables cost 65536 pow()
// calls each. Function-local statics are thread-safe to build.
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

}  // namespace

const std::vector<float>& ldr_decode_table(prt_ldr_decode ldr, int bits) {
  return bits == 16 ? ldr_table<16>(ldr) : ldr_table<8>(ldr);
}

}  // namespace prt
