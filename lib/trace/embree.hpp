// The raw Embree 3 handles behind lib/trace/trace.hpp, for tests and benchmarks that call Embree
// themselves (a memory monitor, raw ray throughput). Library code outside lib/trace/ does not
// include this header.
#pragma once

#include <embree3/rtcore.h>

#include "trace/trace.hpp"

namespace prt::trace {

RTCDevice embree_device(const Device& device);
RTCScene embree_scene(const Scene& scene);

}  // namespace prt::trace
