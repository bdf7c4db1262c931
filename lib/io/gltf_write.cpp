// A bake inside a glTF 2.0 asset (prt_transport_write_gltf; docs/formats.md, "glTF output"): the
// scene's geometry (POSITION, NORMAL, COLOR_0 when some albedo is not grey, the triangles as
// given) with the transport as vertex attributes _PRT_T0, _PRT_T1, ... (VEC4 FLOAT: a vertex's
// row, channel 0's coefficients in index order, then channel 1's, then 2's, the last one
// zero-padded) and what they mean in the primitive's extras.prt. The model is built with
// tinygltf and serialised to memory, then written by the output rule (io/file.hpp).
#include "io/gltf_write.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <tuple>
#include <sstream>
#include <string>
#include <vector>

#include "common/asset_path.hpp"
#include "common/read_file.hpp"
#include "core/checked.hpp"
#include "core/error.hpp"
#include "io/file.hpp"
#include "mesh/gltf_access.hpp"
#include "mesh/gltf_files.hpp"
#include "scene/scene.hpp"
#include "transport/transport.hpp"

namespace prt {

namespace {

// Appends `bytes` to the buffer as a bufferView of its own (4-byte aligned), returns its index.
int add_view(tinygltf::Model& m, const void* bytes, size_t n, int target) {
  std::vector<unsigned char>& data = m.buffers[0].data;
  data.resize((data.size() + 3) & ~size_t(3), 0);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = data.size();
  v.byteLength = n;
  v.target = target;
  const auto* p = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), p, p + n);
  m.bufferViews.push_back(v);
  return int(m.bufferViews.size() - 1);
}

int add_accessor(tinygltf::Model& m, int view, int component, size_t count, int type) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = 0;
  a.componentType = component;
  a.count = count;
  a.type = type;
  m.accessors.push_back(a);
  return int(m.accessors.size() - 1);
}

// The transport's rows [first, first + count) as VEC4 attributes _PRT_T0.. of p.
// n float3 positions as a POSITION accessor, with the bounds glTF 2.0 requires (3.7.2.1).
// A glTF 2.0 model written by prt, with its one buffer.
tinygltf::Model new_model() {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = std::string("prt ") + prt_version();
  m.buffers.resize(1);
  return m;
}

int add_positions(tinygltf::Model& m, const float* pos, size_t n) {
  const int a = add_accessor(m, add_view(m, pos, 3 * n * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER),
                             TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3);
  std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < n; ++i)
    for (size_t c = 0; c < 3; ++c) lo[c] = std::min(lo[c], double(pos[3 * i + c])), hi[c] = std::max(hi[c], double(pos[3 * i + c]));
  m.accessors[size_t(a)].minValues = lo;
  m.accessors[size_t(a)].maxValues = hi;
  return a;
}

std::string serialise(tinygltf::Model& m, bool binary);

// The asset of one primitive: mesh "prt" in node "prt" of the default scene, serialised (a
// .gltf's buffer a data URI: tinygltf embeds a buffer without a uri).
std::string one_primitive(tinygltf::Model& m, tinygltf::Primitive p, bool binary) {
  tinygltf::Mesh mesh;
  mesh.name = "prt";
  mesh.primitives.push_back(std::move(p));
  m.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  node.name = "prt";
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  return serialise(m, binary);
}

