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

// One triangle (0,0,0) (1,0,0) (0,1,0), normal +z, nothing above it: a prt_mesh_desc over static
// arrays, and a committed scene of ctx holding it (prt_scene_destroy it).
prt_mesh_desc triangle_desc();
prt_scene* triangle_scene(prt_context* ctx);

std::string data_path(const std::string& rel);  // tests/data/<rel>
std::string source_path(const std::string& rel);  // <repo>/<rel>

}  // namespace prt_test
