// Asset references that stay home (docs/reliability.md, "Asset references"): a glTF's buffer and
// image URIs and an OBJ's mtllib resolve inside the asset's own folder (after percent-decoding
// and normalising, through symlinks), or inside a wider asset root the caller names; anything
// else is refused, naming the URI, before a byte of it is read. The layouts are built here in a
// temporary folder: a "secret" beside the asset's folder, which the asset must not reach.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "prt.h"
#include "support.hpp"

namespace {

// One triangle's bytes as make_malformed.py packs them: 9 floats, 3 ushort indices, 2 pad.
std::string triangle_bytes(float x) {
  const float p[9] = {0, 0, 0, x, 0, 0, 0, 1, 0};
  const uint16_t i[4] = {0, 1, 2, 0};
  std::string b(reinterpret_cast<const char*>(p), sizeof p);
  b.append(reinterpret_cast<const char*>(i), sizeof i);
  return b;
}

// A 1x1 red PNG.
const std::string kRedPng(
    "\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x01\x00\x00\x00\x01\x08\x02\x00"
    "\x00\x00\x90\x77\x53\xde\x00\x00\x00\x0c\x49\x44\x41\x54\x78\x9c\x63\xf8\xcf\xc0\x00\x00\x03\x01\x01\x00\xc9"
    "\xfe\x92\xef\x00\x00\x00\x00\x49\x45\x4e\x44\xae\x42\x60\x82",
    69);

// A .gltf of one triangle whose buffer is `buffer_uri` (44 bytes); with image_uri, its material's
// baseColorTexture is that image (the positions' accessor doubles as TEXCOORD_0's bytes do not
// matter: a 1x1 image is one colour everywhere).
std::string gltf(const std::string& buffer_uri, const std::string& image_uri = "") {
  std::string j = "{\"asset\": {\"version\": \"2.0\"}, \"buffers\": [{\"byteLength\": 44, \"uri\": \"" + buffer_uri +
                  "\"}], \"bufferViews\": [{\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": 36}, {\"buffer\": 0, "
                  "\"byteOffset\": 36, \"byteLength\": 6}], \"accessors\": [{\"bufferView\": 0, \"componentType\": "
                  "5126, \"count\": 3, \"type\": \"VEC3\"}, {\"bufferView\": 1, \"componentType\": 5123, \"count\": 3, "
                  "\"type\": \"SCALAR\"}, {\"bufferView\": 0, \"componentType\": 5126, \"count\": 3, \"type\": "
                  "\"VEC2\"}], \"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0";
  if (!image_uri.empty()) j += ", \"TEXCOORD_0\": 2";
  j += "}, \"indices\": 1";
  if (!image_uri.empty()) j += ", \"material\": 0";
  j += "}]}], \"nodes\": [{\"mesh\": 0}], \"scenes\": [{\"nodes\": [0]}], \"scene\": 0";
  if (!image_uri.empty())
    j += ", \"images\": [{\"uri\": \"" + image_uri +
         "\"}], \"textures\": [{\"source\": 0}], \"materials\": [{\"pbrMetallicRoughness\": {\"baseColorTexture\": "
         "{\"index\": 0}}}]";
  return j + "}";
}

// tmp/secret.bin, tmp/secret.png, tmp/secret.mtl beside tmp/assets/ (the asset's folder), and a
// legitimate tmp/assets/bin/buf.bin.
struct Layout {
  prt_test::TempDir tmp{"asset_root"};
  std::string assets = tmp.file("assets");
  Layout() {
    REQUIRE(::mkdir(assets.c_str(), 0755) == 0);
    REQUIRE(::mkdir((assets + "/bin").c_str(), 0755) == 0);
    prt_test::write_file(tmp.file("secret.bin"), triangle_bytes(7));
    prt_test::write_file(tmp.file("secret.png"), kRedPng);
    prt_test::write_file(tmp.file("secret.mtl"), "newmtl m\nKd 0.25 0.5 0.75\n");
    prt_test::write_file(assets + "/bin/buf.bin", triangle_bytes(1));
  }
  std::string put(const std::string& name, const std::string& text) const {
    prt_test::write_file(assets + "/" + name, text);
    return assets + "/" + name;
  }
};

struct Loaded {
  prt_status status;
  std::string message;
  size_t vertices = 0;
  float x1 = 0;       // vertex 1's x: 1 from buf.bin, 7 from the secret
  float albedo0 = 0;  // vertex 0's red albedo (0 when it has none)
};

// Loads `path` through prt_scene_load_mesh (root NULL and !with) or prt_scene_load_mesh_with
// with `root` as the asset root.
Loaded load_mesh(prt_context* ctx, const std::string& path, const char* root, bool with) {
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  Loaded r;
  prt_mesh_load_desc d = {sizeof d};
  d.asset_root = root;
  r.status = with ? prt_scene_load_mesh_with(scene, path.c_str(), &d, nullptr)
                  : prt_scene_load_mesh(scene, path.c_str(), nullptr);
  r.message = prt_last_error(ctx);
  REQUIRE(prt_scene_vertex_count(scene, &r.vertices) == PRT_OK);
  if (r.status == PRT_OK) {
    prt_scene_data sd = {sizeof sd};
    REQUIRE(prt_scene_get_data(scene, &sd) == PRT_OK);
    r.x1 = sd.positions[3];
    r.albedo0 = sd.has_albedo[0] ? sd.albedo[0] : 0.0f;
  }
  prt_scene_destroy(scene);
  return r;
}

Loaded load(prt_context* ctx, const std::string& path) { return load_mesh(ctx, path, nullptr, false); }

#define CHECK_REFUSED(r, uri_text)                                                          \
  do {                                                                                      \
    INFO(prt_status_string((r).status) << " \"" << (r).message << "\"");                    \
    CHECK((r).status == PRT_ERROR_BAD_INPUT);                                               \
    CHECK_THAT((r).message, Catch::Contains(std::string(uri_text)));                        \
    CHECK((r).vertices == 0);                                                               \
  } while (0)

}  // namespace

