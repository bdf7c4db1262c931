// OBJ files: a light scan of the file (names bad vertices, checks the face indices, keeps the
// faces OpenMesh drops, takes usemtl/mtllib and `v x y z r g b` vertex colours), the MTL Kd at
// full precision, and OpenMesh's reading checked against the scan (see the quirks in
// openmesh_import.hpp).
#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <unordered_map>

#include "common/read_file.hpp"
#include "core/error.hpp"
#include "mesh/internal.hpp"
#include "mesh/openmesh_import.hpp"

namespace prt::mesh_detail {
namespace {

struct ObjScan {
  std::vector<float> v;  // 3 per `v`
  std::vector<float> vn;
  std::vector<float> vt;  // 2 per `vt` (u, v; a third coordinate is ignored)
  // Vertex colours (`v x y z r g b`, as trimesh and MeshLab write them): 3 per `v`, 1 where a
  // line has none; v_coloured says which lines had one. Both empty until a line has a colour.
  std::vector<float> v_colour;
  std::vector<uint8_t> v_coloured;
  size_t coloured = 0;                       // `v` lines with a colour
  size_t clamped = 0, clamped_line = 0;      // colours outside [0, 1], and the first one's line
  size_t odd_count = 0, odd_line = 0, odd_numbers = 0;  // `v` lines of 5 or 7+ numbers
  size_t v_count = 0, vn_count = 0, vt_count = 0;
  size_t file_size = 0;
  std::vector<uint32_t> face_start{0};
  std::vector<size_t> face_line;
  std::vector<int> face_material;    // index into material_names, -1: none
  std::vector<long long> corner_v;   // 0-based, resolved, not yet range-checked
  std::vector<long long> corner_vn;  // 0-based, resolved, or kNone
  std::vector<long long> corner_vt;  // 0-based, resolved, or kNone
  std::vector<std::string> material_names;
  std::vector<std::pair<std::string, size_t>> mtllibs;  // name as written, line
  static constexpr long long kNone = std::numeric_limits<long long>::min();
};

[[noreturn]] void obj_fail(const std::string& path, size_t line, const std::string& what) {
  fail(PRT_ERROR_BAD_INPUT, path + ": line " + std::to_string(line) + ": " + what);
}

ObjScan scan_obj(const std::string& path) {
  const std::string text = read_whole_file(path);
  ObjScan s;
  s.file_size = text.size();
  std::unordered_map<std::string, int> material_id;
  int current_material = -1;
  std::vector<std::string_view> tok;
  size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string_view line(text.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    // Cheap rejection of lines the scan does not need.
    size_t a = 0;
    while (a < line.size() && is_blank(line[a])) ++a;
    if (a == line.size() || line[a] == '#') continue;
    const char c0 = line[a];
    if (c0 != 'v' && c0 != 'f' && c0 != 'm' && c0 != 'u') continue;
    tokenize(line, tok);
    const std::string_view key = tok[0];
    if (key == "vt") {
      // u [v [w]]: v defaults to 0 (the OBJ spec), w is not used.
      const size_t number = s.vt_count + 1;
      if (tok.size() < 2) obj_fail(path, line_no, "texture coordinate " + std::to_string(number) + " has no u");
      float uv[2] = {0.0f, 0.0f};
      for (size_t k = 0; k < 2 && k + 1 < tok.size(); ++k) {
        if (!parse_float(tok[1 + k], uv[k]))
          obj_fail(path, line_no, "texture coordinate " + std::to_string(number) + ": '" +
                                      std::string(tok[1 + k]) + "' is not a number");
        if (!std::isfinite(uv[k]))
          obj_fail(path, line_no, "texture coordinate " + std::to_string(number) + " is not finite");
      }
      s.vt.insert(s.vt.end(), uv, uv + 2);
      ++s.vt_count;
    } else if (key == "v" || key == "vn") {
      const bool is_v = key == "v";
      const size_t number = (is_v ? s.v_count : s.vn_count) + 1;
      if (tok.size() < 4)
        obj_fail(path, line_no,
                 std::string(is_v ? "vertex " : "normal ") + std::to_string(number) +
                     " has fewer than 3 coordinates");
      float x[3];
      for (int k = 0; k < 3; ++k) {
        if (!parse_float(tok[1 + k], x[k]))
          obj_fail(path, line_no,
                   std::string(is_v ? "vertex " : "normal ") + std::to_string(number) +
                       ": '" + std::string(tok[1 + k]) + "' is not a number");
      }
      if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2])) {
        if (is_v)
          fail(PRT_ERROR_BAD_INPUT, path + ": vertex " + std::to_string(number) +
                                        " has a non-finite position (line " +
                                        std::to_string(line_no) + ")");
        // OpenMesh cannot read it either, and would shift every later normal index.
        obj_fail(path, line_no, "normal " + std::to_string(number) + " is not finite");
      }
      if (is_v) {
        // After x y z: nothing, w (the spec's weight, not used), or r g b (a vertex colour).
        size_t numbers = 3;
        while (numbers + 1 < tok.size() && tok[numbers + 1][0] != '#') ++numbers;
        float rgb[3] = {1.0f, 1.0f, 1.0f};
        if (numbers == 6) {
          for (int k = 0; k < 3; ++k) {
            if (!parse_float(tok[4 + k], rgb[k]))
              obj_fail(path, line_no, "vertex " + std::to_string(number) + ": colour '" + std::string(tok[4 + k]) +
                                          "' is not a number");
            if (!std::isfinite(rgb[k]))
              obj_fail(path, line_no, "vertex " + std::to_string(number) + " has a non-finite colour");
            if (rgb[k] < 0.0f || rgb[k] > 1.0f) {
              if (!s.clamped++) s.clamped_line = line_no;
              rgb[k] = std::min(1.0f, std::max(0.0f, rgb[k]));
            }
            // A colour written from 8 bits (code / 255 printed with 6 or more decimals, as trimesh
            // and MeshLab write it) is that code / 255 in float, as a PLY's 8-bit colour is read.
            const double code = std::nearbyint(double(rgb[k]) * 255.0);
            if (std::fabs(double(rgb[k]) - code / 255.0) <= 5.5e-7) rgb[k] = float(code) / 255.0f;
          }
          if (!s.coloured++) {  // the first colour: the lines before it had none
            s.v_colour.assign(3 * s.v_count, 1.0f);
            s.v_coloured.assign(s.v_count, 0);
          }
        } else if (numbers != 3 && numbers != 4 && !s.odd_count++) {
          s.odd_line = line_no, s.odd_numbers = numbers;
        }
        if (s.coloured) {
          s.v_colour.insert(s.v_colour.end(), rgb, rgb + 3);
          s.v_coloured.push_back(numbers == 6);
        }
      }
      std::vector<float>& dst = is_v ? s.v : s.vn;
      dst.insert(dst.end(), x, x + 3);
      (is_v ? s.v_count : s.vn_count)++;
    } else if (key == "f") {
      const size_t face_first_corner = s.corner_v.size();
      for (size_t k = 1; k < tok.size(); ++k) {
        std::string_view t = tok[k];
        if (t[0] == '#') {  // a comment after the face
          // OpenMesh does not stop at '#': a "/vt" or "//vn" token there, with no vertex read
          // yet on the line, trips its assert(!vhandles.empty()) (Debian builds OpenMesh with
          // assertions: an abort, found by fuzz/fuzz_mesh).
          if (s.corner_v.size() == face_first_corner)
            for (size_t r = k + 1; r < tok.size(); ++r)
              if (tok[r][0] == '/')
                obj_fail(path, line_no, "malformed face corner '" + std::string(tok[r]) +
                                            "' (no vertex index) after a comment");
          break;
        }
        // v, v/vt, v//vn, v/vt/vn
        const size_t s1 = t.find('/');
        const std::string_view tv = t.substr(0, s1);
        std::string_view tvn;
        bool ok = true;
        long long ivt = ObjScan::kNone;
        if (s1 != std::string_view::npos) {
          const std::string_view rest = t.substr(s1 + 1);
          const size_t s2 = rest.find('/');
          const std::string_view tvt = rest.substr(0, s2);
          if (!tvt.empty() && (!parse_int(tvt, ivt) || ivt == 0)) ok = false;
          if (s2 != std::string_view::npos) tvn = rest.substr(s2 + 1);
        }
        long long iv = 0, ivn = ObjScan::kNone;
        if (!ok || !parse_int(tv, iv) || iv == 0 || (!tvn.empty() && !parse_int(tvn, ivn)) ||
            ivn == 0)
          obj_fail(path, line_no, "malformed face corner '" + std::string(t) + "'");
        if (ivt == ObjScan::kNone) s.corner_vt.push_back(ObjScan::kNone);
        else s.corner_vt.push_back(ivt < 0 ? (long long)s.vt_count + ivt : ivt - 1);
        // Negative indices count back from the last `v`/`vn` read so far; positive ones may
        // point forward (OpenMesh accepts that too). Ranges are checked after the scan.
        s.corner_v.push_back(iv < 0 ? (long long)s.v_count + iv : iv - 1);
        if (ivn == ObjScan::kNone) s.corner_vn.push_back(ObjScan::kNone);
        else s.corner_vn.push_back(ivn < 0 ? (long long)s.vn_count + ivn : ivn - 1);
      }
      if (s.corner_v.size() > std::numeric_limits<uint32_t>::max())
        fail(PRT_ERROR_OVERFLOW, path + ": too many face corners");
      s.face_start.push_back(uint32_t(s.corner_v.size()));
      s.face_line.push_back(line_no);
      s.face_material.push_back(current_material);
    } else if (key == "usemtl") {
      // OpenMesh takes the first word as the name; so does this.
      if (tok.size() < 2) {
        current_material = -1;
        continue;
      }
      const std::string name(tok[1]);
      auto it = material_id.find(name);
      if (it == material_id.end()) {
        it = material_id.emplace(name, int(s.material_names.size())).first;
        s.material_names.push_back(name);
      }
      current_material = it->second;
    } else if (key == "mtllib") {
      // The rest of the line is the file name (as OpenMesh reads it).
      std::string_view rest = line.substr(a + 6);
      while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
      while (!rest.empty() && is_blank(rest.back())) rest.remove_suffix(1);
      if (!rest.empty()) s.mtllibs.emplace_back(std::string(rest), line_no);
    }
  }
  // Ranges.
  for (size_t f = 0; f + 1 < s.face_start.size(); ++f) {
    for (uint32_t c = s.face_start[f]; c < s.face_start[f + 1]; ++c) {
      if (s.corner_v[c] < 0 || s.corner_v[c] >= (long long)s.v_count)
        obj_fail(path, s.face_line[f],
                 "face refers to vertex " +
                     std::to_string(s.corner_v[c] < 0 ? s.corner_v[c] : s.corner_v[c] + 1) +
                     " (resolved), but the file has " + std::to_string(s.v_count) +
                     " vertices");
      const long long tc = s.corner_vt[c];
      if (tc != ObjScan::kNone && (tc < 0 || tc >= (long long)s.vt_count))
        obj_fail(path, s.face_line[f],
                 "face refers to texture coordinate " + std::to_string(tc < 0 ? tc : tc + 1) +
                     " (resolved), but the file has " + std::to_string(s.vt_count) + " texture coordinates");
      const long long n = s.corner_vn[c];
      if (n != ObjScan::kNone && (n < 0 || n >= (long long)s.vn_count))
        obj_fail(path, s.face_line[f],
                 "face refers to normal " + std::to_string(n < 0 ? n : n + 1) +
                     " (resolved), but the file has " + std::to_string(s.vn_count) + " normals");
    }
  }
  return s;
}

