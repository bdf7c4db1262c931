// glTF 2.0 (.gltf with external or data-URI buffers, .glb) through tinygltf: the triangles of
// every mesh primitive of the default scene (scene 0 when the file names none), in world space,
// as a FileMesh.
//
// WHAT IS READ. The scene's nodes depth first, each node before its children, in the order the
// scene and the nodes list them; a node's mesh gives its primitives in order, and each primitive
// gives its own file vertices (the POSITION accessor's elements, in order) after those of the
// primitives before it. A mesh used by two nodes is there twice. Modes TRIANGLES, TRIANGLE_STRIP
// and TRIANGLE_FAN give triangles as the spec (3.7.2.1) numbers them: strip triangle i is
// (v_i, v_{i+1+i%2}, v_{i+2-i%2}), fan triangle i is (v_{i+1}, v_{i+2}, v_0); POINTS and LINES*
// primitives are skipped with a warning. Indexed and non-indexed primitives, float and
// normalised/integer attributes (KHR_mesh_quantization), sparse accessors.
//
// TRANSFORMS. Positions by the node's world matrix; normals by its inverse transpose
// (renormalised); a world matrix with a negative determinant (a mirror) reverses each triangle's
// winding (corners 1 and 2 swapped), so the triangles still face the way the normals do.
//
// NORMALS. A primitive without NORMAL gets the area-weighted normals the OBJ path computes for
// a mesh without normals (identity.cpp), with a warning. The spec asks for flat normals there;
// for a non-indexed primitive (every triangle its own three vertices) the two are the same.
//
// ALBEDO (spec 3.9.2, linear RGB): baseColorFactor x baseColorTexture x COLOR_0, each 1 where
// absent. The texture is sampled at the vertex's TEXCOORD_<texCoord>, sRGB-decoded (the spec's
// transfer function), bilinearly (nearest when the sampler's magFilter is NEAREST; no mipmaps: a
// per-vertex value), with the sampler's wrap modes; its alpha is not used. A primitive with no
// material gets the spec's default material (albedo 1). The mesh has albedo when any triangle
// primitive has a material or COLOR_0; clamped to [0, 1].
//
// FILES. Only the buffer and image URIs that resolve inside the asset root (the file's folder,
// or prt_mesh_load_desc.asset_root) are read, checked before tinygltf starts (gltf_files.hpp);
// a URI refused there is PRT_ERROR_BAD_INPUT "<path>: buffer B uri '<uri>' <why>" (or image I).
//
// ERRORS (PRT_ERROR_BAD_INPUT unless said, each starting with the path): tinygltf refusing the
// file (its message: bad JSON, a buffer URI that does not resolve, a bad GLB chunk); a bad
// bufferView or buffer index, an accessor reaching past its bufferView or a bufferView past its
// buffer, a wrong accessor type or component type, an index out of range, a non-finite
// position or sparse index out of range, naming "mesh M primitive P: accessor A (ROLE)"; a
// baseColorTexture whose image could not be loaded, naming the image and its URI; an extension
// in extensionsRequired other than KHR_mesh_quantization -> PRT_ERROR_UNSUPPORTED naming it
// (EXT_meshopt_compression, KHR_draco_mesh_compression: compressed buffers that tinygltf
// cannot decode); no scene, or no triangle primitive in it.
#include <algorithm>
#include <array>
#include <map>
#include <cmath>
#include <cstring>

#include <tiny_gltf.h>

#include "common/read_file.hpp"
#include "core/error.hpp"
#include "mesh/gltf_access.hpp"
#include "mesh/gltf_files.hpp"
#include "mesh/internal.hpp"

namespace prt::mesh_detail {
namespace {

using Mat4 = std::array<double, 16>;  // column-major, as glTF writes it

Mat4 identity4() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[size_t(k * 4 + row)] * b[size_t(c * 4 + k)];
      r[size_t(c * 4 + row)] = s;
    }
  return r;
}

