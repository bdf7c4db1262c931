#include "compute/opencl/engine.hpp"

#include <algorithm>
#include <mutex>

#include "compute/opencl/runtime.hpp"
#include "core/checked.hpp"
#include "core/error.hpp"
#include "sh/sh.hpp"

namespace prt::compute::opencl {

namespace {

// The one decoder of the kernels' sums (acc_t, kernels/common.cl): `rows` rows of `width`
// sums. On fp64 devices doubles, [row][j]; without fp64 compensated floats, [row][slot][j] with
// slot 0 the sum and slot 1 its compensation: the value is sum - compensation, in double.
std::vector<double> read_sums(const cl::Runtime& rt, const cl::Mem& mem, size_t rows, size_t width) {
  std::vector<double> out(checked_mul(rows, width, "device sums"));
  if (rt.has_fp64()) {
    rt.read(mem, out.size() * sizeof(double), out.data());
    return out;
  }
  std::vector<float> host(checked_mul(out.size(), 2, "device sums"));
  rt.read(mem, host.size() * sizeof(float), host.data());
  for (size_t r = 0; r < rows; ++r)
    for (size_t j = 0; j < width; ++j)
      out[r * width + j] = double(host[r * 2 * width + j]) - double(host[r * 2 * width + width + j]);
  return out;
}

// Bytes of `rows` rows of `width` sums in the device's acc_t layout.
size_t sum_bytes(const cl::Runtime& rt, size_t rows, size_t width, const char* what) {
  const size_t per = rt.has_fp64() ? sizeof(double) : 2 * sizeof(float);
  return checked_mul(rows, checked_mul(width, per, what), what);
}

// A table of doubles in the kernel's REAL (rounding solid angles to float would cap a double
// projection at 2^-24 relative).
cl::Mem real_buffer(const cl::Runtime& rt, const double* data, size_t n, bool dbl) {
  if (dbl) return rt.buffer(CL_MEM_READ_ONLY, n * sizeof(double), data);
  const std::vector<float> f(data, data + n);
  return rt.buffer(CL_MEM_READ_ONLY, f.size() * sizeof(float), f.data());
}

cl::Mem recurrence_buffer(const cl::Runtime& rt, int order, bool dbl) {
  const std::vector<double> rec = sh_recurrence(order);
  return real_buffer(rt, rec.data(), rec.size(), dbl);
}

std::string variant(const char* base, bool dbl) { return std::string(base) + (dbl ? "_d" : "_f"); }

// On CPUs a work-group of one work-item: the kernels vectorise across texels or samples
// themselves, and larger groups would multiply the private sums on the worker threads' stacks.
size_t local_size(const cl::Runtime& rt) { return rt.is_cpu() ? 1 : 0; }

struct ClResident : Resident {
  cl::Mem mem;
};

// A gather's hits on the device: the rows' offsets and the 16-byte hits.
struct ClHits : Resident {
  cl::Mem begin, end, hits;  // per row its hits [begin, end); the hits
  size_t count = 0;
};

class ClEngine final : public Engine {
 public:
  ClEngine(const cl::DeviceRef& device, const prt_device_info& info, bool use_fp64)
      : rt_(device, use_fp64), info_(info) {
    info_.has_fp64 = rt_.has_fp64() ? 1 : 0;
  }

  const prt_device_info& info() const override { return info_; }

  std::vector<double> project_cube(const CubeInput& in, int order, bool dbl) const override {
    const size_t texels = checked_mul(checked_mul(size_t(in.width), size_t(in.width), "cube face"), 6, "cube map");
    cl::Mem rgb = rt_.buffer(CL_MEM_READ_ONLY, checked_mul(texels, 3 * sizeof(float), "cube map"), in.rgb);
    cl::Mem sa = real_buffer(rt_, in.solid_angle, size_t(in.width) * size_t(in.width), dbl);
    cl::Mem axes = rt_.buffer(CL_MEM_READ_ONLY, 54 * sizeof(float), in.axes);
    cl::Kernel k = rt_.kernel(variant("project_cube", dbl).c_str(), order);
    cl::set_arg(k, 0, rgb);
    cl::set_arg(k, 1, sa);
    cl::set_arg(k, 2, axes);
    cl::set_arg(k, 3, cl_int(in.width));
    return reduce(k, texels, order, dbl);
  }

