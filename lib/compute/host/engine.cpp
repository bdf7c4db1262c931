#include "compute/host/engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <thread>
#include <vector>

#include "core/checked.hpp"
#include "core/error.hpp"
#include "core/math.hpp"
#include "prt_version.h"
#include "sh/sh.hpp"
#include "core/pmath.hpp"

namespace prt::compute {

namespace host {

namespace {

constexpr double kSqrt2 = 1.41421356237309504880;

// EMIT(k, Y_k) for every coefficient of `order` at the unit direction (x, y, z): the recurrence
// of kernels/sh.cl (PRT_SH_FOR_EACH) on the table sh_recurrence(order), in the same order.
template <typename Emit>
inline void for_each_sh(int order, double x, double y, double z, const double* rec, Emit&& emit) {
  double qmm = rec[0];
  double re = 1, im = 0;
  for (int m = 0; m <= order; ++m) {
    if (m > 0) {
      qmm *= rec[2 * (m * (m + 1) + m)];
      const double r = re * x - im * y;
      im = re * y + im * x;
      re = r;
    }
    const double cm = m == 0 ? 1.0 : kSqrt2 * re;
    const double sm = kSqrt2 * im;
    double q2 = 0, q1 = 0;
    for (int l = m; l <= order; ++l) {
      const int k = l * (l + 1) + m;
      double q;
      if (l == m) q = qmm;
      else if (l == m + 1) q = rec[2 * k] * z * qmm;
      else q = rec[2 * k] * (z * q1 - rec[2 * k + 1] * q2);
      q2 = q1;
      q1 = q;
      emit(k, q * cm);
      if (m > 0) emit(l * (l + 1) - m, q * sm);
    }
  }
}

// The kernels' lane sum (prt_sum8 in kernels/sh.cl).
inline double sum8(const double* a, size_t stride) {
  return ((a[0] + a[stride]) + (a[2 * stride] + a[3 * stride])) +
         ((a[4 * stride] + a[5 * stride]) + (a[6 * stride] + a[7 * stride]));
}

// sin(pi x) and cos(pi x), exact at multiples of 1/2 (OpenCL's sinpi and cospi).
inline void sincospi(double x, double* s, double* c) {
  const double n = std::nearbyint(2 * x);
  const double r = x - 0.5 * n;  // |r| <= 1/4
  const double sr = pm::sin(kPi * r), cr = pm::cos(kPi * r);
  switch (static_cast<long long>(n) & 3) {
    case 0: *s = sr, *c = cr; break;
    case 1: *s = cr, *c = -sr; break;
    case 2: *s = -sr, *c = -cr; break;
    default: *s = -cr, *c = sr; break;
  }
}

struct HostResident : Resident {
  std::vector<uint32_t> u32;
  std::vector<float> f32;
  std::vector<GatherHit> hits;  // with u32 the rows' first hits and end their ends
  std::vector<uint32_t> end;
};

class HostEngine final : public Engine {
 public:
  explicit HostEngine(int threads) : info_(describe()) {
    threads_ = threads > 0 ? unsigned(threads) : std::max(1u, std::thread::hardware_concurrency());
  }

  const prt_device_info& info() const override { return info_; }

  std::vector<double> project_cube(const CubeInput& in, int order, bool) const override {
    const size_t coeffs = 3 * size_t(sh_count(order));
    const size_t w = size_t(in.width), face_texels = w * w, total = 6 * face_texels;
    const bool lanes = order <= kMaxLaneOrder;
    return project(total, order, [&](size_t begin, size_t end, std::vector<double>& acc) {
      const std::vector<double> rec = sh_recurrence(order);
      for (size_t t = begin; t < end; ++t) {
        const double r = in.rgb[3 * t], g = in.rgb[3 * t + 1], b = in.rgb[3 * t + 2];
        if (!lanes && r == 0 && g == 0 && b == 0) continue;  // the scalar kernel skips black texels
        const size_t face = t / face_texels, rem = t - face * face_texels;
        const size_t py = rem / w, px = rem - py * w;
        const double u = 2 * (double(px) + 0.5) / double(w) - 1;
        const double v = 2 * (double(py) + 0.5) / double(w) - 1;
        const float* a = in.axes + 9 * face;
        double dx = double(a[0]) * u + double(a[3]) * v + double(a[6]);
        double dy = double(a[1]) * u + double(a[4]) * v + double(a[7]);
        double dz = double(a[2]) * u + double(a[5]) * v + double(a[8]);
        const double inv = 1 / std::sqrt(dx * dx + dy * dy + dz * dz);
        dx *= inv, dy *= inv, dz *= inv;
        const double da = in.solid_angle[rem];
        const double vr = r * da, vg = g * da, vb = b * da;
        double* lane = &acc[(lanes ? (t - begin) % kLanes : 0) * coeffs];
        for_each_sh(order, dx, dy, dz, rec.data(), [&](int k, double y) {
          lane[3 * k] += y * vr;
          lane[3 * k + 1] += y * vg;
          lane[3 * k + 2] += y * vb;
        });
      }
      return lanes;
    });
  }

