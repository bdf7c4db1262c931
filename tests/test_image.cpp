// Image loading (lib/image): every format and compression decodes to linear RGB, LDR curves
// are exact, and bad files and views fail with the right status and a message that names the
// file (or view) and the pixel.
#include "image/image.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <half.h>
#include <stb_image.h>
#include <stb_image_write.h>
#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "support.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::Equals;
using Catch::Matchers::StartsWith;
using prt_test::TempDir;

namespace {

struct Caught {
  bool thrown = false;
  prt_status status = PRT_OK;
  std::string message;
};

// Runs f and returns the prt::Error it threw (any other exception fails the test by escaping).
template <class F>
Caught catch_error(F&& f) {
  Caught c;
  try {
    f();
  } catch (const prt::Error& e) {
    c.thrown = true;
    c.status = e.status();
    c.message = e.what();
  }
  return c;
}

Caught load_error(const std::string& path, prt_ldr_decode ldr = PRT_LDR_SRGB) {
  return catch_error([&] { prt::load_image(path, ldr); });
}

void require_error(const Caught& c, prt_status status, const std::string& starts,
                   const std::string& contains = "") {
  INFO("message: " << c.message);
  REQUIRE(c.thrown);
  CHECK(c.status == status);
  CHECK_THAT(c.message, StartsWith(starts));
  if (!contains.empty()) CHECK_THAT(c.message, Contains(contains));
}

std::string env_file(const std::string& name) { return prt_test::data_path("env/" + name); }

// A deterministic, smooth-ish test pattern with a wide dynamic range (1e-3 .. ~200).
std::vector<float> pattern(int w, int h) {
  std::vector<float> rgb(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float* p = &rgb[(size_t(y) * w + x) * 3];
      float u = float(x) / float(w), v = float(y) / float(h);
      p[0] = 0.001f + 200.0f * u * u * v;
      p[1] = 0.5f + 0.4f * std::sin(6.0f * u) * std::cos(4.0f * v);
      p[2] = 3.0f * (1.0f - u) + 0.25f * v;
    }
  }
  return rgb;
}

struct ExrSpec {
  Imf::Compression compression = Imf::ZIP_COMPRESSION;
  Imf::PixelType type = Imf::FLOAT;
  int x0 = 0, y0 = 0;                                   // data window origin
  std::vector<std::string> channels = {"R", "G", "B"};  // filled from rgb[c] in this order
};

// Writes an EXR through OpenEXR's general interface: every compression and pixel type, any
// data window. Channel i takes component i % 3 of `rgb`.
void write_exr(const std::string& path, int w, int h, const std::vector<float>& rgb,
               const ExrSpec& spec = {}) {
  Imath::Box2i data(Imath::V2i(spec.x0, spec.y0), Imath::V2i(spec.x0 + w - 1, spec.y0 + h - 1));
  Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(w - 1, h - 1));
  Imf::Header header(display, data);
  header.compression() = spec.compression;
  // OutputFile does not convert between slice and channel types, so HALF gets a half buffer.
  std::vector<half> halves(rgb.begin(), rgb.end());
  const size_t size = spec.type == Imf::HALF ? sizeof(half) : sizeof(float);
  const char* base = spec.type == Imf::HALF ? reinterpret_cast<const char*>(halves.data())
                                            : reinterpret_cast<const char*>(rgb.data());
  Imf::FrameBuffer fb;
  for (size_t i = 0; i < spec.channels.size(); ++i) {
    header.channels().insert(spec.channels[i], Imf::Channel(spec.type));
    fb.insert(spec.channels[i], Imf::Slice::Make(spec.type, base + (i % 3) * size, data, 3 * size,
                                                 3 * size * size_t(w)));
  }
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(fb);
  file.writePixels(h);
}

void write_png8(const std::string& path, int w, int h, const std::vector<unsigned char>& rgb) {
  REQUIRE(stbi_write_png(path.c_str(), w, h, 3, rgb.data(), w * 3) != 0);
}

// stb_image_write has no 16-bit PNG, so this writes one by hand: IHDR (16-bit RGB), one IDAT
// holding a zlib stream of stored (uncompressed) deflate blocks, IEND.
uint32_t crc32(const std::string& bytes) {
  uint32_t crc = 0xffffffffu;
  for (unsigned char b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xffffffffu;
}

void put32(std::string& s, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) s += char((v >> shift) & 0xff);
}

void png_chunk(std::string& png, const char* type, const std::string& data) {
  put32(png, uint32_t(data.size()));
  std::string body = std::string(type, 4) + data;
  png += body;
  put32(png, crc32(body));
}

