// The homework's bake (prt_homework_bake, prt_homework_job_*): settings resolved into a plan, then
// short stages that carry it out, each through prt.h's public calls.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "homework/settings.hpp"
#include "prt_homework.h"

namespace prt::homework {

// What the caller hooks into a bake (prt_homework_bake_desc's callbacks, prt_homework_job_hooks).
struct Hooks {
  prt_progress_fn progress = nullptr;
  void* progress_user = nullptr;
  prt_homework_message_fn message = nullptr;
  void* message_user = nullptr;
  prt_homework_bake_fn bake = nullptr;  // in place of prt_bake
  void* bake_user = nullptr;
  prt_homework_bake_texels_fn bake_texels = nullptr;  // in place of prt_bake_texels
  void* bake_texels_user = nullptr;
  prt_homework_outputs_fn outputs = nullptr;  // the caller's own outputs in the set
  void* outputs_user = nullptr;
  double* light = nullptr;  // gets the light's coefficients (prt_homework_bake_desc.light)
  bool keep = false;        // hand the scene and transports to the caller
};

// The settings resolved (defaults, prt.xml's values, the given ones) into what the stages call.
struct Plan {
  bool xml = false;
  std::string mesh, env, out_dir;
  prt_bake_desc bake = {sizeof(prt_bake_desc)};
  prt_project_desc project = {sizeof(prt_project_desc)};
  bool auto_order = false;
  bool measure = false;  // the truncation error: with an automatic order, or below a max_order given
  int max_order = 16;
  bool texels = false;
  prt_texel_desc texel = {sizeof(prt_texel_desc)};
};

// max_order when none is given.
constexpr int kDefaultMaxOrder = 16;

// One bake: the settings in; the result, the light and the texts out.
struct Job {
  prt_context* ctx = nullptr;
  Settings settings;
  Hooks hooks;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  std::unique_ptr<prt_homework_bake_result> result;  // 4 KiB: not on the stack
  std::vector<double> light;  // the light written (light.txt's), 3 (order+1)^2
  int rejected = -1;  // the Opt a failure names, or -1
  bool ran = false;

  Job() : result(std::make_unique<prt_homework_bake_result>()) { reset_result(); }
  void reset_result();
};

// Resolves job.settings (reading prt.xml): every setting that the bake would not use, or that
// contradicts another, is a Failure naming it as the settings' spelling does (job.rejected, and
// result.rejected for the PRT_HOMEWORK_SET_ bits).
Plan resolve(Job& job);

// The whole bake: resolve, then the stages (output folder, light, mesh, order, bake, files).
// result.stage says how far it came; Failure on the first thing that fails.
void run(Job& job);

// The texts every front end prints: the summary line ("prt: shadowed order 2: estimated error
// ..."), what was written ("prt: wrote DIR/light.txt, ..."), and the --report JSON.
std::string summary_text(const Job& job);
std::string written_text(const Job& job);
std::string report_json(const Job& job);

// The homework's prt_homework_bake_desc as Settings and Hooks (the desc's own checks: its set
// bits, the ranges of its numbers and enums).
void settings_of_desc(const prt_homework_bake_desc& in, Settings& s, Hooks& h);

}  // namespace prt::homework
