// transport.txt (docs/formats.md describes every rule implemented here).
#include "io/transport_txt.hpp"

#include <charconv>
#include <cmath>

#include "common/text.hpp"
#include "core/checked.hpp"
#include "core/error.hpp"

namespace prt {

std::string format_transport(size_t vertex_count, const std::vector<uint32_t>& file_corners,
                             const float* transport, size_t stride, int coeffs) {
  StringSink sink;
  format_transport_to(sink, vertex_count, file_corners, transport, stride, coeffs);
  return sink.str();
}

void format_transport_to(Sink& out, size_t vertex_count, const std::vector<uint32_t>& file_corners,
                         const float* transport, size_t stride, int coeffs) {
  if (coeffs < 0) fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: negative coefficient count");
  if (stride < static_cast<size_t>(coeffs))
    fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: stride " + std::to_string(stride) +
                                         " is below the coefficient count " + std::to_string(coeffs));
  if (!transport && coeffs > 0 && !file_corners.empty())
    fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: transport is NULL");

  // Each value takes at most 15 characters and a space; the put_g9 buffer margin is 24.
  const size_t per_line = checked_mul(static_cast<size_t>(coeffs), 16, "transport.txt") + 1 + 24;
  {
    char* p = out.reserve(32);
    auto r = std::to_chars(p, p + 24, vertex_count);
    *r.ptr = '\n';
    out.commit(size_t(r.ptr + 1 - p));
  }
  for (size_t i = 0; i < file_corners.size(); ++i) {
    size_t v = file_corners[i];
    if (v >= vertex_count)
      fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: corner " + std::to_string(i) +
                                           " names vertex " + std::to_string(v) + " of " +
                                           std::to_string(vertex_count));
    const float* t = transport + v * stride;
    char* const line = out.reserve(per_line);
    char* p = line;
    for (int k = 0; k < coeffs; ++k) {
      float f = t[k];
      if (!std::isfinite(f))
        fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: vertex " + std::to_string(v) +
                                             " coefficient " + std::to_string(k) + " is not finite");
      p = put_g9(p, f);
      *p++ = ' ';
    }
    *p++ = '\n';
    out.commit(size_t(p - line));
  }
}

}  // namespace prt
