// The texel EXR through OpenEXR's own writer into memory (Imf::StdOSStream), then written by the
// output rule like every other output, so a failed write leaves the old file; and read back
// from the file's bytes in memory (Imf::StdISStream), every attribute and channel checked.
#include "io/texel_exr.hpp"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <ImfStringAttribute.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <vector>

#include "common/read_file.hpp"
#include "core/checked.hpp"
#include "common/exr_header.hpp"
#include "core/error.hpp"
#include "io/file.hpp"
#include "sh/sh.hpp"
#include "transport/transport.hpp"

namespace prt {

namespace {

const char* const kPrefix[3] = {"R.", "G.", "B."};

// The name of transport channel c's coefficient k: Tk (one channel) or R.Tk, G.Tk, B.Tk (three).
std::string channel_name(int channels, int c, size_t k) {
  return std::string(channels == 3 ? kPrefix[c] : "") + "T" + std::to_string(k);
}

}  // namespace

namespace {

// OpenEXR's output stream over a Sink: the chunks go out as OpenEXR finishes them; its one seek
// back, to fill in the table of chunk offsets after the header once the chunks are written,
// becomes a patch of those bytes (a seekable sink: a file's temporary, memory).
class SinkStream final : public Imf::OStream {
 public:
  explicit SinkStream(Sink& s) : Imf::OStream("texel transport"), sink_(s), base_(s.written()) {}
  void write(const char c[], int n) override {
    try {
      put(c, n);
    } catch (...) {
      // OpenEXR replaces the exception with its own (or drops it, in the destructor that writes
      // the table): kept here, so that the sink's own error (a full disk) is what is thrown.
      if (!error) error = std::current_exception();
      throw;
    }
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override {
    if (pos > sink_.written() - base_) throw std::runtime_error("seek past the end of the texel transport");
    pos_ = pos;
  }
  std::exception_ptr error;

 private:
  void put(const char c[], int n) {
    if (pos_ == sink_.written() - base_) {
      sink_.write(c, size_t(n));
    } else {
      // Within what is written (a patch), or running on past its end.
      const uint64_t end = sink_.written() - base_;
      const size_t in = size_t(std::min<uint64_t>(uint64_t(n), end - pos_));
      sink_.patch(base_ + pos_, c, in);
      if (in < size_t(n)) sink_.write(c + in, size_t(n) - in);
    }
    pos_ += uint64_t(n);
  }

  Sink& sink_;
  uint64_t base_;
  uint64_t pos_ = 0;
};

// Rows per writePixels call: the image goes out in blocks of whole ZIP chunks (16 rows).
constexpr int kBlockRows = 64;

}  // namespace

void write_texel_exr(Sink& sink, const prt_transport& t, int threads) {
  if (!sink.seekable()) {
    // A pipe or a device: the table of offsets precedes the chunks, so the image is made in
    // memory first.
    StringSink mem;
    write_texel_exr(mem, t, threads);
    sink.write(mem.str());
    return;
  }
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
  std::vector<std::string> names;
  for (int c = 0; c < t.channels; ++c)
    for (size_t i = 0; i < k; ++i) names.push_back(channel_name(t.channels, c, i));
  for (const std::string& n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
  header.channels().insert("coverage", Imf::Channel(Imf::FLOAT));
  Imf::FrameBuffer fb;
  // Slices straight into the transport ([texel][channel][k]): x stride one row of floats.
  const size_t xs = row * sizeof(float), ys = xs * size_t(w);
  for (size_t j = 0; j < names.size(); ++j)
    fb.insert(names[j], Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(t.data.data() + j)), xs, ys));
  fb.insert("coverage", Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(t.coverage.data())),
                                   sizeof(float), sizeof(float) * size_t(w)));
  SinkStream os(sink);
  try {
    // The chunks are compressed on OpenEXR's global thread pool when it has threads (the
    // caller's to set: Imf::setGlobalThreadCount); the bytes do not depend on it (each chunk is
    // compressed alone, and they are written in row order).
    {
      Imf::OutputFile file(os, header, std::max(0, threads));
      file.setFrameBuffer(fb);
      for (int y = 0; y < h; y += kBlockRows) file.writePixels(std::min(kBlockRows, h - y));
    }  // the destructor writes the table of offsets
  } catch (const std::exception& e) {
    if (os.error) std::rethrow_exception(os.error);
    fail(PRT_ERROR_INTERNAL, std::string("OpenEXR could not encode the texel transport: ") + e.what());
  }
  if (os.error) std::rethrow_exception(os.error);
}

std::string texel_exr_bytes(const prt_transport& t) {
  StringSink mem;
  write_texel_exr(mem, t, 0);
  return std::move(mem.text);
}

void write_texel_exr(const std::string& path, const prt_transport& t, int threads) {
  write_file(path, [&](Sink& sink) { write_texel_exr(sink, t, threads); });
}

