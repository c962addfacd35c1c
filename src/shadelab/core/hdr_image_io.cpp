// The high-dynamic-range writers of image_io.h: OpenEXR through the OpenEXR library and
// Radiance RGBE through stb_image_write. Both write through a stream of our own that checks
// every write and the close: OpenEXR's OutputFile writes its line offset table from its
// destructor and swallows any error there, and stb_image_write ignores fwrite's result.

#include <shadelab/core/image_io.h>

#include <shadelab/core/error.h>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <stb/stb_image_write.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace shadelab {

namespace fs = std::filesystem;

namespace {

// OpenEXR's output stream over an OutputFile. write() and seekp() throw on failure as
// Imf::OStream requires; the file keeps the failure for close() when OpenEXR swallows the
// exception (it writes its offset table from a destructor).
class ExrStream final : public Imf::OStream {
 public:
  ExrStream(OutputFile& file, const fs::path& target) : Imf::OStream(target.c_str()), m_file(file) {}
  void write(const char c[], int n) override {
    if (!m_file.tryWrite(c, std::size_t(n))) throw std::runtime_error("write failed");
  }
  std::uint64_t tellp() override { return m_file.tryTell(); }
  void seekp(std::uint64_t pos) override {
    if (!m_file.trySeek(pos)) throw std::runtime_error("seek failed");
  }

 private:
  OutputFile& m_file;
};

void addAttribute(Imf::Header& header, const ExrAttribute& a) {
  if (const auto* s = std::get_if<std::string>(&a.value)) header.insert(a.name, Imf::StringAttribute(*s));
  else if (const auto* i = std::get_if<int>(&a.value)) header.insert(a.name, Imf::IntAttribute(*i));
  else header.insert(a.name, Imf::FloatAttribute(std::get<float>(a.value)));
}

}  // namespace

void writeExr(const fs::path& path, const Image& image, const ExrOptions& options) {
  const int w = image.width(), h = image.height();
  SHADELAB_ASSERT(w > 0 && h > 0, "core::writeExr(): empty image");
  requireFinite(image, "writing '" + path.string() + "'");
  Imf::Header header(w, h);  // display and data window [0, w-1] x [0, h-1], y down: row 0 on top
  header.compression() = Imf::ZIP_COMPRESSION;
  header.lineOrder() = Imf::INCREASING_Y;
  // Linear Rec. 709 / sRGB primaries, D65 white: OpenEXR's default chromaticities, written
  // out so that readers need not assume them.
  Imf::addChromaticities(header, Imf::Chromaticities());
  for (const ExrAttribute& a : options.attributes) addAttribute(header, a);
  const Imf::PixelType type = options.pixelType == ExrPixelType::Half ? Imf::HALF : Imf::FLOAT;
  const char* names[4] = {"R", "G", "B", "A"};
  for (const char* n : names) header.channels().insert(n, Imf::Channel(type));

  std::vector<Imath::half> halves;
  Imf::FrameBuffer frame;
  if (type == Imf::HALF) {
    halves.resize(image.pixelCount() * 4);
    for (std::size_t i = 0; i < image.pixelCount(); ++i)
      for (int c = 0; c < 4; ++c) halves[4 * i + std::size_t(c)] = Imath::half(image.pixels()[i][c]);
    for (int c = 0; c < 4; ++c)
      frame.insert(names[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(halves.data() + c), 4 * sizeof(Imath::half),
                                        std::size_t(w) * 4 * sizeof(Imath::half)));
  } else {
    // OpenEXR's Slice takes a non-const base; it only reads from it when writing.
    char* base = const_cast<char*>(reinterpret_cast<const char*>(image.pixels().data()));
    for (int c = 0; c < 4; ++c)
      frame.insert(names[c], Imf::Slice(Imf::FLOAT, base + std::size_t(c) * sizeof(float), sizeof(glm::vec4),
                                        std::size_t(w) * sizeof(glm::vec4)));
  }

  writeFileAtomically(path, [&](const fs::path& tmp) {
    OutputFile file(tmp, path);
    try {
      ExrStream stream(file, path);
      Imf::OutputFile out(stream, header, 0);  // 0: no worker threads of OpenEXR's own
      out.setFrameBuffer(frame);
      out.writePixels(h);
    } catch (const std::exception& e) {
      if (!file.failed()) throw Error("cannot write '" + path.string() + "': " + e.what(), ErrorKind::BadInput);
    }
    file.close();  // throws for a failed write (also one OpenEXR swallowed), seek or close
  });
}

void writeHdr(const fs::path& path, const Image& image) {
  const int w = image.width(), h = image.height();
  SHADELAB_ASSERT(w > 0 && h > 0, "core::writeHdr(): empty image");
  requireFinite(image, "writing '" + path.string() + "'");
  // RGBE holds non-negative values below 2^127 (an exponent byte of at most 255); stb
  // converts to unsigned char without a check, so anything else is made representable.
  constexpr float kLargest = 1e38f;
  std::vector<float> rgb(image.pixelCount() * 3);
  for (std::size_t i = 0; i < image.pixelCount(); ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = image.pixels()[i][c];
      rgb[3 * i + std::size_t(c)] = v > 0.0f ? std::min(v, kLargest) : 0.0f;
    }
  writeFileAtomically(path, [&](const fs::path& tmp) {
    OutputFile file(tmp, path);
    const auto sink = [](void* context, void* data, int size) {
      static_cast<OutputFile*>(context)->tryWrite(data, std::size_t(std::max(size, 0)));
    };
    if (!stbi_write_hdr_to_func(sink, &file, w, h, 3, rgb.data()))
      throw Error("cannot write '" + path.string() + "': stb_image_write refused the image", ErrorKind::BadInput);
    file.close();
  });
}

}  // namespace shadelab
