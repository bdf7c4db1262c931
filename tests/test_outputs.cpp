// Outputs that never destroy and failures that never hide (docs/reliability.md section 10):
// where `-o` writes, checked writes, a bake's files as one set, signals, the output folder,
// streaming, and the OpenCL/PoCL failures that used to abort or mislead.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "io/file.hpp"
#include "homework/transport_txt.hpp"
#include "io/formats.hpp"
#include "prt.h"
#include "support.hpp"

namespace fs = std::filesystem;
using prt_test::run_cli;
using prt_test::run_shell;
using prt_test::shell_quote;

namespace {

const std::string kEnv = prt_test::data_path("games202/cubemap/Indoor");

std::vector<std::string> entries(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

bool has_temporary(const std::string& dir) {
  for (const auto& name : entries(dir))
    if (name.find(".prt-tmp.") != std::string::npos || name.find(".tmp.") != std::string::npos) return true;
  return false;
}

size_t line_count(const std::string& text) { return size_t(std::count(text.begin(), text.end(), '\n')); }

// A small closed mesh (an octahedron, 6 vertices, 8 triangles): bakes in milliseconds.
std::string octahedron(const prt_test::TempDir& dir) {
  const std::string path = dir.file("octa.obj");
  prt_test::write_file(path,
                       "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n"
                       "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n");
  return path;
}

std::vector<std::string> bake_args(const std::string& mesh, const std::string& out, int order = 2) {
  return {"bake", "--mesh", mesh, "--env", kEnv, "--samples", "64", "--order", std::to_string(order), "-o", out};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// 1. -o writes through what it names
// ---------------------------------------------------------------------------------------------

TEST_CASE("prt light -o writes through links and into devices, never over them", "[outputs][cli]") {
  prt_test::TempDir dir("out-through");
  const auto reference = run_cli({"light", kEnv});
  REQUIRE(reference.exit_code == 0);
  REQUIRE(line_count(reference.out) == 9);

  SECTION("-o /dev/stdout goes to stdout, and /dev/stdout stays a link") {
    const auto r = run_cli({"light", kEnv, "-o", "/dev/stdout"});
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK(r.out == reference.out);
    struct stat st;
    REQUIRE(lstat("/dev/stdout", &st) == 0);
    CHECK(S_ISLNK(st.st_mode));
  }
  SECTION("-o /proc/self/fd/1 and -o - are stdout too") {
    for (const char* o : {"/proc/self/fd/1", "-"}) {
      const auto r = run_cli({"light", kEnv, "-o", o});
      INFO(o << ": " << r.err);
      CHECK(r.exit_code == 0);
      CHECK(r.out == reference.out);
    }
  }
  SECTION("-o /dev/full: exit 1, one error line naming it, and the device stays a device") {
    const auto r = run_cli({"light", kEnv, "-o", "/dev/full"});
    CHECK(r.exit_code == 1);
    CHECK(r.err == "prt: error: /dev/full: cannot write: No space left on device\n");
    struct stat st;
    REQUIRE(lstat("/dev/full", &st) == 0);
    CHECK(S_ISCHR(st.st_mode));
  }
  SECTION("-o /dev/null is written, not replaced") {
    const auto r = run_cli({"light", kEnv, "-o", "/dev/null"});
    CHECK(r.exit_code == 0);
    struct stat st;
    REQUIRE(lstat("/dev/null", &st) == 0);
    CHECK(S_ISCHR(st.st_mode));
  }
  SECTION("-o LINK replaces the link's target; the link stays, nothing is left beside either") {
    fs::create_directory(dir.file("real"));
    prt_test::write_file(dir.file("real/light.txt"), "old\n");
    fs::create_symlink("real/light.txt", dir.file("link.txt"));
    const auto r = run_cli({"light", kEnv, "-o", dir.file("link.txt")});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::is_symlink(dir.file("link.txt")));
    CHECK(prt_test::read_file(dir.file("real/light.txt")) == reference.out);
    CHECK(entries(dir.path) == std::vector<std::string>{"link.txt", "real"});
    CHECK(entries(dir.file("real")) == std::vector<std::string>{"light.txt"});
  }
  SECTION("a link to a link, and a dangling link, are followed to the end") {
    fs::create_symlink("b.txt", dir.file("a.txt"));
    fs::create_symlink("c.txt", dir.file("b.txt"));
    const auto r = run_cli({"light", kEnv, "-o", dir.file("a.txt")});
    REQUIRE(r.exit_code == 0);
    CHECK(fs::is_symlink(dir.file("a.txt")));
    CHECK(fs::is_symlink(dir.file("b.txt")));
    CHECK(prt_test::read_file(dir.file("c.txt")) == reference.out);
  }
  SECTION("a FIFO is written to, and stays a FIFO") {
    const std::string fifo = dir.file("fifo");
    REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
    std::string got;
    std::thread reader([&] { got = prt_test::read_file(fifo); });
    const auto r = run_cli({"light", kEnv, "-o", fifo});
    reader.join();
    CHECK(r.exit_code == 0);
    CHECK(got == reference.out);
    struct stat st;
    REQUIRE(lstat(fifo.c_str(), &st) == 0);
    CHECK(S_ISFIFO(st.st_mode));
  }
  SECTION("a replaced file keeps its permissions") {
    prt_test::write_file(dir.file("light.txt"), "old\n");
    fs::permissions(dir.file("light.txt"), fs::perms(0640));
    REQUIRE(run_cli({"light", kEnv, "-o", dir.file("light.txt")}).exit_code == 0);
    CHECK(int(fs::status(dir.file("light.txt")).permissions() & fs::perms::mask) == 0640);
  }
}

TEST_CASE("The library's writers follow the same rule: a folder, /dev/full, a link", "[outputs]") {
  prt_test::TempDir dir("out-lib");
  SECTION("/dev/full is PRT_ERROR_IO naming it") {
    try {
      prt::write_file("/dev/full", std::string(100, 'x'));
      FAIL("no error");
    } catch (const prt::Error& e) {
      CHECK(e.status() == PRT_ERROR_IO);
      CHECK(std::string(e.what()) == "/dev/full: cannot write: No space left on device");
    }
  }
  SECTION("resolve_output sorts paths by where the bytes go") {
    prt_test::write_file(dir.file("f"), "x");
    fs::create_symlink(dir.file("f"), dir.file("l"));
    CHECK(prt::resolve_output(dir.file("new")).kind == prt::OutputTarget::kReplace);
    CHECK(prt::resolve_output(dir.file("l")).kind == prt::OutputTarget::kReplace);
    CHECK(prt::resolve_output(dir.file("l")).path == dir.file("f"));
    CHECK(prt::resolve_output("/dev/stdout").kind == prt::OutputTarget::kDescriptor);
    CHECK(prt::resolve_output("/dev/stdout").fd == 1);
    CHECK(prt::resolve_output("/proc/self/fd/7").fd == 7);
    CHECK(prt::resolve_output("/proc/" + std::to_string(getpid()) + "/fd/3").fd == 3);
    CHECK(prt::resolve_output("/dev/null").kind == prt::OutputTarget::kDirect);
  }
}

// ---------------------------------------------------------------------------------------------
// 2. Every write is checked
// ---------------------------------------------------------------------------------------------

TEST_CASE("Writing to stdout is checked: > /dev/full is exit 1 with one error line", "[outputs][cli]") {
  prt_test::TempDir dir("out-full");
  const auto light = run_cli({"light", kEnv, "-o", dir.file("light.txt")});
  REQUIRE(light.exit_code == 0);
  const std::vector<std::vector<std::string>> commands = {
      {"light", kEnv},
      {"light", kEnv, "--order", "16"},  // 867 lines: more than one stdio buffer
      {"rotate", dir.file("light.txt"), "--axis", "0,1,0", "--angle", "30"},
      {"info"},
  };
  for (const auto& args : commands) {
    const auto r = run_cli(args, {}, "/dev/full");
    INFO(args[0] << ": " << r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err == "prt: error: stdout: cannot write: No space left on device\n");
  }
}

// ---------------------------------------------------------------------------------------------
// 3. A bake's outputs are one set
// ---------------------------------------------------------------------------------------------

TEST_CASE("A bake that fails at its last file replaces none of the old ones", "[outputs][cli]") {
  prt_test::TempDir dir("out-set");
  const std::string mesh = octahedron(dir);
  const std::string out = dir.file("out");
  fs::create_directory(out);
  prt_test::write_file(out + "/light.txt", "old light\n");
  prt_test::write_file(out + "/transport.txt", "old transport\n");

  SECTION("transport.prtt cannot be renamed into place (it is a folder)") {
    fs::create_directory(out + "/transport.prtt");
    const auto r = run_cli(bake_args(mesh, out));
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::Contains("prt: error: " + out + "/transport.prtt: cannot write"));
    CHECK(fs::is_directory(out + "/transport.prtt"));
  }
  SECTION("transport.prtt is a link to /dev/full") {
    fs::create_symlink("/dev/full", out + "/transport.prtt");
    const auto r = run_cli(bake_args(mesh, out));
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::Contains("prt: error: " + out + "/transport.prtt: cannot write: No space left on device"));
  }
  CHECK(prt_test::read_file(out + "/light.txt") == "old light\n");
  CHECK(prt_test::read_file(out + "/transport.txt") == "old transport\n");
  CHECK_FALSE(has_temporary(out));
}

