#include <shadelab/core/image_io.h>

#include <shadelab/core/error.h>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <mutex>
#include <string>

#include <signal.h>
#include <unistd.h>

namespace shadelab {

namespace fs = std::filesystem;

ImageFormat imageFormatFor(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".png") return ImageFormat::Png;
  if (ext == ".pfm") return ImageFormat::Pfm;
  if (ext == ".exr") return ImageFormat::Exr;
  if (ext == ".hdr") return ImageFormat::Hdr;
  throw Error("output '" + path.string() + "': unknown image format '" + ext + "' (expected .png, .pfm, .exr or .hdr)",
              ErrorKind::Usage);
}

namespace {

// ---- temporary files removed when a signal ends the process --------------------------
//
// A fixed table the handler can read without allocating: each slot holds the path of a
// temporary file being written. The handler installed for SIGINT and SIGTERM while any slot
// is in use lets a handler the program had installed decide first (the lab's sweep turns a
// first Ctrl-C into a flag and finishes the file); when the signal is to end the process it
// unlinks every listed file and re-raises the signal with its default action.

constexpr int kSignals[] = {SIGINT, SIGTERM};
constexpr std::size_t kMaxPending = 16;

struct PendingFile {
  std::atomic<bool> used{false};
  char path[4096] = {};
};
PendingFile g_pending[kMaxPending];
struct sigaction g_previous[std::size(kSignals)];
std::mutex g_pendingMutex;
int g_pendingCount = 0;  // under the mutex; the handler is installed while > 0

void removePendingFiles() {
  for (PendingFile& p : g_pending)
    if (p.used.load(std::memory_order_acquire)) ::unlink(p.path);
}

extern "C" void onTerminatingSignal(int sig) {
  const int saved = errno;
  const std::size_t k = sig == SIGINT ? 0 : 1;
  const struct sigaction& previous = g_previous[k];
  const bool siginfo = (previous.sa_flags & SA_SIGINFO) != 0;
  if (!siginfo && previous.sa_handler == SIG_IGN) {
    errno = saved;
    return;
  }
  if (siginfo || previous.sa_handler != SIG_DFL) {
    if (siginfo) previous.sa_sigaction(sig, nullptr, nullptr);
    else previous.sa_handler(sig);
    struct sigaction now {};
    ::sigaction(sig, nullptr, &now);
    // Still ours (or the program's): the process goes on and finishes the file.
    if ((now.sa_flags & SA_SIGINFO) != 0 || now.sa_handler != SIG_DFL) {
      errno = saved;
      return;
    }
  }
  removePendingFiles();
  ::signal(sig, SIG_DFL);
  ::raise(sig);  // delivered when this handler returns (the signal is blocked inside it)
  errno = saved;
}

// Lists `tmp` for removal by the signal handler while it lives.
class PendingFileGuard {
 public:
  explicit PendingFileGuard(const fs::path& tmp) {
    const std::string& s = tmp.native();
    if (s.size() >= sizeof(PendingFile::path)) return;  // too long to list; still removed on errors
    std::lock_guard lock(g_pendingMutex);
    for (std::size_t i = 0; i < kMaxPending; ++i) {
      PendingFile& p = g_pending[i];
      if (p.used.load(std::memory_order_relaxed)) continue;
      std::memcpy(p.path, s.c_str(), s.size() + 1);
      p.used.store(true, std::memory_order_release);
      m_slot = int(i);
      break;
    }
    if (m_slot < 0 || g_pendingCount++ > 0) return;
    for (std::size_t k = 0; k < std::size(kSignals); ++k) {
      struct sigaction action {};
      action.sa_handler = onTerminatingSignal;
      sigemptyset(&action.sa_mask);
      ::sigaction(kSignals[k], &action, &g_previous[k]);
    }
  }
  ~PendingFileGuard() {
    if (m_slot < 0) return;
    std::lock_guard lock(g_pendingMutex);
    g_pending[m_slot].used.store(false, std::memory_order_release);
    if (--g_pendingCount > 0) return;
    for (std::size_t k = 0; k < std::size(kSignals); ++k) {
      // Restored only where the handler is still ours (the program's may have replaced it).
      struct sigaction now {};
      ::sigaction(kSignals[k], nullptr, &now);
      if ((now.sa_flags & SA_SIGINFO) == 0 && now.sa_handler == onTerminatingSignal)
        ::sigaction(kSignals[k], &g_previous[k], nullptr);
    }
  }
  PendingFileGuard(const PendingFileGuard&) = delete;
  PendingFileGuard& operator=(const PendingFileGuard&) = delete;

