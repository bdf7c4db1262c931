#include "common/exr_header.hpp"

#include <openexr.h>

#include <algorithm>
#include <cstring>

#include "core/error.hpp"

namespace prt {

namespace {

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

}  // namespace

void check_exr_header(const ExrBytes& read, uint64_t file_bytes, const std::string& what) {
  unsigned char magic[4];
  if (read(0, reinterpret_cast<char*>(magic), 4) != 4 || magic[0] != 0x76 || magic[1] != 0x2f || magic[2] != 0x31 ||
      magic[3] != 0x01)
    return;  // not OpenEXR: the caller's message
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
