#include <shadelab/environment/environment_file.h>

#include <shadelab/core/error.h>

#include <Iex.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <stb/stb_image.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>

namespace shadelab::environment {

namespace {

[[noreturn]] void fail(const std::string& name, const std::string& reason) { throw Error(name + ": " + reason); }

std::string sizeText(std::uint64_t w, std::uint64_t h) { return std::to_string(w) + " x " + std::to_string(h); }

void checkSize(const std::string& name, std::int64_t w, std::int64_t h, const EnvironmentLimits& limits) {
  if (w <= 0 || h <= 0) fail(name, "declares an empty image (" + std::to_string(w) + " x " + std::to_string(h) + ")");
  if (w > limits.maxSide || h > limits.maxSide || std::uint64_t(w) * std::uint64_t(h) > limits.maxTexels)
    fail(name, sizeText(std::uint64_t(w), std::uint64_t(h)) + " texels exceed the limit of " +
                   std::to_string(limits.maxSide) + " per side and " + std::to_string(limits.maxTexels) +
                   " texels in all");
}

// ---- Radiance RGBE ----------------------------------------------------------------------

// The header as stb_image reads it: lines up to the first empty one, then the resolution
// line "-Y <height> +X <width>" (the only orientation it reads). Returns false when there is
// no such line; `dataStart` is the offset just past that line; `truncated` is set when the
// file ends before that line does.
bool radianceSize(const unsigned char* data, std::size_t size, long& width, long& height, std::size_t& dataStart,
                  bool& truncated) {
  const std::size_t limit = std::min<std::size_t>(size, 64 * 1024);
  for (std::size_t i = 0; i + 1 < limit; ++i) {
    if (data[i] != '\n' || data[i + 1] != '\n') continue;
    const std::size_t start = i + 2;
    const auto* lineEnd =
        static_cast<const unsigned char*>(std::memchr(data + start, '\n', size - std::min(size, start)));
    dataStart = lineEnd ? std::size_t(lineEnd - data) + 1 : size;
    truncated = lineEnd == nullptr;
    const std::string line(reinterpret_cast<const char*>(data) + std::min(start, size),
                           reinterpret_cast<const char*>(data) + std::min(dataStart, start + 64));
    if (line.compare(0, 3, "-Y ") != 0) return false;
    char* rest = nullptr;
    height = std::strtol(line.c_str() + 3, &rest, 10);
    while (*rest == ' ') ++rest;
    if (std::strncmp(rest, "+X ", 3) != 0) return false;
    width = std::strtol(rest + 3, nullptr, 10);
    return !truncated;
  }
  // No blank line: a file cut inside its header, unless a resolution line came without one.
  const std::string header(reinterpret_cast<const char*>(data), limit);
  truncated = size <= 64 * 1024 && header.find("\n-Y ") == std::string::npos;
  return false;
}

// Walks the pixel data as stb_image's decoder will (flat RGBE below 8 or from 32768 texels
// a side, else new-style run-length scanlines; a scanline that is not run-length encoded
// makes stb read the whole image flat from there) and names the first problem: stb pads a
// truncated file with zeros and loops forever on a run of length 0, so only data that
// passes here reaches it.
void checkRadianceData(const unsigned char* p, std::size_t n, long width, long height, const std::string& name) {
  const std::uint64_t texels = std::uint64_t(width) * std::uint64_t(height);
  const auto truncated = [&] {
    fail(name, "truncated: the Radiance data ends before its " + sizeText(std::uint64_t(width), std::uint64_t(height)) +
                   " texels");
  };
  if (width < 8 || width >= 32768) {
    if (n / 4 < texels) truncated();
    return;
  }
  std::size_t pos = 0;
  for (long row = 0; row < height; ++row) {
    if (n - pos < 4) truncated();
    if (p[pos] != 2 || p[pos + 1] != 2 || (p[pos + 2] & 0x80)) {
      if ((n - pos) / 4 < texels) truncated();
      return;
    }
    const long length = (long(p[pos + 2]) << 8) | long(p[pos + 3]);
    if (length != width)
      fail(name, "malformed Radiance data: scanline " + std::to_string(row) + " declares " + std::to_string(length) +
                     " texels, not " + std::to_string(width));
    pos += 4;
    for (int channel = 0; channel < 4; ++channel)
      for (long i = 0; i < width;) {
        if (pos >= n) truncated();
        long count = p[pos++];
        const bool run = count > 128;
        if (run) count -= 128;
        if (count == 0 || count > width - i)
          fail(name, "malformed Radiance data: scanline " + std::to_string(row) + " has a run of " +
                         std::to_string(count) + " texels where " + std::to_string(width - i) + " remain");
        const std::size_t bytes = run ? 1 : std::size_t(count);
        if (n - pos < bytes) truncated();
        pos += bytes;
        i += count;
      }
  }
}

struct StbFree {
  void operator()(float* p) const { stbi_image_free(p); }
};

EquirectMap decodeRadiance(const unsigned char* data, std::size_t size, const std::string& name,
                           const EnvironmentLimits& limits) {
  long width = 0, height = 0;
  std::size_t dataStart = 0;
  bool truncated = false;
  if (!radianceSize(data, size, width, height, dataStart, truncated)) {
    if (truncated) fail(name, "truncated: the file ends inside the Radiance header");
    fail(name, "malformed Radiance header: expected a blank line, then a resolution line \"-Y <height> +X <width>\"");
  }
  checkSize(name, width, height, limits);
  checkRadianceData(data + dataStart, size - dataStart, width, height, name);
  if (size > std::size_t(std::numeric_limits<int>::max())) fail(name, "is too large for the Radiance reader (2 GiB)");
  int w = 0, h = 0, channels = 0;
  std::unique_ptr<float, StbFree> pixels(stbi_loadf_from_memory(data, int(size), &w, &h, &channels, 3));
  if (!pixels) fail(name, std::string("cannot decode the Radiance data: ") + stbi_failure_reason());
  if (w != width || h != height) fail(name, "cannot decode the Radiance data: its size is inconsistent");
  EquirectMap map(w, h);
  std::copy(pixels.get(), pixels.get() + map.texels.size(), map.texels.begin());
  return map;
}

// ---- OpenEXR ------------------------------------------------------------------------------

class MemoryStream : public Imf::IStream {
 public:
  MemoryStream(const unsigned char* data, std::size_t size, const std::string& name)
      : Imf::IStream(name.c_str()), m_data(data), m_size(size) {}

