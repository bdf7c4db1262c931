// The compute engines (lib/compute/engine.hpp): every operation of the OpenCL kernels, float and
// double (and the compensated float sums of a device without fp64), against the host reference
// engine on random but seeded inputs; and the host engine's own promises.
//
// Tolerances. Each sum is compared against its own scale, the sum of the magnitudes of its
// terms (bounded as sum |value| x max |Y_k|, max |Y_lm| <= sqrt((2l+1)/4pi)), so a bound is a
// relative error per term:
//  - float basis: the kernel evaluates Y_k in float. The recurrence multiplies in a few
//    roundings of 6e-8 per band (test_kernel_sh: 3.2e-6 absolute at l = 16, |Y| ~ 1), and the
//    texel direction, solid angle and radiance product add a few more: ~2e-7 (l + 1) per term.
//    Bound: 1e-6 (order + 1), about 5x that.
//  - double basis: the same sums in double in the same order (same items, same 8 lanes); only
//    rsqrt against 1/sqrt, sinpi/cospi against the host's, and contracted multiply-adds differ,
//    ~1e-16 (l + 1) per term. Bound: 1e-13 (order + 1).
//  - gather forms each term w ((1-u-v) T0 + u T1 + v T2) in float (5 roundings, ~3e-7) and sums
//    in double, or compensated float (error ~2 ulp of the sum). Bound: 1e-6.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "compute/engine.hpp"
#include "compute/opencl/engine.hpp"
#include "context/context.hpp"
#include "env/cube.hpp"
#include "prt.h"
#include "sh/sh.hpp"
#include "support.hpp"

namespace {

using prt::compute::Engine;

double ymax(int order) { return std::sqrt((2.0 * order + 1) / (4 * 3.14159265358979323846)); }

// max over i of |a[i] - b[i]| / scale[i].
double worst(const std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& scale) {
  REQUIRE(a.size() == b.size());
  REQUIRE(a.size() == scale.size());
  double w = 0;
  for (size_t i = 0; i < a.size(); ++i) w = std::max(w, std::abs(a[i] - b[i]) / std::max(scale[i], 1e-300));
  return w;
}

double bound(bool dbl, int order) { return (dbl ? 1e-13 : 1e-6) * (order + 1); }

// The OpenCL engines under test: the default device as it is, and (for the compensated float
// sums) the same device built as if it had no fp64.
struct Engines {
  std::unique_ptr<Engine> host = prt::compute::make_host_engine();
  std::unique_ptr<Engine> cl = prt::compute::select_opencl_backend("", "device")->make(0);
  std::unique_ptr<Engine> cl32 = prt::compute::make_opencl_engine_without_fp64();
  // Engine, basis in double, label.
  std::vector<std::tuple<const Engine*, bool, const char*>> cases() const {
    std::vector<std::tuple<const Engine*, bool, const char*>> c = {{cl.get(), false, "float"},
                                                                   {cl32.get(), false, "float, no fp64"}};
    if (cl->has_fp64()) c.emplace_back(cl.get(), true, "double");
    return c;
  }
};

std::vector<float> random_rgb(std::mt19937& rng, size_t texels) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> rgb(3 * texels);
  for (size_t t = 0; t < texels; ++t) {
    const bool black = rng() % 5 == 0;  // black texels: the scalar kernels skip them
    for (int c = 0; c < 3; ++c) rgb[3 * t + c] = black ? 0.0f : u(rng) * (c + 1);
  }
  return rgb;
}

// Per coefficient and channel, sum |L_c| dOmega x max |Y|.
std::vector<double> rgb_scale(const std::vector<float>& rgb, const std::vector<double>& da, int order) {
  double s[3] = {0, 0, 0};
  for (size_t t = 0; t < da.size(); ++t)
    for (int c = 0; c < 3; ++c) s[c] += std::abs(double(rgb[3 * t + c])) * da[t];
  std::vector<double> out(3 * size_t(prt::sh_count(order)));
  for (size_t i = 0; i < out.size(); ++i) out[i] = s[i % 3] * ymax(order);
  return out;
}

}  // namespace