 private:
  int m_slot = -1;
};

[[noreturn]] void cannotWrite(const fs::path& path, const std::string& reason) {
  throw Error("cannot write '" + path.string() + "': " + reason, ErrorKind::BadInput);
}

}  // namespace

OutputFile::OutputFile(const fs::path& path, const fs::path& shown) : m_shown(shown) {
  m_file = std::fopen(path.c_str(), "wb");
  if (!m_file) fail(errno);
}

OutputFile::~OutputFile() {
  if (m_file) std::fclose(m_file);
}

void OutputFile::fail(int error) const { cannotWrite(m_shown, error != 0 ? std::strerror(error) : "write error"); }

bool OutputFile::keep(bool ok) noexcept {
  if (!ok && m_error == 0) m_error = errno != 0 ? errno : EIO;
  return m_error == 0;
}

bool OutputFile::tryWrite(const void* data, std::size_t size) noexcept {
  SHADELAB_ASSERT(m_file, "OutputFile::tryWrite(): the file is closed");
  if (m_error != 0) return false;
  errno = 0;
  return keep(size == 0 || std::fwrite(data, 1, size, m_file) == size);
}

std::uint64_t OutputFile::tryTell() noexcept {
  SHADELAB_ASSERT(m_file, "OutputFile::tryTell(): the file is closed");
  if (m_error != 0) return 0;
  errno = 0;
  const off_t p = ::ftello(m_file);
  return keep(p >= 0) ? std::uint64_t(p) : 0;
}

bool OutputFile::trySeek(std::uint64_t position) noexcept {
  SHADELAB_ASSERT(m_file, "OutputFile::trySeek(): the file is closed");
  if (m_error != 0) return false;
  errno = 0;
  return keep(::fseeko(m_file, off_t(position), SEEK_SET) == 0);
}

void OutputFile::write(const void* data, std::size_t size) {
  if (!tryWrite(data, size)) fail(m_error);
}

void OutputFile::close() {
  SHADELAB_ASSERT(m_file, "OutputFile::close(): the file is closed");
  if (m_error != 0) {
    std::fclose(m_file);
    m_file = nullptr;
    fail(m_error);
  }
  errno = 0;
  const bool flushed = std::fflush(m_file) == 0 && !std::ferror(m_file);
  const int flushError = errno;
  errno = 0;
  const bool closed = std::fclose(m_file) == 0;
  m_file = nullptr;
  if (!flushed) fail(flushError);
  if (!closed) fail(errno);
}

void writeFileAtomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  // Unique to the process and the call: two threads may write the same file (a cache entry).
  static std::atomic<unsigned> calls{0};
  fs::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(calls++);
  const PendingFileGuard pending(tmp);  // listed until it is renamed or removed below
  try {
    write(tmp);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) cannotWrite(path, ec.message());
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void writeFile(const fs::path& path, std::string_view bytes) {
  writeFileAtomically(path, [&](const fs::path& tmp) {
    OutputFile out(tmp, path);
    out.write(bytes);
    out.close();
  });
}

