// `prt bake`: the homework's bake (prt_homework.h's job). Its options are the library's table
// (prt_homework_option_get), spelled as flags; the library checks them, runs the bake, writes
// every file and gives the summary line; this file only parses, shows progress and prints.
#include <unistd.h>

#include <cstdio>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "prt_homework.h"

namespace prt_cli {

namespace {

int progress_bar(void* user, double fraction) {
  auto* last = static_cast<int*>(user);
  const int pct = int(fraction * 100.0 + 0.5);
  if (pct == *last) return 0;
  *last = pct;
  const int width = 40, filled = pct * width / 100;
  std::fprintf(stderr, "\r[%.*s%*s] %3d%%", filled, "########################################", width - filled, "", pct);
  if (pct >= 100) std::fprintf(stderr, "\n");
  std::fflush(stderr);
  return 0;
}

// Stages are shown as they come (with --progress); warnings and notes once the outputs are
// written, so that an error is one line on its own (as `prt light`'s).
struct Messages {
  bool progress = false;
  std::vector<std::string> held;
};

void on_message(void* user, prt_homework_message kind, const char* text) {
  auto* m = static_cast<Messages*>(user);
  if (kind == PRT_HOMEWORK_MESSAGE_STAGE) {
    if (m->progress) std::fprintf(stderr, "prt: %s\n", text);
  } else {
    m->held.push_back(std::string("prt: ") + (kind == PRT_HOMEWORK_MESSAGE_WARNING ? "warning" : "note") + ": " + text);
  }
}

struct Job {
  prt_homework_job* job = nullptr;
  ~Job() { prt_homework_job_destroy(job); }
};

std::string job_text(const prt_homework_job* job, prt_homework_text which) {
  size_t n = 0;
  prt::check(prt_homework_job_text(job, which, nullptr, 0, &n));
  std::string text(n + 1, '\0');
  prt::check(prt_homework_job_text(job, which, text.data(), text.size(), &n));
  text.resize(n);
  return text;
}

struct Bake final : BakeCommand {
  std::string& device;
  struct Option {
    std::string name;
    bool flag = false;
    CLI::Option* cli = nullptr;
  };
  std::vector<Option> options;
  std::deque<std::string> values;  // stable addresses for CLI11
  std::deque<bool> flags;
  bool progress = false;

  explicit Bake(CLI::App& app, std::string& dev) : device(dev) {
    cmd = app.add_subcommand("bake", "Bake per-vertex transport: from prt.xml, or from --mesh and --env");
    const int n = prt_homework_option_count();
    for (int i = 0; i < n; ++i) {
      prt_homework_option_info info = {sizeof info};
      prt::check(prt_homework_option_get(i, &info));
      Option o;
      o.name = info.name;
      o.flag = info.value_name == nullptr;
      std::string names;
      if (info.positional) {
        names = "SCENE";
      } else {
        names = "--" + o.name;
        for (char& c : names)
          if (c == '_') c = '-';
        if (info.short_name) names = names + ",-" + info.short_name;
      }
      if (o.flag) {
        flags.push_back(false);
        o.cli = cmd->add_flag(names, flags.back(), info.help);
      } else {
        values.emplace_back();
        o.cli = cmd->add_option(names, values.back(), info.help)->type_name(info.value_name);
      }
      options.push_back(o);
    }
    cmd->add_flag("--progress", progress, "Show each stage and a progress bar on stderr (default: when it is a terminal)");
    cmd->add_option("--device", device, "OpenCL device");
  }

  int run() override {
    if (!progress) progress = isatty(2) != 0;
    prt::Context ctx = make_context(device);
    Job job;
    prt::check(prt_homework_job_create(ctx.get(), PRT_HOMEWORK_SPELLING_FLAGS, &job.job));
    size_t value = 0;
    for (const Option& o : options) {
      const std::string* v = o.flag ? nullptr : &values[value++];
      if (o.cli->count() == 0) continue;
      if (prt_homework_job_set(job.job, o.name.c_str(), v ? v->c_str() : nullptr) != PRT_OK)
        throw Failure(prt_last_error(ctx.get()));
    }
    Messages messages;
    messages.progress = progress;
    int last = -1;
    prt_homework_job_hooks hooks = {sizeof hooks};
    hooks.message = on_message;
    hooks.message_user = &messages;
    if (progress) hooks.progress = progress_bar, hooks.progress_user = &last;
    prt::check(prt_homework_job_set_hooks(job.job, &hooks));
    if (prt_homework_job_run(job.job, nullptr) != PRT_OK) throw Failure(prt_last_error(ctx.get()));
    for (const std::string& line : messages.held) std::fprintf(stderr, "%s\n", line.c_str());
    std::fprintf(stderr, "%s\n", job_text(job.job, PRT_HOMEWORK_TEXT_SUMMARY).c_str());
    std::fprintf(stderr, "%s\n", job_text(job.job, PRT_HOMEWORK_TEXT_WRITTEN).c_str());
    return 0;
  }
};

}  // namespace

std::unique_ptr<BakeCommand> add_bake(CLI::App& app, std::string& device) {
  return std::make_unique<Bake>(app, device);
}

}  // namespace prt_cli
