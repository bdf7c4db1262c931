#include "support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>

namespace fs = std::filesystem;

namespace prt_test {

Context::Context() {
  prt_context_desc desc = {sizeof desc};
  prt_status s = prt_context_create(&desc, &ctx);
  INFO(prt_last_error(nullptr));
  REQUIRE(s == PRT_OK);
}

Context::~Context() { prt_context_destroy(ctx); }

TempDir::TempDir(const std::string& tag) {
  static std::atomic<int> counter{0};
  path = (fs::current_path() / "tmp" /
          (tag + "-" + std::to_string(getpid()) + "-" + std::to_string(counter++)))
             .string();
  fs::remove_all(path);
  fs::create_directories(path);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path, ec);
}

static std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

RunResult run_cli(const std::vector<std::string>& args) { return run_cli(args, {}); }

RunResult run_cli(const std::vector<std::string>& args, const std::vector<std::string>& env,
                  const std::string& stdout_to) {
  TempDir tmp("cli");
  std::string cmd;
  for (const auto& e : env) {
    const size_t eq = e.find('=');
    cmd += e.substr(0, eq + 1) + quote(e.substr(eq + 1)) + " ";
  }
  cmd += quote(PRT_CLI);
  for (const auto& a : args) cmd += " " + quote(a);
  cmd += " >" + quote(stdout_to.empty() ? tmp.file("out") : stdout_to) + " 2>" + quote(tmp.file("err")) + " </dev/null";
  int rc = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  if (stdout_to.empty()) r.out = read_file(tmp.file("out"));
  r.err = read_file(tmp.file("err"));
  return r;
}

RunResult run_shell(const std::string& script) {
  TempDir tmp("sh");
  write_file(tmp.file("script.sh"), "PRT=" + quote(PRT_CLI) + "\n" + script + "\n");
  const std::string cmd = "/bin/sh " + quote(tmp.file("script.sh")) + " >" + quote(tmp.file("out")) + " 2>" +
                          quote(tmp.file("err")) + " </dev/null";
  int rc = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = read_file(tmp.file("out"));
  r.err = read_file(tmp.file("err"));
  return r;
}

std::string shell_quote(const std::string& s) { return quote(s); }

uint32_t Builder::vertex(double x, double y, double z, double nx, double ny, double nz) {
  p.insert(p.end(), {float(x), float(y), float(z)});
  n.insert(n.end(), {float(nx), float(ny), float(nz)});
  return uint32_t(p.size() / 3 - 1);
}

void Builder::quad(const double o[3], const double u[3], const double v[3], const double nrm[3]) {
  uint32_t q[4];
  for (int i = 0; i < 4; ++i) {
    const double s = (i == 1 || i == 2) ? 1 : 0, t = (i >= 2) ? 1 : 0;
    q[i] = vertex(o[0] + s * u[0] + t * v[0], o[1] + s * u[1] + t * v[1], o[2] + s * u[2] + t * v[2], nrm[0], nrm[1], nrm[2]);
  }
  tri(q[0], q[1], q[2]);
  tri(q[0], q[2], q[3]);
}

prt_mesh_desc Builder::desc() const {
  prt_mesh_desc d = {sizeof d};
  d.positions = p.data();
  d.normals = n.data();
  d.vertex_count = p.size() / 3;
  d.indices = idx.data();
  d.triangle_count = idx.size() / 3;
  return d;
}

Builder sphere(int rings, int segments) {
  const double pi = 3.14159265358979323846;
  Builder b;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double t = pi * i / rings, f = 2 * pi * j / segments;
      const double x = std::sin(t) * std::cos(f), y = std::sin(t) * std::sin(f), z = std::cos(t);
      b.vertex(x, y, z, x, y, z);
    }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const uint32_t a = uint32_t(i * segments + j), c = uint32_t(i * segments + (j + 1) % segments);
      const uint32_t a2 = a + uint32_t(segments), c2 = c + uint32_t(segments);
      b.tri(a, a2, c2);
      b.tri(a, c2, c);
    }
  return b;
}

prt_scene* scene_of(prt_context* ctx, const std::vector<const Builder*>& meshes) {
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  for (const Builder* m : meshes) {
    const prt_mesh_desc d = m->desc();
    INFO(prt_last_error(ctx));
    REQUIRE(prt_scene_add_mesh(scene, &d, nullptr) == PRT_OK);
  }
  INFO(prt_last_error(ctx));
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  return scene;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

prt_mesh_desc triangle_desc() {
  static const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  static const uint32_t indices[3] = {0, 1, 2};
  prt_mesh_desc m = {sizeof m};
  m.positions = positions;
  m.vertex_count = 3;
  m.indices = indices;
  m.triangle_count = 1;
  return m;
}

prt_scene* triangle_scene(prt_context* ctx) {
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  const prt_mesh_desc m = triangle_desc();
  REQUIRE(prt_scene_add_mesh(s, &m, nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(s) == PRT_OK);
  return s;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bool file_exists(const std::string& path) { return fs::exists(path); }

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f << bytes;
}

void write_hdr(const std::string& path, int w, int h, const std::vector<float>& rgb) {
  REQUIRE(stbi_write_hdr(path.c_str(), w, h, 3, rgb.data()) != 0);
}

std::string data_path(const std::string& rel) { return std::string(PRT_TEST_DATA) + "/" + rel; }
std::string source_path(const std::string& rel) { return std::string(PRT_SOURCE_DIR) + "/" + rel; }

std::vector<float> bake_floats(prt_context* ctx, prt_scene* scene, const prt_bake_desc& desc,
                               int* channels) {
  prt_transport* t = nullptr;
  const prt_status s = prt_bake(scene, &desc, &t);
  INFO(prt_last_error(ctx));
  REQUIRE(s == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  const size_t n = info.vertex_count * size_t(info.channels) * size_t(prt_sh_count(info.order));
  std::vector<float> out(info.data, info.data + n);
  if (channels) *channels = info.channels;
  prt_transport_destroy(t);
  return out;
}

Baked bake_with_errors(prt_context* ctx, prt_scene* scene, const prt_bake_desc& desc) {
  prt_transport* t = nullptr;
  const prt_status s = prt_bake(scene, &desc, &t);
  INFO(prt_last_error(ctx));
  REQUIRE(s == PRT_OK);
  prt_transport_info info = {sizeof info};
  REQUIRE(prt_transport_get(t, &info) == PRT_OK);
  Baked b;
  const size_t n = info.vertex_count * size_t(info.channels) * size_t(prt_sh_count(info.order));
  b.data.assign(info.data, info.data + n);
  REQUIRE(info.std_error != nullptr);
  b.se.assign(info.std_error, info.std_error + n);
  REQUIRE(prt_transport_stats(t, &b.stats) == PRT_OK);
  b.rows = info.vertex_count;
  prt_transport_destroy(t);
  return b;
}

prt_bake_desc shadowed_geometric(uint32_t samples) {
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_SHADOWED;
  d.samples = samples;
  d.units = PRT_UNITS_GEOMETRIC;
  d.seed = 7;
  return d;
}

prt_scene* mesh_scene(prt_context* ctx, const std::string& rel) {
  prt_scene* s = nullptr;
  REQUIRE(prt_scene_create(ctx, &s) == PRT_OK);
  INFO(prt_last_error(ctx));
  REQUIRE(prt_scene_load_mesh(s, data_path(rel).c_str(), nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(s) == PRT_OK);
  return s;
}

std::vector<std::vector<double>> parse_light(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<double> row;
    double v;
    while (ls >> v) row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace prt_test
