// PNG and JPEG through stb_image (lib/image/image.cpp): the first byte picks the extension
// (.png or .jpg; both accept either signature) and the LDR curve, the rest is the file.
#include "fuzz_common.hpp"
#include "image/image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string path =
      prt_fuzz::write_input(data[0] & 1 ? "in.jpg" : "in.png", data + 1, size - 1);
  const prt_ldr_decode ldr = prt_ldr_decode((data[0] >> 1) % 3);
  prt_fuzz::run([&] {
    const prt::Image img = prt::load_image(path, ldr);
    if (img.rgb.size() != size_t(img.width) * size_t(img.height) * 3) std::abort();
  });
  return 0;
}
