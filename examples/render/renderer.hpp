// Drawing a bake with OpenGL 3.3 core, shared by prt-render (OSMesa) and prt-view (GLFW).
//
// One vertex per triangle corner. The vertex shader computes the colour sum_k L_k T_k per
// channel, times the corner's scale (albedo/pi for geometric transport, else 1):
//  - at order 2 as the homework does: the transport as `in mat3 aPrecomputeLT` (columns T0-2,
//    T3-5, T6-8; one mat3 per channel for 3-channel transport) and the light as
//    `uniform mat3 uPrecomputeL[3]`, one per channel; colour = sum of per-column dot products;
//  - at any other order (0..64) through buffer textures: the transport table (R32F,
//    [row][channel][k]) indexed by each corner's row, and the light (RGBA32F, one texel per
//    coefficient).
// A texel bake (Bake::texels) is drawn per fragment instead: the transport as an RGBA32F
// GL_TEXTURE_2D_ARRAY (4 coefficients a layer, bilinear, clamped to the edge) sampled at the
// corners' interpolated UVs, summed against the light's buffer texture in the fragment shader.
// The optional background evaluates the light's SH, sum_k L_k Y_k(d), for each pixel's view ray.
#pragma once

#include <vector>

#include "bake.hpp"
#include "camera.hpp"
#include "gl.hpp"

namespace prt_render {

struct DrawOptions {
  bool background = false;  // draw the SH-reconstructed environment behind the mesh
  float exposure = 1;       // linear factor applied in the shader
  bool encode_srgb = false; // the shader writes sRGB (for a window); else linear radiance
  float clear[3] = {0, 0, 0};
};

class Renderer {
 public:
  // Compiles the shaders and uploads the mesh; the context must be current. force_buffer
  // draws order 2 through the buffer textures too (to compare both paths).
  explicit Renderer(const Bake& bake, bool force_buffer = false);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  bool uses_mat3() const { return mat3_; }

  // Uploads light coefficients rgb[3k + c] of the bake's light order (already rotated).
  void set_light(const std::vector<double>& rgb);

  // From now on draws the mesh in these colours instead of its shading: linear RGB per corner
  // (3 floats each, interpolated across the triangles), unlit; the light is not used.
  void set_corner_colours(const std::vector<float>& rgb);

  // Draws into the bound framebuffer (viewport 0, 0, width, height).
  void draw(const Camera& camera, int width, int height, const DrawOptions& options);

 private:
  const Bake& bake_;
  bool mat3_ = false;
  GLuint mesh_program_ = 0, bg_program_ = 0, colour_program_ = 0;
  bool colours_ = false;  // set_corner_colours: buffers_[1] holds the colours
  GLuint vao_ = 0, empty_vao_ = 0;
  GLuint buffers_[4] = {0, 0, 0, 0};  // positions, scale, transport attributes or rows or UVs, transport table
  GLuint transport_tex_ = 0, light_tex_ = 0, light_buf_ = 0;
  GLuint texels_tex_ = 0;  // a texel bake's GL_TEXTURE_2D_ARRAY
  Vec3 centre_;
  double radius_ = 1;
};

// An offscreen framebuffer with linear float RGBA colour (multisampled when samples > 1) and a
// depth buffer; read() resolves and returns the pixels, rows top to bottom.
class OffscreenTarget {
 public:
  OffscreenTarget(int width, int height, int samples);
  ~OffscreenTarget();
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;
  void bind();
  std::vector<float> read();  // width x height x 4 floats, row 0 = top

 private:
  int width_, height_, samples_;
  GLuint fbo_ = 0, color_ = 0, depth_ = 0, resolve_fbo_ = 0, resolve_color_ = 0;
};

}  // namespace prt_render
