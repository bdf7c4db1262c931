// prt-render --show error: a value per vertex as a false colour (viridis, from dark blue to
// yellow), and the legend drawn into the finished 8-bit image: a colour bar with its minimum,
// middle and maximum labelled in stb_easy_font's bitmap font. No OpenGL here (tests call it).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace prt_render {

// Viridis (matplotlib's perceptually uniform map, CC0) at t in [0, 1] (clamped; NaN as 0): 8-bit
// sRGB, linear between 17 of its 256 entries.
std::array<uint8_t, 3> viridis(double t);

// The sRGB decode of an 8-bit code, a linear value in [0, 1]: the library's own table
// (prt_ldr_decode_table), so a false colour decodes as an sRGB PNG of it would.
double srgb_decode(uint8_t code);

// Where the legend goes in a width x height image, in pixels: the colour bar's rectangle (its
// top row is the maximum's colour, its bottom row the minimum's) and the panel behind it and its
// labels, at the image's right edge.
struct LegendLayout {
  int panel_x0 = 0, panel_y0 = 0, panel_x1 = 0, panel_y1 = 0;  // [x0, x1) x [y0, y1)
  int bar_x0 = 0, bar_y0 = 0, bar_x1 = 0, bar_y1 = 0;
  int scale = 1;  // font pixels per stb_easy_font unit
};
LegendLayout legend_layout(int width, int height, const std::string& title = "");

// The label of a legend value: "%.2e" ("1.23e-03"), "0" for 0.
std::string legend_label(double v);

// Draws the legend for values lo..hi (lo <= hi) into 8-bit RGB pixels (row 0 at the top): a
// dark panel, the colour bar with a white outline, and the labels of hi (top), (lo+hi)/2 and lo
// (bottom) beside it, under a title.
void draw_legend(std::vector<uint8_t>& rgb, int width, int height, double lo, double hi, const std::string& title);

// Text in stb_easy_font's font at (x, y) (its top left), each font unit `scale` pixels, clipped
// to the image. Returns the width drawn, in pixels.
int draw_text(std::vector<uint8_t>& rgb, int width, int height, int x, int y, const std::string& text, int scale,
              const std::array<uint8_t, 3>& colour);
int text_width(const std::string& text, int scale);

}  // namespace prt_render
