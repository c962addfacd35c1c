#include <shadelab/environment/environment.h>

#include <shadelab/core/error.h>
#include <shadelab/environment/presets.h>

#include <glm/trigonometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <string_view>

namespace shadelab::environment {

Environment::Environment(std::string name, EquirectMap map, std::vector<std::string> warnings,
                         const PrefilterSettings& settings)
    : m_name(std::move(name)), m_map(std::move(map)), m_warnings(std::move(warnings)) {
  const auto start = std::chrono::steady_clock::now();
  PrefilteredEnvironment p = prefilterEnvironment(m_map, settings);
  m_irradiance = p.irradiance;
  m_radiance = std::move(p.radiance);
  m_prefilterMilliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

Environment::Environment(std::string name, EquirectMap map, std::vector<std::string> warnings,
                         PrefilteredEnvironment prefiltered, double prefilterMilliseconds, bool prefilterCached)
    : m_name(std::move(name)),
      m_map(std::move(map)),
      m_warnings(std::move(warnings)),
      m_irradiance(prefiltered.irradiance),
      m_radiance(std::move(prefiltered.radiance)),
      m_prefilterMilliseconds(prefilterMilliseconds),
      m_prefilterCached(prefilterCached) {}

const EnvironmentDistribution& Environment::distribution() const {
  std::call_once(m_distributionOnce, [this] { m_distribution = std::make_unique<EnvironmentDistribution>(m_map); });
  return *m_distribution;
}

shading::EnvironmentLight Environment::shadingLight(glm::vec3 radiance, float rotationDegrees, float blur,
                                                    bool shIrradiance) const {
  shading::EnvironmentLight e{};
  e.irradiance = shIrradiance ? shading::ENVIRONMENT_IRRADIANCE_SH : shading::ENVIRONMENT_IRRADIANCE_MAP;
  e.radiance = radiance;
  const float r = glm::radians(rotationDegrees);
  e.cosRotation = std::cos(r);
  e.sinRotation = std::sin(r);
  for (std::size_t i = 0; i < 9; ++i) e.sh[i] = m_irradiance[i];
  e.levelCount = m_radiance.levelCount;
  for (int i = 0; i <= m_radiance.levelCount; ++i) {
    e.levelSize[i] = m_radiance.levelSize[std::size_t(i)];
    e.levelY[i] = m_radiance.levelY[std::size_t(i)];
  }
  e.sourceWidth = m_map.width;
  e.sourceHeight = m_map.height;
  e.blur = blur;
  return e;
}

shading::EnvironmentSampler Environment::sampler() const {
  shading::EnvironmentSampler s;
  s.atlas = m_radiance.atlas.data();
  s.atlasWidth = m_radiance.atlasWidth;
  s.source = m_map.texels.data();
  s.sourceWidth = m_map.width;
  return s;
}

namespace {

struct CacheEntry {
  std::string key;
  std::shared_ptr<const Environment> environment;
};

// The most recently used environments (a viewer toggling between two probes, a sweep over
// a few), newest first.
constexpr std::size_t kCached = 3;

std::shared_ptr<const Environment> cached(const std::string& key,
                                          const std::function<std::shared_ptr<const Environment>()>& make) {
  static std::mutex mutex;
  static std::deque<CacheEntry> entries;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (auto it = entries.begin(); it != entries.end(); ++it)
      if (it->key == key) {
        CacheEntry hit = *it;
        entries.erase(it);
        entries.push_front(hit);
        return hit.environment;
      }
  }
  std::shared_ptr<const Environment> made = make();  // outside the lock: it may take a while
  std::lock_guard<std::mutex> lock(mutex);
  entries.push_front({key, made});
  if (entries.size() > kCached) entries.pop_back();
  return made;
}

// An Environment of `map`, its prefiltered data from the disk cache where it has them.
std::shared_ptr<const Environment> makeEnvironment(std::string name, EquirectMap map,
                                                   std::vector<std::string> warnings) {
  const auto start = std::chrono::steady_clock::now();
  bool hit = false;
  PrefilteredEnvironment p = cachedPrefilterEnvironment(map, {}, prefilterCacheDirectory(), &hit);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return std::make_shared<const Environment>(std::move(name), std::move(map), std::move(warnings), std::move(p), ms,
                                             hit);
}

}  // namespace

std::shared_ptr<const Environment> loadEnvironment(const EnvironmentSource& source, const EnvironmentLimits& limits) {
  if (source.file.empty()) {
    // The name alone decides: the map is built only when the cache misses.
    const std::vector<std::string> presets = environmentPresetNames();
    if (std::find(presets.begin(), presets.end(), source.preset) == presets.end()) {
      std::string names;
      for (const std::string& n : presets) names += (names.empty() ? "'" : ", '") + n + "'";
      throw Error("unknown environment preset '" + source.preset + "'; expected one of " + names);
    }
    return cached("preset:" + source.preset, [&] {
      return makeEnvironment("preset '" + source.preset + "'", *environmentPreset(source.preset), {});
    });
  }
  const std::string name = source.file.string();
  std::vector<unsigned char> bytes = readEnvironmentBytes(source.file, limits);
  const std::size_t hash =
      std::hash<std::string_view>{}(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  const std::string key = "file:" + std::to_string(bytes.size()) + ":" + std::to_string(hash);
  return cached(key, [&] {
    DecodedEnvironment decoded = decodeEnvironment(bytes.data(), bytes.size(), name, limits);
    bytes = {};
    return makeEnvironment(name, std::move(decoded.map), std::move(decoded.warnings));
  });
}

}  // namespace shadelab::environment
