// prt-render --html: one self-contained HTML page (examples/render/web/viewer.html and viewer.js,
// embedded at build time) that draws bakes of one mesh with WebGL2 by the same sum L_k T_k as
// the renderers' shaders (docs/webgl.md). No OpenGL needed to write it.
#pragma once

#include <string>
#include <vector>

#include "bake.hpp"
#include "camera.hpp"

namespace prt_render {

// One transport of the page's mode toggle (the homework's unshadowed / shadowed /
// interreflection), all of the same mesh and light.
struct HtmlMode {
  std::string name;
  const Bake* bake = nullptr;
};

struct HtmlOptions {
  std::string title;
  int width = 512, height = 512;  // the canvas, in CSS pixels
  double exposure = 0;            // stops
  double rotate = 0;              // degrees about +y
  bool background = false;
  bool antialias = true;          // the WebGL context's multisampling
};

// What the quantisation of one mode's transport to int16 costs (per-coefficient steps
// max |T| / 32767): over the vertices, the colour scale * sum_k L_k T_k at the file's light and
// the page's exposure, float transport against the int16 one.
struct HtmlQuantisation {
  double max_abs = 0;    // linear radiance times 2^exposure
  double max_codes = 0;  // 8-bit sRGB codes (unrounded: 255 |srgb(a) - srgb(b)|)
  double mean_codes = 0;
};

struct HtmlPage {
  std::string bytes;  // the HTML file
  size_t vertices = 0, triangles = 0;
  size_t mesh_bytes = 0;                  // positions + indices (+ per-vertex scales), before base64
  std::vector<size_t> transport_bytes;    // per mode, before base64
  std::vector<HtmlQuantisation> quantisation;  // per mode
};

// Builds the page; throws std::runtime_error (texel bakes: not supported; modes of different
// meshes or lights).
HtmlPage make_html(const std::vector<HtmlMode>& modes, const Camera& camera, const HtmlOptions& options);

// Standard base64 (RFC 4648, with padding).
std::string base64(const void* data, size_t size);

}  // namespace prt_render
