// The texel EXR read back (prt_transport_read_exr; lib/io/texel_exr.cpp): what
// prt_transport_write_exr writes reads back bit for bit, and a malformed file is
// PRT_ERROR_BAD_INPUT naming the file and the field.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIntAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <half.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "support.hpp"

using namespace prt_test;

namespace {

// An n x n grid over the floor z = 0 (normal +z) with UV set 0 = (x, y), and a box above part of
// it: a texel bake with shadows, empty texels outside the grid's UV square and a gutter.
struct FloorScene {
  Builder floor, box;
  std::vector<float> uv;
  prt_scene* scene = nullptr;
  FloorScene(prt_context* ctx, int n) {
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = 0.1 + 0.6 * i / (n - 1), y = 0.15 + 0.6 * j / (n - 1);
        floor.vertex(x, y, 0, 0, 0, 1);
        uv.insert(uv.end(), {float(x), float(y)});
      }
    for (int j = 0; j + 1 < n; ++j)
      for (int i = 0; i + 1 < n; ++i) {
        const uint32_t a = uint32_t(j * n + i);
        floor.tri(a, a + 1, a + uint32_t(n) + 1);
        floor.tri(a, a + uint32_t(n) + 1, a + uint32_t(n));
      }
    const double o[3] = {0.3, 0.3, 0.2}, u[3] = {0.3, 0, 0}, v[3] = {0, 0.3, 0}, down[3] = {0, 0, -1};
    box.quad(o, v, u, down);
    prt_mesh_desc f = floor.desc();
    f.uv = uv.data();
    const prt_mesh_desc b = box.desc();
    REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
    REQUIRE(prt_scene_add_mesh(scene, &f, nullptr) == PRT_OK);
    REQUIRE(prt_scene_add_mesh(scene, &b, nullptr) == PRT_OK);
    REQUIRE(prt_scene_commit(scene) == PRT_OK);
  }
  ~FloorScene() { prt_scene_destroy(scene); }
};

prt_transport_info info_of(const prt_transport* t) {
  prt_transport_info i = {sizeof i};
  REQUIRE(prt_transport_get(t, &i) == PRT_OK);
  return i;
}

bool same_bits(const float* a, const float* b, size_t n) { return std::memcmp(a, b, n * sizeof(float)) == 0; }

// Bakes, writes, reads back: every value, the coverage and the header the same, and the
// transport read writes the same bytes again.
void round_trip(const std::string& dir, prt_context* ctx, prt_scene* scene, const prt_bake_desc& d,
                const prt_texel_desc& td, int channels) {
  prt_transport* baked = nullptr;
  REQUIRE(prt_bake_texels(scene, &d, &td, &baked) == PRT_OK);
  const prt_transport_info a = info_of(baked);
  REQUIRE(a.channels == channels);
  const std::string first = dir + "/first.exr", again = dir + "/again.exr";
  REQUIRE(prt_transport_write_exr(ctx, baked, first.c_str()) == PRT_OK);
  prt_transport* read = nullptr;
  REQUIRE(prt_transport_read_exr(ctx, first.c_str(), &read) == PRT_OK);
  const prt_transport_info b = info_of(read);
  CHECK(b.order == a.order);
  CHECK(b.channels == a.channels);
  CHECK(b.units == a.units);
  CHECK(b.vertex_count == a.vertex_count);
  CHECK(b.texel_width == a.texel_width);
  CHECK(b.texel_height == a.texel_height);
  CHECK(b.uv_set == a.uv_set);
  CHECK(b.gutter == a.gutter);
  CHECK(a.gutter == (td.gutter == PRT_GUTTER_NONE ? 0 : td.gutter == 0 ? 4 : td.gutter));
  CHECK(b.std_error == nullptr);  // the image holds none
  const size_t floats = a.vertex_count * size_t(a.channels) * size_t(prt_sh_count(a.order));
  REQUIRE(b.data != nullptr);
  REQUIRE(b.coverage != nullptr);
  CHECK(same_bits(a.data, b.data, floats));
  CHECK(same_bits(a.coverage, b.coverage, a.vertex_count));
  bool some_baked = false, some_gutter = false, some_varied = false;
  for (size_t i = 0; i < a.vertex_count; ++i) {
    some_baked = some_baked || a.coverage[i] == 1.0f;
    some_gutter = some_gutter || a.coverage[i] == 0.5f;
  }
  for (size_t i = 0; i + 1 < floats; ++i) some_varied = some_varied || a.data[i] != a.data[i + 1];
  CHECK((some_baked && some_varied));
  CHECK(some_gutter == (td.gutter != PRT_GUTTER_NONE));
  prt_bake_stats s = {sizeof s}, sa = {sizeof sa};
  REQUIRE(prt_transport_stats(read, &s) == PRT_OK);
  REQUIRE(prt_transport_stats(baked, &sa) == PRT_OK);
  CHECK(s.type == d.type);
  CHECK(s.order == d.order);
  CHECK(s.vertices == sa.vertices);  // the texels baked
  CHECK(s.estimated_error == -1.0);
  // Type, units, uv_set and gutter came back too: the same bytes.
  REQUIRE(prt_transport_write_exr(ctx, read, again.c_str()) == PRT_OK);
  CHECK(read_file(again) == read_file(first));
  prt_transport_destroy(read);
  prt_transport_destroy(baked);
}