TEST_CASE("Four bakes into one folder at once leave the three files of one run", "[outputs][cli]") {
  prt_test::TempDir dir("out-race");
  const std::string mesh = octahedron(dir);
  const std::string out = dir.file("out");
  prt_test::Context ctx;
  for (int round = 0; round < 4; ++round) {
    // Run i bakes order i (1..4): light.txt has (i+1)^2 lines, each transport.txt line (i+1)^2
    // values, transport.prtt says order i. A mix of runs shows as a disagreement.
    std::string script;
    for (int i = 1; i <= 4; ++i) {
      script += "\"$PRT\"";
      for (const auto& a : bake_args(mesh, out, i)) script += " " + shell_quote(a);
      script += " 2>/dev/null &\n";
    }
    script += "wait\n";
    REQUIRE(run_shell(script).exit_code == 0);
    const std::string light = prt_test::read_file(out + "/light.txt");
    std::istringstream t(prt_test::read_file(out + "/transport.txt"));
    std::string first, line;
    std::getline(t, first);
    std::getline(t, line);
    std::istringstream values(line);
    size_t n = 0;
    for (double v; values >> v;) ++n;
    prt_transport* bin = nullptr;
    REQUIRE(prt_transport_read(ctx, (out + "/transport.prtt").c_str(), &bin) == PRT_OK);
    prt_transport_info info = {sizeof info};
    REQUIRE(prt_transport_get(bin, &info) == PRT_OK);
    const size_t coeffs = size_t((info.order + 1) * (info.order + 1));
    prt_transport_destroy(bin);
    INFO("round " << round);
    CHECK(line_count(light) == coeffs);
    CHECK(n == coeffs);
    CHECK_FALSE(has_temporary(out));
    CHECK(entries(out) == std::vector<std::string>{"light.txt", "transport.prtt", "transport.txt"});
  }
}