void write_png16(const std::string& path, int w, int h, const std::vector<uint16_t>& rgb) {
  std::string raw;
  for (int y = 0; y < h; ++y) {
    raw += char(0);  // filter: none
    for (int i = 0; i < w * 3; ++i) {
      uint16_t v = rgb[size_t(y) * w * 3 + i];
      raw += char(v >> 8);
      raw += char(v & 0xff);
    }
  }
  std::string z = "\x78\x01";
  for (size_t pos = 0; pos < raw.size() || pos == 0; pos += 65535) {
    size_t n = std::min<size_t>(65535, raw.size() - pos);
    z += char(pos + n == raw.size() ? 1 : 0);  // BFINAL on the last block, BTYPE = stored
    z += char(n & 0xff);
    z += char(n >> 8);
    z += char(~n & 0xff);
    z += char((~n >> 8) & 0xff);
    z += raw.substr(pos, n);
  }
  uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  put32(z, (b << 16) | a);
  std::string ihdr;
  put32(ihdr, uint32_t(w));
  put32(ihdr, uint32_t(h));
  ihdr +=
      std::string("\x10\x02\x00\x00\x00", 5);  // depth 16, RGB, deflate, no filter, no interlace
  std::string png = "\x89PNG\r\n\x1a\n";
  png_chunk(png, "IHDR", ihdr);
  png_chunk(png, "IDAT", z);
  png_chunk(png, "IEND", "");
  prt_test::write_file(path, png);
}

double srgb_eotf(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

double ldr_formula(prt_ldr_decode ldr, double c) {
  if (ldr == PRT_LDR_SRGB) return srgb_eotf(c);
  if (ldr == PRT_LDR_GAMMA22) return std::pow(c, 2.2);
  return c;
}

// The float nearest the double formula, within 2 float ulps (the table rounds once).
bool float_close(float got, double want) {
  return std::fabs(double(got) - want) <= 2.0 * std::ldexp(std::max(want, 1e-30), -24);
}

void require_all_finite_nonneg(const prt::Image& img) {
  size_t bad = 0;
  for (float v : img.rgb) bad += !(std::isfinite(v) && v >= 0.0f);
  REQUIRE(bad == 0);
}

std::string truncated(const std::string& path, size_t keep) {
  return prt_test::read_file(path).substr(0, keep);
}

prt_image view_of(const std::vector<float>& px, int w, int h, int channels, size_t stride = 0) {
  prt_image v;
  v.pixels = px.data();
  v.width = w;
  v.height = h;
  v.channels = channels;
  v.row_stride = stride;
  return v;
}

}  // namespace

// ---- OpenEXR ----------------------------------------------------------------------------

TEST_CASE("the bundled studio.exr (DWAB, FLOAT) loads with its known peak", "[image]") {
  prt::Image img = prt::load_image(prt_test::source_path("data/env/studio.exr"), PRT_LDR_SRGB);
  REQUIRE(img.width == 1024);
  REQUIRE(img.height == 512);
  REQUIRE(img.rgb.size() == size_t(1024) * 512 * 3);
  require_all_finite_nonneg(img);
  // The asset notes (LICENSES.md) give the peak as 118, measured with another DWAB decoder
  // (OIIO); libopenexr 3.1 decodes 118.375. DWAB's loss is fixed when the file is written, so
  // decoders differ only by rounding: 1% covers that and still pins the right channel data.
  float peak = *std::max_element(img.rgb.begin(), img.rgb.end());
  CHECK(peak == Approx(118.0).epsilon(0.01));
  // A studio light map is mostly dim: the mean is far below the peak but not black.
  double sum = 0;
  for (float v : img.rgb) sum += v;
  double mean = sum / double(img.rgb.size());
  CHECK(mean > 0.01);
  CHECK(mean < 10.0);
}

TEST_CASE("EXR compressions and pixel types round-trip", "[image]") {
  const int w = 67, h = 41;  // not multiples of the 16- and 32-line blocks of PIZ and DWAB
  const std::vector<float> src = pattern(w, h);
  TempDir dir("image-exr");
  struct Case {
    Imf::Compression compression;
    const char* name;
    bool lossy;
  };
  const Case cases[] = {{Imf::NO_COMPRESSION, "none", false},
                        {Imf::ZIP_COMPRESSION, "zip", false},
                        {Imf::PIZ_COMPRESSION, "piz", false},
                        {Imf::DWAB_COMPRESSION, "dwab", true}};
  for (const Case& c : cases) {
    for (Imf::PixelType type : {Imf::FLOAT, Imf::HALF}) {
      const bool is_half = type == Imf::HALF;
      std::string path = dir.file(std::string(c.name) + (is_half ? "_half" : "_float") + ".exr");
      ExrSpec spec;
      spec.compression = c.compression;
      spec.type = type;
      write_exr(path, w, h, src, spec);
      prt::Image img = prt::load_image(path, PRT_LDR_SRGB);
      INFO(path);
      REQUIRE(img.width == w);
      REQUIRE(img.height == h);
      size_t mismatches = 0;
      double worst = 0;
      for (size_t i = 0; i < src.size(); ++i) {
        // HALF stores the nearest half; FLOAT keeps every bit.
        float stored = is_half ? float(half(src[i])) : src[i];
        if (c.lossy) {
          // DWAB quantises R, G and B (FLOAT ones too: it codes them as half) in 8x8 DCT
          // blocks of a perceptual, roughly logarithmic encoding. At its default level (45)
          // this pattern stays within 2% of the value plus 0.001 (measured worst: 0.99 of
          // that); 3% + 0.002 leaves room for another OpenEXR build's rounding, while a
          // misplaced channel or an undecoded block is off by ~100%.
          double err = std::fabs(img.rgb[i] - stored) / (0.03 * std::fabs(stored) + 0.002);
          worst = std::max(worst, err);
          mismatches += err > 1.0;
        } else {
          mismatches += img.rgb[i] != stored;  // lossless: exact
        }
      }
      INFO("worst error relative to the tolerance: " << worst);
      CHECK(mismatches == 0);
    }
  }
}

