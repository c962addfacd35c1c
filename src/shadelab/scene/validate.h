// The rules every scene obeys, whether read from a file, built in code, or changed by
// command-line flags: ranges, non-degenerate directions, known names, light and triangle
// limits. The full list is in docs/scene-format.md.
#pragma once

#include <shadelab/scene/scene.h>

namespace shadelab::scene {

// The ranges of numbers, chosen so that every formula of both backends stays finite over
// all of them together (the products of the largest values included; the per-light sum is
// clamped at shading::kMaxLightContribution): no accepted scene makes NaN or infinity.
inline constexpr float kMaxCoordinate = 1e6f;    // |x| of positions, targets, translations
inline constexpr float kMinLength = 1e-6f;       // sizes, camera height and near, scale factors
inline constexpr float kMaxLength = 1e6f;        // the same, at most (far included)
inline constexpr float kMaxColor = 1e6f;         // colour components, light intensity, attenuation
inline constexpr float kMaxExponent = 1e6f;      // shininess, alpha_x/alpha_y, shadow bias terms
inline constexpr float kMinWardAlpha = 1e-3f;    // alpha_x/alpha_y (Ward's rms slope)
inline constexpr float kMinFieldOfView = 1e-3f;  // degrees
inline constexpr float kMaxExposure = 1e6f;

// Throws Error(BadInput) at the first violation, with the message
// "<sourceFile>: <json.path>: expected ..., got ..." (no file part when sourceFile is
// empty), e.g. "scene.json: objects[2].mesh.radius: expected a number in [1e-06, 1e+06], got -1".
void validateScene(const Scene& scene);

}  // namespace shadelab::scene
