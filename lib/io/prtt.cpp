// The binary transport file (docs/formats.md describes every rule implemented here).
#include "io/prtt.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "core/checked.hpp"
#include "core/error.hpp"
#include "io/file.hpp"
#include "transport/transport.hpp"

namespace prt {
namespace {

#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
constexpr bool kLittleEndianHost = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
#elif defined(_WIN32)
constexpr bool kLittleEndianHost = true;
#else
constexpr bool kLittleEndianHost = false;  // the portable byte-by-byte path
#endif

constexpr size_t kHeaderBytesV1 = 32;
constexpr size_t kHeaderBytes = 48;  // version 2
size_t header_bytes(uint32_t version) { return version == 1 ? kHeaderBytesV1 : kHeaderBytes; }

void put_u32(unsigned char* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
void put_u64(unsigned char* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
uint32_t get_u32(const unsigned char* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p[i]) << (8 * i);
  return v;
}
uint64_t get_u64(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}

// vertex_count * channels * (order+1)^2, the number of floats; PRT_ERROR_OVERFLOW naming `what`.
size_t transport_floats(uint64_t vertex_count, uint32_t channels, uint32_t order,
                        const std::string& what) {
  if (vertex_count > std::numeric_limits<size_t>::max())
    fail(PRT_ERROR_OVERFLOW, what + ": vertex_count " + std::to_string(vertex_count) +
                                 " does not fit in memory sizes");
  size_t coeffs = static_cast<size_t>(order + 1) * (order + 1);
  size_t n = checked_mul(static_cast<size_t>(vertex_count), channels, what.c_str());
  return checked_mul(n, coeffs, what.c_str());
}

std::string hex_bytes(const unsigned char* p, size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    if (i) s += ' ';
    s += digits[p[i] >> 4];
    s += digits[p[i] & 15];
  }
  return s;
}

std::string errno_text(int e) { return std::strerror(e); }

}  // namespace

std::string encode_transport(const TransportFile& t) {
  const char* what = "encode_transport";
  if (t.version != 1 && t.version != 2)
    fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": version " + std::to_string(t.version) + " is not 1 or 2");
  if (t.version == 2 && t.type > PRT_TRANSPORT_INTERREFLECTED)
    fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": type " + std::to_string(t.type) + " is not 0, 1 or 2");
  if (t.version == 2)
    for (int c = 0; c < 3; ++c)
      if (!(t.albedo[c] >= 0.0f && t.albedo[c] <= 1.0f))
        fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": albedo[" + std::to_string(c) + "] " +
                                             std::to_string(t.albedo[c]) + " is outside [0, 1]");
  if (t.order > PRT_MAX_ORDER)
    fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": order " + std::to_string(t.order) +
                                         " is above " + std::to_string(PRT_MAX_ORDER));
  if (t.channels != 1 && t.channels != 3)
    fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": channels " +
                                         std::to_string(t.channels) + " is not 1 or 3");
  if (t.units > 1)
    fail(PRT_ERROR_INVALID_ARGUMENT,
         std::string(what) + ": units " + std::to_string(t.units) + " is not 0 or 1");
  size_t n = transport_floats(t.vertex_count, t.channels, t.order, what);
  if (t.data.size() != n)
    fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": data has " +
                                         std::to_string(t.data.size()) + " floats, the header " +
                                         std::to_string(n));
  size_t coeffs = static_cast<size_t>(t.order + 1) * (t.order + 1);
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(t.data[i]))
      fail(PRT_ERROR_INVALID_ARGUMENT,
           std::string(what) + ": vertex " + std::to_string(i / (coeffs * t.channels)) +
               " channel " + std::to_string(i / coeffs % t.channels) + " coefficient " +
               std::to_string(i % coeffs) + " is not finite");

  const bool error_map = t.error_map;
  if (error_map) {
    if (t.version != 2)
      fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": a version 1 file has no error map");
    if (t.std_error.size() != n)
      fail(PRT_ERROR_INVALID_ARGUMENT, std::string(what) + ": the error map has " + std::to_string(t.std_error.size()) +
                                           " floats, the data " + std::to_string(n));
    for (size_t i = 0; i < n; ++i)
      if (!(std::isfinite(t.std_error[i]) && t.std_error[i] >= 0.0f))
        fail(PRT_ERROR_INVALID_ARGUMENT,
             std::string(what) + ": error map (std_error) vertex " + std::to_string(i / (coeffs * t.channels)) +
                 " channel " + std::to_string(i / coeffs % t.channels) + " coefficient " + std::to_string(i % coeffs) +
                 " is " + std::to_string(t.std_error[i]) + ", not finite and >= 0");
  }

  const size_t head = header_bytes(t.version);
  size_t data_bytes = checked_mul(n, 4, what);
  const size_t body_bytes = checked_mul(data_bytes, error_map ? 2 : 1, what);
  if (body_bytes > std::numeric_limits<size_t>::max() - head)
    fail(PRT_ERROR_OVERFLOW, std::string(what) + ": file size overflows");
  std::string out(head + body_bytes, '\0');
  unsigned char* p = reinterpret_cast<unsigned char*>(&out[0]);
  std::memcpy(p, "PRTT", 4);
  put_u32(p + 4, t.version);
  put_u32(p + 8, t.order);
  put_u32(p + 12, t.channels);
  put_u64(p + 16, t.vertex_count);
  put_u32(p + 24, t.units);
  if (t.version == 1) {
    put_u32(p + 28, 0);
  } else {
    put_u32(p + 28, t.type);
    for (int c = 0; c < 3; ++c) {
      uint32_t u;
      std::memcpy(&u, &t.albedo[c], 4);
      put_u32(p + 32 + 4 * c, u);
    }
    put_u32(p + 44, error_map ? kPrttFlagErrorMap : 0);
  }
  auto put_floats = [&](unsigned char* d, const std::vector<float>& v) {
    if (kLittleEndianHost) {
      if (n) std::memcpy(d, v.data(), data_bytes);
    } else {
      for (size_t i = 0; i < n; ++i) {
        uint32_t u;
        std::memcpy(&u, &v[i], 4);
        put_u32(d + 4 * i, u);
      }
    }
  };
  put_floats(p + head, t.data);
  if (error_map) put_floats(p + head + data_bytes, t.std_error);
  return out;
}