  std::vector<double> project_latlong(const LatLongInput& in, int order, bool) const override {
    const size_t width = size_t(in.width), total = width * size_t(in.height);
    return project(total, order, [&](size_t begin, size_t end, std::vector<double>& acc) {
      const std::vector<double> rec = sh_recurrence(order);
      for (size_t t = begin; t < end; ++t) {
        const double r = in.rgb[3 * t], g = in.rgb[3 * t + 1], b = in.rgb[3 * t + 2];
        if (r == 0 && g == 0 && b == 0) continue;
        const size_t row = t / width, col = t - row * width;
        const double s2 = 2 * (double(col) + 0.5) / double(width) - 1;
        const double q = (double(row) + 0.5) / double(in.height);
        double cos_elev, sin_elev, sin_phi, cos_phi;
        sincospi(q, &cos_elev, &sin_elev);
        sincospi(s2, &sin_phi, &cos_phi);
        const double dx = cos_elev * cos_phi, dz = cos_elev * sin_phi, dy = sin_elev;
        const double da = in.row_solid_angle[row];
        const double vr = r * da, vg = g * da, vb = b * da;
        for_each_sh(order, dx, dy, dz, rec.data(), [&](int k, double y) {
          acc[3 * k] += y * vr;
          acc[3 * k + 1] += y * vg;
          acc[3 * k + 2] += y * vb;
        });
      }
      return false;
    });
  }

  std::vector<double> transport_sums(const TransportInput& in, int order, bool) const override {
    const size_t coeffs = size_t(sh_count(order));
    const bool lanes = order <= kMaxLaneOrder;
    std::vector<double> out(checked_mul(in.count, coeffs, "transport sums"));
    parallel_for(in.count, [&](size_t first, size_t last) {
      const std::vector<double> rec = sh_recurrence(order);
      std::vector<double> acc((lanes ? kLanes : 1) * coeffs);
      for (size_t v = first; v < last; ++v) {
        std::fill(acc.begin(), acc.end(), 0.0);
        const size_t base = in.offsets[v];
        const int used = in.used[v];
        // The vector kernel reads whole groups of 8, the zero-weight padding included.
        const int n = lanes ? (used + kLanes - 1) / kLanes * kLanes : used;
        for (int s = 0; s < n; ++s) {
          const size_t i = base + size_t(s);
          const double w = in.w[i];
          double* lane = &acc[(lanes ? size_t(s) % kLanes : 0) * coeffs];
          for_each_sh(order, in.x[i], in.y[i], in.z[i], rec.data(), [&](int k, double y) { lane[k] += y * w; });
        }
        for (size_t k = 0; k < coeffs; ++k) out[v * coeffs + k] = lanes ? sum8(&acc[k], coeffs) : acc[k];
      }
    });
    return out;
  }

  std::unique_ptr<Resident> resident(const uint32_t* data, size_t n) const override {
    auto r = std::make_unique<HostResident>();
    r->u32.assign(data, data + n);
    return r;
  }
  std::unique_ptr<Resident> resident(const float* data, size_t n) const override {
    auto r = std::make_unique<HostResident>();
    r->f32.assign(data, data + n);
    return r;
  }

  std::unique_ptr<Resident> resident(size_t rows, size_t hits, const FillHits& fill) const override {
    auto r = std::make_unique<HostResident>();
    r->u32.resize(rows);
    r->end.resize(rows);
    r->hits.resize(hits);
    fill(r->u32.data(), r->end.data(), r->hits.data());
    return r;
  }

  std::unique_ptr<Resident> resident(const GatherInput& in) const override {
    auto r = std::make_unique<HostResident>();
    r->u32.assign(in.offsets, in.offsets + in.count);
    r->end.assign(in.offsets + 1, in.offsets + in.count + 1);
    r->hits.assign(in.hits, in.hits + in.offsets[in.count]);
    return r;
  }

