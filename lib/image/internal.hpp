// lib/image's internals, shared by its files (none of this leaves lib/image):
//   image.cpp  load_image (the file, its signature, the decoder by extension), image_from_view
//   exr.cpp    OpenEXR;  hdr.cpp  Radiance .hdr;  ldr.cpp  PNG and JPEG (stb_image)
#pragma once

#include <cstdio>
#include <string>

#include "image/image.hpp"

namespace prt::image_detail {

// Width * height * 3 as a size_t. A file's header can claim any size, so a product that does
// not fit (or could never be allocated) is an overflow error rather than a bad_alloc.
size_t checked_float_count(const std::string& what, long long width, long long height);

// A width x height image of zeros (checked_float_count's errors).
Image make_image(const std::string& what, long long width, long long height);

// Rejects NaN/Inf (the first one, in file order, names its pixel) and clamps negative values
// (lossy DWAB leaves some slightly below 0) to 0. `grey` names the one channel of a grey
// source "Y" rather than "R". -0 becomes +0 too, so sums downstream never see a negative sign.
void validate_and_clamp(Image& img, const std::string& what, bool grey);

// The rest of f, from where it stands; PRT_ERROR_IO "<path>: cannot read file (<strerror>)".
std::string read_all(const std::string& path, std::FILE* f);

// The decoders. The file's signature has been checked (image.cpp); `f` is open at its start.
Image load_exr(const std::string& path);  // OpenEXR opens the file itself
Image load_radiance(const std::string& path, std::FILE* f);
Image load_ldr(const std::string& path, std::FILE* f, prt_ldr_decode ldr);

}  // namespace prt::image_detail
