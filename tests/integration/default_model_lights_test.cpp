// A model file without lights is lit by the studio environment and one key light
// (import::defaultModelLights): a smooth white metal sphere reflects the studio on both
// backends, as a mirror ball shows its surroundings.
#include "support/render_support.h"
#include "support/test_support.h"

#include <shadelab/environment/presets.h>
#include <shadelab/geometry/primitives.h>
#include <shadelab/import/model_library.h>
#include <shadelab/import/model_scene.h>
#include <shadelab/render/renderer.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

namespace shadelab {
namespace {

// A unit sphere (96 x 192 uv-sphere, its analytic normals) as glTF, of glTF's white metal
// with roughness 0: F0 = 1, so its Fresnel is exactly 1 at every angle.
void writeMetalSphere(const std::filesystem::path& gltf) {
  const geometry::Mesh m = geometry::uvSphere(1.0f, 96, 192);
  const std::size_t n = m.positions.size();
  std::ofstream bin(gltf.parent_path() / "sphere.bin", std::ios::binary);
  bin.write(reinterpret_cast<const char*>(m.positions.data()), std::streamsize(n * sizeof(glm::vec3)));
  bin.write(reinterpret_cast<const char*>(m.normals.data()), std::streamsize(n * sizeof(glm::vec3)));
  bin.write(reinterpret_cast<const char*>(m.indices.data()), std::streamsize(m.indices.size() * 4));
  const std::string v = std::to_string(n * 12), i = std::to_string(m.indices.size() * 4);
  test::writeTextFile(gltf, R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}],
  "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 1, "roughnessFactor": 0}}],
  "buffers": [{"uri": "sphere.bin", "byteLength": )" +
                                std::to_string(2 * n * 12 + m.indices.size() * 4) +
                                R"(}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": )" +
                                v + R"(}, {"buffer": 0, "byteOffset": )" + v + R"(, "byteLength": )" + v +
                                R"(}, {"buffer": 0, "byteOffset": )" + std::to_string(2 * n * 12) +
                                R"(, "byteLength": )" + i + R"(}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": )" +
                                std::to_string(n) +
                                R"(, "type": "VEC3", "min": [-1, -1, -1], "max": [1, 1, 1]},
    {"bufferView": 1, "componentType": 5126, "count": )" +
                                std::to_string(n) + R"(, "type": "VEC3"},
    {"bufferView": 2, "componentType": 5125, "count": )" +
                                std::to_string(m.indices.size()) + R"(, "type": "SCALAR"}]})");
}

// The studio's radiance in direction d, read from the preset's map with the mapping
// docs/environment.md gives (u = atan2(d.z, d.x) / 2 pi + 0.5, v = asin(d.y) / pi + 0.5,
// the top row v = 1), bilinearly, wrapping in u: evaluated here, not by the renderer's code.
glm::dvec3 studioRadiance(const environment::EquirectMap& map, glm::dvec3 d) {
  const double pi = std::numbers::pi;
  const double u = std::atan2(d.z, d.x) / (2.0 * pi) + 0.5, v = std::asin(std::clamp(d.y, -1.0, 1.0)) / pi + 0.5;
  const double x = u * map.width - 0.5, y = (1.0 - v) * map.height - 0.5;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto at = [&](int tx, int ty) {
    return glm::dvec3(map.at(((tx % map.width) + map.width) % map.width, std::clamp(ty, 0, map.height - 1)));
  };
  return glm::mix(glm::mix(at(x0, y0), at(x0 + 1, y0), fx), glm::mix(at(x0, y0 + 1), at(x0 + 1, y0 + 1), fx), fy);
}

TEST(DefaultModelLights, ASmoothMetalSphereReflectsTheStudioOnBothBackends) {
  test::TempDir dir;
  writeMetalSphere(dir / "sphere.gltf");
  import::ModelLibrary library;
  scene::Scene s = library.sceneFor(dir / "sphere.gltf", 160, 160);
  ASSERT_EQ(s.lights.size(), 2u);
  ASSERT_EQ(s.lights[0].type, shading::LIGHT_ENVIRONMENT);
  // Orthographic, so that each pixel's reflected direction is known exactly.
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.height = 2.5f;
  s.camera.target = glm::vec3(0.0f);
  const scene::PreparedScene prepared = library.prepare(s);
  const environment::EquirectMap studio = *environment::environmentPreset("studio");

  const glm::dvec3 f = glm::normalize(glm::dvec3(s.camera.target - s.camera.position));
  const glm::dvec3 r = glm::normalize(glm::cross(f, glm::dvec3(s.camera.up))), u = glm::cross(r, f);
  // Where the sphere's centre and its right and top edges land in the image (pixels).
  auto window = [&](glm::dvec3 p) {
    const glm::vec4 c = prepared.clipFromWorld * glm::vec4(glm::vec3(p), 1.0f);
    return glm::dvec2((c.x / c.w * 0.5 + 0.5) * prepared.render.width,
                      (0.5 - c.y / c.w * 0.5) * prepared.render.height);
  };
  const glm::dvec2 centre = window(glm::dvec3(0.0)), right = window(r) - centre, up = window(u) - centre;
  for (const render::BackendKind backend : {render::BackendKind::Cpu, render::BackendKind::Gl}) {
    SCOPED_TRACE(render::toString(backend));
    render::RenderOptions options;
    options.backend = backend;
    const Image img = test::sharedRenderer().render(prepared, options).image;
    // Inside 0.95 of the disc: every pixel reflects r = 2 (n.v) n - v, v = -f. A clamp at 1
    // on both sides keeps the key light's pin-point highlight (a few pixels) from dominating.
    double rendered = 0.0, expected = 0.0;
    int pixels = 0, close = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) {
        const double sx = (x + 0.5 - centre.x) / right.x, sy = (y + 0.5 - centre.y) / up.y;
        if (sx * sx + sy * sy > 0.95 * 0.95) continue;
        const glm::dvec3 n = sx * r + sy * u - std::sqrt(1.0 - sx * sx - sy * sy) * f;
        const glm::dvec3 reflected = 2.0 * glm::dot(n, -f) * n + f;
        const glm::dvec3 want = double(import::kDefaultEnvironmentIntensity) * studioRadiance(studio, reflected);
        const glm::vec4 got = img.at(x, y);
        for (int c = 0; c < 3; ++c) {
          rendered += std::min(double(got[c]), 1.0);
          expected += std::min(want[c], 1.0);
        }
        ++pixels;
        // Per pixel within 10% (plus 0.01): the radiance level 0 resamples the map into cube
        // faces, which softens the panels' edges by a texel.
        if (glm::all(glm::lessThanEqual(glm::abs(glm::dvec3(got) - want), 0.1 * want + 0.01))) ++close;
      }
    ASSERT_GT(pixels, 10000);
    rendered /= 3.0 * pixels;
    expected /= 3.0 * pixels;
    // The three-point rig with ambient 0.08 gave such a sphere a mean of 0.074 (a
    // uniform environment of 0.08 through F = 1, plus three pin-points); the studio gives
    // its own mean within 3% (measured: 0.8%; 97.9% of the pixels within 10%).
    EXPECT_GT(expected, 0.2);
    EXPECT_NEAR(rendered, expected, 0.03 * expected);
    EXPECT_GT(double(close) / pixels, 0.95);
  }
}

}  // namespace
}  // namespace shadelab
