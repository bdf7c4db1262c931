// The C boundary of the bakes and the transports: prt_bake, prt_bake_texels, the shards of a
// sharded bake, and every prt_transport_* call. As api.cpp: each entry point validates its
// arguments and runs the C++ core inside guard(); no exception leaves this file.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "api/boundary.hpp"
#include "api/desc.hpp"
#include "api/options.hpp"
#include "bake/bake.hpp"
#include "bake/texels.hpp"
#include "context/context.hpp"
#include "core/checked.hpp"
#include "core/error.hpp"
#include "io/file.hpp"
#include "io/formats.hpp"
#include "io/gltf_write.hpp"
#include "io/texel_exr.hpp"
#include "prt.h"
#include "scene/scene.hpp"
#include "sh/sh.hpp"
#include "transport/transport.hpp"

namespace {

using prt::api::bake_desc_of;
using prt::api::check_desc;
using prt::api::guard;
using prt::api::null_handle;
using prt::api::read_desc;
using prt::api::require;
using prt::api::write_desc;

// What apply_albedo leaves to its caller: the bake's stats, and the standard errors scaled as the
// values are (T = rho/pi G with rho/pi >= 0, so se(T) = rho/pi se(G)): apply_albedo itself of a
// transport whose values are G's standard errors. The estimated error is then that of T (the same
// as G's unless the albedo varies over the vertices). Only what apply_albedo did not fill.
void carry_errors(const prt_transport& g, const prt_scene& scene, const float albedo[3], prt_transport& t) {
  if (t.std_error.empty() && !g.std_error.empty()) {
    prt_transport e;
    e.order = g.order;
    e.channels = g.channels;
    e.units = g.units;
    e.vertex_count = g.vertex_count;
    e.type = g.type;
    std::copy(g.albedo, g.albedo + 3, e.albedo);
    e.type_known = g.type_known;
    e.data = g.std_error;
    t.std_error = std::move(prt::apply_albedo(e, scene, albedo)->data);
  }
  if (t.stats.vertices == 0 && g.stats.vertices != 0) {
    t.stats = g.stats;
    if (!t.std_error.empty()) t.stats.estimated_error = prt::estimated_error_of(t.data, t.std_error);
  }
}

}  // namespace

extern "C" {

PRT_API prt_status prt_bake(prt_scene* scene, const prt_bake_desc* desc, prt_transport** out) {
  if (!scene) return null_handle("scene");
  return guard(scene->ctx, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    *out = prt::bake(*scene, bake_desc_of(desc)).release();
  });
}

PRT_API prt_status prt_bake_texels(prt_scene* scene, const prt_bake_desc* desc, const prt_texel_desc* texels,
                                   prt_transport** out) {
  if (!scene) return null_handle("scene");
  return guard(scene->ctx, [&] {
    require(out != nullptr, "out is NULL");
    require(texels != nullptr, "texels is NULL");
    *out = nullptr;
    *out = prt::bake_texels(*scene, bake_desc_of(desc), read_desc(texels)).release();
  });
}

PRT_API prt_status prt_texel_atlas_create(prt_scene* scene, const prt_bake_desc* desc, const prt_texel_desc* texels,
                                          prt_texel_atlas** out) {
  if (!scene) return null_handle("scene");
  return guard(scene->ctx, [&] {
    require(out != nullptr, "out is NULL");
    require(texels != nullptr, "texels is NULL");
    *out = nullptr;
    std::unique_ptr<prt_texel_atlas> a = prt::atlas_create(*scene, bake_desc_of(desc), read_desc(texels));
    for (const std::string& n : a->notes) scene->ctx->warnings.push_back({n, PRT_WARNING_TEXELS});
    *out = a.release();
  });
}

PRT_API prt_status prt_texel_atlas_scene(prt_texel_atlas* atlas, prt_scene** scene, size_t* first_point,
                                         size_t* points) {
  if (!atlas) return null_handle("atlas");
  return guard(atlas->ctx, [&] {
    if (scene) *scene = atlas->aug.get();
    if (first_point) *first_point = atlas->first_point;
    if (points) *points = atlas->points;
  });
}

PRT_API prt_status prt_texel_atlas_finish(prt_texel_atlas* atlas, const prt_transport* point_rows,
                                          prt_transport** out) {
  if (!atlas) return null_handle("atlas");
  return guard(atlas->ctx, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    *out = prt::atlas_finish(*atlas, const_cast<prt_transport*>(point_rows), false).release();
  });
}

PRT_API void prt_texel_atlas_destroy(prt_texel_atlas* atlas) { delete atlas; }

