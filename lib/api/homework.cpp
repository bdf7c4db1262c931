// The C boundary of prt_homework.h: each entry point checks its arguments and calls lib/homework,
// the homework's client module (which includes only the public headers and fails with
// homework::Failure, caught here into the context's error).
#include <cstring>
#include <memory>
#include <string>

#include "api/boundary.hpp"
#include "api/desc.hpp"
#include "homework/bake.hpp"
#include "homework/failure.hpp"
#include "homework/transport_txt.hpp"
#include "homework/xml.hpp"
#include "prt_homework.h"

namespace prt::api {

#define F_(f) PRT_DESC_FIELD(S_, f)
#define S_ prt_homework_bake_desc
PRT_DESC_LAYOUT(S_, F_(size), F_(scene_xml), F_(mesh), F_(env), F_(output_dir), F_(set), F_(order), F_(type),
                F_(bounces), F_(samples), F_(sampler), F_(estimator), F_(seed), F_(albedo), F_(layout), F_(ldr),
                F_(precision), F_(transport_precision), F_(progress), F_(progress_user), F_(message),
                F_(message_user), F_(light), F_(keep), F_(target_error), F_(min_samples), F_(error_map), F_(outputs),
                F_(outputs_user), F_(window), F_(window_width), F_(max_order), F_(texel_width), F_(texel_height),
                F_(uv_set), F_(gutter), F_(bake), F_(bake_user), F_(asset_root), F_(denoise), F_(bake_texels),
                F_(bake_texels_user));
#undef S_
#define S_ prt_homework_bake_result
PRT_DESC_LAYOUT(S_, F_(size), F_(stage), F_(rejected), F_(type), F_(channels), F_(vertex_count), F_(bake_seconds),
                F_(files), F_(warning_count), F_(output_dir), F_(scene), F_(transport), F_(radiance), F_(stats), F_(order),
                F_(truncation_error), F_(truncation_vertices), F_(window_parameter));
#undef S_
#define S_ prt_homework_scene
PRT_DESC_LAYOUT(S_, F_(size), F_(type), F_(bounce), F_(sample_count), F_(cubemap), F_(mesh), F_(has_albedo),
                F_(albedo));
#undef S_
#define S_ prt_homework_option_info
PRT_DESC_LAYOUT(S_, F_(size), F_(name), F_(field), F_(short_name), F_(positional), F_(value_name), F_(help));
#undef S_
#define S_ prt_homework_job_hooks
PRT_DESC_LAYOUT(S_, F_(size), F_(progress), F_(progress_user), F_(message), F_(message_user), F_(bake), F_(bake_user),
                F_(keep), F_(bake_texels), F_(bake_texels_user));
#undef S_
#undef F_
static_assert(desc_layout_complete<prt_homework_scene>() && desc_layout_complete<prt_homework_bake_desc>() && desc_layout_complete<prt_homework_bake_result>() &&
                  desc_layout_complete<prt_homework_option_info>() && desc_layout_complete<prt_homework_job_hooks>(),
              "a descriptor's field table (DescLayout) does not match prt_homework.h");

}  // namespace prt::api

struct prt_homework_job {
  prt::homework::Job job;
};

namespace {

using prt::api::require;

// guard() for lib/homework: its Failure is a status and a message like prt::Error's.
template <typename F>
prt_status homework_guard(prt_context* ctx, F&& body) {
  return prt::api::guard(ctx, [&] {
    try {
      body();
    } catch (const prt::homework::Failure& f) {
      prt::fail(f.status(), f.what());
    }
  });
}

// The result written back on failure too; a bad size was refused before and leaves it as it was.
void write_result(prt_homework_bake_result* result, const prt_homework_bake_result& r) {
  if (!result) return;
  try {
    prt::api::desc_size(result);
  } catch (...) {
    return;
  }
  prt::api::write_desc(result, r);
}

void check_keep(bool keep, const prt_homework_bake_result* result, const char* what) {
  require(!keep || (result && result->size >= offsetof(prt_homework_bake_result, radiance) + sizeof result->radiance),
          std::string(what) + " needs a result that has the scene, transport and radiance fields");
}

}  // namespace

extern "C" {

PRT_API prt_status prt_homework_scene_read(prt_context* ctx, const char* path, prt_homework_scene* out) {
  return homework_guard(ctx, [&] {
    require(path != nullptr, "path is NULL");
    require(out != nullptr, "out is NULL");
    prt::api::check_desc(out);
    const prt::homework::HomeworkScene hs = prt::homework::read_homework_scene(path);
    auto full = std::make_unique<prt_homework_scene>();  // 8 KiB: not on the stack
    prt::homework::homework_scene_to_c(hs, path, *full);
    prt::api::write_desc(out, *full);
  });
}

PRT_API prt_status prt_transport_write_homework(prt_context* ctx, const prt_transport* t, const prt_scene* scene,
                                               const char* path) {
  return homework_guard(ctx, [&] {
    require(path != nullptr, "path is NULL");
    prt::homework::write_transport_txt(ctx, t, scene, path);
  });
}

PRT_API prt_status prt_transport_read_homework(prt_context* ctx, const char* path, const prt_scene* scene,
                                              prt_transport** out) {
  return homework_guard(ctx, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    require(path != nullptr, "path is NULL");
    require(scene != nullptr, "scene is NULL");
    *out = prt::homework::read_transport_txt(path, scene);
  });
}

