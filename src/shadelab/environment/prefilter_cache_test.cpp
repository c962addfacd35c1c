// The prefilter's disk cache (prefilter_cache.h): a hit gives exactly what a miss computes,
// and no damaged, foreign or stale file is ever used; XXH64 against the reference library.
#include <shadelab/environment/environment.h>
#include <shadelab/environment/prefilter_cache.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <string>

namespace shadelab::environment {
namespace {

namespace fs = std::filesystem;

// A small map with structure in every direction (a gradient and a bright spot), quick to
// prefilter.
EquirectMap testMap() {
  EquirectMap m(64, 32);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      const glm::vec3 d = texelDirection(m, x, y);
      m.set(x, y, glm::vec3(0.2f + 0.5f * d.y * d.y, 0.3f + 0.2f * d.x, 0.4f) + (x == 40 && y == 10 ? 50.0f : 0.0f));
    }
  return m;
}

std::vector<unsigned char> readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void writeBytes(const fs::path& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// Bit for bit, not within a tolerance: the cache must hand back exactly what it was given.
void expectIdentical(const PrefilteredEnvironment& a, const PrefilteredEnvironment& b) {
  EXPECT_EQ(std::memcmp(a.irradiance.data(), b.irradiance.data(), sizeof a.irradiance), 0);
  EXPECT_EQ(a.radiance.levelCount, b.radiance.levelCount);
  EXPECT_EQ(a.radiance.levelSize, b.radiance.levelSize);
  EXPECT_EQ(a.radiance.levelY, b.radiance.levelY);
  EXPECT_EQ(a.radiance.atlasWidth, b.radiance.atlasWidth);
  EXPECT_EQ(a.radiance.atlasHeight, b.radiance.atlasHeight);
  ASSERT_EQ(a.radiance.atlas.size(), b.radiance.atlas.size());
  EXPECT_EQ(std::memcmp(a.radiance.atlas.data(), b.radiance.atlas.data(), a.radiance.atlas.size() * sizeof(float)), 0);
}

// Sets (or, with nullopt, unsets) an environment variable for the test's duration.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, std::optional<std::string> value) : m_name(name) {
    if (const char* old = std::getenv(name)) m_old = old;
    if (value) setenv(name, value->c_str(), 1);
    else unsetenv(name);
  }
  ~ScopedEnv() {
    if (m_old) setenv(m_name, m_old->c_str(), 1);
    else unsetenv(m_name);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* m_name;
  std::optional<std::string> m_old;
};

TEST(Xxh64, MatchesTheReferenceImplementation) {
  // Values from libxxhash 0.8.1's XXH64 (Debian's libxxhash0): inputs shorter than one
  // stripe, a few stripes with a tail of every length class, and non-zero seeds.
  const auto h = [](const std::string& s, std::uint64_t seed) { return xxh64(s.data(), s.size(), seed); };
  EXPECT_EQ(h("", 0), 0xef46db3751d8e999ull);
  EXPECT_EQ(h("a", 0), 0xd24ec4f1a98c6e5bull);
  EXPECT_EQ(h("abc", 0), 0x44bc2cf5ad770999ull);
  EXPECT_EQ(h("0123456789abcdefghijklmnopqrstuvwxyz", 0), 0x69196c1b3af0bff9ull);
  EXPECT_EQ(h("shadelab", 42), 0xabcc52f49db5482bull);
  std::string bytes;
  for (int i = 0; i < 100; ++i) bytes.push_back(char(i));
  EXPECT_EQ(h(bytes, 0x9E3779B97F4A7C15ull), 0x3b97d91eba03e785ull);
}

TEST(PrefilterCache, DirectoryFollowsTheEnvironment) {
  {
    ScopedEnv dir("SHADELAB_CACHE_DIR", "/some/where");
    EXPECT_EQ(prefilterCacheDirectory(), fs::path("/some/where"));
  }
  {
    ScopedEnv dir("SHADELAB_CACHE_DIR", "");  // set and empty: off
    EXPECT_EQ(prefilterCacheDirectory(), std::nullopt);
  }
  ScopedEnv dir("SHADELAB_CACHE_DIR", std::nullopt);
  ScopedEnv home("HOME", "/home/someone");
  {
    ScopedEnv xdg("XDG_CACHE_HOME", "/xdg/cache");
    EXPECT_EQ(prefilterCacheDirectory(), fs::path("/xdg/cache/shadelab"));
  }
  {
    ScopedEnv xdg("XDG_CACHE_HOME", "relative/cache");  // the XDG specification ignores it
    EXPECT_EQ(prefilterCacheDirectory(), fs::path("/home/someone/.cache/shadelab"));
  }
  ScopedEnv xdg("XDG_CACHE_HOME", std::nullopt);
  EXPECT_EQ(prefilterCacheDirectory(), fs::path("/home/someone/.cache/shadelab"));
  ScopedEnv noHome("HOME", std::nullopt);
  EXPECT_EQ(prefilterCacheDirectory(), std::nullopt);
}

TEST(PrefilterCache, HitIsBitIdenticalToMiss) {
  const test::TempDir dir;
  const EquirectMap map = testMap();
  const PrefilteredEnvironment direct = prefilterEnvironment(map);
  bool cached = true;
  const PrefilteredEnvironment miss = cachedPrefilterEnvironment(map, {}, dir.path(), &cached);
  EXPECT_FALSE(cached);
  const fs::path file = dir / prefilterCacheKey(map, {}).fileName();
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);  // no temporary left
  const PrefilteredEnvironment hit = cachedPrefilterEnvironment(map, {}, dir.path(), &cached);
  EXPECT_TRUE(cached);
  expectIdentical(miss, direct);
  expectIdentical(hit, direct);
  // Without a directory, the cache is neither read nor written.
  cachedPrefilterEnvironment(map, {}, std::nullopt, &cached);
  EXPECT_FALSE(cached);
}

