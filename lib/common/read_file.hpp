// Reading whole files into memory: the one reader the parsers share.
#pragma once

#include <cstdio>
#include <string>

namespace prt {

// Appends everything from f's current position to its end to `out`. False on a read error
// (errno says which); `out` then holds what was read before it.
bool read_to_end(std::FILE* f, std::string& out);

// The whole file. PRT_ERROR_IO "<path>: cannot open: <strerror>" when it cannot be opened,
// "<path>: cannot read: <strerror>" when reading fails (a directory, for one).
std::string read_whole_file(const std::string& path);

}  // namespace prt
