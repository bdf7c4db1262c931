// Vertices whose shadowed transport needs no rays (placeholder until the exact branch lands).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>
namespace prt {
std::vector<uint8_t> open_hemisphere_vertices(const std::vector<float>& positions, const std::vector<float>& normals,
                                              size_t first, size_t count, double eps, unsigned threads);
}
