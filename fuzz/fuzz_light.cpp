// The homework's light.txt (lib/io/light_txt.cpp).
#include "fuzz_common.hpp"
#include "io/light_txt.hpp"
#include "prt.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = prt_fuzz::write_input("light.txt", data, size);
  prt_fuzz::run([&] {
    int order = -1;
    const std::vector<double> rgb = prt::read_light(path, &order);
    if (order < 0 || order > PRT_MAX_ORDER) std::abort();
    if (rgb.size() != size_t(3) * size_t(order + 1) * size_t(order + 1)) std::abort();
    // What was read formats back (every value is finite).
    (void)prt::format_light(rgb.data(), (order + 1) * (order + 1));
  });
  return 0;
}