// A texel EXR written by hand as prt_transport_write_exr lays it out (value(c, k, x, y) per
// texel, coverage 1), for bad files: `edit` changes the header, `names` the transport channels
// (empty: T0.. or R.T0.., G.T0.., B.T0..), `types` a channel's pixel type, `origin` the data
// window's.
struct HandExr {
  int w = 4, h = 3, order = 1, channels = 1;
  std::function<void(Imf::Header&)> edit;
  std::vector<std::string> names;
  bool coverage = true;
  std::vector<std::pair<std::string, Imf::PixelType>> types;
  std::function<float(const std::string&, int, int)> value = [](const std::string& name, int x, int y) {
    return name == "coverage" ? 1.0f : float(0.25 * x - 0.125 * y + 0.01 * double(name.size()));
  };
  int ox = 0, oy = 0;

  void write(const std::string& path) const {
    const int n = prt_sh_count(order);
    Imf::Header header(Imath::Box2i(Imath::V2i(0, 0), Imath::V2i(w - 1, h - 1)),
                       Imath::Box2i(Imath::V2i(ox, oy), Imath::V2i(ox + w - 1, oy + h - 1)));
    header.compression() = Imf::ZIP_COMPRESSION;
    header.insert("prt.order", Imf::IntAttribute(order));
    header.insert("prt.channels", Imf::IntAttribute(channels));
    header.insert("prt.coefficients_per_channel", Imf::IntAttribute(n));
    header.insert("prt.units", Imf::StringAttribute("radiance"));
    header.insert("prt.type", Imf::StringAttribute("shadowed"));
    header.insert("prt.uv_set", Imf::IntAttribute(0));
    header.insert("prt.gutter", Imf::IntAttribute(4));
    if (edit) edit(header);
    std::vector<std::string> all = names;
    static const char* kPrefix[3] = {"R.", "G.", "B."};
    if (all.empty())
      for (int c = 0; c < channels; ++c)
        for (int k = 0; k < n; ++k) all.push_back(std::string(channels == 3 ? kPrefix[c] : "") + "T" + std::to_string(k));
    if (coverage) all.push_back("coverage");
    std::vector<std::vector<float>> px(all.size(), std::vector<float>(size_t(w) * size_t(h)));
    std::vector<std::vector<Imath::half>> halves(all.size());
    Imf::FrameBuffer fb;
    for (size_t j = 0; j < all.size(); ++j) {
      Imf::PixelType type = Imf::FLOAT;
      for (const auto& [name, t] : types)
        if (name == all[j]) type = t;
      header.channels().insert(all[j], Imf::Channel(type));
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) px[j][size_t(y) * size_t(w) + size_t(x)] = value(all[j], x, y);
      if (type == Imf::HALF) {
        halves[j].assign(px[j].begin(), px[j].end());
        fb.insert(all[j], Imf::Slice::Make(Imf::HALF, halves[j].data(), header.dataWindow(), sizeof(Imath::half),
                                           sizeof(Imath::half) * size_t(w)));
      } else {
        fb.insert(all[j], Imf::Slice::Make(Imf::FLOAT, px[j].data(), header.dataWindow(), sizeof(float), sizeof(float) * size_t(w)));
      }
    }
    Imf::OutputFile file(path.c_str(), header);
    file.setFrameBuffer(fb);
    file.writePixels(h);
  }
};

