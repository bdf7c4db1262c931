// The C boundary of prt_homework.h's newer entry points: the homework's bake policy
// (prt_homework_bake: what `prt bake` and prt.homework.bake run); the transport.txt reader is
// homework_txt.cpp.
// prt_homework_bake is built on the public calls of prt.h, each of which leaves its own message
// in the context when it fails; this file adds the messages of its own checks.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <fstream>
#include <sstream>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "api/boundary.hpp"
#include "api/desc.hpp"
#include "api/homework_order.hpp"
#include "bake/bake.hpp"
#include "bake/texels.hpp"
#include "context/context.hpp"
#include "core/error.hpp"
#include "core/checked.hpp"
#include "sh/window.hpp"
#include "prt.h"

namespace prt::api {

#define F_(f) PRT_DESC_FIELD(S_, f)
#define S_ prt_homework_bake_desc
PRT_DESC_LAYOUT(S_, F_(size), F_(scene_xml), F_(mesh), F_(env), F_(output_dir), F_(set), F_(order), F_(type),
                F_(bounces), F_(samples), F_(sampler), F_(estimator), F_(seed), F_(albedo), F_(layout), F_(ldr),
                F_(precision), F_(transport_precision), F_(progress), F_(progress_user), F_(message),
                F_(message_user), F_(light), F_(keep), F_(target_error), F_(min_samples), F_(error_map), F_(outputs),
                F_(outputs_user), F_(window), F_(window_width), F_(max_order), F_(texel_width), F_(texel_height),
                F_(uv_set), F_(gutter), F_(bake), F_(bake_user), F_(asset_root));
#undef S_
#define S_ prt_homework_bake_result
PRT_DESC_LAYOUT(S_, F_(size), F_(stage), F_(rejected), F_(type), F_(channels), F_(vertex_count), F_(bake_seconds),
                F_(files), F_(warning_count), F_(output_dir), F_(scene), F_(transport), F_(radiance), F_(stats), F_(order),
                F_(truncation_error), F_(truncation_vertices), F_(window_parameter));
#undef S_
#undef F_
static_assert(desc_layout_complete<prt_homework_bake_desc>() && desc_layout_complete<prt_homework_bake_result>(),
              "a descriptor's field table (DescLayout) does not match prt_homework.h");

}  // namespace prt::api

