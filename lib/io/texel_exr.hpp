// A texel bake as an OpenEXR image, written and read (prt_transport_write_exr,
// prt_transport_read_exr; docs/formats.md, "Texel transport").
#pragma once

#include <memory>
#include <string>

#include "prt.h"

namespace prt {

class Sink;

// The image's bytes: scanline, ZIP-compressed, FLOAT channels T0..T{k-1} (one transport channel)
// or R.T0.., G.T0.., B.T0.. (three) and coverage, and the bake's header attributes.
std::string texel_exr_bytes(const prt_transport& t);

// Writes the same bytes to path by the output rule (io/file.hpp), chunk by chunk as OpenEXR
// compresses them (the image is not held in memory a second time, encoded), the table of
// offsets after the header patched in at the end; through memory only for a target that
// cannot be rewritten (a pipe). threads: the line buffers OpenEXR compresses at once on its
// global thread pool (0: in the calling thread); the bytes do not depend on it.
void write_texel_exr(const std::string& path, const prt_transport& t, int threads = 0);
// The same into a sink.
void write_texel_exr(Sink& sink, const prt_transport& t, int threads);

// Reads a texel EXR back into a texel transport (texel_width x texel_height rows, coverage,
// uv_set, gutter; no std_error; the albedo the file does not record is 1), validating every
// attribute (prt.order 0..PRT_MAX_ORDER, prt.channels 1 or 3, prt.coefficients_per_channel
// (order+1)^2, prt.units, prt.type, prt.uv_set 0 or 1, prt.gutter 0..64, each present and of its
// type) and every channel (exactly the transport channels and coverage, FLOAT, not subsampled;
// values finite, coverage 0, 0.5 or 1), and the data window (1..kMaxTexelSide texels each way,
// kMaxTexels in all, pixels the file's size can hold). PRT_ERROR_BAD_INPUT naming the file and the field; PRT_ERROR_IO
// when it cannot be read.
std::unique_ptr<prt_transport> read_texel_exr(const std::string& path);
// The same checks on a file's bytes in memory; errors name `what` where they would the path.
std::unique_ptr<prt_transport> decode_texel_exr(const std::string& bytes, const std::string& what);

}  // namespace prt
