// The host reference engine: the operations of lib/compute/engine.hpp in plain C++, every
// product and sum in double, in the order that header documents (the order of the kernels on an
// fp64 device: the same work items, the same 8 lanes, the same lane and item sums). It is the
// oracle of tests/test_engine.cpp, and it runs where no OpenCL device exists (PRT_DEVICE=host).
// Its float variants are double too: only the OpenCL engine rounds the basis to float.
#pragma once

#include <memory>

#include "compute/engine.hpp"

namespace prt::compute::host {

// Describes the host engine (platform "prt", device "host reference engine", indices -1).
prt_device_info describe();

std::unique_ptr<Backend> backend();

}  // namespace prt::compute::host
