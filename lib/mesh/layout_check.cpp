// OFF and PLY layout checks. OpenMesh's OFF and PLY readers loop over a face's corner count
// as read from the file, with no end-of-file test inside the loop (and in binary files they
// read garbage past the end): a corrupt count of 3e9 spins for minutes and takes gigabytes.
// These checks walk the face lists the way OpenMesh will read them and reject a face list
// that runs past the end of the file. Anything else odd is left to OpenMesh to report.

#include <algorithm>
#include <cctype>

#include "common/text.hpp"
#include "core/error.hpp"
#include "mesh/internal.hpp"

namespace prt::mesh_detail {
namespace {

// Whitespace-separated tokens, as `istream >> x` reads them.
struct TokenCursor {
  const std::string& s;
  size_t pos;
  bool next(std::string_view& t) {
    while (pos < s.size() && std::isspace(static_cast<unsigned char>(s[pos]))) ++pos;
    if (pos >= s.size()) return false;
    const size_t a = pos;
    while (pos < s.size() && !std::isspace(static_cast<unsigned char>(s[pos]))) ++pos;
    t = std::string_view(s.data() + a, pos - a);
    return true;
  }
  bool skip(unsigned long long n) {
    std::string_view t;
    for (unsigned long long i = 0; i < n; ++i)
      if (!next(t)) return false;
    return true;
  }
  void skip_line() {  // what getline does after a token
    while (pos < s.size() && s[pos] != '\n') ++pos;
    if (pos < s.size()) ++pos;
  }
};

// An unsigned count as `istream >> unsigned` reads it ("-1" wraps around). False: not a number.
bool parse_count(std::string_view t, unsigned long long& n) {
  bool neg = false;
  if (!t.empty() && (t[0] == '-' || t[0] == '+')) {
    neg = t[0] == '-';
    t.remove_prefix(1);
  }
  size_t i = 0;
  n = 0;
  while (i < t.size() && t[i] >= '0' && t[i] <= '9') {
    n = std::min<unsigned long long>(n * 10 + unsigned(t[i] - '0'), 1ull << 40);
    ++i;
  }
  if (i == 0) return false;
  if (neg && n != 0) n = 1ull << 40;  // wraps to a huge unsigned
  return true;
}

// A coordinate token of vertex v (0-based) of an OFF/PLY text file: OpenMesh's stream read
// would fail on nan/inf/garbage and go on with uninitialised values, so they are errors here.
void check_coordinate(const std::string& path, unsigned long long v, std::string_view t) {
  float x = 0;
  if (!parse_float(t, x))
    fail(PRT_ERROR_BAD_INPUT, path + ": vertex " + std::to_string(v) + ": '" + std::string(t) +
                                  "' is not a number");
  if (!std::isfinite(x))
    fail(PRT_ERROR_BAD_INPUT, path + ": vertex " + std::to_string(v) + " has a non-finite position");
}

[[noreturn]] void truncated(const std::string& path, unsigned long long face) {
  fail(PRT_ERROR_BAD_INPUT, path + ": face " + std::to_string(face) +
                                " runs past the end of the file (corrupt corner or face count)");
}

uint32_t read_u32_le(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + size_t(i)]);
  return v;
}

}  // namespace

