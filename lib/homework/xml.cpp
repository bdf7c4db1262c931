// prt.xml (docs/formats.md describes every rule implemented here).
#include "homework/xml.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <vector>

#include <pugixml.hpp>

#include "homework/failure.hpp"
#include "homework/text.hpp"

namespace fs = std::filesystem;

namespace prt::homework {
namespace {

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

}  // namespace

HomeworkScene read_homework_scene(const std::string& xml_path) {
  XmlContext x;
  x.path = xml_path;
  x.buffer = read_file(xml_path);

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

prt_transport_type homework_transport_type(const std::string& type) {
  return type == "shadowed"          ? PRT_TRANSPORT_SHADOWED
         : type == "interreflection" ? PRT_TRANSPORT_INTERREFLECTED
                                     : PRT_TRANSPORT_UNSHADOWED;
}

void homework_scene_to_c(const HomeworkScene& hs, const std::string& xml_path,
                         prt_homework_scene& out) {
  out = prt_homework_scene{sizeof(prt_homework_scene)};
  out.type = homework_transport_type(hs.type);
  out.bounce = hs.bounce;
  out.sample_count = hs.sample_count;
  const struct {
    const std::string* src;
    char* dst;
    size_t cap;
  } paths[] = {{&hs.cubemap, out.cubemap, sizeof out.cubemap}, {&hs.mesh, out.mesh, sizeof out.mesh}};
  for (const auto& p : paths) {
    if (p.src->size() >= p.cap)
      fail(PRT_ERROR_UNSUPPORTED, xml_path + ": path longer than " + std::to_string(p.cap - 1) +
                                      " bytes: " + *p.src);
    std::memcpy(p.dst, p.src->c_str(), p.src->size() + 1);
  }
  out.has_albedo = hs.has_albedo ? 1 : 0;
  for (int i = 0; i < 3; ++i) out.albedo[i] = hs.albedo[i];
}

}  // namespace prt::homework