TEST_CASE("EXR data window is honoured - row 0 is the window's top row", "[image]") {
  const int w = 9, h = 5;
  std::vector<float> src = pattern(w, h);
  TempDir dir("image-exr-window");
  std::string path = dir.file("window.exr");
  ExrSpec spec;
  spec.x0 = -3;
  spec.y0 = 7;
  write_exr(path, w, h, src, spec);
  prt::Image img = prt::load_image(path, PRT_LDR_SRGB);
  REQUIRE(img.width == w);
  REQUIRE(img.height == h);
  CHECK(img.rgb == src);
  CHECK(img.pixel(4, 3)[1] == src[(3 * w + 4) * 3 + 1]);
}

TEST_CASE("EXR with only Y replicates it to RGB - without colour channels it fails", "[image]") {
  const int w = 6, h = 4;
  std::vector<float> src = pattern(w, h);
  TempDir dir("image-exr-y");

  std::string y_path = dir.file("grey.exr");
  ExrSpec grey;
  grey.channels = {"Y"};
  write_exr(y_path, w, h, src, grey);
  prt::Image img = prt::load_image(y_path, PRT_LDR_SRGB);
  REQUIRE(img.rgb.size() == src.size());
  for (int i = 0; i < w * h; ++i) {
    CHECK(img.rgb[3 * i + 0] == src[3 * i]);
    CHECK(img.rgb[3 * i + 1] == src[3 * i]);
    CHECK(img.rgb[3 * i + 2] == src[3 * i]);
  }

  std::string az_path = dir.file("depth.exr");
  ExrSpec depth;
  depth.channels = {"A", "Z"};
  write_exr(az_path, w, h, src, depth);
  require_error(load_error(az_path), PRT_ERROR_BAD_INPUT, az_path, "the file has: A, Z");

  std::string rg_path = dir.file("rg.exr");
  ExrSpec rg;
  rg.channels = {"R", "G"};
  write_exr(rg_path, w, h, src, rg);
  require_error(load_error(rg_path), PRT_ERROR_BAD_INPUT, rg_path, "the file has: G, R");
}

TEST_CASE("EXR NaN and Inf pixels are BAD_INPUT naming the pixel", "[image]") {
  const int w = 20, h = 10;
  TempDir dir("image-exr-nan");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  struct Case {
    int x, y, c;
    float value;
    const char* expect;
  };
  const Case cases[] = {{12, 7, 1, nan, ": pixel (12, 7) channel G is NaN"},
                        {3, 2, 2, inf, ": pixel (3, 2) channel B is Inf"},
                        {0, 9, 0, -inf, ": pixel (0, 9) channel R is -Inf"}};
  for (const Case& c : cases) {
    std::vector<float> src = pattern(w, h);
    src[(size_t(c.y) * w + c.x) * 3 + c.c] = c.value;
    std::string path = dir.file("bad" + std::to_string(c.c) + ".exr");
    ExrSpec spec;
    spec.x0 = 100;  // coordinates are relative to the image, not the data window
    spec.y0 = -50;
    write_exr(path, w, h, src, spec);
    Caught e = load_error(path);
    require_error(e, PRT_ERROR_BAD_INPUT, path);
    CHECK_THAT(e.message, Equals(path + c.expect));
  }

  // A grey file names its one channel Y.
  std::vector<float> src = pattern(w, h);
  src[(size_t(4) * w + 5) * 3] = nan;
  std::string path = dir.file("grey_nan.exr");
  ExrSpec grey;
  grey.channels = {"Y"};
  write_exr(path, w, h, src, grey);
  CHECK_THAT(load_error(path).message, Equals(path + ": pixel (5, 4) channel Y is NaN"));
}

TEST_CASE("EXR negative values clamp to 0, positives are untouched", "[image]") {
  const int w = 4, h = 1;
  std::vector<float> src = {-0.5f, 0.25f,  -0.004f, -1e-7f, -0.0f, 7.0f,
                            1e30f, -1e30f, 0.0f,    -3.0f,  2.0f,  -0.001f};
  TempDir dir("image-exr-neg");
  std::string path = dir.file("neg.exr");
  ExrSpec spec;
  spec.compression = Imf::NO_COMPRESSION;
  write_exr(path, w, h, src, spec);
  prt::Image img = prt::load_image(path, PRT_LDR_SRGB);
  REQUIRE(img.rgb.size() == src.size());
  for (size_t i = 0; i < src.size(); ++i) {
    INFO("i = " << i);
    CHECK(img.rgb[i] == std::max(src[i], 0.0f));
    CHECK_FALSE(std::signbit(img.rgb[i]));  // -0 comes out as +0 too
  }
}

// ---- Radiance .hdr ----------------------------------------------------------------------

