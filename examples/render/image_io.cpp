#include "image_io.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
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
  std::string bytes;
  auto append = [](void* ctx, void* data, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), size_t(size));
  };
  if (!stbi_write_png_to_func(append, &bytes, width, height, 3, rgb.data(), width * 3))
    throw std::runtime_error("PNG encoding failed");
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

namespace {

// GIF colours: all frames share one palette of at most 256 entries. With at most 256 distinct
// colours the palette is exactly those colours; otherwise median cut over a histogram of 6-bit-
// per-channel cells of the dithered pixels, and each used cell maps to its nearest entry.
constexpr int kBits = 6, kCells = 1 << (3 * kBits);

int channel_of(int cell, int axis) { return (cell >> (kBits * (2 - axis))) & ((1 << kBits) - 1); }

struct Palette {
  std::vector<uint8_t> rgb;          // entries x 3
  std::vector<uint8_t> cell_index;   // kCells -> entry (the used cells)
};

Palette median_cut(const std::vector<uint32_t>& hist) {
  struct Box {
    std::vector<int> cells;
    uint64_t weight = 0;
  };
  std::vector<Box> boxes(1);
  for (int c = 0; c < kCells; ++c)
    if (hist[size_t(c)]) {
      boxes[0].cells.push_back(c);
      boxes[0].weight += hist[size_t(c)];
    }
  while (boxes.size() < 256) {
    // Split the box with the largest range (times sqrt of its weight) along that channel, at
    // the weighted median.
    int best = -1, best_axis = 0;
    double best_score = 0;
    for (size_t i = 0; i < boxes.size(); ++i) {
      if (boxes[i].cells.size() < 2) continue;
      for (int axis = 0; axis < 3; ++axis) {
        int lo = 1 << kBits, hi = -1;
        for (int c : boxes[i].cells) lo = std::min(lo, channel_of(c, axis)), hi = std::max(hi, channel_of(c, axis));
        const double score = double(hi - lo) * std::sqrt(double(boxes[i].weight));
        if (score > best_score) best_score = score, best = int(i), best_axis = axis;
      }
    }
    if (best < 0) break;
    Box& b = boxes[size_t(best)];
    std::sort(b.cells.begin(), b.cells.end(),
              [&](int x, int y) { return channel_of(x, best_axis) < channel_of(y, best_axis); });
    uint64_t acc = 0;
    size_t cut = 1;
    for (; cut < b.cells.size(); ++cut) {
      acc += hist[size_t(b.cells[cut - 1])];
      if (2 * acc >= b.weight) break;
    }
    cut = std::min(cut, b.cells.size() - 1);
    // Cut between two values of the channel (both sides keep at least one cell).
    size_t up = cut, down = cut;
    while (up < b.cells.size() && channel_of(b.cells[up], best_axis) == channel_of(b.cells[up - 1], best_axis)) ++up;
    while (down > 1 && channel_of(b.cells[down], best_axis) == channel_of(b.cells[down - 1], best_axis)) --down;
    if (up < b.cells.size()) cut = up;
    else if (channel_of(b.cells[down], best_axis) != channel_of(b.cells[down - 1], best_axis)) cut = down;
    Box other;
    other.cells.assign(b.cells.begin() + long(cut), b.cells.end());
    b.cells.resize(cut);
    b.weight = 0;
    for (int c : b.cells) b.weight += hist[size_t(c)];
    for (int c : other.cells) other.weight += hist[size_t(c)];
    boxes.push_back(std::move(other));
  }
  const int half = 1 << (7 - kBits);  // a cell's centre, in 8-bit codes
  Palette p;
  for (const Box& b : boxes) {
    double sum[3] = {0, 0, 0};
    for (int c : b.cells)
      for (int a = 0; a < 3; ++a) sum[a] += double(hist[size_t(c)]) * ((channel_of(c, a) << (8 - kBits)) + half);
    for (int a = 0; a < 3; ++a) p.rgb.push_back(uint8_t(std::lround(b.weight ? sum[a] / double(b.weight) : 0)));
  }
  if (p.rgb.empty()) p.rgb = {0, 0, 0};
  p.cell_index.assign(kCells, 0);
  const size_t n = p.rgb.size() / 3;
  for (int c = 0; c < kCells; ++c) {
    if (!hist[size_t(c)]) continue;
    const int r = (channel_of(c, 0) << (8 - kBits)) + half, g = (channel_of(c, 1) << (8 - kBits)) + half,
              b = (channel_of(c, 2) << (8 - kBits)) + half;
    int best = 0, best_d = 1 << 30;
    for (size_t e = 0; e < n; ++e) {
      const int dr = r - p.rgb[3 * e], dg = g - p.rgb[3 * e + 1], db = b - p.rgb[3 * e + 2];
      const int d = 3 * dr * dr + 4 * dg * dg + 2 * db * db;
      if (d < best_d) best_d = d, best = int(e);
    }
    p.cell_index[size_t(c)] = uint8_t(best);
  }
  return p;
}

}  // namespace