void writePng(const fs::path& path, const Image& image, bool withAlpha) {
  requireFinite(image, "writing '" + path.string() + "'");
  const int channels = withAlpha ? 4 : 3;
  std::vector<std::uint8_t> bytes(image.pixelCount() * std::size_t(channels));
  std::size_t i = 0;
  for (const glm::vec4& p : image.pixels())
    for (int c = 0; c < channels; ++c) bytes[i++] = std::uint8_t(std::lround(std::clamp(p[c], 0.0f, 1.0f) * 255.0f));
  writeFileAtomically(path, [&](const fs::path& tmp) {
    OutputFile out(tmp, path);
    // stb encodes into memory and hands the bytes over; a failed write is kept and reported
    // by close() (an exception must not unwind through stb's C code, which would leak its
    // buffer).
    const auto put = [](void* context, void* data, int size) {
      static_cast<OutputFile*>(context)->tryWrite(data, std::size_t(std::max(size, 0)));
    };
    const int ok = stbi_write_png_to_func(put, &out, image.width(), image.height(), channels, bytes.data(),
                                          image.width() * channels);
    if (ok == 0 && !out.failed()) cannotWrite(path, "the PNG encoder failed (out of memory)");
    out.close();
  });
}

void writePfm(const fs::path& path, const Image& image) {
  requireFinite(image, "writing '" + path.string() + "'");
  writeFileAtomically(path, [&](const fs::path& tmp) {
    OutputFile out(tmp, path);
    out.write("PF\n" + std::to_string(image.width()) + " " + std::to_string(image.height()) + "\n-1\n");
    std::vector<float> row(std::size_t(image.width()) * 3);
    for (int y = image.height() - 1; y >= 0; --y) {  // PFM stores the bottom row first
      for (int x = 0; x < image.width(); ++x)
        for (int c = 0; c < 3; ++c) row[std::size_t(x) * 3 + std::size_t(c)] = image.at(x, y)[c];
      out.write(row.data(), row.size() * sizeof(float));
    }
    out.close();
  });
}

void writeImage(const fs::path& path, const Image& image) {
  switch (imageFormatFor(path)) {
    case ImageFormat::Png: writePng(path, image); break;
    case ImageFormat::Pfm: writePfm(path, image); break;
    case ImageFormat::Exr: writeExr(path, image); break;
    case ImageFormat::Hdr: writeHdr(path, image); break;
  }
}

namespace {

Image readPfm(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open '" + path.string() + "'");
  std::string magic;
  int w = 0, h = 0;
  float scale = 0;
  in >> magic >> w >> h >> scale;
  in.get();
  const int channels = magic == "PF" ? 3 : magic == "Pf" ? 1 : 0;
  if (!in || channels == 0 || w <= 0 || h <= 0 || w > 65536 || h > 65536 || scale == 0)
    throw Error("'" + path.string() + "': not a valid PFM header (expected PF or Pf, size, scale)");
  if (scale > 0) throw Error("'" + path.string() + "': big-endian PFM is not supported");
  Image image(w, h, glm::vec4(0, 0, 0, 1));
  std::vector<float> row(std::size_t(w) * std::size_t(channels));
  for (int y = h - 1; y >= 0; --y) {
    if (!in.read(reinterpret_cast<char*>(row.data()), std::streamsize(row.size() * sizeof(float))))
      throw Error("'" + path.string() + "': truncated PFM data");
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        image.at(x, y)[c] = row[std::size_t(x) * std::size_t(channels) + std::size_t(channels == 3 ? c : 0)];
  }
  return image;
}

}  // namespace

Image readImage(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".pfm") return readPfm(path);
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 4);
  if (!data) throw Error("cannot read image '" + path.string() + "': " + stbi_failure_reason());
  Image image(w, h);
  for (std::size_t i = 0; i < image.pixelCount(); ++i)
    image.pixels()[i] = glm::vec4(data[4 * i], data[4 * i + 1], data[4 * i + 2], data[4 * i + 3]) / 255.0f;
  stbi_image_free(data);
  return image;
}

}  // namespace shadelab
