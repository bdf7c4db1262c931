#include "false_colour.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "prt.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

namespace prt_render {

namespace {

// Viridis entries 0, 16, 32, ..., 240 and 255 of matplotlib's 256 (sRGB in [0, 1]).
constexpr int kEntries = 17;
constexpr double kViridis[kEntries][3] = {
    {0.267004, 0.004874, 0.329415}, {0.282327, 0.094955, 0.417331}, {0.278826, 0.175490, 0.483397},
    {0.258965, 0.251537, 0.524736}, {0.229739, 0.322361, 0.545706}, {0.199430, 0.387607, 0.554642},
    {0.172719, 0.448791, 0.557885}, {0.149039, 0.508051, 0.557250}, {0.127568, 0.566949, 0.550556},
    {0.120638, 0.625828, 0.533488}, {0.157851, 0.683765, 0.501686}, {0.246070, 0.738910, 0.452024},
    {0.369214, 0.788888, 0.382914}, {0.515992, 0.831158, 0.294279}, {0.678489, 0.863742, 0.189503},
    {0.845561, 0.887322, 0.099702}, {0.993248, 0.906157, 0.143936}};

// The position in [0, 1] of table entry i: entry 16i of 255, the last 255 of 255.
double position(int i) { return i == kEntries - 1 ? 1.0 : 16.0 * i / 255.0; }

void fill(std::vector<uint8_t>& rgb, int w, int h, int x0, int y0, int x1, int y1, const std::array<uint8_t, 3>& c) {
  x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, w), y1 = std::min(y1, h);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (int k = 0; k < 3; ++k) rgb[3 * (size_t(y) * size_t(w) + size_t(x)) + size_t(k)] = c[size_t(k)];
}

const std::array<uint8_t, 3> kWhite{255, 255, 255};
const std::array<uint8_t, 3> kPanel{32, 32, 32};
constexpr int kTextHeight = 7;  // stb_easy_font's digits and capitals, in font units

}  // namespace

std::array<uint8_t, 3> viridis(double t) {
  if (!(t > 0)) t = 0;  // NaN too
  if (t > 1) t = 1;
  int i = 0;
  while (i < kEntries - 2 && t > position(i + 1)) ++i;
  const double f = (t - position(i)) / (position(i + 1) - position(i));
  std::array<uint8_t, 3> out{};
  for (int c = 0; c < 3; ++c) {
    const double v = kViridis[i][c] + f * (kViridis[i + 1][c] - kViridis[i][c]);
    out[size_t(c)] = uint8_t(std::lround(255.0 * std::min(std::max(v, 0.0), 1.0)));
  }
  return out;
}

double srgb_decode(uint8_t code) {
  // The library's own table (prt_ldr_decode_table), read once: the floats prt decodes an 8-bit
  // sRGB PNG with. It cannot fail for these arguments; if it did, NaN would show it.
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    if (prt_ldr_decode_table(PRT_LDR_SRGB, 8, t.data(), t.size()) != PRT_OK) t.fill(NAN);
    return t;
  }();
  return table[code];
}

int text_width(const std::string& text, int scale) {
  std::string t = text;
  return stb_easy_font_width(&t[0]) * scale;
}

int draw_text(std::vector<uint8_t>& rgb, int w, int h, int x, int y, const std::string& text, int scale,
              const std::array<uint8_t, 3>& colour) {
  std::string t = text;
  std::vector<char> buffer(text.size() * 300 + 64);
  const int quads = stb_easy_font_print(0, 0, &t[0], nullptr, buffer.data(), int(buffer.size()));
  // Each quad: 4 vertices of x, y, z (float) and a colour (4 bytes); axis-aligned rectangles.
  for (int q = 0; q < quads; ++q) {
    float lo_x = 1e9f, lo_y = 1e9f, hi_x = -1e9f, hi_y = -1e9f;
    for (int v = 0; v < 4; ++v) {
      float p[2];
      std::memcpy(p, buffer.data() + (size_t(q) * 4 + size_t(v)) * 16, sizeof p);
      lo_x = std::min(lo_x, p[0]), hi_x = std::max(hi_x, p[0]);
      lo_y = std::min(lo_y, p[1]), hi_y = std::max(hi_y, p[1]);
    }
    fill(rgb, w, h, x + int(std::lround(lo_x * scale)), y + int(std::lround(lo_y * scale)),
         x + int(std::lround(hi_x * scale)), y + int(std::lround(hi_y * scale)), colour);
  }
  return text_width(text, scale);
}