// newmtl/Kd of one .mtl file into `kd` (name -> rgb). False when the file cannot be opened.
bool read_mtl(const std::string& file, std::unordered_map<std::string, std::array<float, 3>>& kd,
              std::vector<std::string>& warnings, const std::string& display) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  std::string line, current;
  std::vector<std::string_view> tok;
  size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    tokenize(line, tok);
    if (tok.empty() || tok[0][0] == '#') continue;
    if (tok[0] == "newmtl") {
      current = tok.size() > 1 ? std::string(tok[1]) : std::string();
    } else if (tok[0] == "Kd" && !current.empty()) {
      float rgb[3];
      size_t n = 0;
      for (size_t k = 1; k < tok.size() && n < 3; ++k, ++n)
        if (!parse_float(tok[k], rgb[n])) break;
      if (n == 1) rgb[1] = rgb[2] = rgb[0];  // "Kd r": the spec's grey shorthand
      if (n != 1 && n != 3) {
        warnings.push_back(display + " line " + std::to_string(line_no) + ": Kd of material " +
                           current + " is not 1 or 3 numbers: ignored");
        continue;
      }
      bool finite = true, clamped = false;
      for (float& x : rgb) {
        if (!std::isfinite(x)) finite = false;
        else if (x < 0.0f || x > 1.0f) {
          x = std::min(1.0f, std::max(0.0f, x));
          clamped = true;
        }
      }
      if (!finite) {
        warnings.push_back(display + " line " + std::to_string(line_no) + ": Kd of material " +
                           current + " is not finite: ignored");
        continue;
      }
      if (clamped)
        warnings.push_back(display + " line " + std::to_string(line_no) + ": Kd of material " +
                           current + " clamped to [0, 1]");
      kd[current] = {rgb[0], rgb[1], rgb[2]};
    }
  }
  return true;
}