TEST_CASE("OpenCL cube projection matches the host engine", "[engine][opencl]") {
  Engines e;
  std::mt19937 rng(12);
  const int w = 24;
  const std::vector<float> rgb = random_rgb(rng, 6 * size_t(w) * w);
  const std::vector<double> sa = prt::cube_solid_angles(w);
  std::vector<float> axes(54);
  for (int f = 0; f < 6; ++f) {
    const auto a = prt::cube_axes(PRT_LAYOUT_GL, f);
    std::copy(a.begin(), a.end(), axes.begin() + 9 * f);
  }
  std::vector<double> da(6 * sa.size());
  for (size_t t = 0; t < da.size(); ++t) da[t] = sa[t % sa.size()];
  const prt::compute::CubeInput in{rgb.data(), sa.data(), axes.data(), w};
  for (int order : {0, 2, 8, 16, 17}) {  // 17: past the specialised programs, the scalar kernel
    const std::vector<double> ref = e.host->project_cube(in, order, true);
    const std::vector<double> scale = rgb_scale(rgb, da, order);
    for (const auto& [engine, dbl, label] : e.cases()) {
      const double err = worst(engine->project_cube(in, order, dbl), ref, scale);
      INFO("order " << order << ", " << label << ": worst error " << err << " of the scale");
      CHECK(err < bound(dbl, order));
    }
  }
}

TEST_CASE("OpenCL lat-long projection matches the host engine", "[engine][opencl]") {
  Engines e;
  std::mt19937 rng(13);
  const int width = 48, height = 24;
  const std::vector<float> rgb = random_rgb(rng, size_t(width) * height);
  const std::vector<double> rows = prt::latlong_row_solid_angles(width, height);
  std::vector<double> da(size_t(width) * height);
  for (size_t t = 0; t < da.size(); ++t) da[t] = rows[t / width];
  const prt::compute::LatLongInput in{rgb.data(), rows.data(), width, height};
  for (int order : {0, 3, 16, 20}) {
    const std::vector<double> ref = e.host->project_latlong(in, order, true);
    const std::vector<double> scale = rgb_scale(rgb, da, order);
    for (const auto& [engine, dbl, label] : e.cases()) {
      const double err = worst(engine->project_latlong(in, order, dbl), ref, scale);
      INFO("order " << order << ", " << label << ": worst error " << err << " of the scale");
      CHECK(err < bound(dbl, order));
    }
  }
}

TEST_CASE("OpenCL transport sums match the host engine", "[engine][opencl]") {
  Engines e;
  std::mt19937 rng(14);
  std::normal_distribution<float> g;
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const size_t count = 41;
  const int stride = 72;
  std::vector<float> x(count * stride), y(x.size()), z(x.size()), w(x.size());
  std::vector<int> used(count);
  std::vector<double> wsum(count, 0.0);
  for (size_t v = 0; v < count; ++v) {
    used[v] = v == 0 ? 0 : v == 1 ? stride : int(rng() % (stride + 1));  // none, all, any
    for (int s = 0; s < stride; ++s) {
      const size_t i = v * stride + size_t(s);
      if (s < used[v]) {
        float a = g(rng), b = g(rng), c = g(rng);
        const float n = std::sqrt(a * a + b * b + c * c);
        x[i] = a / n, y[i] = b / n, z[i] = c / n, w[i] = u(rng);
        wsum[v] += w[i];
      } else {  // the bake's padding: zero weights toward +z
        x[i] = 0, y[i] = 0, z[i] = 1, w[i] = 0;
      }
    }
  }
  std::vector<uint32_t> offsets(count + 1);
  for (size_t v = 0; v <= count; ++v) offsets[v] = uint32_t(v * stride);
  const prt::compute::TransportInput in{x.data(), y.data(), z.data(), w.data(), used.data(), offsets.data(), count};
  for (int order : {0, 2, 8, 16, 17}) {
    const size_t coeffs = size_t(prt::sh_count(order));
    const std::vector<double> ref = e.host->transport_sums(in, order, true);
    std::vector<double> scale(count * coeffs);
    for (size_t i = 0; i < scale.size(); ++i) scale[i] = wsum[i / coeffs] * ymax(order);
    for (const auto& [engine, dbl, label] : e.cases()) {
      const double err = worst(engine->transport_sums(in, order, dbl), ref, scale);
      INFO("order " << order << ", " << label << ": worst error " << err << " of the scale");
      CHECK(err < bound(dbl, order));
    }
  }
}

