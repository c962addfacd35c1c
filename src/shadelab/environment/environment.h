// An environment light's data, computed once on the CPU and shared by both backends and the
// lab: the equirectangular map, its order-2 spherical harmonics irradiance, its prefiltered
// radiance levels, and (on first use, for the exact renderer) its sampling distribution.
// Immutable; loadEnvironment caches one per content, so scenes that name the same file (or
// a file whose bytes have not changed) share it.
#pragma once

#include <shadelab/environment/distribution.h>
#include <shadelab/environment/environment_file.h>
#include <shadelab/environment/equirect.h>
#include <shadelab/environment/prefilter.h>
#include <shadelab/environment/prefilter_cache.h>
#include <shadelab/shading/environment.h>

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace shadelab::environment {

// Where an environment comes from: a file, or a preset (presets.h) when `file` is empty.
struct EnvironmentSource {
  std::filesystem::path file;
  std::string preset = "studio";
};

class Environment {
 public:
  // Prefilters `map` (prefilterEnvironment; never the disk cache).
  Environment(std::string name, EquirectMap map, std::vector<std::string> warnings,
              const PrefilterSettings& settings = {});
  // With its prefiltered data given (loadEnvironment: from the disk cache, or computed).
  Environment(std::string name, EquirectMap map, std::vector<std::string> warnings, PrefilteredEnvironment prefiltered,
              double prefilterMilliseconds, bool prefilterCached);

  const std::string& name() const { return m_name; }  // the file or "preset 'studio'"
  const EquirectMap& map() const { return m_map; }
  const std::array<glm::vec3, 9>& irradiance() const { return m_irradiance; }  // shIrradiance's coefficients
  const PrefilteredRadiance& radiance() const { return m_radiance; }
  const std::vector<std::string>& warnings() const { return m_warnings; }   // from reading the file
  double prefilterMilliseconds() const { return m_prefilterMilliseconds; }  // SH and levels, wall clock
  bool prefilterCached() const { return m_prefilterCached; }  // read from the disk cache (prefilter_cache.h)
  // Built on first use (thread-safe); only the exact renderer samples the map.
  const EnvironmentDistribution& distribution() const;

  // The light as shading reads it: radiance = color * intensity, rotation in degrees about
  // +Y, blur the background's roughness, diffuse light from the spherical harmonics rather
  // than the irradiance level.
  shading::EnvironmentLight shadingLight(glm::vec3 radiance, float rotationDegrees, float blur,
                                         bool shIrradiance = false) const;
  // A sampler over this environment's maps (valid while it lives).
  shading::EnvironmentSampler sampler() const;

 private:
  std::string m_name;
  EquirectMap m_map;
  std::vector<std::string> m_warnings;
  std::array<glm::vec3, 9> m_irradiance{};
  PrefilteredRadiance m_radiance;
  double m_prefilterMilliseconds = 0.0;
  bool m_prefilterCached = false;
  mutable std::once_flag m_distributionOnce;
  mutable std::unique_ptr<EnvironmentDistribution> m_distribution;
};

// The environment of `source` (a relative file is taken as it is: resolve it first). Files
// are read every time and looked up by their content (size and a 64-bit hash of the bytes):
// the last few environments stay cached, so a file is decoded and prefiltered once while
// it does not change. The prefiltered data also come from, and go to, the disk cache
// (prefilter_cache.h), so that later processes reuse them. Throws Error(BadInput) for an unknown preset or a file that cannot be
// used (environment_file.h).
std::shared_ptr<const Environment> loadEnvironment(const EnvironmentSource& source,
                                                   const EnvironmentLimits& limits = {});

}  // namespace shadelab::environment