namespace {
struct Closer {
  std::FILE* f;
  ~Closer() { std::fclose(f); }
};
TransportFile read_transport_from(std::FILE* f, const std::string& path);
}  // namespace

TransportFile read_transport(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) fail(PRT_ERROR_IO, path + ": cannot open: " + errno_text(errno));
  Closer closer{f};
  return read_transport_from(f, path);
}

TransportFile decode_transport(const void* bytes, size_t length, const std::string& what) {
  if (length == 0) fail(PRT_ERROR_BAD_INPUT, what + ": no bytes");
  // Read as a file is, by the same checks (fmemopen only reads through the pointer).
  std::FILE* f = ::fmemopen(const_cast<void*>(bytes), length, "rb");
  if (!f) fail(PRT_ERROR_OUT_OF_MEMORY, what + ": fmemopen: " + errno_text(errno));
  Closer closer{f};
  return read_transport_from(f, what);
}

namespace {
TransportFile read_transport_from(std::FILE* f, const std::string& path) {
  static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559,
                "the transport file stores IEEE-754 binary32");
  auto read_fail = [&](const char* what) {
    fail(PRT_ERROR_IO, path + ": cannot read " + what + ": " + errno_text(errno));
  };

  unsigned char h[kHeaderBytes] = {};
  size_t got = std::fread(h, 1, kHeaderBytesV1, f);
  if (got < kHeaderBytesV1) {
    if (std::ferror(f)) read_fail("the header");
    fail(PRT_ERROR_BAD_INPUT, path + ": truncated header: " + std::to_string(got) +
                                  " bytes, the header has " + std::to_string(kHeaderBytesV1));
  }
  if (std::memcmp(h, "PRTT", 4) != 0)
    fail(PRT_ERROR_BAD_INPUT, path + ": magic is " + hex_bytes(h, 4) +
                                  ", not \"PRTT\" (50 52 54 54): not a prt transport file");
  TransportFile t;
  uint32_t version = get_u32(h + 4);
  t.order = get_u32(h + 8);
  t.channels = get_u32(h + 12);
  t.vertex_count = get_u64(h + 16);
  t.units = get_u32(h + 24);
  if (version != 1 && version != 2)
    fail(PRT_ERROR_BAD_INPUT, path + ": version " + std::to_string(version) +
                                  " is not supported (this prt reads versions 1 and 2)");
  t.version = version;
  const size_t head = header_bytes(version);
  if (version == 2) {
    got = std::fread(h + kHeaderBytesV1, 1, head - kHeaderBytesV1, f);
    if (got < head - kHeaderBytesV1) {
      if (std::ferror(f)) read_fail("the header");
      fail(PRT_ERROR_BAD_INPUT, path + ": truncated header: " + std::to_string(kHeaderBytesV1 + got) +
                                    " bytes, the version 2 header has " + std::to_string(head));
    }
  }
  const size_t reserved_at = version == 1 ? 28 : 44;
  uint32_t reserved = get_u32(h + reserved_at);
  if (t.order > PRT_MAX_ORDER)
    fail(PRT_ERROR_BAD_INPUT, path + ": order " + std::to_string(t.order) + " is above " +
                                  std::to_string(PRT_MAX_ORDER));
  if (t.channels != 1 && t.channels != 3)
    fail(PRT_ERROR_BAD_INPUT,
         path + ": channels " + std::to_string(t.channels) + " is not 1 or 3");
  if (t.units > 1)
    fail(PRT_ERROR_BAD_INPUT, path + ": units " + std::to_string(t.units) +
                                  " is not 0 (radiance) or 1 (geometric)");
  if (version == 2) {
    t.type = get_u32(h + 28);
    if (t.type > PRT_TRANSPORT_INTERREFLECTED)
      fail(PRT_ERROR_BAD_INPUT, path + ": type " + std::to_string(t.type) +
                                    " is not 0 (unshadowed), 1 (shadowed) or 2 (interreflected)");
    for (int c = 0; c < 3; ++c) {
      const uint32_t u = get_u32(h + 32 + 4 * c);
      std::memcpy(&t.albedo[c], &u, 4);
      if (!(t.albedo[c] >= 0.0f && t.albedo[c] <= 1.0f))
        fail(PRT_ERROR_BAD_INPUT, path + ": albedo[" + std::to_string(c) + "] " + std::to_string(t.albedo[c]) +
                                      " is outside [0, 1]");
    }
  } else {
    t.type = 0;
    t.albedo[0] = t.albedo[1] = t.albedo[2] = 0.0f;  // unknown
  }
  // Version 1: reserved, 0. Version 2: flags, of which bit 0 (an error map follows the data) is
  // the only one defined.
  bool error_map = false;
  if (version == 1) {
    if (reserved != 0)
      fail(PRT_ERROR_BAD_INPUT, path + ": reserved field (bytes " + std::to_string(reserved_at) + "-" +
                                    std::to_string(reserved_at + 3) + ") is " + std::to_string(reserved) + ", not 0");
  } else {
    if ((reserved & ~kPrttFlagErrorMap) != 0) {
      char bits[16];
      std::snprintf(bits, sizeof bits, "0x%x", unsigned(reserved & ~kPrttFlagErrorMap));
      fail(PRT_ERROR_BAD_INPUT, path + ": flags (bytes 44-47) is " + std::to_string(reserved) + ": bits " + bits +
                                    " are not defined (bit 0 is the only flag: an error map follows the data)");
    }
    error_map = (reserved & kPrttFlagErrorMap) != 0;
  }
  t.error_map = error_map;

