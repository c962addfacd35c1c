// Reading environment maps: Radiance RGBE (.hdr, through stb_image's float loader) and
// OpenEXR (.exr, through OpenEXR 3.1), recognized by their first bytes, not their names.
// Every problem is an Error(BadInput) naming the file and the reason, thrown before any
// large allocation: a truncated or malformed file, an unsupported variant, a size past the
// limits, a texel that is not a finite number. Negative texel values (ringing left by
// filters in some probes) are clamped to 0 with a warning.
#pragma once

#include <shadelab/environment/equirect.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace shadelab::environment {

struct EnvironmentLimits {
  int maxSide = 16384;                        // texels along either side
  std::uint64_t maxTexels = 16384ull * 8192;  // 134M texels: 1.6 GB of float RGB
  std::uint64_t maxFileBytes = 2ull << 30;    // 2 GiB
};

struct DecodedEnvironment {
  EquirectMap map;
  std::vector<std::string> warnings;  // each names the file
};

// Decodes a whole file held in memory; `name` is used in messages (the path).
DecodedEnvironment decodeEnvironment(const unsigned char* data, std::size_t size, const std::string& name,
                                     const EnvironmentLimits& limits = {});

// Reads the file's bytes (Error(BadInput) when it cannot be read or is larger than
// limits.maxFileBytes).
std::vector<unsigned char> readEnvironmentBytes(const std::filesystem::path& path,
                                                const EnvironmentLimits& limits = {});

}  // namespace shadelab::environment
