// The prefiltered data of an environment (its spherical harmonics and radiance levels), kept
// on disk so that a later process that loads the same map reuses them instead of
// prefiltering again (docs/environment.md, "The prefilter cache").
//
// One file per key in the cache directory: $SHADELAB_CACHE_DIR (set but empty: no cache),
// else $XDG_CACHE_HOME/shadelab, else $HOME/.cache/shadelab. The key is a hash of the map's
// size and texel bytes, every PrefilterSettings field, shadelab's version and the file
// format's; each file holds its whole key and a checksum of its payload, so that a file
// that is truncated, corrupt, of another version or for another key is never used: it is
// computed again and overwritten. Files are written to a temporary name in the directory
// and renamed over the old one (atomic on POSIX), so concurrent processes never read a
// half-written file; a directory that cannot be created or written is skipped silently.
#pragma once

#include <shadelab/environment/equirect.h>
#include <shadelab/environment/prefilter.h>

#include <glm/vec3.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace shadelab::environment {

// What Environment computes from its map, and the cache stores.
struct PrefilteredEnvironment {
  std::array<glm::vec3, 9> irradiance{};  // irradianceCoefficients(projectRadiance(map))
  PrefilteredRadiance radiance;           // prefilterRadiance(map, settings)
};

// Both, computed (the harmonics beside the levels).
PrefilteredEnvironment prefilterEnvironment(const EquirectMap& map, const PrefilterSettings& settings = {});

// The cache directory the environment names (see above), or nullopt when the cache is off.
std::optional<std::filesystem::path> prefilterCacheDirectory();

// What identifies a map's prefiltered data: the bytes every cache file begins with.
struct PrefilterCacheKey {
  std::vector<unsigned char> bytes;  // magic, versions, map size and texel hash, settings
  std::string fileName() const;      // "prefilter-<16 hex digits>.bin", from a hash of bytes
};
PrefilterCacheKey prefilterCacheKey(const EquirectMap& map, const PrefilterSettings& settings);

// A cache file's bytes, and back: nullopt unless `data` is a complete file of exactly
// `key` whose payload's checksum matches and whose values are finite (the levels' also
// non-negative), laid out as prefilterLayout(map, settings) lays the map's out.
std::vector<unsigned char> encodePrefilterCache(const PrefilterCacheKey& key, const PrefilteredEnvironment& data);
std::optional<PrefilteredEnvironment> decodePrefilterCache(const unsigned char* data, std::size_t size,
                                                           const PrefilterCacheKey& key,
                                                           const PrefilteredRadiance& layout);

// prefilterEnvironment through the cache in `directory` (nullopt: prefilterCacheDirectory()
// is not consulted, the data are computed). `cached`, when given, tells whether the file
// was used.
PrefilteredEnvironment cachedPrefilterEnvironment(const EquirectMap& map, const PrefilterSettings& settings,
                                                  const std::optional<std::filesystem::path>& directory,
                                                  bool* cached = nullptr);

// XXH64 (Yann Collet's xxHash, 64-bit variant, as its specification defines it) of `size`
// bytes: the cache's key and payload hash.
std::uint64_t xxh64(const void* data, std::size_t size, std::uint64_t seed = 0);

}  // namespace shadelab::environment
