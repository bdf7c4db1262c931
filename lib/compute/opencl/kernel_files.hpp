// The kernels/*.cl sources, embedded at build time by cmake/embed_kernels.cmake.
#pragma once

#include <cstring>
#include <string>

#include "core/error.hpp"

namespace prt::cl {

struct KernelFile {
  const char* name;
  const char* text;
};

// Terminated by {nullptr, nullptr}.
extern const KernelFile kernel_files[];

inline std::string kernel_text(const char* name) {
  for (const KernelFile* f = kernel_files; f->name; ++f)
    if (std::strcmp(f->name, name) == 0) return f->text;
  fail(PRT_ERROR_INTERNAL, std::string("kernel source ") + name + " is not embedded");
}

}  // namespace prt::cl