std::string legend_label(double v) {
  if (v == 0) return "0";
  char b[32];
  std::snprintf(b, sizeof b, "%.2g", v);
  return b;
}

LegendLayout legend_layout(int width, int height, const std::string& title) {
  LegendLayout l;
  l.scale = std::max(1, height / 320);
  const int s = l.scale, pad = 3 * s;
  const int label_w = text_width("8.8e-88", s);  // the widest label %.2g gives
  const int bar_w = std::max(6 * s, width / 48);
  l.bar_x1 = width - pad;
  l.bar_x0 = l.bar_x1 - bar_w;
  l.bar_y0 = std::max(height / 5, (2 * kTextHeight + 4) * s + 2 * pad);  // room for the title above
  l.bar_y1 = height - std::max(height / 6, (kTextHeight / 2 + 1) * s + pad);
  if (l.bar_y1 <= l.bar_y0) l.bar_y1 = l.bar_y0 + 1;
  l.panel_x0 = std::min(l.bar_x0 - pad - label_w - pad, l.bar_x1 - text_width(title, s) - pad);
  l.panel_x1 = width;
  l.panel_y0 = l.bar_y0 - (kTextHeight + 2 + kTextHeight / 2 + 1) * s - 2 * pad;  // the title, then the top label
  l.panel_y1 = l.bar_y1 + (kTextHeight / 2 + 1) * s + pad;
  return l;
}

void draw_legend(std::vector<uint8_t>& rgb, int w, int h, double lo, double hi, const std::string& title) {
  const LegendLayout l = legend_layout(w, h, title);
  const int s = l.scale, pad = 3 * s;
  fill(rgb, w, h, l.panel_x0, l.panel_y0, l.panel_x1, l.panel_y1, kPanel);
  // The bar, maximum at the top; a one-pixel white frame around it.
  fill(rgb, w, h, l.bar_x0 - 1, l.bar_y0 - 1, l.bar_x1 + 1, l.bar_y1 + 1, kWhite);
  const int rows = l.bar_y1 - l.bar_y0;
  for (int y = l.bar_y0; y < l.bar_y1; ++y) {
    const double t = rows > 1 ? double(l.bar_y1 - 1 - y) / (rows - 1) : 1.0;
    fill(rgb, w, h, l.bar_x0, y, l.bar_x1, y + 1, viridis(t));
  }
  // The title, right-aligned over the bar; the labels left of it, centred on their rows, with a
  // tick mark each.
  draw_text(rgb, w, h, std::max(l.panel_x0 + pad, l.bar_x1 - text_width(title, s)), l.panel_y0 + pad, title, s, kWhite);
  const double values[3] = {hi, 0.5 * (lo + hi), lo};
  const int ys[3] = {l.bar_y0, (l.bar_y0 + l.bar_y1 - 1) / 2, l.bar_y1 - 1};
  for (int i = 0; i < 3; ++i) {
    const std::string label = legend_label(values[i]);
    const int tx = l.bar_x0 - pad - text_width(label, s);
    draw_text(rgb, w, h, tx, ys[i] - (kTextHeight * s) / 2, label, s, kWhite);
    fill(rgb, w, h, l.bar_x0 - 2 * s - 1, ys[i], l.bar_x0 - 1, ys[i] + 1, kWhite);
  }
}

}  // namespace prt_render