  std::vector<double> project_latlong(const LatLongInput& in, int order, bool dbl) const override {
    const size_t texels = checked_mul(size_t(in.width), size_t(in.height), "lat-long image");
    cl::Mem rgb = rt_.buffer(CL_MEM_READ_ONLY, checked_mul(texels, 3 * sizeof(float), "lat-long image"), in.rgb);
    cl::Mem sa = real_buffer(rt_, in.row_solid_angle, size_t(in.height), dbl);
    cl::Kernel k = rt_.kernel(variant("project_latlong", dbl).c_str(), order);
    cl::set_arg(k, 0, rgb);
    cl::set_arg(k, 1, sa);
    cl::set_arg(k, 2, cl_int(in.width));
    cl::set_arg(k, 3, cl_int(in.height));
    return reduce(k, texels, order, dbl);
  }

  std::vector<double> transport_sums(const TransportInput& in, int order, bool dbl) const override {
    const size_t coeffs = size_t(sh_count(order));
    const size_t total = in.offsets[in.count];
    std::lock_guard<std::mutex> lock(reused_mutex_);
    const cl::Mem& bx = reuse(reused_[0], CL_MEM_READ_ONLY, total * sizeof(float), in.x);
    const cl::Mem& by = reuse(reused_[1], CL_MEM_READ_ONLY, total * sizeof(float), in.y);
    const cl::Mem& bz = reuse(reused_[2], CL_MEM_READ_ONLY, total * sizeof(float), in.z);
    const cl::Mem& bw = reuse(reused_[3], CL_MEM_READ_ONLY, total * sizeof(float), in.w);
    const cl::Mem& bu = reuse(reused_[4], CL_MEM_READ_ONLY, in.count * sizeof(int), in.used);
    const cl::Mem& bo = reuse(reused_[5], CL_MEM_READ_ONLY, (in.count + 1) * sizeof(uint32_t), in.offsets);
    cl::Mem rec = recurrence_buffer(rt_, order, dbl);
    const cl::Mem& sums = reuse(reused_[6], CL_MEM_WRITE_ONLY, sum_bytes(rt_, in.count, coeffs, "transport sums"), nullptr);
    cl::Kernel k = rt_.kernel(variant("transport_sum", dbl).c_str(), order);
    cl::set_arg(k, 0, bx);
    cl::set_arg(k, 1, by);
    cl::set_arg(k, 2, bz);
    cl::set_arg(k, 3, bw);
    cl::set_arg(k, 4, bu);
    cl::set_arg(k, 5, bo);
    cl::set_arg(k, 6, cl_int(order));
    cl::set_arg(k, 7, rec);
    cl::set_arg(k, 8, sums);
    rt_.run(k, in.count, local_size(rt_));
    return read_sums(rt_, sums, in.count, coeffs);
  }

  std::unique_ptr<Resident> resident(const uint32_t* data, size_t n) const override {
    auto r = std::make_unique<ClResident>();
    r->mem = rt_.buffer(CL_MEM_READ_ONLY, n * sizeof(uint32_t), n ? data : nullptr);
    return r;
  }
  std::unique_ptr<Resident> resident(const float* data, size_t n) const override {
    auto r = std::make_unique<ClResident>();
    r->mem = rt_.buffer(CL_MEM_READ_ONLY, n * sizeof(float), n ? data : nullptr);
    return r;
  }

