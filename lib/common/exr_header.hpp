// The attribute sizes of an OpenEXR file's headers, checked against the file before OpenEXR
// reads them. OpenEXR allocates each attribute's value at the size its header declares (a
// string attribute declaring 2 GB is a 2 GB allocation, in a 615-byte file: found by
// fuzz/fuzz_texel_exr), so both of prt's EXR readers (lib/image's environment maps, lib/io's
// texel transport) run this first. Only the sizes are judged: a file this scan cannot follow
// (no EXR signature, cut short) is left to OpenEXR, whose error names it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace prt {

// read(offset, out, n): copies up to n bytes of the file from `offset` into out and returns how
// many it copied (fewer only at the end of the file).
using ExrBytes = std::function<size_t(uint64_t offset, char* out, size_t n)>;

// Follows the headers (every part's, for a multi-part file) attribute by attribute; fails with
// PRT_ERROR_BAD_INPUT "<what>: header attribute <name> (<type>) declares N bytes, but the file
// has M after it (corrupt header)" for the first attribute whose declared size is negative or
// past the end of the file.
void check_exr_attribute_sizes(const ExrBytes& read, uint64_t file_bytes, const std::string& what);

// The same over a file held in memory.
void check_exr_attribute_sizes(const char* data, size_t size, const std::string& what);

}  // namespace prt
