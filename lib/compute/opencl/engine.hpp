// The OpenCL engine: lib/compute/engine.hpp's operations as the kernels of kernels/*.cl on one
// OpenCL device (runtime.hpp: device, context, queue, program cache). Every OpenCL call of prt
// is in this folder.
#pragma once

#include <memory>
#include <string>

#include "compute/engine.hpp"

namespace prt::compute {

// An OpenCL device by the rules of prt_context_desc::device (spec "" = the default); throws
// PRT_ERROR_DEVICE with the diagnosis when there is none. Nothing is built until make().
std::unique_ptr<Backend> select_opencl_backend(const std::string& spec, const std::string& source);

// For tests of the kernels' float accumulators: the default device's engine with the program
// built as for a device without cl_khr_fp64 (compensated float sums, no double variants).
std::unique_ptr<Engine> make_opencl_engine_without_fp64();

}  // namespace prt::compute
