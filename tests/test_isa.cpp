// Hits that do not depend on the CPU's ISA (issue 22 §1). Embree picks its intersectors by ISA
// (SSE4.2, AVX2, AVX-512) and their barycentrics differ in the last bits; the interreflection
// gather interpolates the previous bounce with them, so the bytes of every interreflected bake
// followed the CPU. prt now takes only the triangle from Embree and computes (u, v) itself
// (lib/trace/trace.cpp). These tests trace the same rays under every ISA this CPU has, forced
// with PRT_EMBREE_ISA, and compare the hits bit for bit.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "context/context.hpp"
#include "core/error.hpp"
#include "prt.h"
#include "scene/scene.hpp"
#include "support.hpp"
#include "trace/trace.hpp"

namespace {

// Sets PRT_EMBREE_ISA for this scope (the process's own environment; CTest runs each case in a
// process of its own), restoring what was there.
struct ForcedIsa {
  explicit ForcedIsa(const std::string& isa) {
    if (const char* old = std::getenv("PRT_EMBREE_ISA")) had = true, previous = old;
    setenv("PRT_EMBREE_ISA", isa.c_str(), 1);
  }
  ~ForcedIsa() {
    if (had)
      setenv("PRT_EMBREE_ISA", previous.c_str(), 1);
    else
      unsetenv("PRT_EMBREE_ISA");
  }
  bool had = false;
  std::string previous;
};

// The ISAs of Embree this CPU can run, best last.
std::vector<std::string> available_isas() {
  std::vector<std::string> out;
  for (const char* isa : {"sse4.2", "avx2", "avx512"}) {
    ForcedIsa forced(isa);
    try {
      prt::trace::forced_embree_isa();
      out.push_back(isa);
    } catch (const prt::Error&) {
    }
  }
  return out;
}

struct Loaded {
  explicit Loaded(prt_context* ctx, const std::string& path) {
    REQUIRE(prt_scene_create(ctx, &scene) == PRT_OK);
    INFO(path << ": " << prt_last_error(ctx));
    REQUIRE(prt_scene_load_mesh(scene, path.c_str(), nullptr) == PRT_OK);
    REQUIRE(prt_scene_commit(scene) == PRT_OK);
  }
  ~Loaded() { prt_scene_destroy(scene); }
  prt_scene* scene = nullptr;
};

struct Ray {
  uint32_t vertex;
  float x, y, z;
};

// `per_vertex` directions over each vertex's hemisphere (elevations from grazing to the pole,
// azimuths by the golden angle), as the bake's rays leave it.
std::vector<Ray> rays_of(const prt_scene& s, int per_vertex) {
  std::vector<Ray> rays;
  for (uint32_t i = 0; i < s.vertex_count(); ++i) {
    const double nn[3] = {s.normals[3 * i], s.normals[3 * i + 1], s.normals[3 * i + 2]};
    double t[3] = {0, -nn[2], nn[1]};
    if (std::abs(nn[0]) > 0.5) t[0] = -nn[1], t[1] = nn[0], t[2] = 0;
    const double tl = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    for (double& e : t) e /= tl;
    const double b[3] = {nn[1] * t[2] - nn[2] * t[1], nn[2] * t[0] - nn[0] * t[2], nn[0] * t[1] - nn[1] * t[0]};
    for (int k = 0; k < per_vertex; ++k) {
      const double ct = (k + 0.5) / per_vertex, st = std::sqrt(1 - ct * ct), ph = k * 2.399963229728653;
      double d[3];
      for (int a = 0; a < 3; ++a) d[a] = st * (std::cos(ph) * t[a] + std::sin(ph) * b[a]) + ct * nn[a];
      rays.push_back({i, float(d[0]), float(d[1]), float(d[2])});
    }
  }
  return rays;
}

std::vector<prt::trace::Hit> trace_all(const prt_scene& s, const prt::trace::Scene& bvh, const std::vector<Ray>& rays,
                                       double offset) {
  std::vector<prt::trace::Hit> hits(rays.size());
  prt::trace::Stream stream;
  std::vector<float> x, y, z;
  for (size_t r0 = 0; r0 < rays.size();) {
    const uint32_t v = rays[r0].vertex;
    size_t r1 = r0;
    x.clear(), y.clear(), z.clear();
    for (; r1 < rays.size() && rays[r1].vertex == v; ++r1)
      x.push_back(rays[r1].x), y.push_back(rays[r1].y), z.push_back(rays[r1].z);
    bvh.closest(prt::trace::Origin{&s.positions[3 * v], &s.normals[3 * v], offset}, x.data(), y.data(), z.data(),
                nullptr, r1 - r0, stream, &hits[r0]);
    r0 = r1;
  }
  return hits;
}

}  // namespace

