// The homework's transport.txt (conventions section 4, docs/formats.md): the vertex count, then
// one line of coefficients per triangle corner.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/file.hpp"

namespace prt {

// transport.txt: first line the vertex count, then for each corner of file_corners one line of
// the `coeffs` values of that corner's vertex (transport[vertex * stride + k]), each followed by
// one space, %.9g.
std::string format_transport(size_t vertex_count, const std::vector<uint32_t>& file_corners,
                             const float* transport, size_t stride, int coeffs);
// The same text streamed into a sink, one line at a time (a 1M-vertex transport.txt is ~700 MB:
// it is never held whole in memory).
void format_transport_to(Sink& out, size_t vertex_count, const std::vector<uint32_t>& file_corners,
                         const float* transport, size_t stride, int coeffs);

}  // namespace prt
