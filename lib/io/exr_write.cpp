// The texel EXR through OpenEXR's own writer into memory (Imf::StdOSStream), then written by the
// output rule like every other output, so a failed write leaves the old file.
#include "io/exr_write.hpp"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIntAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <ImfStringAttribute.h>

#include <exception>
#include <vector>

#include "core/error.hpp"
#include "io/file.hpp"
#include "sh/sh.hpp"
#include "transport/transport.hpp"

namespace prt {

std::string texel_exr_bytes(const prt_transport& t) {
  const int w = int(t.texel_width), h = int(t.texel_height);
  const size_t k = size_t(sh_count(t.order)), row = size_t(t.channels) * k;
  Imf::Header header(w, h);
  header.compression() = Imf::ZIP_COMPRESSION;
  header.insert("prt.order", Imf::IntAttribute(t.order));
  header.insert("prt.channels", Imf::IntAttribute(t.channels));
  header.insert("prt.coefficients_per_channel", Imf::IntAttribute(int(k)));
  header.insert("prt.units", Imf::StringAttribute(t.units == PRT_UNITS_GEOMETRIC ? "geometric" : "radiance"));
  header.insert("prt.type", Imf::StringAttribute(transport_type_name(t.type)));
  header.insert("prt.uv_set", Imf::IntAttribute(t.uv_set));
  header.insert("prt.gutter", Imf::IntAttribute(t.gutter));
  static const char* kPrefix[3] = {"R.", "G.", "B."};
  std::vector<std::string> names;
  for (int c = 0; c < t.channels; ++c)
    for (size_t i = 0; i < k; ++i)
      names.push_back(std::string(t.channels == 3 ? kPrefix[c] : "") + "T" + std::to_string(i));
  for (const std::string& n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
  header.channels().insert("coverage", Imf::Channel(Imf::FLOAT));
  Imf::FrameBuffer fb;
  // Slices straight into the transport ([texel][channel][k]): x stride one row of floats.
  const size_t xs = row * sizeof(float), ys = xs * size_t(w);
  for (size_t j = 0; j < names.size(); ++j)
    fb.insert(names[j], Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(t.data.data() + j)), xs, ys));
  fb.insert("coverage", Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(t.coverage.data())),
                                   sizeof(float), sizeof(float) * size_t(w)));
  try {
    Imf::StdOSStream os;
    {
      Imf::OutputFile file(os, header);
      file.setFrameBuffer(fb);
      file.writePixels(h);
    }
    return os.str();
  } catch (const std::exception& e) {
    fail(PRT_ERROR_INTERNAL, std::string("OpenEXR could not encode the texel transport: ") + e.what());
  }
}

void write_texel_exr(const std::string& path, const prt_transport& t) { write_file(path, texel_exr_bytes(t)); }

}  // namespace prt
