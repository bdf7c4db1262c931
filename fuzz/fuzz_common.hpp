// Shared by the libFuzzer targets: each input is written to a file (the parsers take paths, as
// the library does) in a per-process folder, then parsed. A prt::Error (any status) is the
// expected outcome of a malformed input; any other exception escaping a parser is a bug (the C
// API would report it as PRT_ERROR_INTERNAL), so it aborts and libFuzzer keeps the input.
// ASan/UBSan catch memory errors and undefined behaviour, -timeout catches hangs, and
// -rss_limit_mb / -malloc_limit_mb catch a tiny input asking for gigabytes.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>
#include <string>

#include "core/error.hpp"
#include "homework/failure.hpp"

namespace prt_fuzz {

inline const std::string& folder();

inline void remove_folder() {
  const std::string cmd = "rm -rf '" + folder() + "'";
  if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "prt_fuzz: could not remove %s\n", folder().c_str());
}

// <TMPDIR or /tmp>/prt-fuzz-<pid>/, created once and removed at a normal exit (a crash leaves it,
// with the input that crashed in it).
inline const std::string& folder() {
  static const std::string dir = [] {
    const char* t = std::getenv("TMPDIR");
    std::string d = std::string(t && *t ? t : "/tmp") + "/prt-fuzz-" + std::to_string(getpid());
    std::string cmd = "mkdir -p '" + d + "'";
    if (std::system(cmd.c_str()) != 0) std::abort();
    return d;
  }();
  static const bool registered = (std::atexit(remove_folder), true);
  (void)registered;
  return dir;
}

// Writes the bytes to <folder>/<name> and returns the path.
inline std::string write_input(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = folder() + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

// Runs a parse: prt::Error is an expected rejection, anything else is a finding.
template <typename F>
void run(F&& parse) {
  try {
    parse();
  } catch (const prt::Error&) {
  } catch (const prt::homework::Failure&) {  // lib/homework's parsers
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "prt_fuzz: std::bad_alloc escaped the parser\n");
    std::abort();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "prt_fuzz: exception escaped the parser (would be PRT_ERROR_INTERNAL): %s\n",
                 e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "prt_fuzz: unknown exception escaped the parser\n");
    std::abort();
  }
}

}  // namespace prt_fuzz