TEST_CASE("asset references: a glTF buffer outside the asset's folder is refused, not read", "[mesh][gltf][assets]") {
  prt_test::Context ctx;
  Layout l;
  const Loaded r = load(ctx, l.put("scene.gltf", gltf("../secret.bin")));
  CHECK_REFUSED(r, "buffer 0 uri '../secret.bin' resolves outside the asset's folder " + l.assets);
  CHECK(r.x1 != 7.0f);  // the secret's bytes never became a position
}

TEST_CASE("asset references: a symlink inside the folder that points outside is refused", "[mesh][gltf][assets]") {
  prt_test::Context ctx;
  Layout l;
  REQUIRE(::symlink("../secret.bin", (l.assets + "/link.bin").c_str()) == 0);
  REQUIRE(::symlink("..", (l.assets + "/up").c_str()) == 0);
  CHECK_REFUSED(load(ctx, l.put("a.gltf", gltf("link.bin"))), "buffer 0 uri 'link.bin' resolves outside");
  CHECK_REFUSED(load(ctx, l.put("b.gltf", gltf("up/secret.bin"))), "buffer 0 uri 'up/secret.bin' resolves outside");
}

TEST_CASE("asset references: a glTF image outside the asset's folder is refused", "[mesh][gltf][assets]") {
  prt_test::Context ctx;
  Layout l;
  const Loaded r = load(ctx, l.put("scene.gltf", gltf("bin/buf.bin", "../secret.png")));
  CHECK_REFUSED(r, "image 0 uri '../secret.png' resolves outside the asset's folder");
  CHECK(r.albedo0 == 0.0f);
}

