// The reflection models and light formulas, for C++: the same file the shaders splice in
// (shaders/shading/brdf.glsl), compiled here inside namespace shadelab::shading.
#pragma once

#include <shadelab/shading/glsl_compat.h>

#include <optional>
#include <string_view>

namespace shadelab::shading {

#include "shading/brdf.glsl"
#include "shading/cube_face.glsl"
// Part 1 only (the models' lobes; uniformEnvironmentResponse completes brdf.glsl's ambient
// light); part 2, the lookups, is included inside shading::EnvironmentSampler
// (shading/environment.h).
#define SL_ENVIRONMENT_PART 1
#include "shading/environment.glsl"
#undef SL_ENVIRONMENT_PART

// The names used in files and flags (e.g. "blinn-phong", "cook-torrance").
std::optional<int> parseModel(std::string_view name);
std::string_view modelName(int model);
// Every model, in MODEL_* order.
inline constexpr int kModelCount = 10;

}  // namespace shadelab::shading
