#include <shadelab/environment/prefilter_cache.h>

#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/environment/spherical_harmonics.h>

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string_view>
#include <system_error>

namespace shadelab::environment {

namespace {

// Bump when what the file holds, or what the prefilter computes, changes.
constexpr std::uint32_t kFormatVersion = 2;
constexpr char kMagic[8] = {'S', 'L', 'P', 'R', 'E', 'F', 'L', 'T'};
// Every field of PrefilterSettings goes into the key (prefilterCacheKey): a new field must too.
static_assert(sizeof(PrefilterSettings) == 9 * 4, "PrefilterSettings changed: add its new field to the cache key");

// Little-endian integers and IEEE floats, whatever the host's byte order.
void put32(std::vector<unsigned char>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back((unsigned char)(v >> (8 * i)));
}
void put64(std::vector<unsigned char>& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back((unsigned char)(v >> (8 * i)));
}
void putFloats(std::vector<unsigned char>& out, const float* v, std::size_t count) {
  if constexpr (std::endian::native == std::endian::little) {
    const std::size_t at = out.size();
    out.resize(at + 4 * count);
    if (count > 0) std::memcpy(&out[at], v, 4 * count);
  } else {
    for (std::size_t i = 0; i < count; ++i) put32(out, std::bit_cast<std::uint32_t>(v[i]));
  }
}
std::uint32_t get32(const unsigned char* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t(p[i]) << (8 * i);
  return v;
}
std::uint64_t get64(const unsigned char* p) { return std::uint64_t(get32(p)) | (std::uint64_t(get32(p + 4)) << 32); }
void getFloats(const unsigned char* p, float* v, std::size_t count) {
  if constexpr (std::endian::native == std::endian::little) {
    if (count > 0) std::memcpy(v, p, 4 * count);
  } else {
    for (std::size_t i = 0; i < count; ++i) v[i] = std::bit_cast<float>(get32(p + 4 * i));
  }
}

// The payload: the layout (levelCount, atlasWidth, atlasHeight, levelSize[], levelY[]), the
// nine irradiance coefficients, the atlas.
constexpr std::size_t kLayoutInts = 3 + 2 * kMaxRadianceLevels;
std::size_t payloadSize(const PrefilteredRadiance& layout) {
  return 4 * kLayoutInts + 4 * 27 + 4 * std::size_t(layout.atlasWidth) * std::size_t(layout.atlasHeight) * 3;
}
void putLayout(std::vector<unsigned char>& out, const PrefilteredRadiance& r) {
  put32(out, std::uint32_t(r.levelCount));
  put32(out, std::uint32_t(r.atlasWidth));
  put32(out, std::uint32_t(r.atlasHeight));
  for (int s : r.levelSize) put32(out, std::uint32_t(s));
  for (int y : r.levelY) put32(out, std::uint32_t(y));
}

std::uint64_t rotl(std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

std::optional<std::vector<unsigned char>> readExactly(const std::filesystem::path& path, std::size_t size) {
  std::error_code ec;
  const std::uintmax_t actual = std::filesystem::file_size(path, ec);
  if (ec || actual != size) return std::nullopt;  // missing, or not this key's size: not worth reading
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes(size);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size))) return std::nullopt;
  return bytes;
}

// Writes `bytes` to a temporary file beside `path` and renames it over `path`; any failure
// leaves no file behind and is otherwise ignored (the cache is an optimization).
void writeAtomically(const std::filesystem::path& path, const std::vector<unsigned char>& bytes) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) return;
  try {
    writeFile(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  } catch (const Error&) {
  }
}

}  // namespace

std::uint64_t xxh64(const void* data, std::size_t size, std::uint64_t seed) {
  constexpr std::uint64_t P1 = 0x9E3779B185EBCA87ull, P2 = 0xC2B2AE3D27D4EB4Full, P3 = 0x165667B19E3779F9ull;
  constexpr std::uint64_t P4 = 0x85EBCA77C2B2AE63ull, P5 = 0x27D4EB2F165667C5ull;
  const auto round = [](std::uint64_t acc, std::uint64_t lane) { return rotl(acc + lane * P2, 31) * P1; };
  const auto merge = [&](std::uint64_t acc, std::uint64_t v) { return (acc ^ round(0, v)) * P1 + P4; };
  const unsigned char* p = static_cast<const unsigned char*>(data);
  const unsigned char* end = p + size;
  std::uint64_t h;
  if (size >= 32) {
    std::uint64_t v1 = seed + P1 + P2, v2 = seed + P2, v3 = seed, v4 = seed - P1;
    for (; end - p >= 32; p += 32) {
      v1 = round(v1, get64(p));
      v2 = round(v2, get64(p + 8));
      v3 = round(v3, get64(p + 16));
      v4 = round(v4, get64(p + 24));
    }
    h = rotl(v1, 1) + rotl(v2, 7) + rotl(v3, 12) + rotl(v4, 18);
    h = merge(merge(merge(merge(h, v1), v2), v3), v4);
  } else {
    h = seed + P5;
  }
  h += std::uint64_t(size);
  for (; end - p >= 8; p += 8) h = rotl(h ^ round(0, get64(p)), 27) * P1 + P4;
  if (end - p >= 4) {
    h = rotl(h ^ (std::uint64_t(get32(p)) * P1), 23) * P2 + P3;
    p += 4;
  }
  for (; p < end; ++p) h = rotl(h ^ (std::uint64_t(*p) * P5), 11) * P1;
  h ^= h >> 33;
  h *= P2;
  h ^= h >> 29;
  h *= P3;
  h ^= h >> 32;
  return h;
}