void check_off(const std::string& path, const std::string& s) {
  // Header as OpenMesh parses it: [ST][C][N][4][n]OFF[ BINARY]
  size_t p = 0;
  bool st = false, c = false, n = false;
  if (s.compare(p, 2, "ST") == 0) st = true, p += 2;
  if (p < s.size() && s[p] == 'C') c = true, ++p;
  if (p < s.size() && s[p] == 'N') n = true, ++p;
  if (s.compare(p, 3, "OFF") != 0) return;  // OpenMesh will refuse it
  // (compare() throws std::out_of_range past the end: a file that is just "OFF" must not.)
  const bool binary = s.size() >= p + 10 && s.compare(p + 4, 6, "BINARY") == 0;
  const size_t eol = s.find('\n');
  if (eol == std::string::npos)  // OpenMesh's header line would be the whole file
    fail(PRT_ERROR_BAD_INPUT, path + ": malformed OFF header: no line after the OFF line");
  const size_t body = eol + 1;
  // OpenMesh reads the counts into uninitialised variables and loops over them without an
  // end-of-file test, and a face's corner count that it fails to read keeps the previous value
  // (the vertex count, at the first face): a missing count, a vertex list that ends early or a
  // corner count that is not a number make it push billions of corners (found by
  // fuzz/fuzz_mesh). So each of these is an error here.
  if (binary) {
    if (body + 12 > s.size())
      fail(PRT_ERROR_BAD_INPUT, path + ": truncated OFF header (no vertex, face and edge counts)");
    const unsigned long long nv = read_u32_le(s, body), nf = read_u32_le(s, body + 4);
    const unsigned long long vbytes = 12 + (n ? 12 : 0) + (c ? 12 : 0) + (st ? 8 : 0);
    unsigned long long at = body + 12 + nv * vbytes;
    for (unsigned long long f = 0; f < nf; ++f) {
      if (at + 4 > s.size()) truncated(path, f);
      const unsigned long long k = read_u32_le(s, size_t(at));
      at += 4 + 4 * k;
      if (at > s.size()) truncated(path, f);
    }
    return;
  }
  TokenCursor t{s, body};
  std::string_view tok;
  // An unsigned 32-bit count, the whole token (what `istream >> unsigned` reads without failing
  // or wrapping).
  auto count = [](std::string_view x, unsigned long long& v) {
    if (!x.empty() && x[0] == '+') x.remove_prefix(1);
    v = 0;
    for (char ch : x) {
      if (ch < '0' || ch > '9') return false;
      v = std::min<unsigned long long>(v * 10 + unsigned(ch - '0'), 1ull << 40);
    }
    return !x.empty() && v <= 0xffffffffull;
  };
  unsigned long long nv = 0, nf = 0, ne = 0;
  if (!t.next(tok) || !count(tok, nv) || !t.next(tok) || !count(tok, nf) || !t.next(tok) ||
      !count(tok, ne))
    fail(PRT_ERROR_BAD_INPUT, path + ": malformed OFF header: expected the vertex, face and edge "
                                     "counts after the OFF line");
  auto ends = [&](unsigned long long v) {
    fail(PRT_ERROR_BAD_INPUT, path + ": the file ends inside vertex " + std::to_string(v) +
                                  " (the header says " + std::to_string(nv) + " vertices)");
  };
  for (unsigned long long v = 0; v < nv; ++v) {
    for (int k = 0; k < 3; ++k) {
      if (!t.next(tok)) ends(v);
      check_coordinate(path, v, tok);
    }
    if (n && !t.skip(3)) ends(v);
    t.skip_line();
  }
  for (unsigned long long f = 0; f < nf; ++f) {
    unsigned long long k = 0;
    if (!t.next(tok)) truncated(path, f);
    if (!count(tok, k))
      fail(PRT_ERROR_BAD_INPUT, path + ": face " + std::to_string(f) + ": corner count '" +
                                    std::string(tok.substr(0, 32)) + "' is not a number");
    if (!t.skip(k)) truncated(path, f);
    if (c) {
      t.skip_line();
      continue;
    }
    // Without the C prefix OpenMesh does not read the rest of a face's line: a face colour
    // there would be read as the next faces (it is legal OFF, but OpenMesh cannot take it).
    for (size_t q = t.pos; q < s.size() && s[q] != '\n'; ++q)
      if (!std::isspace(static_cast<unsigned char>(s[q])))
        fail(PRT_ERROR_UNSUPPORTED,
             path + ": face " + std::to_string(f) +
                 " has values after its corners (a face colour?): OpenMesh reads them only "
                 "in a COFF file");
  }
}