TEST_CASE("Output sets through the C API: staged files, commit, and nothing left on failure", "[outputs]") {
  prt_test::TempDir dir("out-capi");
  const std::string out = dir.file("set");
  prt_output_set* set = nullptr;
  REQUIRE(prt_output_set_create(nullptr, out.c_str(), &set) == PRT_OK);
  CHECK(fs::is_directory(out));  // created: its parent exists
  const char* a = nullptr;
  const char* b = nullptr;
  REQUIRE(prt_output_set_stage(set, "a.txt", &a) == PRT_OK);
  REQUIRE(prt_output_set_stage(set, "b.txt", &b) == PRT_OK);
  CHECK(prt_output_set_stage(set, "x/y", &a) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK_THAT(prt_last_error(nullptr), Catch::Contains("'x/y' is not a file name"));
  REQUIRE(prt_output_set_stage(set, "a.txt", &a) == PRT_OK);  // a second stage of a name is a new temporary
  prt_output_set_destroy(set);  // nothing written, nothing committed: nothing left
  CHECK(entries(out).empty());

  REQUIRE(prt_output_set_create(nullptr, out.c_str(), &set) == PRT_OK);
  REQUIRE(prt_output_set_stage(set, "a.txt", &a) == PRT_OK);
  REQUIRE(prt_output_set_stage(set, "b.txt", &b) == PRT_OK);
  const double rgb[3] = {1, 2, 3};
  REQUIRE(prt_light_write(nullptr, rgb, 0, a) == PRT_OK);
  // b.txt not written: the commit refuses and replaces nothing.
  CHECK(prt_output_set_commit(set) == PRT_ERROR_INTERNAL);
  prt_output_set_destroy(set);
  CHECK(entries(out).empty());

  REQUIRE(prt_output_set_create(nullptr, out.c_str(), &set) == PRT_OK);
  REQUIRE(prt_output_set_stage(set, "a.txt", &a) == PRT_OK);
  REQUIRE(prt_output_set_stage(set, "b.txt", &b) == PRT_OK);
  REQUIRE(prt_light_write(nullptr, rgb, 0, a) == PRT_OK);
  REQUIRE(prt_light_write(nullptr, rgb, 0, b) == PRT_OK);
  CHECK(entries(out).size() == 2);  // staged under temporary names
  CHECK(prt_output_set_commit(set) == PRT_OK);
  prt_output_set_destroy(set);
  CHECK(entries(out) == std::vector<std::string>{"a.txt", "b.txt"});
  CHECK(prt_test::read_file(out + "/a.txt") == "1 2 3\n");
}

// ---------------------------------------------------------------------------------------------
// 4. Signals and stale temporaries
// ---------------------------------------------------------------------------------------------

TEST_CASE("SIGTERM, SIGINT or SIGHUP while writing removes the temporaries and exits 128+N", "[outputs][cli]") {
  prt_test::TempDir dir("out-signal");
  const std::string mesh = octahedron(dir);
  const std::string out = dir.file("out");
  fs::create_directory(out);
  prt_test::write_file(out + "/light.txt", "old light\n");
  for (const auto& [sig, code, name] : {std::tuple{SIGTERM, 143, "SIGTERM"}, std::tuple{SIGINT, 130, "SIGINT"},
                                        std::tuple{SIGHUP, 129, "SIGHUP"}}) {
    // The hook raises the signal right after the first bytes reach a temporary file.
    const auto r = run_cli(bake_args(mesh, out), {"PRT_TEST_RAISE_DURING_WRITE=" + std::to_string(sig)});
    INFO(name);
    CHECK(r.exit_code == code);
    CHECK(r.err == std::string("prt: error: interrupted (") + name + ")\n");
    CHECK(entries(out) == std::vector<std::string>{"light.txt"});
    CHECK(prt_test::read_file(out + "/light.txt") == "old light\n");
  }
}

TEST_CASE("After a SIGKILL a rerun succeeds and removes what the dead process left", "[outputs][cli]") {
  prt_test::TempDir dir("out-kill");
  const std::string mesh = octahedron(dir);
  const std::string out = dir.file("out");
  const auto killed = run_cli(bake_args(mesh, out), {"PRT_TEST_RAISE_DURING_WRITE=9"});
  CHECK(killed.exit_code == 128 + SIGKILL);  // the shell's status for a process killed by SIGKILL
  REQUIRE(has_temporary(out));     // SIGKILL cannot be cleaned up after
  // A temporary of a live process (this one) is not touched.
  const std::string live = out + "/light.txt.prt-tmp." + std::to_string(getpid()) + ".0";
  prt_test::write_file(live, "in use\n");
  const auto r = run_cli(bake_args(mesh, out));
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK(entries(out) == std::vector<std::string>{"light.txt", "light.txt.prt-tmp." + std::to_string(getpid()) + ".0",
                                                 "transport.prtt", "transport.txt"});
}

TEST_CASE("Temporary names are recognised exactly", "[outputs]") {
  long pid = 0;
  CHECK(prt::parse_temporary_name("transport.txt.prt-tmp.123.4", &pid));
  CHECK(pid == 123);
  CHECK(prt::parse_temporary_name("a.prt-tmp.7.0.prt-tmp.9.1", &pid));
  CHECK(pid == 9);
  for (const char* no : {"transport.txt", "x.prt-tmp.", "x.prt-tmp.12", "x.prt-tmp.12.", "x.prt-tmp.a.1",
                         "x.prt-tmp.1.2x", ".prt-tmp.1.2", "x.tmp.123.4"})
    CHECK_FALSE(prt::parse_temporary_name(no, &pid));
}

// ---------------------------------------------------------------------------------------------
// 5. The output folder
// ---------------------------------------------------------------------------------------------

TEST_CASE("prt bake -o DIR is created one level deep and checked before any work", "[outputs][cli]") {
  prt_test::TempDir dir("out-dir");
  const std::string mesh = octahedron(dir);
  SECTION("a new folder whose parent exists is created") {
    const auto r = run_cli(bake_args(mesh, dir.file("new")));
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK(entries(dir.file("new")) == std::vector<std::string>{"light.txt", "transport.prtt", "transport.txt"});
  }
  SECTION("two missing levels: an error naming both, before the inputs are read") {
    // The mesh does not exist either: the folder's error comes first, so nothing was loaded.
    const auto r = run_cli(bake_args(dir.file("missing.obj"), dir.file("a/b")));
    CHECK(r.exit_code == 1);
    CHECK(r.err == "prt: error: " + dir.file("a/b") + ": the output folder does not exist, nor does its parent " +
                       dir.file("a") + " (only the last level is created)\n");
    CHECK_FALSE(fs::exists(dir.file("a")));
  }
  SECTION("a folder where no file can be created fails before the bake") {
    // /proc/self is a folder in which even root cannot create files (chmod cannot make a folder
    // read-only for root).
    const auto r = run_cli(bake_args(dir.file("missing.obj"), "/proc/self"));
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::StartsWith("prt: error: /proc/self: cannot create files in the output folder: "));
  }
  SECTION("a file is not a folder") {
    prt_test::write_file(dir.file("file"), "x");
    const auto r = run_cli(bake_args(mesh, dir.file("file")));
    CHECK(r.exit_code == 1);
    CHECK(r.err == "prt: error: " + dir.file("file") + ": the output folder is not a folder\n");
  }
}