// Header::erase of OpenEXR 3.1 leaks the attribute (LeakSanitizer): a header rebuilt without it.
void erase_attribute(Imf::Header& h, const std::string& name) {
  Imf::Header out(h.displayWindow(), h.dataWindow(), h.pixelAspectRatio(), h.screenWindowCenter(),
                  h.screenWindowWidth(), h.lineOrder(), h.compression());
  for (auto it = h.begin(); it != h.end(); ++it)
    if (name != it.name()) out.insert(it.name(), it.attribute());
  h = out;
}

}  // namespace

TEST_CASE("prt_transport_read_exr: what prt_transport_write_exr writes reads back bit for bit", "[texels][formats]") {
  TempDir dir("texel_exr_round_trip");
  Context ctx;
  FloorScene fs(ctx, 6);
  SECTION("one channel, shadowed, the default gutter") {
    prt_bake_desc d = {sizeof d};
    d.order = 2, d.type = PRT_TRANSPORT_SHADOWED, d.samples = 32;
    prt_texel_desc td = {sizeof td};
    td.width = 12, td.height = 10;
    round_trip(dir.path, ctx, fs.scene, d, td, 1);
  }
  SECTION("three channels, order 1, no gutter") {
    prt_bake_desc d = {sizeof d};
    d.order = 1, d.type = PRT_TRANSPORT_SHADOWED, d.samples = 16;
    d.albedo[0] = 0.5f, d.albedo[1] = 0.25f, d.albedo[2] = 1.0f;
    prt_texel_desc td = {sizeof td};
    td.width = 7, td.height = 9, td.gutter = PRT_GUTTER_NONE;
    round_trip(dir.path, ctx, fs.scene, d, td, 3);
  }
  SECTION("geometric units, unshadowed") {
    prt_bake_desc d = {sizeof d};
    d.order = 3, d.type = PRT_TRANSPORT_UNSHADOWED, d.units = PRT_UNITS_GEOMETRIC;
    prt_texel_desc td = {sizeof td};
    td.width = 8, td.height = 8, td.gutter = 2;
    round_trip(dir.path, ctx, fs.scene, d, td, 1);
  }
}

TEST_CASE("prt_transport_read_exr: a data window off the origin reads as the atlas, row 0 its top", "[texels][formats]") {
  TempDir dir("texel_exr_window");
  HandExr e;
  e.w = 5, e.h = 2, e.ox = 7, e.oy = -3, e.channels = 3;
  e.write(dir.file("w.exr"));
  prt_transport* t = nullptr;
  REQUIRE(prt_transport_read_exr(nullptr, dir.file("w.exr").c_str(), &t) == PRT_OK);
  const prt_transport_info i = info_of(t);
  REQUIRE(i.texel_width == 5);
  REQUIRE(i.texel_height == 2);
  REQUIRE(i.channels == 3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 5; ++x) {
      const size_t texel = size_t(y) * 5 + size_t(x);
      CHECK(i.data[texel * 12 + 4 + 3] == e.value("G.T3", x, y));
      CHECK(i.coverage[texel] == 1.0f);
    }
  prt_transport_destroy(t);
}