void check_ply(const std::string& path, const std::string& s) {
  struct Prop {
    bool list = false;
    int count_size = 0, value_size = 0;
    bool count_signed = false;
    bool indices = false;
    bool coordinate = false;  // x, y or z
    bool real = false;        // float or double values (else integers)
  };
  struct Element {
    std::string name;
    unsigned long long count = 0;
    std::vector<Prop> props;
  };
  auto type_size = [](std::string_view t, bool* is_signed) -> int {
    if (is_signed) *is_signed = t == "char" || t == "int8" || t == "short" || t == "int16" ||
                                t == "int" || t == "int32";
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" ||
        t == "float32")
      return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
  };
  std::vector<Element> elements;
  int format = -1;  // 0 ascii, 1 little endian, 2 big endian
  size_t pos = 0, body = std::string::npos;
  std::vector<std::string_view> tok;
  // OpenMesh reads the header keyword by keyword and loops forever once its stream fails
  // before end_header (no end_header, "element vertex banana", "property list uchar" eating
  // end_header as a type name: found by fuzz/fuzz_mesh), so every header line must have the
  // exact shape of its keyword here, and the header must end.
  size_t line_no = 0;
  auto bad_header = [&](std::string_view line) {
    std::string text(line.substr(0, 80));
    for (char& ch : text)
      if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) > 0x7e) ch = '?';
    fail(PRT_ERROR_BAD_INPUT, path + ": malformed PLY header at line " + std::to_string(line_no) +
                                  ": '" + text + "'");
  };
  // What `istream >> unsigned` (OpenMesh's element count) takes without failing: an optional
  // sign and at most 2^32 - 1.
  auto count_ok = [](std::string_view t) {
    if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.remove_prefix(1);
    unsigned long long v = 0;
    for (char ch : t) {
      if (ch < '0' || ch > '9') return false;
      v = std::min<unsigned long long>(v * 10 + unsigned(ch - '0'), 1ull << 40);
    }
    return !t.empty() && v <= 0xffffffffull;
  };
  // A plain decimal version ("1.0"), which `istream >> float` always takes.
  auto version_ok = [](std::string_view t) {
    if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.remove_prefix(1);
    size_t digits = 0, dots = 0;
    for (char ch : t) {
      if (ch >= '0' && ch <= '9') ++digits;
      else if (ch == '.') ++dots;
      else return false;
    }
    return digits > 0 && digits <= 16 && dots <= 1;
  };
  while (pos < s.size()) {
    size_t eol = s.find('\n', pos);
    if (eol == std::string::npos) eol = s.size();
    const std::string_view line(s.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    tokenize(line, tok);
    if (tok.empty()) continue;
    if (line_no == 1 && (tok[0] != "ply" || tok.size() != 1)) {
      // OpenMesh takes "PLY" too, and then loops on the header, logging until memory runs out
      // (found by fuzz/fuzz_mesh); anything else it refuses by itself.
      if (to_lower(std::string(line.substr(0, 3))) == "ply")
        fail(PRT_ERROR_BAD_INPUT, path + ": not a PLY file (the first line is not \"ply\")");
      return;
    }
    if (tok[0] == "end_header") {
      if (tok.size() != 1) bad_header(line);
      body = std::min(pos, s.size());
      break;
    }
    if (tok[0] == "comment" || tok[0] == "obj_info") continue;  // OpenMesh skips the line
    const bool shaped = (tok[0] == "ply" && tok.size() == 1 && line_no == 1) ||
                        (tok[0] == "format" && tok.size() == 3 && version_ok(tok[2])) ||
                        (tok[0] == "element" && tok.size() == 3 && count_ok(tok[2])) ||
                        (tok[0] == "property" && tok.size() >= 3 && tok.size() == (tok[1] == "list" ? 5u : 3u));
    if (!shaped) bad_header(line);
    // OpenMesh adds a property to its last element without looking: one before any element
    // writes through an invalid pointer (a crash, found by fuzz/fuzz_mesh).
    if (tok[0] == "property" && elements.empty())
      fail(PRT_ERROR_BAD_INPUT, path + ": malformed PLY header at line " + std::to_string(line_no) +
                                    ": a property before any element");
    if (tok[0] == "format" && tok.size() > 1) {
      format = tok[1] == "ascii" ? 0 : tok[1] == "binary_little_endian" ? 1
               : tok[1] == "binary_big_endian"                          ? 2
                                                                        : -1;
    } else if (tok[0] == "element" && tok.size() > 2) {
      Element e;
      e.name = std::string(tok[1]);
      if (!parse_count(tok[2], e.count)) return;
      elements.push_back(e);
    } else if (tok[0] == "property" && !elements.empty()) {
      Prop pr;
      if (tok.size() > 4 && tok[1] == "list") {
        pr.list = true;
        pr.count_size = type_size(tok[2], &pr.count_signed);
        pr.value_size = type_size(tok[3], nullptr);
        pr.indices = tok[4] == "vertex_indices" || tok[4] == "vertex_index";
        pr.real = tok[3] == "float" || tok[3] == "float32" || tok[3] == "double" || tok[3] == "float64";
      } else if (tok.size() > 2) {
        pr.value_size = type_size(tok[1], nullptr);
        pr.coordinate = tok[2] == "x" || tok[2] == "y" || tok[2] == "z";
        pr.real = tok[1] == "float" || tok[1] == "float32" || tok[1] == "double" || tok[1] == "float64";
      }
      // An unknown type leaves the layout (and so where OpenMesh's reads go) undefined.
      if (pr.value_size == 0 || (pr.list && pr.count_size == 0))
        fail(PRT_ERROR_UNSUPPORTED, path + ": PLY header line " + std::to_string(line_no) +
                                        ": unknown property type in '" + std::string(line.substr(0, 80)) + "'");
      elements.back().props.push_back(pr);
    }
  }
  if (body == std::string::npos)
    fail(PRT_ERROR_BAD_INPUT, path + ": the PLY header has no end_header line");
  if (format < 0) return;  // OpenMesh will refuse it
  // OpenMesh's layout: in the face element, the properties before vertex_indices are dropped;
  // elsewhere, and after it, every property (a list too) is one scalar of its value type.
  for (Element& e : elements) {
    if (e.name != "face") continue;
    auto it = std::find_if(e.props.begin(), e.props.end(), [](const Prop& p) { return p.indices; });
    if (it == e.props.end()) return;  // no corner lists: nothing loops
    e.props.erase(e.props.begin(), it);
    for (auto q = e.props.begin() + 1; q != e.props.end(); ++q) q->indices = false;
  }
  if (format == 0) {
    // Every value OpenMesh will read must be a number of its type that `istream >>` takes: once
    // one read fails, its stream fails for good, and the face loop goes on with a stale corner
    // count (billions of corners from a few bytes; found by fuzz/fuzz_mesh). So are the ends.
    TokenCursor t{s, body};
    std::string_view tk;
    auto bad_value = [&](const Element& e, unsigned long long i, const char* what) {
      fail(PRT_ERROR_BAD_INPUT, path + ": " + e.name + " " + std::to_string(i) + ": " +
                                    (tk.empty() ? std::string("the file ends") : "'" + std::string(tk.substr(0, 32)) + "' " + what));
    };
    auto integer = [](std::string_view x) {
      if (!x.empty() && (x[0] == '-' || x[0] == '+')) x.remove_prefix(1);
      if (x.empty() || x.size() > 10) return false;
      long long v = 0;
      for (char ch : x) {
        if (ch < '0' || ch > '9') return false;
        v = v * 10 + (ch - '0');
      }
      return v <= 2147483647LL;
    };
    for (const Element& e : elements) {
      if (e.props.empty()) continue;
      for (unsigned long long i = 0; i < e.count; ++i) {
        for (const Prop& pr : e.props) {
          if (e.name != "face" || !pr.indices) {
            tk = {};
            if (!t.next(tk)) bad_value(e, i, "");
            if (e.name == "vertex" && pr.coordinate) check_coordinate(path, i, tk);
            float f = 0;
            if (pr.real ? !(parse_float(tk, f) && std::isfinite(f)) : !integer(tk))
              bad_value(e, i, pr.real ? "is not a finite number" : "is not an integer");
            continue;
          }
          unsigned long long k = 0;
          if (!t.next(tk)) truncated(path, i);
          if (!integer(tk) || tk[0] == '-' || !parse_count(tk, k)) bad_value(e, i, "is not a corner count");
          for (unsigned long long c = 0; c < k; ++c) {
            if (!t.next(tk)) truncated(path, i);
            if (!integer(tk)) bad_value(e, i, "is not a vertex index");
          }
        }
      }
      if (e.name == "face") return;  // OpenMesh stops after the faces
    }
    return;
  }
  unsigned long long at = body;
  for (const Element& e : elements) {
    if (e.props.empty()) continue;
    for (unsigned long long i = 0; i < e.count; ++i) {
      if (at >= s.size()) return;  // OpenMesh tests for the end before each element
      for (const Prop& pr : e.props) {
        if (e.name != "face" || !pr.indices) {
          at += unsigned(pr.value_size);
          continue;
        }
        if (pr.count_size == 0 || pr.value_size == 0) return;  // OpenMesh refuses the type
        if (at + unsigned(pr.count_size) > s.size()) truncated(path, i);
        unsigned long long k = 0;
        for (int b = 0; b < pr.count_size; ++b) {
          const size_t byte = size_t(at) + size_t(format == 1 ? pr.count_size - 1 - b : b);
          k = (k << 8) | static_cast<unsigned char>(s[byte]);
        }
        if (pr.count_signed && pr.count_size == 4 && k >= 0x80000000ull) k = 1ull << 40;
        at += unsigned(pr.count_size) + k * unsigned(pr.value_size);
        if (at > s.size()) truncated(path, i);
      }
    }
    if (e.name == "face") return;
  }
}

}  // namespace prt::mesh_detail
