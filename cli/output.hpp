// Writing the command-line tool's outputs: the homework's text formats and atomic files.
#pragma once

#include <string>
#include <vector>

namespace prt_cli {

// light.txt (conventions §4): one line "r g b" per coefficient, 9 significant digits.
std::string format_light(const std::vector<double>& rgb, int coeffs);

// Writes `text` to `path` through a temporary file in the same folder and a rename, so that a
// failure never leaves a partial file. Throws std::runtime_error naming the path.
void write_atomic(const std::string& path, const std::string& text);

}  // namespace prt_cli
