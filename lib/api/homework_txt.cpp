// prt_transport_read_homework: the homework's transport.txt (conventions section 4) read for the
// vertices of a scene: one line per triangle corner, each vertex's corners checked to agree.
// Built on prt.h's public calls, as homework.cpp; this file adds the messages of its own checks.
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "api/boundary.hpp"
#include "bake/bake.hpp"
#include "core/checked.hpp"
#include "core/error.hpp"
#include "prt.h"

namespace {

using prt::api::guard;
using prt::api::check;
using prt::api::require;

int order_of_count(size_t n) {
  for (int l = 0; l <= PRT_MAX_ORDER; ++l)
    if (size_t(l + 1) * size_t(l + 1) == n) return l;
  return -1;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) prt::fail(PRT_ERROR_IO, path + ": cannot open: " + std::strerror(errno));
  std::ostringstream s;
  s << f.rdbuf();
  if (f.bad()) prt::fail(PRT_ERROR_IO, path + ": cannot read: " + std::strerror(errno ? errno : EIO));
  return s.str();
}

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::unique_ptr<prt_transport> read_homework(const std::string& path, const prt_scene* scene) {
  prt_scene_data data = {sizeof data};
  check(prt_scene_get_data(scene, &data));
  const std::string text = read_text(path);
  auto bad = [&](size_t line, const std::string& what) {
    prt::fail(PRT_ERROR_BAD_INPUT, path + " line " + std::to_string(line) + ": " + what);
  };
  size_t pos = 0, line_no = 0;
  // One line's tokens, [begin, end) each; false at the end of the text.
  std::vector<std::pair<const char*, const char*>> tokens;
  auto next_line = [&]() {
    tokens.clear();
    if (pos >= text.size()) return false;
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    const char* p = text.data() + pos;
    const char* e = text.data() + end;
    pos = end + 1;
    while (true) {
      while (p < e && blank(*p)) ++p;
      if (p == e) break;
      const char* t = p;
      while (p < e && !blank(*p)) ++p;
      tokens.emplace_back(t, p);
    }
    return true;
  };
  if (!next_line() || tokens.empty()) prt::fail(PRT_ERROR_BAD_INPUT, path + " line 1: expected the vertex count");
  unsigned long long count = 0;
  {
    const auto [t, e] = tokens[0];
    const auto res = std::from_chars(t, e, count);
    if (tokens.size() != 1 || res.ec != std::errc() || res.ptr != e)
      bad(1, "expected the vertex count, got \"" + std::string(tokens[0].first, tokens.back().second) + "\"");
  }
  if (count != data.vertex_count)
    bad(1, "the vertex count is " + std::to_string(count) + ", but the scene has " +
               std::to_string(data.vertex_count) + " vertices (was it baked from this scene?)");
  const size_t corners = 3 * data.corner_triangle_count;
  auto t = std::make_unique<prt_transport>();
  t->channels = 1;
  t->units = PRT_UNITS_GEOMETRIC;
  t->vertex_count = data.vertex_count;
  t->type_known = false;
  size_t coeffs = 0;
  std::vector<size_t> first_line;  // per vertex: the line that gave it its numbers (0: none yet)
  std::vector<float> row;
  for (size_t c = 0; c < corners; ++c) {
    if (!next_line()) bad(line_no + 1, "end of file: " + std::to_string(c) + " corner lines, but the scene has " +
                                          std::to_string(corners) + " corners (3 per triangle; was it baked from it?)");
    if (tokens.empty()) bad(line_no, "empty line");
    if (c == 0) {
      coeffs = tokens.size();
      const int order = order_of_count(coeffs);
      if (order < 0)
        bad(line_no, std::to_string(coeffs) + " coefficients is not (L+1)^2 for an order L <= " +
                         std::to_string(PRT_MAX_ORDER));
      t->order = order;
      t->data.assign(prt::checked_mul(data.vertex_count, coeffs, "transport.txt"), 0.0f);
      first_line.assign(data.vertex_count, 0);
      row.resize(coeffs);
    } else if (tokens.size() != coeffs) {
      bad(line_no, std::to_string(tokens.size()) + " coefficients, but line 2 has " + std::to_string(coeffs));
    }
    for (size_t k = 0; k < coeffs; ++k) {
      const char* b = tokens[k].first;
      const char* e = tokens[k].second;
      if (b < e && *b == '+') ++b;
      float v = 0;
      const auto res = std::from_chars(b, e, v);
      if (res.ec != std::errc() || res.ptr != e || !std::isfinite(v))
        bad(line_no, "\"" + std::string(tokens[k].first, e) + "\" is not a finite number");
      row[k] = v;
    }
    const uint32_t v = data.corners[c];
    float* dst = t->data.data() + size_t(v) * coeffs;
    if (first_line[v] == 0) {
      std::memcpy(dst, row.data(), coeffs * sizeof(float));
      first_line[v] = line_no;
    } else if (std::memcmp(dst, row.data(), coeffs * sizeof(float)) != 0) {
      bad(line_no, "corner " + std::to_string(c) + " gives vertex " + std::to_string(v) +
                       " other numbers than line " + std::to_string(first_line[v]) +
                       " (a vertex's corners must agree: was it baked from this scene?)");
    }
  }
  while (next_line())
    if (!tokens.empty())
      bad(line_no, "more than the " + std::to_string(corners) + " corner lines of the scene's " +
                       std::to_string(data.corner_triangle_count) + " triangles (was it baked from this scene?)");
  if (corners == 0) prt::fail(PRT_ERROR_BAD_INPUT, path + ": the scene has no triangles");
  t->stats.order = t->order;  // what the file records: no type, rays nor errors
  t->stats.vertices = t->vertex_count;
  t->stats.estimated_error = -1.0;
  return t;
}

}  // namespace

extern "C" {

PRT_API prt_status prt_transport_read_homework(prt_context* ctx, const char* path, const prt_scene* scene,
                                              prt_transport** out) {
  return guard(ctx, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    require(path != nullptr, "path is NULL");
    require(scene != nullptr, "scene is NULL");
    *out = read_homework(path, scene).release();
  });
}

}  // extern "C"