PRT_API prt_status prt_bake_shard_create(prt_scene* scene, const prt_bake_desc* desc, prt_bake_shard** out) {
  if (!scene) return null_handle("scene");
  return guard(scene->ctx, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    *out = prt::shard_create(*scene, bake_desc_of(desc)).release();
  });
}

PRT_API prt_status prt_bake_shard_source(const prt_bake_shard* shard, const float** rows, size_t* floats) {
  if (!shard) return null_handle("shard");
  return guard(shard->ctx, [&] {
    require(rows != nullptr, "rows is NULL");
    const std::vector<float>& v = prt::shard_source(*shard);
    *rows = v.data();
    if (floats) *floats = v.size();
  });
}

PRT_API prt_status prt_bake_shard_bounce(prt_bake_shard* shard, const float* prev, size_t floats) {
  if (!shard) return null_handle("shard");
  return guard(shard->ctx, [&] {
    require(prev != nullptr, "prev is NULL");
    prt::shard_bounce(*shard, prev, floats);
  });
}

PRT_API prt_status prt_bake_shard_finish(prt_bake_shard* shard, prt_transport** out) {
  if (!shard) return null_handle("shard");
  return guard(shard->ctx, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    *out = prt::shard_finish(*shard).release();
  });
}

PRT_API void prt_bake_shard_destroy(prt_bake_shard* shard) { delete shard; }

PRT_API prt_status prt_transport_join(const prt_transport* const* parts, size_t count, prt_transport** out) {
  return guard(nullptr, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    require(parts != nullptr, "parts is NULL");
    *out = prt::join(parts, count).release();
  });
}

PRT_API prt_status prt_transport_encode(const prt_transport* t, void* buf, size_t capacity, size_t* length) {
  return guard(nullptr, [&] {
    require(t != nullptr, "transport is NULL");
    require(length != nullptr || buf != nullptr, "buf and length are NULL");
    const std::string bytes = prt::encode_with_stats(*t);
    if (length) *length = bytes.size();
    if (!buf) return;
    require(capacity >= bytes.size(), "capacity " + std::to_string(capacity) + " is below the " +
                                          std::to_string(bytes.size()) + " bytes of the encoded transport");
    std::memcpy(buf, bytes.data(), bytes.size());
  });
}

PRT_API prt_status prt_transport_decode(const void* bytes, size_t length, prt_transport** out) {
  return guard(nullptr, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    require(bytes != nullptr, "bytes is NULL");
    *out = prt::decode_with_stats(bytes, length).release();
  });
}

PRT_API prt_status prt_transport_create(const prt_transport_data* desc, prt_transport** out) {
  return guard(nullptr, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    require(desc != nullptr, "desc is NULL");
    const prt_transport_data d = read_desc(desc);
    require(d.order >= 0 && d.order <= PRT_MAX_ORDER, "prt_transport_data.order " + std::to_string(d.order) +
                                                           " is outside 0.." + std::to_string(PRT_MAX_ORDER));
    require(d.channels == 1 || d.channels == 3,
            "prt_transport_data.channels " + std::to_string(d.channels) + " is not 1 or 3");
    const int units = prt::api::enum_int(d.units);
    require(units == PRT_UNITS_RADIANCE || units == PRT_UNITS_GEOMETRIC,
            "prt_transport_data.units " + std::to_string(units) + " is not a prt_units");
    require(d.data != nullptr || d.vertex_count == 0, "prt_transport_data.data is NULL");
    const size_t row = size_t(prt::sh_count(d.order)) * size_t(d.channels);
    auto t = std::make_unique<prt_transport>();
    t->order = d.order;
    t->channels = d.channels;
    t->units = prt_units(units);
    t->vertex_count = d.vertex_count;
    t->type_known = false;
    t->data.assign(d.data, d.data + prt::checked_mul(d.vertex_count, row, "prt_transport_data"));
    for (size_t i = 0; i < t->data.size(); ++i)
      require(std::isfinite(t->data[i]), "prt_transport_data.data: vertex " + std::to_string(i / row) + " value " +
                                             std::to_string(i % row) + " is not finite");
    t->stats.order = t->order;  // what such a transport records: no type, rays nor errors
    t->stats.vertices = t->vertex_count;
    t->stats.estimated_error = -1.0;
    *out = t.release();
  });
}