// ---------------------------------------------------------------------------------------------
// 6. Streaming and progress
// ---------------------------------------------------------------------------------------------

namespace {
struct CountingSink {
  size_t emits = 0, largest = 0, total = 0;
  void operator()(const char*, size_t n) {
    ++emits;
    largest = std::max(largest, n);
    total += n;
  }
};
}  // namespace

TEST_CASE("transport.txt is streamed in 1 MiB blocks, never built whole", "[outputs]") {
  // 30000 corners x 9 coefficients: about 3 MB of text.
  const size_t vertices = 10000;
  std::vector<float> t(vertices * 9);
  for (size_t i = 0; i < t.size(); ++i) t[i] = float(std::sin(double(i))) * 0.123456f;
  std::vector<uint32_t> corners(3 * vertices);
  for (size_t i = 0; i < corners.size(); ++i) corners[i] = uint32_t((i * 7) % vertices);
  CountingSink sink;
  prt::homework::format_transport_to([&](const char* d, size_t n) { sink(d, n); }, vertices, corners.data(),
                                     corners.size(), t.data(), 9, 9);
  const std::string whole = prt::homework::format_transport(vertices, corners, t.data(), 9, 9);
  CHECK(sink.total == whole.size());
  CHECK(whole.size() > 3 * (size_t(1) << 20) / 2);
  CHECK(sink.emits >= 2);
  CHECK(sink.largest <= (size_t(1) << 20));  // the sink's one buffer: memory does not grow with the file
}

