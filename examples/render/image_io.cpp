#include "image_io.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

// The implementation comes from Debian's libstb (linked as -lstb).
#include <stb_image_write.h>

namespace prt_render {

double srgb_encode(double v) {
  if (!(v > 0)) return 0;
  if (v >= 1) return 1;
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

uint8_t srgb8(double linear) { return uint8_t(std::lround(255.0 * srgb_encode(linear))); }

std::vector<uint8_t> to_srgb8(const std::vector<float>& rgba, int width, int height, double exposure) {
  std::vector<uint8_t> out(size_t(width) * height * 3);
  for (size_t i = 0; i < size_t(width) * height; ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = srgb8(double(rgba[4 * i + c]) * exposure);
  return out;
}

std::string encode_png(const std::vector<uint8_t>& rgb, int width, int height) {
  int len = 0;
  unsigned char* png = stbi_write_png_to_mem(rgb.data(), width * 3, width, height, 3, &len);
  if (!png) throw std::runtime_error("PNG encoding failed");
  std::string bytes(reinterpret_cast<const char*>(png), size_t(len));
  STBIW_FREE(png);
  return bytes;
}

namespace {

// LZW for GIF: variable-width codes, LSB first, packed into 255-byte sub-blocks.
struct BitWriter {
  std::string data;
  uint32_t acc = 0;
  int bits = 0;
  void put(uint32_t code, int width) {
    acc |= code << bits;
    bits += width;
    while (bits >= 8) {
      data.push_back(char(acc & 0xff));
      acc >>= 8;
      bits -= 8;
    }
  }
  void flush() {
    if (bits > 0) data.push_back(char(acc & 0xff));
    acc = 0;
    bits = 0;
  }
};

std::string lzw(const std::vector<uint8_t>& indices) {
  const int min_size = 8;
  const uint32_t clear = 1u << min_size, eoi = clear + 1;
  // Dictionary as a trie: next[code * 256 + byte] = code of (string + byte), 0 = none.
  std::vector<uint16_t> next(4096 * 256, 0);
  BitWriter w;
  int width = min_size + 1;
  uint32_t next_code = eoi + 1;
  w.put(clear, width);
  if (indices.empty()) {
    w.put(eoi, width);
    w.flush();
    return w.data;
  }
  uint32_t cur = indices[0];
  for (size_t i = 1; i < indices.size(); ++i) {
    const uint8_t b = indices[i];
    const uint16_t n = next[cur * 256 + b];
    if (n) {
      cur = n;
      continue;
    }
    w.put(cur, width);
    if (next_code < 4096) {
      next[cur * 256 + b] = uint16_t(next_code);
      // The decoder widens its codes once the table reaches 2^width entries.
      if (next_code == (1u << width) && width < 12) ++width;
      ++next_code;
    } else {
      w.put(clear, width);
      std::fill(next.begin(), next.end(), 0);
      width = min_size + 1;
      next_code = eoi + 1;
    }
    cur = b;
  }
  w.put(cur, width);
  // The decoder adds its entry for the code before `cur` on reading it, and widens its codes
  // when that fills 2^width entries: the end-of-information code must follow at that width.
  if (next_code < 4096 && next_code == (1u << width) && width < 12) ++width;
  w.put(eoi, width);
  w.flush();
  return w.data;
}

void put16(std::string& s, int v) {
  s.push_back(char(v & 0xff));
  s.push_back(char((v >> 8) & 0xff));
}

}  // namespace

std::string encode_gif(const std::vector<std::vector<uint8_t>>& frames, int width, int height, int delay_cs) {
  if (width > 65535 || height > 65535) throw std::runtime_error("GIF images are at most 65535 pixels wide");
  std::string g = "GIF89a";
  put16(g, width);
  put16(g, height);
  g.push_back(char(0xF7));  // global colour table of 256 entries, 8 bits per primary
  g.push_back(0);
  g.push_back(0);
  // The palette: index r*42 + g*6 + b for r, b in 0..5 and g in 0..6; the rest black.
  for (int i = 0; i < 256; ++i) {
    int r = 0, gg = 0, b = 0;
    if (i < 252) {
      r = (i / 42) * 255 / 5;
      gg = ((i / 6) % 7) * 255 / 6;
      b = (i % 6) * 255 / 5;
    }
    g.push_back(char(r));
    g.push_back(char(gg));
    g.push_back(char(b));
  }
  // Loop forever (NETSCAPE2.0 application extension).
  g += std::string("\x21\xFF\x0BNETSCAPE2.0\x03\x01\x00\x00\x00", 19);
  static const int bayer[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
  std::vector<uint8_t> idx(size_t(width) * height);
  for (const auto& f : frames) {
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const size_t p = size_t(y) * width + x;
        const double t = (bayer[y & 3][x & 3] + 0.5) / 16.0;  // dither threshold in (0, 1)
        auto q = [&](int v, int levels) {
          const double s = v / 255.0 * (levels - 1);
          int l = int(std::floor(s));
          if (s - l > t) ++l;
          return std::min(l, levels - 1);
        };
        idx[p] = uint8_t(q(f[3 * p], 6) * 42 + q(f[3 * p + 1], 7) * 6 + q(f[3 * p + 2], 6));
      }
    // Graphic control extension: disposal 1 (leave the frame; each frame covers the image),
    // the delay, no transparent colour.
    g += std::string("\x21\xF9\x04\x04", 4);
    put16(g, delay_cs);
    g.push_back(0);
    g.push_back(0);
    g.push_back(0x2C);  // image descriptor
    put16(g, 0);
    put16(g, 0);
    put16(g, width);
    put16(g, height);
    g.push_back(0);
    g.push_back(8);  // LZW minimum code size
    const std::string data = lzw(idx);
    for (size_t i = 0; i < data.size(); i += 255) {
      const size_t n = std::min<size_t>(255, data.size() - i);
      g.push_back(char(n));
      g.append(data, i, n);
    }
    g.push_back(0);
  }
  g.push_back(0x3B);
  return g;
}

PendingFiles::~PendingFiles() {
  for (const auto& f : files_) std::remove(f.first.c_str());
}

void PendingFiles::add(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  files_.emplace_back(tmp, path);
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const int e = errno;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error(path + ": write failed: " + std::strerror(ok ? errno : e));
}

void PendingFiles::commit() {
  for (size_t i = 0; i < files_.size(); ++i) {
    if (std::rename(files_[i].first.c_str(), files_[i].second.c_str()) != 0) {
      const std::string msg = files_[i].second + ": cannot rename into place: " + std::strerror(errno);
      files_.erase(files_.begin(), files_.begin() + long(i));
      throw std::runtime_error(msg);
    }
  }
  files_.clear();
}

}  // namespace prt_render
