// A texel bake as an OpenEXR image (prt_transport_write_exr; docs/formats.md, "Texel transport").
#pragma once

#include <string>

#include "prt.h"

namespace prt {

// The image's bytes: scanline, ZIP-compressed, FLOAT channels T0..T{k-1} (one transport channel)
// or R.T0.., G.T0.., B.T0.. (three) and coverage, and the bake's header attributes.
std::string texel_exr_bytes(const prt_transport& t);

// Writes texel_exr_bytes to path by the output rule (io/file.hpp).
void write_texel_exr(const std::string& path, const prt_transport& t);

}  // namespace prt
