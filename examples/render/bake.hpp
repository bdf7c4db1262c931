// Reading a bake for drawing: the mesh (through prt's C API), the light (light.txt) and the
// transport (the homework's transport.txt or prt's binary .prtt, per vertex; or a texel bake's
// transport_texels.exr, per texel of the mesh's UV atlas), flattened to one vertex per triangle
// corner, as the homework's THREE.OBJLoader geometry is.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "camera.hpp"

namespace prt_render {

struct BakeInputs {
  std::string mesh;
  std::string light;
  std::string transport;  // transport.txt, or a .prtt file (recognised by its magic)
  std::string texels;     // or a texel bake's transport_texels.exr (prt bake --texels)
  // Albedo for geometric transport (transport.txt, or a .prtt with units = 1) where the mesh
  // gives its vertex none: colour = albedo/pi * sum L T. 1 is the homework's choice.
  float albedo[3] = {1, 1, 1};
  std::string device;  // OpenCL device of the context that loads the mesh ("" = default)
};

struct Bake {
  int order = 0;        // the SH order drawn: min(transport order, light order)
  int transport_order = 0;
  int light_order = 0;
  int channels = 1;     // transport channels, 1 or 3
  size_t corners = 0;   // 3 per triangle, in the mesh file's face order
  std::vector<float> positions;    // corners x 3
  std::vector<float> scale;        // corners x 3: colour = scale * sum_k L_k T_k per channel
  std::vector<uint32_t> row;       // corners: the transport row of each corner
  size_t rows = 0;
  std::vector<float> transport;    // rows x channels x (order+1)^2, [row][channel][k]
  std::vector<double> light;       // 3 (light_order+1)^2, rgb[3k + c] (the file's, unrotated)
  Vec3 lo, hi;                     // bounding box of the positions
  bool geometric = false;          // the transport needed albedo/pi
  // The .prtt's error map (docs/formats.md), per transport row: sqrt of the sum over channels and
  // all (transport_order+1)^2 coefficients of the standard error squared, in the file's units
  // (absolute, not relative to the transport). Empty without an error map (has_error_map false).
  bool has_error_map = false;
  std::vector<double> vertex_error;

  // A texel bake (BakeInputs.texels): the transport is a texture over the mesh's UV set uv_set,
  // sampled per fragment, instead of rows per vertex (row and transport are then empty, rows is
  // texel_width x texel_height). The table is what the GL_TEXTURE_2D_ARRAY gets: per channel,
  // texel_layers RGBA layers holding coefficients 4j..4j+3 (zero past the last), each layer's
  // rows bottom to top (row 0 is v = 0: OpenGL's t = 0, the EXR's last row), so the shaders
  // sample at the UV itself.
  bool texels = false;
  int uv_set = 0;
  int texel_width = 0, texel_height = 0;
  int texel_layers = 0;            // ceil((order+1)^2 / 4)
  std::vector<float> texel_table;  // [channel][layer][row from the bottom][x][4]
  std::vector<float> uv;           // corners x 2: each corner's UV (v up); 0 where it has none
  std::vector<std::string> warnings;  // what the loading let through (drawn anyway), one line each
};

// Loads and validates everything; throws std::runtime_error with a one-line message naming the
// file and what is wrong (a wrong corner count, vertex count, malformed line, ...).
Bake load_bake(const BakeInputs& in);

// The per-corner colour sum_k L_k T_k (times scale) of the bake for light rgb[3k + c] of order
// >= bake.order, in double: the CPU reference of what the vertex shader computes.
void corner_colour(const Bake& bake, const std::vector<double>& light, size_t corner, double out[3]);

// The texel bake's sum_k L_k T_k(u, v) per channel (not times scale: radiance units need none;
// for geometric ones multiply by the interpolated scale), T bilinearly sampled as the GPU's
// GL_LINEAR with clamp to edge does (texel x's centre at u = (x + 0.5) / width, the rows from
// v = 0 up), in double: the CPU reference of what the texel fragment shader computes.
void texel_colour(const Bake& bake, const std::vector<double>& light, double u, double v, double out[3]);

// Rotates light coefficients (rgb[3k + c]) of `order` by `degrees` about +y (world up).
std::vector<double> rotate_light_y(const std::vector<double>& rgb, int order, double degrees);

// Radiance of the light in direction d: sum_k L_k Y_k(d), per channel (CPU reference of the
// background shader).
void light_radiance(const std::vector<double>& rgb, int order, Vec3 d, double out[3]);

}  // namespace prt_render