namespace {

using prt::api::kDefaultMaxOrder;
using prt::api::read_desc;
using prt::api::Truncation;
using prt::api::truncation_errors;

using prt::api::enum_int;
using prt::api::guard;
using prt::api::check;
using prt::api::Reported;
using prt::api::require;

using prt::transport_type_name;

struct Handles {
  prt_output_set* set = nullptr;
  prt_scene* scene = nullptr;
  prt_transport* geometric = nullptr;
  prt_transport* radiance = nullptr;
  ~Handles() {
    prt_transport_destroy(radiance);
    prt_transport_destroy(geometric);
    prt_scene_destroy(scene);
    prt_output_set_destroy(set);
  }
};

void bake(prt_context* ctx, const prt_homework_bake_desc& in, prt_homework_bake_result& r) {
  auto say = [&](prt_homework_message kind, const std::string& text) {
    if (kind == PRT_HOMEWORK_MESSAGE_WARNING) ++r.warning_count;
    if (in.message) in.message(in.message_user, kind, text.c_str());
  };
  const bool xml = in.scene_xml != nullptr;
  require(!(xml && (in.mesh || in.env)), "prt_homework_bake_desc: give scene_xml, or mesh and env, not both");
  require(xml || (in.mesh && in.env), "prt_homework_bake_desc: give scene_xml, or both mesh and env");
  require(in.set < 2 * PRT_HOMEWORK_SET_MIN_SAMPLES,
          "prt_homework_bake_desc.set " + std::to_string(in.set) + " has bits that are no PRT_HOMEWORK_SET_");
  const bool auto_order = in.order == PRT_ORDER_AUTO;
  require(auto_order || prt_sh_count(in.order) > 0, "prt_homework_bake_desc.order " + std::to_string(in.order) +
                                                        " is outside 0.." + std::to_string(PRT_MAX_ORDER) +
                                                        " (or PRT_ORDER_AUTO, -1)");
  require(in.max_order >= 0 && in.max_order <= PRT_MAX_ORDER, "prt_homework_bake_desc.max_order " +
                                                                  std::to_string(in.max_order) + " is outside 0.." +
                                                                  std::to_string(PRT_MAX_ORDER) + " (0 = " +
                                                                  std::to_string(kDefaultMaxOrder) + ")");
  const int max_order = in.max_order ? in.max_order : kDefaultMaxOrder;
  require(!auto_order || (in.set & PRT_HOMEWORK_SET_TARGET_ERROR),
          "prt_homework_bake_desc.order PRT_ORDER_AUTO needs a target_error (PRT_HOMEWORK_SET_TARGET_ERROR): the "
          "truncation error the order must meet");
  // Measured with an automatic order, and for a fixed order below a max_order given.
  const bool measure = auto_order || (in.max_order > 0 && in.order < in.max_order);
  // Read as an int first (checked_enum): loading a value outside prt_window as one is UB.
  const prt_window window = prt::api::checked_enum(in.window, PRT_WINDOW_NONNEG, "prt_homework_bake_desc.window", "prt_window");
  prt::check_window(window, in.window_width, "prt_homework_bake_desc.window_width", "prt_homework_bake_desc.window");
  // A texel bake's atlas, checked before any work.
  const bool texels = in.texel_width != 0 || in.texel_height != 0;
  prt_texel_desc td = {sizeof td};
  td.width = in.texel_width, td.height = in.texel_height, td.uv_set = in.uv_set, td.gutter = in.gutter;
  if (texels) {
    static const char* const kNames[4] = {"prt_homework_bake_desc.texel_width", "prt_homework_bake_desc.texel_height",
                                          "prt_homework_bake_desc.uv_set", "prt_homework_bake_desc.gutter"};
    prt::check_texel_desc(td, kNames);
    require(in.bake == nullptr, "prt_homework_bake_desc.bake replaces prt_bake, not prt_bake_texels: not with texel_width");
    require(in.error_map == 0, "prt_homework_bake_desc.error_map: a texel bake writes transport_texels.exr, which "
                               "holds no error map");
  }
  const int type_in = enum_int(in.type);
  if (in.set & PRT_HOMEWORK_SET_TYPE)
    require(type_in >= 0 && type_in <= PRT_TRANSPORT_INTERREFLECTED,
            "prt_homework_bake_desc.type " + std::to_string(type_in) + " is not a prt_transport_type");

  // The defaults: the homework's for prt.xml (its settings, the stratified sampler, its cube-map
  // table and gamma 2.2, the outputs in the cube-map folder), prt_bake's otherwise.
  prt_bake_desc d = {sizeof d};
  d.order = auto_order ? max_order : in.order;  // the chosen order, once known
  d.type = PRT_TRANSPORT_SHADOWED;
  d.bounces = 1;
  d.units = PRT_UNITS_GEOMETRIC;
  prt_project_desc p = {sizeof p};  // window none: the window is applied after, to know its parameter
  p.order = d.order;
  p.precision = in.precision;
  float rho[3] = {1.0f, 1.0f, 1.0f};
  std::string mesh, env, out_dir;
  if (xml) {
    auto hs = std::make_unique<prt_homework_scene>();  // 8 KiB: not on the stack
    *hs = prt_homework_scene{sizeof(prt_homework_scene)};
    check(prt_homework_scene_read(ctx, in.scene_xml, hs.get()));
    mesh = hs->mesh;
    env = hs->cubemap;
    d.type = hs->type;
    d.bounces = hs->bounce;
    d.samples = uint32_t(hs->sample_count);
    d.sampler = PRT_SAMPLER_STRATIFIED;
    p.layout = PRT_LAYOUT_GAMES202;
    p.ldr = PRT_LDR_GAMMA22;
    if (hs->has_albedo) rho[0] = hs->albedo[0], rho[1] = hs->albedo[1], rho[2] = hs->albedo[2];
    out_dir = env;
  } else {
    mesh = in.mesh;
    env = in.env;
    out_dir = ".";
  }
  if (in.output_dir) out_dir = in.output_dir;
  require(out_dir.size() < sizeof r.output_dir,
          "prt_homework_bake_desc.output_dir is longer than " + std::to_string(sizeof r.output_dir - 1) + " bytes");
  const uint32_t set = in.set;
  if (set & PRT_HOMEWORK_SET_TYPE) d.type = prt_transport_type(type_in);
  if (set & PRT_HOMEWORK_SET_BOUNCES) d.bounces = in.bounces;
  if (set & PRT_HOMEWORK_SET_SAMPLES) d.samples = in.samples;
  if (set & PRT_HOMEWORK_SET_SAMPLER) std::memcpy(&d.sampler, &in.sampler, sizeof d.sampler);
  if (set & PRT_HOMEWORK_SET_ESTIMATOR) std::memcpy(&d.estimator, &in.estimator, sizeof d.estimator);
  if (set & PRT_HOMEWORK_SET_SEED) d.seed = in.seed;
  if (set & PRT_HOMEWORK_SET_TARGET_ERROR) {
    require(std::isfinite(in.target_error) && in.target_error > 0,
            "prt_homework_bake_desc.target_error " + std::to_string(in.target_error) + " is not a finite number > 0");
    d.target_error = in.target_error;
    if (!(set & PRT_HOMEWORK_SET_SAMPLES)) d.samples = 0;  // the cap: prt_bake's, not PRTSampleCount
  }
  if (set & PRT_HOMEWORK_SET_MIN_SAMPLES) {
    require(in.min_samples >= 1, "prt_homework_bake_desc.min_samples is 0, not >= 1");
    d.min_samples = in.min_samples;
  }
  require(in.error_map == 0 || in.error_map == 1,
          "prt_homework_bake_desc.error_map " + std::to_string(in.error_map) + " is not 0 or 1");
  if (set & PRT_HOMEWORK_SET_ALBEDO) rho[0] = in.albedo[0], rho[1] = in.albedo[1], rho[2] = in.albedo[2];
  if (set & PRT_HOMEWORK_SET_LAYOUT) std::memcpy(&p.layout, &in.layout, sizeof p.layout);
  if (set & PRT_HOMEWORK_SET_LDR) std::memcpy(&p.ldr, &in.ldr, sizeof p.ldr);
  std::memcpy(&d.precision, &in.transport_precision, sizeof d.precision);
  r.type = d.type;

  // Settings that the type would ignore are errors, not silently dropped.
  if ((set & PRT_HOMEWORK_SET_BOUNCES) && d.type != PRT_TRANSPORT_INTERREFLECTED) {
    r.rejected = PRT_HOMEWORK_SET_BOUNCES;
    prt::fail(PRT_ERROR_INVALID_ARGUMENT, std::string("prt_homework_bake_desc.bounces applies to interreflected "
                                                      "transport only (this bake is ") + transport_type_name(d.type) + ")");
  }
  if (d.type == PRT_TRANSPORT_UNSHADOWED) {
    // An automatic order is what target_error chooses then; the closed form has no error to target.
    if (auto_order) d.target_error = 0;
    const std::pair<uint32_t, const char*> sampling[] = {{PRT_HOMEWORK_SET_SAMPLES, "samples"},
                                                         {PRT_HOMEWORK_SET_SAMPLER, "sampler"},
                                                         {PRT_HOMEWORK_SET_ESTIMATOR, "estimator"},
                                                         {PRT_HOMEWORK_SET_SEED, "seed"},
                                                         {PRT_HOMEWORK_SET_TARGET_ERROR, "target_error"},
                                                         {PRT_HOMEWORK_SET_MIN_SAMPLES, "min_samples"}};
    for (const auto& [bit, name] : sampling)
      if ((set & bit) && !(auto_order && bit == PRT_HOMEWORK_SET_TARGET_ERROR)) {
        r.rejected = bit;
        prt::fail(PRT_ERROR_INVALID_ARGUMENT, std::string("prt_homework_bake_desc.") + name +
                                                  " does not apply to unshadowed transport (its closed form casts "
                                                  "no rays)");
      }
  }
  if ((set & PRT_HOMEWORK_SET_MIN_SAMPLES) && !(set & PRT_HOMEWORK_SET_TARGET_ERROR)) {
    r.rejected = PRT_HOMEWORK_SET_MIN_SAMPLES;
    prt::fail(PRT_ERROR_INVALID_ARGUMENT, "prt_homework_bake_desc.min_samples applies with target_error only (the "
                                          "pilot's samples per vertex)");
  }
  d.albedo[0] = rho[0], d.albedo[1] = rho[1], d.albedo[2] = rho[2];

  // The output folder first: created when its parent exists, and checked that files can be
  // created and renamed there, so that a bake never ends in "cannot write".
  Handles h;
  r.stage = PRT_HOMEWORK_STAGE_OUTPUT_DIR;
  check(prt_output_set_create(ctx, out_dir.c_str(), &h.set));
  std::memcpy(r.output_dir, out_dir.c_str(), out_dir.size() + 1);

  r.stage = PRT_HOMEWORK_STAGE_PROJECT;
  say(PRT_HOMEWORK_MESSAGE_STAGE, "projecting " + env);
  size_t n = 0;
  // The light at order, windowed; the projection's warnings but its ringing one, which the
  // window's call leaves again when the light written rings (window none).
  std::vector<double> light;
  auto project = [&](int order) {
    p.order = order;
    light.assign(3 * size_t(prt_sh_count(order)), 0.0);
    check(prt_env_project_file(ctx, env.c_str(), &p, light.data()));
    std::vector<std::string> warnings;
    auto collect = [&](bool ringing) {
      check(prt_context_warning_count(ctx, &n));
      for (size_t i = 0; i < n; ++i) {
        const char* w = nullptr;
        check(prt_context_warning(ctx, i, &w));
        if ((std::strncmp(w, "ringing: ", 9) == 0) == ringing) warnings.push_back(w);
      }
    };
    collect(false);
    check(prt_light_window(ctx, order, window, in.window_width, light.data(), nullptr, &r.window_parameter));
    collect(true);
    for (const std::string& w : warnings)
      say(PRT_HOMEWORK_MESSAGE_WARNING, w + (window == PRT_WINDOW_NONE && w.rfind("ringing: ", 0) == 0
                                                  ? " (prt bake --window; prt_homework_bake_desc.window)"
                                                  : ""));
  };
  // The reference for the truncation error: the light at max_order, unwindowed.
  std::vector<double> reference;
  if (measure) {
    p.order = max_order;
    reference.assign(3 * size_t(prt_sh_count(max_order)), 0.0);
    check(prt_env_project_file(ctx, env.c_str(), &p, reference.data()));
  }
  if (!auto_order) project(d.order);

  r.stage = PRT_HOMEWORK_STAGE_LOAD;
  say(PRT_HOMEWORK_MESSAGE_STAGE, "loading " + mesh);
  check(prt_scene_create(ctx, &h.scene));
  prt_mesh_load_desc load = {sizeof load};
  load.asset_root = in.asset_root;
  check(prt_scene_load_mesh_with(h.scene, mesh.c_str(), &load, nullptr));
  // What the loader dropped or repaired (for Mary: its missing Marry.mtl): shown, not fatal.
  check(prt_scene_warning_count(h.scene, &n));
  for (size_t i = 0; i < n; ++i) {
    const char* w = nullptr;
    check(prt_scene_warning(h.scene, i, &w));
    say(PRT_HOMEWORK_MESSAGE_WARNING, w);
  }
  check(prt_scene_vertex_count(h.scene, &r.vertex_count));
  say(PRT_HOMEWORK_MESSAGE_STAGE, "building the BVH (" + std::to_string(r.vertex_count) + " vertices)");
  check(prt_scene_commit(h.scene));

  r.truncation_error = -1;
  if (measure) {
    say(PRT_HOMEWORK_MESSAGE_STAGE, "measuring the truncation error against order " + std::to_string(max_order));
    const Truncation t = truncation_errors(h.scene, d, r.vertex_count, reference, max_order);
    r.truncation_vertices = t.vertices;
    if (auto_order) {
      d.order = max_order;
      for (int k = 0; k <= max_order; ++k)
        if (t.error[size_t(k)] <= in.target_error) {
          d.order = k;
          break;
        }
    }
    r.truncation_error = t.error[size_t(d.order)];
    char num[64];
    std::snprintf(num, sizeof num, "%.2e", r.truncation_error);
    std::string text = "order " + std::to_string(d.order) + (auto_order ? " (auto)" : "") + ": the exit radiance of " +
                       std::to_string(t.vertices) + " sampled vertices is within " + num + " of order " +
                       std::to_string(max_order) + "'s (relative RMS";
    if (auto_order) {
      std::snprintf(num, sizeof num, "%.3g", in.target_error);
      text += std::string(", target ") + num;
      if (d.order == max_order && max_order > 0 && t.error[size_t(max_order - 1)] > in.target_error)
        text += "; not met below max_order, which bounds the order";
    }
    text += ")";
    say(PRT_HOMEWORK_MESSAGE_NOTE, text);
    if (auto_order) {
      r.stage = PRT_HOMEWORK_STAGE_PROJECT;
      project(d.order);
      r.stage = PRT_HOMEWORK_STAGE_LOAD;
    }
  }
  r.order = d.order;

  r.stage = PRT_HOMEWORK_STAGE_BAKE;
  say(PRT_HOMEWORK_MESSAGE_STAGE, "baking");
  d.progress = in.progress;
  d.progress_user = in.progress_user;
  const auto t0 = std::chrono::steady_clock::now();
  if (texels) {
    d.units = PRT_UNITS_RADIANCE;  // the EXR's: albedo/pi applied per texel, interpolated
    check(prt_bake_texels(h.scene, &d, &td, &h.radiance));
  } else if (in.bake) {
    const prt_status s = in.bake(in.bake_user, h.scene, &d, &h.geometric);
    if (s != PRT_OK) {
      prt_transport_destroy(h.geometric);
      h.geometric = nullptr;
      if (!prt::api::error_slot(ctx).empty()) throw Reported{s};
      const int v = enum_int(s);
      prt::fail(v > 0 && v <= PRT_ERROR_INTERNAL ? s : PRT_ERROR_INTERNAL,
                std::string("prt_homework_bake_desc.bake returned ") + prt_status_string(s));
    }
    require(h.geometric != nullptr, "prt_homework_bake_desc.bake returned PRT_OK and no transport");
    const prt_transport& g = *h.geometric;
    require(g.vertex_count == r.vertex_count && g.order == d.order && g.units == PRT_UNITS_GEOMETRIC && g.type == d.type,
            "prt_homework_bake_desc.bake returned a transport of " + std::to_string(g.vertex_count) + " vertices, order " +
                std::to_string(g.order) + ", type " + transport_type_name(g.type) + (g.units == PRT_UNITS_GEOMETRIC ? "" : ", radiance units") +
                "; the bake is of " + std::to_string(r.vertex_count) + " vertices, order " + std::to_string(d.order) +
                ", type " + transport_type_name(d.type) + ", geometric units");
  } else {
    check(prt_bake(h.scene, &d, &h.geometric));
  }
  r.bake_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // What the bake found (a target_error it could not reach within the cap), before the next call
  // clears it.
  check(prt_context_warning_count(ctx, &n));
  for (size_t i = 0; i < n; ++i) {
    const char* w = nullptr;
    check(prt_context_warning(ctx, i, &w));
    say(PRT_HOMEWORK_MESSAGE_WARNING, w);
  }
  // Radiance units for the binary file (albedo applied); the homework's files as it has them.
  if (!texels) check(prt_transport_apply_albedo(h.geometric, h.scene, d.albedo, &h.radiance));
  prt_transport* baked = texels ? h.radiance : h.geometric;
  prt_transport_info info = {sizeof info};
  check(prt_transport_get(baked, &info));
  r.channels = info.channels;
  r.stats = prt_bake_stats{sizeof r.stats};
  check(prt_transport_stats(baked, &r.stats));

  // One set: every file is written to a temporary beside it, and the set replaces the old
  // files together at commit (under a lock on the folder), or not at all.
  r.stage = PRT_HOMEWORK_STAGE_WRITE;
  say(PRT_HOMEWORK_MESSAGE_STAGE, "writing " + out_dir);
  auto staged = [&](const char* name) {
    const char* path = nullptr;
    check(prt_output_set_stage(h.set, name, &path));
    return std::string(path);
  };
  uint32_t files = PRT_HOMEWORK_FILE_LIGHT | (texels ? PRT_HOMEWORK_FILE_TEXELS_EXR : PRT_HOMEWORK_FILE_PRTT);
  check(prt_light_write(ctx, light.data(), d.order, staged("light.txt").c_str()));
  if (texels) {
    check(prt_transport_write_exr(ctx, h.radiance, staged("transport_texels.exr").c_str()));
  } else if (info.channels == 1) {
    check(prt_transport_write_homework(ctx, h.geometric, h.scene, staged("transport.txt").c_str()));
    files |= PRT_HOMEWORK_FILE_TRANSPORT_TXT;
  } else {
    say(PRT_HOMEWORK_MESSAGE_NOTE, "no transport.txt (the homework's format has one channel; this coloured "
                                   "interreflection has three: see transport.prtt)");
    if (access((out_dir + "/transport.txt").c_str(), F_OK) == 0)
      say(PRT_HOMEWORK_MESSAGE_WARNING, out_dir + "/transport.txt is left from another run");
  }
  if (texels) {
    // light.txt and the EXR only.
  } else if (in.error_map) {
    prt_transport_info ri = {sizeof ri};
    check(prt_transport_get(h.radiance, &ri));
    if (!ri.std_error && ri.vertex_count > 0)
      prt::fail(PRT_ERROR_INVALID_ARGUMENT, std::string("prt_homework_bake_desc.error_map: this ") + transport_type_name(d.type) +
                                                " bake estimated no standard errors to write as an error map");
    check(prt_transport_write_error_map(ctx, h.radiance, staged("transport.prtt").c_str()));
    files |= PRT_HOMEWORK_FILE_ERROR_MAP;
  } else {
    check(prt_transport_write(ctx, h.radiance, staged("transport.prtt").c_str()));
  }
  if (in.light) std::memcpy(in.light, light.data(), light.size() * sizeof(double));  // outputs may use it
  if (in.outputs) {
    auto so_far = std::make_unique<prt_homework_bake_result>(r);  // 4 KiB: not on the stack
    so_far->files = files;
    so_far->scene = h.scene;  // borrowed for the call
    const prt_status s = in.outputs(in.outputs_user, h.set, so_far.get(), h.geometric, h.radiance);
    if (s != PRT_OK) {
      if (!prt::api::error_slot(ctx).empty()) throw Reported{s};
      const int v = enum_int(s);
      prt::fail(v > 0 && v <= PRT_ERROR_INTERNAL ? s : PRT_ERROR_INTERNAL,
                std::string("prt_homework_bake_desc.outputs returned ") + prt_status_string(s));
    }
  }
  check(prt_output_set_commit(h.set));
  r.files = files;
  r.stage = PRT_HOMEWORK_STAGE_DONE;
  if (in.keep) {
    r.scene = h.scene, r.transport = h.geometric, r.radiance = h.radiance;
    h.scene = nullptr, h.geometric = nullptr, h.radiance = nullptr;
  }
}

}  // namespace

extern "C" {

PRT_API prt_status prt_homework_bake(prt_context* ctx, const prt_homework_bake_desc* desc,
                                     prt_homework_bake_result* result) {
  if (!ctx) return guard(nullptr, [] { require(false, "ctx is NULL"); });
  auto r = std::make_unique<prt_homework_bake_result>();  // 4 KiB: not on the stack
  std::memset(r.get(), 0, sizeof *r);
  r->size = sizeof *r;
  const prt_status s = guard(ctx, [&] {
    if (result) prt::api::desc_size(result);
    require(desc != nullptr, "desc is NULL");
    const prt_homework_bake_desc d = read_desc(desc);
    require(!d.keep || (result && result->size >= offsetof(prt_homework_bake_result, radiance) + sizeof result->radiance),
            "prt_homework_bake_desc.keep needs a result that has the scene, transport and radiance fields");
    bake(ctx, d, *r);
  });
  if (result) {
    // Written on failure too; a bad size was refused above and leaves the struct as it was.
    bool ok = true;
    try {
      prt::api::desc_size(result);
    } catch (...) {
      ok = false;
    }
    if (ok) prt::api::write_desc(result, *r);
  }
  return s;
}

}  // extern "C"
