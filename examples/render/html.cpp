#include "html.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "image_io.hpp"
#include "prt.h"
#include "web_assets.hpp"  // generated from web/viewer.html and web/viewer.js (CMakeLists.txt)

namespace prt_render {

namespace {

// Numbers as JSON: 17 significant digits (a double's round trip); non-finite ones do not occur
// (the bakes' loaders reject them).
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// A JSON string; '<' escaped too, so that no "</script" can end the data's script element.
std::string str(const std::string& s) {
  std::string o = "\"";
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += char(c);
    else if (c < 0x20 || c == '<' || c == '>' || c == '&') {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else o += char(c);
  }
  return o + "\"";
}

std::string vec(const Vec3& v) { return "[" + num(v.x) + "," + num(v.y) + "," + num(v.z) + "]"; }

template <class T>
std::string b64(const std::vector<T>& v) {
  return "\"" + base64(v.data(), v.size() * sizeof(T)) + "\"";
}

// Replaces the one occurrence of `marker` in `text`.
void fill(std::string& text, const std::string& marker, const std::string& with) {
  const size_t at = text.find(marker);
  if (at == std::string::npos) throw std::runtime_error("the viewer template has no " + marker);
  text.replace(at, marker.size(), with);
}

}  // namespace

std::string base64(const void* data, size_t size) {
  static const char* const kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const uint8_t*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const uint32_t v = uint32_t(p[i]) << 16 | uint32_t(p[i + 1]) << 8 | p[i + 2];
    out += kAlphabet[v >> 18], out += kAlphabet[(v >> 12) & 63], out += kAlphabet[(v >> 6) & 63], out += kAlphabet[v & 63];
  }
  if (i + 1 == size) {
    const uint32_t v = uint32_t(p[i]) << 16;
    out += kAlphabet[v >> 18], out += kAlphabet[(v >> 12) & 63], out += "==";
  } else if (i + 2 == size) {
    const uint32_t v = uint32_t(p[i]) << 16 | uint32_t(p[i + 1]) << 8;
    out += kAlphabet[v >> 18], out += kAlphabet[(v >> 12) & 63], out += kAlphabet[(v >> 6) & 63], out += '=';
  }
  return out;
}

namespace {

// Per (channel, coefficient) j of `per`: the step max |v| / 32767 over `count` values v[i * per + j]
// (as `get(i, j)`), and q = round(v / step).
template <class Get>
void quantise(size_t count, size_t per, Get get, std::vector<double>& step, std::vector<int16_t>& q) {
  step.assign(per, 0.0);
  for (size_t i = 0; i < count; ++i)
    for (size_t j = 0; j < per; ++j) step[j] = std::max(step[j], std::fabs(get(i, j)));
  for (double& v : step) v /= 32767.0;
  q.resize(count * per);
  for (size_t i = 0; i < count; ++i)
    for (size_t j = 0; j < per; ++j) {
      const double v = step[j] > 0 ? std::round(get(i, j) / step[j]) : 0.0;
      q[i * per + j] = int16_t(std::clamp(v, -32767.0, 32767.0));
    }
}

// The error of the int16 values against the floats, point by point: one channel's sum_k L_k T_k
// from the floats (exact) and from the int16 values (quant), times the scale s.
struct ErrorSum {
  HtmlQuantisation q;
  size_t counted = 0;
  void add(double s, double exact, double quant) {
    q.max_abs = std::max(q.max_abs, std::fabs(s * (exact - quant)));
    const double codes = 255.0 * std::fabs(srgb_encode(s * exact) - srgb_encode(s * quant));
    q.max_codes = std::max(q.max_codes, codes);
    q.mean_codes += codes;
    ++counted;
  }
  HtmlQuantisation done() {
    if (counted) q.mean_codes /= double(counted);
    return q;
  }
};

}  // namespace

