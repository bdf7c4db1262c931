// `prt light`'s --report JSON (`prt bake`'s summary and report are the library's:
// prt_homework_job_text).
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "prt.h"

namespace prt_cli {

inline std::string printf_string(const char* format, double v) {
  char b[64];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

// A JSON object, written one member at a time.
class JsonObject {
 public:
  // A JSON string: the text's UTF-8 kept, '"', '\\' and control characters escaped, and each
  // byte that is not part of valid UTF-8 (a path in another encoding) as U+FFFD.
  static std::string quote(const std::string& text) {
    std::string out = "\"";
    const auto* p = reinterpret_cast<const unsigned char*>(text.data());
    const size_t n = text.size();
    for (size_t i = 0; i < n;) {
      const unsigned char c = p[i];
      if (c == '"' || c == '\\') {
        out += '\\';
        out += char(c);
        ++i;
      } else if (c < 0x20 || c == 0x7f) {
        const char* named = c == '\n' ? "\\n" : c == '\t' ? "\\t" : c == '\r' ? "\\r" : nullptr;
        if (named) {
          out += named;
        } else {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", unsigned(c));
          out += b;
        }
        ++i;
      } else if (c < 0x80) {
        out += char(c);
        ++i;
      } else {
        const size_t len = utf8_length(p + i, n - i);
        if (len == 0) {
          out += "\\ufffd";
          ++i;
        } else {
          out.append(text, i, len);
          i += len;
        }
      }
    }
    return out + "\"";
  }

  void string(const char* key, const std::string& v) { member(key, quote(v)); }
  void string_or_null(const char* key, const char* v) { member(key, v ? quote(v) : "null"); }
  void integer(const char* key, uint64_t v) { member(key, std::to_string(v)); }
  void integer(const char* key, int v) { member(key, std::to_string(v)); }
  // %.17g (every double back exactly); NaN and infinities, which JSON has not, as null.
  void number(const char* key, double v) { member(key, std::isfinite(v) ? printf_string("%.17g", v) : "null"); }
  void null(const char* key) { member(key, "null"); }
  void boolean(const char* key, bool v) { member(key, v ? "true" : "false"); }
  void raw(const char* key, const std::string& json) { member(key, json); }
  std::string text() const { return body_.empty() ? "{}\n" : "{\n" + body_ + "\n}\n"; }

 private:
  void member(const char* key, const std::string& value) {
    if (!body_.empty()) body_ += ",\n";
    body_ += "  " + quote(key) + ": " + value;
  }
  // The length of the valid UTF-8 sequence at p (shortest form, no surrogates, <= U+10FFFF), or 0.
  static size_t utf8_length(const unsigned char* p, size_t n) {
    const unsigned char c = p[0];
    size_t len = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
    if (len == 0 || len > n) return 0;
    for (size_t k = 1; k < len; ++k)
      if ((p[k] & 0xc0) != 0x80) return 0;
    if (c == 0xe0 && p[1] < 0xa0) return 0;   // overlong
    if (c == 0xed && p[1] >= 0xa0) return 0;  // surrogates
    if (c == 0xf0 && p[1] < 0x90) return 0;   // overlong
    if (c == 0xf4 && p[1] >= 0x90) return 0;  // above U+10FFFF
    return len;
  }
  std::string body_;
};

// Writes text to `path` (a staged temporary of an output set), every call checked; errors name
// `shown` (the final path).
inline void write_staged(const std::string& path, const std::string& text, const std::string& shown) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error(shown + ": cannot write: " + std::strerror(errno));
  errno = 0;
  bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
  int err = errno;
  if (ok && ::fsync(fileno(f)) != 0 && errno != EINVAL && errno != EROFS) ok = false, err = errno;
  if (std::fclose(f) != 0 && ok) ok = false, err = errno;
  if (!ok) throw std::runtime_error(shown + ": cannot write: " + std::strerror(err ? err : EIO));
}

inline const char* window_name(prt_window w) {
  return w == PRT_WINDOW_NONE ? "none" : w == PRT_WINDOW_HANN ? "hann" : w == PRT_WINDOW_LANCZOS ? "lanczos" : "nonneg";
}

// The report's window members: window, window_width (hann, lanczos: W) and window_t (nonneg: t).
inline void window_json(JsonObject& j, prt_window window, double parameter) {
  j.string("window", window_name(window));
  if (window == PRT_WINDOW_HANN || window == PRT_WINDOW_LANCZOS)
    j.number("window_width", parameter);
  else
    j.null("window_width");
  if (window == PRT_WINDOW_NONNEG)
    j.number("window_t", parameter);
  else
    j.null("window_t");
}

}  // namespace prt_cli