  const std::string size_what = path + ": data size (vertex_count " +
                                std::to_string(t.vertex_count) + " x channels " +
                                std::to_string(t.channels) + " x (order+1)^2 " +
                                std::to_string((t.order + 1) * (t.order + 1)) + " x 4 bytes)";
  size_t n = transport_floats(t.vertex_count, t.channels, t.order, size_what);
  size_t data_bytes = checked_mul(n, 4, size_what.c_str());

  // The remaining length, without reading it into memory first.
  if (std::fseek(f, 0, SEEK_END) != 0) read_fail("the file length");
  long end = std::ftell(f);
  if (end < 0) read_fail("the file length");
  if (static_cast<size_t>(end) < head)
    fail(PRT_ERROR_BAD_INPUT, path + ": truncated header (the file shrank while reading)");
  size_t remaining = static_cast<size_t>(end) - head;
  if (remaining < data_bytes)
    fail(PRT_ERROR_BAD_INPUT, path + ": truncated data: " + std::to_string(remaining) +
                                  " bytes after the header, vertex_count " +
                                  std::to_string(t.vertex_count) + " needs " +
                                  std::to_string(data_bytes));
  remaining -= data_bytes;
  if (error_map) {  // as many bytes again: the error map
    if (remaining < data_bytes)
      fail(PRT_ERROR_BAD_INPUT, path + ": truncated error map (flags bit 0): " + std::to_string(remaining) +
                                    " bytes after the data, vertex_count " + std::to_string(t.vertex_count) +
                                    " needs " + std::to_string(data_bytes));
    if (remaining > data_bytes)
      fail(PRT_ERROR_BAD_INPUT, path + ": " + std::to_string(remaining - data_bytes) +
                                    " extra bytes after the error map (vertex_count " +
                                    std::to_string(t.vertex_count) + " needs " + std::to_string(data_bytes) + ")");
  } else if (remaining > 0) {
    fail(PRT_ERROR_BAD_INPUT, path + ": " + std::to_string(remaining) +
                                  " extra bytes after the data (vertex_count " +
                                  std::to_string(t.vertex_count) + " needs " +
                                  std::to_string(data_bytes) + ")");
  }
  if (std::fseek(f, static_cast<long>(head), SEEK_SET) != 0) read_fail("the data");

