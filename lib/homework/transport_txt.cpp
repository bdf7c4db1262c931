// transport.txt, written and read (docs/formats.md describes every rule implemented here).
#include "homework/transport_txt.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <system_error>

#include "homework/failure.hpp"
#include "homework/text.hpp"

namespace prt::homework {

namespace {

// %.9g of a float into p (24 bytes of room); returns the end.
char* put_g9(char* p, float v) { return std::to_chars(p, p + 24, v, std::chars_format::general, 9).ptr; }

// Bytes gathered into 1 MiB blocks for an Emit.
class Blocks {
 public:
  explicit Blocks(const Emit& emit) : emit_(emit) {}
  // Room for n bytes (n <= the block) at the end; commit(k) keeps k of them.
  char* reserve(size_t n) {
    if (used_ + n > buffer_.size()) flush();
    if (n > buffer_.size()) buffer_.resize(n);
    return buffer_.data() + used_;
  }
  void commit(size_t k) { used_ += k; }
  void flush() {
    if (used_) emit_(buffer_.data(), used_);
    used_ = 0;
  }

 private:
  const Emit& emit_;
  std::vector<char> buffer_ = std::vector<char>(size_t(1) << 20);
  size_t used_ = 0;
};

int order_of_count(size_t n) {
  for (int l = 0; l <= PRT_MAX_ORDER; ++l)
    if (size_t(l + 1) * size_t(l + 1) == n) return l;
  return -1;
}

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }


}  // namespace

void format_transport_to(const Emit& emit, size_t vertex_count, const uint32_t* corners, size_t corner_count,
                         const float* transport, size_t stride, int coeffs) {
  if (coeffs < 0) fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: negative coefficient count");
  if (stride < static_cast<size_t>(coeffs))
    fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: stride " + std::to_string(stride) +
                                         " is below the coefficient count " + std::to_string(coeffs));
  if (!transport && coeffs > 0 && corner_count > 0) fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: transport is NULL");
  if (size_t(coeffs) > (SIZE_MAX - 64) / 16) fail(PRT_ERROR_OVERFLOW, "transport.txt: a line overflows size_t");
  // Each value takes at most 15 characters and a space; put_g9 needs 24 bytes of room.
  const size_t per_line = size_t(coeffs) * 16 + 1 + 24;
  Blocks out(emit);
  {
    char* p = out.reserve(32);
    const auto r = std::to_chars(p, p + 24, vertex_count);
    *r.ptr = '\n';
    out.commit(size_t(r.ptr + 1 - p));
  }
  for (size_t i = 0; i < corner_count; ++i) {
    const size_t v = corners[i];
    if (v >= vertex_count)
      fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: corner " + std::to_string(i) + " names vertex " +
                                           std::to_string(v) + " of " + std::to_string(vertex_count));
    const float* t = transport + v * stride;
    char* const line = out.reserve(per_line);
    char* p = line;
    for (int k = 0; k < coeffs; ++k) {
      const float f = t[k];
      if (!std::isfinite(f))
        fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: vertex " + std::to_string(v) + " coefficient " +
                                             std::to_string(k) + " is not finite");
      p = put_g9(p, f);
      *p++ = ' ';
    }
    *p++ = '\n';
    out.commit(size_t(p - line));
  }
  out.flush();
}

std::string format_transport(size_t vertex_count, const std::vector<uint32_t>& corners, const float* transport,
                             size_t stride, int coeffs) {
  std::string text;
  format_transport_to([&](const char* d, size_t n) { text.append(d, n); }, vertex_count, corners.data(),
                      corners.size(), transport, stride, coeffs);
  return text;
}