std::string encode_gif(const std::vector<std::vector<uint8_t>>& frames, int width, int height, int delay_cs) {
  if (width > 65535 || height > 65535) throw std::runtime_error("GIF images are at most 65535 pixels wide");
  const size_t pixels = size_t(width) * height;

  // At most 256 distinct colours: an exact palette.
  std::vector<uint32_t> exact;  // sorted 0xRRGGBB
  for (const auto& f : frames) {
    for (size_t p = 0; p < pixels && exact.size() <= 256; ++p) {
      const uint32_t c = uint32_t(f[3 * p]) << 16 | uint32_t(f[3 * p + 1]) << 8 | f[3 * p + 2];
      auto it = std::lower_bound(exact.begin(), exact.end(), c);
      if (it == exact.end() || *it != c) exact.insert(it, c);
    }
    if (exact.size() > 256) break;
  }
  const bool use_exact = exact.size() <= 256;

  // Otherwise 4x4 ordered dithering of -2..+1 codes (half a 6-bit cell) before the cell lookup.
  static const int bayer[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
  auto dithered_cell = [&](const std::vector<uint8_t>& f, int x, int y) {
    const size_t p = 3 * (size_t(y) * width + x);
    const int t = bayer[y & 3][x & 3] / 4 - 2;
    auto ch = [&](int v) { return std::clamp(v + t, 0, 255) >> (8 - kBits); };
    return ch(f[p]) << (2 * kBits) | ch(f[p + 1]) << kBits | ch(f[p + 2]);
  };
  Palette pal;
  if (use_exact) {
    for (uint32_t c : exact) pal.rgb.insert(pal.rgb.end(), {uint8_t(c >> 16), uint8_t(c >> 8), uint8_t(c)});
  } else {
    std::vector<uint32_t> hist(kCells, 0);
    for (const auto& f : frames)
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) ++hist[size_t(dithered_cell(f, x, y))];
    pal = median_cut(hist);
  }

  std::string g = "GIF89a";
  put16(g, width);
  put16(g, height);
  g.push_back(char(0xF7));  // a global colour table of 256 entries, 8 bits per primary
  g.push_back(0);
  g.push_back(0);
  for (size_t i = 0; i < 256; ++i)
    for (int a = 0; a < 3; ++a) g.push_back(char(3 * i < pal.rgb.size() ? pal.rgb[3 * i + size_t(a)] : 0));
  // Loop forever (NETSCAPE2.0 application extension).
  g += std::string("\x21\xFF\x0BNETSCAPE2.0\x03\x01\x00\x00\x00", 19);
  std::vector<uint8_t> idx(pixels);
  for (const auto& f : frames) {
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const size_t p = size_t(y) * width + x;
        if (use_exact) {
          const uint32_t c = uint32_t(f[3 * p]) << 16 | uint32_t(f[3 * p + 1]) << 8 | f[3 * p + 2];
          idx[p] = uint8_t(std::lower_bound(exact.begin(), exact.end(), c) - exact.begin());
        } else {
          idx[p] = pal.cell_index[size_t(dithered_cell(f, x, y))];
        }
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
  for (const auto& s : sets_) prt_output_set_destroy(s.second);
}

void PendingFiles::add(const std::string& path, const std::string& bytes) {
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  prt_output_set* set = nullptr;
  for (const auto& s : sets_)
    if (s.first == dir) set = s.second;
  if (!set) {
    struct stat st;  // an image's folder must exist (output sets would create one level)
    if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
      throw std::runtime_error(path + ": cannot write: no folder " + dir);
    if (prt_output_set_create(nullptr, dir.c_str(), &set) != PRT_OK) throw std::runtime_error(prt_last_error(nullptr));
    sets_.emplace_back(dir, set);
  }
  const char* staged = nullptr;
  if (prt_output_set_stage(set, name.c_str(), &staged) != PRT_OK) throw std::runtime_error(prt_last_error(nullptr));
  FILE* f = std::fopen(staged, "wb");
  if (!f) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  errno = 0;
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() && std::fflush(f) == 0;
  const int e = errno;
  if (std::fclose(f) != 0 || !ok)
    throw std::runtime_error(path + ": cannot write: " + std::strerror(ok ? errno : e ? e : EIO));
}

void PendingFiles::commit() {
  for (const auto& s : sets_)
    if (prt_output_set_commit(s.second) != PRT_OK) throw std::runtime_error(prt_last_error(nullptr));
}

}  // namespace prt_render
