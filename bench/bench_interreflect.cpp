// Interreflection cost: bake time for B = 0 .. 4 bounces, as ratios to B = 0, and the peak
// memory of each bake (each runs in its own child process, so ru_maxrss is that bake's peak),
// on the homework scene (Mary) and on a ~70k-triangle mesh (the Stanford bunny).
// Usage: bench_interreflect [samples] [mesh...]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "prt.h"

namespace {

struct Run {
  double seconds = 0;
  long peak_kb = 0;
};

// In a child: load, commit, bake with B bounces; report time and peak RSS through a pipe.
Run run_child(const std::string& mesh, int bounces, uint32_t samples) {
  int fd[2];
  if (pipe(fd) != 0) std::exit(1);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    prt_context* ctx = nullptr;
    prt_scene* scene = nullptr;
    if (prt_context_create(nullptr, &ctx) != PRT_OK || prt_scene_create(ctx, &scene) != PRT_OK ||
        prt_scene_load_mesh(scene, mesh.c_str(), nullptr) != PRT_OK || prt_scene_commit(scene) != PRT_OK) {
      std::fprintf(stderr, "bench_interreflect: %s\n", prt_last_error(ctx));
      _exit(1);
    }
    prt_bake_desc d = {sizeof d};
    d.order = 2;
    d.type = PRT_TRANSPORT_INTERREFLECTED;
    d.bounces = bounces;
    d.samples = samples;
    d.albedo[0] = d.albedo[1] = d.albedo[2] = 0.8f;
    prt_transport* t = nullptr;
    const auto t0 = std::chrono::steady_clock::now();
    if (prt_bake(scene, &d, &t) != PRT_OK) {
      std::fprintf(stderr, "bench_interreflect: %s\n", prt_last_error(ctx));
      _exit(1);
    }
    Run r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    r.peak_kb = ru.ru_maxrss;
    if (write(fd[1], &r, sizeof r) != sizeof r) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  Run r;
  const bool ok = read(fd[0], &r, sizeof r) == sizeof r;
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!ok || !WIFEXITED(status) || WEXITSTATUS(status) != 0) std::exit(1);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const uint32_t samples = argc > 1 ? uint32_t(std::atoi(argv[1])) : 1024;
  std::vector<std::string> meshes;
  for (int i = 2; i < argc; ++i) meshes.push_back(argv[i]);
  if (meshes.empty()) meshes = {PRT_SOURCE_DIR "/tests/data/games202/mary.obj", PRT_SOURCE_DIR "/data/meshes/bunny.obj"};
  std::printf("Interreflection at order 2, %u samples per vertex, albedo 0.8, each bake in its own process, fastest of 3\n\n", samples);
  std::printf("| mesh | B | time (s) | time / time(B=0) | peak RSS (MiB) |\n|---|---|---|---|---|\n");
  for (const std::string& mesh : meshes) {
    double base = 0;
    for (int b = 0; b <= 4; ++b) {
      // The fastest of 3 runs: these 2 cores are shared and noisy, and the minimum is the
      // run least disturbed.
      Run r = run_child(mesh, b, samples);
      for (int rep = 1; rep < 3; ++rep) {
        const Run again = run_child(mesh, b, samples);
        r.seconds = std::min(r.seconds, again.seconds);
        r.peak_kb = std::max(r.peak_kb, again.peak_kb);
      }
      if (b == 0) base = r.seconds;
      const std::string name = mesh.substr(mesh.find_last_of('/') + 1);
      std::printf("| %s | %d | %.3f | %.2f | %.0f |\n", name.c_str(), b, r.seconds, r.seconds / base, r.peak_kb / 1024.0);
      std::fflush(stdout);
    }
  }
  return 0;
}