TEST_CASE("HDR decodes to the same bits as stbi_loadf (flat and run-length files)", "[image]") {
  auto same_as_stb = [](const std::string& path) {
    int w = 0, h = 0, n = 0;
    float* ref = stbi_loadf(path.c_str(), &w, &h, &n, 3);
    REQUIRE(ref != nullptr);
    std::vector<float> expect(ref, ref + size_t(w) * h * 3);
    stbi_image_free(ref);
    prt::Image img = prt::load_image(path, PRT_LDR_GAMMA22);  // HDR ignores the LDR curve
    REQUIRE(img.width == w);
    REQUIRE(img.height == h);
    CHECK(img.rgb == expect);
    return img;
  };

  // The bundled cube face is written with flat (not run-length) scanlines.
  prt::Image face = same_as_stb(env_file("forest_posx.hdr"));
  CHECK(face.width == 128);
  CHECK(face.height == 128);
  require_all_finite_nonneg(face);
  CHECK(*std::max_element(face.rgb.begin(), face.rgb.end()) > 0.1f);

  // stb_image_write writes run-length scanlines for widths in [8, 32768), flat below.
  TempDir dir("image-hdr");
  for (int w : {300, 5}) {
    const int h = 7;
    std::vector<float> src = pattern(w, h);
    std::string path = dir.file("w" + std::to_string(w) + ".hdr");
    prt_test::write_hdr(path, w, h, src);
    prt::Image img = same_as_stb(path);
    // RGBE keeps 8 mantissa bits relative to the pixel's largest channel, truncating: the
    // largest channel is within 1% below the source, the others within 1% of that.
    for (int i = 0; i < w * h; ++i) {
      float peak = std::max({src[3 * i], src[3 * i + 1], src[3 * i + 2]});
      for (int c = 0; c < 3; ++c) {
        CHECK(img.rgb[3 * i + c] <= src[3 * i + c]);
        CHECK(img.rgb[3 * i + c] >= src[3 * i + c] - 0.01f * peak);
      }
    }
  }
}