PRT_API prt_status prt_homework_bake(prt_context* ctx, const prt_homework_bake_desc* desc,
                                     prt_homework_bake_result* result) {
  if (!ctx) return prt::api::null_handle("ctx");
  prt::homework::Job job;
  job.ctx = ctx;
  const prt_status s = homework_guard(ctx, [&] {
    if (result) prt::api::desc_size(result);
    require(desc != nullptr, "desc is NULL");
    const prt_homework_bake_desc d = prt::api::read_desc(desc);
    prt::homework::settings_of_desc(d, job.settings, job.hooks);
    check_keep(job.hooks.keep, result, "prt_homework_bake_desc.keep");
    prt::homework::run(job);
  });
  write_result(result, *job.result);
  return s;
}

PRT_API int prt_homework_option_count(void) { return prt::homework::kOptCount; }

PRT_API prt_status prt_homework_option_get(int index, prt_homework_option_info* info) {
  return homework_guard(nullptr, [&] {
    require(info != nullptr, "info is NULL");
    prt::api::desc_size(info);
    require(index >= 0 && index < prt::homework::kOptCount,
            "option index " + std::to_string(index) + " is outside 0.." + std::to_string(prt::homework::kOptCount - 1));
    const prt::homework::OptionSpec& o = prt::homework::option_spec(index);
    prt_homework_option_info full = {sizeof full};
    full.name = o.name;
    full.field = o.field;
    full.short_name = o.short_name;
    full.positional = o.positional ? 1 : 0;
    full.value_name = o.value_name;
    full.help = o.help;
    prt::api::write_desc(info, full);
  });
}

PRT_API prt_status prt_homework_job_create(prt_context* ctx, prt_homework_spelling spelling, prt_homework_job** out) {
  if (!ctx) return prt::api::null_handle("ctx");
  return homework_guard(ctx, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    const int sp = prt::api::enum_int(spelling);
    require(sp >= 0 && sp <= PRT_HOMEWORK_SPELLING_KEYWORDS, "spelling " + std::to_string(sp) + " is not a prt_homework_spelling");
    auto j = std::make_unique<prt_homework_job>();
    j->job.ctx = ctx;
    j->job.settings.spelling = prt::homework::Spelling(sp);
    *out = j.release();
  });
}

PRT_API void prt_homework_job_destroy(prt_homework_job* job) { delete job; }

PRT_API prt_status prt_homework_job_set(prt_homework_job* job, const char* name, const char* value) {
  if (!job) return prt::api::null_handle("job");
  return homework_guard(job->job.ctx, [&] {
    job->job.rejected = -1;
    require(name != nullptr, "name is NULL");
    require(!job->job.ran, "the job has run: set its options before prt_homework_job_run");
    prt::homework::set_option(job->job.settings, name, value, &job->job.rejected);
  });
}

PRT_API prt_status prt_homework_job_set_hooks(prt_homework_job* job, const prt_homework_job_hooks* hooks) {
  if (!job) return prt::api::null_handle("job");
  return homework_guard(job->job.ctx, [&] {
    require(hooks != nullptr, "hooks is NULL");
    const prt_homework_job_hooks h = prt::api::read_desc(hooks);
    prt::homework::Hooks& to = job->job.hooks;
    to.progress = h.progress, to.progress_user = h.progress_user;
    to.message = h.message, to.message_user = h.message_user;
    to.bake = h.bake, to.bake_user = h.bake_user;
    to.keep = h.keep != 0;
    to.bake_texels = h.bake_texels, to.bake_texels_user = h.bake_texels_user;
  });
}

PRT_API prt_status prt_homework_job_run(prt_homework_job* job, prt_homework_bake_result* result) {
  if (!job) return prt::api::null_handle("job");
  const prt_status s = homework_guard(job->job.ctx, [&] {
    if (result) prt::api::desc_size(result);
    require(!job->job.ran, "the job has run already (a job runs once)");
    check_keep(job->job.hooks.keep, result, "prt_homework_job_hooks.keep");
    prt::homework::run(job->job);
  });
  write_result(result, *job->job.result);
  return s;
}

PRT_API const char* prt_homework_job_rejected(const prt_homework_job* job) {
  if (!job || job->job.rejected < 0) return nullptr;
  return prt::homework::option_spec(job->job.rejected).name;
}

PRT_API prt_status prt_homework_job_light(const prt_homework_job* job, const double** rgb, int* order) {
  if (!job) return prt::api::null_handle("job");
  return homework_guard(nullptr, [&] {
    require(rgb != nullptr && order != nullptr, "rgb or order is NULL");
    require(job->job.result->stage == PRT_HOMEWORK_STAGE_DONE, "the job has not run to its end");
    *rgb = job->job.light.data();
    *order = job->job.result->order;
  });
}

PRT_API prt_status prt_homework_job_text(const prt_homework_job* job, prt_homework_text which, char* buf,
                                         size_t capacity, size_t* length) {
  if (!job) return prt::api::null_handle("job");
  return homework_guard(nullptr, [&] {
    const int w = prt::api::enum_int(which);
    require(w >= 0 && w <= PRT_HOMEWORK_TEXT_REPORT, "which " + std::to_string(w) + " is not a prt_homework_text");
    require(job->job.ran, "the job has not run");
    const std::string text = w == PRT_HOMEWORK_TEXT_SUMMARY   ? prt::homework::summary_text(job->job)
                             : w == PRT_HOMEWORK_TEXT_WRITTEN ? prt::homework::written_text(job->job)
                                                              : prt::homework::report_json(job->job);
    if (length) *length = text.size();
    if (!buf) return;
    require(capacity > text.size(), "capacity " + std::to_string(capacity) + " is below the " +
                                        std::to_string(text.size() + 1) + " bytes needed");
    std::memcpy(buf, text.c_str(), text.size() + 1);
  });
}

}  // extern "C"