  bool read(char c[], int n) override {
    if (n < 0 || m_pos > m_size || std::size_t(n) > m_size - m_pos)
      throw Iex::InputExc("truncated: the file ends inside the data it declares");
    std::memcpy(c, m_data + m_pos, std::size_t(n));
    m_pos += std::size_t(n);
    return m_pos < m_size;
  }
  uint64_t tellg() override { return m_pos; }
  void seekg(uint64_t pos) override { m_pos = std::size_t(std::min<uint64_t>(pos, m_size + 1)); }

 private:
  const unsigned char* m_data;
  std::size_t m_size;
  std::size_t m_pos = 0;
};

EquirectMap decodeExr(const unsigned char* data, std::size_t size, const std::string& name,
                      const EnvironmentLimits& limits) {
  // OpenEXR checks every header it reads against these before allocating its tables.
  // (Process-wide settings: the default limits; checkSize applies the caller's.)
  static std::once_flag once;
  std::call_once(once, [] {
    const EnvironmentLimits defaults;
    Imf::Header::setMaxImageSize(defaults.maxSide, defaults.maxSide);
    Imf::Header::setMaxTileSize(defaults.maxSide, defaults.maxSide);
  });
  try {
    MemoryStream stream(data, size, name);
    Imf::InputFile file(stream);
    const Imf::Header& header = file.header();
    const Imath::Box2i dw = header.dataWindow();
    const std::int64_t w = std::int64_t(dw.max.x) - dw.min.x + 1;
    const std::int64_t h = std::int64_t(dw.max.y) - dw.min.y + 1;
    checkSize(name, w, h, limits);
    const Imf::ChannelList& channels = header.channels();
    const bool rgb = channels.findChannel("R") && channels.findChannel("G") && channels.findChannel("B");
    const bool grey = channels.findChannel("Y") != nullptr;
    if (!rgb && !grey) fail(name, "has neither R, G, B channels nor a Y channel (an environment map needs radiance)");
    for (auto it = channels.begin(); it != channels.end(); ++it) {
      const std::string c = it.name();
      if ((c == "R" || c == "G" || c == "B" || c == "Y") &&
          (it.channel().xSampling != 1 || it.channel().ySampling != 1))
        fail(name, "channel " + c + " is subsampled; only full-resolution channels are read");
    }
    EquirectMap map{int(w), int(h)};
    // The frame buffer's base is offset so that texel (dw.min.x, dw.min.y) lands at [0].
    char* base =
        reinterpret_cast<char*>(map.texels.data()) -
        (std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(w)) * std::ptrdiff_t(3 * sizeof(float));
    const std::size_t xStride = 3 * sizeof(float), yStride = xStride * std::size_t(w);
    Imf::FrameBuffer frame;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < (rgb ? 3 : 1); ++c)
      frame.insert(rgb ? names[c] : "Y",
                   Imf::Slice(Imf::FLOAT, base + std::ptrdiff_t(c) * std::ptrdiff_t(sizeof(float)), xStride, yStride, 1,
                              1, 0.0));
    file.setFrameBuffer(frame);
    file.readPixels(dw.min.y, dw.max.y);
    if (!rgb)  // luminance only: grey
      for (std::size_t i = 0; i < map.texels.size(); i += 3) map.texels[i + 1] = map.texels[i + 2] = map.texels[i];
    // EXR's y grows downward from the data window's top: row 0 is already the top row.
    return map;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail(name, std::string("cannot read the OpenEXR data: ") + e.what());
  }
}

// Non-finite texels are an error; negative ones are clamped (with one warning).
void checkTexels(EquirectMap& map, const std::string& name, std::vector<std::string>& warnings) {
  std::size_t negative = 0, first = 0;
  for (std::size_t i = 0; i < map.texels.size(); ++i) {
    float& x = map.texels[i];
    if (!std::isfinite(x)) {
      const std::size_t texel = i / 3;
      fail(name, "texel (" + std::to_string(texel % std::size_t(map.width)) + ", " +
                     std::to_string(texel / std::size_t(map.width)) + ") channel " + "RGB"[i % 3] + " is " +
                     (std::isnan(x) ? "NaN" : "infinite") + "; an environment map needs finite radiance");
    }
    if (x < 0.0f) {
      if (negative++ == 0) first = i / 3;
      x = 0.0f;
    }
  }
  if (negative > 0)
    warnings.push_back(name + ": " + std::to_string(negative) + " negative texel value" + (negative == 1 ? "" : "s") +
                       " clamped to 0 (the first at texel (" + std::to_string(first % std::size_t(map.width)) + ", " +
                       std::to_string(first / std::size_t(map.width)) + "))");
}

}  // namespace