HtmlPage make_html(const std::vector<HtmlMode>& modes, const Camera& camera, const HtmlOptions& o) {
  if (modes.empty()) throw std::runtime_error("--html: no transport to draw");
  const Bake& first = *modes.front().bake;
  for (const HtmlMode& m : modes) {
    const Bake& b = *m.bake;
    if (b.texels != first.texels)
      throw std::runtime_error("--html: " + modes.front().name + " and " + m.name +
                               " are one per texel and one per vertex: a page's modes are all one or the other");
    if (b.rows != first.rows || b.row != first.row || b.positions != first.positions || b.uv != first.uv)
      throw std::runtime_error("--html: the transports " + modes.front().name + " and " + m.name + " are not of the same mesh");
    if (b.texels && (b.texel_width != first.texel_width || b.texel_height != first.texel_height))
      throw std::runtime_error("--html: the texel transports " + modes.front().name + " and " + m.name +
                               " have different sizes");
    if (b.light != first.light) throw std::runtime_error("--html: the modes' lights differ");
  }
  if (first.corners > UINT32_MAX) throw std::runtime_error("--html: more than 2^32 triangle corners");

  HtmlPage page;
  page.triangles = first.corners / 3;
  const bool texels = first.texels;
  // Per vertex: the indexed mesh, the corners' positions put back on their vertices (the
  // transport rows). Per texel: one vertex per corner (each has its own UV), drawn unindexed.
  page.vertices = texels ? first.corners : first.rows;
  auto vertex_of = [&](size_t corner) { return texels ? corner : size_t(first.row[corner]); };
  std::vector<float> positions(3 * page.vertices, 0.0f);
  for (size_t i = 0; i < first.corners; ++i)
    std::memcpy(&positions[3 * vertex_of(i)], &first.positions[3 * i], 3 * sizeof(float));
  const bool small = page.vertices <= 65536;
  std::vector<uint16_t> idx16;
  std::vector<uint32_t> idx32;
  if (!texels && small) idx16.assign(first.row.begin(), first.row.end());
  else if (!texels) idx32 = first.row;
  page.mesh_bytes = positions.size() * 4 + (texels ? first.uv.size() * 4 : (small ? 2 : 4) * first.corners);

  const std::vector<double> light = o.rotate == 0 ? first.light : rotate_light_y(first.light, first.light_order, o.rotate);
  const double exposure = std::pow(2.0, o.exposure);

  std::string json = "{\"version\":1";
  json += ",\"vertices\":" + std::to_string(page.vertices) + ",\"triangles\":" + std::to_string(page.triangles);
  json += ",\"width\":" + std::to_string(o.width) + ",\"height\":" + std::to_string(o.height);
  json += ",\"exposure\":" + num(o.exposure) + ",\"rotate\":" + num(o.rotate);
  json += std::string(",\"background\":") + (o.background ? "true" : "false");
  json += std::string(",\"antialias\":") + (o.antialias ? "true" : "false");
  json += ",\"lo\":" + vec(first.lo) + ",\"hi\":" + vec(first.hi);
  json += ",\"camera\":{\"eye\":" + vec(camera.eye) + ",\"target\":" + vec(camera.target) + ",\"up\":" + vec(camera.up) +
          ",\"fov\":" + num(camera.fov_deg) + ",\"fovHorizontal\":" + (camera.fov_horizontal ? "true" : "false") + "}";
  json += ",\"lightOrder\":" + std::to_string(first.light_order) + ",\"light\":[";
  for (size_t i = 0; i < first.light.size(); ++i) json += (i ? "," : "") + num(first.light[i]);
  json += "],\"positions\":" + b64(positions);
  if (texels) json += ",\"indexType\":\"none\",\"uv\":" + b64(first.uv);
  else json += std::string(",\"indexType\":\"") + (small ? "uint16" : "uint32") + "\",\"indices\":" + (small ? b64(idx16) : b64(idx32));
  json += ",\"modes\":[";

  for (size_t mi = 0; mi < modes.size(); ++mi) {
    const Bake& b = *modes[mi].bake;
    const size_t n = size_t(prt_sh_count(b.order)), C = size_t(b.channels), per = C * n;

    // The scale (albedo/pi or 1; 0 on a texel bake's triangles without UVs) per vertex, or one
    // for all.
    std::vector<float> scale(3 * page.vertices, 0.0f);
    for (size_t i = 0; i < b.corners; ++i) std::memcpy(&scale[3 * vertex_of(i)], &b.scale[3 * i], 3 * sizeof(float));
    bool uniform = true;
    float max_scale[3] = {0, 0, 0};
    for (size_t i = 0; i < b.corners; ++i)
      for (int c = 0; c < 3; ++c) {
        uniform = uniform && b.scale[3 * i + size_t(c)] == b.scale[size_t(c)];
        max_scale[c] = std::max(max_scale[c], b.scale[3 * i + size_t(c)]);
      }

    // Per (channel, coefficient): the step max |T| / 32767, and T = step * q, q = round(T / step).
    // Per texel, q in the texture's layout ([channel][layer][row from the bottom][x][4], four
    // coefficients a layer, zero past the last).
    std::vector<double> step;
    std::vector<int16_t> q;
    ErrorSum err;
    if (!texels) {
      quantise(b.rows, per, [&](size_t r, size_t j) { return double(b.transport[r * per + j]); }, step, q);
      // The quantisation's cost at the page's opening light and exposure, at the vertices drawn.
      std::vector<uint8_t> used(b.rows, 0);
      for (uint32_t r : b.row) used[r] = 1;
      for (size_t r = 0; r < b.rows; ++r) {
        if (!used[r]) continue;
        for (size_t c = 0; c < 3; ++c) {
          const size_t tc = C == 3 ? c : 0;
          double exact = 0, quant = 0;
          for (size_t k = 0; k < n; ++k) {
            exact += light[3 * k + c] * double(b.transport[r * per + tc * n + k]);
            quant += light[3 * k + c] * step[tc * n + k] * double(q[r * per + tc * n + k]);
          }
          err.add(double(scale[3 * r + c]) * exposure, exact, quant);
        }
      }
    } else {
      const size_t texel_count = size_t(b.texel_width) * size_t(b.texel_height), layers = size_t(b.texel_layers);
      const size_t layer = texel_count * 4;
      auto value = [&](size_t t, size_t c, size_t k) {  // texel t (rows from the bottom), channel c, coefficient k
        return double(b.texel_table[(c * layers + k / 4) * layer + t * 4 + k % 4]);
      };
      quantise(texel_count, per, [&](size_t t, size_t j) { return value(t, j / n, j % n); }, step, q);
      std::vector<int16_t> table(b.texel_table.size(), 0);
      for (size_t t = 0; t < texel_count; ++t)
        for (size_t c = 0; c < C; ++c)
          for (size_t k = 0; k < n; ++k) table[(c * layers + k / 4) * layer + t * 4 + k % 4] = q[t * per + c * n + k];
      // The cost at every texel (covered or not: the empty ones are 0 either way), at the
      // largest scale of the corners.
      for (size_t t = 0; t < texel_count; ++t)
        for (size_t c = 0; c < 3; ++c) {
          const size_t tc = C == 3 ? c : 0;
          double exact = 0, quant = 0;
          for (size_t k = 0; k < n; ++k) {
            exact += light[3 * k + c] * value(t, tc, k);
            quant += light[3 * k + c] * step[tc * n + k] * double(q[t * per + tc * n + k]);
          }
          err.add(double(max_scale[c]) * exposure, exact, quant);
        }
      q = std::move(table);
    }
    page.quantisation.push_back(err.done());
    const HtmlQuantisation& e = page.quantisation.back();
    page.transport_bytes.push_back(q.size() * 2 + (uniform ? 0 : scale.size() * 4));

    json += mi ? ",{" : "{";
    json += "\"name\":" + str(modes[mi].name) + ",\"order\":" + std::to_string(b.order) + ",\"channels\":" + std::to_string(C);
    json += ",\"steps\":[";
    for (size_t j = 0; j < per; ++j) json += (j ? "," : "") + num(step[j]);
    json += "]";
    if (uniform) json += ",\"scale\":[" + num(b.scale[0]) + "," + num(b.scale[1]) + "," + num(b.scale[2]) + "]";
    else json += ",\"scaleArray\":" + b64(scale);
    json += ",\"quantisation\":{\"maxAbs\":" + num(e.max_abs) + ",\"maxCodes\":" + num(e.max_codes) +
            ",\"meanCodes\":" + num(e.mean_codes) + "}";
    if (texels)
      json += ",\"texels\":{\"width\":" + std::to_string(b.texel_width) + ",\"height\":" + std::to_string(b.texel_height) +
              ",\"layers\":" + std::to_string(b.texel_layers) + "}";
    json += ",\"transport\":" + b64(q) + "}";
  }
  json += "]}";

  // The title is HTML text: escape it.
  std::string title;
  for (const char c : o.title) {
    if (c == '<') title += "&lt;";
    else if (c == '>') title += "&gt;";
    else if (c == '&') title += "&amp;";
    else if (c == '{') title += "&#123;";
    else title += c;
  }
  std::string html = kViewerHtml;
  fill(html, "{{PRT_TITLE}}", title);
  // The data and the script last, so that nothing in them is taken for a marker.
  const size_t data_at = html.find("{{PRT_DATA}}"), script_at = html.find("{{PRT_SCRIPT}}");
  if (data_at == std::string::npos || script_at == std::string::npos || script_at < data_at)
    throw std::runtime_error("the viewer template lacks its data or script marker");
  html = html.substr(0, data_at) + json + html.substr(data_at + 12, script_at - data_at - 12) + kViewerJs +
         html.substr(script_at + 14);
  page.bytes = std::move(html);
  return page;
}

}  // namespace prt_render
