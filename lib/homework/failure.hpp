// How lib/homework fails: it is a client of prt.h (it includes nothing else of prt), so a failed
// prt_* call is turned into a Failure with the message that call left, and its own checks throw
// a Failure too. lib/api's prt_homework_* entry points catch it into the context's error.
#pragma once

#include <stdexcept>
#include <string>

#include "prt.h"

namespace prt::homework {

class Failure : public std::runtime_error {
 public:
  Failure(prt_status status, const std::string& message) : std::runtime_error(message), status_(status) {}
  prt_status status() const { return status_; }

 private:
  prt_status status_;
};

[[noreturn]] inline void fail(prt_status status, const std::string& message) { throw Failure(status, message); }

inline void require(bool ok, const std::string& message) {
  if (!ok) fail(PRT_ERROR_INVALID_ARGUMENT, message);
}

// A prt_* call's status: on failure, that call's own message (ctx's, or the thread's for NULL).
inline void check(const prt_context* ctx, prt_status status) {
  if (status != PRT_OK) fail(status, prt_last_error(ctx));
}

}  // namespace prt::homework
