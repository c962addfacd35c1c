// Image files. PNG (8-bit, the values already encoded for display) through stb, and the
// Portable Float Map (PFM, linear float RGB, bottom row first as the format requires) for
// exact comparisons.
//
// Every output file is written to a temporary file beside the target ("<name>.tmp.<pid>")
// through an OutputFile, which checks every write and the close, and then renamed onto the
// target; so a failed run never leaves a partial file. The temporary file is removed on any
// failure, and also when SIGINT or SIGTERM ends the process while it exists. A failure
// throws Error(BadInput) "cannot write '<target>': <reason>" with the system's reason ("No
// space left on device", "Is a directory", "Permission denied").
#pragma once

#include <shadelab/core/image.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace shadelab {

enum class ImageFormat { Png, Pfm, Exr, Hdr };

// From the extension (.png, .pfm, .exr, .hdr; case-insensitive); throws Error(Usage) otherwise.
ImageFormat imageFormatFor(const std::filesystem::path& path);

// PNG: each channel quantized as round(clamp(v,0,1)*255); RGB, or RGBA when `withAlpha`.
void writePng(const std::filesystem::path& path, const Image& image, bool withAlpha = false);
// PFM: little-endian float RGB ("PF", scale -1).
void writePfm(const std::filesystem::path& path, const Image& image);
// By the extension; EXR as ExrOptions{} (half, no attributes).
void writeImage(const std::filesystem::path& path, const Image& image);
// Every writer (PNG, PFM, OpenEXR, Radiance HDR) refuses an image with a NaN or infinite
// channel: Error(Internal) naming the target and the first such pixel (requireFinite,
// core/image.h). No renderer may produce one.

// OpenEXR (https://openexr.com/en/latest/OpenEXRFileLayout.html): one part, scanline, ZIP
// compression (zlib, blocks of 16 lines), channels R, G, B, A of linear values as given
// (OpenEXR's convention is premultiplied alpha), the chromaticities attribute (Rec. 709
// primaries, D65) and `attributes` in the header. Through Debian's OpenEXR 3.1 library.
enum class ExrPixelType { Half, Float };
struct ExrAttribute {
  std::string name;
  std::variant<std::string, int, float> value;
};
struct ExrOptions {
  ExrPixelType pixelType = ExrPixelType::Half;  // half: 16-bit float, relative precision 2^-11
  std::vector<ExrAttribute> attributes;
};
void writeExr(const std::filesystem::path& path, const Image& image, const ExrOptions& options = {});
// Radiance RGBE (Greg Ward, "Real Pixels", Graphics Gems II, 1991), run-length encoded by
// stb_image_write: RGB only, 8-bit mantissas sharing an exponent, so each channel keeps
// about 1/128 of the pixel's largest channel. Negative values are written as 0, values
// above 1e38 as 1e38 (the format's range).
void writeHdr(const std::filesystem::path& path, const Image& image);

// Reads PNG (values/255, no decoding) or PFM; throws Error(BadInput) naming the file.
Image readImage(const std::filesystem::path& path);

// Runs `write(tmp)` then renames tmp (`path`.tmp.<pid>.<n>, unique to the call) onto
// `path`; removes tmp on any exception, and when
// SIGINT or SIGTERM ends the process meanwhile (a handler of the program's own for the
// signal runs first; the file is removed only when the signal goes on to end the process).
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& tmp)>& write);

// `bytes` as the whole content of `path`, atomically (text files: reports, CSV, JSON).
void writeFile(const std::filesystem::path& path, std::string_view bytes);

// A file opened for writing whose every write and whose close are checked: each failure
// throws Error(BadInput) "cannot write '<shown>': <reason>". For the `write` callbacks of
// writeFileAtomically (`shown` is then the target, not the temporary file). The first
// failure is kept: the try* calls, for callers that must not throw (an encoder's C
// callback, a library that swallows its stream's exceptions), skip everything after it,
// and close() reports it.
class OutputFile {
 public:
  OutputFile(const std::filesystem::path& path, const std::filesystem::path& shown);
  ~OutputFile();  // closes (unchecked) if close() was not reached
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(const void* data, std::size_t size);
  void write(std::string_view text) { write(text.data(), text.size()); }
  // False once any write, tell or seek has failed.
  bool tryWrite(const void* data, std::size_t size) noexcept;
  std::uint64_t tryTell() noexcept;  // 0 after a failure
  bool trySeek(std::uint64_t position) noexcept;
  bool failed() const { return m_error != 0; }
  // Flushes and closes; throws for a failure kept from before, or when either fails (a full
  // disk may show only here).
  void close();

 private:
  bool keep(bool ok) noexcept;  // records errno (EIO when it is 0) unless ok
  [[noreturn]] void fail(int error) const;
  std::FILE* m_file = nullptr;
  std::filesystem::path m_shown;
  int m_error = 0;
};

}  // namespace shadelab