  auto read_floats = [&](std::vector<float>& v, const char* what) {
    v.resize(n);
    if (!n) return;
    if (std::fread(v.data(), 4, n, f) != n) {
      if (std::ferror(f)) read_fail(what);
      fail(PRT_ERROR_BAD_INPUT, path + ": truncated " + what + " (the file shrank while reading)");
    }
    if (!kLittleEndianHost) {
      for (size_t i = 0; i < n; ++i) {
        unsigned char b[4];
        std::memcpy(b, &v[i], 4);
        uint32_t u = get_u32(b);
        std::memcpy(&v[i], &u, 4);
      }
    }
  };
  read_floats(t.data, "data");
  size_t coeffs = static_cast<size_t>(t.order + 1) * (t.order + 1);
  auto where = [&](size_t i) {
    return "vertex " + std::to_string(i / (coeffs * t.channels)) + " channel " + std::to_string(i / coeffs % t.channels) +
           " coefficient " + std::to_string(i % coeffs);
  };
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(t.data[i]))
      fail(PRT_ERROR_BAD_INPUT, path + ": " + where(i) + " is not finite (" + (std::isnan(t.data[i]) ? "NaN" : "Inf") + ")");
  if (error_map) {
    read_floats(t.std_error, "error map");
    for (size_t i = 0; i < n; ++i) {
      const float e = t.std_error[i];
      if (!std::isfinite(e))
        fail(PRT_ERROR_BAD_INPUT, path + ": error map (std_error) " + where(i) + " is not finite (" +
                                      (std::isnan(e) ? "NaN" : "Inf") + ")");
      if (e < 0.0f)
        fail(PRT_ERROR_BAD_INPUT, path + ": error map (std_error) " + where(i) + " is negative (" +
                                      std::to_string(e) + "): a standard error is >= 0");
    }
  }
  return t;
}

}  // namespace

