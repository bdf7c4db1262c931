// The bake as a glTF 2.0 asset (prt_transport_write_gltf; docs/formats.md, "glTF output").
#pragma once

#include <string>

#include "prt.h"

namespace prt {

// The asset's bytes: a .glb when binary, else a .gltf whose buffer is a data URI. light (may be
// NULL): 3 (light_order+1)^2 coefficients rgb[3k + c], recorded in extras.prt.light.
// A texel bake (t.texel_width > 0; `image` the light map's URI, relative to the asset): the
// geometry with its UV set as TEXCOORD_<uv_set> (a vertex split where its corners' UVs
// differ), the diffuse material, and extras.prt naming the image; no _PRT_T attributes.
std::string gltf_bytes(const prt_transport& t, const prt_scene& scene, const double* light, int light_order,
                       bool binary, const std::string& image = std::string());

// Writes gltf_bytes to path by the output rule (io/file.hpp): a .glb for a path ending in .glb.
void write_gltf_file(const std::string& path, const prt_transport& t, const prt_scene& scene, const double* light,
                     int light_order, const std::string& image = std::string());

}  // namespace prt
