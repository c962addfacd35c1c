// The environments that need no file: `uniform` (the white furnace) and `studio`.
#pragma once

#include <shadelab/environment/equirect.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace shadelab::environment {

// Constant radiance 1 in every direction (a light's color and intensity scale it): the
// white furnace, in which a white diffuse surface of any model reflects exactly 1.
EquirectMap uniformEnvironment();

// A procedural studio, 512 x 256, in the spirit of three.js's RoomEnvironment: a grey room
// (floor darker than walls, walls darker than the ceiling) seen from its centre, with a
// large square panel in the ceiling, a key softbox high on the wall behind a camera on +Z
// (front-left), a fill panel on the -X wall, a rim strip on the -Z wall and a narrow strip
// on the +X wall. Edges are soft (smoothstep over 4% of a wall) and every texel is the mean
// of 4 x 4 samples, so that mirror-like surfaces show clean panels. Mean radiance about 1.
EquirectMap studioEnvironment();

// The preset of that name ("uniform", "studio"), or nullopt.
std::optional<EquirectMap> environmentPreset(std::string_view name);
std::vector<std::string> environmentPresetNames();

}  // namespace shadelab::environment