TEST_CASE("prt_transport_read_exr: malformed files are PRT_ERROR_BAD_INPUT naming the file and the field",
          "[texels][formats]") {
  TempDir dir("texel_exr_bad");
  Context ctx;
  struct Case {
    std::string file;
    HandExr exr;
    std::vector<std::string> expect;  // parts of the message, besides the file
  };
  auto with = [](std::function<void(HandExr&)> f) {
    HandExr e;
    f(e);
    return e;
  };
  auto header = [&](std::function<void(Imf::Header&)> f) { return with([f](HandExr& e) { e.edit = f; }); };
  std::vector<std::string> ten;
  for (int k = 0; k < 5; ++k) ten.push_back("T" + std::to_string(k));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Case> cases = {
      {"no_order.exr", header([](Imf::Header& h) { erase_attribute(h, "prt.order"); }), {"no prt.order"}},
      {"order_string.exr", header([](Imf::Header& h) { erase_attribute(h, "prt.order"), h.insert("prt.order", Imf::StringAttribute("1")); }),
       {"prt.order", "string"}},
      {"order_65.exr", header([](Imf::Header& h) { h.insert("prt.order", Imf::IntAttribute(65)); }), {"prt.order 65"}},
      {"channels_2.exr", header([](Imf::Header& h) { h.insert("prt.channels", Imf::IntAttribute(2)); }), {"prt.channels 2"}},
      {"channels_3.exr", header([](Imf::Header& h) { h.insert("prt.channels", Imf::IntAttribute(3)); }), {"R.T0", "prt.channels 3"}},
      {"k5.exr", header([](Imf::Header& h) { h.insert("prt.coefficients_per_channel", Imf::IntAttribute(5)); }),
       {"prt.coefficients_per_channel 5", "(prt.order + 1)^2 = 4"}},
      {"no_cpc.exr", header([](Imf::Header& h) { erase_attribute(h, "prt.coefficients_per_channel"); }),
       {"no prt.coefficients_per_channel"}},
      {"units.exr", header([](Imf::Header& h) { h.insert("prt.units", Imf::StringAttribute("lux")); }), {"prt.units \"lux\""}},
      {"units_int.exr", header([](Imf::Header& h) { erase_attribute(h, "prt.units"), h.insert("prt.units", Imf::IntAttribute(0)); }),
       {"prt.units", "int"}},
      {"no_type.exr", header([](Imf::Header& h) { erase_attribute(h, "prt.type"); }), {"no prt.type"}},
      {"type.exr", header([](Imf::Header& h) { h.insert("prt.type", Imf::StringAttribute("ambient")); }), {"prt.type \"ambient\""}},
      {"uv_set.exr", header([](Imf::Header& h) { h.insert("prt.uv_set", Imf::IntAttribute(2)); }), {"prt.uv_set 2"}},
      {"no_uv_set.exr", header([](Imf::Header& h) { erase_attribute(h, "prt.uv_set"); }), {"no prt.uv_set"}},
      {"gutter.exr", header([](Imf::Header& h) { h.insert("prt.gutter", Imf::IntAttribute(65)); }), {"prt.gutter 65"}},
      {"gutter_neg.exr", header([](Imf::Header& h) { h.insert("prt.gutter", Imf::IntAttribute(-1)); }), {"prt.gutter -1"}},
      {"no_gutter.exr", header([](Imf::Header& h) { erase_attribute(h, "prt.gutter"); }), {"no prt.gutter"}},
      {"extra_t.exr", with([&](HandExr& e) { e.names = ten; }), {"5 transport channels", "4"}},
      {"missing_t.exr", with([](HandExr& e) { e.names = {"T0", "T1", "T3"}; }), {"no channel T2"}},
      {"foreign.exr", with([](HandExr& e) { e.names = {"T0", "T1", "T2", "T3", "Z"}; }), {"channel Z"}},
      {"no_coverage.exr", with([](HandExr& e) { e.coverage = false; }), {"no channel coverage"}},
      {"half_t.exr", with([](HandExr& e) { e.types = {{"T2", Imf::HALF}}; }), {"channel T2", "FLOAT"}},
      {"half_coverage.exr", with([](HandExr& e) { e.types = {{"coverage", Imf::HALF}}; }), {"channel coverage", "FLOAT"}},
      {"coverage_value.exr", with([](HandExr& e) {
         e.value = [](const std::string& n, int x, int y) { return n == "coverage" ? (x == 1 && y == 2 ? 0.25f : 1.0f) : 0.0f; };
       }),
       {"coverage at texel (1, 2)", "0.25"}},
      {"nan.exr", with([nan](HandExr& e) {
         e.value = [nan](const std::string& n, int x, int y) { return n == "T3" && x == 3 && y == 0 ? nan : n == "coverage" ? 1.0f : 0.5f; };
       }),
       {"channel T3 is not finite at texel (3, 0)"}},
      {"wide.exr", with([](HandExr& e) { e.w = 16385, e.h = 1; }), {"data window 16385 x 1", "16384"}},
  };
  for (const Case& c : cases) {
    const std::string path = dir.file(c.file);
    c.exr.write(path);
    prt_transport* t = nullptr;
    CHECK(prt_transport_read_exr(ctx, path.c_str(), &t) == PRT_ERROR_BAD_INPUT);
    CHECK(t == nullptr);
    const std::string msg = prt_last_error(ctx);
    INFO(msg);
    CHECK(msg.find(path + ": ") == 0);
    for (const std::string& e : c.expect) CHECK(msg.find(e) != std::string::npos);
  }

  // Not OpenEXR, and cut short.
  HandExr good;
  good.w = 64, good.h = 64;
  good.write(dir.file("good.exr"));
  prt_transport* t = nullptr;
  REQUIRE(prt_transport_read_exr(ctx, dir.file("good.exr").c_str(), &t) == PRT_OK);
  prt_transport_destroy(t);
  const std::string bytes = read_file(dir.file("good.exr"));
  write_file(dir.file("cut.exr"), bytes.substr(0, bytes.size() / 2));
  write_file(dir.file("text.exr"), "not an OpenEXR file\n");
  write_file(dir.file("empty.exr"), "");
  for (const char* f : {"cut.exr", "text.exr", "empty.exr"}) {
    t = nullptr;
    CHECK(prt_transport_read_exr(ctx, dir.file(f).c_str(), &t) == PRT_ERROR_BAD_INPUT);
    CHECK(t == nullptr);
    const std::string msg = prt_last_error(ctx);
    INFO(msg);
    CHECK(msg.find(dir.file(f) + ": ") == 0);
  }

  // A header attribute declaring more bytes than the file has (or fewer than none): refused by
  // OpenEXRCore before Imf allocates it. The fuzz finding (fuzz/RESULTS.md, 11): prt.type's
  // string declared 2,003,788,810 bytes in a 615-byte file, a 2 GB allocation in Imf 3.1.
  {
    const std::string key = std::string("prt.type") + '\0' + "string" + '\0';
    const size_t at = bytes.find(key);
    REQUIRE(at != std::string::npos);
    for (const int32_t declared : {1000000000, -5}) {
      std::string patched = bytes;
      std::memcpy(&patched[at + key.size()], &declared, 4);  // little-endian, as EXR's
      write_file(dir.file("size.exr"), patched);
      t = nullptr;
      CHECK(prt_transport_read_exr(ctx, dir.file("size.exr").c_str(), &t) == PRT_ERROR_BAD_INPUT);
      CHECK(t == nullptr);
      const std::string msg = prt_last_error(ctx);
      INFO(msg);
      CHECK(msg == dir.file("size.exr") + ": corrupt OpenEXR header: Attribute 'prt.type', type 'string': Invalid " +
                       (declared < 0 ? "negative " : "") + "size " + std::to_string(declared));
    }
    // A value whose type's size is not the size declared: Imf would read the type's 12 bytes and
    // lose step with every size after it (OpenEXRCore names this one; the chlist finding below
    // is one that only prt's walk of the headers as Imf reads them catches).
    {
      const std::string v2f = std::string("screenWindowCenter") + '\0' + "v2f" + '\0';
      const size_t swc = bytes.find(v2f);
      REQUIRE(swc != std::string::npos);
      std::string patched = bytes;
      patched[swc + v2f.size() - 3] = '3';  // v3f, still declaring 8 bytes
      write_file(dir.file("v3f.exr"), patched);
      t = nullptr;
      CHECK(prt_transport_read_exr(ctx, dir.file("v3f.exr").c_str(), &t) == PRT_ERROR_BAD_INPUT);
      CHECK(std::string(prt_last_error(ctx)) ==
            dir.file("v3f.exr") + ": corrupt OpenEXR header: Required attribute 'screenWindowCenter': Invalid type 'v3f'");
    }
    // The fuzz findings themselves (as texel transports; MANIFEST.tsv has them as environments).
    const std::pair<const char*, const char*> found[] = {
        {"exr_fuzz_string_size.exr", "Attribute 'prt.type', type 'string': Invalid size 2003788810"},
        {"exr_fuzz_pixel_type.exr", "Invalid pixel type specified (-254) adding channel 'T3' to list"},
        {"exr_fuzz_chlist_past_size.exr", "Out of data parsing 'channels', last channel 'coverage'"},
        {"exr_fuzz_chlist_unterminated.exr", "attribute 'channels' (chlist) runs past its 102 bytes"}};
    for (const auto& [file, why] : found) {
      const std::string fuzz = prt_test::data_path(std::string("malformed/") + file);
      CHECK(prt_transport_read_exr(ctx, fuzz.c_str(), &t) == PRT_ERROR_BAD_INPUT);
      CHECK(std::string(prt_last_error(ctx)) == fuzz + ": corrupt OpenEXR header: " + why);
    }
  }

  // What the call itself refuses, and a file that is not there.
  CHECK(prt_transport_read_exr(ctx, nullptr, &t) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(prt_last_error(ctx)) == "path is NULL");
  CHECK(prt_transport_read_exr(ctx, dir.file("good.exr").c_str(), nullptr) == PRT_ERROR_INVALID_ARGUMENT);
  CHECK(prt_transport_read_exr(ctx, dir.file("missing.exr").c_str(), &t) == PRT_ERROR_IO);
  CHECK(std::string(prt_last_error(ctx)).find(dir.file("missing.exr") + ": cannot open") == 0);
}