  std::unique_ptr<Resident> resident(size_t rows, size_t hits, const FillHits& fill) const override {
    auto r = std::make_unique<ClHits>();
    const size_t row_bytes = std::max<size_t>(1, rows) * sizeof(uint32_t);
    const size_t hit_bytes = std::max<size_t>(1, hits) * sizeof(GatherHit);
    r->begin = rt_.buffer(CL_MEM_READ_ONLY | CL_MEM_ALLOC_HOST_PTR, row_bytes, nullptr);
    r->end = rt_.buffer(CL_MEM_READ_ONLY | CL_MEM_ALLOC_HOST_PTR, row_bytes, nullptr);
    r->hits = rt_.buffer(CL_MEM_READ_ONLY | CL_MEM_ALLOC_HOST_PTR, hit_bytes, nullptr);
    r->count = rows;
    void* b = rt_.map_write(r->begin, row_bytes);
    void* e = rt_.map_write(r->end, row_bytes);
    void* h = rt_.map_write(r->hits, hit_bytes);
    auto unmap = [&] {
      rt_.unmap(r->hits, h);
      rt_.unmap(r->end, e);
      rt_.unmap(r->begin, b);
    };
    try {
      fill(static_cast<uint32_t*>(b), static_cast<uint32_t*>(e), static_cast<GatherHit*>(h));
    } catch (...) {
      unmap();
      throw;
    }
    unmap();
    return r;
  }

  std::unique_ptr<Resident> resident(const GatherInput& in) const override {
    auto r = std::make_unique<ClHits>();
    const size_t n = in.offsets[in.count];
    r->begin = rt_.buffer(CL_MEM_READ_ONLY, std::max<size_t>(1, in.count) * sizeof(uint32_t), in.count ? in.offsets : nullptr);
    r->end = rt_.buffer(CL_MEM_READ_ONLY, std::max<size_t>(1, in.count) * sizeof(uint32_t), in.count ? in.offsets + 1 : nullptr);
    r->hits = rt_.buffer(CL_MEM_READ_ONLY, std::max<size_t>(1, n) * sizeof(GatherHit), n ? in.hits : nullptr);
    r->count = in.count;
    return r;
  }

  std::vector<double> gather(const Resident& hits, size_t first, size_t count, const Resident& triangles,
                             const Resident& prev, int row) const override {
    const auto& h = dynamic_cast<const ClHits&>(hits);
    if (count == 0) return {};
    cl::Mem out = rt_.buffer(CL_MEM_WRITE_ONLY, sum_bytes(rt_, count, size_t(row), "interreflection gather"));
    cl::Kernel k = rt_.kernel("interreflect_gather");
    cl::set_arg(k, 0, h.begin);
    cl::set_arg(k, 1, h.end);
    cl::set_arg(k, 2, cl_ulong(first));
    cl::set_arg(k, 3, h.hits);
    cl::set_arg(k, 4, dynamic_cast<const ClResident&>(triangles).mem);
    cl::set_arg(k, 5, dynamic_cast<const ClResident&>(prev).mem);
    cl::set_arg(k, 6, cl_int(row));
    cl::set_arg(k, 7, out);
    rt_.run(k, count, local_size(rt_));
    return read_sums(rt_, out, count, size_t(row));
  }

  std::vector<double> sh_basis(int order, const std::vector<double>& dirs, bool dbl) const override {
    const size_t n = dirs.size() / 3, coeffs = size_t(sh_count(order));
    cl::Mem d = real_buffer(rt_, dirs.data(), dirs.size(), dbl);
    cl::Mem rec = recurrence_buffer(rt_, order, dbl);
    cl::Mem out = rt_.buffer(CL_MEM_WRITE_ONLY, sum_bytes(rt_, n, 3 * coeffs, "basis"));
    cl::Kernel k = rt_.kernel(variant("sh_eval", dbl).c_str());
    cl::set_arg(k, 0, cl_int(order));
    cl::set_arg(k, 1, d);
    cl::set_arg(k, 2, rec);
    cl::set_arg(k, 3, out);
    rt_.run(k, n);
    const std::vector<double> rgb = read_sums(rt_, out, n, 3 * coeffs);  // channel R holds Y_k
    std::vector<double> basis(n * coeffs);
    for (size_t i = 0; i < n; ++i)
      for (size_t c = 0; c < coeffs; ++c) basis[i * coeffs + c] = rgb[(i * coeffs + c) * 3];
    return basis;
  }

