// A warning of a call (prt_context_warning): its text and its kind. Apart from error.hpp, so
// that code which includes prt.hpp (whose prt::Error is the C++ wrapper's) can hold warnings.
#pragma once

#include <string>
#include <utility>

#include "prt.h"

namespace prt {

// prt_context_warning and prt_context_warning_kind.
struct Warning {
  Warning(std::string t = {}, prt_warning_kind k = PRT_WARNING_OTHER) : text(std::move(t)), kind(k) {}
  std::string text;
  prt_warning_kind kind;
};

}  // namespace prt
