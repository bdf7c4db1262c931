// The leak checker's canary (hidden: Catch runs it only when named, CTest never). Run by
// scripts/sanitize.sh, which requires LeakSanitizer to report this leak: the proof that
// intercept_tls_get_addr=0 (the LSan crash's cure, docs/reliability.md section 5) still finds
// what prt's own code leaks, including memory reachable only from a thread that has exited.
#include <catch2/catch.hpp>

#include <thread>

#include "prt.h"
#include "support.hpp"

TEST_CASE("A scene that is never destroyed is a leak LeakSanitizer reports", "[.][lsan-canary]") {
  prt_test::Context ctx;
  prt_scene* scene = nullptr;
  std::thread([&] { REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK); }).join();
  REQUIRE(scene != nullptr);
  scene = nullptr;  // the only pointer gone: prt_scene_create's allocation is unreachable
}
