#include "common/read_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "core/error.hpp"

namespace prt {

bool read_to_end(std::FILE* f, std::string& out) {
  // Sized from the file where it has a size (a regular file), so that one read fills it; then
  // on to the end in chunks, which also serves pipes and files that grew meanwhile.
  struct stat st;
  const long at = std::ftell(f);
  if (::fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode) && at >= 0 && st.st_size > at) {
    const size_t base = out.size(), want = size_t(st.st_size - at);
    out.resize(base + want);
    const size_t n = std::fread(&out[base], 1, want, f);
    out.resize(base + n);
    if (n < want) return !std::ferror(f);
  }
  char buf[1 << 16];
  for (;;) {
    const size_t n = std::fread(buf, 1, sizeof buf, f);
    out.append(buf, n);
    if (n < sizeof buf) return !std::ferror(f);
  }
}

std::string read_whole_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) fail(PRT_ERROR_IO, path + ": cannot open: " + std::strerror(errno));
  std::string bytes;
  const bool ok = read_to_end(f, bytes);
  const int e = errno;
  std::fclose(f);
  if (!ok) fail(PRT_ERROR_IO, path + ": cannot read: " + std::strerror(e));
  return bytes;
}

}  // namespace prt
