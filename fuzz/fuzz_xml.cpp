// The homework's prt.xml (lib/io/homework_xml.cpp, pugixml).
#include "fuzz_common.hpp"
#include "io/homework_xml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = prt_fuzz::write_input("prt.xml", data, size);
  prt_fuzz::run([&] {
    const prt::HomeworkScene s = prt::read_homework_scene(path);
    if (s.sample_count < 1 || s.bounce < 0) std::abort();
  });
  return 0;
}
