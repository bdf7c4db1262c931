// prt.hpp - a header-only C++17 wrapper over prt.h (and prt_homework.h), as oidn.hpp is over
// oidn.h: RAII handles that free what they own (move-only), and exceptions instead of statuses.
//
//   prt::Context ctx;                               // prt_context_create(NULL)
//   prt::Scene scene(ctx);
//   scene.load_mesh("bunny.obj");
//   scene.commit();
//   prt_bake_desc d = {sizeof d};
//   d.order = 2, d.type = PRT_TRANSPORT_SHADOWED;
//   prt::Transport t = scene.bake(d);
//   for (float x : t.data()) ...                    // a prt::View<const float>
//   t.write(ctx, "out.prtt");
//
// Every failed call throws prt::Error, whose status() is the prt_status and what() the
// message prt_last_error gave. The C structs and enums are used as they are (prt_bake_desc,
// prt_project_desc, ...): set `size` and leave the rest zero for defaults. Nothing here is
// compiled into the library: the header works with any libprt of the same major version.
//
// The types live in the inline namespace prt::cpp (spelled prt::Context etc.), so that they
// never collide at link time with the library's own internal names.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "prt.h"
#include "prt_homework.h"

namespace prt {
inline namespace cpp {

// A failed prt call: status() the prt_status, what() the library's message.
class Error : public std::runtime_error {
 public:
  Error(prt_status status, const std::string& message) : std::runtime_error(message), status_(status) {}
  prt_status status() const noexcept { return status_; }
  // The status' name ("PRT_ERROR_IO", ...).
  const char* status_name() const noexcept { return prt_status_string(status_); }

 private:
  prt_status status_;
};

// Throws Error for a failed status with the message of ctx (NULL: the calling thread's).
inline void check(prt_status status, const prt_context* ctx = nullptr) {
  if (status != PRT_OK) throw Error(status, prt_last_error(ctx));
}

// A read-only view of contiguous elements owned by someone else (std::span's subset).
template <typename T>
class View {
 public:
  constexpr View() noexcept = default;
  constexpr View(T* data, size_t size) noexcept : data_(data), size_(size) {}
  constexpr T* data() const noexcept { return data_; }
  constexpr size_t size() const noexcept { return size_; }
  constexpr bool empty() const noexcept { return size_ == 0; }
  constexpr T* begin() const noexcept { return data_; }
  constexpr T* end() const noexcept { return data_ + size_; }
  constexpr T& operator[](size_t i) const noexcept { return data_[i]; }

 private:
  T* data_ = nullptr;
  size_t size_ = 0;
};

namespace detail {
template <typename T, void (*Destroy)(T*)>
struct Deleter {
  void operator()(T* p) const noexcept { Destroy(p); }
};
template <typename T, void (*Destroy)(T*)>
using Owned = std::unique_ptr<T, Deleter<T, Destroy>>;
}  // namespace detail

// prt_context: one per thread (prt.h). Destroyed last, after its scenes.
class Context {
 public:
  // The default device (PRT_DEVICE, else the first CPU device), all host threads.
  Context() : Context(nullptr) {}
  // desc may be NULL for all defaults.
  explicit Context(const prt_context_desc* desc) {
    prt_context* raw = nullptr;
    check(prt_context_create(desc, &raw), nullptr);
    ctx_.reset(raw);
  }
  // A device by name ("cpu", "gpu", "P:D" or part of its name; "" = the default).
  explicit Context(const std::string& device, int threads = 0) {
    prt_context_desc d = {sizeof d};
    d.device = device.empty() ? nullptr : device.c_str();
    d.threads = threads;
    prt_context* raw = nullptr;
    check(prt_context_create(&d, &raw), nullptr);
    ctx_.reset(raw);
  }

  prt_context* get() const noexcept { return ctx_.get(); }
  prt_context* release() noexcept { return ctx_.release(); }
  explicit operator bool() const noexcept { return ctx_ != nullptr; }

  prt_device_info device() const {
    prt_device_info info = {sizeof info};
    check(prt_context_device(get(), &info), get());
    return info;
  }

  // What the last call on this context found suspicious but not wrong (prt_context_warning).
  std::vector<std::string> warnings() const {
    size_t n = 0;
    check(prt_context_warning_count(get(), &n), get());
    std::vector<std::string> out;
    for (size_t i = 0; i < n; ++i) {
      const char* w = nullptr;
      check(prt_context_warning(get(), i, &w), get());
      out.emplace_back(w);
    }
    return out;
  }

  // The kind of each of warnings() (prt_context_warning_kind), in the same order.
  std::vector<prt_warning_kind> warning_kinds() const {
    size_t n = 0;
    check(prt_context_warning_count(get(), &n), get());
    std::vector<prt_warning_kind> out(n, PRT_WARNING_OTHER);
    for (size_t i = 0; i < n; ++i) check(prt_context_warning_kind(get(), i, &out[i]), get());
    return out;
  }

  // prt_env_project_file: 3 (order+1)^2 coefficients rgb[3k + c].
  std::vector<double> project_file(const std::string& path, const prt_project_desc& desc) const {
    std::vector<double> rgb(3 * size_t(prt_sh_count(desc.order)));
    check(prt_env_project_file(get(), path.c_str(), &desc, rgb.data()), get());
    return rgb;
  }

 private:
  detail::Owned<prt_context, prt_context_destroy> ctx_;
};

class Scene;

// prt_transport: plain data once baked.
class Transport {
 public:
  Transport() noexcept = default;
  // Takes ownership of t.
  explicit Transport(prt_transport* t) noexcept : t_(t) {}

  // prt_transport_read: a .prtt file. ctx may be NULL (the thread's message).
  static Transport read(prt_context* ctx, const std::string& path) {
    prt_transport* raw = nullptr;
    check(prt_transport_read(ctx, path.c_str(), &raw), ctx);
    return Transport(raw);
  }
  // prt_transport_read_exr: a texel bake's OpenEXR image. ctx may be NULL.
  static Transport read_exr(prt_context* ctx, const std::string& path) {
    prt_transport* raw = nullptr;
    check(prt_transport_read_exr(ctx, path.c_str(), &raw), ctx);
    return Transport(raw);
  }
  // prt_transport_read_homework: the homework's transport.txt, for `scene`'s vertices.
  static Transport read_homework(prt_context* ctx, const std::string& path, const Scene& scene);

  prt_transport* get() const noexcept { return t_.get(); }
  prt_transport* release() noexcept { return t_.release(); }
  explicit operator bool() const noexcept { return t_ != nullptr; }

  prt_transport_info info() const {
    prt_transport_info info = {sizeof info};
    check(prt_transport_get(get(), &info), nullptr);
    return info;
  }
  int order() const { return info().order; }
  int channels() const { return info().channels; }
  size_t vertex_count() const { return info().vertex_count; }
  // [vertex][channel][k], vertex_count * channels * (order+1)^2 floats owned by the transport.
  View<const float> data() const {
    const prt_transport_info i = info();
    return {i.data, i.vertex_count * size_t(i.channels) * size_t(prt_sh_count(i.order))};
  }

  // The standard error of each value of data(), same layout; empty when not known
  // (has_std_error() false: read from a file without an error map).
  bool has_std_error() const { return info().std_error != nullptr; }
  View<const float> std_error() const {
    const prt_transport_info i = info();
    if (!i.std_error) return {};
    return {i.std_error, i.vertex_count * size_t(i.channels) * size_t(prt_sh_count(i.order))};
  }
  // prt_transport_stats: what the bake did and the error it left.
  prt_bake_stats stats() const {
    prt_bake_stats s = {sizeof s};
    check(prt_transport_stats(get(), &s), nullptr);
    return s;
  }

  // prt_transport_write: the binary .prtt file. ctx may be NULL.
  void write(prt_context* ctx, const std::string& path) const {
    check(prt_transport_write(ctx, get(), path.c_str()), ctx);
  }
  // prt_transport_write_error_map: the .prtt file with its error map (std_error). ctx may be NULL.
  void write_error_map(prt_context* ctx, const std::string& path) const {
    check(prt_transport_write_error_map(ctx, get(), path.c_str()), ctx);
  }
  void write_homework(prt_context* ctx, const Scene& scene, const std::string& path) const;
  Transport apply_albedo(const Scene& scene, const float albedo[3] = nullptr) const;

 private:
  detail::Owned<prt_transport, prt_transport_destroy> t_;
};

// prt_scene, made in a context that must outlive it.
class Scene {
 public:
  explicit Scene(const Context& ctx) : Scene(ctx.get()) {}
  explicit Scene(prt_context* ctx) : ctx_(ctx) {
    prt_scene* raw = nullptr;
    check(prt_scene_create(ctx, &raw), ctx);
    scene_.reset(raw);
  }
  // Takes ownership of scene, made in ctx.
  Scene(prt_context* ctx, prt_scene* scene) noexcept : ctx_(ctx), scene_(scene) {}

  prt_scene* get() const noexcept { return scene_.get(); }
  prt_context* context() const noexcept { return ctx_; }
  prt_scene* release() noexcept { return scene_.release(); }

  // prt_scene_load_mesh; returns the file's first vertex.
  // prt_scene_load_mesh_with: the files the mesh names are read inside asset_root ("" = its folder).
  uint32_t load_mesh(const std::string& path, const std::string& asset_root) {
    prt_mesh_load_desc d = {sizeof d};
    d.asset_root = asset_root.empty() ? nullptr : asset_root.c_str();
    uint32_t first = 0;
    check(prt_scene_load_mesh_with(get(), path.c_str(), &d, &first), ctx_);
    return first;
  }
  uint32_t load_mesh(const std::string& path) {
    uint32_t first = 0;
    check(prt_scene_load_mesh(get(), path.c_str(), &first), ctx_);
    return first;
  }
  uint32_t add_mesh(const prt_mesh_desc& mesh) {
    uint32_t first = 0;
    check(prt_scene_add_mesh(get(), &mesh, &first), ctx_);
    return first;
  }
  void commit() { check(prt_scene_commit(get()), ctx_); }
  size_t vertex_count() const {
    size_t n = 0;
    check(prt_scene_vertex_count(get(), &n), ctx_);
    return n;
  }
  prt_scene_data data() const {
    prt_scene_data d = {sizeof d};
    check(prt_scene_get_data(get(), &d), ctx_);
    return d;
  }
  std::vector<std::string> warnings() const {
    size_t n = 0;
    check(prt_scene_warning_count(get(), &n), ctx_);
    std::vector<std::string> out;
    for (size_t i = 0; i < n; ++i) {
      const char* w = nullptr;
      check(prt_scene_warning(get(), i, &w), ctx_);
      out.emplace_back(w);
    }
    return out;
  }
  // prt_bake on the committed scene.
  Transport bake(const prt_bake_desc& desc) const {
    prt_transport* raw = nullptr;
    check(prt_bake(get(), &desc, &raw), ctx_);
    return Transport(raw);
  }

 private:
  prt_context* ctx_ = nullptr;
  detail::Owned<prt_scene, prt_scene_destroy> scene_;
};

inline Transport Transport::read_homework(prt_context* ctx, const std::string& path, const Scene& scene) {
  prt_transport* raw = nullptr;
  check(prt_transport_read_homework(ctx, path.c_str(), scene.get(), &raw), ctx);
  return Transport(raw);
}

inline void Transport::write_homework(prt_context* ctx, const Scene& scene, const std::string& path) const {
  check(prt_transport_write_homework(ctx, get(), scene.get(), path.c_str()), ctx);
}

inline Transport Transport::apply_albedo(const Scene& scene, const float albedo[3]) const {
  prt_transport* raw = nullptr;
  check(prt_transport_apply_albedo(get(), scene.get(), albedo, &raw), scene.context());
  return Transport(raw);
}

// prt_output_set: files that replace their old versions together. Destroyed uncommitted, it
// removes what it staged.
class OutputSet {
 public:
  // ctx may be NULL (the thread's message).
  OutputSet(prt_context* ctx, const std::string& dir) : ctx_(ctx) {
    prt_output_set* raw = nullptr;
    check(prt_output_set_create(ctx, dir.c_str(), &raw), ctx);
    set_.reset(raw);
  }
  OutputSet(const Context& ctx, const std::string& dir) : OutputSet(ctx.get(), dir) {}

  prt_output_set* get() const noexcept { return set_.get(); }
  // The temporary path to write `name` to.
  std::string stage(const std::string& name) {
    const char* path = nullptr;
    check(prt_output_set_stage(get(), name.c_str(), &path), ctx_);
    return path;
  }
  void commit() { check(prt_output_set_commit(get()), ctx_); }

 private:
  prt_context* ctx_ = nullptr;
  detail::Owned<prt_output_set, prt_output_set_destroy> set_;
};

// The light.txt text of coefficients rgb[3k + c] of `order` (prt_light_format).
inline std::string light_text(const std::vector<double>& rgb, int order) {
  size_t n = 0;
  check(prt_light_format(rgb.data(), order, nullptr, 0, &n), nullptr);
  std::string text(n + 1, '\0');
  check(prt_light_format(rgb.data(), order, &text[0], text.size(), &n), nullptr);
  text.resize(n);
  return text;
}

// A light.txt's coefficients (prt_light_read).
struct Light {
  std::vector<double> rgb;  // rgb[3k + c]
  int order = 0;
};
inline Light light_read(prt_context* ctx, const std::string& path) {
  Light l;
  check(prt_light_read(ctx, path.c_str(), nullptr, 0, &l.order), ctx);
  l.rgb.resize(3 * size_t(prt_sh_count(l.order)));
  check(prt_light_read(ctx, path.c_str(), l.rgb.data(), l.rgb.size(), &l.order), ctx);
  return l;
}

// What prt_homework_bake returns, with the objects it kept (desc.keep) owned.
struct HomeworkBake {
  prt_homework_bake_result result;  // the stats; its scene, transport and radiance are moved out
  Scene scene{nullptr, nullptr};
  Transport transport, radiance;
};

// prt_homework_bake. On failure the Error's message is the library's; `*failed` (when given)
// gets the result the call wrote (its stage and rejected setting) before the throw.
inline HomeworkBake homework_bake(prt_context* ctx, const prt_homework_bake_desc& desc,
                                  prt_homework_bake_result* failed = nullptr) {
  HomeworkBake b;
  b.result = prt_homework_bake_result{sizeof(prt_homework_bake_result)};
  const prt_status s = prt_homework_bake(ctx, &desc, &b.result);
  if (s != PRT_OK) {
    if (failed) *failed = b.result;
    throw Error(s, prt_last_error(ctx));
  }
  b.scene = Scene(ctx, b.result.scene);
  b.transport = Transport(b.result.transport);
  b.radiance = Transport(b.result.radiance);
  b.result.scene = nullptr, b.result.transport = nullptr, b.result.radiance = nullptr;
  return b;
}

}  // namespace cpp
}  // namespace prt
