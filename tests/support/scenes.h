// Scenes, and the parts of scenes, that tests of several layers build: primitive objects,
// lights, shadow settings, cameras, the shadow scenes (docs/shadows.md) and small textures, with the
// analytic facts the tests check them against. Links the scene layer (shadelab_test_scenes).
#pragma once

#include <shadelab/core/image.h>
#include <shadelab/core/texture.h>
#include <shadelab/environment/equirect.h>
#include <shadelab/scene/mesh_file.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene.h>

#include <glm/vec3.hpp>

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace shadelab::test {

// --- Parts ---------------------------------------------------------------------------------

// A primitive of `material` at `translate` whose one dimension is `size`: the side of a plane
// or a cube, the radius of a sphere (both fields get it).
scene::Object primitiveObject(const std::string& primitive, glm::vec3 translate, float size,
                              const std::string& material);

scene::ShadowSettings shadowSettings(scene::ShadowFilter filter, int mapSize);

// A light of any kind travelling along normalize(direction); spots have cones of 15 and 35
// degrees (the cross-backend scenes' lights).
scene::Light light(int type, glm::vec3 position, glm::vec3 direction, float intensity = 1.0f);

scene::Light directionalLight(glm::vec3 direction, std::optional<scene::ShadowSettings> shadows);

// The cross-backend scenes' material for reflection model `model` (shading::MODEL_*): every
// model's parameters set to moderate values (cook-torrance half metallic, ashikhmin-shirley
// with its exponents).
scene::Material suiteMaterial(int model);

// An empty size x size scene with one material, "white": Lambert, white, no ambient term, so
// a lit surface shows exactly n.l times the radiance; tone map clamp.
scene::Scene whiteLambertScene(int size);

// An orthographic camera looking down at (cx, 0, cz), `extent` world units across; image up
// is -z, right is +x.
void topDownCamera(scene::Scene& s, float cx, float cz, float extent);
// The point of the plane y = 0 that pixel (x, y)'s centre sees under topDownCamera.
glm::vec3 topDownFloorPoint(const scene::Scene& s, int x, int y);

// whiteLambertScene(size) with a 2 x 2 plane at y = 0 seen from above, 1.8 across (the
// plane fills the frame), no lights.
scene::Scene whitePlaneFromAbove(int size);

// Whether the ray q + t dir, 0 < t < tMax, crosses the box [lo, hi] (slabs, analytically).
bool rayHitsBox(glm::vec3 q, glm::vec3 dir, float tMax, glm::vec3 lo, glm::vec3 hi);

// --- A unit cube on a floor under the sun --------------------------------------------------

// The cube [-0.5, 0.5] x [0, 1] x [-0.5, 0.5] on a 6 x 6 floor at y = 0, both of `material`.
std::vector<scene::Object> cubeOnAFloorObjects(const std::string& material);
inline const glm::vec3 kFloorCubeMin{-0.5f, 0.0f, -0.5f};
inline const glm::vec3 kFloorCubeMax{0.5f, 1.0f, 0.5f};
// The sun that casts the cube's shadow toward +x, +z.
extern const glm::vec3 kCubeShadowSunDirection;

// whiteLambertScene(size) with the cube on its floor under the sun (kCubeShadowSunDirection,
// `shadows`), seen from above by topDownCamera over the cube and its whole shadow.
scene::Scene cubeOnAFloorFromAbove(const std::optional<scene::ShadowSettings>& shadows, int size = 256);
// The distinct values (red) that `img`, a render of cubeOnAFloorFromAbove, shows on the floor
// away from the cube (|x| or |z| > 0.55): how often the shadow was evaluated there.
std::set<float> floorValuesAroundTheCube(const scene::Scene& s, const Image& img);

// --- A sphere in a downward spot -----------------------------------------------------------

inline const glm::vec3 kSpotSphereCentre{0.9f, 0.8f, 0.0f};
constexpr float kSpotSphereRadius = 0.4f;
// Sets the objects to an 8 x 8 floor at y = 0 and an icosphere (`subdivisions`) at
// kSpotSphereCentre, both of `material`, and adds a spot 3 above the floor's centre pointing
// down, cones 20 and 25 degrees, with `shadows`: the sphere's shadow would reach beyond the
// outer cone.
void addSpotOverASphere(scene::Scene& s, const std::string& material, int subdivisions,
                        const scene::ShadowSettings& shadows);

// --- A point light in a box ----------------------------------------------------------------

// A wall of the box [-2, 2]^3: a 4 x 4 plane at 2 * axis (outward), turned by `rotate` so
// that its +y normal points inward.
struct BoxWall {
  glm::vec3 axis;
  glm::vec3 rotate;
};
// +x, -x, +y, -y, +z, -z.
extern const BoxWall kBoxWalls[6];
// Adds `wall` and a 0.4 cube of `material` between it and a light at `light`: 1.1 from the
// light toward the wall and off the axis, so that its shadow sits off the wall's centre.
// Returns the cube's centre.
glm::vec3 addWallAndItsCaster(scene::Scene& s, const BoxWall& wall, glm::vec3 light, const std::string& material);

// --- The shipped shadow scene --------------------------------------------------------------

// scenes/shadows.json (one light of each kind casting shadows) at width x height, one sample.
scene::Scene shippedShadowsScene(int width, int height);

// --- Textures ------------------------------------------------------------------------------

// A texture of `base` and, with `mipmaps`, its whole mip chain.
std::shared_ptr<const Texture> textureOf(MipLevel base, bool mipmaps = true);

// An n x n checker of two sRGB colours (codes (200, 64, 30) and (30, 170, 128) decoded to
// linear, as import does), squares of `square` texels, the first colour's alpha alphaOdd.
MipLevel srgbChecker(int n, int square, float alphaOdd = 1.0f);

// A material texture slot holding `texture`, wrapped by `wrap` both ways.
scene::TextureBinding textureBinding(std::shared_ptr<const Texture> texture, Wrap wrap = Wrap::Repeat,
                                     glm::mat3 uvTransform = glm::mat3(1.0f));

// A 16 x 16 tangent-space normal map in four quadrants, each tilted 30 degrees: rows y < 8
// (v < 0.5) toward +t (x) on the left half, +b on the right; rows y >= 8 toward -t, -b.
// Texels hold (n + 1) / 2, as tools store them.
MipLevel quadrantNormalMap();

// --- Image-based light ---------------------------------------------------------------------

// One sphere of radius 1 at the origin (`mesh`: its tessellation) seen orthographically from
// +Z, filling a size x size image (the view is 2.2 units tall), lit by the uniform preset
// alone (radiance 1: the white furnace), no background.
scene::Scene sphereInEnvironment(const scene::Material& material, int size, const scene::PrimitiveSpec& mesh = {});

// The prepared scene's environment replaced by `map` (the light's rotation, radiance, blur and
// irradiance source kept).
void useEnvironmentMap(scene::PreparedScene& p, environment::EquirectMap map);

}  // namespace shadelab::test