TEST_CASE("prt bake --progress names each stage: projecting, loading, BVH, baking, writing", "[outputs][cli]") {
  prt_test::TempDir dir("out-progress");
  const std::string mesh = octahedron(dir);
  auto args = bake_args(mesh, dir.file("o"));
  args.push_back("--progress");
  const auto r = run_cli(args);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  size_t at = 0;
  for (const std::string stage : {"prt: projecting " + kEnv, "prt: loading " + mesh, std::string("prt: building the BVH (6 vertices)"),
                                  std::string("prt: baking"), std::string("] 100%"), "prt: writing " + dir.file("o")}) {
    const size_t found = r.err.find(stage, at);
    INFO(stage);
    CHECK(found != std::string::npos);
    if (found != std::string::npos) at = found;
  }
}

// ---------------------------------------------------------------------------------------------
// 7-9. OpenCL and PoCL failures
// ---------------------------------------------------------------------------------------------

TEST_CASE("No ld on PATH: PRT_ERROR_DEVICE naming binutils, never an abort", "[outputs][cli][device][opencl]") {
  prt_test::TempDir dir("out-nold");
  fs::create_directory(dir.file("cache"));  // an empty kernel cache: PoCL would have to link
  const auto r = run_cli({"light", kEnv}, {"PATH=" + dir.file("bin"), "POCL_CACHE_DIR=" + dir.file("cache")});
  CHECK(r.exit_code == 1);  // 134 (SIGABRT) before
  CHECK(r.err == "prt: error: the OpenCL platform Portable Computing Language (PoCL) links kernels with the linker "
                 "ld, and there is none on PATH (install binutils: apt-get install binutils)\n");
}

