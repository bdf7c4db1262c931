// The homework's transport.txt (conventions section 4, docs/formats.md), both ways: the writer
// (the vertex count, then one line of coefficients per triangle corner) and the reader (which
// checks that every corner of a vertex gives it the same numbers).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "prt.h"

namespace prt::homework {

// Where the writer's bytes go, in blocks of at most 1 MiB (a 1M-vertex transport.txt is ~700
// MB: it is never held whole in memory).
using Emit = std::function<void(const char* data, size_t size)>;

// transport.txt: first line the vertex count, then for each corner of `corners` one line of the
// `coeffs` values of that corner's vertex (transport[vertex * stride + k]), each followed by one
// space, %.9g. Failure PRT_ERROR_INVALID_ARGUMENT for a corner past vertex_count, a stride below
// coeffs or a value that is not finite.
void format_transport_to(const Emit& emit, size_t vertex_count, const uint32_t* corners, size_t corner_count,
                         const float* transport, size_t stride, int coeffs);
std::string format_transport(size_t vertex_count, const std::vector<uint32_t>& corners, const float* transport,
                             size_t stride, int coeffs);

// prt_transport_write_homework: t (one channel, PRT_UNITS_GEOMETRIC) of `scene`'s vertices,
// streamed to `path` by the output rule (prt_output_write).
void write_transport_txt(prt_context* ctx, const prt_transport* t, const prt_scene* scene, const std::string& path);

// prt_transport_read_homework: transport.txt read back for the vertices of `scene`. Failure
// PRT_ERROR_BAD_INPUT naming the file and line, PRT_ERROR_IO when it cannot be read.
prt_transport* read_transport_txt(const std::string& path, const prt_scene* scene);

}  // namespace prt::homework
