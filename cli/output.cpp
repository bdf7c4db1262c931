#include "output.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace prt_cli {

std::string format_light(const std::vector<double>& rgb, int coeffs) {
  std::string out;
  char line[128];
  for (int k = 0; k < coeffs; ++k) {
    std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]);
    out += line;
  }
  return out;
}

void write_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int err = errno;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write (" + std::strerror(ok ? errno : err) + ")");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write (" + std::strerror(e) + ")");
  }
}

}  // namespace prt_cli