TEST_CASE("No ld on PATH through the C API: the call fails, the caller goes on", "[outputs][device][opencl]") {
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  prt_context* ctx = nullptr;
  REQUIRE(prt_context_create(nullptr, &ctx) == PRT_OK);
  setenv("PATH", "/nonexistent", 1);
  double light[27];
  prt_project_desc d = {sizeof d};
  const prt_status s = prt_env_project_file(ctx, kEnv.c_str(), &d, light);
  const std::string msg = prt_last_error(ctx);
  setenv("PATH", saved.c_str(), 1);
  CHECK(s == PRT_ERROR_DEVICE);
  CHECK_THAT(msg, Catch::Contains("install binutils"));
  // With ld back, the same context works: nothing was left half made.
  CHECK(prt_env_project_file(ctx, kEnv.c_str(), &d, light) == PRT_OK);
  prt_context_destroy(ctx);
}

TEST_CASE("An unusable POCL_CACHE_DIR is named, not reported as a missing ICD", "[outputs][cli][device][opencl]") {
  prt_test::TempDir dir("out-cache");
  prt_test::write_file(dir.file("file"), "x");
  const std::string cache = dir.file("file/cache");
  for (const std::vector<std::string>& args : {std::vector<std::string>{"light", kEnv}, {"info"}}) {
    const auto r = run_cli(args, {"POCL_CACHE_DIR=" + cache});
    INFO(args[0]);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::EndsWith("prt: error: no OpenCL device found: PoCL cannot use its kernel cache folder " +
                                      cache + " (POCL_CACHE_DIR): " + dir.file("file") +
                                      " is not a folder; set POCL_CACHE_DIR to a writable folder (or set PRT_DEVICE=host to compute on the host)\n"));
  }
}