// The node's local matrix: `matrix`, else T * R * S (spec 3.5.3).
Mat4 local_matrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    Mat4 m;
    std::copy(n.matrix.begin(), n.matrix.end(), m.begin());
    return m;
  }
  double t[3] = {0, 0, 0}, s[3] = {1, 1, 1}, q[4] = {0, 0, 0, 1};
  if (n.translation.size() == 3) std::copy(n.translation.begin(), n.translation.end(), t);
  if (n.scale.size() == 3) std::copy(n.scale.begin(), n.scale.end(), s);
  if (n.rotation.size() == 4) std::copy(n.rotation.begin(), n.rotation.end(), q);
  // The rotation quaternion (x, y, z, w), normalised (writers round it).
  const double ql = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (ql > 0)
    for (double& x : q) x /= ql;
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w),
                       2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                       2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)};
  Mat4 m{};
  for (int c = 0; c < 3; ++c)
    for (int row = 0; row < 3; ++row) m[size_t(c * 4 + row)] = r[c * 3 + row] * s[c];
  m[12] = t[0];
  m[13] = t[1];
  m[14] = t[2];
  m[15] = 1;
  return m;
}

// The file's triangles, read through the checked accessors and textures of Access
// (gltf_access.hpp).
struct Loader : Access {
  FileMesh m;
  bool any_normals = false, any_albedo = false;
  size_t primitives_without_normals = 0;

  // ----------------------------------------------------------------------------------------
  // Primitives.

