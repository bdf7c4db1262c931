// An OpenEXR file's headers, validated by OpenEXRCore (OpenEXR's C library, written to read
// untrusted files) before Imf::InputFile reads them. Imf 3.1 allocates an attribute's value at
// the size its header declares, and sizes its buffers from a channel list it does not check: a
// 615-byte texel EXR whose string attribute declared 2 GB made it allocate 2 GB, and a channel
// of pixel type -254 the same (fuzz/fuzz_texel_exr and fuzz_exr, fuzz/RESULTS.md finding 11).
// Both of prt's EXR readers (lib/image's environment maps, lib/io's texel transport) run this
// first. A file without the EXR signature is left to the caller, whose message names it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace prt {

// read(offset, out, n): copies up to n bytes of the file from `offset` into out and returns how
// many it copied (fewer only at the end of the file).
using ExrBytes = std::function<size_t(uint64_t offset, char* out, size_t n)>;

// Fails with PRT_ERROR_BAD_INPUT "<what>: corrupt OpenEXR header: <OpenEXRCore's first
// complaint>" when OpenEXRCore rejects the headers or reports anything it would skip (an
// attribute of an impossible size, a channel of no pixel type, a missing required attribute),
// and "<what>: corrupt OpenEXR header: attribute '<name>' (<type>) ..." where Imf, reading the
// headers its own way (a fixed-size type at its size, a channel list to its empty name), would
// read other bytes than the attribute declares, or past the file.
void check_exr_header(const ExrBytes& read, uint64_t file_bytes, const std::string& what);

// The same over a file held in memory.
void check_exr_header(const char* data, size_t size, const std::string& what);

}  // namespace prt
