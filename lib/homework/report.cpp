// The homework bake's account of itself, the same from every front end (bake.hpp): the one-line
// summary, the files written, and the --report JSON (docs/formats.md, "Bake report").
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "homework/bake.hpp"

namespace prt::homework {

namespace {

std::string printf_string(const char* format, double v) {
  char b[64];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

// 812 rays, 12.3 k rays, 1.23 M rays, 4.56 G rays.
std::string count_text(uint64_t n, const char* unit) {
  const double v = double(n);
  if (n < 1000) return std::to_string(n) + " " + unit;
  if (v < 1e6) return printf_string("%.3g k ", v / 1e3) + unit;
  if (v < 1e9) return printf_string("%.3g M ", v / 1e6) + unit;
  return printf_string("%.3g G ", v / 1e9) + unit;
}

// The length of the valid UTF-8 sequence at p (shortest form, no surrogates, <= U+10FFFF), or 0.
size_t utf8_length(const unsigned char* p, size_t n) {
  const unsigned char c = p[0];
  const size_t len = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
  if (len == 0 || len > n) return 0;
  for (size_t k = 1; k < len; ++k)
    if ((p[k] & 0xc0) != 0x80) return 0;
  if (c == 0xe0 && p[1] < 0xa0) return 0;   // overlong
  if (c == 0xed && p[1] >= 0xa0) return 0;  // surrogates
  if (c == 0xf0 && p[1] < 0x90) return 0;   // overlong
  if (c == 0xf4 && p[1] >= 0x90) return 0;  // above U+10FFFF
  return len;
}

// A JSON string: the text's UTF-8 kept, '"', '\\' and control characters escaped, and each byte
// that is not part of valid UTF-8 (a path in another encoding) as U+FFFD.
std::string quote(const std::string& text) {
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

// A JSON object, written one member at a time.
class Json {
 public:
  void string(const char* key, const std::string& v) { member(key, quote(v)); }
  void string_or_null(const char* key, bool given, const std::string& v) { member(key, given ? quote(v) : "null"); }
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
  std::string body_;
};

// The stats of the bake; prt_bake fills them (vertices 0: it did not, and nothing is known).
bool stats_known(const prt_homework_bake_result& r) { return r.stats.vertices != 0 || r.vertex_count == 0; }

bool texels(const Settings& s) { return s.texel_width != 0 || s.texel_height != 0; }

double bake_seconds(const prt_homework_bake_result& r) {
  return r.stats.bake_seconds > 0 ? r.stats.bake_seconds : r.bake_seconds;
}

}  // namespace

std::string summary_text(const Job& job) {
  const prt_homework_bake_result& r = *job.result;
  const Settings& st = job.settings;
  prt_bake_stats s = r.stats;
  if (!stats_known(r)) s.estimated_error = -1;
  if (s.target_error <= 0 && st.has(kTargetError)) s.target_error = st.target_error;
  const size_t vertices = texels(st) ? s.vertices : r.vertex_count;
  std::string line = std::string("prt: ") + type_name(r.type) + " order " + std::to_string(r.order) +
                     ": estimated error ";
  line += s.estimated_error >= 0 && std::isfinite(s.estimated_error) ? printf_string("%.1e", s.estimated_error)
                                                                      : std::string("unknown");
  if (st.has(kDenoise) && st.denoise == PRT_DENOISE_AUTO && s.estimated_error >= 0 && s.estimated_error_raw >= 0)
    line += printf_string(" filtered (%.1e raw)", s.estimated_error_raw);
  if (s.target_error > 0) line += printf_string(" (target %.3g)", s.target_error);
  line += ", " + count_text(s.rays, "rays");
  line += ", " + std::to_string(s.exact_vertices) + " of " + std::to_string(vertices) + " " +
          (texels(st) ? "texels" : "vertices") + " exact";
  if (texels(st) && stats_known(r))
    line += ", " + std::to_string(s.texels_moved) + " moved out of geometry, " + std::to_string(s.texels_invalid) +
            " inside it";
  if (s.samples_max == 0)
    line += ", no samples";
  else if (s.samples_min == s.samples_max)
    line += ", samples " + std::to_string(s.samples_min);
  else
    line += ", samples " + std::to_string(s.samples_min) + ".." + std::to_string(s.samples_max) + " (mean " +
            printf_string("%.0f", s.samples_mean) + ")";
  return line + printf_string(", bake %.2f s", bake_seconds(r));
}

std::string written_text(const Job& job) {
  const prt_homework_bake_result& r = *job.result;
  const Settings& s = job.settings;
  const std::string dir = r.output_dir;
  std::string written = dir + "/light.txt, ";
  if (r.files & PRT_HOMEWORK_FILE_TRANSPORT_TXT) written += dir + "/transport.txt, ";
  written += dir + (texels(s) ? "/transport_texels.exr" : "/transport.prtt");
  if (r.files & PRT_HOMEWORK_FILE_ERROR_MAP) written += " (with its error map)";
  if (s.has(kReport)) written += ", " + s.report;
  if (s.has(kGltf)) written += ", " + s.gltf;
  return "prt: wrote " + written;
}

std::string report_json(const Job& job) {
  const prt_homework_bake_result& r = *job.result;
  const Settings& st = job.settings;
  const prt_bake_stats& s = r.stats;
  const bool known = stats_known(r);
  const bool auto_order = st.order == PRT_ORDER_AUTO;
  Json j;
  j.string("prt_version", prt_version());
  j.string("type", type_name(r.type));
  j.integer("order", r.order);
  j.string("order_mode", auto_order ? "auto" : "fixed");
  if (auto_order || st.max_order)
    j.integer("max_order", st.max_order ? st.max_order : kDefaultMaxOrder);
  else
    j.null("max_order");
  if (r.truncation_error >= 0)
    j.number("truncation_error", r.truncation_error);
  else
    j.null("truncation_error");
  j.string("truncation_metric",
           "sqrt(sum_vc (R_vc(order) - R_vc(max_order))^2 / sum_vc R_vc(max_order)^2), R_vc(n) = sum_{k<(n+1)^2} "
           "L_kc T_vk: the exit radiance (albedo 1, light unwindowed) of the sampled vertices");
  j.integer("truncation_vertices", uint64_t(r.truncation_vertices));
  j.string("window", window_name(st.window));
  if (st.window == PRT_WINDOW_HANN || st.window == PRT_WINDOW_LANCZOS)
    j.number("window_width", r.window_parameter);
  else
    j.null("window_width");
  if (st.window == PRT_WINDOW_NONNEG)
    j.number("window_t", r.window_parameter);
  else
    j.null("window_t");
  j.integer("vertices", uint64_t(r.vertex_count));
  if (texels(st)) {
    j.raw("texels", "[" + std::to_string(st.texel_width) + ", " + std::to_string(st.texel_height) + "]");
    j.integer("texels_baked", uint64_t(s.vertices));
    j.integer("texels_moved", uint64_t(s.texels_moved));
    j.integer("texels_invalid", uint64_t(s.texels_invalid));
    j.integer("seams", uint64_t(s.seams));
    j.number("seam_jump_before", s.seam_jump_before);
    j.number("seam_jump_after", s.seam_jump_after);
    j.integer("uv_set", uint64_t(st.uv_set));
    j.integer("gutter", uint64_t(st.gutter == PRT_GUTTER_NONE ? 0 : st.gutter == 0 ? 4 : st.gutter));
  } else {
    j.null("texels");
  }
  j.integer("exact_vertices", uint64_t(s.exact_vertices));
  j.integer("rays", uint64_t(s.rays));
  j.integer("samples_min", uint64_t(s.samples_min));
  j.number("samples_mean", s.samples_mean);
  j.integer("samples_max", uint64_t(s.samples_max));
  if (known && s.estimated_error >= 0)
    j.number("estimated_error", s.estimated_error);
  else
    j.null("estimated_error");
  // Denoise: estimated_error above is the filtered transport's; the raw estimate's apart.
  j.string("denoise", st.has(kDenoise) && st.denoise == PRT_DENOISE_AUTO ? "auto" : "off");
  if (known && s.estimated_error_raw >= 0 && s.estimated_error >= 0)
    j.number("estimated_error_raw", s.estimated_error_raw);
  else
    j.null("estimated_error_raw");
  if (st.has(kTargetError))
    j.number("target_error", st.target_error);
  else
    j.null("target_error");
  j.integer("bounces", s.bounces);
  if (s.bounce_tail >= 0)
    j.number("bounce_tail", s.bounce_tail);
  else
    j.null("bounce_tail");
  // The two terms of an interreflection (prt_bake_stats' appended fields).
  j.integer("direct_rays", uint64_t(s.direct_rays));
  j.integer("bounce_rays", uint64_t(s.bounce_rays));
  for (const auto& [key, v] : {std::pair<const char*, double>{"direct_error", s.direct_error}, {"bounce_error", s.bounce_error}})
    if (known && v >= 0 && r.type == PRT_TRANSPORT_INTERREFLECTED)
      j.number(key, v);
    else
      j.null(key);
  j.number("direct_seconds", s.direct_seconds);
  j.number("bounce_seconds", s.bounce_seconds);
  j.integer("passes", s.passes);
  j.number("bake_seconds", bake_seconds(r));
  j.string("sampler", st.has(kSampler) ? sampler_name(st.sampler) : st.has(kScene) ? "stratified" : "default");
  j.string("estimator", st.has(kEstimator) ? estimator_name(st.estimator) : "default");
  j.integer("seed", uint64_t(st.has(kSeed) ? st.seed : 0));
  if (st.has(kSamples))
    j.integer("samples", uint64_t(st.samples));
  else
    j.null("samples");
  if (st.has(kMinSamples))
    j.integer("min_samples", uint64_t(st.min_samples));
  else
    j.null("min_samples");
  j.string_or_null("scene", st.has(kScene), st.scene_xml);
  j.string_or_null("mesh", st.has(kMesh), st.mesh);
  j.string_or_null("env", st.has(kEnv), st.env);
  j.string("output_dir", r.output_dir);
  j.boolean("error_map", (r.files & PRT_HOMEWORK_FILE_ERROR_MAP) != 0);
  std::string files = "[" + quote("light.txt");
  if (r.files & PRT_HOMEWORK_FILE_TRANSPORT_TXT) files += ", " + quote("transport.txt");
  files += ", " + quote(texels(st) ? "transport_texels.exr" : "transport.prtt") + "]";
  j.raw("files", files);
  j.string_or_null("gltf", st.has(kGltf), st.gltf);
  // Last, measured as late as it can be: the whole job up to writing this file.
  j.number("seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - job.started).count());
  return j.text();
}

}  // namespace prt::homework
