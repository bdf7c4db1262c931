// The homework's prt.xml / light.txt / transport.txt and prt's binary transport file.
// docs/formats.md describes every rule implemented here.
#include "io/formats.hpp"

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>

#include <pugixml.hpp>

#include "core/checked.hpp"
#include "core/error.hpp"

#if defined(_WIN32)
#include <process.h>
#define PRT_GETPID _getpid
#else
#include <unistd.h>
#define PRT_GETPID getpid
#endif

namespace fs = std::filesystem;

namespace prt {
namespace {

// ---------------------------------------------------------------------------------------------
// Small helpers
// ---------------------------------------------------------------------------------------------

#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
constexpr bool kLittleEndianHost = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
#elif defined(_WIN32)
constexpr bool kLittleEndianHost = true;
#else
constexpr bool kLittleEndianHost = false;  // the portable byte-by-byte path
#endif

std::string in_quotes(const std::string& s) { return "\"" + s + "\""; }

std::string errno_text(int e) { return std::strerror(e); }

// The whole file, or PRT_ERROR_IO naming it.
std::string read_whole_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) fail(PRT_ERROR_IO, path + ": cannot open: " + errno_text(errno));
  std::string bytes;
  char buf[1 << 16];
  for (;;) {
    size_t n = std::fread(buf, 1, sizeof buf, f);
    bytes.append(buf, n);
    if (n < sizeof buf) {
      if (std::ferror(f)) {
        int e = errno;
        std::fclose(f);
        fail(PRT_ERROR_IO, path + ": cannot read: " + errno_text(e));
      }
      break;
    }
  }
  std::fclose(f);
  return bytes;
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && is_space(s[b])) ++b;
  while (e > b && is_space(s[e - 1])) --e;
  return s.substr(b, e - b);
}

// Parses a whole token as a double, locale-independently (a leading '+' is accepted, as strtod
// does). Returns false when the token is not entirely a number or is out of double's range.
bool parse_double(const char* b, const char* e, double* out) {
  if (b < e && *b == '+') {
    ++b;
    if (b < e && (*b == '+' || *b == '-')) return false;
  }
  if (b == e) return false;
  double v = 0;
  auto r = std::from_chars(b, e, v, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != e) return false;
  *out = v;
  return true;
}

// Integer with optional sign, surrounding whitespace allowed, within int's range.
bool parse_int(const std::string& text, int* out) {
  std::string t = trim(text);
  const char* b = t.data();
  const char* e = b + t.size();
  if (b < e && *b == '+') {
    ++b;
    if (b < e && *b == '-') return false;
  }
  if (b == e) return false;
  int v = 0;
  auto r = std::from_chars(b, e, v, 10);
  if (r.ec != std::errc() || r.ptr != e) return false;
  *out = v;
  return true;
}

// Appends v as printf("%.9g") would.
inline char* put_g9(char* p, float v) {
  // 9 significant digits: at most "-1.23456789e-38" (15 chars); the buffer always has 24.
  auto r = std::to_chars(p, p + 24, v, std::chars_format::general, 9);
  return r.ptr;
}

inline char* put_g9(char* p, double v) {
  // %.9g of a double: at most "-1.23456789e-308" (16 chars).
  auto r = std::to_chars(p, p + 24, v, std::chars_format::general, 9);
  return r.ptr;
}

// ---------------------------------------------------------------------------------------------
// prt.xml
// ---------------------------------------------------------------------------------------------

struct XmlContext {
  std::string path;
  std::string buffer;  // the file, to turn offsets into lines
};

