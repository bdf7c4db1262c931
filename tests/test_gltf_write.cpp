// prt_transport_write_gltf (issue 16 section 2): the bake inside a glTF 2.0 asset, read back by
// tinygltf's loader (the parser, not prt's writer) and compared with the transport bit for bit.
#include <catch2/catch.hpp>

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "prt.hpp"
#include "support.hpp"

namespace {

const std::string kBunny = prt_test::data_path("meshes/bunny_5k.obj");
const std::string kCornell = prt_test::data_path("meshes/cornell_box.obj");  // MTL colours: not grey
const std::string kStudio = prt_test::source_path("data/env/studio.exr");

tinygltf::Model load(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  const bool binary = path.size() > 4 && path.substr(path.size() - 4) == ".glb";
  const bool ok = binary ? loader.LoadBinaryFromFile(&m, &err, &warn, path) : loader.LoadASCIIFromFile(&m, &err, &warn, path);
  INFO(err << warn);
  REQUIRE(ok);
  return m;
}

// An accessor's elements as floats (FLOAT components, tightly packed), or as uint32 indices.
template <typename T>
std::vector<T> elements(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors[size_t(accessor)];
  const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
  const size_t n = a.count * size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
  REQUIRE(size_t(tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType))) == sizeof(T));
  REQUIRE(v.byteOffset + a.byteOffset + n * sizeof(T) <= m.buffers[size_t(v.buffer)].data.size());
  std::vector<T> out(n);
  std::memcpy(out.data(), m.buffers[size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset, n * sizeof(T));
  return out;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("prt_transport_write_gltf: geometry and transport attributes read back bit for bit", "[gltf]") {
  prt::Context ctx;
  prt_test::TempDir dir("gltf-write");
  prt::Scene scene(ctx);
  scene.load_mesh(kBunny);
  scene.commit();
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_SHADOWED;
  d.samples = 64;
  prt_transport* raw = nullptr;
  prt::check(prt_bake(scene.get(), &d, &raw), ctx.get());
  prt::Transport t(raw);
  const prt_transport_info info = t.info();
  const prt_scene_data data = scene.data();
  const std::vector<double> light = ctx.project_file(kStudio, [] {
    prt_project_desc p = {sizeof p};
    p.order = 2;
    return p;
  }());

  for (const char* name : {"bake.glb", "bake.gltf"}) {
    INFO(name);
    const std::string path = dir.file(name);
    prt::check(prt_transport_write_gltf(ctx.get(), t.get(), scene.get(), light.data(), 2, path.c_str()), ctx.get());
    const tinygltf::Model m = load(path);
    REQUIRE(m.meshes.size() == 1);
    REQUIRE(m.meshes[0].primitives.size() == 1);
    const tinygltf::Primitive& p = m.meshes[0].primitives[0];
    CHECK(p.mode == TINYGLTF_MODE_TRIANGLES);
    CHECK(m.scenes.size() == 1);
    CHECK(m.nodes.size() == 1);
    CHECK(m.asset.version == "2.0");
    const auto pos = elements<float>(m, p.attributes.at("POSITION"));
    const auto nrm = elements<float>(m, p.attributes.at("NORMAL"));
    REQUIRE(pos.size() == 3 * data.vertex_count);
    REQUIRE(nrm.size() == 3 * data.vertex_count);
    for (size_t i = 0; i < pos.size(); ++i) CHECK((same_bits(pos[i], data.positions[i]) && same_bits(nrm[i], data.normals[i])));
    CHECK(p.attributes.count("COLOR_0") == 0);  // bunny_5k has no albedo of its own: one colour
    // A diffuse material (glTF's default is metallic): the one albedo as baseColorFactor.
    REQUIRE(m.materials.size() == 1);
    REQUIRE(p.material == 0);
    CHECK(m.materials[0].pbrMetallicRoughness.metallicFactor == 0.0);
    CHECK(m.materials[0].pbrMetallicRoughness.baseColorFactor == std::vector<double>{1, 1, 1, 1});
    // POSITION's min and max bound it (required by the spec).
    const tinygltf::Accessor& pa = m.accessors[size_t(p.attributes.at("POSITION"))];
    REQUIRE(pa.minValues.size() == 3);
    for (size_t i = 0; i < data.vertex_count; ++i)
      for (int c = 0; c < 3; ++c)
        CHECK((pos[3 * i + size_t(c)] >= pa.minValues[size_t(c)] && pos[3 * i + size_t(c)] <= pa.maxValues[size_t(c)]));
    const auto idx = elements<uint32_t>(m, p.indices);
    REQUIRE(idx.size() == 3 * data.corner_triangle_count);
    CHECK(std::memcmp(idx.data(), data.corners, idx.size() * sizeof(uint32_t)) == 0);
    // 9 coefficients of one channel: _PRT_T0.._PRT_T2, the last with 3 zeros.
    CHECK(p.attributes.count("_PRT_T3") == 0);
    for (int a = 0; a < 3; ++a) {
      const auto col = elements<float>(m, p.attributes.at("_PRT_T" + std::to_string(a)));
      REQUIRE(col.size() == 4 * info.vertex_count);
      for (size_t v = 0; v < info.vertex_count; ++v)
        for (int j = 0; j < 4; ++j) {
          const size_t k = size_t(4 * a + j);
          const float expect = k < 9 ? info.data[v * 9 + k] : 0.0f;
          if (!same_bits(col[4 * v + size_t(j)], expect)) FAIL_CHECK("vertex " << v << " value " << k);
        }
    }
    const tinygltf::Value& prt = p.extras.Get("prt");
    REQUIRE(prt.IsObject());
    CHECK(prt.Get("order").GetNumberAsInt() == 2);
    CHECK(prt.Get("channels").GetNumberAsInt() == 1);
    CHECK(prt.Get("coefficients_per_channel").GetNumberAsInt() == 9);
    CHECK(prt.Get("attributes").GetNumberAsInt() == 3);
    CHECK(prt.Get("units").Get<std::string>() == "radiance");
    CHECK(prt.Get("type").Get<std::string>() == "shadowed");
    CHECK(prt.Get("light_order").GetNumberAsInt() == 2);
    const tinygltf::Value& l = prt.Get("light");
    REQUIRE(l.ArrayLen() == 9);
    // Doubles are written shortest-round-trip: the light comes back exactly.
    for (int k = 0; k < 9; ++k)
      for (int c = 0; c < 3; ++c) CHECK(l.Get(k).Get(c).GetNumberAsDouble() == light[size_t(3 * k + c)]);
  }
  // The same inputs give the same bytes.
  const std::string again = dir.file("again.glb");
  prt::check(prt_transport_write_gltf(ctx.get(), t.get(), scene.get(), light.data(), 2, again.c_str()), ctx.get());
  CHECK(prt_test::read_file(again) == prt_test::read_file(dir.file("bake.glb")));
}

TEST_CASE("prt_transport_write_gltf: a coloured bake has three channels and COLOR_0", "[gltf]") {
  prt::Context ctx;
  prt_test::TempDir dir("gltf-colour");
  prt::Scene scene(ctx);
  scene.load_mesh(kCornell);
  scene.commit();
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_INTERREFLECTED;
  d.bounces = 1;
  d.samples = 64;
  prt_transport* raw = nullptr;
  prt::check(prt_bake(scene.get(), &d, &raw), ctx.get());
  prt::Transport t(raw);
  const prt_transport_info info = t.info();
  REQUIRE(info.channels == 3);
  const std::string path = dir.file("cornell.glb");
  prt::check(prt_transport_write_gltf(ctx.get(), t.get(), scene.get(), nullptr, 0, path.c_str()), ctx.get());
  const tinygltf::Model m = load(path);
  const tinygltf::Primitive& p = m.meshes[0].primitives[0];
  // 27 values per vertex: 7 VEC4 attributes, the last with one zero.
  CHECK(p.attributes.count("_PRT_T6") == 1);
  CHECK(p.attributes.count("_PRT_T7") == 0);
  std::vector<float> row;
  for (int a = 0; a < 7; ++a) {
    const auto col = elements<float>(m, p.attributes.at("_PRT_T" + std::to_string(a)));
    if (a == 0) row.assign(28 * info.vertex_count, NAN);
    for (size_t v = 0; v < info.vertex_count; ++v)
      for (int j = 0; j < 4; ++j) row[v * 28 + size_t(4 * a + j)] = col[4 * v + size_t(j)];
  }
  for (size_t v = 0; v < info.vertex_count; ++v) {
    CHECK(std::memcmp(&row[v * 28], info.data + v * 27, 27 * sizeof(float)) == 0);  // R's 9, G's 9, B's 9
    CHECK(row[v * 28 + 27] == 0.0f);
  }
  const prt_scene_data data = scene.data();
  REQUIRE(p.attributes.count("COLOR_0") == 1);
  // The albedo varies: COLOR_0 under a white, non-metallic material.
  REQUIRE(p.material == 0);
  CHECK(m.materials[0].pbrMetallicRoughness.metallicFactor == 0.0);
  CHECK(m.materials[0].pbrMetallicRoughness.baseColorFactor == std::vector<double>{1, 1, 1, 1});
  const auto colour = elements<float>(m, p.attributes.at("COLOR_0"));
  for (size_t v = 0; v < data.vertex_count; ++v)
    for (int c = 0; c < 3; ++c)
      CHECK(colour[3 * v + size_t(c)] == (data.has_albedo[v] ? data.albedo[3 * v + size_t(c)] : 1.0f));
  const tinygltf::Value& prt = p.extras.Get("prt");
  CHECK(prt.Get("channels").GetNumberAsInt() == 3);
  CHECK(prt.Get("type").Get<std::string>() == "interreflected");
  CHECK(!prt.Has("light"));
}

TEST_CASE("prt_transport_write_gltf: a uniform albedo is the material's baseColorFactor, no COLOR_0", "[gltf]") {
  prt::Context ctx;
  prt_test::TempDir dir("gltf-uniform");
  prt::Scene scene(ctx);
  scene.load_mesh(kBunny);
  scene.commit();
  prt_bake_desc d = {sizeof d};
  d.order = 1, d.type = PRT_TRANSPORT_UNSHADOWED;
  d.albedo[0] = 0.5f, d.albedo[1] = 0.25f, d.albedo[2] = 1.0f;  // every vertex's (none has its own)
  prt_transport* raw = nullptr;
  prt::check(prt_bake(scene.get(), &d, &raw), ctx.get());
  prt::Transport t(raw);
  const std::string path = dir.file("b.glb");
  prt::check(prt_transport_write_gltf(ctx.get(), t.get(), scene.get(), nullptr, 0, path.c_str()), ctx.get());
  const tinygltf::Model m = load(path);
  const tinygltf::Primitive& p = m.meshes[0].primitives[0];
  CHECK(p.attributes.count("COLOR_0") == 0);
  REQUIRE(p.material == 0);
  CHECK(m.materials[0].pbrMetallicRoughness.metallicFactor == 0.0);
  CHECK(m.materials[0].pbrMetallicRoughness.baseColorFactor == std::vector<double>{0.5, 0.25, 1, 1});
}

TEST_CASE("prt_transport_write_gltf refuses a transport of another scene and bad arguments", "[gltf][errors]") {
  prt::Context ctx;
  prt_test::TempDir dir("gltf-errors");
  prt::Scene bunny(ctx), cornell(ctx);
  bunny.load_mesh(kBunny);
  bunny.commit();
  cornell.load_mesh(kCornell);
  cornell.commit();
  prt_bake_desc d = {sizeof d};
  d.order = 1;
  prt_transport* raw = nullptr;
  prt::check(prt_bake(bunny.get(), &d, &raw), ctx.get());
  prt::Transport t(raw);
  d.first_vertex = 10;
  d.vertex_count = 5;
  prt::check(prt_bake(bunny.get(), &d, &raw), ctx.get());
  prt::Transport range(raw);
  const std::string path = dir.file("x.glb");
  const double light[12] = {};
  struct Bad {
    prt_status status;
    prt_status got;
    const char* message;
  };
  const Bad bad[] = {
      {PRT_ERROR_INVALID_ARGUMENT, prt_transport_write_gltf(ctx.get(), t.get(), cornell.get(), nullptr, 0, path.c_str()),
       "the transport has 2501 vertices, but the scene 76"},
      {PRT_ERROR_INVALID_ARGUMENT, prt_transport_write_gltf(ctx.get(), range.get(), bunny.get(), nullptr, 0, path.c_str()),
       "the transport has 5 vertices, but the scene 2501"},
      {PRT_ERROR_INVALID_ARGUMENT, prt_transport_write_gltf(ctx.get(), nullptr, bunny.get(), nullptr, 0, path.c_str()),
       "transport is NULL"},
      {PRT_ERROR_INVALID_ARGUMENT, prt_transport_write_gltf(ctx.get(), t.get(), nullptr, nullptr, 0, path.c_str()),
       "scene is NULL"},
      {PRT_ERROR_INVALID_ARGUMENT, prt_transport_write_gltf(ctx.get(), t.get(), bunny.get(), light, 65, path.c_str()),
       "light_order 65 is outside 0..64"},
      {PRT_ERROR_IO, prt_transport_write_gltf(ctx.get(), t.get(), bunny.get(), light, 1, dir.file("no/such/x.glb").c_str()),
       "no/such/x.glb"},
  };
  for (const Bad& b : bad) {
    INFO(b.message);
    CHECK(b.got == b.status);
  }
  // The messages, one call at a time (each call replaces the context's last error).
  CHECK(prt_transport_write_gltf(ctx.get(), t.get(), cornell.get(), nullptr, 0, path.c_str()) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(prt_last_error(ctx.get())).find("the transport has 2501 vertices, but the scene 76") != std::string::npos);
  CHECK(prt_transport_write_gltf(ctx.get(), t.get(), bunny.get(), light, 1, dir.file("no/such/x.glb").c_str()) == PRT_ERROR_IO);
  CHECK(std::string(prt_last_error(ctx.get())).find("no/such/x.glb") != std::string::npos);
  CHECK_FALSE(prt_test::file_exists(path));  // nothing was written by any failure
}

TEST_CASE("prt bake --gltf writes the asset with the other outputs, or nothing", "[gltf][cli]") {
  prt_test::TempDir dir("gltf-cli");
  auto bake = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args = {"bake", "--mesh", kCornell, "--env", kStudio, "--type", "unshadowed", "-o",
                                     dir.file("out")};
    args.insert(args.end(), extra.begin(), extra.end());
    return prt_test::run_cli(args);
  };
  const prt_test::RunResult ok = bake({"--gltf", dir.file("out/cornell.glb")});
  INFO(ok.err);
  REQUIRE(ok.exit_code == 0);
  CHECK(ok.err.find(dir.file("out/cornell.glb")) != std::string::npos);  // in the "wrote" line
  const tinygltf::Model m = load(dir.file("out/cornell.glb"));
  CHECK(m.meshes[0].primitives[0].extras.Get("prt").Get("light").ArrayLen() == 9);
  // Elsewhere: its own folder, prepared before any work.
  const prt_test::RunResult other = bake({"--gltf", dir.file("elsewhere.gltf")});
  REQUIRE(other.exit_code == 0);
  CHECK(load(dir.file("elsewhere.gltf")).meshes.size() == 1);
  struct Bad {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Bad> bad = {
      {{"--gltf", dir.file("out/transport.prtt")}, "--gltf " + dir.file("out/transport.prtt") + " would replace the bake's own"},
      {{"--gltf", dir.file("no/such/x.glb")}, dir.file("no/such")},
      {{"--gltf", dir.file("out") + "/"}, "--gltf '" + dir.file("out") + "/': expected a file name, not a folder"},
      {{"--gltf", dir.file("out/r.json"), "--report", dir.file("out/r.json")}, "--report and --gltf name the same file"},
  };
  const std::string before = prt_test::read_file(dir.file("out/transport.prtt"));
  for (const Bad& b : bad) {
    const prt_test::RunResult r = bake(b.args);
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(b.message) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);  // one line: the error
    CHECK(prt_test::read_file(dir.file("out/transport.prtt")) == before);  // nothing replaced
  }
}

