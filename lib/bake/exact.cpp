#include "bake/exact.hpp"
namespace prt {
std::vector<uint8_t> open_hemisphere_vertices(const std::vector<float>&, const std::vector<float>&, size_t, size_t count,
                                              double, unsigned) {
  return std::vector<uint8_t>(count, 0);
}
}  // namespace prt
