#include "common/exr_header.hpp"

#include <algorithm>
#include <cstring>

#include "core/error.hpp"

namespace prt {

namespace {

constexpr uint32_t kMagic = 20000630;      // the first 4 bytes, little-endian
constexpr uint32_t kMultiPart = 1u << 12;  // the version field's flag: headers until an empty one
constexpr size_t kMaxName = 256;           // names and type names, with long names: 255 + NUL

uint32_t le32(const unsigned char* b) { return uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24; }

}  // namespace

void check_exr_attribute_sizes(const ExrBytes& read, uint64_t file_bytes, const std::string& what) {
  unsigned char head[8];
  if (read(0, reinterpret_cast<char*>(head), 8) != 8 || le32(head) != kMagic) return;
  const bool multi_part = (le32(head + 4) & kMultiPart) != 0;
  uint64_t at = 8;
  // A NUL-terminated string of at most kMaxName bytes from `at`; false when the file has none.
  auto text = [&](std::string& out) {
    char buf[kMaxName];
    const size_t n = read(at, buf, kMaxName);
    const void* end = std::memchr(buf, 0, n);
    if (!end) return false;
    out.assign(buf, size_t(static_cast<const char*>(end) - buf));
    at += out.size() + 1;
    return true;
  };
  std::string name, type;
  for (;;) {  // the headers: one, or for a multi-part file each part's until an empty one
    bool any = false;
    for (;;) {  // a header's attributes, until an empty name
      if (!text(name)) return;
      if (name.empty()) break;
      any = true;
      unsigned char size[4];
      if (!text(type) || read(at, reinterpret_cast<char*>(size), 4) != 4) return;
      at += 4;
      const int32_t declared = int32_t(le32(size));
      const uint64_t left = file_bytes > at ? file_bytes - at : 0;
      if (declared < 0 || uint64_t(declared) > left)
        fail(PRT_ERROR_BAD_INPUT, what + ": header attribute " + name + " (" + type + ") declares " +
                                      std::to_string(declared) + " bytes, but the file has " + std::to_string(left) +
                                      " after it (corrupt header)");
      at += uint64_t(declared);
    }
    if (!multi_part || !any) return;
  }
}

void check_exr_attribute_sizes(const char* data, size_t size, const std::string& what) {
  check_exr_attribute_sizes(
      [&](uint64_t offset, char* out, size_t n) -> size_t {
        if (offset >= size) return 0;
        const size_t k = std::min<uint64_t>(n, size - offset);
        std::memcpy(out, data + offset, k);
        return k;
      },
      size, what);
}

}  // namespace prt