TEST_CASE("asset references: an OBJ mtllib outside the asset's folder is refused", "[mesh][obj][assets]") {
  prt_test::Context ctx;
  Layout l;
  const Loaded r = load(ctx, l.put("a.obj", "mtllib ../secret.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  CHECK_REFUSED(r, "line 1: mtllib '../secret.mtl' resolves outside the asset's folder");
  CHECK(r.albedo0 != 0.25f);
}

TEST_CASE("asset references: a glTF buffer is not looked for in the working directory", "[mesh][gltf][assets]") {
  // tinygltf looks for a file it does not find beside the asset in "." too.
  prt_test::Context ctx;
  Layout l;
  prt_test::write_file(l.tmp.file("cwd_only.bin"), triangle_bytes(7));
  const std::string scene = l.put("scene.gltf", gltf("cwd_only.bin"));
  char* cwd = ::getcwd(nullptr, 0);
  REQUIRE(::chdir(l.tmp.path.c_str()) == 0);
  const Loaded r = load(ctx, scene);
  REQUIRE(::chdir(cwd) == 0);
  std::free(cwd);
  INFO(r.message);
  CHECK(r.status == PRT_ERROR_BAD_INPUT);
  CHECK_THAT(r.message, Catch::Contains("File not found : cwd_only.bin"));
}

TEST_CASE("asset references: relative references inside the folder still load", "[mesh][gltf][assets]") {
  prt_test::Context ctx;
  Layout l;
  for (const char* uri : {"bin/buf.bin", "bin/../bin/buf.bin", "./bin/buf.bin", "bin/%62uf.bin"}) {
    INFO(uri);
    const Loaded r = load(ctx, l.put("scene.gltf", gltf(uri, "bin/red.png")));
    prt_test::write_file(l.assets + "/bin/red.png", kRedPng);
    const Loaded t = load(ctx, l.put("scene.gltf", gltf(uri, "bin/red.png")));
    INFO(t.message);
    CHECK(r.status == PRT_ERROR_BAD_INPUT);  // the image is missing at first
    REQUIRE(t.status == PRT_OK);
    CHECK(t.x1 == 1.0f);
    CHECK(t.albedo0 == Approx(1.0f));
    ::unlink((l.assets + "/bin/red.png").c_str());
  }
  prt_test::write_file(l.assets + "/bin/m.mtl", "newmtl m\nKd 0.25 0.5 0.75\n");
  const Loaded o = load(ctx, l.put("a.obj", "mtllib bin/m.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  INFO(o.message);
  CHECK(o.status == PRT_OK);
  CHECK(o.albedo0 == 0.25f);
}

namespace {

Loaded load_with(prt_context* ctx, const std::string& path, const char* root) {
  return load_mesh(ctx, path, root, true);
}

}  // namespace

TEST_CASE("asset references: a wider asset_root lets the same files load", "[mesh][gltf][obj][assets]") {
  prt_test::Context ctx;
  Layout l;
  REQUIRE(::symlink("../secret.bin", (l.assets + "/link.bin").c_str()) == 0);
  const std::string traversal = l.put("scene.gltf", gltf("../secret.bin", "../secret.png"));
  const std::string linked = l.put("linked.gltf", gltf("link.bin"));
  const std::string obj = l.put("a.obj", "mtllib ../secret.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  for (const std::string& root : {l.tmp.path, l.tmp.path + "/", l.assets + "/.."}) {
    INFO("asset_root " << root);
    const Loaded g = load_with(ctx, traversal, root.c_str());
    INFO(g.message);
    REQUIRE(g.status == PRT_OK);
    CHECK(g.x1 == 7.0f);
    CHECK(g.albedo0 == Approx(1.0f));  // the red image
    const Loaded k = load_with(ctx, linked, root.c_str());
    CHECK(k.status == PRT_OK);
    const Loaded o = load_with(ctx, obj, root.c_str());
    CHECK(o.status == PRT_OK);
    CHECK(o.albedo0 == 0.25f);
  }
  // NULL and "" are the file's folder; a root that is not above the reference still refuses it,
  // naming the root; a root that does not exist is an IO error naming it.
  CHECK_REFUSED(load_with(ctx, traversal, nullptr), "resolves outside the asset's folder");
  CHECK_REFUSED(load_with(ctx, traversal, ""), "resolves outside the asset's folder");
  REQUIRE(::mkdir(l.tmp.file("other").c_str(), 0755) == 0);
  CHECK_REFUSED(load_with(ctx, traversal, l.tmp.file("other").c_str()),
                "buffer 0 uri '../secret.bin' resolves outside the asset root " + l.tmp.path + "/other");
  const Loaded missing = load_with(ctx, traversal, l.tmp.file("nowhere").c_str());
  CHECK(missing.status == PRT_ERROR_IO);
  CHECK_THAT(missing.message, Catch::Contains("asset_root '" + l.tmp.file("nowhere") + "'"));
  // Absolute paths and schemes stay refused whatever the root.
  CHECK_REFUSED(load_with(ctx, l.put("abs.gltf", gltf(l.tmp.file("secret.bin"))), "/"), "is an absolute path");
  CHECK_REFUSED(load_with(ctx, l.put("file.gltf", gltf("file://" + l.tmp.file("secret.bin"))), "/"),
                "has scheme 'file:'");
}

TEST_CASE("asset references: percent escapes are decoded as URIs, bad ones refused", "[mesh][gltf][assets]") {
  prt_test::Context ctx;
  Layout l;
  CHECK_REFUSED(load(ctx, l.put("a.gltf", gltf("%2E%2E/secret.bin"))), "resolves outside");
  CHECK_REFUSED(load(ctx, l.put("b.gltf", gltf("bin/%2e%2e/%2e%2e/secret.bin"))), "resolves outside");
  CHECK_REFUSED(load(ctx, l.put("c.gltf", gltf("%2Fetc%2Fpasswd"))), "is an absolute path");
  CHECK_REFUSED(load(ctx, l.put("d.gltf", gltf("bin/buf.bin%00"))), "has a NUL character");
  CHECK_REFUSED(load(ctx, l.put("e.gltf", gltf("bin/buf%zz.bin"))), "has a bad percent escape at character 8");
  CHECK_REFUSED(load(ctx, l.put("f.gltf", gltf("bin/buf.bin%2"))), "has a bad percent escape");
  // '+' is itself in a URI (tinygltf's own decoding would read "a b.bin").
  prt_test::write_file(l.assets + "/a+b.bin", triangle_bytes(3));
  const Loaded p = load(ctx, l.put("g.gltf", gltf("a+b.bin")));
  INFO(p.message);
  CHECK(p.status == PRT_OK);
  CHECK(p.x1 == 3.0f);
}

TEST_CASE("asset references: a glTF bake written as glTF reads the source under the same root",
          "[mesh][gltf][assets]") {
  prt_test::Context ctx;
  Layout l;
  const std::string scene_path = l.put("scene.gltf", gltf("../secret.bin"));
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  prt_mesh_load_desc d = {sizeof d};
  d.asset_root = l.tmp.path.c_str();
  REQUIRE(prt_scene_load_mesh_with(scene, scene_path.c_str(), &d, nullptr) == PRT_OK);
  REQUIRE(prt_scene_commit(scene) == PRT_OK);
  prt_bake_desc b = {sizeof b};
  b.order = 1;
  b.type = PRT_TRANSPORT_UNSHADOWED;
  prt_transport* t = nullptr;
  REQUIRE(prt_bake(scene, &b, &t) == PRT_OK);
  const std::string out = l.tmp.file("out.glb");
  CHECK(prt_transport_write_gltf(ctx, t, scene, nullptr, 0, out.c_str()) == PRT_OK);
  CHECK(prt_test::file_exists(out));
  prt_transport_destroy(t);
  prt_scene_destroy(scene);
}

TEST_CASE("asset references: prt bake refuses a buffer outside the mesh's folder, --asset-root allows it",
          "[cli][assets]") {
  Layout l;
  const std::string mesh = l.put("scene.gltf", gltf("../secret.bin"));
  const std::string env = prt_test::source_path("data/env/studio.exr");
  const std::string out = l.tmp.file("out"), glb = l.tmp.file("out.glb");
  const auto refused = prt_test::run_cli(
      {"bake", "--mesh", mesh, "--env", env, "--type", "unshadowed", "--order", "1", "-o", out, "--gltf", glb});
  CHECK(refused.exit_code == 1);
  CHECK_THAT(refused.err, Catch::Contains("buffer 0 uri '../secret.bin' resolves outside the asset's folder"));
  CHECK_FALSE(prt_test::file_exists(glb));
  const auto r = prt_test::run_cli({"bake", "--mesh", mesh, "--env", env, "--type", "unshadowed", "--order", "1",
                                    "-o", out, "--gltf", glb, "--asset-root", l.tmp.path});
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK(prt_test::file_exists(glb));
}

TEST_CASE("asset references: prt_mesh_load_desc follows the descriptor size rule", "[api][desc][assets]") {
  prt_test::Context ctx;
  Layout l;
  const std::string path = l.put("scene.gltf", gltf("../secret.bin"));
  prt_scene* scene = nullptr;
  REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
  // An older caller's struct without asset_root: the default (the file's folder), whatever follows.
  prt_mesh_load_desc d = {sizeof(size_t)};
  d.asset_root = l.tmp.path.c_str();  // not the caller's: never read
  CHECK(prt_scene_load_mesh_with(scene, path.c_str(), &d, nullptr) == PRT_ERROR_BAD_INPUT);
  for (size_t size : {size_t(0), sizeof(size_t) + 1, sizeof(prt_mesh_load_desc) + 1}) {
    d.size = size;
    CHECK(prt_scene_load_mesh_with(scene, path.c_str(), &d, nullptr) == PRT_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(std::string(prt_last_error(ctx)), Catch::Contains("prt_mesh_load_desc.size"));
  }
  // NULL desc: prt_scene_load_mesh.
  CHECK(prt_scene_load_mesh_with(scene, path.c_str(), nullptr, nullptr) == PRT_ERROR_BAD_INPUT);
  d.size = sizeof d;
  CHECK(prt_scene_load_mesh_with(scene, path.c_str(), &d, nullptr) == PRT_OK);
  size_t n = 0;
  REQUIRE(prt_scene_vertex_count(scene, &n) == PRT_OK);
  CHECK(n == 3);
  prt_scene_destroy(scene);
}