DecodedEnvironment decodeEnvironment(const unsigned char* data, std::size_t size, const std::string& name,
                                     const EnvironmentLimits& limits) {
  DecodedEnvironment out;
  static const unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
  if (size >= 4 && std::memcmp(data, kExrMagic, 4) == 0) {
    out.map = decodeExr(data, size, name, limits);
  } else if (size >= 2 && data[0] == '#' && data[1] == '?') {
    out.map = decodeRadiance(data, size, name, limits);
  } else {
    fail(name, size == 0 ? "is empty" : "is neither a Radiance .hdr (\"#?RADIANCE\") nor an OpenEXR file");
  }
  checkTexels(out.map, name, out.warnings);
  return out;
}

std::vector<unsigned char> readEnvironmentBytes(const std::filesystem::path& path, const EnvironmentLimits& limits) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    fail(path.string(), "is a folder, expected an environment map (.hdr, .exr)");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) fail(path.string(), "cannot open the environment map");
  const std::streamoff size = in.tellg();
  if (size < 0) fail(path.string(), "cannot read the environment map");
  if (std::uint64_t(size) > limits.maxFileBytes)
    fail(path.string(), std::to_string(size) + " bytes exceed the limit of " + std::to_string(limits.maxFileBytes));
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    fail(path.string(), "cannot read the environment map");
  return bytes;
}

}  // namespace shadelab::environment