TEST_CASE("PRT_EMBREE_ISA forces an ISA and refuses a name it does not know", "[trace][isa]") {
  {
    ForcedIsa forced("sse4.2");  // every x86-64 CPU prt runs on has it
    CHECK(prt::trace::forced_embree_isa() == "sse4.2");
    prt_test::Context ctx;  // a context (its Embree device) made under the forced ISA
    CHECK(ctx.ctx != nullptr);
  }
  {
    ForcedIsa forced("avx9000");
    try {
      prt::trace::forced_embree_isa();
      FAIL("avx9000 was accepted");
    } catch (const prt::Error& e) {
      CHECK(e.status() == PRT_ERROR_INVALID_ARGUMENT);
      CHECK(std::string(e.what()).find("'avx9000'") != std::string::npos);
    }
    // The context refuses it too, with the variable's name in its message.
    prt_context_desc d = {sizeof d};
    prt_context* ctx = nullptr;
    CHECK(prt_context_create(&d, &ctx) == PRT_ERROR_INVALID_ARGUMENT);
    if (ctx) prt_context_destroy(ctx);
  }
  for (const char* isa : {"avx2", "avx512"}) {
    ForcedIsa forced(isa);
    try {
      const std::string got = prt::trace::forced_embree_isa();
      CHECK(got == isa);
    } catch (const prt::Error& e) {  // this CPU lacks it: a clear refusal naming it
      CHECK(e.status() == PRT_ERROR_UNSUPPORTED);
      CHECK(std::string(e.what()) == std::string("PRT_EMBREE_ISA: this CPU has no ") + isa);
    }
  }
}

