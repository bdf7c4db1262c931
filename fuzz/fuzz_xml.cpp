// The homework's prt.xml (lib/homework/xml.cpp, pugixml).
#include "fuzz_common.hpp"
#include "homework/failure.hpp"
#include "homework/xml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = prt_fuzz::write_input("prt.xml", data, size);
  prt_fuzz::run([&] {
    const prt::homework::HomeworkScene s = prt::homework::read_homework_scene(path);
    if (s.sample_count < 1 || s.bounce < 0) std::abort();
  });
  return 0;
}
