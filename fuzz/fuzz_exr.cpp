// The .exr decoder (lib/image/image.cpp) through prt::load_image.
#include "fuzz_common.hpp"
#include "image/image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = prt_fuzz::write_input("in.exr", data, size);
  prt_fuzz::run([&] {
    const prt::Image img = prt::load_image(path, PRT_LDR_SRGB);
    if (img.rgb.size() != size_t(img.width) * size_t(img.height) * 3) std::abort();
  });
  return 0;
}
