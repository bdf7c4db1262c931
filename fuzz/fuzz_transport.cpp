// The binary transport file (.prtt, lib/io/prtt.cpp): read, and what reads re-encodes to
// the same bytes.
#include <cstring>

#include "fuzz_common.hpp"
#include "io/prtt.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = prt_fuzz::write_input("in.prtt", data, size);
  prt_fuzz::run([&] {
    const prt::TransportFile t = prt::read_transport(path);
    const std::string bytes = prt::encode_transport(t);
    if (bytes.size() != size || std::memcmp(bytes.data(), data, size) != 0) std::abort();
  });
  return 0;
}