bool same_bits(const float* a, const float* b) { return std::memcmp(a, b, 3 * sizeof(float)) == 0; }

}  // namespace

FileMesh load_obj(const std::string& path, const AssetRoot& root, std::vector<std::string>& warnings) {
  ObjScan s = scan_obj(path);
  // The material libraries, checked before OpenMesh reads them too (its OBJ reader opens each
  // mtllib beside the file, whatever the name).
  std::vector<std::string> mtl_files;
  for (const auto& lib : s.mtllibs)
    mtl_files.push_back(resolve_asset_ref(path, root, "line " + std::to_string(lib.second) + ": mtllib", lib.first,
                                          RefKind::path));

  Recorder rec;
  read_with_openmesh(path, rec, OpenMesh::IO::Options::VertexNormal, s.file_size);

  // OpenMesh must have read the same vertices.
  if (rec.n_vertices() != s.v_count)
    fail(PRT_ERROR_BAD_INPUT, path + ": OpenMesh read " + std::to_string(rec.n_vertices()) +
                                  " vertices, the file has " + std::to_string(s.v_count) +
                                  " `v` lines");
  for (size_t i = 0; i < s.v_count; ++i)
    if (!same_bits(&rec.points[3 * i], &s.v[3 * i]))
      fail(PRT_ERROR_BAD_INPUT, path + ": vertex " + std::to_string(i + 1) +
                                    " is read differently by OpenMesh");

  FileMesh m;
  m.vertex_base = 1;
  m.points = std::move(rec.points);
  const size_t n_faces = s.face_line.size();
  const size_t n_corners = s.corner_v.size();
  m.face_start = s.face_start;
  m.corner_vertex.resize(n_corners);
  for (size_t c = 0; c < n_corners; ++c) m.corner_vertex[c] = uint32_t(s.corner_v[c]);

  // Faces: OpenMesh's face k is our next face with >= 3 distinct vertices, deduplicated.
  size_t om_face = 0;
  std::vector<uint32_t> dedup;
  for (size_t f = 0; f < n_faces; ++f) {
    dedup.clear();
    for (uint32_t c = s.face_start[f]; c < s.face_start[f + 1]; ++c)
      if (std::find(dedup.begin(), dedup.end(), m.corner_vertex[c]) == dedup.end())
        dedup.push_back(m.corner_vertex[c]);
    if (dedup.size() < 3) continue;
    bool same = om_face < rec.n_faces() &&
                rec.face_start[om_face + 1] - rec.face_start[om_face] == dedup.size();
    for (size_t k = 0; same && k < dedup.size(); ++k)
      same = rec.face_index[rec.face_start[om_face] + k] == int(dedup[k]);
    if (!same) obj_fail(path, s.face_line[f], "face is read differently by OpenMesh");
    ++om_face;
  }
  if (om_face != rec.n_faces())
    fail(PRT_ERROR_BAD_INPUT, path + ": OpenMesh read " + std::to_string(rec.n_faces()) +
                                  " faces, expected " + std::to_string(om_face));

  // Normals: OpenMesh calls set_normal(vertex, normal) once per corner that has a `vn`, in
  // order, just before the face. Those calls, matched to our corners, are the per-corner normals.
  if (s.vn_count > 0) {
    m.corner_normal.assign(3 * n_corners, 0.0f);
    m.corner_has_normal.assign(n_corners, 0);
    size_t log = 0;
    for (size_t f = 0; f < n_faces; ++f) {
      for (uint32_t c = s.face_start[f]; c < s.face_start[f + 1]; ++c) {
        if (s.corner_vn[c] == ObjScan::kNone) continue;
        const float* expect = &s.vn[3 * size_t(s.corner_vn[c])];
        if (log >= rec.normal_log_vertex.size() ||
            rec.normal_log_vertex[log] != int(m.corner_vertex[c]) ||
            !same_bits(&rec.normal_log[3 * log], expect))
          obj_fail(path, s.face_line[f], "face normals are read differently by OpenMesh");
        std::copy(&rec.normal_log[3 * log], &rec.normal_log[3 * log] + 3, &m.corner_normal[3 * c]);
        m.corner_has_normal[c] = 1;
        ++log;
      }
    }
    if (log != rec.normal_log_vertex.size())
      fail(PRT_ERROR_BAD_INPUT, path + ": OpenMesh set " + std::to_string(rec.normal_log_vertex.size()) +
                                    " corner normals, expected " + std::to_string(log));
  }

  // Texture coordinates (UV set 0), per corner; NaN for a corner without one. They do not
  // split vertices (the identity rule is the normal's and albedo's): a texel bake reads them
  // per corner (lib/bake/texels.cpp).
  if (s.vt_count > 0) {
    m.corner_uv[0].assign(2 * n_corners, std::numeric_limits<float>::quiet_NaN());
    for (size_t c = 0; c < n_corners; ++c)
      if (s.corner_vt[c] != ObjScan::kNone)
        std::copy(&s.vt[2 * size_t(s.corner_vt[c])], &s.vt[2 * size_t(s.corner_vt[c])] + 2, &m.corner_uv[0][2 * c]);
  }

  // Materials: Kd from the .mtl files (relative to the obj's folder, as OpenMesh looks for
  // them, and checked above), read here at full precision. Their map_Kd textures are not read.
  std::unordered_map<std::string, std::array<float, 3>> kd;
  std::vector<std::string> missing;
  for (size_t i = 0; i < s.mtllibs.size(); ++i)
    if (!read_mtl(mtl_files[i], kd, warnings, s.mtllibs[i].first)) missing.push_back(s.mtllibs[i].first);
  std::vector<const std::array<float, 3>*> face_kd(n_faces, nullptr);
  size_t with_kd = 0;
  std::vector<uint8_t> undefined_reported(s.material_names.size(), 0);
  for (size_t f = 0; f < n_faces; ++f) {
    const int mat = s.face_material[f];
    if (mat < 0) continue;
    auto it = kd.find(s.material_names[size_t(mat)]);
    if (it != kd.end()) {
      face_kd[f] = &it->second;
      ++with_kd;
    } else if (!undefined_reported[size_t(mat)] && missing.empty() && !s.mtllibs.empty()) {
      undefined_reported[size_t(mat)] = 1;
      warnings.push_back("material " + s.material_names[size_t(mat)] +
                         " has no Kd in the material library: no colour from it");
    }
  }
  for (const auto& name : missing)
    warnings.push_back("mtllib " + name + " not found: " +
                       (with_kd || s.coloured ? "its materials have no colour" : "no albedo"));
  if (s.clamped)
    warnings.push_back("line " + std::to_string(s.clamped_line) + ": " + std::to_string(s.clamped) +
                       " vertex colour values outside [0, 1] clamped (colours are read as 0..1, not 0..255)");
  if (s.odd_count)
    warnings.push_back("line " + std::to_string(s.odd_line) + ": " + std::to_string(s.odd_count) + " `v` lines have " +
                       std::to_string(s.odd_numbers) +
                       " numbers: only x y z read (a colour is `v x y z r g b`)");
  if (s.coloured > 0) {
    // Vertex colours: each corner's albedo is its `v` line's colour, times its face's Kd where
    // the face has one (as glTF multiplies COLOR_0 by baseColorFactor); a corner with neither
    // has albedo 1.
    m.corner_albedo.assign(3 * n_corners, 1.0f);
    m.corner_has_albedo.assign(n_corners, 0);
    for (size_t f = 0; f < n_faces; ++f) {
      for (uint32_t c = s.face_start[f]; c < s.face_start[f + 1]; ++c) {
        const uint32_t v = m.corner_vertex[c];
        for (int k = 0; k < 3; ++k)
          m.corner_albedo[3 * c + k] = s.v_colour[3 * v + k] * (face_kd[f] ? (*face_kd[f])[size_t(k)] : 1.0f);
        m.corner_has_albedo[c] = s.v_coloured[v] || face_kd[f];
      }
    }
    if (s.coloured < s.v_count)
      warnings.push_back(std::to_string(s.v_count - s.coloured) + " of " + std::to_string(s.v_count) +
                         " `v` lines have no colour: albedo 1 for them" + (with_kd ? " (times their face's Kd)" : ""));
    m.vertex_albedo = std::move(s.v_colour);
    m.vertex_has_albedo = std::move(s.v_coloured);
  } else if (with_kd > 0) {
    m.corner_albedo.assign(3 * n_corners, 1.0f);
    m.corner_has_albedo.assign(n_corners, 0);
    for (size_t f = 0; f < n_faces; ++f) {
      if (!face_kd[f]) continue;
      for (uint32_t c = s.face_start[f]; c < s.face_start[f + 1]; ++c) {
        std::copy(face_kd[f]->begin(), face_kd[f]->end(), &m.corner_albedo[3 * c]);
        m.corner_has_albedo[c] = 1;
      }
    }
    if (with_kd < n_faces)
      warnings.push_back(std::to_string(n_faces - with_kd) +
                         " faces have no material colour: albedo 1 for them");
  }
  return m;
}

}  // namespace prt::mesh_detail