namespace {

// A prt.* header attribute: present and of its type, else PRT_ERROR_BAD_INPUT naming both.
template <class Attr>
auto attribute(const Imf::Header& h, const std::string& what, const char* name, const char* type) {
  const Imf::Header::ConstIterator it = h.find(name);
  if (it == h.end())
    fail(PRT_ERROR_BAD_INPUT, what + ": no " + name + " header attribute (not a texel transport of prt_transport_write_exr?)");
  const Attr* a = dynamic_cast<const Attr*>(&it.attribute());
  if (!a)
    fail(PRT_ERROR_BAD_INPUT, what + ": the " + name + " header attribute is a " + it.attribute().typeName() + ", not " + type);
  return a->value();
}

// One line of an OpenEXR exception's message.
std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// Whether name is a transport channel's: T<digits>, or R., G. or B. before it.
bool transport_like(std::string n) {
  if (n.size() > 2 && n[1] == '.' && (n[0] == 'R' || n[0] == 'G' || n[0] == 'B')) n = n.substr(2);
  return n.size() > 1 && n[0] == 'T' && n.find_first_not_of("0123456789", 1) == std::string::npos;
}

std::unique_ptr<prt_transport> read_texel_stream(Imf::IStream& is, size_t file_bytes, const std::string& what) {
  auto bad = [&](const std::string& m) { fail(PRT_ERROR_BAD_INPUT, what + ": " + m); };
  Imf::InputFile file(is);
  const Imf::Header& h = file.header();
  const int order = attribute<Imf::IntAttribute>(h, what, "prt.order", "an int");
  const int channels = attribute<Imf::IntAttribute>(h, what, "prt.channels", "an int");
  const int per_channel = attribute<Imf::IntAttribute>(h, what, "prt.coefficients_per_channel", "an int");
  const std::string units = attribute<Imf::StringAttribute>(h, what, "prt.units", "a string");
  const std::string type = attribute<Imf::StringAttribute>(h, what, "prt.type", "a string");
  const int uv_set = attribute<Imf::IntAttribute>(h, what, "prt.uv_set", "an int");
  const int gutter = attribute<Imf::IntAttribute>(h, what, "prt.gutter", "an int");
  if (order < 0 || order > PRT_MAX_ORDER)
    bad("prt.order " + std::to_string(order) + " is outside 0.." + std::to_string(PRT_MAX_ORDER));
  if (channels != 1 && channels != 3) bad("prt.channels " + std::to_string(channels) + " is neither 1 nor 3");
  if (per_channel != sh_count(order))
    bad("prt.coefficients_per_channel " + std::to_string(per_channel) + " is not (prt.order + 1)^2 = " +
        std::to_string(sh_count(order)));
  if (units != "radiance" && units != "geometric") bad("prt.units \"" + units + "\" is neither radiance nor geometric");
  prt_transport_type tt = PRT_TRANSPORT_UNSHADOWED;
  if (type == transport_type_name(PRT_TRANSPORT_SHADOWED))
    tt = PRT_TRANSPORT_SHADOWED;
  else if (type == transport_type_name(PRT_TRANSPORT_INTERREFLECTED))
    tt = PRT_TRANSPORT_INTERREFLECTED;
  else if (type != transport_type_name(PRT_TRANSPORT_UNSHADOWED))
    bad("prt.type \"" + type + "\" is none of unshadowed, shadowed, interreflected");
  if (uv_set != 0 && uv_set != 1) bad("prt.uv_set " + std::to_string(uv_set) + " is neither 0 nor 1");
  if (gutter < 0 || gutter > 64) bad("prt.gutter " + std::to_string(gutter) + " is outside 0..64 (rings)");

  // The channels: exactly the transport's and coverage, each FLOAT at full resolution.
  const size_t k = size_t(per_channel), row = size_t(channels) * k;
  auto require_float = [&](const Imf::Channel& ch, const std::string& name) {
    if (ch.type != Imf::FLOAT) bad("channel " + name + " is not FLOAT");
    if (ch.xSampling != 1 || ch.ySampling != 1)
      bad("channel " + name + " is subsampled (" + std::to_string(ch.xSampling) + "x" + std::to_string(ch.ySampling) + ")");
  };
  for (int c = 0; c < channels; ++c)
    for (size_t i = 0; i < k; ++i) {
      const std::string name = channel_name(channels, c, i);
      const Imf::Channel* ch = h.channels().findChannel(name);
      if (!ch)
        bad("no channel " + name + " (prt.channels " + std::to_string(channels) + ", prt.coefficients_per_channel " +
            std::to_string(per_channel) + ")");
      require_float(*ch, name);
    }
  size_t found = 0;
  for (auto it = h.channels().begin(); it != h.channels().end(); ++it) found += transport_like(it.name());
  if (found != row)
    bad(std::to_string(found) + " transport channels, but prt.channels x prt.coefficients_per_channel is " +
        std::to_string(row));
  const Imf::Channel* cov = h.channels().findChannel("coverage");
  if (!cov) bad("no channel coverage");
  require_float(*cov, "coverage");
  for (auto it = h.channels().begin(); it != h.channels().end(); ++it)
    if (!transport_like(it.name()) && std::string(it.name()) != "coverage")
      bad(std::string("channel ") + it.name() + " is not a texel transport's (T<k>, R./G./B.T<k>, coverage)");

  // The data window, and before allocating for it the pixels the file can hold (as lib/image's
  // EXR reader: every chunk present, and at most 2^16 : 1 for a compressed file).
  const Imath::Box2i dw = h.dataWindow();
  const long long w = (long long)dw.max.x - dw.min.x + 1, hh = (long long)dw.max.y - dw.min.y + 1;
  if (w < 1 || hh < 1 || w > kMaxTexelSide || hh > kMaxTexelSide)
    bad("data window " + std::to_string(w) + " x " + std::to_string(hh) + " is outside 1.." +
        std::to_string(kMaxTexelSide) + " texels");
  if (uint64_t(w) * uint64_t(hh) > kMaxTexels)
    bad("data window " + std::to_string(w) + " x " + std::to_string(hh) + ": the texels exceed " +
        std::to_string(kMaxTexels));
  if (!file.isComplete()) bad("incomplete file (missing or truncated pixel data)");
  const double stored = double(w) * double(hh) * double(row + 1) * sizeof(float);
  const double ratio = h.compression() == Imf::NO_COMPRESSION ? 1.0 : h.compression() == Imf::RLE_COMPRESSION ? 128.0 : 65536.0;
  if (stored > ratio * double(file_bytes) + 4096.0)
    bad(std::to_string(w) + " x " + std::to_string(hh) + " texels cannot be stored in " + std::to_string(file_bytes) +
        " bytes (corrupt header)");

  auto t = std::make_unique<prt_transport>();
  t->order = order, t->channels = channels, t->type = tt, t->type_known = true;
  t->units = units == "geometric" ? PRT_UNITS_GEOMETRIC : PRT_UNITS_RADIANCE;
  t->texel_width = uint32_t(w), t->texel_height = uint32_t(hh);
  t->uv_set = uv_set, t->gutter = gutter;
  t->vertex_count = size_t(w) * size_t(hh);
  t->data.assign(checked_mul(t->vertex_count, row, "texel transport"), 0.0f);
  t->coverage.assign(t->vertex_count, 0.0f);
  Imf::FrameBuffer fb;
  // Slices straight into the transport ([texel][channel][k]), as the writer's; Slice::Make
  // offsets them by the data window's origin.
  const size_t xs = row * sizeof(float), ys = xs * size_t(w);
  for (int c = 0; c < channels; ++c)
    for (size_t i = 0; i < k; ++i)
      fb.insert(channel_name(channels, c, i),
                Imf::Slice::Make(Imf::FLOAT, t->data.data() + size_t(c) * k + i, dw, xs, ys));
  fb.insert("coverage", Imf::Slice::Make(Imf::FLOAT, t->coverage.data(), dw, sizeof(float), sizeof(float) * size_t(w)));
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);

