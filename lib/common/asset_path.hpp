// Asset references that stay home (docs/reliability.md, "Asset references"): the one rule for
// the files an asset names (a glTF's buffer and image URIs, an OBJ's mtllib). A reference is
// read only when it resolves, after percent-decoding (URIs), normalising and following
// symlinks, inside the asset root: the asset file's own folder, or a wider folder a trusted
// pipeline names (prt_mesh_load_desc.asset_root). A service baking uploaded assets would
// otherwise hand out its own files (`../../etc/passwd` as a buffer becomes positions, and
// prt_transport_write_gltf writes them back out).
#pragma once

#include <string>

namespace prt {

struct AssetRoot {
  std::string folder;  // canonical, absolute, no trailing '/' (but "/" itself)
  bool given = false;  // named by the caller (else the asset file's folder): for the message
};

// The root for the references of the asset file `asset_path`: `root` canonicalised (it must
// exist: PRT_ERROR_IO "asset_root '<root>': <strerror>"), or, root empty, the asset file's
// folder.
AssetRoot asset_root(const std::string& asset_path, const std::string& root);

enum class RefKind {
  uri,  // a glTF URI (RFC 3986 relative reference): percent-decoded; a scheme is refused
  path  // a plain file path (OBJ's mtllib): taken as written
};

// The file a reference of `asset_path` names, canonical (it need not exist), when it is inside
// `root`; else PRT_ERROR_BAD_INPUT "<asset_path>: <what> '<ref>' <why>": a scheme other than
// data: (the caller handles data: URIs before asking), an absolute path, a bad percent escape or
// one that decodes to NUL, or a result outside the root (naming it, and asset_root as the way to
// allow it). `what` names the reference ("buffer 0 uri", "line 3: mtllib").
std::string resolve_asset_ref(const std::string& asset_path, const AssetRoot& root, const std::string& what,
                              const std::string& ref, RefKind kind);

// Whether a URI is a data: URI (the scheme is case-insensitive).
bool is_data_uri(const std::string& uri);

}  // namespace prt