namespace {

// A glTF of its own graph: mesh "quad" (4 vertices with UVs, material "white" textured by an
// external tex.png) used by node "a" and by node "b" (moved by x = 3), whose child "c" holds mesh
// "roof" (the quad turned over, 0.5 above b). Written by tinygltf with its buffer as a data URI.
void write_graph(const std::string& dir) {
  const unsigned char png[] = {  // a 1x1 white PNG
      0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00,
      0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x02, 0x00, 0x00, 0x00, 0x90, 0x77, 0x53, 0xde, 0x00, 0x00, 0x00,
      0x0c, 0x49, 0x44, 0x41, 0x54, 0x08, 0xd7, 0x63, 0xf8, 0xff, 0xff, 0x3f, 0x00, 0x05, 0xfe, 0x02, 0xfe, 0xa7,
      0x35, 0x81, 0x84, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
  prt_test::write_file(dir + "/tex.png", std::string(reinterpret_cast<const char*>(png), sizeof png));
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.buffers.resize(1);
  auto view = [&](const void* p, size_t n) {
    std::vector<unsigned char>& d = m.buffers[0].data;
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = d.size();
    v.byteLength = n;
    d.insert(d.end(), static_cast<const unsigned char*>(p), static_cast<const unsigned char*>(p) + n);
    m.bufferViews.push_back(v);
    return int(m.bufferViews.size() - 1);
  };
  auto accessor = [&](int v, int ct, size_t count, int type) {
    tinygltf::Accessor a;
    a.bufferView = v;
    a.componentType = ct;
    a.count = count;
    a.type = type;
    m.accessors.push_back(a);
    return int(m.accessors.size() - 1);
  };
  auto quad = [&](const char* name, float y, float ny) {
    const float pos[12] = {0, y, 0, 1, y, 0, 1, y, 1, 0, y, 1};
    const float nrm[12] = {0, ny, 0, 0, ny, 0, 0, ny, 0, 0, ny, 0};
    const float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
    const uint32_t idx[6] = {0, 2, 1, 0, 3, 2};
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    p.attributes["POSITION"] = accessor(view(pos, sizeof pos), TINYGLTF_COMPONENT_TYPE_FLOAT, 4, TINYGLTF_TYPE_VEC3);
    m.accessors.back().minValues = {0, y, 0};
    m.accessors.back().maxValues = {1, y, 1};
    p.attributes["NORMAL"] = accessor(view(nrm, sizeof nrm), TINYGLTF_COMPONENT_TYPE_FLOAT, 4, TINYGLTF_TYPE_VEC3);
    p.attributes["TEXCOORD_0"] = accessor(view(uv, sizeof uv), TINYGLTF_COMPONENT_TYPE_FLOAT, 4, TINYGLTF_TYPE_VEC2);
    p.indices = accessor(view(idx, sizeof idx), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, 6, TINYGLTF_TYPE_SCALAR);
    p.material = 0;
    tinygltf::Mesh mesh;
    mesh.name = name;
    mesh.primitives.push_back(p);
    m.meshes.push_back(mesh);
  };
  quad("quad", 0, 1);
  quad("roof", 0.5f, -1);
  tinygltf::Image im;
  im.uri = "tex.png";
  m.images.push_back(im);
  tinygltf::Texture tex;
  tex.source = 0;
  m.textures.push_back(tex);
  tinygltf::Material mat;
  mat.name = "white";
  mat.pbrMetallicRoughness.baseColorTexture.index = 0;
  m.materials.push_back(mat);
  tinygltf::Node a, b, c;
  a.name = "a", a.mesh = 0;
  b.name = "b", b.mesh = 0, b.translation = {3, 0, 0}, b.children = {2};
  c.name = "c", c.mesh = 1;
  m.nodes = {a, b, c};
  tinygltf::Scene s;
  s.nodes = {0, 1};
  m.scenes.push_back(s);
  m.defaultScene = 0;
  tinygltf::TinyGLTF w;
  REQUIRE(w.WriteGltfSceneToFile(&m, dir + "/graph.gltf", false, true, true, false));
}

}  // namespace

TEST_CASE("A glTF input keeps its graph, names, materials, UVs and images in the bake's glTF", "[gltf]") {
  prt::Context ctx;
  prt_test::TempDir dir("gltf-roundtrip");
  write_graph(dir.path);
  prt::Scene scene(ctx);
  scene.load_mesh(dir.file("graph.gltf"));
  scene.commit();
  REQUIRE(scene.vertex_count() == 12);  // quad twice (nodes a and b), roof once
  prt_bake_desc d = {sizeof d};
  d.order = 2;
  d.type = PRT_TRANSPORT_SHADOWED;
  d.samples = 64;
  prt_transport* raw = nullptr;
  prt::check(prt_bake(scene.get(), &d, &raw), ctx.get());
  prt::Transport t(raw);
  const prt_transport_info info = t.info();
  for (const char* name : {"out.glb", "out.gltf"}) {
    INFO(name);
    prt::check(prt_transport_write_gltf(ctx.get(), t.get(), scene.get(), nullptr, 0, dir.file(name).c_str()), ctx.get());
    const tinygltf::Model m = load(dir.file(name));
    REQUIRE(m.nodes.size() == 3);
    CHECK(m.nodes[0].name == "a");
    CHECK(m.nodes[1].name == "b");
    CHECK(m.nodes[2].name == "c");
    CHECK(m.nodes[1].translation == std::vector<double>{3, 0, 0});
    CHECK(m.nodes[1].children == std::vector<int>{2});
    // Node b's use of "quad" has its own copy: its rows differ from a's.
    REQUIRE(m.meshes.size() == 3);
    CHECK(m.nodes[0].mesh == 0);
    CHECK(m.nodes[2].mesh == 1);
    CHECK(m.nodes[1].mesh == 2);
    CHECK(m.meshes[2].name == "quad");
    CHECK(m.meshes[1].name == "roof");
    REQUIRE(m.materials.size() == 1);
    CHECK(m.materials[0].name == "white");
    CHECK(m.materials[0].pbrMetallicRoughness.baseColorTexture.index == 0);
    // The image's bytes are in the asset now (a bufferView), as they were in tex.png.
    REQUIRE(m.images.size() == 1);
    REQUIRE(m.images[0].bufferView >= 0);
    const tinygltf::BufferView& iv = m.bufferViews[size_t(m.images[0].bufferView)];
    CHECK(std::string(m.buffers[size_t(iv.buffer)].data.begin() + long(iv.byteOffset),
                      m.buffers[size_t(iv.buffer)].data.begin() + long(iv.byteOffset + iv.byteLength)) ==
          prt_test::read_file(dir.file("tex.png")));
    // Rows in the loader's order: a's quad (0..3), b's quad (4..7), then c's roof (8..11).
    const int order_of_mesh[3] = {0, 2, 1};
    size_t first = 0;
    for (int mi : order_of_mesh) {
      const tinygltf::Primitive& p = m.meshes[size_t(mi)].primitives[0];
      CHECK(p.attributes.count("TEXCOORD_0") == 1);
      CHECK(p.material == 0);
      const tinygltf::Value& prt = p.extras.Get("prt");
      CHECK(prt.Get("first_vertex").GetNumberAsInt() == int(first));
      CHECK(prt.Get("vertex_count").GetNumberAsInt() == 4);
      std::vector<float> got;
      for (int a = 0; a < 3; ++a) {
        const auto col = elements<float>(m, p.attributes.at("_PRT_T" + std::to_string(a)));
        REQUIRE(col.size() == 16);
        got.insert(got.end(), col.begin(), col.end());
      }
      for (size_t v = 0; v < 4; ++v)
        for (size_t k = 0; k < 9; ++k) CHECK(same_bits(got[16 * (k / 4) + 4 * v + k % 4], info.data[(first + v) * 9 + k]));
      first += 4;
    }
  }
  // A scene of two meshes has no one graph to keep: one flattened primitive.
  prt::Scene two(ctx);
  two.load_mesh(dir.file("graph.gltf"));
  two.load_mesh(kCornell);
  two.commit();
  prt_bake_desc u = {sizeof u};
  u.order = 1;
  prt::check(prt_bake(two.get(), &u, &raw), ctx.get());
  prt::Transport tu(raw);
  prt::check(prt_transport_write_gltf(ctx.get(), tu.get(), two.get(), nullptr, 0, dir.file("two.glb").c_str()), ctx.get());
  const tinygltf::Model flat = load(dir.file("two.glb"));
  CHECK(flat.meshes.size() == 1);
  CHECK(flat.nodes.size() == 1);
}
