// light.txt (docs/formats.md describes every rule implemented here).
#include "io/light_txt.hpp"

#include <cmath>
#include <utility>

#include "common/read_file.hpp"
#include "common/text.hpp"
#include "core/error.hpp"
#include "io/file.hpp"

namespace prt {

std::string format_light(const double* rgb, int coeffs) {
  if (coeffs < 0) fail(PRT_ERROR_INVALID_ARGUMENT, "format_light: negative coefficient count");
  if (coeffs > 0 && !rgb) fail(PRT_ERROR_INVALID_ARGUMENT, "format_light: rgb is NULL");
  std::string out;
  out.resize(static_cast<size_t>(coeffs) * 3 * 24 + 1);
  char* p = &out[0];
  for (int k = 0; k < coeffs; ++k) {
    for (int c = 0; c < 3; ++c) {
      double v = rgb[3 * k + c];
      if (!std::isfinite(v))
        fail(PRT_ERROR_INVALID_ARGUMENT, "format_light: coefficient " + std::to_string(k) +
                                             " channel " + std::to_string(c) + " is not finite");
      p = put_g9(p, v);
      *p++ = c < 2 ? ' ' : '\n';
    }
  }
  out.resize(static_cast<size_t>(p - out.data()));
  return out;
}

void write_light_file(const std::string& path, const double* rgb, int coeffs) {
  write_file(path, format_light(rgb, coeffs));
}

std::vector<double> read_light(const std::string& path, int* order) {
  const std::string text = read_whole_file(path);
  constexpr size_t kMaxLines = static_cast<size_t>(PRT_MAX_ORDER + 1) * (PRT_MAX_ORDER + 1);

  // Split into lines; trailing lines that hold only whitespace do not count.
  std::vector<std::pair<size_t, size_t>> lines;  // [begin, end)
  size_t begin = 0;
  for (size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == '\n') {
      lines.emplace_back(begin, i);
      begin = i + 1;
    }
  }
  auto blank = [&](const std::pair<size_t, size_t>& l) {
    for (size_t i = l.first; i < l.second; ++i)
      if (!is_space(text[i])) return false;
    return true;
  };
  while (!lines.empty() && blank(lines.back())) lines.pop_back();

  if (lines.size() > kMaxLines)
    fail(PRT_ERROR_BAD_INPUT, path + ": " + std::to_string(lines.size()) +
                                  " lines, more than the (" + std::to_string(PRT_MAX_ORDER) +
                                  "+1)^2 = " + std::to_string(kMaxLines) + " of the highest order");

  std::vector<double> rgb;
  rgb.reserve(lines.size() * 3);
  for (size_t li = 0; li < lines.size(); ++li) {
    const std::string at = path + ": line " + std::to_string(li + 1) + ": ";
    const char* p = text.data() + lines[li].first;
    const char* e = text.data() + lines[li].second;
    int n = 0;
    while (true) {
      while (p < e && is_space(*p)) ++p;
      if (p == e) break;
      const char* t = p;
      while (p < e && !is_space(*p)) ++p;
      std::string token(t, p);
      if (n == 3)
        fail(PRT_ERROR_BAD_INPUT, at + "more than 3 numbers (extra " + in_quotes(token) + ")");
      double v = 0;
      if (!parse_double(t, p, &v))
        fail(PRT_ERROR_BAD_INPUT, at + in_quotes(token) + " is not a number");
      if (!std::isfinite(v))
        fail(PRT_ERROR_BAD_INPUT, at + in_quotes(token) + " is not a finite number");
      rgb.push_back(v);
      ++n;
    }
    if (n != 3)
      fail(PRT_ERROR_BAD_INPUT,
           at + std::to_string(n) + " numbers, expected 3 (\"r g b\")");
  }

  size_t count = lines.size();
  int l = 0;
  while (static_cast<size_t>(l + 1) * (l + 1) < count) ++l;
  if (count == 0 || static_cast<size_t>(l + 1) * (l + 1) != count)
    fail(PRT_ERROR_BAD_INPUT, path + ": " + std::to_string(count) + " lines is not (L+1)^2");
  if (order) *order = l;
  return rgb;
}

}  // namespace prt
