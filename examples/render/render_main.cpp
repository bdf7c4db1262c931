// prt-render: draws a bake headless through OSMesa (OpenGL 3.3 core) and writes PNG images or an
// animated GIF. Errors: one line on stderr, exit status 1, no output file.
#include <GL/osmesa.h>

#include <algorithm>
#include <cctype>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "bake.hpp"
#include "cli_main.hpp"  // apps/common
#include "false_colour.hpp"
#include "gl.hpp"
#include "html.hpp"
#include "image_io.hpp"
#include "options.hpp"
#include "prt.h"
#include "renderer.hpp"

using namespace prt_render;

namespace {

struct Args {
  CommonOptions common;
  std::string output;
  std::string gif;
  int frames = 0;
  double fps = 24;
  int msaa = 4;
  std::string show = "shading";
  bool exposure_given = false;
  std::string html;
  std::vector<std::string> modes;  // --mode NAME=FILE
};

// --mode NAME=FILE: the name (not empty) and the file.
std::pair<std::string, std::string> split_mode(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::runtime_error("--mode " + text + ": expected NAME=FILE (e.g. shadowed=out/shadowed/transport.txt)");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

// A --mode FILE that is a texel bake's transport_texels.exr (else transport.txt or .prtt).
bool is_exr(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".exr";
}

// The page's file name without its folder, for the page's title.
std::string base_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// --show error: each corner's colour from its vertex's error (vertex_error), viridis over
// [lo, hi], the range over the vertices drawn; as linear RGB, so that the sRGB output gives the
// map's codes back.
std::vector<float> error_colours(const Bake& bake, double* lo, double* hi) {
  *lo = INFINITY, *hi = -INFINITY;
  for (size_t i = 0; i < bake.corners; ++i) {
    const double e = bake.vertex_error[bake.row[i]];
    *lo = std::min(*lo, e), *hi = std::max(*hi, e);
  }
  std::vector<float> rgb(3 * bake.corners);
  for (size_t i = 0; i < bake.corners; ++i) {
    const double e = bake.vertex_error[bake.row[i]];
    const std::array<uint8_t, 3> c = viridis(*hi > *lo ? (e - *lo) / (*hi - *lo) : 0.5);
    for (int k = 0; k < 3; ++k) rgb[3 * i + size_t(k)] = float(srgb_decode(c[size_t(k)]));
  }
  return rgb;
}

GLProc osmesa_proc(const char* name) { return reinterpret_cast<GLProc>(OSMesaGetProcAddress(name)); }

struct OSMesa {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buffer = std::vector<unsigned char>(4);
  OSMesa() {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx) throw std::runtime_error("OSMesa could not create an OpenGL 3.3 core context");
    // Everything is drawn into framebuffer objects; the context's own buffer is a single pixel.
    if (!OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, 1, 1))
      throw std::runtime_error("OSMesaMakeCurrent failed");
    load_gl(osmesa_proc);
  }
  ~OSMesa() {
    if (ctx) OSMesaDestroyContext(ctx);
  }
};

// out.png -> out-007.png
std::string frame_name(const std::string& path, int i, int frames) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  const std::string stem = has_ext ? path.substr(0, dot) : path;
  const std::string ext = has_ext ? path.substr(dot) : ".png";
  const size_t digits = std::max<size_t>(3, std::to_string(frames - 1).size());
  std::string num = std::to_string(i);
  num.insert(0, digits - num.size(), '0');
  return stem + "-" + num + ext;
}

