// libFuzzer target: environment maps, Radiance .hdr and OpenEXR (scripts/fuzz.sh; corpus
// tests/fuzz_corpus/environment). Any input either decodes to finite, non-negative texels
// or throws shadelab::Error; anything else (a crash, a sanitizer report, an OpenEXR
// exception that escapes, an assertion) is a bug. Limits small enough that every input
// decodes in milliseconds.
#include <shadelab/core/error.h>
#include <shadelab/environment/environment_file.h>
#include <shadelab/environment/spherical_harmonics.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shadelab::environment;
  EnvironmentLimits limits;
  limits.maxSide = 4096;
  limits.maxTexels = 1u << 20;
  try {
    const DecodedEnvironment d = decodeEnvironment(data, size, "fuzz", limits);
    for (float x : d.map.texels)
      if (!(std::isfinite(x) && x >= 0.0f)) std::abort();  // the decoder's promise
    projectRadiance(d.map);
  } catch (const shadelab::Error&) {
  }
  return 0;
}