void add_transport(tinygltf::Model& m, tinygltf::Primitive& p, const prt_transport& t, size_t first, size_t count) {
  const size_t row = size_t(prt_sh_count(t.order)) * size_t(t.channels), attributes = (row + 3) / 4;
  std::vector<float> column(4 * count);
  for (size_t a = 0; a < attributes; ++a) {
    for (size_t i = 0; i < count; ++i)
      for (size_t j = 0; j < 4; ++j) {
        const size_t k = 4 * a + j;
        column[4 * i + j] = k < row ? t.data[(first + i) * row + k] : 0.0f;
      }
    const int v = add_view(m, column.data(), column.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
    p.attributes["_PRT_T" + std::to_string(a)] =
        add_accessor(m, v, TINYGLTF_COMPONENT_TYPE_FLOAT, count, TINYGLTF_TYPE_VEC4);
  }
}

// The albedo as a diffuse material (glTF's default one is metallic) of primitive p, whose
// vertices are the scene's `of`: each one's own albedo, the bake's default (prt_transport's
// albedo, 1 when unset) where it has none. One colour for all: baseColorFactor; else COLOR_0
// (linear, as the glTF spec has it), which multiplies a white baseColorFactor.
void add_material(tinygltf::Model& m, tinygltf::Primitive& p, const prt_transport& t, const prt_scene& s,
                  const std::vector<uint32_t>& of) {
  const size_t n = of.size();
  float fallback[3];
  const bool unset = t.albedo[0] == 0 && t.albedo[1] == 0 && t.albedo[2] == 0;
  for (int c = 0; c < 3; ++c) fallback[c] = unset ? 1.0f : std::clamp(t.albedo[c], 0.0f, 1.0f);
  auto albedo_of = [&](size_t i) { return s.has_albedo[of[i]] ? &s.albedo[3 * size_t(of[i])] : fallback; };
  bool uniform = true;
  for (size_t i = 1; i < n && uniform; ++i) uniform = std::memcmp(albedo_of(i), albedo_of(0), 3 * sizeof(float)) == 0;
  tinygltf::Material material;
  material.name = "prt diffuse";
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 1.0;
  if (uniform) {
    const float* a = albedo_of(0);
    material.pbrMetallicRoughness.baseColorFactor = {double(a[0]), double(a[1]), double(a[2]), 1.0};
  } else {
    material.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
    std::vector<float> colour(3 * n);
    for (size_t i = 0; i < n; ++i) std::memcpy(&colour[3 * i], albedo_of(i), 3 * sizeof(float));
    const int v = add_view(m, colour.data(), colour.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
    p.attributes["COLOR_0"] = add_accessor(m, v, TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3);
  }
  m.materials.push_back(material);
  p.material = int(m.materials.size() - 1);
}

// extras.prt: what the attributes hold, which rows of the bake they are, and the light.
tinygltf::Value prt_extras(const prt_transport& t, const double* light, int light_order, size_t first, size_t count) {
  const size_t coeffs = size_t(prt_sh_count(t.order)), row = coeffs * size_t(t.channels);
  tinygltf::Value::Object prt;
  prt["version"] = tinygltf::Value(1);
  prt["order"] = tinygltf::Value(t.order);
  prt["channels"] = tinygltf::Value(t.channels);
  prt["coefficients_per_channel"] = tinygltf::Value(int(coeffs));
  prt["units"] = tinygltf::Value(std::string(t.units == PRT_UNITS_GEOMETRIC ? "geometric" : "radiance"));
  prt["type"] = tinygltf::Value(std::string(t.type_known ? transport_type_name(t.type) : "unknown"));
  prt["attribute_prefix"] = tinygltf::Value(std::string("_PRT_T"));
  prt["attributes"] = tinygltf::Value(int((row + 3) / 4));
  // Integers in the JSON where they fit tinygltf's int (a double, exact to 2^53, past it).
  auto integer = [](size_t v) {
    return v <= size_t(std::numeric_limits<int>::max()) ? tinygltf::Value(int(v)) : tinygltf::Value(double(v));
  };
  prt["first_vertex"] = integer(first);
  prt["vertex_count"] = integer(count);
  if (light) {
    tinygltf::Value::Array rgb;
    for (int k = 0; k < prt_sh_count(light_order); ++k) {
      tinygltf::Value::Array c;
      for (int ch = 0; ch < 3; ++ch) {
        const double x = light[3 * size_t(k) + size_t(ch)];
        if (!std::isfinite(x))
          fail(PRT_ERROR_INVALID_ARGUMENT, "light[" + std::to_string(3 * k + ch) + "] is not finite");
        c.emplace_back(x);
      }
      rgb.emplace_back(std::move(c));
    }
    prt["light_order"] = tinygltf::Value(light_order);
    prt["light"] = tinygltf::Value(std::move(rgb));
  }
  return tinygltf::Value(std::move(prt));
}

// A texel bake's extras.prt: the light map image beside the asset, what its channels hold, the light.
tinygltf::Value texel_extras(const prt_transport& t, const double* light, int light_order, const std::string& image) {
  tinygltf::Value::Object prt = prt_extras(t, light, light_order, 0, 0).Get<tinygltf::Value::Object>();
  for (const char* k : {"attribute_prefix", "attributes", "first_vertex", "vertex_count"}) prt.erase(k);
  tinygltf::Value::Object tx;
  tx["image"] = tinygltf::Value(image);
  tx["width"] = tinygltf::Value(int(t.texel_width));
  tx["height"] = tinygltf::Value(int(t.texel_height));
  tx["uv_set"] = tinygltf::Value(t.uv_set);
  tx["texcoord"] = tinygltf::Value(std::string("TEXCOORD_") + std::to_string(t.uv_set));
  tx["gutter"] = tinygltf::Value(t.gutter);
  prt["texels"] = tinygltf::Value(std::move(tx));
  return tinygltf::Value(std::move(prt));
}

bool ends_with(const std::string& s, const char* tail) {
  const size_t n = std::strlen(tail);
  if (s.size() < n) return false;
  for (size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != tail[i]) return false;
  return true;
}

std::string serialise(tinygltf::Model& m, bool binary) {
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  // Images keep their bytes (a bufferView) or their data URI as they are: never re-encoded.
  writer.SetImageWriter(
      [](const std::string*, const std::string*, const tinygltf::Image*, bool, std::string*, void*) { return false; },
      nullptr);
  if (!writer.WriteGltfSceneToStream(&m, out, !binary, binary))
    fail(PRT_ERROR_INTERNAL, "tinygltf could not serialise the glTF model");
  return out.str();
}

// The bake of a scene loaded from one glTF file, written into that file's own asset: its nodes,
// names, materials, UVs and images kept, each triangle primitive given the _PRT_T attributes of
// its vertices in lib/mesh/gltf.cpp's order (the default scene's nodes depth first, a node's
// triangle primitives with POSITION in order, a mesh used by two nodes there twice: each node
// after the first to use a mesh gets a copy of it). Buffers and image files are embedded: only
// those inside the asset root it was loaded with (common/asset_path.hpp), as the load read them.
std::string round_trip(const prt_transport& t, const prt_scene& s, const std::string& source,
                       const std::string& asset_root, const double* light, int light_order, bool binary,
                       const std::string& image = std::string()) {
  tinygltf::Model m;
  tinygltf::TinyGLTF reader;
  const std::string bytes = read_whole_file(source);
  const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  const AssetRoot root = prt::asset_root(source, asset_root);
  mesh_detail::GltfFiles files;
  const std::string base = mesh_detail::guard_gltf_reads(reader, files, source, mesh_detail::json_text(bytes, glb), root);
  reader.SetImageLoader(
      [](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
        return true;  // the images' bytes are kept, not decoded
      },
      nullptr);
  std::string err, warn;
  const unsigned size = unsigned(std::min<size_t>(bytes.size(), 0xffffffffu));
  const bool ok = glb ? reader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                                    size, base)
                      : reader.LoadASCIIFromString(&m, &err, &warn, bytes.data(), size, base);
  if (!ok) fail(PRT_ERROR_IO, source + ": cannot read it again to keep its scene graph: " + err);
  if (m.buffers.empty()) m.buffers.resize(1);
  for (tinygltf::Buffer& b : m.buffers) b.uri.clear();  // embedded (buffer 0: a .glb's BIN chunk)
  // Images in files become bufferViews of their bytes; data URIs stay as they are.
  for (size_t i = 0; i < m.images.size(); ++i) {
    tinygltf::Image& im = m.images[i];
    if (im.uri.empty() || is_data_uri(im.uri)) continue;
    // Checked again (guard_gltf_reads refused the asset otherwise): percent-decoded, inside the root.
    const std::string file = resolve_asset_ref(source, root, "image " + std::to_string(i) + " uri", im.uri, RefKind::uri);
    std::string bytes;
    try {
      bytes = read_whole_file(file);
    } catch (const Error&) {
      continue;  // left as a reference, relative to where the asset is written
    }
    im.bufferView = add_view(m, bytes.data(), bytes.size(), 0);
    if (im.mimeType.empty()) im.mimeType = ends_with(im.uri, ".png") ? "image/png" : "image/jpeg";
    im.uri.clear();
  }
  const int si = m.defaultScene >= 0 ? m.defaultScene : 0;
  if (m.scenes.empty() || size_t(si) >= m.scenes.size())
    fail(PRT_ERROR_BAD_INPUT, source + ": has no scene " + std::to_string(si) + " (changed since it was loaded?)");
  const std::vector<tinygltf::Mesh> original = m.meshes;
  std::vector<uint8_t> used(m.meshes.size(), 0);
  size_t row = 0;
  const size_t n = s.vertex_count();
  std::vector<int> stack(m.scenes[size_t(si)].nodes.rbegin(), m.scenes[size_t(si)].nodes.rend());
  while (!stack.empty()) {
    const int ni = stack.back();
    stack.pop_back();
    if (ni < 0 || size_t(ni) >= m.nodes.size())
      fail(PRT_ERROR_BAD_INPUT, source + ": node " + std::to_string(ni) + " does not exist");
    int mi = m.nodes[size_t(ni)].mesh;
    if (mi >= 0 && size_t(mi) < original.size()) {
      if (used[size_t(mi)]) {  // a second use: a copy of its own
        m.meshes.push_back(original[size_t(mi)]);
        mi = int(m.meshes.size() - 1);
        m.nodes[size_t(ni)].mesh = mi;
      } else {
        used[size_t(mi)] = 1;
      }
      for (tinygltf::Primitive& p : m.meshes[size_t(mi)].primitives) {
        const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
        const auto pos = p.attributes.find("POSITION");
        if (mode < TINYGLTF_MODE_TRIANGLES || mode > TINYGLTF_MODE_TRIANGLE_FAN || pos == p.attributes.end()) continue;
        const size_t count = m.accessors.at(size_t(pos->second)).count;
        if (row + count > n) {
          row += count;
          break;
        }
        if (image.empty()) add_transport(m, p, t, row, count);
        tinygltf::Value::Object extras;
        if (p.extras.IsObject()) extras = p.extras.Get<tinygltf::Value::Object>();
        extras["prt"] = image.empty() ? prt_extras(t, light, light_order, row, count) : texel_extras(t, light, light_order, image);
        p.extras = tinygltf::Value(std::move(extras));
        row += count;
      }
    }
    const std::vector<int>& children = m.nodes[size_t(ni)].children;
    for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back(*it);
  }
  if (row != n)
    fail(PRT_ERROR_BAD_INPUT, source + ": its triangle primitives have " + (row > n ? "more" : "fewer") +
                                  " vertices than the scene's " + std::to_string(n) + " (changed since it was loaded?)");
  m.asset.generator = (m.asset.generator.empty() ? std::string() : m.asset.generator + "; ") + "prt " + prt_version();
  return serialise(m, binary);
}

// A texel bake: the geometry with its UV set (a vertex split where its corners' UVs differ), the
// diffuse material, and extras.prt naming the light map image; no _PRT_T attributes.
std::string texel_gltf(const prt_transport& t, const prt_scene& s, const double* light, int light_order, bool binary,
                       const std::string& image) {
  const std::vector<float>& uv = s.corner_uv[t.uv_set];
  if (uv.empty()) fail(PRT_ERROR_INVALID_ARGUMENT, "the scene has no UV set " + std::to_string(t.uv_set));
  // One glTF vertex per (vertex, UV) pair of the corners, in order of first use.
  std::map<std::tuple<uint32_t, uint32_t, uint32_t>, uint32_t> index;
  std::vector<uint32_t> of, idx;
  std::vector<float> tex;
  for (size_t c = 0; c < s.file_corners.size(); ++c) {
    float u = uv[2 * c], v = uv[2 * c + 1];
    if (!std::isfinite(u) || !std::isfinite(v)) u = v = 0.0f;  // a mesh without the set: (0, 0)
    uint32_t bu, bv;
    std::memcpy(&bu, &u, 4), std::memcpy(&bv, &v, 4);
    const auto ins = index.emplace(std::make_tuple(s.file_corners[c], bu, bv), uint32_t(of.size()));
    if (ins.second) of.push_back(s.file_corners[c]), tex.push_back(u), tex.push_back(1.0f - v);  // glTF's v is down
    idx.push_back(ins.first->second);
  }
  const size_t n = of.size();
  tinygltf::Model m = new_model();
  tinygltf::Primitive p;
  p.mode = TINYGLTF_MODE_TRIANGLES;
  std::vector<float> pos(3 * n), nrm(3 * n);
  for (size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) pos[3 * i + size_t(a)] = s.positions[3 * size_t(of[i]) + size_t(a)],
                                nrm[3 * i + size_t(a)] = s.normals[3 * size_t(of[i]) + size_t(a)];
  p.attributes["POSITION"] = add_positions(m, pos.data(), n);
  p.attributes["NORMAL"] = add_accessor(m, add_view(m, nrm.data(), nrm.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                        TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3);
  p.attributes["TEXCOORD_" + std::to_string(t.uv_set)] =
      add_accessor(m, add_view(m, tex.data(), tex.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, n,
                   TINYGLTF_TYPE_VEC2);
  add_material(m, p, t, s, of);
  p.indices = add_accessor(m, add_view(m, idx.data(), idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, idx.size(), TINYGLTF_TYPE_SCALAR);
  tinygltf::Value::Object extras;
  extras["prt"] = texel_extras(t, light, light_order, image);
  p.extras = tinygltf::Value(std::move(extras));
  return one_primitive(m, std::move(p), binary);
}

}  // namespace

std::string gltf_bytes(const prt_transport& t, const prt_scene& s, const double* light, int light_order, bool binary,
                       const std::string& image) {
  const bool texels = t.texel_width > 0;
  if (texels && image.empty())
    fail(PRT_ERROR_INVALID_ARGUMENT, "a texel bake's glTF names its light map image (prt_transport_write_gltf_texels)");
  if (!texels && !image.empty())
    fail(PRT_ERROR_INVALID_ARGUMENT, "the transport is per vertex, not a texel bake: it has no light map image");
  if (texels && s.mesh_sources.size() == 1 && (ends_with(s.mesh_sources[0], ".gltf") || ends_with(s.mesh_sources[0], ".glb")))
    return round_trip(t, s, s.mesh_sources[0], s.mesh_asset_roots.empty() ? std::string() : s.mesh_asset_roots[0], light,
                      light_order, binary, image);
  if (texels) return texel_gltf(t, s, light, light_order, binary, image);
  const size_t n = s.vertex_count();
  if (t.vertex_count != n)
    fail(PRT_ERROR_INVALID_ARGUMENT, "the transport has " + std::to_string(t.vertex_count) +
                                         " vertices, but the scene " + std::to_string(n) +
                                         " (was it baked from this scene, all of it?)");
  if (n == 0) fail(PRT_ERROR_INVALID_ARGUMENT, "the scene has no vertices: a glTF primitive needs some");
  if (n > size_t(std::numeric_limits<uint32_t>::max()))
    fail(PRT_ERROR_INVALID_ARGUMENT, "the scene has more vertices than glTF's 32-bit indices address");
  if (s.mesh_sources.size() == 1 && (ends_with(s.mesh_sources[0], ".gltf") || ends_with(s.mesh_sources[0], ".glb")))
    return round_trip(t, s, s.mesh_sources[0], s.mesh_asset_roots.empty() ? std::string() : s.mesh_asset_roots[0],
                      light, light_order, binary);

  tinygltf::Model m = new_model();

  tinygltf::Primitive p;
  p.mode = TINYGLTF_MODE_TRIANGLES;
  p.attributes["POSITION"] = add_positions(m, s.positions.data(), n);
  {
    const int v = add_view(m, s.normals.data(), s.normals.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
    p.attributes["NORMAL"] = add_accessor(m, v, TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3);
  }
  std::vector<uint32_t> all(n);
  for (size_t i = 0; i < n; ++i) all[i] = uint32_t(i);
  add_material(m, p, t, s, all);
  add_transport(m, p, t, 0, n);
  {
    const std::vector<uint32_t>& idx = s.file_corners;
    if (idx.empty()) fail(PRT_ERROR_INVALID_ARGUMENT, "the scene has no triangles: a glTF primitive needs some");
    const int v = add_view(m, idx.data(), idx.size() * sizeof(uint32_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    p.indices = add_accessor(m, v, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, idx.size(), TINYGLTF_TYPE_SCALAR);
  }

  tinygltf::Value::Object extras;
  extras["prt"] = prt_extras(t, light, light_order, 0, n);
  p.extras = tinygltf::Value(std::move(extras));

  return one_primitive(m, std::move(p), binary);
}

void write_gltf_file(const std::string& path, const prt_transport& t, const prt_scene& s, const double* light,
                     int light_order, const std::string& image) {
  // The target's extension decides: for a temporary of an output set (TARGET.prt-tmp.PID.SEQ,
  // what prt_output_set_stage gives), its target's.
  std::string name = path;
  long pid = 0;
  if (parse_temporary_name(name.substr(name.find_last_of('/') == std::string::npos ? 0 : name.find_last_of('/') + 1), &pid))
    name = name.substr(0, name.rfind(".prt-tmp."));
  const bool binary = name.size() >= 4 && (name.compare(name.size() - 4, 4, ".glb") == 0 ||
                                           name.compare(name.size() - 4, 4, ".GLB") == 0);
  write_file(path, gltf_bytes(t, s, light, light_order, binary, image));
}

}  // namespace prt