TEST_CASE("prt info with no device exits 1 with the bake's hint", "[outputs][cli][device][opencl]") {
  const auto r = run_cli({"info"}, {"OCL_ICD_VENDORS=/nonexistent"});
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, Catch::EndsWith("prt: error: no OpenCL device found: no OpenCL driver (ICD) is registered in "
                                    "/nonexistent (install pocl-opencl-icd for the CPU) (or set PRT_DEVICE=host to compute on the host)\n"));
  const auto bake = run_cli({"light", kEnv}, {"OCL_ICD_VENDORS=/nonexistent"});
  CHECK(bake.exit_code == 1);
  CHECK(bake.err == "prt: error: no OpenCL device found: no OpenCL driver (ICD) is registered in /nonexistent "
                    "(install pocl-opencl-icd for the CPU) (or set PRT_DEVICE=host to compute on the host)\n");
}

// ---------------------------------------------------------------------------------------------
// 11 (C side), 12 (CLI side)
// ---------------------------------------------------------------------------------------------

TEST_CASE("A lat-long that is not 2:1 is projected with a context warning", "[outputs][warning]") {
  prt_test::Context ctx;
  std::vector<float> px(16 * 16 * 3, 1.0f);
  prt_image img = {px.data(), 16, 16, 3, 0};
  prt_project_desc d = {sizeof d};
  double out[27];
  REQUIRE(prt_env_project_latlong(ctx, &img, &d, out) == PRT_OK);
  size_t n = 0;
  REQUIRE(prt_context_warning_count(ctx, &n) == PRT_OK);
  REQUIRE(n == 1);
  const char* w = nullptr;
  REQUIRE(prt_context_warning(ctx, 0, &w) == PRT_OK);
  CHECK(std::string(w) == "lat-long image is 16x16, not 2:1 as a lat-long image is (its width twice its height); "
                          "projected as given, each texel spanning 2pi/width by pi/height");
  CHECK(prt_context_warning(ctx, 1, &w) == PRT_ERROR_INVALID_ARGUMENT);
  // The next call clears them; a 2:1 image leaves none.
  std::vector<float> px2(32 * 16 * 3, 1.0f);
  prt_image img2 = {px2.data(), 32, 16, 3, 0};
  REQUIRE(prt_env_project_latlong(ctx, &img2, &d, out) == PRT_OK);
  REQUIRE(prt_context_warning_count(ctx, &n) == PRT_OK);
  CHECK(n == 0);

  // A file too, and the CLI shows it.
  prt_test::TempDir dir("out-aspect");
  prt_test::write_hdr(dir.file("square.hdr"), 16, 16, px);
  const auto r = run_cli({"light", dir.file("square.hdr")});
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.err, Catch::StartsWith("prt: warning: " + dir.file("square.hdr") + " is 16x16, not 2:1 as a lat-long image is"));
}

TEST_CASE("prt bake refuses options the type would ignore, and interreflected is the one spelling", "[outputs][cli]") {
  prt_test::TempDir dir("out-options");
  const std::string mesh = octahedron(dir);
  auto with = [&](std::vector<std::string> extra) {
    auto args = bake_args(mesh, dir.file("o"));
    args.erase(args.begin() + 5, args.begin() + 7);  // no --samples unless given
    args.insert(args.end(), extra.begin(), extra.end());
    return run_cli(args);
  };
  CHECK(with({"--type", "shadowed", "--bounces", "2"}).err ==
        "prt: error: --bounces applies to --type interreflected only (this bake is shadowed)\n");
  for (const char* opt : {"--samples", "--sampler", "--estimator", "--seed"}) {
    const std::string value = std::string(opt) == "--sampler" ? "random" : std::string(opt) == "--estimator" ? "plain" : "16";
    const auto r = with({"--type", "unshadowed", opt, value});
    INFO(opt);
    CHECK(r.exit_code == 1);
    CHECK(r.err == std::string("prt: error: ") + opt + " does not apply to unshadowed transport (its closed form casts no rays)\n");
  }
  CHECK(with({"--samples", "0"}).exit_code == 1);
  CHECK(with({"--type", "interreflected", "--bounces", "2", "--samples", "16"}).exit_code == 0);
  CHECK(with({"--type", "interreflection", "--bounces", "2", "--samples", "16"}).exit_code == 0);
  CHECK(with({"--type", "unshadowed"}).exit_code == 0);
}
