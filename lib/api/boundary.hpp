// The C boundary's machinery, for the files that implement prt.h entry points (lib/api/api.cpp):
// guard() around each call, argument checks with the messages the tests hold, and enum fields
// read as ints.
#pragma once

#include <cstring>
#include <new>
#include <stdexcept>
#include <string>

#include "context/context.hpp"
#include "core/error.hpp"
#include "prt.h"

namespace prt::api {

// The last error of the calls made without a context (prt_last_error(NULL)), per thread.
inline thread_local std::string g_thread_error;

inline std::string& error_slot(prt_context* ctx) { return ctx ? ctx->last_error : g_thread_error; }

// Runs body, turning what it throws into a prt_status and the message into ctx's last error
// (the thread's without a context); a success clears it. ctx's warnings are cleared first.
// A public call made from inside another failed: its message is in the slot already
// (lib/api/homework.cpp builds on the public calls).
struct Reported {
  prt_status status;
};

// A public call's failure, from inside another entry point: its message is in the slot already.
inline void check(prt_status s) {
  if (s != PRT_OK) throw Reported{s};
}

template <typename F>
prt_status guard(prt_context* ctx, F&& body) {
  std::string& slot = error_slot(ctx);
  if (ctx) ctx->warnings.clear();
  try {
    body();
    slot.clear();
    return PRT_OK;
  } catch (const Reported& r) {
    return r.status;
  } catch (const prt::Error& e) {
    slot = e.what();
    return e.status();
  } catch (const std::bad_alloc&) {
    slot = "out of host memory";
    return PRT_ERROR_OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    slot = std::string("internal error: ") + e.what();
    return PRT_ERROR_INTERNAL;
  } catch (...) {
    slot = "internal error: unknown exception";
    return PRT_ERROR_INTERNAL;
  }
}

// PRT_ERROR_INVALID_ARGUMENT `what` unless ok.
inline void require(bool ok, const std::string& what) {
  if (!ok) prt::fail(PRT_ERROR_INVALID_ARGUMENT, what);
}

// A NULL handle, so no context to report into: "<what> is NULL" in the thread's error slot.
inline prt_status null_handle(const char* what) {
  return guard(nullptr, [what] { require(false, std::string(what) + " is NULL"); });
}

// "order N is outside [0, PRT_MAX_ORDER]" unless order is in it.
inline void require_order(int order) {  // the message is built only when it fails
  if (order < 0 || order > PRT_MAX_ORDER)
    prt::fail(PRT_ERROR_INVALID_ARGUMENT,
              "order " + std::to_string(order) + " is outside [0, " + std::to_string(PRT_MAX_ORDER) + "]");
}

// A C caller may store any int in a descriptor's enum field, but loading a value outside the
// enumerators' range through the C++ enum type is undefined behaviour (UBSan's -fsanitize=enum
// caught prt_cube_layout 7 and prt_sampler 4 here). So enum fields are read as ints, and checked,
// before anything loads them as enums.
template <typename E>
int enum_int(const E& field) {
  static_assert(sizeof(E) == sizeof(int), "prt.h's enums are int-sized");
  int v;
  std::memcpy(&v, &field, sizeof v);
  return v;
}

template <typename E>
E checked_enum(const E& field, int last, const std::string& what, const char* type) {
  const int v = enum_int(field);
  if (v < 0 || v > last)
    prt::fail(PRT_ERROR_INVALID_ARGUMENT, what + " " + std::to_string(v) + " is not a " + type);
  return E(v);
}

}  // namespace prt::api
