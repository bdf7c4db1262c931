// The test binary's entry point: Catch2's, after one check of the test-only switches that pick
// an ISA (tests/CMakeLists.txt runs the golden tests under each). PRT_EMBREE_ISA naming an ISA
// this CPU lacks exits 77, which CTest counts as skipped (SKIP_RETURN_CODE), so one table of
// CTest entries serves every x86-64 machine; any other bad value fails the run.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cstdio>

#include "core/error.hpp"
#include "trace/trace.hpp"

int main(int argc, char** argv) {
  try {
    prt::trace::forced_embree_isa();
  } catch (const prt::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return e.status() == PRT_ERROR_UNSUPPORTED ? 77 : 2;
  }
  return Catch::Session().run(argc, argv);
}