 private:
  // transport_sums' device buffers, kept from call to call and grown as needed: a bake calls it
  // once per chunk (thousands of times for a large low-sample atlas), and fresh buffers cost
  // their pages afresh each time (a third of a 16-sample texel bake's page faults).
  struct Reused {
    cl::Mem mem;
    size_t bytes = 0;
  };
  const cl::Mem& reuse(Reused& r, cl_mem_flags flags, size_t bytes, const void* host) const {
    if (!r.mem.get() || r.bytes < bytes) {
      r.bytes = std::max<size_t>(bytes, r.bytes + r.bytes / 2);
      r.mem = cl::Mem();  // the old one first: at most one of each held
      r.mem = rt_.buffer(flags, r.bytes);
    }
    if (host && bytes) rt_.write(r.mem, bytes, host);
    return r.mem;
  }
  cl::Runtime rt_;
  prt_device_info info_;
  mutable std::mutex reused_mutex_;  // after rt_: released before its context
  mutable Reused reused_[7];

  // Runs a projection kernel whose arguments 0..3 are set, and adds the work-items' partial
  // sums in double, in item order.
  std::vector<double> reduce(cl::Kernel& k, size_t texels, int order, bool dbl) const {
    const size_t coeffs = 3 * size_t(sh_count(order));
    const Split split = projection_split(texels, order, rt_.has_fp64());
    cl::Mem partial = rt_.buffer(CL_MEM_WRITE_ONLY, sum_bytes(rt_, split.items, coeffs, "partial sums"));
    cl::Mem rec = recurrence_buffer(rt_, order, dbl);
    cl::set_arg(k, 4, cl_int(order));
    cl::set_arg(k, 5, cl_long(split.per_item));
    cl::set_arg(k, 6, rec);
    cl::set_arg(k, 7, partial);
    rt_.run(k, split.items, local_size(rt_));
    const std::vector<double> sums = read_sums(rt_, partial, split.items, coeffs);
    std::vector<double> out(coeffs, 0.0);
    for (size_t i = 0; i < split.items; ++i)
      for (size_t c = 0; c < coeffs; ++c) out[c] += sums[i * coeffs + c];
    return out;
  }
};

class ClBackend final : public Backend {
 public:
  explicit ClBackend(const cl::DeviceRef& device) : device_(device) {
    info_ = prt_device_info{};
    info_.size = sizeof info_;
    cl::describe(device_, &info_);
  }
  const prt_device_info& info() const override { return info_; }
  std::unique_ptr<Engine> make(int) const override { return std::make_unique<ClEngine>(device_, info_, true); }
  std::unique_ptr<Engine> make_without_fp64() const { return std::make_unique<ClEngine>(device_, info_, false); }

 private:
  cl::DeviceRef device_;
  prt_device_info info_;
};

}  // namespace

}  // namespace prt::compute::opencl

namespace prt::compute {

std::unique_ptr<Backend> select_opencl_backend(const std::string& spec, const std::string& source) {
  return std::make_unique<opencl::ClBackend>(cl::select_device(spec, source));
}

std::unique_ptr<Engine> make_opencl_engine_without_fp64() {
  return opencl::ClBackend(cl::select_device("", "device")).make_without_fp64();
}

int opencl_device_count() { return int(cl::list_devices().size()); }

void opencl_device_info(int index, prt_device_info* info) {
  const auto all = cl::list_devices();
  if (index < 0 || size_t(index) >= all.size())
    fail(PRT_ERROR_INVALID_ARGUMENT, "device index " + std::to_string(index) + " is outside [0, " +
                                         std::to_string(all.size()) + ")");
  cl::describe(all[size_t(index)], info);
}

}  // namespace prt::compute