PrefilteredEnvironment prefilterEnvironment(const EquirectMap& map, const PrefilterSettings& settings) {
  PrefilteredEnvironment out;
  // The harmonics' projection (serial) beside the radiance levels (parallel).
  tbb::parallel_invoke([&] { out.irradiance = irradianceCoefficients(projectRadiance(map)); },
                       [&] { out.radiance = prefilterRadiance(map, settings); });
  return out;
}

std::optional<std::filesystem::path> prefilterCacheDirectory() {
  if (const char* dir = std::getenv("SHADELAB_CACHE_DIR")) {
    if (*dir == '\0') return std::nullopt;  // set but empty: off
    return std::filesystem::path(dir);
  }
  // The XDG Base Directory Specification ignores a relative $XDG_CACHE_HOME.
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg && std::filesystem::path(xdg).is_absolute())
    return std::filesystem::path(xdg) / "shadelab";
  if (const char* home = std::getenv("HOME"); home && *home) return std::filesystem::path(home) / ".cache" / "shadelab";
  return std::nullopt;
}

std::string PrefilterCacheKey::fileName() const {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)xxh64(bytes.data(), bytes.size()));
  return std::string("prefilter-") + hex + ".bin";
}

PrefilterCacheKey prefilterCacheKey(const EquirectMap& map, const PrefilterSettings& settings) {
  PrefilterCacheKey key;
  std::vector<unsigned char>& b = key.bytes;
  for (char c : kMagic) b.push_back((unsigned char)c);
  put32(b, kFormatVersion);
  const std::string version = SHADELAB_VERSION;
  put32(b, std::uint32_t(version.size()));
  for (char c : version) b.push_back((unsigned char)c);
  put32(b, std::uint32_t(map.width));
  put32(b, std::uint32_t(map.height));
  put64(b, xxh64(map.texels.data(), map.texels.size() * sizeof(float)));
  put32(b, std::uint32_t(settings.levelCount));
  put32(b, std::uint32_t(settings.baseSize));
  putFloats(b, &settings.texelsPerAlpha, 1);
  putFloats(b, &settings.sampledTexelsPerAlpha, 1);
  put32(b, std::uint32_t(settings.smallestLevel));
  putFloats(b, &settings.sourceTexelsPerAlpha, 1);
  put32(b, std::uint32_t(settings.samples));
  putFloats(b, &settings.mipBias, 1);
  put32(b, std::uint32_t(settings.coarsestMip));
  return key;
}

std::vector<unsigned char> encodePrefilterCache(const PrefilterCacheKey& key, const PrefilteredEnvironment& data) {
  std::vector<unsigned char> payload;
  payload.reserve(payloadSize(data.radiance));
  putLayout(payload, data.radiance);
  for (const glm::vec3& c : data.irradiance) {
    const float rgb[3] = {c.x, c.y, c.z};
    putFloats(payload, rgb, 3);
  }
  putFloats(payload, data.radiance.atlas.data(), data.radiance.atlas.size());
  std::vector<unsigned char> out = key.bytes;
  put64(out, payload.size());
  put64(out, xxh64(payload.data(), payload.size()));
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

std::optional<PrefilteredEnvironment> decodePrefilterCache(const unsigned char* data, std::size_t size,
                                                           const PrefilterCacheKey& key,
                                                           const PrefilteredRadiance& layout) {
  const std::size_t header = key.bytes.size() + 16, expected = payloadSize(layout);
  if (size != header + expected || std::memcmp(data, key.bytes.data(), key.bytes.size()) != 0) return std::nullopt;
  const unsigned char* payload = data + header;
  if (get64(data + key.bytes.size()) != expected || get64(data + key.bytes.size() + 8) != xxh64(payload, expected))
    return std::nullopt;
  std::vector<unsigned char> expectedLayout;
  putLayout(expectedLayout, layout);
  if (std::memcmp(payload, expectedLayout.data(), expectedLayout.size()) != 0) return std::nullopt;
  PrefilteredEnvironment out;
  out.radiance = layout;
  const unsigned char* p = payload + expectedLayout.size();
  for (glm::vec3& c : out.irradiance) {
    float rgb[3];
    getFloats(p, rgb, 3);
    p += sizeof rgb;
    if (!(std::isfinite(rgb[0]) && std::isfinite(rgb[1]) && std::isfinite(rgb[2]))) return std::nullopt;
    c = glm::vec3(rgb[0], rgb[1], rgb[2]);
  }
  out.radiance.atlas.resize(std::size_t(layout.atlasWidth) * std::size_t(layout.atlasHeight) * 3);
  getFloats(p, out.radiance.atlas.data(), out.radiance.atlas.size());
  for (float x : out.radiance.atlas)
    if (!(std::isfinite(x) && x >= 0.0f)) return std::nullopt;
  return out;
}

PrefilteredEnvironment cachedPrefilterEnvironment(const EquirectMap& map, const PrefilterSettings& settings,
                                                  const std::optional<std::filesystem::path>& directory, bool* cached) {
  if (cached) *cached = false;
  if (!directory) return prefilterEnvironment(map, settings);
  const PrefilterCacheKey key = prefilterCacheKey(map, settings);
  const PrefilteredRadiance layout = prefilterLayout(map, settings);
  const std::filesystem::path path = *directory / key.fileName();
  if (const auto bytes = readExactly(path, key.bytes.size() + 16 + payloadSize(layout)))
    if (auto hit = decodePrefilterCache(bytes->data(), bytes->size(), key, layout)) {
      if (cached) *cached = true;
      return std::move(*hit);
    }
  PrefilteredEnvironment out = prefilterEnvironment(map, settings);
  writeAtomically(path, encodePrefilterCache(key, out));
  return out;
}

}  // namespace shadelab::environment
