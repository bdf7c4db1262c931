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
#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "common/read_file.hpp"
#include "core/error.hpp"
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

struct Loader {
  const std::string& path;
  const tinygltf::Model& model;
  std::vector<std::string>& warnings;
  FileMesh m;
  bool any_normals = false, any_albedo = false;
  size_t primitives_without_normals = 0;

  [[noreturn]] void bad(const std::string& what) const {
    fail(PRT_ERROR_BAD_INPUT, path + ": " + what);
  }

  // ----------------------------------------------------------------------------------------
  // Accessors.

  static size_t component_size(int ct) {
    switch (ct) {
      case TINYGLTF_COMPONENT_TYPE_BYTE:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
      case TINYGLTF_COMPONENT_TYPE_SHORT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
      case TINYGLTF_COMPONENT_TYPE_INT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
      default: return 0;
    }
  }

  static const char* component_name(int ct) {
    switch (ct) {
      case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
      case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
      case TINYGLTF_COMPONENT_TYPE_INT: return "INT";
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
      case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
      case TINYGLTF_COMPONENT_TYPE_DOUBLE: return "DOUBLE";
      default: return "an unknown component type";
    }
  }

  static std::string type_name(int type) {
    switch (type) {
      case TINYGLTF_TYPE_SCALAR: return "SCALAR";
      case TINYGLTF_TYPE_VEC2: return "VEC2";
      case TINYGLTF_TYPE_VEC3: return "VEC3";
      case TINYGLTF_TYPE_VEC4: return "VEC4";
      case TINYGLTF_TYPE_MAT2: return "MAT2";
      case TINYGLTF_TYPE_MAT3: return "MAT3";
      case TINYGLTF_TYPE_MAT4: return "MAT4";
      default: return "unknown";
    }
  }

