// The viewer's environment controls (docs/viewer.md, "Environment"): which environment
// lights the scene (none, a preset, a map file) and its parameters, applied to the prepared
// scene's environment light in place. Plain data, no GL: both backends draw what these
// leave in the PreparedScene, and the tests check them directly.
//
// A source change loads the environment (environment::loadEnvironment: decoded and
// prefiltered once per content, cached); a parameter change (rotation, intensity, colour,
// background, blur, irradiance) recomputes only the shading parameters from the data
// already loaded: no file is read, nothing is prefiltered.
#pragma once

#include <shadelab/scene/prepared_scene.h>

#include <filesystem>
#include <string>
#include <vector>

namespace shadelab::viewer {

enum class EnvironmentChoice { None, Studio, Uniform, File };

// The choices in the order the panel lists them and the E key cycles through them.
inline constexpr EnvironmentChoice kEnvironmentChoices[] = {EnvironmentChoice::None, EnvironmentChoice::Studio,
                                                            EnvironmentChoice::Uniform, EnvironmentChoice::File};
const char* environmentChoiceName(EnvironmentChoice choice);  // "none", "preset studio", ...

// Whether a dropped file is an environment map rather than a scene or a model: its
// extension is .hdr or .exr (any case).
bool isEnvironmentFile(const std::filesystem::path& path);

// The environment light of `prepared` (its index in `lights`), or nullptr / -1 without one.
int environmentLightIndex(const scene::PreparedScene& prepared);
scene::Light* environmentLight(scene::PreparedScene& prepared);
EnvironmentChoice environmentChoice(const scene::PreparedScene& prepared);

// Sets the environment: None removes the environment light; a preset or a file (`file`,
// taken as it is: the caller resolves it) adds one with the defaults of the scene format
// (white, intensity 1, rotation 0, background on, blur 0) or changes the source of the one
// there, keeping its parameters. Returns the loader's warnings (negative texels clamped).
// Throws Error(BadInput) "<file>: <reason>" for a map that cannot be used, with `prepared`
// left as it was.
std::vector<std::string> setEnvironment(scene::PreparedScene& prepared, EnvironmentChoice choice,
                                        const std::filesystem::path& file = {});

// After `lights` changed by other edits (a light added or removed): the resolved lights and
// the environment light's index again (its data stay, as the light itself did not change).
void refreshResolvedLights(scene::PreparedScene& prepared);

// The rotation plus `degrees`, wrapped into (-180, 180].
float addRotation(float rotation, float degrees);

}  // namespace shadelab::viewer