  void primitive(const tinygltf::Primitive& prim, int mesh, size_t pi, const Mat4& world) {
    const std::string where = "mesh " + std::to_string(mesh) + " primitive " + std::to_string(pi);
    static const char* const kModes[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
    if (prim.mode >= 0 && prim.mode <= 3) {
      warnings.push_back(where + ": mode " + kModes[prim.mode] +
                         " has no triangles: skipped");
      return;
    }
    if (prim.mode < 4 || prim.mode > 6) bad(where + ": mode " + std::to_string(prim.mode) + " is not a glTF mode");
    auto attr = [&](const char* name) {
      auto it = prim.attributes.find(name);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    const int pos_acc = attr("POSITION");
    if (pos_acc < 0) {
      warnings.push_back(where + ": no POSITION attribute: skipped");
      return;
    }
    // KHR_mesh_quantization's types for each attribute, and the core spec's (float).
    auto any_int = [](int ct, bool) {
      return ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT && ct != TINYGLTF_COMPONENT_TYPE_INT &&
             ct != TINYGLTF_COMPONENT_TYPE_DOUBLE;
    };
    auto signed_norm = [](int ct, bool norm) {
      return ct == TINYGLTF_COMPONENT_TYPE_FLOAT ||
             (norm && (ct == TINYGLTF_COMPONENT_TYPE_BYTE || ct == TINYGLTF_COMPONENT_TYPE_SHORT));
    };
    auto unsigned_norm = [](int ct, bool norm) {
      return ct == TINYGLTF_COMPONENT_TYPE_FLOAT ||
             (norm && (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                       ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT));
    };
    size_t nv = 0;
    const std::vector<double> pos = read(pos_acc, where, "POSITION", TINYGLTF_TYPE_VEC3, any_int, &nv);
    for (size_t i = 0; i < 3 * nv; ++i)
      if (!std::isfinite(pos[i]))
        bad(where + ": accessor " + std::to_string(pos_acc) + " (POSITION) element " +
            std::to_string(i / 3) + " is not finite");
    const size_t base = m.points.size() / 3;
    if (nv > size_t(std::numeric_limits<uint32_t>::max()) - base)
      fail(PRT_ERROR_OVERFLOW, path + ": too many vertices");

    // Corners (indices into this primitive's vertices) of the primitive's triangles.
    std::vector<uint32_t> list;
    size_t n_idx = nv;
    std::vector<double> idx;
    const int idx_acc = prim.indices;
    if (idx_acc >= 0) {
      auto index_type = [](int ct, bool norm) {
        return !norm && (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                         ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                         ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
      };
      idx = read(idx_acc, where, "indices", TINYGLTF_TYPE_SCALAR, index_type, &n_idx);
      for (size_t k = 0; k < n_idx; ++k)
        if (!(idx[k] < double(nv)))
          bad(where + ": accessor " + std::to_string(idx_acc) + " (indices) element " +
              std::to_string(k) + " is vertex " + std::to_string((unsigned long long)idx[k]) +
              ", but POSITION has " + std::to_string(nv) + " vertices");
    }
    auto vtx = [&](size_t k) { return idx_acc >= 0 ? uint32_t(idx[k]) : uint32_t(k); };
    size_t n_tri = 0;
    if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
      n_tri = n_idx / 3;
      if (n_idx % 3)
        warnings.push_back(where + ": " + std::to_string(n_idx) +
                           " vertices are not a multiple of 3: the last " +
                           std::to_string(n_idx % 3) + " ignored");
      for (size_t k = 0; k < 3 * n_tri; ++k) list.push_back(vtx(k));
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      n_tri = n_idx >= 3 ? n_idx - 2 : 0;
      for (size_t i = 0; i < n_tri; ++i) {
        list.push_back(vtx(i));
        list.push_back(vtx(i + 1 + i % 2));
        list.push_back(vtx(i + 2 - i % 2));
      }
    } else {
      n_tri = n_idx >= 3 ? n_idx - 2 : 0;
      for (size_t i = 0; i < n_tri; ++i) {
        list.push_back(vtx(i + 1));
        list.push_back(vtx(i + 2));
        list.push_back(vtx(0));
      }
    }
    if (n_tri == 0) {
      warnings.push_back(where + ": fewer than 3 vertices: no triangle");
    }
    if (m.corner_vertex.size() + list.size() > std::numeric_limits<uint32_t>::max())
      fail(PRT_ERROR_OVERFLOW, path + ": too many face corners");

    // World transform; the normal matrix is the cofactor matrix (det * inverse transpose),
    // signed by det, so that a singular matrix still gives a direction where it can.
    const double* w = world.data();
    const double a00 = w[0], a01 = w[4], a02 = w[8], a10 = w[1], a11 = w[5], a12 = w[9],
                 a20 = w[2], a21 = w[6], a22 = w[10];
    const double cof[9] = {a11 * a22 - a12 * a21, a12 * a20 - a10 * a22, a10 * a21 - a11 * a20,
                           a02 * a21 - a01 * a22, a00 * a22 - a02 * a20, a01 * a20 - a00 * a21,
                           a01 * a12 - a02 * a11, a02 * a10 - a00 * a12, a00 * a11 - a01 * a10};
    const double det = a00 * cof[0] + a01 * cof[1] + a02 * cof[2];
    const double sign = det < 0 ? -1.0 : 1.0;
    for (size_t i = 0; i < nv; ++i) {
      const double* p = &pos[3 * i];
      for (int r = 0; r < 3; ++r) {
        const double v = w[r] * p[0] + w[4 + r] * p[1] + w[8 + r] * p[2] + w[12 + r];
        if (!std::isfinite(float(v)))
          bad(where + ": accessor " + std::to_string(pos_acc) + " (POSITION) element " +
              std::to_string(i) + " is not finite in world space (node transform)");
        m.points.push_back(float(v));
      }
    }

    // Normals.
    std::vector<float> nrm;
    const int n_acc = attr("NORMAL");
    if (n_acc >= 0) {
      size_t n = 0;
      const std::vector<double> src = read(n_acc, where, "NORMAL", TINYGLTF_TYPE_VEC3, signed_norm, &n);
      if (n != nv)
        bad(where + ": accessor " + std::to_string(n_acc) + " (NORMAL) has " +
            std::to_string(n) + " elements, POSITION " + std::to_string(nv));
      nrm.resize(3 * nv);
      for (size_t i = 0; i < nv; ++i) {
        const double* s = &src[3 * i];
        double t[3];
        // Row r of the cofactor matrix (stored by rows above) dotted with n.
        for (int r = 0; r < 3; ++r)
          t[r] = sign * (cof[3 * r] * s[0] + cof[3 * r + 1] * s[1] + cof[3 * r + 2] * s[2]);
        if (!unit(t, &nrm[3 * i])) nrm[3 * i] = nrm[3 * i + 1] = nrm[3 * i + 2] = 0.0f;
      }
      any_normals = true;
    } else {
      ++primitives_without_normals;
      if (n_tri)
        warnings.push_back(where + ": no NORMAL attribute: area-weighted vertex normals computed");
    }

    // TEXCOORD_0 and _1 for texel bakes, v flipped to OBJ's (v up; docs/conventions.md §6).
    // Read once: the baseColorTexture below samples at them too (glTF's v, as read).
    std::vector<float> uvs[2];
    std::vector<double> uv_read[2];
    for (int set = 0; set < 2; ++set) {
      const std::string name = "TEXCOORD_" + std::to_string(set);
      const int uv_acc = attr(name.c_str());
      if (uv_acc < 0) continue;
      size_t n = 0;
      uv_read[set] = read(uv_acc, where, name.c_str(), TINYGLTF_TYPE_VEC2, any_int, &n);
      const std::vector<double>& uv = uv_read[set];
      if (n != nv)
        bad(where + ": accessor " + std::to_string(uv_acc) + " (" + name + ") has " + std::to_string(n) +
            " elements, POSITION " + std::to_string(nv));
      uvs[set].resize(2 * nv);
      for (size_t i = 0; i < nv; ++i) {
        if (!std::isfinite(uv[2 * i]) || !std::isfinite(uv[2 * i + 1]))
          bad(where + ": accessor " + std::to_string(uv_acc) + " (" + name + ") element " +
              std::to_string(i) + " is not finite");
        uvs[set][2 * i] = float(uv[2 * i]);
        uvs[set][2 * i + 1] = float(1.0 - uv[2 * i + 1]);
      }
      any_uv[set] = true;
    }

    // Albedo: factor x texture x COLOR_0.
    std::vector<float> alb;
    const int c_acc = attr("COLOR_0");
    const int mat = prim.material;
    if (mat >= 0 && size_t(mat) >= model.materials.size())
      bad(where + ": material " + std::to_string(mat) + " does not exist");
    int32_t tex_id = -1;  // the scene's texture of this primitive's baseColorTexture; per vertex
    std::vector<float> tex_uv;  // its UV (glTF's),
    std::vector<double> plain;  // and the albedo without it
    if (mat >= 0 || c_acc >= 0) {
      alb.assign(3 * nv, 1.0f);
      std::vector<double> rgb(3 * nv, 1.0);
      if (mat >= 0) {
        const std::vector<double>& f = model.materials[size_t(mat)].pbrMetallicRoughness.baseColorFactor;
        for (size_t i = 0; i < nv; ++i)
          for (int k = 0; k < 3; ++k) rgb[3 * i + size_t(k)] = f.size() == 4 ? f[size_t(k)] : 1.0;
        Texture tex;
        if (base_color_texture(where, mat, tex)) {
          const int set = model.materials[size_t(mat)].pbrMetallicRoughness.baseColorTexture.texCoord;
          const std::string name = "TEXCOORD_" + std::to_string(set);
          const int uv_acc = attr(name.c_str());
          if (uv_acc < 0) {
            warnings.push_back(where + ": material " + std::to_string(mat) +
                               "'s baseColorTexture uses " + name +
                               ", which the primitive does not have: texture not used");
          } else {
            size_t n = nv;
            std::vector<double> other;  // a set the loop above does not read
            if (set >= 2) other = read(uv_acc, where, name.c_str(), TINYGLTF_TYPE_VEC2, any_int, &n);
            const std::vector<double>& uv = set < 2 ? uv_read[set] : other;
            if (n != nv)
              bad(where + ": accessor " + std::to_string(uv_acc) + " (" + name + ") has " +
                  std::to_string(n) + " elements, POSITION " + std::to_string(nv));
            plain = rgb;  // the factor: COLOR_0 below multiplies both
            tex_uv.resize(2 * nv);
            const std::vector<double> mean = area_average(tex, uv, &m.points[3 * base], nv, list);  // NaN: on no triangle
            for (size_t i = 0; i < nv; ++i) {
              double t[3] = {mean[3 * i], mean[3 * i + 1], mean[3 * i + 2]};
              if (std::isnan(t[0])) sample(tex, uv[2 * i], uv[2 * i + 1], t);
              for (int k = 0; k < 3; ++k) rgb[3 * i + size_t(k)] *= t[k];
              tex_uv[2 * i] = float(uv[2 * i]), tex_uv[2 * i + 1] = float(uv[2 * i + 1]);
            }
            const auto known = texture_of_material.emplace(mat, int32_t(m.textures.size()));
            if (known.second) m.textures.push_back(decode(tex));
            tex_id = known.first->second;
          }
        }
      }
      if (c_acc >= 0) {
        const tinygltf::Accessor& ca = c_acc < int(model.accessors.size()) ? model.accessors[size_t(c_acc)]
                                                                         : tinygltf::Accessor();
        const int type = ca.type == TINYGLTF_TYPE_VEC4 ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3;
        const size_t nc = type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
        size_t n = 0;
        const std::vector<double> c = read(c_acc, where, "COLOR_0", type, unsigned_norm, &n);
        if (n != nv)
          bad(where + ": accessor " + std::to_string(c_acc) + " (COLOR_0) has " +
              std::to_string(n) + " elements, POSITION " + std::to_string(nv));
        for (size_t i = 0; i < nv; ++i)
          for (size_t k = 0; k < 3; ++k) {
            rgb[3 * i + k] *= c[nc * i + k];
            if (!plain.empty()) plain[3 * i + k] *= c[nc * i + k];
          }
      }
      for (size_t i = 0; i < 3 * nv; ++i)
        alb[i] = std::isfinite(rgb[i]) ? float(std::min(1.0, std::max(0.0, rgb[i]))) : 1.0f;
      any_albedo = true;
    }
    std::vector<float> plain_albedo(plain.size());
    for (size_t i = 0; i < plain.size(); ++i)
      plain_albedo[i] = std::isfinite(plain[i]) ? float(std::min(1.0, std::max(0.0, plain[i]))) : 1.0f;

    // Faces, one per triangle; a mirror reverses the winding.
    for (size_t t = 0; t < n_tri; ++t) {
      const uint32_t c[3] = {list[3 * t], det < 0 ? list[3 * t + 2] : list[3 * t + 1],
                             det < 0 ? list[3 * t + 1] : list[3 * t + 2]};
      for (uint32_t v : c) {
        m.corner_vertex.push_back(uint32_t(base) + v);
        corner_nrm.push_back(nrm.empty() ? nullptr : &nrm[3 * size_t(v)]);
        corner_alb.push_back(alb.empty() ? nullptr : &alb[3 * size_t(v)]);
        for (int set = 0; set < 2; ++set) corner_uv[set].push_back(uvs[set].empty() ? nullptr : &uvs[set][2 * size_t(v)]);
        corner_tex.push_back(tex_id);
        corner_tex_uv.push_back(tex_id >= 0 ? &tex_uv[2 * size_t(v)] : nullptr);
        corner_base.push_back(tex_id >= 0 ? &plain_albedo[3 * size_t(v)] : nullptr);
      }
      m.face_start.push_back(uint32_t(m.corner_vertex.size()));
    }
    // The vertices' own normal and albedo, for those on no triangle (identity.cpp).
    for (size_t i = 0; i < nv; ++i) {
      vertex_nrm.push_back(nrm.empty() ? nullptr : &nrm[3 * i]);
      vertex_alb.push_back(alb.empty() ? nullptr : &alb[3 * i]);
    }
    if (n_tri) ++triangle_primitives;
    kept_normals.push_back(std::move(nrm));
    kept_albedo.push_back(std::move(alb));
    for (auto& uv : uvs) kept_uv.push_back(std::move(uv));
    kept_uv.push_back(std::move(tex_uv));
    kept_albedo.push_back(std::move(plain_albedo));
  }

  // Per corner and per vertex, pointers into the primitives' arrays until the FileMesh is
  // filled (whether any primitive has normals or albedo is known only at the end). The arrays
  // are moved into kept_*, which keeps their storage where the pointers point.
  std::vector<const float*> corner_nrm, corner_alb, vertex_nrm, vertex_alb;
  std::vector<std::vector<float>> kept_normals, kept_albedo, kept_uv;
  std::vector<const float*> corner_uv[2];
  bool any_uv[2] = {false, false};
  // The baseColorTextures, per corner (-1 and null: none), decoded once per material.
  std::vector<int32_t> corner_tex;
  std::vector<const float*> corner_tex_uv, corner_base;
  std::map<int, int32_t> texture_of_material;
  size_t triangle_primitives = 0;

  void node(int index, const Mat4& parent, std::vector<uint8_t>& visited, size_t depth) {
    if (index < 0 || size_t(index) >= model.nodes.size())
      bad("node " + std::to_string(index) + " does not exist (the file has " +
          std::to_string(model.nodes.size()) + " nodes)");
    // glTF's node hierarchy is a set of disjoint trees: a node reached twice is a cycle or a
    // shared child, both invalid (and a cycle would never end).
    if (visited[size_t(index)])
      bad("node " + std::to_string(index) + " is reached twice (the node hierarchy is not a tree)");
    visited[size_t(index)] = 1;
    if (depth > 1000) bad("node " + std::to_string(index) + " is more than 1000 levels deep");
    const tinygltf::Node& n = model.nodes[size_t(index)];
    const Mat4 world = mul(parent, local_matrix(n));
    if (n.mesh >= 0) {
      if (size_t(n.mesh) >= model.meshes.size())
        bad("node " + std::to_string(index) + " refers to mesh " + std::to_string(n.mesh) +
            ", which does not exist");
      const tinygltf::Mesh& mesh = model.meshes[size_t(n.mesh)];
      for (size_t p = 0; p < mesh.primitives.size(); ++p) primitive(mesh.primitives[p], n.mesh, p, world);
    }
    for (int c : n.children) node(c, world, visited, depth + 1);
  }

  void run() {
    m.vertex_base = 0;
    m.face_start.assign(1, 0);
    if (model.scenes.empty()) bad("the file has no scene");
    const int si = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (size_t(si) >= model.scenes.size())
      bad("default scene " + std::to_string(si) + " does not exist");
    std::vector<uint8_t> visited(model.nodes.size(), 0);
    for (int n : model.scenes[size_t(si)].nodes) node(n, identity4(), visited, 0);
    if (triangle_primitives == 0)
      bad("scene " + std::to_string(si) + " has no triangles (no mesh primitive of mode "
          "TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN with 3 or more vertices)");
    const size_t nc = m.corner_vertex.size(), nv = m.points.size() / 3;
    if (any_normals) {
      m.corner_normal.assign(3 * nc, 0.0f);
      m.corner_has_normal.assign(nc, 0);
      m.vertex_normal.assign(3 * nv, 0.0f);
      m.vertex_has_normal.assign(nv, 0);
      for (size_t c = 0; c < nc; ++c)
        if (corner_nrm[c]) {
          std::copy(corner_nrm[c], corner_nrm[c] + 3, &m.corner_normal[3 * c]);
          m.corner_has_normal[c] = 1;
        }
      for (size_t v = 0; v < nv; ++v)
        if (vertex_nrm[v]) {
          std::copy(vertex_nrm[v], vertex_nrm[v] + 3, &m.vertex_normal[3 * v]);
          m.vertex_has_normal[v] = 1;
        }
    }
    for (int set = 0; set < 2; ++set) {
      if (!any_uv[set]) continue;
      m.corner_uv[set].assign(2 * nc, std::numeric_limits<float>::quiet_NaN());
      for (size_t c = 0; c < nc; ++c)
        if (corner_uv[set][c]) std::copy(corner_uv[set][c], corner_uv[set][c] + 2, &m.corner_uv[set][2 * c]);
    }
    if (!m.textures.empty()) {
      m.corner_texture = corner_tex;
      m.corner_texture_uv.assign(2 * nc, 0.0f), m.corner_base_albedo.assign(3 * nc, 1.0f);
      for (size_t c = 0; c < nc; ++c)
        if (corner_tex[c] >= 0)
          std::copy(corner_tex_uv[c], corner_tex_uv[c] + 2, &m.corner_texture_uv[2 * c]),
              std::copy(corner_base[c], corner_base[c] + 3, &m.corner_base_albedo[3 * c]);
    }
    if (any_albedo) {
      // Primitives without material or COLOR_0 have the default material's albedo, 1.
      m.corner_albedo.assign(3 * nc, 1.0f);
      m.corner_has_albedo.assign(nc, 1);
      m.vertex_albedo.assign(3 * nv, 1.0f);
      m.vertex_has_albedo.assign(nv, 1);
      for (size_t c = 0; c < nc; ++c)
        if (corner_alb[c]) std::copy(corner_alb[c], corner_alb[c] + 3, &m.corner_albedo[3 * c]);
      for (size_t v = 0; v < nv; ++v)
        if (vertex_alb[v]) std::copy(vertex_alb[v], vertex_alb[v] + 3, &m.vertex_albedo[3 * v]);
    }
  }
};

}  // namespace

FileMesh load_gltf(const std::string& path, const AssetRoot& root, std::vector<std::string>& warnings) {
  const std::string bytes = read_whole_file(path);
  const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  const std::string text = json_text(bytes, glb);
  check_required_extensions(path, text);

  tinygltf::Model model;
  tinygltf::TinyGLTF reader;
  GltfFiles files;
  const std::string dir = guard_gltf_reads(reader, files, path, text, root);
  std::string err, warn;
  bool ok = false;
  try {
    ok = glb ? reader.LoadBinaryFromMemory(&model, &err, &warn,
                                           reinterpret_cast<const unsigned char*>(bytes.data()),
                                           unsigned(std::min<size_t>(bytes.size(), 0xffffffffu)), dir)
             : reader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                          unsigned(std::min<size_t>(bytes.size(), 0xffffffffu)), dir);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    // nlohmann's type errors on a value of the wrong JSON type, e.g.
    err = e.what();
  }
  while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
  if (!ok)
    fail(PRT_ERROR_BAD_INPUT, path + ": cannot read glTF" + (err.empty() ? "" : ": " + err));
  Loader l{{path, model, warnings}};
  l.run();
  return std::move(l.m);
}

}  // namespace prt::mesh_detail