int line_of_offset(const std::string& buf, ptrdiff_t offset, int* column) {
  if (offset < 0) offset = 0;
  if (static_cast<size_t>(offset) > buf.size()) offset = static_cast<ptrdiff_t>(buf.size());
  int line = 1;
  size_t line_start = 0;
  for (size_t i = 0; i < static_cast<size_t>(offset); ++i)
    if (buf[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  if (column) *column = static_cast<int>(static_cast<size_t>(offset) - line_start) + 1;
  return line;
}

// "<integer name="bounce">", "<mesh type="obj">", "<scene>".
std::string describe(const pugi::xml_node& n) {
  std::string s = "<" + std::string(n.name());
  if (auto a = n.attribute("name")) s += " name=" + in_quotes(a.value());
  else if (auto t = n.attribute("type")) s += " type=" + in_quotes(t.value());
  return s + ">";
}

std::string where(const XmlContext& x, const pugi::xml_node& n) {
  ptrdiff_t off = n.offset_debug();
  if (off < 0) return "";
  return " (line " + std::to_string(line_of_offset(x.buffer, off, nullptr)) + ")";
}

[[noreturn]] void xml_fail(const XmlContext& x, prt_status status, const pugi::xml_node& n,
                           const std::string& what) {
  fail(status, x.path + ": " + describe(n) + " " + what + where(x, n));
}

void collect(const pugi::xml_node& root, const char* name, std::vector<pugi::xml_node>* out) {
  for (pugi::xml_node c = root.first_child(); c; c = c.next_sibling()) {
    if (c.type() != pugi::node_element) continue;
    if (std::strcmp(c.name(), name) == 0) out->push_back(c);
    collect(c, name, out);
  }
}

// The named properties of `parent` that prt reads, each with the element it must be. Unknown
// names are ignored; a known name with another element, without a value, or twice is an error.
struct Property {
  const char* name;
  const char* element;
  pugi::xml_node node;
};

void find_properties(const XmlContext& x, const pugi::xml_node& parent, Property* props,
                     size_t count) {
  for (pugi::xml_node c = parent.first_child(); c; c = c.next_sibling()) {
    if (c.type() != pugi::node_element) continue;
    pugi::xml_attribute name = c.attribute("name");
    if (!name) continue;
    for (size_t i = 0; i < count; ++i) {
      Property& p = props[i];
      if (std::strcmp(name.value(), p.name) != 0) continue;
      if (std::strcmp(c.name(), p.element) != 0)
        xml_fail(x, PRT_ERROR_BAD_INPUT, c,
                 std::string("in ") + describe(parent) + " must be a <" + p.element +
                     " name=\"" + p.name + "\">");
      if (p.node)
        xml_fail(x, PRT_ERROR_BAD_INPUT, c,
                 "is given twice in " + describe(parent) + " (first" + where(x, p.node) + ")");
      if (!c.attribute("value")) xml_fail(x, PRT_ERROR_BAD_INPUT, c, "has no value attribute");
      p.node = c;
    }
  }
}

int integer_property(const XmlContext& x, const pugi::xml_node& n, int min_value,
                     const char* min_text) {
  std::string v = n.attribute("value").value();
  int i = 0;
  if (!parse_int(v, &i)) xml_fail(x, PRT_ERROR_BAD_INPUT, n, "value " + in_quotes(v) + " is not an integer");
  if (i < min_value) xml_fail(x, PRT_ERROR_BAD_INPUT, n, "value " + in_quotes(v) + " must be " + min_text);
  return i;
}

std::string resolve(const std::string& xml_path, const std::string& value) {
  fs::path p(value);
  if (p.is_absolute()) return value;
  fs::path folder = fs::path(xml_path).parent_path();
  if (folder.empty()) return value;
  return (folder / p).string();
}

void parse_albedo(const XmlContext& x, const pugi::xml_node& n, float out[3]) {
  std::string v = n.attribute("value").value();
  // "r, g, b" / "r,g,b" (comma separated, spaces around commas allowed), "r g b", or one value
  // for all three.
  std::vector<std::string> tokens;
  if (v.find(',') != std::string::npos) {
    size_t start = 0;
    for (;;) {
      size_t comma = v.find(',', start);
      std::string t = trim(v.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (t.empty())
        xml_fail(x, PRT_ERROR_BAD_INPUT, n,
                 "value " + in_quotes(v) + " is not \"r, g, b\" (empty component)");
      tokens.push_back(t);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  } else {
    std::string cur;
    for (char c : v + " ") {
      if (is_space(c)) {
        if (!cur.empty()) tokens.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
  }
  if (tokens.size() != 1 && tokens.size() != 3)
    xml_fail(x, PRT_ERROR_BAD_INPUT, n,
             "value " + in_quotes(v) + " has " + std::to_string(tokens.size()) +
                 " components, expected 3 (\"r, g, b\") or 1");
  double c[3];
  for (size_t i = 0; i < tokens.size(); ++i) {
    const std::string& t = tokens[i];
    if (!parse_double(t.data(), t.data() + t.size(), &c[i]) || !std::isfinite(c[i]))
      xml_fail(x, PRT_ERROR_BAD_INPUT, n, "value " + in_quotes(v) + ": " + in_quotes(t) + " is not a number");
    if (!(c[i] >= 0.0 && c[i] <= 1.0))
      xml_fail(x, PRT_ERROR_BAD_INPUT, n,
               "value " + in_quotes(v) + ": " + in_quotes(t) + " is outside [0, 1]");
  }
  if (tokens.size() == 1) c[1] = c[2] = c[0];
  for (int i = 0; i < 3; ++i) out[i] = static_cast<float>(c[i]);
}

// ---------------------------------------------------------------------------------------------
// Binary transport
// ---------------------------------------------------------------------------------------------

constexpr size_t kHeaderBytesV1 = 32;
constexpr size_t kHeaderBytes = 48;  // version 2
size_t header_bytes(uint32_t version) { return version == 1 ? kHeaderBytesV1 : kHeaderBytes; }

void put_u32(unsigned char* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
void put_u64(unsigned char* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
uint32_t get_u32(const unsigned char* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p[i]) << (8 * i);
  return v;
}
uint64_t get_u64(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}

// vertex_count * channels * (order+1)^2, the number of floats; PRT_ERROR_OVERFLOW naming `what`.
size_t transport_floats(uint64_t vertex_count, uint32_t channels, uint32_t order,
                        const std::string& what) {
  if (vertex_count > std::numeric_limits<size_t>::max())
    fail(PRT_ERROR_OVERFLOW, what + ": vertex_count " + std::to_string(vertex_count) +
                                 " does not fit in memory sizes");
  size_t coeffs = static_cast<size_t>(order + 1) * (order + 1);
  size_t n = checked_mul(static_cast<size_t>(vertex_count), channels, what.c_str());
  return checked_mul(n, coeffs, what.c_str());
}

std::string hex_bytes(const unsigned char* p, size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    if (i) s += ' ';
    s += digits[p[i] >> 4];
    s += digits[p[i] & 15];
  }
  return s;
}

}  // namespace

// -------------------------------------------------------------------------------------------------
// prt.xml
// -------------------------------------------------------------------------------------------------

HomeworkScene read_homework_scene(const std::string& xml_path) {
  XmlContext x;
  x.path = xml_path;
  x.buffer = read_whole_file(xml_path);

  pugi::xml_document doc;
  pugi::xml_parse_result r = doc.load_buffer(x.buffer.data(), x.buffer.size(),
                                             pugi::parse_default, pugi::encoding_auto);
  if (!r) {
    int column = 0;
    int line = line_of_offset(x.buffer, r.offset, &column);
    fail(PRT_ERROR_BAD_INPUT, xml_path + ": malformed XML at line " + std::to_string(line) +
                                  ", column " + std::to_string(column) + " (offset " +
                                  std::to_string(r.offset) + "): " + r.description());
  }

  pugi::xml_node scene = doc.document_element();
  if (std::strcmp(scene.name(), "scene") != 0)
    fail(PRT_ERROR_BAD_INPUT, xml_path + ": the root element is <" + std::string(scene.name()) +
                                  ">, not <scene>" + where(x, scene));

  HomeworkScene out;

  // <integrator type="prt">
  std::vector<pugi::xml_node> integrators;
  collect(scene, "integrator", &integrators);
  pugi::xml_node integ;
  for (const auto& n : integrators) {
    if (std::strcmp(n.attribute("type").value(), "prt") != 0) continue;
    if (integ)
      xml_fail(x, PRT_ERROR_BAD_INPUT, n,
               "appears twice (first" + where(x, integ) + "); the scene must have one");
    integ = n;
  }
  if (!integ) {
    std::string found;
    for (const auto& n : integrators) found += (found.empty() ? "" : ", ") + describe(n);
    fail(PRT_ERROR_BAD_INPUT, xml_path + ": no <integrator type=\"prt\"> in <scene>" +
                                  (found.empty() ? "" : " (found " + found + ")"));
  }

  Property ip[] = {{"type", "string", {}},
                   {"bounce", "integer", {}},
                   {"PRTSampleCount", "integer", {}},
                   {"cubemap", "string", {}}};
  find_properties(x, integ, ip, 4);
  if (ip[0].node) {
    std::string t = ip[0].node.attribute("value").value();
    if (t == "interreflected") t = "interreflection";  // prt's spelling, accepted as an alias
    if (t != "unshadowed" && t != "shadowed" && t != "interreflection")
      xml_fail(x, PRT_ERROR_BAD_INPUT, ip[0].node,
               "value " + in_quotes(t) + " is not unshadowed, shadowed or interreflected (or interreflection)");
    out.type = t;
  }
  if (ip[1].node) out.bounce = integer_property(x, ip[1].node, 0, "0 or more");
  if (ip[2].node) out.sample_count = integer_property(x, ip[2].node, 1, "1 or more");
  if (!ip[3].node)
    xml_fail(x, PRT_ERROR_BAD_INPUT, integ, "has no <string name=\"cubemap\"> (the environment folder)");
  {
    std::string c = ip[3].node.attribute("value").value();
    if (trim(c).empty()) xml_fail(x, PRT_ERROR_BAD_INPUT, ip[3].node, "value is empty");
    out.cubemap = resolve(xml_path, c);
  }

  // <mesh type="obj">
  std::vector<pugi::xml_node> meshes;
  collect(scene, "mesh", &meshes);
  if (meshes.empty())
    fail(PRT_ERROR_BAD_INPUT, xml_path + ": no <mesh type=\"obj\"> in <scene>");
  if (meshes.size() > 1)
    xml_fail(x, PRT_ERROR_UNSUPPORTED, meshes[1],
             "is a second mesh (the first" + where(x, meshes[0]) + "): prt bakes one mesh, as " +
                 "the homework does; found " + std::to_string(meshes.size()));
  const pugi::xml_node mesh = meshes[0];
  pugi::xml_attribute mtype = mesh.attribute("type");
  if (!mtype) xml_fail(x, PRT_ERROR_BAD_INPUT, mesh, "has no type attribute (expected \"obj\")");
  if (std::strcmp(mtype.value(), "obj") != 0)
    xml_fail(x, PRT_ERROR_UNSUPPORTED, mesh,
             "is not supported: only <mesh type=\"obj\"> meshes can be baked");
  Property mp[] = {{"filename", "string", {}}};
  find_properties(x, mesh, mp, 1);
  if (!mp[0].node) xml_fail(x, PRT_ERROR_BAD_INPUT, mesh, "has no <string name=\"filename\">");
  {
    std::string f = mp[0].node.attribute("value").value();
    if (trim(f).empty()) xml_fail(x, PRT_ERROR_BAD_INPUT, mp[0].node, "value is empty");
    out.mesh = resolve(xml_path, f);
  }
  // A transform would move the normals against the environment: refuse rather than ignore it.
  if (pugi::xml_node t = mesh.child("transform"))
    xml_fail(x, PRT_ERROR_UNSUPPORTED, t,
             "in " + describe(mesh) + " is not supported: bake the mesh in world space");

  // <bsdf type="diffuse"> with <color name="albedo">
  pugi::xml_node bsdf;
  for (pugi::xml_node c = mesh.child("bsdf"); c; c = c.next_sibling("bsdf")) {
    if (bsdf) xml_fail(x, PRT_ERROR_BAD_INPUT, c, "appears twice in " + describe(mesh));
    bsdf = c;
  }
  if (bsdf) {
    if (std::strcmp(bsdf.attribute("type").value(), "diffuse") != 0)
      xml_fail(x, PRT_ERROR_UNSUPPORTED, bsdf,
               "is not supported: prt bakes diffuse transport (<bsdf type=\"diffuse\">)");
    Property bp[] = {{"albedo", "color", {}}};
    find_properties(x, bsdf, bp, 1);
    if (bp[0].node) {
      parse_albedo(x, bp[0].node, out.albedo);
      out.has_albedo = true;
    }
  }
  return out;
}

// -------------------------------------------------------------------------------------------------
// light.txt
// -------------------------------------------------------------------------------------------------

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

// -------------------------------------------------------------------------------------------------
// transport.txt
// -------------------------------------------------------------------------------------------------

std::string format_transport(size_t vertex_count, const std::vector<uint32_t>& file_corners,
                             const float* transport, size_t stride, int coeffs) {
  StringSink sink;
  format_transport_to(sink, vertex_count, file_corners, transport, stride, coeffs);
  return sink.str();
}

void format_transport_to(Sink& out, size_t vertex_count, const std::vector<uint32_t>& file_corners,
                         const float* transport, size_t stride, int coeffs) {
  if (coeffs < 0) fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: negative coefficient count");
  if (stride < static_cast<size_t>(coeffs))
    fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: stride " + std::to_string(stride) +
                                         " is below the coefficient count " + std::to_string(coeffs));
  if (!transport && coeffs > 0 && !file_corners.empty())
    fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: transport is NULL");

  // Each value takes at most 15 characters and a space; the put_g9 buffer margin is 24.
  const size_t per_line = checked_mul(static_cast<size_t>(coeffs), 16, "transport.txt") + 1 + 24;
  {
    char* p = out.reserve(32);
    auto r = std::to_chars(p, p + 24, vertex_count);
    *r.ptr = '\n';
    out.commit(size_t(r.ptr + 1 - p));
  }
  for (size_t i = 0; i < file_corners.size(); ++i) {
    size_t v = file_corners[i];
    if (v >= vertex_count)
      fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: corner " + std::to_string(i) +
                                           " names vertex " + std::to_string(v) + " of " +
                                           std::to_string(vertex_count));
    const float* t = transport + v * stride;
    char* const line = out.reserve(per_line);
    char* p = line;
    for (int k = 0; k < coeffs; ++k) {
      float f = t[k];
      if (!std::isfinite(f))
        fail(PRT_ERROR_INVALID_ARGUMENT, "format_transport: vertex " + std::to_string(v) +
                                             " coefficient " + std::to_string(k) + " is not finite");
      p = put_g9(p, f);
      *p++ = ' ';
    }
    *p++ = '\n';
    out.commit(size_t(p - line));
  }
}

// -------------------------------------------------------------------------------------------------
// Binary transport
// -------------------------------------------------------------------------------------------------

std::string encode_transport(const TransportFile& t) {
  const char* what = "encode_transport";
  if (t.version != 1 && t.version != 2)
    fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": version " + std::to_string(t.version) + " is not 1 or 2");
  if (t.version == 2 && t.type > PRT_TRANSPORT_INTERREFLECTED)
    fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": type " + std::to_string(t.type) + " is not 0, 1 or 2");
  if (t.version == 2)
    for (int c = 0; c < 3; ++c)
      if (!(t.albedo[c] >= 0.0f && t.albedo[c] <= 1.0f))
        fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": albedo[" + std::to_string(c) + "] " +
                                             std::to_string(t.albedo[c]) + " is outside [0, 1]");
  if (t.order > PRT_MAX_ORDER)
    fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": order " + std::to_string(t.order) +
                                         " is above " + std::to_string(PRT_MAX_ORDER));
  if (t.channels != 1 && t.channels != 3)
    fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": channels " +
                                         std::to_string(t.channels) + " is not 1 or 3");
  if (t.units > 1)
    fail(PRT_ERROR_INVALID_ARGUMENT,
         std::string(what) + ": units " + std::to_string(t.units) + " is not 0 or 1");
  size_t n = transport_floats(t.vertex_count, t.channels, t.order, what);
  if (t.data.size() != n)
    fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": data has " +
                                         std::to_string(t.data.size()) + " floats, the header " +
                                         std::to_string(n));
  size_t coeffs = static_cast<size_t>(t.order + 1) * (t.order + 1);
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(t.data[i]))
      fail(PRT_ERROR_INVALID_ARGUMENT,
           std::string(what) + ": vertex " + std::to_string(i / (coeffs * t.channels)) +
               " channel " + std::to_string(i / coeffs % t.channels) + " coefficient " +
               std::to_string(i % coeffs) + " is not finite");

  const size_t head = header_bytes(t.version);
  size_t data_bytes = checked_mul(n, 4, what);
  if (data_bytes > std::numeric_limits<size_t>::max() - head)
    fail(PRT_ERROR_OVERFLOW, std::string(what) + ": file size overflows");
  std::string out(head + data_bytes, '\0');
  unsigned char* p = reinterpret_cast<unsigned char*>(&out[0]);
  std::memcpy(p, "PRTT", 4);
  put_u32(p + 4, t.version);
  put_u32(p + 8, t.order);
  put_u32(p + 12, t.channels);
  put_u64(p + 16, t.vertex_count);
  put_u32(p + 24, t.units);
  if (t.version == 1) {
    put_u32(p + 28, 0);
  } else {
    put_u32(p + 28, t.type);
    for (int c = 0; c < 3; ++c) {
      uint32_t u;
      std::memcpy(&u, &t.albedo[c], 4);
      put_u32(p + 32 + 4 * c, u);
    }
    put_u32(p + 44, 0);
  }
  unsigned char* d = p + head;
  if (kLittleEndianHost) {
    if (n) std::memcpy(d, t.data.data(), data_bytes);
  } else {
    for (size_t i = 0; i < n; ++i) {
      uint32_t u;
      std::memcpy(&u, &t.data[i], 4);
      put_u32(d + 4 * i, u);
    }
  }
  return out;
}

