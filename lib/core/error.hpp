// Internal error type: thrown inside the library, turned into a prt_status and a message at
// the C boundary (lib/api/api.cpp). No exception crosses that boundary.
#pragma once

#include <stdexcept>
#include <string>

#include "prt.h"

namespace prt {

class Error : public std::runtime_error {
 public:
  Error(prt_status status, const std::string& message)
      : std::runtime_error(message), status_(status) {}
  prt_status status() const noexcept { return status_; }

 private:
  prt_status status_;
};

[[noreturn]] inline void fail(prt_status status, const std::string& message) {
  throw Error(status, message);
}


}  // namespace prt
