// The C boundary of prt.h's output calls (docs/reliability.md section 10): output sets, a file
// streamed by the output rule, and the temporaries' removal.
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "api/boundary.hpp"
#include "core/error.hpp"
#include "io/file.hpp"
#include "prt.h"

using prt::api::guard;
using prt::api::null_handle;
using prt::api::require;

struct prt_output_stream {
  prt_context* ctx = nullptr;
  prt::Sink* sink = nullptr;
};

namespace {

// What a producer's non-OK status unwinds write_file with (its message is in the slot already,
// or is the producer's own status only).
struct Stopped {
  prt_status status;
};

}  // namespace

extern "C" {

struct prt_output_set {
  prt_context* ctx = nullptr;
  std::unique_ptr<prt::OutputSet> set;
  std::vector<std::string> staged;  // keeps the strings prt_output_set_stage hands out
};

PRT_API prt_status prt_output_set_create(prt_context* ctx, const char* dir, prt_output_set** out) {
  return guard(ctx, [&] {
    require(out != nullptr, "out is NULL");
    *out = nullptr;
    require(dir != nullptr, "dir is NULL");
    auto s = std::make_unique<prt_output_set>();
    s->ctx = ctx;
    s->set = std::make_unique<prt::OutputSet>(dir);
    s->staged.reserve(64);
    *out = s.release();
  });
}

PRT_API prt_status prt_output_set_stage(prt_output_set* set, const char* name, const char** path) {
  if (!set) return null_handle("set");
  return guard(set->ctx, [&] {
    require(path != nullptr, "path is NULL");
    *path = nullptr;
    require(name != nullptr && *name != '\0', "name is NULL or empty");
    require(std::strchr(name, '/') == nullptr, std::string("name '") + name + "' is not a file name (it has a '/')");
    require(set->staged.size() < 64, "an output set holds at most 64 files");
    set->staged.push_back(set->set->stage(name));
    *path = set->staged.back().c_str();
  });
}

PRT_API prt_status prt_output_set_commit(prt_output_set* set) {
  if (!set) return null_handle("set");
  return guard(set->ctx, [&] { set->set->commit(); });
}

PRT_API void prt_output_set_destroy(prt_output_set* set) { delete set; }

PRT_API void prt_remove_temporaries(void) { prt::remove_temporaries_now(); }

PRT_API prt_status prt_output_write(prt_context* ctx, const char* path, prt_output_fn produce, void* user) {
  return guard(ctx, [&] {
    require(path != nullptr, "path is NULL");
    require(produce != nullptr, "produce is NULL");
    std::string& slot = prt::api::error_slot(ctx);
    try {
      prt::write_file(path, [&](prt::Sink& sink) {
        prt_output_stream stream{ctx, &sink};
        slot.clear();
        const prt_status s = produce(user, &stream);
        if (s != PRT_OK) throw Stopped{s};
      });
    } catch (const Stopped& s) {
      if (!slot.empty()) throw prt::api::Reported{s.status};  // a stream write's, or a call's the producer made
      const int v = prt::api::enum_int(s.status);
      prt::fail(v > 0 && v <= PRT_ERROR_INTERNAL ? s.status : PRT_ERROR_INTERNAL,
                std::string("prt_output_write: ") + path + ": the producer returned " + prt_status_string(s.status));
    }
  });
}

PRT_API prt_status prt_output_stream_write(prt_output_stream* stream, const void* bytes, size_t size) {
  if (!stream) return null_handle("stream");
  return guard(stream->ctx, [&] {
    require(bytes != nullptr || size == 0, "bytes is NULL");
    stream->sink->write(static_cast<const char*>(bytes), size);
  });
}

}  // extern "C"