TEST(PrefilterCache, KeyCoversTexelsAndEverySetting) {
  const EquirectMap map = testMap();
  const std::string base = prefilterCacheKey(map, {}).fileName();
  EXPECT_EQ(prefilterCacheKey(testMap(), {}).fileName(), base);  // the content decides, not the object
  EquirectMap changed = map;
  changed.texels[1000] = std::nextafter(changed.texels[1000], 1.0f);  // one texel, one ulp
  EXPECT_NE(prefilterCacheKey(changed, {}).fileName(), base);
  EquirectMap transposed(map.height, map.width);  // the same bytes, another shape
  transposed.texels = map.texels;
  EXPECT_NE(prefilterCacheKey(transposed, {}).fileName(), base);
  std::vector<PrefilterSettings> variants(9);
  variants[0].levelCount = 7;
  variants[1].baseSize = 32;
  variants[2].texelsPerAlpha = 5.0f;
  variants[3].sampledTexelsPerAlpha = 3.0f;
  variants[4].smallestLevel = 8;
  variants[5].sourceTexelsPerAlpha = 3.0f;
  variants[6].samples = 32;
  variants[7].mipBias = 0.5f;
  variants[8].coarsestMip = 4;
  for (const PrefilterSettings& s : variants) EXPECT_NE(prefilterCacheKey(map, s).fileName(), base);
}

TEST(PrefilterCache, DamagedFilesAreRecomputedAndOverwritten) {
  const test::TempDir dir;
  const EquirectMap map = testMap();
  const PrefilteredEnvironment direct = prefilterEnvironment(map);
  const fs::path file = dir / prefilterCacheKey(map, {}).fileName();
  cachedPrefilterEnvironment(map, {}, dir.path());
  const std::vector<unsigned char> good = readBytes(file);
  ASSERT_GT(good.size(), 1000u);

  struct Damage {
    const char* what;
    std::vector<unsigned char> bytes;
  };
  std::vector<Damage> damages;
  std::vector<unsigned char> b = good;
  b[b.size() - 7] ^= 0x10;  // one bit of the atlas
  damages.push_back({"a flipped payload bit", b});
  b = good;
  b[9] ^= 0x01;  // the format version
  damages.push_back({"another format version", b});
  b = good;
  b[12] ^= 0x01;  // the version string's length
  damages.push_back({"another shadelab version", b});
  damages.push_back({"truncated", std::vector<unsigned char>(good.begin(), good.end() - 1)});
  damages.push_back({"the header only", std::vector<unsigned char>(good.begin(), good.begin() + 64)});
  b = good;
  b.push_back(0);
  damages.push_back({"one byte too many", b});
  damages.push_back({"empty", {}});
  // A valid file of another map under this map's name: its key does not match.
  {
    const test::TempDir other;
    EquirectMap m = testMap();
    m.texels[0] += 1.0f;
    cachedPrefilterEnvironment(m, {}, other.path());
    damages.push_back({"another map's file", readBytes(other / prefilterCacheKey(m, {}).fileName())});
  }
  for (const Damage& d : damages) {
    SCOPED_TRACE(d.what);
    writeBytes(file, d.bytes);
    bool cached = true;
    const PrefilteredEnvironment out = cachedPrefilterEnvironment(map, {}, dir.path(), &cached);
    EXPECT_FALSE(cached);
    expectIdentical(out, direct);
    EXPECT_EQ(readBytes(file), good);  // overwritten with the right data
  }
}