int run(Args& a) {
  if (a.output.empty() && a.gif.empty() && a.html.empty())
    throw std::runtime_error("nothing to write: give -o FILE.png, --gif FILE.gif and/or --html FILE.html");
  std::vector<std::pair<std::string, std::string>> modes;
  for (const std::string& m : a.modes) modes.push_back(split_mode(m));
  if (!modes.empty()) {
    if (a.html.empty()) throw std::runtime_error("--mode is for the page: give --html FILE.html too");
    if (!a.common.inputs.transport.empty() || !a.common.inputs.texels.empty())
      throw std::runtime_error("--mode replaces --transport and --texels: give the first transport as a --mode too");
    for (size_t i = 0; i < modes.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        if (modes[i].first == modes[j].first) throw std::runtime_error("--mode " + modes[i].first + " is given twice");
    // What -o and --gif draw.
    (is_exr(modes.front().second) ? a.common.inputs.texels : a.common.inputs.transport) = modes.front().second;
  }
  finish_inputs(a.common);
  default_size(a.common);
  const int w = a.common.width, h = a.common.height;
  const bool show_error = a.show == "error";
  if (show_error && !a.html.empty()) throw std::runtime_error("--show error does not apply to --html");
  if (show_error && a.common.background) throw std::runtime_error("--background does not apply to --show error");
  if (show_error && a.exposure_given) throw std::runtime_error("--exposure does not apply to --show error");
  const Bake bake = load_bake(a.common.inputs);
  if (show_error && !bake.has_error_map)
    throw std::runtime_error((bake.texels ? a.common.inputs.texels : a.common.inputs.transport) +
                             ": has no error map: bake with --error-map" +
                             (bake.texels ? " (a per-vertex .prtt; texel bakes have none)" : ""));
  const Camera camera = make_camera(a.common, bake, w, h);

  PendingFiles files;
  std::string html_summary;
  if (!a.html.empty()) {
    // The page: every mode's bake (the first is `bake`), the same camera, size and light.
    std::vector<Bake> more;
    more.reserve(modes.size());
    for (size_t i = 1; i < modes.size(); ++i) {
      BakeInputs in = a.common.inputs;
      in.transport = in.texels = "";
      (is_exr(modes[i].second) ? in.texels : in.transport) = modes[i].second;
      more.push_back(load_bake(in));
    }
    std::vector<HtmlMode> page_modes;
    const std::string& first_file = bake.texels ? a.common.inputs.texels : a.common.inputs.transport;
    page_modes.push_back({modes.empty() ? base_name(first_file) : modes.front().first, &bake});
    for (size_t i = 1; i < modes.size(); ++i) page_modes.push_back({modes[i].first, &more[i - 1]});
    HtmlOptions ho;
    ho.title = "prt: " + base_name(a.common.inputs.mesh);
    ho.width = w, ho.height = h;
    ho.exposure = a.common.exposure;
    ho.rotate = a.common.rotate;
    ho.background = a.common.background;
    ho.antialias = a.msaa > 1;
    const HtmlPage page = make_html(page_modes, camera, ho);
    files.add(a.html, page.bytes);
    // Said once the files are in place (below): the page's size and what the int16 costs.
    size_t data = page.mesh_bytes;
    for (size_t b : page.transport_bytes) data += b;
    char line[256];
    const std::string per = bake.texels ? "texel" : "vertex";
    const size_t points = bake.texels ? size_t(bake.texel_width) * size_t(bake.texel_height) : page.vertices;
    std::snprintf(line, sizeof line, "prt-render: %s: %zu %s, %zu triangles, %zu mode%s, %.2f MB (%.1f bytes per %s before base64)\n",
                  a.html.c_str(), points, bake.texels ? "texels" : "vertices", page.triangles, page_modes.size(),
                  page_modes.size() > 1 ? "s" : "", double(page.bytes.size()) / 1e6,
                  double(data) / double(std::max<size_t>(points, 1)), per.c_str());
    html_summary = line;
    for (size_t i = 0; i < page_modes.size(); ++i) {
      const HtmlQuantisation& q = page.quantisation[i];
      std::snprintf(line, sizeof line, "prt-render:   %s: int16 transport off the float sum by at most %.3g codes (mean %.3g)\n",
                    page_modes[i].name.c_str(), q.max_codes, q.mean_codes);
      html_summary += line;
    }
    if (a.output.empty() && a.gif.empty()) {
      files.commit();
      std::fputs(html_summary.c_str(), stdout);
      for (const std::string& m : bake.warnings) std::fprintf(stderr, "prt-render: warning: %s\n", m.c_str());
      return 0;
    }
  }

  OSMesa osmesa;
  Renderer renderer(bake, a.common.force_buffer);
  double lo = 0, hi = 0;
  if (show_error) renderer.set_corner_colours(error_colours(bake, &lo, &hi));
  OffscreenTarget target(w, h, a.msaa);
  DrawOptions draw;
  draw.background = a.common.background;

  const int frames = std::max(a.frames, 1);
  const double exposure = std::pow(2.0, a.common.exposure);
  std::vector<std::vector<uint8_t>> gif_frames;
  for (int i = 0; i < frames; ++i) {
    const double angle = a.common.rotate + (a.frames > 0 ? 360.0 * i / frames : 0.0);
    renderer.set_light(angle == 0 ? bake.light : rotate_light_y(bake.light, bake.light_order, angle));
    target.bind();
    renderer.draw(camera, w, h, draw);
    std::vector<uint8_t> rgb = to_srgb8(target.read(), w, h, show_error ? 1.0 : exposure);
    if (show_error) draw_legend(rgb, w, h, lo, hi, "std error");
    if (!a.output.empty())
      files.add(a.frames > 0 ? frame_name(a.output, i, frames) : a.output, encode_png(rgb, w, h));
    if (!a.gif.empty()) gif_frames.push_back(std::move(rgb));
  }
  if (!a.gif.empty()) {
    const int delay = std::max(2, int(std::lround(100.0 / a.fps)));
    files.add(a.gif, encode_gif(gif_frames, w, h, delay));
  }
  files.commit();
  std::fputs(html_summary.c_str(), stdout);
  for (const std::string& w : bake.warnings) std::fprintf(stderr, "prt-render: warning: %s\n", w.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"prt-render: draw a PRT bake (light x transport) headless through OSMesa; write PNG or GIF",
               "prt-render"};
  app.set_version_flag("--version", prt_version());
  Args a;
  add_common_options(app, a.common);
  app.add_option("-o,--output", a.output, "Output PNG (with --frames N: OUT-000.png ... OUT-(N-1).png)");
  app.add_option("--gif", a.gif, "Also (or only) write an animated GIF of the frames");
  app.add_option("--frames", a.frames, "Animation: N frames turning the environment 360 degrees about +y")
      ->check(CLI::Range(1, 100000));
  app.add_option("--fps", a.fps, "GIF frame rate (default 24)")->check(CLI::Range(1.0, 100.0));
  app.add_option("--msaa", a.msaa, "Multisample anti-aliasing samples (default 4; 1 = off)")
      ->check(CLI::Range(1, 64));
  app.add_option("--show", a.show,
                 "shading (the default: light x transport) or error: each vertex's standard error from the .prtt's "
                 "error map (prt bake --error-map), sqrt of the sum over channels and coefficients of se^2, as "
                 "viridis false colour over the range of the vertices drawn, with a legend")
      ->check(CLI::IsMember({"shading", "error"}));
  app.add_option("--html", a.html,
                 "Also (or only) write one self-contained HTML page drawing the bake with WebGL2 (no server, no "
                 "network): drag to orbit, wheel to zoom, keys or a slider to turn the environment (docs/webgl.md)")
      ->type_name("FILE.html");
  app.add_option("--mode", a.modes,
                 "With --html, instead of --transport or --texels: NAME=FILE, once per transport of the same mesh "
                 "(e.g. unshadowed, shadowed, interreflection; FILE a transport.txt, .prtt or, all of them, texel "
                 ".exr files); the page toggles between them, the first opens and is what -o and --gif draw")
      ->allow_extra_args(false)
      ->type_name("NAME=FILE");
  if (const int status = prt_apps::parse_args(app, argc, argv, "prt-render"); status >= 0) return status;
  a.exposure_given = app.count("--exposure") > 0;
  return prt_apps::run_reporting_errors("prt-render", [&] { return run(a); });
}
