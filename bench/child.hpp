// Each bake of a benchmark in a child process of its own, so that its time and ru_maxrss are its
// own: the child runs `body` (which returns R, or _exit(1)s naming its failure) and sends R back
// through a pipe with its peak RSS. prt.h's calls only (bench_enclosure builds against an older
// libprt too). PRT_BENCH_CHILD_SECONDS=N ends a child still running after N seconds (SIGALRM):
// its row reads as not done (an older library's bake that would run for many minutes).
#pragma once

#include <cstdlib>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace prt_bench {

// Runs body() in a fork; true and *out (with *peak_kb the child's peak RSS) when it exited 0.
template <typename R, typename F>
bool in_child(F&& body, R* out, long* peak_kb) {
  struct Message {
    R r;
    long peak_kb;
  };
  int fd[2];
  if (pipe(fd) != 0) return false;
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    close(fd[0]);
    if (const char* cap = std::getenv("PRT_BENCH_CHILD_SECONDS")) alarm(unsigned(std::atoi(cap)));
    Message m{body(), 0};
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    m.peak_kb = ru.ru_maxrss;
    _exit(write(fd[1], &m, sizeof m) == ssize_t(sizeof m) ? 0 : 1);
  }
  close(fd[1]);
  Message m{};
  const bool got = read(fd[0], &m, sizeof m) == ssize_t(sizeof m);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!got || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return false;
  *out = m.r;
  *peak_kb = m.peak_kb;
  return true;
}

}  // namespace prt_bench