TEST_CASE("Closest hits have the same triangle and barycentric bits under every Embree ISA", "[trace][isa]") {
  const std::vector<std::string> isas = available_isas();
  REQUIRE(!isas.empty());
  if (isas.size() < 2) WARN("only " << isas[0] << " on this CPU: nothing to compare");
  prt_test::Context ctx;
  struct Case {
    const char* name;
    std::string path;
  };
  const Case cases[] = {{"cornell", prt_test::data_path("meshes/cornell_box.obj")},
                        {"bunny", prt_test::data_path("meshes/bunny_5k.obj")},
                        {"mary", prt_test::data_path("games202/mary.obj")}};
  for (const Case& c : cases) {
    Loaded loaded(ctx, c.path);
    const prt_scene& s = *loaded.scene;
    const std::vector<Ray> rays = rays_of(s, 64);
    const double offset = 1e-4 * s.diagonal();
    std::vector<std::vector<prt::trace::Hit>> per_isa;
    for (const std::string& isa : isas) {
      ForcedIsa forced(isa);
      prt::trace::Device device(1);
      prt::trace::Scene bvh(device, s.positions, s.triangles, s.mesh_first_triangle, s.mesh_first_vertex);
      per_isa.push_back(trace_all(s, bvh, rays, offset));
    }
    size_t hits = 0;
    for (const auto& h : per_isa[0]) hits += h.triangle != prt::trace::kMissed;
    for (size_t k = 1; k < isas.size(); ++k) {
      size_t other_triangle = 0, other_bits = 0, hit_or_miss = 0;
      for (size_t r = 0; r < rays.size(); ++r) {
        const prt::trace::Hit &a = per_isa[0][r], &b = per_isa[k][r];
        if ((a.triangle == prt::trace::kMissed) != (b.triangle == prt::trace::kMissed)) {
          ++hit_or_miss;
        } else if (a.triangle != b.triangle) {
          ++other_triangle;
          if (std::getenv("PRT_ISA_DEBUG") && other_triangle < 12) {
            const uint32_t* ta = &s.triangles[3 * a.triangle]; const uint32_t* tb = &s.triangles[3 * b.triangle];
            std::printf("%s ray %zu: tri %u (u %.9g v %.9g) vs %u (u %.9g v %.9g); A %u %u %u B %u %u %u\n", c.name, r, a.triangle, a.u, a.v, b.triangle, b.u, b.v, ta[0], ta[1], ta[2], tb[0], tb[1], tb[2]);
            for (const uint32_t* t : {ta, tb}) { for (int q = 0; q < 3; ++q) std::printf("  (%g %g %g)", s.positions[3*t[q]], s.positions[3*t[q]+1], s.positions[3*t[q]+2]); std::printf("\n"); }
          }
        } else if (a.triangle != prt::trace::kMissed &&
                   (std::memcmp(&a.u, &b.u, sizeof(float)) != 0 || std::memcmp(&a.v, &b.v, sizeof(float)) != 0)) {
          ++other_bits;
        }
      }
      // docs/reliability.md quotes these counts.
      WARN(c.name << ": " << rays.size() << " rays, " << hits << " hits; " << isas[0] << " against " << isas[k]
                  << ": " << other_triangle << " on another triangle, " << hit_or_miss << " hit against miss, "
                  << other_bits << " with other barycentric bits");
      // The same triangle and the same bits: where Embree's ISAs break a tie at an edge or a
      // vertex differently (Cornell's corner vertices: 321 of 3,738 hits; Mary's mirror plane:
      // 40 of 256,529), the hit goes to that edge's or vertex's canonical triangle with weights
      // from the ray and the edge alone; elsewhere (u, v) depend on the ray and the triangle.
      CHECK(other_triangle == 0);
      CHECK(other_bits == 0);
      CHECK(hit_or_miss == 0);
    }
  }
}

TEST_CASE("prt's barycentrics place the hit on the triangle, inside it", "[trace]") {
  prt_test::Context ctx;
  Loaded loaded(ctx, prt_test::data_path("meshes/cornell_box.obj"));
  const prt_scene& s = *loaded.scene;
  const std::vector<Ray> rays = rays_of(s, 16);
  const double offset = 1e-4 * s.diagonal();
  const std::vector<prt::trace::Hit> hits = trace_all(s, *s.bvh, rays, offset);
  size_t checked = 0;
  for (size_t r = 0; r < rays.size(); ++r) {
    const prt::trace::Hit& h = hits[r];
    if (h.triangle == prt::trace::kMissed) continue;
    CHECK(h.u >= 0.0f);
    CHECK(h.v >= 0.0f);
    CHECK(double(h.u) + double(h.v) <= 1.0 + 1e-7);  // float rounding of weights summing to 1
    // The interpolated point lies on the ray: its distance from the ray's line is a rounding
    // of the scene's size (float positions, 2^-24 relative), not a sizeable error.
    const uint32_t* t = &s.triangles[3 * h.triangle];
    double p[3], o[3], d[3] = {rays[r].x, rays[r].y, rays[r].z};
    const uint32_t v = rays[r].vertex;
    for (int a = 0; a < 3; ++a) {
      p[a] = (1.0 - h.u - h.v) * s.positions[3 * t[0] + a] + h.u * s.positions[3 * t[1] + a] +
             h.v * s.positions[3 * t[2] + a];
      o[a] = double(float(s.positions[3 * v + a] + offset * s.normals[3 * v + a]));
    }
    const double dl = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double w[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
    const double along = (w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / dl;
    const double off2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2] - along * along;
    CHECK(std::sqrt(std::max(off2, 0.0)) <= 1e-5 * s.diagonal());
    ++checked;
  }
  CHECK(checked > rays.size() / 2);  // a closed box: most rays hit
}