  // One component; normalised integers map to [0, 1] or [-1, 1] (spec 3.11).
  static double component(const unsigned char* p, int ct, bool normalized) {
    switch (ct) {
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const double v = double(int8_t(p[0]));
        return normalized ? std::max(v / 127.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t s;
        std::memcpy(&s, p, 2);
        return normalized ? std::max(s / 32767.0, -1.0) : double(s);
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t s;
        std::memcpy(&s, p, 2);
        return normalized ? s / 65535.0 : double(s);
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t u;
        std::memcpy(&u, p, 4);
        return double(u);
      }
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p, 4);
        return double(f);
      }
      default: return 0.0;
    }
  }

  // The bytes of bufferView `index` within its buffer, checked; `what` names the user.
  const unsigned char* view_bytes(int index, const std::string& what, size_t& length) const {
    if (index < 0 || size_t(index) >= model.bufferViews.size())
      bad(what + ": bufferView " + std::to_string(index) + " does not exist (the file has " +
          std::to_string(model.bufferViews.size()) + ")");
    const tinygltf::BufferView& bv = model.bufferViews[size_t(index)];
    if (bv.buffer < 0 || size_t(bv.buffer) >= model.buffers.size())
      bad(what + ": bufferView " + std::to_string(index) + " refers to buffer " +
          std::to_string(bv.buffer) + ", which does not exist");
    const std::vector<unsigned char>& data = model.buffers[size_t(bv.buffer)].data;
    if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
      bad(what + ": bufferView " + std::to_string(index) + " (bytes " +
          std::to_string(bv.byteOffset) + " + " + std::to_string(bv.byteLength) +
          ") reaches past the end of buffer " + std::to_string(bv.buffer) + " (" +
          std::to_string(data.size()) + " bytes)");
    length = bv.byteLength;
    return data.data() + bv.byteOffset;
  }

  // Accessor `index` as doubles, `ncomp` per element, sparse substitution applied. `ok_type`
  // says which (component type, normalized) pairs the role takes.
  template <typename OkType>
  std::vector<double> read(int index, const std::string& where, const char* role, int type,
                           OkType ok_type, size_t* count_out = nullptr) const {
    const std::string what =
        where + ": accessor " + std::to_string(index) + " (" + role + ")";
    if (index < 0 || size_t(index) >= model.accessors.size())
      bad(where + ": " + role + " accessor " + std::to_string(index) +
          " does not exist (the file has " + std::to_string(model.accessors.size()) + ")");
    const tinygltf::Accessor& a = model.accessors[size_t(index)];
    const size_t ncomp = size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
    if (a.type != type)
      bad(what + " has type " + type_name(a.type) + ", not " + type_name(type));
    const size_t csize = component_size(a.componentType);
    if (!ok_type(a.componentType, a.normalized) || csize == 0)
      bad(what + " has component type " + component_name(a.componentType) +
          (a.normalized ? " (normalized)" : "") + ", which " + role + " cannot have");
    const size_t elem = ncomp * csize;
    const size_t n = a.count;
    if (n == 0) bad(what + " has no elements (count 0)");
    std::vector<double> out;
    if (a.bufferView >= 0) {
      size_t len = 0;
      const unsigned char* bytes = view_bytes(a.bufferView, what, len);
      const tinygltf::BufferView& bv = model.bufferViews[size_t(a.bufferView)];
      const size_t stride = bv.byteStride ? bv.byteStride : elem;
      if (stride < elem)
        bad(what + ": bufferView " + std::to_string(a.bufferView) + " has byteStride " +
            std::to_string(stride) + ", less than the element's " + std::to_string(elem) +
            " bytes");
      if (a.byteOffset > len || len - a.byteOffset < elem ||
          (n - 1) > (len - a.byteOffset - elem) / stride)
        bad(what + ": " + std::to_string(n) + " elements of " + std::to_string(elem) +
            " bytes (stride " + std::to_string(stride) + ") from byte " +
            std::to_string(a.byteOffset) + " reach past the end of bufferView " +
            std::to_string(a.bufferView) + " (" + std::to_string(len) + " bytes)");
      out.resize(n * ncomp);
      for (size_t i = 0; i < n; ++i) {
        const unsigned char* p = bytes + a.byteOffset + i * stride;
        for (size_t k = 0; k < ncomp; ++k)
          out[i * ncomp + k] = component(p + k * csize, a.componentType, a.normalized);
      }
    } else {
      // No bufferView: zeros (spec 3.6.2.3), then the sparse values. Nothing in the file backs
      // the count, so a bound keeps a few bytes from asking for gigabytes.
      if (n > (size_t(1) << 24))
        bad(what + " has no bufferView and " + std::to_string(n) +
            " elements (more than 2^24 with no data behind them)");
      out.assign(n * ncomp, 0.0);
    }
    if (a.sparse.isSparse) {
      const std::string sw = what + " sparse";
      if (a.sparse.count < 1 || size_t(a.sparse.count) > n)
        bad(sw + " count " + std::to_string(a.sparse.count) + " is not in [1, " +
            std::to_string(n) + "]");
      const size_t sc = size_t(a.sparse.count);
      const int ict = a.sparse.indices.componentType;
      if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
          ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        bad(sw + " indices have component type " + component_name(ict) +
            " (UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT expected)");
      const size_t isize = component_size(ict);
      size_t ilen = 0, vlen = 0;
      const unsigned char* ib = view_bytes(a.sparse.indices.bufferView, sw + " indices", ilen);
      const unsigned char* vb = view_bytes(a.sparse.values.bufferView, sw + " values", vlen);
      const long long io = a.sparse.indices.byteOffset, vo = a.sparse.values.byteOffset;
      if (io < 0 || size_t(io) > ilen || (ilen - size_t(io)) / isize < sc)
        bad(sw + " indices: " + std::to_string(sc) + " indices from byte " + std::to_string(io) +
            " do not fit in bufferView " + std::to_string(a.sparse.indices.bufferView));
      if (vo < 0 || size_t(vo) > vlen || (vlen - size_t(vo)) / elem < sc)
        bad(sw + " values: " + std::to_string(sc) + " values from byte " + std::to_string(vo) +
            " do not fit in bufferView " + std::to_string(a.sparse.values.bufferView));
      for (size_t j = 0; j < sc; ++j) {
        const double di = component(ib + size_t(io) + j * isize, ict, false);
        if (!(di < double(n)))
          bad(sw + " index " + std::to_string(j) + " is element " +
              std::to_string((unsigned long long)di) + ", but the accessor has " +
              std::to_string(n));
        const size_t e = size_t(di);
        for (size_t k = 0; k < ncomp; ++k)
          out[e * ncomp + k] =
              component(vb + size_t(vo) + j * elem + k * csize, a.componentType, a.normalized);
      }
    }
    if (count_out) *count_out = n;
    return out;
  }

  // ----------------------------------------------------------------------------------------
  // Textures.

  struct Texture {
    const tinygltf::Image* image = nullptr;
    int wrap_s = TINYGLTF_TEXTURE_WRAP_REPEAT, wrap_t = TINYGLTF_TEXTURE_WRAP_REPEAT;
    bool nearest = false;
  };

  static double srgb_to_linear(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  }

  static long long wrap(long long i, long long size, int mode) {
    if (mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return std::min(std::max(i, 0ll), size - 1);
    if (mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) {
      long long p = i % (2 * size);
      if (p < 0) p += 2 * size;
      return p < size ? p : 2 * size - 1 - p;
    }
    long long p = i % size;
    return p < 0 ? p + size : p;
  }

  // Linear RGB of texel (x, y) (row 0 is the top of the image: glTF's v = 0).
  static void texel(const tinygltf::Image& im, long long x, long long y, double* rgb) {
    const size_t c = size_t(im.component), bytes = im.bits == 16 ? 2 : 1;
    const unsigned char* p =
        im.image.data() + (size_t(y) * size_t(im.width) + size_t(x)) * c * bytes;
    for (int k = 0; k < 3; ++k) {
      const size_t ch = c >= 3 ? size_t(k) : 0;  // grey (+ alpha) images: one channel
      double v;
      if (bytes == 2) {
        uint16_t s;
        std::memcpy(&s, p + 2 * ch, 2);
        v = s / 65535.0;
      } else {
        v = p[ch] / 255.0;
      }
      rgb[k] = srgb_to_linear(v);
    }
  }

  static void sample(const Texture& t, double u, double v, double* rgb) {
    const tinygltf::Image& im = *t.image;
    const long long w = im.width, h = im.height;
    if (!std::isfinite(u) || !std::isfinite(v)) u = v = 0.0;
    // Keep the texel arithmetic in range whatever the UV (wrapping is periodic anyway).
    u = std::fmod(u, 1 << 20);
    v = std::fmod(v, 1 << 20);
    const double x = u * double(w) - 0.5, y = v * double(h) - 0.5;
    if (t.nearest) {
      texel(im, wrap((long long)std::floor(x + 0.5), w, t.wrap_s),
            wrap((long long)std::floor(y + 0.5), h, t.wrap_t), rgb);
      return;
    }
    const double fx = std::floor(x), fy = std::floor(y);
    const double ax = x - fx, ay = y - fy;
    const long long x0 = (long long)fx, y0 = (long long)fy;
    double c[4][3];
    texel(im, wrap(x0, w, t.wrap_s), wrap(y0, h, t.wrap_t), c[0]);
    texel(im, wrap(x0 + 1, w, t.wrap_s), wrap(y0, h, t.wrap_t), c[1]);
    texel(im, wrap(x0, w, t.wrap_s), wrap(y0 + 1, h, t.wrap_t), c[2]);
    texel(im, wrap(x0 + 1, w, t.wrap_s), wrap(y0 + 1, h, t.wrap_t), c[3]);
    for (int k = 0; k < 3; ++k)
      rgb[k] = (1 - ay) * ((1 - ax) * c[0][k] + ax * c[1][k]) +
               ay * ((1 - ax) * c[2][k] + ax * c[3][k]);
  }

  // The material's baseColorTexture, checked; false when it has none.
  bool base_color_texture(const std::string& where, int material, Texture& t) const {
    const tinygltf::Material& mat = model.materials[size_t(material)];
    const int ti = mat.pbrMetallicRoughness.baseColorTexture.index;
    if (ti < 0) return false;
    const std::string what = where + ": material " + std::to_string(material) + ": baseColorTexture";
    if (size_t(ti) >= model.textures.size())
      bad(what + " refers to texture " + std::to_string(ti) + ", which does not exist");
    const tinygltf::Texture& tex = model.textures[size_t(ti)];
    if (tex.source < 0) {
      // An image only through an extension (KHR_texture_basisu, EXT_texture_webp): the
      // extension is not in extensionsRequired (checked before), so the texture is optional.
      warnings.push_back(what + " (texture " + std::to_string(ti) +
                         ") has no image prt can read: its colour is not used");
      return false;
    }
    if (size_t(tex.source) >= model.images.size())
      bad(what + ": texture " + std::to_string(ti) + " refers to image " +
          std::to_string(tex.source) + ", which does not exist");
    const tinygltf::Image& im = model.images[size_t(tex.source)];
    const size_t bytes = im.bits == 16 ? 2 : 1;
    if (im.image.empty() || im.width <= 0 || im.height <= 0 || im.component < 1 ||
        im.component > 4 || (im.bits != 8 && im.bits != 16) ||
        im.image.size() / (size_t(im.component) * bytes) / size_t(im.width) <
            size_t(im.height))
      bad(what + ": image " + std::to_string(tex.source) +
          (im.uri.empty() || im.uri.rfind("data:", 0) == 0 ? std::string()
                                                          : " ('" + im.uri + "')") +
          " could not be loaded");
    t.image = &im;
    if (tex.sampler >= 0) {
      if (size_t(tex.sampler) >= model.samplers.size())
        bad(what + ": texture " + std::to_string(ti) + " refers to sampler " +
            std::to_string(tex.sampler) + ", which does not exist");
      const tinygltf::Sampler& s = model.samplers[size_t(tex.sampler)];
      t.wrap_s = s.wrapS;
      t.wrap_t = s.wrapT;
      t.nearest = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
    }
    return true;
  }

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

    // Albedo: factor x texture x COLOR_0.
    std::vector<float> alb;
    const int c_acc = attr("COLOR_0");
    const int mat = prim.material;
    if (mat >= 0 && size_t(mat) >= model.materials.size())
      bad(where + ": material " + std::to_string(mat) + " does not exist");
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
            size_t n = 0;
            const std::vector<double> uv = read(uv_acc, where, name.c_str(), TINYGLTF_TYPE_VEC2, any_int, &n);
            if (n != nv)
              bad(where + ": accessor " + std::to_string(uv_acc) + " (" + name + ") has " +
                  std::to_string(n) + " elements, POSITION " + std::to_string(nv));
            for (size_t i = 0; i < nv; ++i) {
              double t[3];
              sample(tex, uv[2 * i], uv[2 * i + 1], t);
              for (int k = 0; k < 3; ++k) rgb[3 * i + size_t(k)] *= t[k];
            }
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
          for (size_t k = 0; k < 3; ++k) rgb[3 * i + k] *= c[nc * i + k];
      }
      for (size_t i = 0; i < 3 * nv; ++i)
        alb[i] = std::isfinite(rgb[i]) ? float(std::min(1.0, std::max(0.0, rgb[i]))) : 1.0f;
      any_albedo = true;
    }

    // TEXCOORD_0 and _1 for texel bakes, v flipped to OBJ's (v up; docs/conventions.md §5).
    std::vector<float> uvs[2];
    for (int set = 0; set < 2; ++set) {
      const std::string name = "TEXCOORD_" + std::to_string(set);
      const int uv_acc = attr(name.c_str());
      if (uv_acc < 0) continue;
      size_t n = 0;
      const std::vector<double> uv = read(uv_acc, where, name.c_str(), TINYGLTF_TYPE_VEC2, any_int, &n);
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

    // Faces, one per triangle; a mirror reverses the winding.
    for (size_t t = 0; t < n_tri; ++t) {
      const uint32_t c[3] = {list[3 * t], det < 0 ? list[3 * t + 2] : list[3 * t + 1],
                             det < 0 ? list[3 * t + 1] : list[3 * t + 2]};
      for (uint32_t v : c) {
        m.corner_vertex.push_back(uint32_t(base) + v);
        corner_nrm.push_back(nrm.empty() ? nullptr : &nrm[3 * size_t(v)]);
        corner_alb.push_back(alb.empty() ? nullptr : &alb[3 * size_t(v)]);
        for (int set = 0; set < 2; ++set) corner_uv[set].push_back(uvs[set].empty() ? nullptr : &uvs[set][2 * size_t(v)]);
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
  }

  // Per corner and per vertex, pointers into the primitives' arrays until the FileMesh is
  // filled (whether any primitive has normals or albedo is known only at the end). The arrays
  // are moved into kept_*, which keeps their storage where the pointers point.
  std::vector<const float*> corner_nrm, corner_alb, vertex_nrm, vertex_alb;
  std::vector<std::vector<float>> kept_normals, kept_albedo, kept_uv;
  std::vector<const float*> corner_uv[2];
  bool any_uv[2] = {false, false};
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

// The JSON chunk of a GLB, or the whole text of a .gltf; "" when a GLB's header is too broken
// to find it (tinygltf then says why).
std::string json_text(const std::string& bytes, bool glb) {
  if (!glb) return bytes;
  if (bytes.size() < 20) return std::string();
  uint32_t chunk_len;
  std::memcpy(&chunk_len, bytes.data() + 12, 4);
  if (std::memcmp(bytes.data() + 16, "JSON", 4) != 0 || chunk_len > bytes.size() - 20)
    return std::string();
  return bytes.substr(20, chunk_len);
}

// extensionsRequired, checked before tinygltf reads the buffers: a compressed file
// (EXT_meshopt_compression, KHR_draco_mesh_compression) has buffers tinygltf cannot decode,
// and the failure should say so rather than name a byte count.
void check_required_extensions(const std::string& path, const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return;  // tinygltf reports the JSON error
  const auto it = j.find("extensionsRequired");
  if (it == j.end() || !it->is_array()) return;
  for (const auto& e : *it) {
    if (!e.is_string()) continue;
    const std::string name = e.get<std::string>();
    if (name != "KHR_mesh_quantization")
      fail(PRT_ERROR_UNSUPPORTED,
           path + ": the file requires glTF extension " + name +
               " (extensionsRequired), which prt does not support (supported: "
               "KHR_mesh_quantization)" +
               (name == "EXT_meshopt_compression" || name == "KHR_draco_mesh_compression"
                    ? std::string("; write the file uncompressed (gltfpack: without -c)")
                    : std::string()));
  }
}

}  // namespace

FileMesh load_gltf(const std::string& path, std::vector<std::string>& warnings) {
  const std::string bytes = read_whole_file(path);
  const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  check_required_extensions(path, json_text(bytes, glb));
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? std::string(".") : path.substr(0, slash);

  tinygltf::Model model;
  tinygltf::TinyGLTF reader;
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
  Loader l{path, model, warnings, {}};
  l.run();
  return std::move(l.m);
}

}  // namespace prt::mesh_detail
