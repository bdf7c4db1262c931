// The files tinygltf may read for a glTF asset: only its buffers' and images' URIs, each checked
// by the asset rule (common/asset_path.hpp) before tinygltf starts. tinygltf's own file
// callbacks would read any path a URI names (and, for a file not beside the asset, one of that
// name in the working directory); these read only the checked files. Shared by lib/mesh/gltf.cpp
// and lib/io/gltf_write.cpp (which reads the asset again to keep its scene graph).
#pragma once

#include <map>
#include <string>

#include <tiny_gltf.h>

#include "common/asset_path.hpp"

namespace prt::mesh_detail {

struct GltfFiles {
  std::string base;  // the folder given to tinygltf (the asset file's, as the OS sees it)
  // tinygltf's path for a URI (base + "/" + its decoding) -> the checked, canonical file.
  std::map<std::string, std::string> allowed;
};

// Checks every buffers[].uri and images[].uri of the asset's JSON (`text`: the .gltf, or a
// .glb's JSON chunk) that is not a data: URI: PRT_ERROR_BAD_INPUT naming the first one refused
// ("buffer 0 uri '../x.bin' resolves outside ..."). Then points reader's file callbacks at
// `files` (which must outlive the reading) and returns the base folder to give tinygltf.
std::string guard_gltf_reads(tinygltf::TinyGLTF& reader, GltfFiles& files, const std::string& path,
                             const std::string& text, const AssetRoot& root);

}  // namespace prt::mesh_detail
