// Sharded bakes' transports (docs/distributed.md): the parts of consecutive vertex ranges joined
// into one (prt_transport_join). As bytes between processes: io/prtt.cpp, encode_with_stats.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "transport/transport.hpp"

namespace prt {

std::unique_ptr<prt_transport> join(const prt_transport* const* parts, size_t count) {
  if (count == 0) fail(PRT_ERROR_INVALID_ARGUMENT, "count is 0: nothing to join");
  for (size_t i = 0; i < count; ++i)
    if (!parts[i]) fail(PRT_ERROR_INVALID_ARGUMENT, "parts[" + std::to_string(i) + "] is NULL");
  const prt_transport& a = *parts[0];
  auto t = std::make_unique<prt_transport>();
  t->order = a.order, t->channels = a.channels, t->units = a.units, t->type = a.type, t->type_known = a.type_known;
  std::copy(a.albedo, a.albedo + 3, t->albedo);
  const bool errors = !a.std_error.empty() || a.data.empty();
  prt_bake_stats& st = t->stats;
  st = a.stats;
  st.vertices = st.exact_vertices = 0;
  st.rays = 0;
  st.bake_seconds = 0;
  st.direct_rays = st.bounce_rays = 0;
  st.direct_seconds = st.bounce_seconds = 0;
  uint64_t total = 0;  // samples over the vertices that drew any
  size_t drawn = 0;
  bool unfiltered = true;  // every part's raw estimate is its estimate (no denoise)
  for (size_t i = 0; i < count; ++i) {
    const prt_transport& p = *parts[i];
    unfiltered = unfiltered && p.stats.estimated_error_raw == p.stats.estimated_error;
    auto differs = [&](const char* what, const std::string& mine, const std::string& first) {
      fail(PRT_ERROR_INVALID_ARGUMENT, "parts[" + std::to_string(i) + "] has " + what + " " + mine + ", parts[0] " + first +
                                           ": the parts of one bake are joined");
    };
    if (p.order != a.order) differs("order", std::to_string(p.order), std::to_string(a.order));
    if (p.channels != a.channels) differs("channels", std::to_string(p.channels), std::to_string(a.channels));
    if (p.units != a.units) differs("units", std::to_string(int(p.units)), std::to_string(int(a.units)));
    if (p.type != a.type || p.type_known != a.type_known)
      differs("type", std::to_string(int(p.type)), std::to_string(int(a.type)));
    if (std::memcmp(p.albedo, a.albedo, sizeof a.albedo) != 0) differs("another albedo", "", "");
    if (p.stats.target_error != a.stats.target_error)
      differs("target_error", std::to_string(p.stats.target_error), std::to_string(a.stats.target_error));
    if (errors && p.std_error.empty() && !p.data.empty()) differs("no std_error", "", "has");
    if (!errors && !p.std_error.empty()) differs("std_error", "", "has none");
    t->vertex_count += p.vertex_count;
    t->data.insert(t->data.end(), p.data.begin(), p.data.end());
    if (errors) t->std_error.insert(t->std_error.end(), p.std_error.begin(), p.std_error.end());
    const prt_bake_stats& s = p.stats;
    st.vertices += s.vertices;
    st.exact_vertices += s.exact_vertices;
    st.rays += s.rays;
    st.bake_seconds += s.bake_seconds;
    st.direct_rays += s.direct_rays, st.bounce_rays += s.bounce_rays;
    st.direct_seconds += s.direct_seconds, st.bounce_seconds += s.bounce_seconds;
    st.bounces = std::max(st.bounces, s.bounces);
    st.passes = std::max(st.passes, s.passes);
    const size_t n = s.vertices - std::min(s.vertices, s.exact_vertices);
    if (n > 0 && s.samples_max > 0) {
      st.samples_min = drawn ? std::min(st.samples_min, s.samples_min) : s.samples_min;
      st.samples_max = std::max(drawn ? st.samples_max : 0u, s.samples_max);
      total += uint64_t(std::llround(s.samples_mean * double(n)));  // the part's total, exactly
      drawn += n;
    }
  }
  if (!drawn) st.samples_min = st.samples_max = 0;
  st.samples_mean = drawn ? double(total) / double(drawn) : 0.0;
  st.estimated_error = errors ? estimated_error_of(t->data, t->std_error) : -1.0;
  if (count > 1) st.bounce_tail = -1;  // extrapolated from sums over every vertex: the parts do not have them
  if (count > 1) st.direct_error = st.bounce_error = -1;  // relative to each part's own sum
  // Unfiltered parts: the joined estimate is the raw one; filtered parts' raw sums are not kept.
  if (count > 1) st.estimated_error_raw = unfiltered ? st.estimated_error : -1;
  return t;
}

}  // namespace prt