  std::vector<double> gather(const Resident& hits, size_t first, size_t count, const Resident& triangles,
                             const Resident& prev, int row) const override {
    const auto& in = dynamic_cast<const HostResident&>(hits);
    const auto& tri = dynamic_cast<const HostResident&>(triangles).u32;
    const auto& p = dynamic_cast<const HostResident&>(prev).f32;
    const size_t stride = size_t(row);
    std::vector<double> out(checked_mul(count, stride, "interreflection gather"));
    parallel_for(count, [&](size_t lo, size_t hi) {
      for (size_t i = lo; i < hi; ++i) {
        double* acc = &out[i * stride];  // each row's sums, every hit read once, in stored order
        for (uint32_t h = in.u32[first + i]; h < in.end[first + i]; ++h) {
          const GatherHit& x = in.hits[h];
          const double u = x.u, v = x.v, w = x.w;
          const float* t0 = &p[size_t(tri[3 * size_t(x.triangle)]) * stride];
          const float* t1 = &p[size_t(tri[3 * size_t(x.triangle) + 1]) * stride];
          const float* t2 = &p[size_t(tri[3 * size_t(x.triangle) + 2]) * stride];
          for (size_t j = 0; j < stride; ++j) acc[j] += w * ((1 - u - v) * t0[j] + u * t1[j] + v * t2[j]);
        }
      }
    });
    return out;
  }

  std::vector<double> sh_basis(int order, const std::vector<double>& dirs, bool) const override {
    const size_t coeffs = size_t(sh_count(order)), n = dirs.size() / 3;
    const std::vector<double> rec = sh_recurrence(order);
    std::vector<double> out(n * coeffs);
    for (size_t i = 0; i < n; ++i)
      for_each_sh(order, dirs[3 * i], dirs[3 * i + 1], dirs[3 * i + 2], rec.data(),
                  [&](int k, double y) { out[i * coeffs + size_t(k)] = y; });
    return out;
  }

 private:
  prt_device_info info_;
  unsigned threads_ = 1;

  // f(first, last) over fixed contiguous ranges of [0, n) on the engine's threads; each range
  // writes only its own slots, so the result does not depend on the thread count.
  template <typename F>
  void parallel_for(size_t n, F&& f) const {
    const size_t threads = std::min<size_t>(threads_, std::max<size_t>(1, n / 64));
    if (threads <= 1) return f(0, n);
    const size_t step = (n + threads - 1) / threads;
    std::vector<std::thread> pool;
    std::vector<std::exception_ptr> errors(threads);
    for (size_t i = 0; i < threads && i * step < n; ++i)
      pool.emplace_back([&, i] {
        try {
          f(i * step, std::min(n, (i + 1) * step));
        } catch (...) {
          errors[i] = std::current_exception();
        }
      });
    for (auto& t : pool) t.join();
    for (auto& e : errors)
      if (e) std::rethrow_exception(e);
  }

  // The two-level reduction of a projection: item(begin, end, acc) sums its texels into
  // acc (8 lanes of 3 * coeffs, or one) and returns whether it used the lanes; the items'
  // sums are added in item order.
  template <typename Item>
  std::vector<double> project(size_t texels, int order, Item&& item) const {
    const size_t coeffs = 3 * size_t(sh_count(order));
    const Split split = projection_split(texels, order, true);
    std::vector<double> partial(checked_mul(split.items, coeffs, "partial sums"));
    parallel_for(split.items, [&](size_t first, size_t last) {
      std::vector<double> acc(kLanes * coeffs);
      for (size_t i = first; i < last; ++i) {
        std::fill(acc.begin(), acc.end(), 0.0);
        const size_t begin = i * split.per_item, end = std::min(begin + split.per_item, texels);
        const bool lanes = item(begin, end, acc);
        for (size_t c = 0; c < coeffs; ++c) partial[i * coeffs + c] = lanes ? sum8(&acc[c], coeffs) : acc[c];
      }
    });
    std::vector<double> out(coeffs, 0.0);
    for (size_t i = 0; i < split.items; ++i)
      for (size_t c = 0; c < coeffs; ++c) out[c] += partial[i * coeffs + c];
    return out;
  }
};

class HostBackend final : public Backend {
 public:
  HostBackend() : info_(describe()) {}
  const prt_device_info& info() const override { return info_; }
  std::unique_ptr<Engine> make(int threads) const override { return std::make_unique<HostEngine>(threads); }

 private:
  prt_device_info info_;
};

}  // namespace

prt_device_info describe() {
  prt_device_info info{};
  info.size = sizeof info;
  info.platform_index = -1;
  info.device_index = -1;
  info.is_cpu = 1;
  info.has_fp64 = 1;
  info.compute_units = int(std::max(1u, std::thread::hardware_concurrency()));
  std::snprintf(info.platform_name, sizeof info.platform_name, "prt");
  std::snprintf(info.device_name, sizeof info.device_name, "host reference engine");
  std::snprintf(info.device_version, sizeof info.device_version, "prt %d.%d.%d (C++, double)",
                PRT_VERSION_MAJOR, PRT_VERSION_MINOR, PRT_VERSION_PATCH);
  return info;
}

std::unique_ptr<Backend> backend() { return std::make_unique<HostBackend>(); }

}  // namespace host

std::unique_ptr<Engine> make_host_engine(int threads) { return host::backend()->make(threads); }

}  // namespace prt::compute