  size_t baked = 0;
  for (size_t p = 0; p < t->vertex_count; ++p) {
    const std::string at = " at texel (" + std::to_string(p % size_t(w)) + ", " + std::to_string(p / size_t(w)) + ")";
    const float cv = t->coverage[p];
    if (cv != 0.0f && cv != 0.5f && cv != 1.0f) bad("coverage" + at + " is " + std::to_string(cv) + ", not 0, 0.5 or 1");
    baked += cv == 1.0f;
    for (size_t j = 0; j < row; ++j)
      if (!std::isfinite(t->data[p * row + j]))
        bad("channel " + channel_name(channels, int(j / k), j % k) + " is not finite" + at);
  }
  // What the file records of the bake: no rays, samples, times nor error.
  t->stats = prt_bake_stats{sizeof(prt_bake_stats)};
  t->stats.type = tt;
  t->stats.order = order;
  t->stats.vertices = baked;
  t->stats.estimated_error = -1.0;
  return t;
}

}  // namespace

std::unique_ptr<prt_transport> decode_texel_exr(const std::string& bytes, const std::string& what) {
  try {
    check_exr_header(bytes.data(), bytes.size(), what);  // OpenEXRCore first: Imf trusts the sizes
    Imf::StdISStream is;
    is.str(bytes);
    return read_texel_stream(is, bytes.size(), what);
  } catch (const Error&) {
    throw;  // ours, naming the file and the field
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    fail(PRT_ERROR_BAD_INPUT, what + ": cannot read it as OpenEXR: " + one_line(e.what()));
  }
}

std::unique_ptr<prt_transport> read_texel_exr(const std::string& path) {
  return decode_texel_exr(read_whole_file(path), path);
}

}  // namespace prt
