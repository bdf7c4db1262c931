// A glTF baseColorTexture kept in the scene (docs/conventions.md section 6): decoded to linear
// RGB once, sampled where a texel bake's points are.
#pragma once

#include <cstdint>
#include <vector>

namespace prt {

struct AlbedoTexture {
  int width = 0, height = 0;
  std::vector<float> rgb;  // linear RGB, 3 per texel, row 0 the image's top (glTF's v = 0)
  int wrap_s = 10497, wrap_t = 10497;  // glTF's wrap modes: REPEAT 10497, CLAMP_TO_EDGE 33071, MIRRORED_REPEAT 33648
  bool nearest = false;                // the sampler's magFilter is NEAREST (else bilinear)
  // Linear RGB at glTF's (u, v) (v = 0 the top row): bilinear (or nearest), with the wrap modes,
  // no mipmaps; as the glTF loader samples it at vertices (lib/mesh/gltf_access.cpp), bit for bit.
  void sample(double u, double v, double* out) const;
};

// The texture wrap of texel index i into [0, size) (glTF's modes as above).
long long wrap_texel(long long i, long long size, int mode);

}  // namespace prt
