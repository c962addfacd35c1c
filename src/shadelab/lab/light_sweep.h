// The lights sweep (sweep.h): the cost per light of each shading frequency on each backend,
// and how each one's error changes with the number of lights.
#pragma once

#include <shadelab/scene/scene.h>

#include <vector>

namespace shadelab::lab {

// The lights of `scene` for a cell with `count` lights (all of its own are replaced, ambient
// ones too, so that 64 fit scene::kMaxLights): `count` point lights evenly spread (a
// Fibonacci spiral, equal areas) over the cap within 60 degrees of the direction from the
// camera's target to the camera, at the distance of the scene's first non-ambient light from
// that target (6 if it is directional or there is none), each with that light's colour and
// attenuation and 1/count of its intensity: the total light stays the same, only its
// distribution over the surface changes.
std::vector<scene::Light> spreadLights(const scene::Scene& scene, int count);

}  // namespace shadelab::lab
