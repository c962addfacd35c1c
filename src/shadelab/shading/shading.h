// The reflection models and light formulas, for C++: the same file the shaders splice in
// (shaders/shading/brdf.glsl), compiled here inside namespace shadelab::shading.
#pragma once

#include <shadelab/shading/glsl_compat.h>

#include <optional>
#include <string_view>

namespace shadelab::shading {

#include "shading/brdf.glsl"

// The names used in files and flags (e.g. "blinn-phong", "cook-torrance").
std::optional<int> parseModel(std::string_view name);
std::string_view modelName(int model);
// Every model, in MODEL_* order.
inline constexpr int kModelCount = 10;

}  // namespace shadelab::shading
