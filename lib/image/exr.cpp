// OpenEXR through Imf::InputFile with FLOAT slices: every compression (DWAB included) decodes
// and FLOAT data keeps full precision.
#include <cstdio>
#include <filesystem>
#include <limits>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>

#include "common/exr_header.hpp"
#include "core/error.hpp"
#include "image/internal.hpp"

namespace prt::image_detail {
namespace {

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

}  // namespace

Image load_exr(const std::string& path) {
  // The headers, validated by OpenEXRCore before Imf reads (and allocates for) them.
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::error_code ec;
    const uint64_t size = std::filesystem::file_size(path, ec);
    struct Close {
      std::FILE* f;
      ~Close() { std::fclose(f); }
    } close{f};
    if (!ec)
      check_exr_header(
          [f](uint64_t offset, char* out, size_t n) -> size_t {
            return fseeko(f, off_t(offset), SEEK_SET) == 0 ? std::fread(out, 1, n, f) : 0;
          },
          size, path);
  }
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

  // The channels read at full resolution, before anything is sized from them: subsampled ones
  // counted for no bytes below, and a 176-byte file whose every channel was subsampled made the
  // size check pass and prt allocate 2.4 GB for its data window (fuzz_exr, fuzz/RESULTS.md 12).
  if (rgb) {
    require_full_resolution(path, *r, "R");
    require_full_resolution(path, *g, "G");
    require_full_resolution(path, *b, "B");
  } else {
    require_full_resolution(path, *y, "Y");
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
    for (int c = 0; c < 3; ++c) {
      fb.insert(names[c],
                Imf::Slice::Make(Imf::FLOAT, base + c * sizeof(float), window, x_stride, y_stride));
    }
  } else {
    // Luminance only: read Y into the R slot and copy it to G and B below.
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

}  // namespace prt::image_detail
