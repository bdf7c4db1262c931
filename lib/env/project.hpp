// Environment projection onto SH (conventions §2): the texel tables here, the sums on a compute
// engine (compute::Engine::project_cube / project_latlong).
#pragma once

#include <string>
#include <vector>

#include "compute/engine.hpp"
#include "image/image.hpp"
#include "core/warning.hpp"
#include "prt.h"

namespace prt {

struct ProjectOptions {
  int order = 2;
  prt_cube_layout layout = PRT_LAYOUT_GL;
  prt_precision precision = PRT_PRECISION_FLOAT;
  // The band window applied after the sums (sh/window.hpp); none leaves them as they are and
  // warns (into `warnings`) when the light rings below -1% of its maximum.
  prt_window window = PRT_WINDOW_NONE;
  double window_width = 0;
  // Where what is suspicious but not wrong goes (a lat-long image that is not 2:1); may be NULL.
  std::vector<Warning>* warnings = nullptr;
};

// The warning for a lat-long image of width x height that is not twice as wide as high, or "".
std::string latlong_aspect_warning(const std::string& name, int width, int height);

// 3*(order+1)^2 coefficients, out[3k + c]. Faces are indexed by prt_face; `names` name each
// face in errors (file paths, or "face posx").
std::vector<double> project_cube(const compute::Engine& engine, const Image faces[6],
                                 const std::string names[6], const ProjectOptions& opt);
std::vector<double> project_latlong(const compute::Engine& engine, const Image& image,
                                    const ProjectOptions& opt);

// A cube-map folder (six posx..negz images) or one lat-long image file.
std::vector<double> project_file(const compute::Engine& engine, const std::string& path,
                                 prt_ldr_decode ldr, const ProjectOptions& opt);

}  // namespace prt
