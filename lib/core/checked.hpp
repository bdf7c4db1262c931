// Size arithmetic that fails with PRT_ERROR_OVERFLOW instead of wrapping.
#pragma once

#include <cstddef>
#include <limits>
#include <string>

#include "core/error.hpp"

namespace prt {

inline size_t checked_mul(size_t a, size_t b, const char* what) {
  if (a != 0 && b > std::numeric_limits<size_t>::max() / a)
    fail(PRT_ERROR_OVERFLOW, std::string(what) + ": size " + std::to_string(a) + " x " +
                                 std::to_string(b) + " overflows");
  return a * b;
}

}  // namespace prt
