// The file formats prt reads and writes besides images and meshes: the GAMES202 homework's
// prt.xml, light.txt and transport.txt (conventions section 4), and prt's binary per-vertex
// transport file (docs/formats.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/file.hpp"

namespace prt {

// The parts of a homework nori scene a bake needs. Paths are resolved relative to the xml.
struct HomeworkScene {
  std::string type = "unshadowed";  // unshadowed | shadowed | interreflection
  int bounce = 1;
  int sample_count = 100;  // PRTSampleCount
  std::string cubemap;     // folder, absolute or relative to the current directory
  std::string mesh;        // the one <mesh type="obj"> filename
  bool has_albedo = false; // <bsdf type="diffuse"><color name="albedo" value="r, g, b"/>
  float albedo[3] = {1, 1, 1};
};

// Reads prt.xml. Throws prt::Error (PRT_ERROR_IO / PRT_ERROR_BAD_INPUT) naming the file, and
// the element or attribute: a missing integrator of type prt, a type outside the three, a
// non-integer or negative count, no mesh, a mesh that is not obj, a malformed xml (with the
// parser's offset/line).
HomeworkScene read_homework_scene(const std::string& xml_path);

// light.txt: `coeffs` lines of "r g b", %.9g. rgb[3k + c].
std::string format_light(const double* rgb, int coeffs);
// Parses light.txt: the number of lines must be a square (L+1)^2, each exactly 3 finite
// numbers. Returns rgb[3k + c]; sets *order. Errors name the file and line.
std::vector<double> read_light(const std::string& path, int* order);

// transport.txt: first line the vertex count, then for each corner of file_corners one line of
// the `coeffs` values of that corner's vertex (transport[vertex * stride + k]), each followed by
// one space, %.9g.
std::string format_transport(size_t vertex_count, const std::vector<uint32_t>& file_corners,
                             const float* transport, size_t stride, int coeffs);
// The same text streamed into a sink, one line at a time (a 1M-vertex transport.txt is ~700 MB:
// it is never held whole in memory).
void format_transport_to(Sink& out, size_t vertex_count, const std::vector<uint32_t>& file_corners,
                         const float* transport, size_t stride, int coeffs);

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


}  // namespace prt
