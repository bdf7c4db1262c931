// The homework's bake carried out (bake.hpp): a plan (plan.cpp) and one short stage per
// prt_homework_stage, each built on prt.h's public calls.
#include "homework/bake.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <tuple>

#include "homework/failure.hpp"
#include "homework/order.hpp"
#include "homework/text.hpp"
#include "homework/transport_txt.hpp"

namespace prt::homework {

void Job::reset_result() {
  std::memset(result.get(), 0, sizeof *result);
  result->size = sizeof *result;
}

namespace {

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

// An output of the caller's beside the bake's (report, gltf): into the bake's set when it is in
// the output folder, else into a set of its own, committed right after the bake's.
struct Extra {
  Opt option;
  std::string path, folder, name;
  prt_output_set* own = nullptr;
  bool in_own = false;
  ~Extra() { prt_output_set_destroy(own); }
};

bool same_folder(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

// Writes text to a staged temporary, every call checked; errors name `shown`, the final path.
void write_text(const std::string& staged, const std::string& text, const std::string& shown) {
  std::FILE* f = std::fopen(staged.c_str(), "wb");
  if (!f) fail(PRT_ERROR_IO, shown + ": cannot write: " + std::strerror(errno));
  errno = 0;
  bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
  int err = errno;
  if (ok && ::fsync(fileno(f)) != 0 && errno != EINVAL && errno != EROFS) ok = false, err = errno;
  if (std::fclose(f) != 0 && ok) ok = false, err = errno;
  if (!ok) fail(PRT_ERROR_IO, shown + ": cannot write: " + std::strerror(err ? err : EIO));
}

// A hook's status: its message is the context's when a call it made failed, else one naming it.
void hook_status(prt_context* ctx, prt_status s, const char* hook) {
  if (s == PRT_OK) return;
  const std::string m = prt_last_error(ctx);
  if (!m.empty()) fail(s, m);
  const int v = int(s);
  fail(v > 0 && v <= PRT_ERROR_INTERNAL ? s : PRT_ERROR_INTERNAL,
       std::string("prt_homework_bake_desc.") + hook + " returned " + prt_status_string(s));
}

// Where the ringing warning points to its fix.
std::string window_hint(Spelling s) {
  return pick(s, "prt_homework_bake_desc.window", "prt bake --window", "window=");
}

class Stages {
 public:
  Stages(Job& job, Plan& plan) : job_(job), p_(plan), r_(*job.result), ctx_(job.ctx) {}

  void run() {
    open_outputs();
    if (p_.measure) project_reference();
    if (!p_.auto_order) project(p_.bake.order);
    load();
    if (p_.measure) choose_order();
    r_.order = p_.bake.order;
    bake();
    write();
    r_.stage = PRT_HOMEWORK_STAGE_DONE;
    if (job_.hooks.keep) {
      r_.scene = h_.scene, r_.transport = h_.geometric, r_.radiance = h_.radiance;
      h_.scene = nullptr, h_.geometric = nullptr, h_.radiance = nullptr;
    }
  }

 private:
  void say(prt_homework_message kind, const std::string& text) {
    if (kind == PRT_HOMEWORK_MESSAGE_WARNING) ++r_.warning_count;
    if (job_.hooks.message) job_.hooks.message(job_.hooks.message_user, kind, text.c_str());
  }
  void check(prt_status s) { homework::check(ctx_, s); }

  // The context's warnings of the last call, each with its kind.
  std::vector<std::pair<prt_warning_kind, std::string>> context_warnings() {
    size_t n = 0;
    check(prt_context_warning_count(ctx_, &n));
    std::vector<std::pair<prt_warning_kind, std::string>> out;
    for (size_t i = 0; i < n; ++i) {
      const char* w = nullptr;
      prt_warning_kind kind = PRT_WARNING_OTHER;
      check(prt_context_warning(ctx_, i, &w));
      check(prt_context_warning_kind(ctx_, i, &kind));
      out.emplace_back(kind, w);
    }
    return out;
  }

  // The output folders first: created when their parent exists, and checked that files can be
  // created and renamed there, so that a bake never ends in "cannot write".
  void open_outputs() {
    r_.stage = PRT_HOMEWORK_STAGE_OUTPUT_DIR;
    const Settings& s = job_.settings;
    for (Opt o : {kReport, kGltf}) {
      if (!s.has(o)) continue;
      auto e = std::make_unique<Extra>();
      e->option = o;
      e->path = o == kReport ? s.report : s.gltf;
      std::tie(e->folder, e->name) = split_path(e->path);
      check(prt_output_set_create(ctx_, e->folder.c_str(), &e->own));
      extras_.push_back(std::move(e));
    }
    check(prt_output_set_create(ctx_, p_.out_dir.c_str(), &h_.set));
    std::memcpy(r_.output_dir, p_.out_dir.c_str(), p_.out_dir.size() + 1);
  }

  // The light at `order`, windowed; the projection's warnings but its ringing one, which the
  // window's call leaves again when the light written rings (window none).
  void project(int order) {
    r_.stage = PRT_HOMEWORK_STAGE_PROJECT;
    say(PRT_HOMEWORK_MESSAGE_STAGE, "projecting " + p_.env);
    p_.project.order = order;
    job_.light.assign(3 * size_t(prt_sh_count(order)), 0.0);
    check(prt_env_project_file(ctx_, p_.env.c_str(), &p_.project, job_.light.data()));
    std::vector<std::string> warnings;
    for (const auto& [kind, w] : context_warnings())
      if (kind != PRT_WARNING_RINGING) warnings.push_back(w);
    const Settings& s = job_.settings;
    check(prt_light_window(ctx_, order, s.window, s.window_width, job_.light.data(), nullptr, &r_.window_parameter));
    for (const auto& [kind, w] : context_warnings())
      if (kind == PRT_WARNING_RINGING)
        warnings.push_back(w + (s.window == PRT_WINDOW_NONE ? " (" + window_hint(s.spelling) + ")" : ""));
    for (const std::string& w : warnings) say(PRT_HOMEWORK_MESSAGE_WARNING, w);
  }

  void load() {
    r_.stage = PRT_HOMEWORK_STAGE_LOAD;
    say(PRT_HOMEWORK_MESSAGE_STAGE, "loading " + p_.mesh);
    check(prt_scene_create(ctx_, &h_.scene));
    prt_mesh_load_desc load = {sizeof load};
    const Settings& s = job_.settings;
    load.asset_root = s.has(kAssetRoot) ? s.asset_root.c_str() : nullptr;
    check(prt_scene_load_mesh_with(h_.scene, p_.mesh.c_str(), &load, nullptr));
    // What the loader dropped or repaired (for Mary: its missing Marry.mtl): shown, not fatal.
    size_t n = 0;
    check(prt_scene_warning_count(h_.scene, &n));
    for (size_t i = 0; i < n; ++i) {
      const char* w = nullptr;
      check(prt_scene_warning(h_.scene, i, &w));
      say(PRT_HOMEWORK_MESSAGE_WARNING, w);
    }
    check(prt_scene_vertex_count(h_.scene, &r_.vertex_count));
    say(PRT_HOMEWORK_MESSAGE_STAGE, "building the BVH (" + std::to_string(r_.vertex_count) + " vertices)");
    check(prt_scene_commit(h_.scene));
    r_.truncation_error = -1;
  }

  // The reference of the truncation error: the light at max_order, unwindowed.
  void project_reference() {
    r_.stage = PRT_HOMEWORK_STAGE_PROJECT;
    prt_project_desc unwindowed = p_.project;
    unwindowed.order = p_.max_order;
    reference_.assign(3 * size_t(prt_sh_count(p_.max_order)), 0.0);
    check(prt_env_project_file(ctx_, p_.env.c_str(), &unwindowed, reference_.data()));
  }

  // The truncation error against max_order: the order it chooses (auto), or the one measured.
  void choose_order() {
    const int max_order = p_.max_order;
    const double target = job_.settings.target_error;
    say(PRT_HOMEWORK_MESSAGE_STAGE, "measuring the truncation error against order " + std::to_string(max_order));
    const Truncation t = truncation_errors(ctx_, h_.scene, p_.bake, r_.vertex_count, reference_, max_order);
    r_.truncation_vertices = t.vertices;
    int& order = p_.bake.order;
    if (p_.auto_order) {
      order = max_order;
      for (int k = 0; k <= max_order; ++k)
        if (t.error[size_t(k)] <= target) {
          order = k;
          break;
        }
    }
    r_.truncation_error = t.error[size_t(order)];
    char num[64];
    std::snprintf(num, sizeof num, "%.2e", r_.truncation_error);
    std::string text = "order " + std::to_string(order) + (p_.auto_order ? " (auto)" : "") +
                       ": the exit radiance of " + std::to_string(t.vertices) + " sampled vertices is within " + num +
                       " of order " + std::to_string(max_order) + "'s (relative RMS";
    if (p_.auto_order) {
      std::snprintf(num, sizeof num, "%.3g", target);
      text += std::string(", target ") + num;
      if (order == max_order && max_order > 0 && t.error[size_t(max_order - 1)] > target)
        text += "; not met below max_order, which bounds the order";
    }
    say(PRT_HOMEWORK_MESSAGE_NOTE, text + ")");
    if (p_.auto_order) {
      project(order);
      r_.stage = PRT_HOMEWORK_STAGE_LOAD;
    }
  }

  // A bake hook's result: its transport destroyed when it failed, its status named, PRT_OK
  // without a transport an error.
  void taken(prt_status s, prt_transport*& out, const char* hook) {
    if (s != PRT_OK) {
      prt_transport_destroy(out);
      out = nullptr;
    }
    hook_status(ctx_, s, hook);
    require(out != nullptr, std::string("prt_homework_bake_desc.") + hook + " returned PRT_OK and no transport");
  }

  // The caller's prt_bake_texels (prt.distributed's): its transport checked against the atlas.
  void bake_texels_hooked(const prt_bake_desc& d) {
    taken(job_.hooks.bake_texels(job_.hooks.bake_texels_user, h_.scene, &d, &p_.texel, &h_.radiance), h_.radiance,
          "bake_texels");
    prt_transport_info g = {sizeof g};
    check(prt_transport_get(h_.radiance, &g));
    require(g.texel_width == p_.texel.width && g.texel_height == p_.texel.height && g.order == d.order &&
                g.units == PRT_UNITS_RADIANCE,
            "prt_homework_bake_desc.bake_texels returned a transport of " + std::to_string(g.texel_width) + " x " +
                std::to_string(g.texel_height) + " texels, order " + std::to_string(g.order) +
                (g.units == PRT_UNITS_RADIANCE ? "" : ", geometric units") + "; the bake is of " +
                std::to_string(p_.texel.width) + " x " + std::to_string(p_.texel.height) + " texels, order " +
                std::to_string(d.order) + ", radiance units");
  }

  void bake() {
    r_.stage = PRT_HOMEWORK_STAGE_BAKE;
    say(PRT_HOMEWORK_MESSAGE_STAGE, "baking");
    prt_bake_desc& d = p_.bake;
    d.progress = job_.hooks.progress;
    d.progress_user = job_.hooks.progress_user;
    const auto t0 = std::chrono::steady_clock::now();
    if (p_.texels) {
      d.units = PRT_UNITS_RADIANCE;  // the EXR's: albedo/pi applied per texel, interpolated
      if (job_.hooks.bake_texels)
        bake_texels_hooked(d);
      else
        check(prt_bake_texels(h_.scene, &d, &p_.texel, &h_.radiance));
    } else if (job_.hooks.bake) {
      taken(job_.hooks.bake(job_.hooks.bake_user, h_.scene, &d, &h_.geometric), h_.geometric, "bake");
      prt_transport_info g = {sizeof g};
      prt_bake_stats gs = {sizeof gs};
      check(prt_transport_get(h_.geometric, &g));
      check(prt_transport_stats(h_.geometric, &gs));
      require(g.vertex_count == r_.vertex_count && g.order == d.order && g.units == PRT_UNITS_GEOMETRIC &&
                  gs.type == d.type,
              "prt_homework_bake_desc.bake returned a transport of " + std::to_string(g.vertex_count) +
                  " vertices, order " + std::to_string(g.order) + ", type " + type_name(gs.type) +
                  (g.units == PRT_UNITS_GEOMETRIC ? "" : ", radiance units") + "; the bake is of " +
                  std::to_string(r_.vertex_count) + " vertices, order " + std::to_string(d.order) + ", type " +
                  type_name(d.type) + ", geometric units");
    } else {
      check(prt_bake(h_.scene, &d, &h_.geometric));
    }
    r_.bake_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // What the bake found (a target_error it could not reach within the cap), before the next
    // call clears it.
    for (const auto& [kind, w] : context_warnings()) say(PRT_HOMEWORK_MESSAGE_WARNING, w);
    // Radiance units for the binary file (albedo applied); the homework's files as it has them.
    if (!p_.texels) check(prt_transport_apply_albedo(h_.geometric, h_.scene, d.albedo, &h_.radiance));
    prt_transport* baked = p_.texels ? h_.radiance : h_.geometric;
    prt_transport_info info = {sizeof info};
    check(prt_transport_get(baked, &info));
    r_.channels = info.channels;
    r_.stats = prt_bake_stats{sizeof r_.stats};
    check(prt_transport_stats(baked, &r_.stats));
  }

  std::string staged(prt_output_set* set, const std::string& name) {
    const char* path = nullptr;
    check(prt_output_set_stage(set, name.c_str(), &path));
    return path;
  }

  // One set: every file is written to a temporary beside it, and the set replaces the old files
  // together at commit (under a lock on the folder), or not at all.
  void write() {
    r_.stage = PRT_HOMEWORK_STAGE_WRITE;
    const std::string& dir = p_.out_dir;
    const Settings& s = job_.settings;
    say(PRT_HOMEWORK_MESSAGE_STAGE, "writing " + dir);
    uint32_t files = PRT_HOMEWORK_FILE_LIGHT | (p_.texels ? PRT_HOMEWORK_FILE_TEXELS_EXR : PRT_HOMEWORK_FILE_PRTT);
    const int order = p_.bake.order;
    check(prt_light_write(ctx_, job_.light.data(), order, staged(h_.set, "light.txt").c_str()));
    if (p_.texels) {
      check(prt_transport_write_exr(ctx_, h_.radiance, staged(h_.set, "transport_texels.exr").c_str()));
    } else if (r_.channels == 1) {
      write_transport_txt(ctx_, h_.geometric, h_.scene, staged(h_.set, "transport.txt"));
      files |= PRT_HOMEWORK_FILE_TRANSPORT_TXT;
    } else {
      say(PRT_HOMEWORK_MESSAGE_NOTE, "no transport.txt (the homework's format has one channel; this coloured "
                                     "interreflection has three: see transport.prtt)");
      if (access((dir + "/transport.txt").c_str(), F_OK) == 0)
        say(PRT_HOMEWORK_MESSAGE_WARNING, dir + "/transport.txt is left from another run");
    }
    if (p_.texels) {
      // light.txt and the EXR only.
    } else if (s.error_map) {
      prt_transport_info ri = {sizeof ri};
      check(prt_transport_get(h_.radiance, &ri));
      if (!ri.std_error && ri.vertex_count > 0)
        fail(PRT_ERROR_INVALID_ARGUMENT, spell(s.spelling, kErrorMap) + ": this " + type_name(p_.bake.type) +
                                             " bake estimated no standard errors to write as an error map");
      check(prt_transport_write_error_map(ctx_, h_.radiance, staged(h_.set, "transport.prtt").c_str()));
      files |= PRT_HOMEWORK_FILE_ERROR_MAP;
    } else {
      check(prt_transport_write(ctx_, h_.radiance, staged(h_.set, "transport.prtt").c_str()));
    }
    if (job_.hooks.light) std::memcpy(job_.hooks.light, job_.light.data(), job_.light.size() * sizeof(double));
    r_.files = files;  // what the report and the caller's outputs see; 0 again unless committed
    try {
      write_extras();
      if (job_.hooks.outputs) {
        auto so_far = std::make_unique<prt_homework_bake_result>(r_);
        so_far->scene = h_.scene;  // borrowed for the call
        hook_status(ctx_,
                    job_.hooks.outputs(job_.hooks.outputs_user, h_.set, so_far.get(), h_.geometric, h_.radiance),
                    "outputs");
      }
    } catch (...) {
      r_.files = 0;
      throw;
    }
    r_.files = 0;
    check(prt_output_set_commit(h_.set));
    r_.files = files;
    for (auto& e : extras_)
      if (e->in_own) check(prt_output_set_commit(e->own));
  }

  void write_extras() {
    const Settings& s = job_.settings;
    for (auto& e : extras_) {
      const std::string opt = spell(s.spelling, e->option);
      std::string path;
      if (same_folder(e->folder, p_.out_dir)) {
        for (const char* mine : {"light.txt", "transport.txt", "transport.prtt", "transport_texels.exr"})
          if (e->name == mine)
            fail(PRT_ERROR_INVALID_ARGUMENT,
                 opt + " " + e->path + " would replace the bake's own " + p_.out_dir + "/" + mine);
        path = staged(h_.set, e->name);
      } else {
        path = staged(e->own, e->name);
        e->in_own = true;
      }
      if (e->option == kReport) {
        write_text(path, report_json(job_), e->path);
        continue;
      }
      // A texel bake's asset names its light map, transport_texels.exr, relative to the asset.
      const std::string image =
          p_.texels ? std::filesystem::absolute(p_.out_dir + "/transport_texels.exr")
                          .lexically_normal()
                          .lexically_relative(std::filesystem::absolute(e->folder.empty() ? "." : e->folder).lexically_normal())
                          .generic_string()
                    : std::string();
      const prt_status st = p_.texels ? prt_transport_write_gltf_texels(ctx_, h_.radiance, h_.scene, job_.light.data(),
                                                                        p_.bake.order, image.c_str(), path.c_str())
                                      : prt_transport_write_gltf(ctx_, h_.radiance, h_.scene, job_.light.data(),
                                                                 p_.bake.order, path.c_str());
      if (st != PRT_OK) {  // named by the path the caller gave, not the temporary's
        std::string m = prt_last_error(ctx_);
        const size_t at = m.find(path);
        if (at != std::string::npos) m.replace(at, path.size(), e->path);
        fail(st, opt + ": " + m);
      }
    }
  }

  Job& job_;
  Plan& p_;
  prt_homework_bake_result& r_;
  prt_context* ctx_;
  Handles h_;
  std::vector<std::unique_ptr<Extra>> extras_;
  std::vector<double> reference_;
};

}  // namespace

void run(Job& job) {
  job.reset_result();
  job.rejected = -1;
  job.ran = true;
  job.result->stage = PRT_HOMEWORK_STAGE_SETTINGS;
  Plan plan = resolve(job);
  Stages(job, plan).run();
}

}  // namespace prt::homework
