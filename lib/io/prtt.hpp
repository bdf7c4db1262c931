// prt's binary per-vertex transport file, .prtt (docs/formats.md), and its conversion from and
// to a prt_transport.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "prt.h"

namespace prt {

// The binary transport file (docs/formats.md), little endian:
//   bytes 0-3 "PRTT", u32 version, u32 order, u32 channels, u64 vertex_count,
//   u32 units (0 = radiance transport incl. rho/pi, 1 = geometric as the homework), then
//   version 1: u32 0 (32-byte header);
//   version 2: u32 type (prt_transport_type), f32 albedo[3] (what the bake gave vertices
//   without their own), u32 0 (48-byte header);
//   then vertex_count * channels * (order+1)^2 float32, [vertex][channel][k].
struct TransportFile {
  uint32_t version = 2;  // 1 or 2; a version 1 file has no type nor albedo
  uint32_t order = 0;
  uint32_t channels = 1;
  uint64_t vertex_count = 0;
  uint32_t units = 0;
  uint32_t type = 0;                // version 2
  float albedo[3] = {1, 1, 1};      // version 2, each in [0, 1]
  std::vector<float> data;
};
std::string encode_transport(const TransportFile& t);
// Validates everything (magic, version 1 or 2, order <= 64, type and albedo (version 2), channels 1 or 3, sizes against the file
// length with overflow checks, finite values) with errors naming the file and field.
TransportFile read_transport(const std::string& path);

// A prt_transport as a file: version 2, or version 1 when it was read from a version 1 file
// (its type is not known), and back.
TransportFile transport_file_of(const prt_transport& t);
std::unique_ptr<prt_transport> transport_of_file(TransportFile&& f);

// prt_transport_write / prt_transport_read: encode_transport + write_file (io/file.hpp), and
// read_transport + transport_of_file.
void write_transport_file(const std::string& path, const prt_transport& t);
std::unique_ptr<prt_transport> read_transport_file(const std::string& path);

}  // namespace prt
