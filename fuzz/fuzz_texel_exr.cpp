// The texel EXR reader (lib/io/texel_exr.cpp: prt_transport_read_exr) on a file's bytes: every
// attribute, channel and the data window are validated, so nothing but PRT_ERROR_BAD_INPUT (or a
// transport of the atlas it describes) may come out.
#include "fuzz_common.hpp"
#include "io/texel_exr.hpp"
#include "transport/transport.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  prt_fuzz::run([&] {
    const auto t = prt::decode_texel_exr(std::string(reinterpret_cast<const char*>(data), size), "in.exr");
    if (t->vertex_count != size_t(t->texel_width) * t->texel_height) std::abort();
    if (t->coverage.size() != t->vertex_count) std::abort();
    if (t->data.size() != t->vertex_count * size_t(t->channels) * size_t((t->order + 1) * (t->order + 1))) std::abort();
  });
  return 0;
}
