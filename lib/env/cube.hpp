// Cube-map geometry (conventions §2.1): face axes per layout, texel directions and the exact
// texel solid angle.
#pragma once

#include <array>
#include <vector>

#include "prt.h"

namespace prt {

extern const char* const kFaceNames[6];  // "posx", "negx", ... in prt_face order

// Axes of `face` under `layout`: direction before normalising = X*u + Y*v + Z, returned as
// {X0, X1, X2, Y0, Y1, Y2, Z0, Z1, Z2}.
std::array<double, 9> cube_axes(prt_cube_layout layout, int face);

// The unit direction of texel (x, y) of a w x w face.
std::array<double, 3> cube_texel_direction(prt_cube_layout layout, int face, int x, int y, int w);

// The exact solid angle of every texel of a w x w face (the same table for all six faces),
// computed in double: row-major, w*w values, summing to 4 pi / 6.
std::vector<double> cube_solid_angles(int w);

// The solid angle of each row of a W x H lat-long image (conventions §2.2).
std::vector<double> latlong_row_solid_angles(int width, int height);

}  // namespace prt
