#include "compute/engine.hpp"

#include <algorithm>
#include <cctype>

#include "compute/host/engine.hpp"
#include "compute/opencl/engine.hpp"
#include "sh/sh.hpp"
#include "common/text.hpp"

namespace prt::compute {

namespace {

// Each work item sums at least this many texels, and all partial sums together stay under
// kPartialBudget bytes.
constexpr size_t kMinTexelsPerItem = 1024;
constexpr size_t kPartialBudget = size_t(32) << 20;

}  // namespace

Split projection_split(size_t texels, int order, bool fp64) {
  // One item's partial sums: 3 * (order+1)^2 of them, a double or two floats each.
  const size_t bytes_per_item = 3 * size_t(sh_count(order)) * (fp64 ? sizeof(double) : 2 * sizeof(float));
  size_t items = (texels + kMinTexelsPerItem - 1) / kMinTexelsPerItem;
  items = std::max<size_t>(1, std::min(items, kPartialBudget / bytes_per_item));
  const size_t per_item = (texels + items - 1) / items;
  return {(texels + per_item - 1) / per_item, per_item};
}

std::unique_ptr<Backend> select_backend(const std::string& spec, const std::string& source) {
  std::string want = spec;
  want = to_lower(want);
  if (want == "host") return host::backend();
  return select_opencl_backend(spec, source);
}

}  // namespace prt::compute