TEST_CASE("HDR truncated or corrupt files are BAD_INPUT, not black rows or a hang", "[image]") {
  TempDir dir("image-hdr-bad");
  // Flat file: stb_image would return black rows for the missing half.
  std::string flat = env_file("forest_posx.hdr");
  std::string flat_cut = dir.file("flat_cut.hdr");
  size_t flat_size = prt_test::read_file(flat).size();
  prt_test::write_file(flat_cut, truncated(flat, flat_size - 1));
  require_error(load_error(flat_cut), PRT_ERROR_BAD_INPUT, flat_cut + ": truncated at row 127");

  // Run-length file: stb_image loops forever on a zero run count past the end.
  std::string rle = dir.file("rle.hdr");
  prt_test::write_hdr(rle, 300, 40, pattern(300, 40));
  std::string rle_bytes = prt_test::read_file(rle);
  std::string rle_cut = dir.file("rle_cut.hdr");
  prt_test::write_file(rle_cut, rle_bytes.substr(0, rle_bytes.size() * 3 / 4));
  require_error(load_error(rle_cut), PRT_ERROR_BAD_INPUT, rle_cut + ": truncated at row ");

  // A zero run count inside the file (corrupt, and the same hang in stb_image).
  std::string header = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 8\n";
  std::string zero_run = header + std::string("\x02\x02\x00\x08\x00", 5) + std::string(200, '\x01');
  std::string zero_path = dir.file("zero_run.hdr");
  prt_test::write_file(zero_path, zero_run);
  require_error(load_error(zero_path), PRT_ERROR_BAD_INPUT,
                zero_path + ": corrupt run-length data at row 0 of 2");

  // A header claiming more pixels than the data can hold fails before allocating them.
  std::string huge = dir.file("huge.hdr");
  prt_test::write_file(huge, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n" +
                                 std::string(64, '\x02'));
  require_error(load_error(huge), PRT_ERROR_BAD_INPUT, huge + ": truncated (");

  // A size whose float count overflows.
  std::string overflow = dir.file("overflow.hdr");
  prt_test::write_file(overflow, "#?RADIANCE\n\n-Y 2000000000 +X 2000000000\n");
  require_error(load_error(overflow), PRT_ERROR_OVERFLOW, overflow);

  std::string no_end = dir.file("header_only.hdr");
  prt_test::write_file(no_end, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n");
  require_error(load_error(no_end), PRT_ERROR_BAD_INPUT, no_end + ": truncated header");

  std::string xyze = dir.file("xyze.hdr");
  prt_test::write_file(xyze, "#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\nABCD");
  require_error(load_error(xyze), PRT_ERROR_UNSUPPORTED, xyze, "FORMAT=32-bit_rle_xyze");

  std::string flipped = dir.file("flipped.hdr");
  prt_test::write_file(flipped, "#?RADIANCE\n\n+Y 1 +X 1\nABCD");
  require_error(load_error(flipped), PRT_ERROR_UNSUPPORTED, flipped, "'+Y 1 +X 1'");

  std::string zero = dir.file("zero.hdr");
  prt_test::write_file(zero, "#?RADIANCE\n\n-Y 0 +X 4\n");
  require_error(load_error(zero), PRT_ERROR_BAD_INPUT, zero, "0 pixels");
}

// ---- PNG and JPEG -----------------------------------------------------------------------

TEST_CASE("8-bit PNG decodes exactly per sRGB, gamma 2.2 and linear", "[image]") {
  const int w = 256, h = 2;
  std::vector<unsigned char> codes(size_t(w) * h * 3);
  for (int i = 0; i < w * h; ++i) {
    codes[3 * i + 0] = (unsigned char)(i % 256);
    codes[3 * i + 1] = (unsigned char)(255 - i % 256);
    codes[3 * i + 2] = (unsigned char)((i * 7) % 256);
  }
  TempDir dir("image-png8");
  std::string path = dir.file("codes.png");
  write_png8(path, w, h, codes);

  for (prt_ldr_decode ldr : {PRT_LDR_SRGB, PRT_LDR_GAMMA22, PRT_LDR_LINEAR}) {
    INFO("ldr = " << int(ldr));
    prt::Image img = prt::load_image(path, ldr);
    REQUIRE(img.width == w);
    REQUIRE(img.height == h);
    size_t wrong = 0;
    for (size_t i = 0; i < codes.size(); ++i) {
      wrong += !float_close(img.rgb[i], ldr_formula(ldr, codes[i] / 255.0));
    }
    CHECK(wrong == 0);
    // The ends are exact in every curve, and stb_image's own gamma never applies: linear
    // 128 is 128/255, not (128/255)^2.2.
    CHECK(img.pixel(0, 0)[0] == 0.0f);
    CHECK(img.pixel(255, 0)[0] == 1.0f);
    CHECK(img.pixel(0, 0)[1] == 1.0f);
    if (ldr == PRT_LDR_LINEAR) CHECK(img.pixel(128, 0)[0] == float(128 / 255.0));
    // Spot values of the sRGB curve on both sides of its linear toe (10/255 < 0.04045).
    if (ldr == PRT_LDR_SRGB) {
      CHECK(img.pixel(10, 0)[0] == Approx(10 / 255.0 / 12.92).epsilon(1e-6));
      CHECK(img.pixel(128, 0)[0] == Approx(0.2158605).epsilon(1e-6));
    }
  }
}

TEST_CASE("16-bit PNG keeps 16 bits in every curve", "[image]") {
  const uint16_t values[] = {0, 1, 2, 255, 257, 2650, 32768, 65534, 65535};
  const int w = 3, h = 3;
  std::vector<uint16_t> codes;
  for (int i = 0; i < w * h; ++i) {
    codes.push_back(values[i]);
    codes.push_back(values[(i + 3) % 9]);
    codes.push_back(values[(i + 5) % 9]);
  }
  TempDir dir("image-png16");
  std::string path = dir.file("deep.png");
  write_png16(path, w, h, codes);
  REQUIRE(stbi_is_16_bit(path.c_str()) == 1);  // the hand-made file is what it claims

  for (prt_ldr_decode ldr : {PRT_LDR_SRGB, PRT_LDR_GAMMA22, PRT_LDR_LINEAR}) {
    INFO("ldr = " << int(ldr));
    prt::Image img = prt::load_image(path, ldr);
    REQUIRE(img.width == w);
    REQUIRE(img.height == h);
    for (size_t i = 0; i < codes.size(); ++i) {
      INFO("code " << codes[i]);
      CHECK(float_close(img.rgb[i], ldr_formula(ldr, codes[i] / 65535.0)));
    }
  }
  // Code 1 of 65535 is not 0: an 8-bit reduction would lose it.
  prt::Image img = prt::load_image(path, PRT_LDR_LINEAR);
  CHECK(img.pixel(1, 0)[0] == float(1 / 65535.0));
}

TEST_CASE("prt_ldr_decode_table is the table PNG pixels decode with, bit for bit", "[image]") {
  TempDir dir("image-ldr-table");
  const prt_ldr_decode curves[] = {PRT_LDR_SRGB, PRT_LDR_GAMMA22, PRT_LDR_LINEAR};
  std::vector<float> table8[3], table16[3];
  for (int k = 0; k < 3; ++k) {
    table8[k].assign(256, -1.0f);
    table16[k].assign(65536, -1.0f);
    REQUIRE(prt_ldr_decode_table(curves[k], 8, table8[k].data(), table8[k].size()) == PRT_OK);
    REQUIRE(prt_ldr_decode_table(curves[k], 16, table16[k].data(), table16[k].size()) == PRT_OK);
  }
  auto same_bits = [](float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  SECTION("8 bits: a 1-pixel PNG of every code, in every curve") {
    size_t wrong = 0;
    for (int code = 0; code < 256; ++code) {
      const std::string path = dir.file("code" + std::to_string(code) + ".png");
      write_png8(path, 1, 1, std::vector<unsigned char>(3, (unsigned char)code));
      for (int k = 0; k < 3; ++k) {
        const prt::Image img = prt::load_image(path, curves[k]);
        for (int c = 0; c < 3; ++c) wrong += !same_bits(img.rgb[size_t(c)], table8[k][size_t(code)]);
      }
    }
    CHECK(wrong == 0);
    // The curves themselves (the values prt.h's enum describes), within the one rounding.
    for (int k = 0; k < 3; ++k)
      for (int code = 0; code < 256; ++code) CHECK(float_close(table8[k][size_t(code)], ldr_formula(curves[k], code / 255.0)));
  }
  SECTION("16 bits: a 1-pixel PNG of sample codes, in every curve") {
    std::vector<uint16_t> sample = {0, 1, 2, 255, 256, 257, 2650, 32767, 32768, 65534, 65535};
    for (uint32_t code = 3; code < 65536; code += 4099) sample.push_back(uint16_t(code));
    for (uint16_t code : sample) {
      INFO("code " << code);
      const std::string path = dir.file("deep" + std::to_string(code) + ".png");
      write_png16(path, 1, 1, std::vector<uint16_t>(3, code));
      for (int k = 0; k < 3; ++k) {
        const prt::Image img = prt::load_image(path, curves[k]);
        for (int c = 0; c < 3; ++c) CHECK(same_bits(img.rgb[size_t(c)], table16[k][code]));
        CHECK(float_close(table16[k][code], ldr_formula(curves[k], code / 65535.0)));
      }
    }
  }
  SECTION("a bad curve, bit depth, buffer or count is PRT_ERROR_INVALID_ARGUMENT") {
    std::vector<float> out(65537, -1.0f);
    CHECK(prt_ldr_decode_table(PRT_LDR_SRGB, 8, out.data(), out.size()) == PRT_OK);  // more room is fine
    CHECK(out[255] == 1.0f);
    CHECK(out[256] == -1.0f);  // and left alone
    struct Bad {
      int ldr, bits;
      float* out;
      size_t count;
      const char* message;
    };
    const Bad bad[] = {{3, 8, out.data(), 256, "ldr 3 is not a prt_ldr_decode"},
                       {-1, 8, out.data(), 256, "ldr -1 is not a prt_ldr_decode"},
                       {0, 0, out.data(), 256, "bits is 0, not 8 or 16"},
                       {0, 12, out.data(), 65536, "bits is 12, not 8 or 16"},
                       {0, 8, nullptr, 256, "out is NULL"},
                       {0, 8, out.data(), 255, "count 255 is less than the table's 256 values"},
                       {2, 16, out.data(), 256, "count 256 is less than the table's 65536 values"}};
    for (const Bad& b : bad) {
      prt_ldr_decode ldr;
      std::memcpy(&ldr, &b.ldr, sizeof ldr);  // any int a C caller may pass
      CHECK(prt_ldr_decode_table(ldr, b.bits, b.out, b.count) == PRT_ERROR_INVALID_ARGUMENT);
      CHECK_THAT(prt_last_error(nullptr), Equals(b.message));
    }
  }
}

TEST_CASE("the bundled PNG and JPEG faces load, any extension case", "[image]") {
  prt::Image png = prt::load_image(env_file("forest_posx.png"), PRT_LDR_SRGB);
  CHECK(png.width == 256);
  CHECK(png.height == 256);
  prt::Image jpg = prt::load_image(env_file("irrlicht_posy.jpg"), PRT_LDR_SRGB);
  CHECK(jpg.width == 512);
  CHECK(jpg.height == 512);
  for (const prt::Image* img : {&png, &jpg}) {
    require_all_finite_nonneg(*img);
    CHECK(*std::max_element(img->rgb.begin(), img->rgb.end()) <= 1.0f);
    CHECK(*std::max_element(img->rgb.begin(), img->rgb.end()) > 0.5f);
  }

  // The PNG face is the HDR face's scene at twice the resolution, clipped to [0, 1] and
  // sRGB-encoded (tools/latlong_to_cube.py). Where the scene is dark, far from the clip, and
  // where the two curves differ most, a 2x2 block of the PNG decoded with the sRGB curve
  // averages to the HDR pixel; gamma 2.2 comes out about 10% darker there.
  prt::Image hdr = prt::load_image(env_file("forest_posx.hdr"), PRT_LDR_SRGB);
  auto dark_ratio = [&](const prt::Image& ldr) {
    double sum_hdr = 0, sum_ldr = 0;
    for (int y = 0; y < hdr.height; ++y) {
      for (int x = 0; x < hdr.width; ++x) {
        const float* h = hdr.pixel(x, y);
        if (std::max({h[0], h[1], h[2]}) > 0.08f || std::min({h[0], h[1], h[2]}) < 0.005f) {
          continue;
        }
        for (int c = 0; c < 3; ++c) {
          sum_hdr += h[c];
          sum_ldr += (ldr.pixel(2 * x, 2 * y)[c] + ldr.pixel(2 * x + 1, 2 * y)[c] +
                      ldr.pixel(2 * x, 2 * y + 1)[c] + ldr.pixel(2 * x + 1, 2 * y + 1)[c]) /
                     4;
        }
      }
    }
    REQUIRE(sum_hdr > 1.0);  // enough dark pixels to judge by (about 400)
    return sum_ldr / sum_hdr;
  };
  // The 2% allows for 8-bit steps (about 1% of a dark value), RGBE's truncation (0.3%) and
  // the different supersampling of the two resolutions; measured: 1.006 (gamma 2.2: 0.90).
  CHECK(dark_ratio(png) == Approx(1.0).margin(0.02));
  CHECK(dark_ratio(prt::load_image(env_file("forest_posx.png"), PRT_LDR_GAMMA22)) < 0.95);

  TempDir dir("image-ext");
  for (const char* name : {"UPPER.PNG", "mixed.Jpg", "long.jpeg", "png_named.jpg"}) {
    std::string src = std::string(name) == "mixed.Jpg" || std::string(name) == "long.jpeg"
                          ? env_file("irrlicht_posy.jpg")
                          : env_file("forest_posx.png");
    std::string copy = dir.file(name);
    prt_test::write_file(copy, prt_test::read_file(src));
    prt::Image img = prt::load_image(copy, PRT_LDR_SRGB);
    CHECK(img.rgb == (src == env_file("forest_posx.png") ? png.rgb : jpg.rgb));
  }
}

// ---- file errors ------------------------------------------------------------------------

TEST_CASE("a missing or unreadable file is PRT_ERROR_IO naming it", "[image]") {
  TempDir dir("image-io");
  for (const char* name : {"posx.hdr", "studio.exr", "face.png", "face.jpg"}) {
    std::string path = dir.file(name);
    Caught e = load_error(path);
    require_error(e, PRT_ERROR_IO, path);
    CHECK_THAT(e.message, Equals(path + ": cannot open file (No such file or directory)"));
  }
  // A folder opens but cannot be read.
  std::string folder = dir.file("folder.exr");
  std::filesystem::create_directory(folder);
  require_error(load_error(folder), PRT_ERROR_IO, folder + ": cannot read file");
}

TEST_CASE("an unknown extension is PRT_ERROR_UNSUPPORTED", "[image]") {
  TempDir dir("image-ext-bad");
  std::string bmp = dir.file("face.bmp");
  prt_test::write_file(bmp, "BM");
  CHECK_THAT(
      load_error(bmp).message,
      Equals(bmp + ": unsupported image extension '.bmp' (expected .exr, .hdr, .png, .jpg)"));
  CHECK(load_error(bmp).status == PRT_ERROR_UNSUPPORTED);
  // No extension (a dot in a folder name does not count), and a missing file with an unknown
  // extension: the extension is judged first.
  std::string none = dir.file("v1.2/face");
  require_error(load_error(none), PRT_ERROR_UNSUPPORTED, none + ": unsupported image extension ''");
  require_error(load_error(dir.file("x.tga")), PRT_ERROR_UNSUPPORTED, dir.file("x.tga"));
}

TEST_CASE("garbage, empty and truncated files are PRT_ERROR_BAD_INPUT naming the file", "[image]") {
  TempDir dir("image-garbage");
  std::string noise;
  for (int i = 0; i < 4000; ++i) noise += char((i * 2654435761u) >> 24);
  for (const char* ext : {".exr", ".hdr", ".png", ".jpg", ".jpeg"}) {
    for (const std::string& content : {noise, std::string()}) {
      std::string path = dir.file(std::string(content.empty() ? "empty" : "noise") + ext);
      prt_test::write_file(path, content);
      require_error(load_error(path), PRT_ERROR_BAD_INPUT, path + ": not ", "(bad signature)");
    }
  }
  // A good signature with nothing after it.
  struct Cut {
    std::string source;
    const char* name;
    size_t keep;  // bytes kept; 0 = half the file
  };
  const Cut cuts[] = {{prt_test::source_path("data/env/studio.exr"), "studio.exr", 0},
                      {prt_test::source_path("data/env/studio.exr"), "studio_head.exr", 300},
                      {prt_test::source_path("data/env/studio.exr"), "studio_magic.exr", 4},
                      {env_file("forest_posx.png"), "forest.png", 0},
                      {env_file("forest_posx.png"), "forest_head.png", 40},
                      {env_file("irrlicht_posy.jpg"), "irrlicht.jpg", 0},
                      {env_file("irrlicht_posy.jpg"), "irrlicht_head.jpg", 600}};
  for (const Cut& c : cuts) {
    std::string bytes = prt_test::read_file(c.source);
    std::string path = dir.file(c.name);
    prt_test::write_file(path, bytes.substr(0, c.keep ? c.keep : bytes.size() / 2));
    Caught e = load_error(path);
    // A header cut short is OpenEXRCore's to name (lib/common/exr_header.cpp), before Imf reads it.
    require_error(e, PRT_ERROR_BAD_INPUT,
                  path + (c.name == std::string("studio_head.exr") ? ": corrupt OpenEXR header: " : ": cannot decode image ("));
  }
}

// An LDR curve outside prt_ldr_decode is rejected by the C API before any loader sees it (it
// reads the field as an int): tests/test_misuse.cpp, "prt_project_desc.ldr is 7". Passing such a
// value to the C++ loader directly would be undefined behaviour in the test itself.

// ---- views ------------------------------------------------------------------------------

TEST_CASE("image_from_view rejects each invalid field, naming the view", "[image]") {
  std::vector<float> px(4 * 3 * 2, 0.5f);
  auto err = [](const prt_image& v) {
    return catch_error([&] { prt::image_from_view(v, "face posx"); });
  };
  const auto invalid = PRT_ERROR_INVALID_ARGUMENT;

  prt_image v = view_of(px, 4, 2, 3);
  v.pixels = nullptr;
  CHECK_THAT(err(v).message, Equals("face posx: pixels is NULL"));
  CHECK(err(v).status == invalid);

  v = view_of(px, 0, 2, 3);
  require_error(err(v), invalid, "face posx: width is 0 (expected > 0)");
  v = view_of(px, -4, 2, 3);
  require_error(err(v), invalid, "face posx: width is -4");
  v = view_of(px, 4, 0, 3);
  require_error(err(v), invalid, "face posx: height is 0 (expected > 0)");
  v = view_of(px, 4, -1, 3);
  require_error(err(v), invalid, "face posx: height is -1");
  for (int channels : {0, 2, 5, -3}) {
    v = view_of(px, 4, 2, channels);
    CHECK_THAT(err(v).message, Equals("face posx: channels is " + std::to_string(channels) +
                                      " (expected 1, 3 or 4)"));
    CHECK(err(v).status == invalid);
  }
  v = view_of(px, 4, 2, 3, 44);  // one float short of a packed row (48 bytes)
  CHECK_THAT(
      err(v).message,
      Equals("face posx: row_stride is 44 bytes (expected 0 or >= 48 = width * channels * 4)"));
  CHECK(err(v).status == invalid);
  v = view_of(px, 2, 2, 3, 26);  // a stride that is not whole floats would misalign reads
  require_error(err(v), invalid, "face posx: row_stride is 26 bytes (expected a multiple of 4)");

  // Sizes whose products overflow fail before anything is read or allocated.
  v = view_of(px, std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), 4);
  require_error(err(v), PRT_ERROR_OVERFLOW, "face posx: ");
}

TEST_CASE("image_from_view copies 1, 3 and 4 channels with any row stride", "[image]") {
  const int w = 5, h = 3;
  const std::vector<float> rgb = pattern(w, h);

  prt::Image packed = prt::image_from_view(view_of(rgb, w, h, 3), "packed");
  CHECK(packed.width == w);
  CHECK(packed.height == h);
  CHECK(packed.rgb == rgb);

  // The same pixels with 7 floats of padding after each row.
  const size_t stride_floats = size_t(w) * 3 + 7;
  std::vector<float> padded(stride_floats * h, -999.0f);
  for (int y = 0; y < h; ++y) {
    std::copy_n(&rgb[size_t(y) * w * 3], w * 3, &padded[y * stride_floats]);
  }
  prt::Image strided =
      prt::image_from_view(view_of(padded, w, h, 3, stride_floats * sizeof(float)), "padded");
  CHECK(strided.rgb == rgb);

  // RGBA: alpha is dropped, even a NaN alpha.
  std::vector<float> rgba;
  for (int i = 0; i < w * h; ++i) {
    rgba.insert(rgba.end(), {rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2],
                             i == 4 ? std::numeric_limits<float>::quiet_NaN() : 0.25f});
  }
  CHECK(prt::image_from_view(view_of(rgba, w, h, 4), "rgba").rgb == rgb);

  // Grey replicates, with a padded stride too.
  std::vector<float> grey(size_t(w + 1) * h);
  for (size_t i = 0; i < grey.size(); ++i) grey[i] = 0.1f * float(i);
  prt::Image g = prt::image_from_view(view_of(grey, w, h, 1, (w + 1) * sizeof(float)), "grey");
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float want = grey[size_t(y) * (w + 1) + x];
      CHECK(g.pixel(x, y)[0] == want);
      CHECK(g.pixel(x, y)[1] == want);
      CHECK(g.pixel(x, y)[2] == want);
    }
  }
}