TransportFile transport_file_of(const prt_transport& t, bool error_map) {
  if (error_map && t.std_error.empty() && !t.data.empty())
    fail(PRT_ERROR_INVALID_ARGUMENT,
         "the transport has no std_error (standard errors) to write as an error map: it was read from a file "
         "without one, or made by a call that does not estimate them");
  if (error_map && !t.type_known)
    fail(PRT_ERROR_INVALID_ARGUMENT, "the transport was read from a version 1 .prtt, which has no error map");
  if (error_map && t.std_error.size() != t.data.size())
    fail(PRT_ERROR_INTERNAL, "the transport's std_error has " + std::to_string(t.std_error.size()) +
                                 " values, its data " + std::to_string(t.data.size()));
  TransportFile f;
  f.order = uint32_t(t.order);
  f.channels = uint32_t(t.channels);
  f.vertex_count = t.vertex_count;
  f.units = uint32_t(t.units);
  f.version = t.type_known ? 2 : 1;  // read from a version 1 file: nothing more to record
  f.type = uint32_t(t.type);
  std::copy(t.albedo, t.albedo + 3, f.albedo);
  f.data = t.data;
  f.error_map = error_map;
  if (error_map) f.std_error = t.std_error;
  return f;
}

std::unique_ptr<prt_transport> transport_of_file(TransportFile&& f) {
  auto t = std::make_unique<prt_transport>();
  t->order = int(f.order);
  t->channels = int(f.channels);
  t->units = prt_units(f.units);
  t->vertex_count = size_t(f.vertex_count);
  t->type_known = f.version >= 2;
  t->type = prt_transport_type(f.type);  // validated by read_transport
  std::copy(f.albedo, f.albedo + 3, t->albedo);
  t->data = std::move(f.data);
  const bool error_map = f.error_map;
  t->std_error = std::move(f.std_error);
  // What the file records of the bake: no rays, samples or times; the error from the map.
  t->stats = prt_bake_stats{sizeof(prt_bake_stats)};
  t->stats.type = t->type;  // 0 for a version 1 file, which does not record it
  t->stats.order = t->order;
  t->stats.vertices = t->vertex_count;
  t->stats.estimated_error = error_map ? estimated_error_of(t->data, t->std_error) : -1.0;
  return t;
}

void write_transport_file(const std::string& path, const prt_transport& t, bool error_map) {
  write_file(path, encode_transport(transport_file_of(t, error_map)));
}

std::unique_ptr<prt_transport> read_transport_file(const std::string& path) {
  return transport_of_file(read_transport(path));
}

namespace {

// "PRTX", u32 sizeof(prt_bake_stats), the stats as this build lays them out, then the .prtt.
constexpr char kMagic[4] = {'P', 'R', 'T', 'X'};
constexpr size_t kHead = 8 + sizeof(prt_bake_stats);

}  // namespace

std::string encode_with_stats(const prt_transport& t) {
  const std::string file = encode_transport(transport_file_of(t, !t.std_error.empty() && t.type_known));
  std::string out(kHead, '\0');
  std::memcpy(&out[0], kMagic, 4);
  const uint32_t n = uint32_t(sizeof(prt_bake_stats));
  std::memcpy(&out[4], &n, 4);
  std::memcpy(&out[8], &t.stats, sizeof t.stats);
  return out + file;
}

std::unique_ptr<prt_transport> decode_with_stats(const void* bytes, size_t length) {
  const auto* p = static_cast<const unsigned char*>(bytes);
  uint32_t n = 0;
  if (length >= 8) std::memcpy(&n, p + 4, 4);
  if (length < kHead || std::memcmp(p, kMagic, 4) != 0 || n != sizeof(prt_bake_stats))
    fail(PRT_ERROR_BAD_INPUT, "prt_transport_decode: not the bytes of prt_transport_encode of this prt build (" +
                                  std::to_string(length) + " bytes)");
  std::unique_ptr<prt_transport> t = transport_of_file(decode_transport(p + kHead, length - kHead, "prt_transport_decode"));
  std::memcpy(&t->stats, p + 8, sizeof t->stats);
  t->stats.size = sizeof t->stats;
  return t;
}

}  // namespace prt