TransportFile read_transport(const std::string& path) {
  static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559,
                "the transport file stores IEEE-754 binary32");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) fail(PRT_ERROR_IO, path + ": cannot open: " + errno_text(errno));
  struct Closer {
    std::FILE* f;
    ~Closer() { std::fclose(f); }
  } closer{f};

  auto read_fail = [&](const char* what) {
    fail(PRT_ERROR_IO, path + ": cannot read " + what + ": " + errno_text(errno));
  };

  unsigned char h[kHeaderBytes] = {};
  size_t got = std::fread(h, 1, kHeaderBytesV1, f);
  if (got < kHeaderBytesV1) {
    if (std::ferror(f)) read_fail("the header");
    fail(PRT_ERROR_BAD_INPUT, path + ": truncated header: " + std::to_string(got) +
                                  " bytes, the header has " + std::to_string(kHeaderBytesV1));
  }
  if (std::memcmp(h, "PRTT", 4) != 0)
    fail(PRT_ERROR_BAD_INPUT, path + ": magic is " + hex_bytes(h, 4) +
                                  ", not \"PRTT\" (50 52 54 54): not a prt transport file");
  TransportFile t;
  uint32_t version = get_u32(h + 4);
  t.order = get_u32(h + 8);
  t.channels = get_u32(h + 12);
  t.vertex_count = get_u64(h + 16);
  t.units = get_u32(h + 24);
  if (version != 1 && version != 2)
    fail(PRT_ERROR_BAD_INPUT, path + ": version " + std::to_string(version) +
                                  " is not supported (this prt reads versions 1 and 2)");
  t.version = version;
  const size_t head = header_bytes(version);
  if (version == 2) {
    got = std::fread(h + kHeaderBytesV1, 1, head - kHeaderBytesV1, f);
    if (got < head - kHeaderBytesV1) {
      if (std::ferror(f)) read_fail("the header");
      fail(PRT_ERROR_BAD_INPUT, path + ": truncated header: " + std::to_string(kHeaderBytesV1 + got) +
                                    " bytes, the version 2 header has " + std::to_string(head));
    }
  }
  const size_t reserved_at = version == 1 ? 28 : 44;
  uint32_t reserved = get_u32(h + reserved_at);
  if (t.order > PRT_MAX_ORDER)
    fail(PRT_ERROR_BAD_INPUT, path + ": order " + std::to_string(t.order) + " is above " +
                                  std::to_string(PRT_MAX_ORDER));
  if (t.channels != 1 && t.channels != 3)
    fail(PRT_ERROR_BAD_INPUT,
         path + ": channels " + std::to_string(t.channels) + " is not 1 or 3");
  if (t.units > 1)
    fail(PRT_ERROR_BAD_INPUT, path + ": units " + std::to_string(t.units) +
                                  " is not 0 (radiance) or 1 (geometric)");
  if (version == 2) {
    t.type = get_u32(h + 28);
    if (t.type > PRT_TRANSPORT_INTERREFLECTED)
      fail(PRT_ERROR_BAD_INPUT, path + ": type " + std::to_string(t.type) +
                                    " is not 0 (unshadowed), 1 (shadowed) or 2 (interreflected)");
    for (int c = 0; c < 3; ++c) {
      const uint32_t u = get_u32(h + 32 + 4 * c);
      std::memcpy(&t.albedo[c], &u, 4);
      if (!(t.albedo[c] >= 0.0f && t.albedo[c] <= 1.0f))
        fail(PRT_ERROR_BAD_INPUT, path + ": albedo[" + std::to_string(c) + "] " + std::to_string(t.albedo[c]) +
                                      " is outside [0, 1]");
    }
  } else {
    t.type = 0;
    t.albedo[0] = t.albedo[1] = t.albedo[2] = 0.0f;  // unknown
  }
  if (reserved != 0)
    fail(PRT_ERROR_BAD_INPUT, path + ": reserved field (bytes " + std::to_string(reserved_at) + "-" +
                                  std::to_string(reserved_at + 3) + ") is " + std::to_string(reserved) + ", not 0");

  const std::string size_what = path + ": data size (vertex_count " +
                                std::to_string(t.vertex_count) + " x channels " +
                                std::to_string(t.channels) + " x (order+1)^2 " +
                                std::to_string((t.order + 1) * (t.order + 1)) + " x 4 bytes)";
  size_t n = transport_floats(t.vertex_count, t.channels, t.order, size_what);
  size_t data_bytes = checked_mul(n, 4, size_what.c_str());

  // The remaining length, without reading it into memory first.
  if (std::fseek(f, 0, SEEK_END) != 0) read_fail("the file length");
  long end = std::ftell(f);
  if (end < 0) read_fail("the file length");
  if (static_cast<size_t>(end) < head)
    fail(PRT_ERROR_BAD_INPUT, path + ": truncated header (the file shrank while reading)");
  size_t remaining = static_cast<size_t>(end) - head;
  if (remaining < data_bytes)
    fail(PRT_ERROR_BAD_INPUT, path + ": truncated data: " + std::to_string(remaining) +
                                  " bytes after the header, vertex_count " +
                                  std::to_string(t.vertex_count) + " needs " +
                                  std::to_string(data_bytes));
  if (remaining > data_bytes)
    fail(PRT_ERROR_BAD_INPUT, path + ": " + std::to_string(remaining - data_bytes) +
                                  " extra bytes after the data (vertex_count " +
                                  std::to_string(t.vertex_count) + " needs " +
                                  std::to_string(data_bytes) + ")");
  if (std::fseek(f, static_cast<long>(head), SEEK_SET) != 0) read_fail("the data");

  t.data.resize(n);
  if (n) {
    if (std::fread(t.data.data(), 4, n, f) != n) {
      if (std::ferror(f)) read_fail("the data");
      fail(PRT_ERROR_BAD_INPUT, path + ": truncated data (the file shrank while reading)");
    }
    if (!kLittleEndianHost) {
      for (size_t i = 0; i < n; ++i) {
        unsigned char b[4];
        std::memcpy(b, &t.data[i], 4);
        uint32_t u = get_u32(b);
        std::memcpy(&t.data[i], &u, 4);
      }
    }
  }
  size_t coeffs = static_cast<size_t>(t.order + 1) * (t.order + 1);
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(t.data[i]))
      fail(PRT_ERROR_BAD_INPUT,
           path + ": vertex " + std::to_string(i / (coeffs * t.channels)) + " channel " +
               std::to_string(i / coeffs % t.channels) + " coefficient " +
               std::to_string(i % coeffs) + " is not finite (" +
               (std::isnan(t.data[i]) ? "NaN" : "Inf") + ")");
  return t;
}

}  // namespace prt