TEST_CASE("image_from_view rejects NaN/Inf by pixel and clamps negatives", "[image]") {
  const int w = 4, h = 3;
  std::vector<float> px = pattern(w, h);
  px[(2 * w + 1) * 3 + 0] = std::numeric_limits<float>::infinity();
  Caught e = catch_error([&] { prt::image_from_view(view_of(px, w, h, 3), "face negz"); });
  require_error(e, PRT_ERROR_BAD_INPUT, "face negz");
  CHECK_THAT(e.message, Equals("face negz: pixel (1, 2) channel R is Inf"));

  std::vector<float> grey(size_t(w) * h, 1.0f);
  grey[7] = std::numeric_limits<float>::quiet_NaN();
  e = catch_error([&] { prt::image_from_view(view_of(grey, w, h, 1), "sky"); });
  CHECK_THAT(e.message, Equals("sky: pixel (3, 1) channel Y is NaN"));
  CHECK(e.status == PRT_ERROR_BAD_INPUT);

  std::vector<float> neg = {-1.0f, 0.5f, -0.0f, 2.0f, -1e-9f, 0.0f};
  prt::Image img = prt::image_from_view(view_of(neg, 2, 1, 3), "neg");
  CHECK(img.rgb == std::vector<float>{0.0f, 0.5f, 0.0f, 2.0f, 0.0f, 0.0f});
  CHECK_FALSE(std::signbit(img.rgb[2]));
}
