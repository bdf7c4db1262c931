// The homework's light.txt (conventions section 4, docs/formats.md): (L+1)^2 lines of "r g b",
// written and read.
#pragma once

#include <string>
#include <vector>

namespace prt {

// light.txt: `coeffs` lines of "r g b", %.9g. rgb[3k + c].
std::string format_light(const double* rgb, int coeffs);
// Writes format_light to path by the output rule (io/file.hpp; prt_light_write).
void write_light_file(const std::string& path, const double* rgb, int coeffs);
// Parses light.txt: the number of lines must be a square (L+1)^2, each exactly 3 finite
// numbers. Returns rgb[3k + c]; sets *order. Errors name the file and line.
std::vector<double> read_light(const std::string& path, int* order);

}  // namespace prt