void write_transport_txt(prt_context* ctx, const prt_transport* t, const prt_scene* scene, const std::string& path) {
  require(t != nullptr, "transport is NULL");
  require(scene != nullptr, "scene is NULL");
  prt_transport_info info = {sizeof info};
  check(ctx, prt_transport_get(t, &info));
  require(info.units == PRT_UNITS_GEOMETRIC && info.channels == 1,
          "transport.txt holds one channel of geometric transport (PRT_UNITS_GEOMETRIC)");
  prt_scene_data data = {sizeof data};
  check(ctx, prt_scene_get_data(scene, &data));
  require(info.vertex_count == data.vertex_count, "the transport has " + std::to_string(info.vertex_count) +
                                                      " vertices but the scene " + std::to_string(data.vertex_count));
  const int coeffs = prt_sh_count(info.order);
  struct Job {
    const prt_transport_info* info;
    const prt_scene_data* data;
    int coeffs;
    std::unique_ptr<Failure> failure;  // the formatter's own, carried across the C callback
  } job{&info, &data, coeffs, nullptr};
  const prt_status s = prt_output_write(
      ctx, path.c_str(),
      [](void* user, prt_output_stream* stream) -> prt_status {
        auto* j = static_cast<Job*>(user);
        prt_status written = PRT_OK;
        try {
          format_transport_to(
              [&](const char* d, size_t n) {
                written = prt_output_stream_write(stream, d, n);
                if (written != PRT_OK) throw written;
              },
              j->info->vertex_count, j->data->corners, 3 * j->data->corner_triangle_count, j->info->data,
              size_t(j->coeffs), j->coeffs);
        } catch (prt_status st) {
          return st;  // the stream's message is the context's
        } catch (const Failure& f) {
          j->failure = std::make_unique<Failure>(f);
          return f.status();
        }
        return PRT_OK;
      },
      &job);
  if (job.failure) throw *job.failure;
  check(ctx, s);
}

prt_transport* read_transport_txt(const std::string& path, const prt_scene* scene) {
  prt_scene_data data = {sizeof data};
  check(nullptr, prt_scene_get_data(scene, &data));
  const std::string text = read_file(path);
  auto bad = [&](size_t line, const std::string& what) {
    fail(PRT_ERROR_BAD_INPUT, path + " line " + std::to_string(line) + ": " + what);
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
  if (!next_line() || tokens.empty()) fail(PRT_ERROR_BAD_INPUT, path + " line 1: expected the vertex count");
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
  int order = 0;
  std::vector<float> values;
  size_t coeffs = 0;
  std::vector<size_t> first_line;  // per vertex: the line that gave it its numbers (0: none yet)
  std::vector<float> row;
  for (size_t c = 0; c < corners; ++c) {
    if (!next_line()) bad(line_no + 1, "end of file: " + std::to_string(c) + " corner lines, but the scene has " +
                                          std::to_string(corners) + " corners (3 per triangle; was it baked from it?)");
    if (tokens.empty()) bad(line_no, "empty line");
    if (c == 0) {
      coeffs = tokens.size();
      order = order_of_count(coeffs);
      if (order < 0)
        bad(line_no, std::to_string(coeffs) + " coefficients is not (L+1)^2 for an order L <= " +
                         std::to_string(PRT_MAX_ORDER));
      if (data.vertex_count > SIZE_MAX / sizeof(float) / coeffs)
        fail(PRT_ERROR_OVERFLOW, path + ": " + std::to_string(data.vertex_count) + " vertices of " +
                                     std::to_string(coeffs) + " coefficients overflow size_t");
      values.assign(data.vertex_count * coeffs, 0.0f);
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
    float* dst = values.data() + size_t(v) * coeffs;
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
  if (corners == 0) fail(PRT_ERROR_BAD_INPUT, path + ": the scene has no triangles");
  // What the file records: one channel of geometric transport, no type, rays nor errors.
  prt_transport_data d = {sizeof d};
  d.order = order;
  d.channels = 1;
  d.units = PRT_UNITS_GEOMETRIC;
  d.vertex_count = data.vertex_count;
  d.data = values.data();
  prt_transport* t = nullptr;
  check(nullptr, prt_transport_create(&d, &t));
  return t;
}


}  // namespace prt::homework
