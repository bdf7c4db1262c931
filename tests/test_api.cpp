// The C API's context, device and status surface.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>

#include "prt.h"
#include "support.hpp"

TEST_CASE("status names are stable and static", "[api]") {
  CHECK(std::string(prt_status_string(PRT_OK)) == "PRT_OK");
  CHECK(std::string(prt_status_string(PRT_ERROR_KERNEL_BUILD)) == "PRT_ERROR_KERNEL_BUILD");
  CHECK(std::string(prt_status_string(PRT_ERROR_INTERNAL)) == "PRT_ERROR_INTERNAL");
  CHECK(std::string(prt_status_string(prt_status(999))) == "PRT_UNKNOWN_STATUS");
  CHECK(PRT_ERROR_OVERFLOW == 10);  // values are part of the ABI
  CHECK(std::string(prt_version()) == "0.1.0");
  CHECK(PRT_VERSION_NUMBER == 100);
}

TEST_CASE("the default context runs on PoCL's CPU device", "[api]") {
  prt_test::Context ctx;
  prt_device_info info = {sizeof info};
  REQUIRE(prt_context_device(ctx, &info) == PRT_OK);
  CHECK(info.is_cpu == 1);
  CHECK_THAT(std::string(info.platform_name), Catch::Contains("Portable Computing Language"));
  int n = 0;
  REQUIRE(prt_device_count(&n) == PRT_OK);
  CHECK(n >= 1);
  prt_device_info first = {sizeof first};
  REQUIRE(prt_device_get(0, &first) == PRT_OK);
  CHECK(prt_device_get(n, &first) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_device_get(-1, &first) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_device_count(nullptr) == PRT_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("device selection by descriptor and by PRT_DEVICE", "[api]") {
  prt_context* ctx = nullptr;
  for (const char* spec : {"cpu", "0:0", "portable", "POCL"}) {
    prt_context_desc d = {sizeof d};
    d.device = spec;
    INFO(spec << ": " << prt_last_error(nullptr));
    // "POCL" is not a substring of "Portable Computing Language / pthread-..." : must fail.
    const prt_status s = prt_context_create(&d, &ctx);
    if (std::string(spec) == "POCL") {
      CHECK(s == PRT_ERROR_DEVICE);
      CHECK(ctx == nullptr);
      CHECK_THAT(std::string(prt_last_error(nullptr)), Catch::Contains("'POCL'") && Catch::Contains("prt info"));
    } else {
      CHECK(s == PRT_OK);
      prt_context_destroy(ctx);
    }
  }
  prt_context_desc d = {sizeof d};
  d.device = "7:3";
  CHECK(prt_context_create(&d, &ctx) == PRT_ERROR_DEVICE);
  CHECK_THAT(std::string(prt_last_error(nullptr)), Catch::Contains("7:3"));

  setenv("PRT_DEVICE", "gpu-that-is-not-there", 1);
  CHECK(prt_context_create(nullptr, &ctx) == PRT_ERROR_DEVICE);
  CHECK_THAT(std::string(prt_last_error(nullptr)), Catch::Contains("PRT_DEVICE"));
  d.device = "cpu";  // the descriptor wins over the environment
  CHECK(prt_context_create(&d, &ctx) == PRT_OK);
  prt_context_destroy(ctx);
  unsetenv("PRT_DEVICE");
}

TEST_CASE("context creation validates its arguments", "[api][errors]") {
  prt_context* ctx = nullptr;
  CHECK(prt_context_create(nullptr, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  prt_context_desc d = {sizeof d};
  d.size = 1;
  CHECK(prt_context_create(&d, &ctx) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(std::string(prt_last_error(nullptr)), Catch::Contains("prt_context_desc.size"));
  d = {sizeof d};
  d.threads = -2;
  CHECK(prt_context_create(&d, &ctx) == PRT_ERROR_INVALID_ARGUMENT);
  prt_context_destroy(nullptr);  // a no-op
  prt_device_info info = {sizeof info};
  CHECK(prt_context_device(nullptr, &info) == PRT_ERROR_INVALID_ARGUMENT);
}
