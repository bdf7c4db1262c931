#include "common/exr_header.hpp"

#include <openexr.h>

#include <algorithm>
#include <cstring>

#include "core/error.hpp"

namespace prt {

namespace {

constexpr uint32_t kMultiPart = 1u << 12;  // the version field's flag: headers until an empty one
constexpr size_t kMaxName = 256;           // names and type names, with long names: 255 + NUL

uint32_t le32(const unsigned char* b) {
  return uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
}

struct Source {
  const ExrBytes* read;
  uint64_t size;
  std::string first_error;  // OpenEXRCore's first complaint, reported or not
};

int64_t read_fn(exr_const_context_t, void* user, void* buffer, uint64_t n, uint64_t offset,
                exr_stream_error_func_ptr_t) {
  const Source& s = *static_cast<const Source*>(user);
  if (offset >= s.size) return 0;
  return int64_t((*s.read)(offset, static_cast<char*>(buffer), size_t(std::min<uint64_t>(n, s.size - offset))));
}

int64_t size_fn(exr_const_context_t, void* user) { return int64_t(static_cast<const Source*>(user)->size); }

void error_fn(exr_const_context_t ctxt, exr_result_t code, const char* message) {
  void* user = nullptr;
  if (exr_get_user_data(ctxt, &user) != EXR_ERR_SUCCESS || !user) return;
  Source& s = *static_cast<Source*>(user);
  if (s.first_error.empty()) s.first_error = message && *message ? message : exr_get_default_error_message(code);
}


// Imf 3.1 reads a fixed-size type's value at its type's size, and a channel list to its
// terminating empty name, whatever the attribute's declared size says; OpenEXRCore follows the
// declared sizes, and passes an attribute of a known name but a type of another size (a v3f
// screenWindowCenter of 8 bytes) as one it does not know. So a file both accept can make Imf
// lose step with the declared sizes and read a later attribute's size out of a value: a 1.9 GB
// string (fuzz/RESULTS.md, 11). This walks the headers as Imf will, and fails where the bytes
// Imf reads for an attribute are not the bytes it declares, or run past the file.
int fixed_size(const std::string& type) {
  static const std::pair<const char*, int> kSizes[] = {
      {"box2i", 16}, {"box2f", 16}, {"chromaticities", 32}, {"compression", 1}, {"deepImageState", 1},
      {"double", 8}, {"envmap", 1},  {"float", 4},           {"int", 4},          {"keycode", 28},
      {"lineOrder", 1}, {"m33f", 36}, {"m33d", 72},          {"m44f", 64},        {"m44d", 128},
      {"rational", 8}, {"tiledesc", 9}, {"timecode", 8},     {"v2i", 8},          {"v2f", 8},
      {"v2d", 16},     {"v3i", 12},     {"v3f", 12},         {"v3d", 24}};
  for (const auto& [name, size] : kSizes)
    if (type == name) return size;
  return -1;
}

void walk_like_imf(const ExrBytes& read, uint64_t file_bytes, bool multi_part, const std::string& what) {
  uint64_t at = 8;
  auto text = [&](std::string& out) {  // a NUL-terminated name from `at`; false at the end of the file
    char buf[kMaxName];
    const size_t n = read(at, buf, kMaxName);
    const void* end = std::memchr(buf, 0, n);
    if (!end) return false;
    out.assign(buf, size_t(static_cast<const char*>(end) - buf));
    at += out.size() + 1;
    return true;
  };
  auto bad = [&](const std::string& name, const std::string& type, const std::string& m) {
    fail(PRT_ERROR_BAD_INPUT, what + ": corrupt OpenEXR header: attribute '" + name + "' (" + type + ") " + m);
  };
  std::string name, type, channel;
  for (;;) {  // the headers: one, or for a multi-part file each part's until an empty one
    bool any = false;
    for (;;) {  // a header's attributes, until an empty name
      if (!text(name)) return;  // cut short: OpenEXRCore's to name
      if (name.empty()) break;
      any = true;
      unsigned char size[4];
      if (!text(type) || read(at, reinterpret_cast<char*>(size), 4) != 4) return;
      at += 4;
      const int64_t declared = int32_t(le32(size));
      const uint64_t left = file_bytes > at ? file_bytes - at : 0;
      if (declared < 0 || uint64_t(declared) > left)
        bad(name, type, "declares " + std::to_string(declared) + " bytes, but the file has " + std::to_string(left) +
                            " after it");
      const int fixed = fixed_size(type);
      if (fixed >= 0 && declared != fixed)
        bad(name, type, "declares " + std::to_string(declared) + " bytes; a " + type + " is " + std::to_string(fixed));
      if (type == "chlist") {  // channels (a name, 16 bytes) to an empty name, which must end it
        const uint64_t end = at + uint64_t(declared);
        for (;;) {
          if (at >= end || !text(channel)) bad(name, type, "runs past its " + std::to_string(declared) + " bytes");
          if (channel.empty()) break;
          at += 16;
        }
        if (at != end) bad(name, type, "ends after " + std::to_string(declared - int64_t(end - at)) + " of its " +
                                           std::to_string(declared) + " bytes");
        continue;
      }
      at += uint64_t(declared);
    }
    if (!multi_part || !any) return;
  }
}

}  // namespace

void check_exr_header(const ExrBytes& read, uint64_t file_bytes, const std::string& what) {
  unsigned char magic[4];
  if (read(0, reinterpret_cast<char*>(magic), 4) != 4 || magic[0] != 0x76 || magic[1] != 0x2f || magic[2] != 0x31 ||
      magic[3] != 0x01)
    return;  // not OpenEXR: the caller's message
  unsigned char version[4];
  if (read(4, reinterpret_cast<char*>(version), 4) != 4) return;
  Source s{&read, file_bytes, {}};
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.user_data = &s;
  init.read_fn = read_fn;
  init.size_fn = size_fn;
  init.error_handler_fn = error_fn;
  exr_context_t ctxt = nullptr;
  const exr_result_t r = exr_start_read(&ctxt, what.c_str(), &init);
  if (ctxt) exr_finish(&ctxt);
  if (r != EXR_ERR_SUCCESS || !s.first_error.empty())
    fail(PRT_ERROR_BAD_INPUT, what + ": corrupt OpenEXR header: " +
                                  (s.first_error.empty() ? std::string(exr_get_default_error_message(r)) : s.first_error));
  walk_like_imf(read, file_bytes, (le32(version) & kMultiPart) != 0, what);
}

void check_exr_header(const char* data, size_t size, const std::string& what) {
  check_exr_header(
      [&](uint64_t offset, char* out, size_t n) -> size_t {
        if (offset >= size) return 0;
        const size_t k = size_t(std::min<uint64_t>(n, size - offset));
        std::memcpy(out, data + offset, k);
        return k;
      },
      size, what);
}

}  // namespace prt