PRT_API prt_status prt_transport_get(const prt_transport* t, prt_transport_info* info) {
  return guard(nullptr, [&] {
    require(t != nullptr, "transport is NULL");
    require(info != nullptr, "info is NULL");
    check_desc(info);
    prt_transport_info d = {sizeof d};
    d.order = t->order;
    d.channels = t->channels;
    d.units = t->units;
    d.vertex_count = t->vertex_count;
    d.data = t->data.data();
    d.std_error = t->std_error.empty() ? nullptr : t->std_error.data();
    d.texel_width = t->texel_width;
    d.texel_height = t->texel_height;
    d.coverage = t->coverage.empty() ? nullptr : t->coverage.data();
    d.uv_set = t->uv_set;
    d.gutter = t->gutter;
    write_desc(info, d);
  });
}

PRT_API prt_status prt_transport_stats(const prt_transport* t, prt_bake_stats* stats) {
  return guard(nullptr, [&] {
    require(t != nullptr, "transport is NULL");
    require(stats != nullptr, "stats is NULL");
    check_desc(stats);
    prt_bake_stats d = t->stats;
    d.size = sizeof d;
    write_desc(stats, d);
  });
}

PRT_API void prt_transport_destroy(prt_transport* t) { delete t; }

PRT_API prt_status prt_transport_apply_albedo(const prt_transport* geometric, const prt_scene* scene,
                                             const float albedo[3], prt_transport** out) {
  if (!scene) return null_handle("scene");
  return guard(scene->ctx, [&] {
    require(geometric != nullptr, "transport is NULL");
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    std::unique_ptr<prt_transport> t = prt::apply_albedo(*geometric, *scene, albedo);
    carry_errors(*geometric, *scene, albedo, *t);
    *out = t.release();
  });
}

PRT_API prt_status prt_transport_write(prt_context* ctx, const prt_transport* t, const char* path) {
  return guard(ctx, [&] {
    require(t != nullptr, "transport is NULL");
    require(path != nullptr, "path is NULL");
    prt::write_transport_file(path, *t);
  });
}

PRT_API prt_status prt_transport_write_error_map(prt_context* ctx, const prt_transport* t, const char* path) {
  return guard(ctx, [&] {
    require(t != nullptr, "transport is NULL");
    require(path != nullptr, "path is NULL");
    prt::write_transport_file(path, *t, true);
  });
}

PRT_API prt_status prt_transport_write_exr(prt_context* ctx, const prt_transport* t, const char* path) {
  return guard(ctx, [&] {
    require(t != nullptr, "transport is NULL");
    require(path != nullptr, "path is NULL");
    require(t->texel_width > 0, "the transport is per vertex, not a texel bake (prt_bake_texels)");
    prt::write_texel_exr(path, *t);
  });
}

PRT_API prt_status prt_transport_read_exr(prt_context* ctx, const char* path, prt_transport** out) {
  return guard(ctx, [&] {
    require(path != nullptr, "path is NULL");
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    *out = prt::read_texel_exr(path).release();
  });
}

PRT_API prt_status prt_transport_write_gltf(prt_context* ctx, const prt_transport* t, const prt_scene* scene,
                                           const double* light, int light_order, const char* path) {
  return guard(ctx, [&] {
    require(t != nullptr, "transport is NULL");
    require(scene != nullptr, "scene is NULL");
    require(path != nullptr, "path is NULL");
    require(!light || prt_sh_count(light_order) > 0,
            "light_order " + std::to_string(light_order) + " is outside 0.." + std::to_string(PRT_MAX_ORDER));
    prt::write_gltf_file(path, *t, *scene, light, light_order);
  });
}

PRT_API prt_status prt_transport_write_gltf_texels(prt_context* ctx, const prt_transport* t, const prt_scene* scene,
                                                  const double* light, int light_order, const char* image,
                                                  const char* path) {
  return guard(ctx, [&] {
    require(t != nullptr, "transport is NULL");
    require(scene != nullptr, "scene is NULL");
    require(path != nullptr, "path is NULL");
    require(image != nullptr && *image, "image is NULL or empty");
    require(t->texel_width > 0, "the transport is per vertex, not a texel bake (prt_bake_texels)");
    require(!light || prt_sh_count(light_order) > 0,
            "light_order " + std::to_string(light_order) + " is outside 0.." + std::to_string(PRT_MAX_ORDER));
    prt::write_gltf_file(path, *t, *scene, light, light_order, image);
  });
}

PRT_API prt_status prt_transport_read(prt_context* ctx, const char* path, prt_transport** out) {
  return guard(ctx, [&] {
    require(path != nullptr, "path is NULL");
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    *out = prt::read_transport_file(path).release();
  });
}

}  // extern "C"
