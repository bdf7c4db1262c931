// Mesh loading through OpenMesh 9 (OBJ, PLY, OFF, STL) and tinygltf (glTF 2.0, gltf.cpp):
// load_mesh. The vertex identity rule
// and the vertex order are in identity.cpp, OpenMesh's quirks in openmesh_import.hpp, the file
// map in internal.hpp.
//
// ERRORS: a file that cannot be opened -> PRT_ERROR_IO (strerror); an extension other than .obj
// .ply .off .stl .gltf .glb -> PRT_ERROR_UNSUPPORTED (glTF's own errors: gltf.cpp); a non-finite position (any vertex, used or not) ->
// PRT_ERROR_BAD_INPUT "<path>: vertex N has a non-finite position[ (line L)]" (N as the file
// numbers it: from 1 in OBJ, from 0 in PLY/OFF/STL); a face index out of range, a malformed OBJ
// line, no faces, or no non-degenerate triangle -> PRT_ERROR_BAD_INPUT; OpenMesh refusing the
// file -> PRT_ERROR_BAD_INPUT "<path>: cannot read mesh (OpenMesh failed)[: its message]", or
// PRT_ERROR_UNSUPPORTED when its message says "Unsupported..." (e.g. a PLY list count of type
// uint). A missing .mtl, undefined materials, faces with < 3 corners and repaired normals are
// warnings (MeshData::warnings), not errors. A glTF buffer or image URI or an OBJ mtllib that
// does not resolve inside the asset root (common/asset_path.hpp) -> PRT_ERROR_BAD_INPUT naming
// it, before anything of it is read; a given asset_root that does not exist -> PRT_ERROR_IO.
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/asset_path.hpp"
#include "common/text.hpp"
#include "core/error.hpp"
#include "mesh/internal.hpp"

namespace prt {

MeshData load_mesh(const std::string& path, const std::string& asset_root) {
  // The file first (missing -> IO), then the format.
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
    fail(PRT_ERROR_IO, path + ": cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) fail(PRT_ERROR_IO, path + ": cannot open: " + std::strerror(EISDIR));
  {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) fail(PRT_ERROR_IO, path + ": cannot open: " + std::strerror(errno));
    std::fclose(f);
  }
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  const std::string ext =
      dot == std::string::npos || (slash != std::string::npos && dot < slash)
          ? std::string()
          : to_lower(path.substr(dot));
  if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl" && ext != ".gltf" &&
      ext != ".glb")
    fail(PRT_ERROR_UNSUPPORTED, path + ": unsupported mesh format '" + ext +
                                    "' (supported: .obj .ply .off .stl .gltf .glb)");

  std::vector<std::string> warnings;
  const bool refs = ext == ".obj" || ext == ".gltf" || ext == ".glb";  // formats that name other files
  const AssetRoot root = refs ? prt::asset_root(path, asset_root) : AssetRoot();
  mesh_detail::FileMesh m = ext == ".obj"                     ? mesh_detail::load_obj(path, root, warnings)
                            : ext == ".gltf" || ext == ".glb" ? mesh_detail::load_gltf(path, root, warnings)
                                                              : mesh_detail::load_ply_off_stl(path, ext, warnings);
  return mesh_detail::build(path, m, std::move(warnings));
}

}  // namespace prt
