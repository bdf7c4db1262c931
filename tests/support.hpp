// Helpers shared by the tests: a context per test, temporary folders, running the CLI.
#pragma once

#include <string>
#include <vector>

#include "prt.h"

namespace prt_test {

// A context on the default device (PoCL), destroyed at scope exit. Fails the test when the
// context cannot be created, with the library's message.
struct Context {
  Context();
  ~Context();
  prt_context* ctx = nullptr;
  operator prt_context*() const { return ctx; }
};

// A fresh empty folder under the build tree, removed at scope exit.
struct TempDir {
  explicit TempDir(const std::string& tag);
  ~TempDir();
  std::string path;
  std::string file(const std::string& name) const { return path + "/" + name; }
};

struct RunResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs the command-line tool with the given arguments (each shell-quoted).
RunResult run_cli(const std::vector<std::string>& args);
// The same with `env` ("NAME=value" each) set for the tool, and stdout sent to the path
// `stdout_to` instead of being captured (when not empty).
RunResult run_cli(const std::vector<std::string>& args, const std::vector<std::string>& env,
                  const std::string& stdout_to = "");
// Runs a /bin/sh script; its stdout and stderr are captured. $PRT is the tool's path.
RunResult run_shell(const std::string& script);
// Shell-quotes one word.
std::string shell_quote(const std::string& s);

// The numbers of each line of a text (light.txt: one row of r g b per coefficient).
std::vector<std::vector<double>> parse_light(const std::string& text);

std::string read_file(const std::string& path);
bool file_exists(const std::string& path);
// Writes raw bytes to a file (for malformed inputs).
void write_file(const std::string& path, const std::string& bytes);

// Writes a float RGB image as Radiance .hdr (through stb_image_write) for file-path tests.
void write_hdr(const std::string& path, int w, int h, const std::vector<float>& rgb);

// Bakes scene with desc and returns the transport's floats (vertex x channel x coefficient);
// fails the test with the library's message. *channels (may be NULL) gets the channel count.
std::vector<float> bake_floats(prt_context* ctx, prt_scene* scene, const prt_bake_desc& desc,
                               int* channels = nullptr);

// A bake's values, their standard errors and its stats (rows: the transport's vertex count).
struct Baked {
  std::vector<float> data, se;
  prt_bake_stats stats = {sizeof(prt_bake_stats)};
  size_t rows = 0;
};
// Bakes scene with desc into a Baked; fails the test with the library's message.
Baked bake_with_errors(prt_context* ctx, prt_scene* scene, const prt_bake_desc& desc);

// A shadowed order-2 bake in geometric units, seed 7, of `samples` samples (the accuracy, passes
// and denoise tests' common settings; each sets what it varies).
prt_bake_desc shadowed_geometric(uint32_t samples);

// A committed scene of ctx holding tests/data/<rel> (prt_scene_destroy it).
prt_scene* mesh_scene(prt_context* ctx, const std::string& rel);

// One triangle (0,0,0) (1,0,0) (0,1,0), normal +z, nothing above it: a prt_mesh_desc over static
// arrays, and a committed scene of ctx holding it (prt_scene_destroy it).
prt_mesh_desc triangle_desc();
prt_scene* triangle_scene(prt_context* ctx);

// A mesh under construction: vertices with explicit normals, triangles, planar quads.
struct Builder {
  std::vector<float> p, n;
  std::vector<uint32_t> idx;
  uint32_t vertex(double x, double y, double z, double nx, double ny, double nz);
  void tri(uint32_t a, uint32_t b, uint32_t c) { idx.insert(idx.end(), {a, b, c}); }
  // A planar quad o + s*u + t*v, s,t in [0,1], with normal nrm, as 2 triangles.
  void quad(const double o[3], const double u[3], const double v[3], const double nrm[3]);
  prt_mesh_desc desc() const;  // over p, n, idx (valid while the builder is)
};

// A UV sphere of radius 1 whose normals are the exact sphere normals: every vertex lies on the
// sphere and every face inside it, so no ray with a positive cosine can hit the mesh.
Builder sphere(int rings, int segments);

// A committed scene of ctx holding the meshes (prt_scene_destroy it); fails the test with the
// library's message.
prt_scene* scene_of(prt_context* ctx, const std::vector<const Builder*>& meshes);

// The lines of a text, without their newlines.
std::vector<std::string> lines_of(const std::string& text);

std::string data_path(const std::string& rel);  // tests/data/<rel>
std::string source_path(const std::string& rel);  // <repo>/<rel>

}  // namespace prt_test
