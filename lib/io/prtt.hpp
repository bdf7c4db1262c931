// prt's binary per-vertex transport file, .prtt (docs/formats.md), its conversion from and to a
// prt_transport, and the same file after the bake's stats (prt_transport_encode / _decode).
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
//   without their own), u32 flags (48-byte header; bit 0: an error map follows the data);
//   then vertex_count * channels * (order+1)^2 float32, [vertex][channel][k];
//   version 2 with flags bit 0: as many float32 again, the standard error of each value (the
//   error map), same layout, each finite and >= 0.
struct TransportFile {
  uint32_t version = 2;  // 1 or 2; a version 1 file has no type nor albedo
  uint32_t order = 0;
  uint32_t channels = 1;
  uint64_t vertex_count = 0;
  uint32_t units = 0;
  uint32_t type = 0;                // version 2
  float albedo[3] = {1, 1, 1};      // version 2, each in [0, 1]
  std::vector<float> data;
  // Version 2: the error map (flags bit 0), one standard error per value of data, same layout.
  // Without it (the flag clear) the file ends after the data and std_error is empty.
  bool error_map = false;
  std::vector<float> std_error;
};

// The flags of a version 2 header (bytes 44-47).
constexpr uint32_t kPrttFlagErrorMap = 1;
std::string encode_transport(const TransportFile& t);
// Validates everything (magic, version 1 or 2, order <= 64, type and albedo (version 2), channels 1 or 3, flags
// (version 2; reserved 0 in version 1), sizes against the file length with overflow checks, finite values, an
// error map's values finite and >= 0) with errors naming the file and field.
TransportFile read_transport(const std::string& path);
// The same checks on a file's bytes in memory; errors name `what` where they would the path.
TransportFile decode_transport(const void* bytes, size_t length, const std::string& what);

// A prt_transport as a file: version 2, or version 1 when it was read from a version 1 file
// (its type is not known), and back. With error_map, the file holds t.std_error too
// (PRT_ERROR_INVALID_ARGUMENT when the transport has none, or when it is of a version 1 file).
// transport_of_file sets the transport's std_error from the file's error map, and its stats:
// type, order, vertices, and estimated_error from the map (-1 without one).
TransportFile transport_file_of(const prt_transport& t, bool error_map = false);
std::unique_ptr<prt_transport> transport_of_file(TransportFile&& f);

// prt_transport_write / prt_transport_write_error_map / prt_transport_read: encode_transport +
// write_file (io/file.hpp), and read_transport + transport_of_file.
void write_transport_file(const std::string& path, const prt_transport& t, bool error_map = false);
std::unique_ptr<prt_transport> read_transport_file(const std::string& path);

// A transport as bytes and back, between processes of one prt build (prt_transport_encode /
// _decode): "PRTX", u32 sizeof(prt_bake_stats), the stats as this build lays them out, then the
// .prtt file (with its error map when std_error is known and the type too). decode checks the
// file as read_transport does, naming "prt_transport_decode" where it would the path.
std::string encode_with_stats(const prt_transport& t);
std::unique_ptr<prt_transport> decode_with_stats(const void* bytes, size_t length);

}  // namespace prt
