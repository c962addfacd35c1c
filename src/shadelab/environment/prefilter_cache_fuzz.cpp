// libFuzzer target: the prefilter cache's files (scripts/fuzz.sh; corpus
// tests/fuzz_corpus/prefilter_cache), which a process reads from a directory others may
// write to. Any input is either rejected or decodes to the expected layout with finite,
// non-negative levels; anything else (a crash, a sanitizer report) is a bug. The key is
// that of a fixed 8 x 4 map with two radiance levels, so that the corpus's valid file is
// small.
#include <shadelab/environment/prefilter_cache.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shadelab::environment;
  static const EquirectMap map = [] {
    EquirectMap m(8, 4);
    for (std::size_t i = 0; i < m.texels.size(); ++i) m.texels[i] = float(i % 7) * 0.25f;
    return m;
  }();
  static const PrefilterSettings settings = [] {
    PrefilterSettings s;
    s.levelCount = 2;
    return s;
  }();
  static const PrefilterCacheKey key = prefilterCacheKey(map, settings);
  static const PrefilteredRadiance layout = prefilterLayout(map, settings);
  const auto decoded = decodePrefilterCache(data, size, key, layout);
  if (!decoded) return 0;
  const PrefilteredRadiance& r = decoded->radiance;
  if (r.atlasWidth != layout.atlasWidth || r.atlasHeight != layout.atlasHeight ||
      r.atlas.size() != std::size_t(r.atlasWidth) * std::size_t(r.atlasHeight) * 3)
    std::abort();
  for (float x : r.atlas)
    if (!(std::isfinite(x) && x >= 0.0f)) std::abort();  // the decoder's promise
  return 0;
}