TEST(PrefilterCache, DecoderRejectsNonFiniteValuesWithAValidChecksum) {
  const EquirectMap map = testMap();
  const PrefilterCacheKey key = prefilterCacheKey(map, {});
  const PrefilteredRadiance layout = prefilterLayout(map);
  PrefilteredEnvironment data = prefilterEnvironment(map);
  std::vector<unsigned char> bytes = encodePrefilterCache(key, data);
  EXPECT_TRUE(decodePrefilterCache(bytes.data(), bytes.size(), key, layout).has_value());
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -1.0f}) {
    PrefilteredEnvironment d = data;
    d.radiance.atlas[123] = bad;
    bytes = encodePrefilterCache(key, d);
    EXPECT_FALSE(decodePrefilterCache(bytes.data(), bytes.size(), key, layout).has_value()) << bad;
  }
  PrefilteredEnvironment d = data;
  d.irradiance[4].y = std::numeric_limits<float>::quiet_NaN();
  bytes = encodePrefilterCache(key, d);
  EXPECT_FALSE(decodePrefilterCache(bytes.data(), bytes.size(), key, layout).has_value());
  // Another layout than the settings give (a file written with the same key by a buggy
  // writer) is not taken either.
  PrefilteredRadiance otherLayout = layout;
  otherLayout.levelY[1] += 1;
  bytes = encodePrefilterCache(key, data);
  EXPECT_FALSE(decodePrefilterCache(bytes.data(), bytes.size(), key, otherLayout).has_value());
}

TEST(PrefilterCache, UnwritableDirectoryIsSkipped) {
  const test::TempDir dir;
  test::writeTextFile(dir / "file", "not a directory");
  const EquirectMap map = testMap();
  bool cached = true;
  const PrefilteredEnvironment out = cachedPrefilterEnvironment(map, {}, dir / "file" / "cache", &cached);
  EXPECT_FALSE(cached);
  expectIdentical(out, prefilterEnvironment(map));
}

TEST(PrefilterCache, FullDiskLeavesNoFileBehind) {
  const test::SmallTmpfs disk(64 * 1024);  // smaller than the file (about 100 KB)
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here";
  const EquirectMap map = testMap();
  bool cached = true;
  const PrefilteredEnvironment out = cachedPrefilterEnvironment(map, {}, disk.path(), &cached);
  EXPECT_FALSE(cached);
  expectIdentical(out, prefilterEnvironment(map));
  EXPECT_EQ(std::distance(fs::directory_iterator(disk.path()), fs::directory_iterator()), 0);
}

TEST(PrefilterCache, LoadEnvironmentWritesTheMapsFile) {
  const test::TempDir dir;
  const ScopedEnv env("SHADELAB_CACHE_DIR", (dir / "cache").string());
  // A 4 x 2 Radiance file of flat RGBE texels, its content unique to this run so that
  // loadEnvironment's in-memory cache cannot already hold it.
  std::string hdr = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 4\n";
  const unsigned salt = unsigned(std::hash<std::string>{}(dir.path().string()));
  for (int i = 0; i < 8; ++i) hdr += {char(1 + (salt >> (3 * i)) % 200), char(12 + i), char(100), char(129)};
  test::writeTextFile(dir / "map.hdr", hdr);
  EnvironmentSource source;
  source.file = dir / "map.hdr";
  const std::shared_ptr<const Environment> e = loadEnvironment(source);
  EXPECT_FALSE(e->prefilterCached());
  const fs::path file = dir / "cache" / prefilterCacheKey(e->map(), {}).fileName();
  ASSERT_TRUE(fs::exists(file));
  // What it holds is what the Environment computed.
  PrefilteredEnvironment fromEnvironment;
  fromEnvironment.irradiance = e->irradiance();
  fromEnvironment.radiance = e->radiance();
  bool cached = false;
  expectIdentical(cachedPrefilterEnvironment(e->map(), {}, dir / "cache", &cached), fromEnvironment);
  EXPECT_TRUE(cached);
}

}  // namespace
}  // namespace shadelab::environment