TEST_CASE("OpenCL interreflection gather matches the host engine", "[engine][opencl]") {
  Engines e;
  std::mt19937 rng(15);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const size_t vertices = 60, triangles = 80, count = 33;
  // 3 channels x order 2 (one block of the kernel's outputs), and 3 x order 4 (three blocks).
  for (const int row : {27, 75}) {
    std::vector<uint32_t> tri(3 * triangles);
    for (auto& i : tri) i = uint32_t(rng() % vertices);
    std::vector<float> prev(vertices * size_t(row));
    for (auto& p : prev) p = u(rng) - 0.3f;
    std::vector<uint32_t> offsets = {0};
    std::vector<prt::compute::GatherHit> hits;
    std::vector<double> scale;
    for (size_t i = 0; i < count; ++i) {
      const size_t n = i == 0 ? 0 : rng() % 200;
      double s = 0;
      for (size_t h = 0; h < n; ++h) {
        const float a = u(rng), b = u(rng) * (1 - a);
        hits.push_back({uint32_t(rng() % triangles), a, b, u(rng)});
        s += hits.back().w;
      }
      offsets.push_back(uint32_t(hits.size()));
      scale.insert(scale.end(), size_t(row), s * 0.7);  // |T| < 0.7
    }
    const prt::compute::GatherInput in{offsets.data(), hits.data(), count};
    const auto hh = e.host->resident(in);
    const auto ht = e.host->resident(tri.data(), tri.size());
    const auto hp = e.host->resident(prev.data(), prev.size());
    const std::vector<double> ref = e.host->gather(*hh, 0, count, *ht, *hp, row);
    for (const Engine* engine : {e.cl.get(), e.cl32.get()}) {
      const auto h = engine->resident(in);
      const auto t = engine->resident(tri.data(), tri.size());
      const auto p = engine->resident(prev.data(), prev.size());
      const std::vector<double> all = engine->gather(*h, 0, count, *t, *p, row);
      const double err = worst(all, ref, scale);
      INFO("row " << row << ", " << (engine->has_fp64() ? "double sums" : "compensated float sums") << ": worst error "
                  << err);
      CHECK(err < 1e-6);
      // A range of the rows is those rows of the whole gather, bit for bit.
      const std::vector<double> part = engine->gather(*h, 5, 20, *t, *p, row);
      REQUIRE(part.size() == 20 * size_t(row));
      CHECK(std::equal(part.begin(), part.end(), all.begin() + 5 * row));
    }
  }
}

TEST_CASE("OpenCL SH basis matches the host engine", "[engine][opencl]") {
  Engines e;
  std::mt19937 rng(16);
  std::normal_distribution<double> g;
  std::vector<double> dirs = {0, 0, 1, 0, 0, -1, 1, 0, 0};
  for (int i = 0; i < 100; ++i) {
    const double a = g(rng), b = g(rng), c = g(rng), n = std::sqrt(a * a + b * b + c * c);
    dirs.insert(dirs.end(), {a / n, b / n, c / n});
  }
  for (int order : {2, 16, 30}) {
    const std::vector<double> ref = e.host->sh_basis(order, dirs, true);
    const std::vector<double> scale(ref.size(), ymax(order));
    for (const auto& [engine, dbl, label] : e.cases()) {
      const double err = worst(engine->sh_basis(order, dirs, dbl), ref, scale);
      INFO("order " << order << ", " << label << ": worst error " << err);
      CHECK(err < bound(dbl, order));
    }
  }
}

TEST_CASE("The host engine's sums do not depend on its thread count", "[engine]") {
  std::mt19937 rng(17);
  const int width = 64, height = 32;
  const std::vector<float> rgb = random_rgb(rng, size_t(width) * height);
  const std::vector<double> rows = prt::latlong_row_solid_angles(width, height);
  const prt::compute::LatLongInput in{rgb.data(), rows.data(), width, height};
  const auto one = prt::compute::make_host_engine(1), three = prt::compute::make_host_engine(3);
  CHECK(one->project_latlong(in, 4, true) == three->project_latlong(in, 4, true));
  // A constant environment: L_00 = sqrt(4 pi) (the row solid angles are exact; the other
  // coefficients carry the midpoint rule's error, so they are not checked here).
  const std::vector<float> white(3 * size_t(width) * height, 1.0f);
  const std::vector<double> l = one->project_latlong({white.data(), rows.data(), width, height}, 2, true);
  CHECK(l[0] == Approx(std::sqrt(4 * 3.14159265358979323846)).epsilon(1e-12));
}

TEST_CASE("A context on the host engine describes it", "[engine]") {
  prt_context_desc desc = {sizeof desc};
  desc.device = "HOST";
  prt_context* ctx = nullptr;
  REQUIRE(prt_context_create(&desc, &ctx) == PRT_OK);
  prt_device_info info = {sizeof info};
  REQUIRE(prt_context_device(ctx, &info) == PRT_OK);
  CHECK(std::string(info.platform_name) == "prt");
  CHECK(std::string(info.device_name) == "host reference engine");
  CHECK(info.is_cpu == 1);
  CHECK(info.has_fp64 == 1);
  CHECK(info.platform_index == -1);
  CHECK(info.device_index == -1);
  prt_context_destroy(ctx);
}
