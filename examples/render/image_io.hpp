// Output images: linear radiance -> 8-bit sRGB, PNG (stb_image_write, from Debian's libstb),
// animated GIF (a small GIF89a encoder), and files that appear only when complete.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "prt.h"

namespace prt_render {

// The exact sRGB transfer curve of a linear value in [0, 1] (clamped).
double srgb_encode(double linear);

// 8-bit sRGB code of a linear value: round(255 * srgb(clamp(v * exposure, 0, 1))).
uint8_t srgb8(double linear);

// RGBA float pixels (row 0 at the top) times `exposure` -> RGB 8-bit sRGB.
std::vector<uint8_t> to_srgb8(const std::vector<float>& rgba, int width, int height, double exposure);

// PNG bytes of 8-bit RGB pixels.
std::string encode_png(const std::vector<uint8_t>& rgb, int width, int height);

// An animated GIF89a of equal-sized 8-bit RGB frames, looping forever, `delay_cs` hundredths of
// a second per frame. One palette for all frames: the colours themselves when there are at most
// 256 (lossless), else 256 by median cut with 4x4 ordered dithering.
std::string encode_gif(const std::vector<std::vector<uint8_t>>& frames, int width, int height, int delay_cs);

// Output files written through the library's output sets (prt.h "Writing outputs"): each is
// staged beside its name (links followed; a device or FIFO written directly) and moved into
// place by commit(), one set per folder, so a failed run leaves none of them; without commit()
// the destructor removes the temporaries.
class PendingFiles {
 public:
  PendingFiles() = default;
  PendingFiles(const PendingFiles&) = delete;
  PendingFiles& operator=(const PendingFiles&) = delete;
  ~PendingFiles();
  void add(const std::string& path, const std::string& bytes);  // throws naming the path
  void commit();

 private:
  std::vector<std::pair<std::string, prt_output_set*>> sets_;  // folder, its set
};

}  // namespace prt_render
