// Image decoding: OpenEXR (every compression, DWAB included), Radiance .hdr, 8/16-bit PNG and
// JPEG through stb_image. Everything comes out as linear RGB float, row 0 at the top.
#pragma once

#include <string>
#include <vector>

#include "prt.h"

namespace prt {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<float> rgb;  // width * height * 3, row-major, row 0 = top of the file

  const float* pixel(int x, int y) const { return rgb.data() + 3 * (size_t(y) * width + x); }
};

// Loads an image file, chosen by extension (.exr .hdr .png .jpg .jpeg, case-insensitive).
// HDR values are used as stored; LDR values decode per `ldr` (conventions §2.3).
// Throws prt::Error: PRT_ERROR_IO when the file cannot be opened or read, PRT_ERROR_BAD_INPUT
// when its content is malformed or a pixel is NaN/Inf (the message names the file and the
// pixel "(x, y)"), PRT_ERROR_UNSUPPORTED for an unknown extension. Every message starts with
// the file's path. Negative values are clamped to 0.
Image load_image(const std::string& path, prt_ldr_decode ldr);

// Copies a caller's prt_image view (1, 3 or 4 channels, any row stride) into an Image with
// the same validation: NaN/Inf is PRT_ERROR_BAD_INPUT naming `what` and the pixel,
// negatives clamp to 0, a NULL pointer or non-positive size is PRT_ERROR_INVALID_ARGUMENT.
Image image_from_view(const prt_image& view, const std::string& what);

// The LDR decode: code value -> linear float for `bits` 8 (256 entries) or 16 (65536), code /
// (2^bits - 1) in double through `ldr`'s curve, rounded to float. The one table: load_image
// decodes PNG and JPEG pixels with it, the glTF loader its baseColorTextures, and
// prt_ldr_decode_table hands it out. Built once per (curve, bits), thread-safe. ldr must be a
// prt_ldr_decode enumerator and bits 8 or 16 (the callers check).
const std::vector<float>& ldr_decode_table(prt_ldr_decode ldr, int bits);

}  // namespace prt
