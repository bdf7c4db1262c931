// glTF's checked reading (gltf_access.hpp): accessors, the baseColorTexture, the checks before
// tinygltf reads the buffers.
#include "mesh/gltf_access.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "image/image.hpp"

namespace prt::mesh_detail {

namespace {

long long wrap(long long i, long long size, int mode) {
  if (mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return std::min(std::max(i, 0ll), size - 1);
  if (mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) {
    long long p = i % (2 * size);
    if (p < 0) p += 2 * size;
    return p < size ? p : 2 * size - 1 - p;
  }
  long long p = i % size;
  return p < 0 ? p + size : p;
}

// Linear RGB of texel (x, y) (row 0 is the top of the image: glTF's v = 0): the sRGB codes
// through lib/image's decode table, the floats a PNG of the same codes decodes to.
void texel(const tinygltf::Image& im, long long x, long long y, double* rgb) {
  const size_t c = size_t(im.component), bytes = im.bits == 16 ? 2 : 1;
  const unsigned char* p =
      im.image.data() + (size_t(y) * size_t(im.width) + size_t(x)) * c * bytes;
  const float* srgb = ldr_decode_table(PRT_LDR_SRGB, bytes == 2 ? 16 : 8).data();
  for (int k = 0; k < 3; ++k) {
    const size_t ch = c >= 3 ? size_t(k) : 0;  // grey (+ alpha) images: one channel
    size_t code;
    if (bytes == 2) {
      uint16_t s;
      std::memcpy(&s, p + 2 * ch, 2);
      code = s;
    } else {
      code = p[ch];
    }
    rgb[k] = srgb[code];
  }
}

}  // namespace

void Access::bad(const std::string& what) const { fail(PRT_ERROR_BAD_INPUT, path + ": " + what); }

// ----------------------------------------------------------------------------------------
// Accessors.

size_t Access::component_size(int ct) {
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

const char* Access::component_name(int ct) {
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

std::string Access::type_name(int type) {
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
double Access::component(const unsigned char* p, int ct, bool normalized) {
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
const unsigned char* Access::view_bytes(int index, const std::string& what, size_t& length) const {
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
std::vector<double> Access::read(int index, const std::string& where, const char* role, int type, OkType ok_type,
                                 size_t* count_out) const {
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

void Access::sample(const Texture& t, double u, double v, double* rgb) {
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

std::shared_ptr<AlbedoTexture> Access::decode(const Texture& t) {
  auto out = std::make_shared<AlbedoTexture>();
  const tinygltf::Image& im = *t.image;
  out->width = im.width, out->height = im.height;
  out->wrap_s = t.wrap_s, out->wrap_t = t.wrap_t, out->nearest = t.nearest;
  out->rgb.resize(3 * size_t(im.width) * size_t(im.height));
  double c[3];
  for (long long y = 0; y < im.height; ++y)
    for (long long x = 0; x < im.width; ++x) {
      texel(im, x, y, c);
      for (int k = 0; k < 3; ++k) out->rgb[3 * (size_t(y) * size_t(im.width) + size_t(x)) + size_t(k)] = float(c[k]);
    }
  return out;
}

std::vector<double> Access::area_average(const Texture& t, const std::vector<double>& uv, const float* world,
                                         size_t nv, const std::vector<uint32_t>& list) {
  std::vector<double> sum(3 * nv, 0.0), weight(nv, 0.0);
  const double texels = double(t.image->width) * double(t.image->height);
  for (size_t f = 0; 3 * f + 2 < list.size(); ++f) {
    const uint32_t* c = &list[3 * f];
    double e1[3], e2[3];
    for (int a = 0; a < 3; ++a)
      e1[a] = double(world[3 * size_t(c[1]) + size_t(a)]) - world[3 * size_t(c[0]) + size_t(a)],
      e2[a] = double(world[3 * size_t(c[2]) + size_t(a)]) - world[3 * size_t(c[0]) + size_t(a)];
    const double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2], cz = e1[0] * e2[1] - e1[1] * e2[0];
    const double area = 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
    if (!(area > 0) || !std::isfinite(area)) continue;
    const double* q[3] = {&uv[2 * size_t(c[0])], &uv[2 * size_t(c[1])], &uv[2 * size_t(c[2])]};
    const double uv_area = 0.5 * std::abs((q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[2][0] - q[0][0]) * (q[1][1] - q[0][1]));
    const double covered = std::isfinite(uv_area) ? std::min(uv_area * texels, 1e6) : 0.0;
    const int m = int(std::clamp(std::ceil(4 * std::sqrt(covered)), 8.0, 64.0));
    const double w = area / (double(m) * m);
    auto at = [&](double b1, double b2) {
      const double b0 = 1 - b1 - b2;
      const int k = b0 >= b1 && b0 >= b2 ? 0 : b1 >= b2 ? 1 : 2;
      double rgb[3];
      sample(t, b0 * q[0][0] + b1 * q[1][0] + b2 * q[2][0], b0 * q[0][1] + b1 * q[1][1] + b2 * q[2][1], rgb);
      for (int a = 0; a < 3; ++a) sum[3 * size_t(c[k]) + size_t(a)] += w * rgb[a];
      weight[c[k]] += w;
    };
    // One point in each sub-triangle, offsets chosen so that no point has two equal weights
    // (2i + j, i + 2j and i - j are integers; the offsets' combinations are not): none lies on
    // a cell's border, where a texel border often runs.
    for (int i = 0; i < m; ++i)
      for (int j = 0; i + j < m; ++j) {
        at((i + 0.3) / m, (j + 0.45) / m);                     // the upright sub-triangles
        if (i + j < m - 1) at((i + 0.7) / m, (j + 0.55) / m);  // the inverted ones
      }
  }
  std::vector<double> out(3 * nv, std::nan(""));
  for (size_t v = 0; v < nv; ++v)
    if (weight[v] > 0)
      for (int a = 0; a < 3; ++a) out[3 * v + size_t(a)] = sum[3 * v + size_t(a)] / weight[v];
  return out;
}

// The material's baseColorTexture, checked; false when it has none.
bool Access::base_color_texture(const std::string& where, int material, Texture& t) const {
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

}  // namespace prt::mesh_detail
