#include <shadelab/render/cpu/cpu_backend.h>

#include <shadelab/core/color.h>
#include <shadelab/core/error.h>
#include <shadelab/geometry/primitives.h>
#include <shadelab/render/cpu/isa.h>
#include <shadelab/render/draw_order.h>
#include <shadelab/scene/scene_json.h>
#include <shadelab/shading/frame.h>

#include <gtest/gtest.h>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <string>

namespace shadelab::render::cpu {
namespace {

using scene::Interpolation;
using scene::Shading;

// A PreparedScene built the way scene::prepareScene builds one, around a given camera.
scene::PreparedScene makeScene(int width, int height, const scene::Camera& camera) {
  scene::PreparedScene s;
  s.render.width = width;
  s.render.height = height;
  s.render.background = glm::vec3(0.0f);
  s.camera = camera;
  s.viewFromWorld = camera.viewFromWorld();
  s.clipFromView = camera.clipFromView(float(width) / float(height));
  s.clipFromWorld = s.clipFromView * s.viewFromWorld;
  s.eye = camera.position;
  s.towardCamera = glm::normalize(camera.position - camera.target);
  s.orthographic = camera.projection == scene::Projection::Orthographic;
  return s;
}

// Orthographic camera on +z whose world units are pixels of a size x size image, with the
// world origin at the image centre.
scene::Camera pixelCamera(int size) {
  scene::Camera c;
  c.projection = scene::Projection::Orthographic;
  c.position = glm::vec3(0.0f, 0.0f, 200.0f);
  c.height = float(size);
  c.near = 1.0f;
  c.far = 400.0f;
  return c;
}

scene::Material emissiveMaterial(glm::vec3 color) {
  scene::Material m;
  m.model = shading::MODEL_LAMBERT;
  m.ambient = m.diffuse = m.specular = glm::vec3(0.0f);
  m.emissive = color;
  return m;
}

void addMesh(scene::PreparedScene& s, geometry::Mesh mesh, const scene::Material& material,
             const glm::mat4& worldFromObject = glm::mat4(1.0f)) {
  if (mesh.normals.empty()) mesh.normals.assign(mesh.positions.size(), glm::vec3(0.0f, 0.0f, 1.0f));
  if (mesh.tangents.empty()) mesh.tangents.assign(mesh.positions.size(), glm::vec4(1.0f, 0.0f, 0.0f, 1.0f));
  scene::DrawItem item;
  item.mesh = std::make_shared<const geometry::Mesh>(std::move(mesh));
  item.material = material;
  item.worldFromObject = worldFromObject;
  item.normalFromObject = glm::inverseTranspose(glm::mat3(worldFromObject));
  s.items.push_back(std::move(item));
}

geometry::Mesh triangles(const std::vector<glm::vec3>& positions) {
  geometry::Mesh m;
  m.positions = positions;
  for (std::uint32_t i = 0; i < positions.size(); ++i) m.indices.push_back(i);
  return m;
}

shading::PunctualLight directional(glm::vec3 direction, glm::vec3 radiance = glm::vec3(1.0f)) {
  scene::Light l;
  l.type = shading::LIGHT_DIRECTIONAL;
  l.direction = direction;
  l.color = radiance;
  return scene::resolveLight(l);
}

shading::PunctualLight pointLight(glm::vec3 position) {
  scene::Light l;
  l.type = shading::LIGHT_POINT;
  l.position = position;
  l.intensity = 20.0f;
  l.attenuation = glm::vec3(1.0f, 0.0f, 1.0f);
  return scene::resolveLight(l);
}

RenderResult render(const scene::PreparedScene& s, RasterStrategy strategy = RasterStrategy::Tiled, int threads = 2,
                    bool countWrites = false, CpuIsa isa = CpuIsa::Auto) {
  RenderOptions o;
  o.backend = BackendKind::Cpu;
  o.strategy = strategy;
  o.threads = threads;
  o.countWrites = countWrites;
  o.isa = isa;
  return renderCPU(s, o);
}

bool identical(const Image& a, const Image& b) {
  return a.width() == b.width() && a.height() == b.height() &&
         std::memcmp(a.pixels().data(), b.pixels().data(), a.pixels().size() * sizeof(glm::vec4)) == 0;
}

// GL window coordinates of the centre of image pixel (x, row).
glm::vec2 windowCentre(const Image& image, int x, int row) {
  return glm::vec2(float(x) + 0.5f, float(image.height() - 1 - row) + 0.5f);
}

// A lit test scene: a sphere and a tilted plane under a point light, perspective camera.
scene::PreparedScene litScene(Shading shading, Interpolation interpolation, int samples) {
  scene::Camera cam;
  cam.position = glm::vec3(0.5f, 1.0f, 4.0f);
  cam.fovY = 50.0f;
  scene::PreparedScene s = makeScene(96, 72, cam);
  s.render.shading = shading;
  s.render.interpolation = interpolation;
  s.render.samples = samples;
  s.render.background = glm::vec3(0.1f, 0.2f, 0.3f);
  scene::Material m;
  m.model = shading::MODEL_BLINN_PHONG;
  addMesh(s, geometry::uvSphere(1.0f, 12, 24), m);
  scene::Material ct;
  ct.model = shading::MODEL_COOK_TORRANCE;
  ct.energyCompensation = true;
  addMesh(s, geometry::plane(6.0f, 2), ct,
          glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, -1.0f, 0.0f)) *
              glm::rotate(glm::mat4(1.0f), glm::radians(10.0f), glm::vec3(1.0f, 0.0f, 0.0f)));
  s.shadingLights.push_back(pointLight(glm::vec3(2.0f, 3.0f, 2.0f)));
  s.shadingLights.push_back(directional(glm::vec3(-1.0f, -0.5f, -0.2f), glm::vec3(0.3f)));
  return s;
}

// Two triangles sharing a diagonal, with every edge through pixel centres: the top-left rule
// decides every one of those centres, and the shared one goes to exactly one triangle.
TEST(CpuBackend, TopLeftRuleOnSharedEdges) {
  scene::PreparedScene s = makeScene(64, 64, pixelCamera(64));
  s.render.shading = Shading::Flat;
  // Window square [2.5, 12.5]^2 (world = window - 32), split along x = y.
  const float a = 2.5f - 32.0f, b = 12.5f - 32.0f;
  addMesh(s, triangles({{a, a, 0}, {b, a, 0}, {b, b, 0}, {a, a, 0}, {b, b, 0}, {a, b, 0}}),
          emissiveMaterial(glm::vec3(1.0f)));
  const RenderResult r = render(s, RasterStrategy::Tiled, 1, true);
  for (int row = 0; row < 64; ++row) {
    for (int x = 0; x < 64; ++x) {
      const glm::vec2 c = windowCentre(r.writeCounts, x, row);
      // Left edge x = 2.5 and top edge y = 12.5 included; right and bottom excluded.
      const bool inside = c.x >= 2.5f && c.x < 12.5f && c.y > 2.5f && c.y <= 12.5f;
      ASSERT_EQ(r.writeCounts.at(x, row).x, inside ? 1.0f : 0.0f) << "pixel " << x << ", " << row;
    }
  }
  EXPECT_EQ(r.stats.fragmentInvocations, 100u);
  EXPECT_EQ(r.stats.trianglesDrawn, 2u);
  const RenderResult scan = render(s, RasterStrategy::Scanline, 1, true);
  EXPECT_TRUE(identical(r.writeCounts, scan.writeCounts));
}

// A closed sphere of ~10k small triangles: every pixel inside its outline is written exactly
// once (back faces culled, front faces tile the disc without gaps or overlaps).
TEST(CpuBackend, WatertightSphere) {
  for (int samples : {1, 4}) {
    for (RasterStrategy strategy : {RasterStrategy::Tiled, RasterStrategy::Scanline}) {
      scene::PreparedScene s = makeScene(200, 200, pixelCamera(200));
      s.render.shading = Shading::Flat;
      s.render.samples = samples;
      addMesh(s, geometry::uvSphere(90.0f, 50, 100), emissiveMaterial(glm::vec3(1.0f)));
      ASSERT_EQ(s.items[0].mesh->triangleCount(), 9800u);
      const RenderResult r = render(s, strategy, 2, true);
      int inside = 0, partial = 0;
      for (int row = 0; row < 200; ++row) {
        for (int x = 0; x < 200; ++x) {
          const glm::vec2 c = windowCentre(r.image, x, row) - glm::vec2(100.0f);
          const float d = glm::length(c);
          const float writes = r.writeCounts.at(x, row).x;
          ASSERT_LE(writes, 1.0f) << "pixel " << x << ", " << row << " samples " << samples;
          // The polygon's outline lies within 90 (1 - cos(pi/100)) < 0.05 px of the circle.
          if (d < 88.5f) {
            ASSERT_EQ(writes, 1.0f) << "pixel " << x << ", " << row;
            ASSERT_EQ(r.image.at(x, row).w, 1.0f);
            ++inside;
          }
          if (d > 91.5f) {
            ASSERT_EQ(writes, 0.0f);
          }
          const float alpha = r.image.at(x, row).w;
          if (alpha > 0.0f && alpha < 1.0f) ++partial;
        }
      }
      EXPECT_GT(inside, 24000);
      if (samples == 4) {
        EXPECT_GT(partial, 300);  // MSAA coverage on the rim
      } else {
        EXPECT_EQ(partial, 0);
      }
    }
  }
}

// A floor triangle reaching behind the eye: clipped at the near plane, its visible part is
// exactly the pixels whose view ray hits the triangle beyond the near plane (below the
// horizon); without clipping the vertex behind the eye would fold it over the sky.
TEST(CpuBackend, NearPlaneClipping) {
  scene::Camera cam;
  cam.position = glm::vec3(0.0f);
  cam.target = glm::vec3(0.0f, 0.0f, -1.0f);
  cam.fovY = 90.0f;
  cam.near = 0.1f;
  scene::PreparedScene s = makeScene(64, 64, cam);
  s.render.shading = Shading::Flat;
  const glm::vec3 p0(0.0f, -1.0f, 10.0f), p1(40.0f, -1.0f, -30.0f), p2(-40.0f, -1.0f, -30.0f);
  addMesh(s, triangles({p0, p1, p2}), emissiveMaterial(glm::vec3(1.0f)));
  for (Interpolation interp : {Interpolation::Perspective, Interpolation::Screen}) {
    s.render.interpolation = interp;
    const RenderResult r = render(s);
    int covered = 0, mismatched = 0;
    for (int row = 0; row < 64; ++row) {
      for (int x = 0; x < 64; ++x) {
        // Ray through the pixel centre (fov 90, aspect 1: ndc = view direction / -z).
        const auto hits = [&](glm::vec2 w) {
          const glm::vec3 dir((w.x / 32.0f - 1.0f), (w.y / 32.0f - 1.0f), -1.0f);
          if (dir.y >= 0.0f) return false;
          const glm::vec3 p = dir * (-1.0f / dir.y);
          if (p.z > -cam.near) return false;
          const auto side = [&](glm::vec3 a, glm::vec3 b) {
            return (b.x - a.x) * (p.z - a.z) - (b.z - a.z) * (p.x - a.x);
          };
          const float e0 = side(p0, p1), e1 = side(p1, p2), e2 = side(p2, p0);
          return (e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0);
        };
        const glm::vec2 c = windowCentre(r.image, x, row);
        const bool expected = hits(c);
        const bool got = r.image.at(x, row).w > 0.0f;
        covered += got ? 1 : 0;
        if (got != expected) {
          ++mismatched;
          // Only where the outline passes through the pixel.
          bool boundary = false;
          for (glm::vec2 d : {glm::vec2(-0.5f, 0), glm::vec2(0.5f, 0), glm::vec2(0, -0.5f), glm::vec2(0, 0.5f)})
            boundary |= hits(c + d) != expected;
          EXPECT_TRUE(boundary) << "pixel " << x << ", " << row;
        }
      }
    }
    EXPECT_GT(covered, 1500);  // most of the lower half (2048 pixels)
    EXPECT_LT(mismatched, 10);
    for (int row = 0; row < 31; ++row)  // nothing above the horizon
      for (int x = 0; x < 64; ++x) ASSERT_EQ(r.image.at(x, row).w, 0.0f);
  }
}

TEST(CpuBackend, BackFacesCulledByWinding) {
  scene::PreparedScene s = makeScene(32, 32, pixelCamera(32));
  s.render.shading = Shading::Flat;
  // Left: counter-clockwise seen from the camera (front); right: clockwise (back).
  addMesh(s, triangles({{-14, -10, 0}, {-2, -10, 0}, {-8, 10, 0}, {2, -10, 0}, {8, 10, 0}, {14, -10, 0}}),
          emissiveMaterial(glm::vec3(1.0f)));
  const auto coverage = [](const Image& im, int x0, int x1) {
    int n = 0;
    for (int row = 0; row < im.height(); ++row)
      for (int x = x0; x < x1; ++x) n += im.at(x, row).w > 0.0f ? 1 : 0;
    return n;
  };
  s.render.cull = scene::CullMode::Back;
  RenderResult r = render(s);
  EXPECT_GT(coverage(r.image, 0, 16), 100);
  EXPECT_EQ(coverage(r.image, 16, 32), 0);
  EXPECT_EQ(r.stats.trianglesDrawn, 1u);
  s.render.cull = scene::CullMode::None;
  r = render(s);
  EXPECT_EQ(coverage(r.image, 16, 32), coverage(r.image, 0, 16));  // mirror images
  EXPECT_EQ(r.stats.trianglesDrawn, 2u);
}

TEST(CpuBackend, NearerObjectWinsDepthTest) {
  for (bool nearFirst : {true, false}) {
    scene::PreparedScene s = makeScene(32, 32, pixelCamera(32));
    s.render.shading = Shading::Flat;
    const auto quad = [](float z) {
      return triangles({{-10, -10, z}, {10, -10, z}, {10, 10, z}, {-10, -10, z}, {10, 10, z}, {-10, 10, z}});
    };
    const glm::vec3 red(1, 0, 0), green(0, 1, 0);
    if (nearFirst) {
      addMesh(s, quad(1.0f), emissiveMaterial(green));
      addMesh(s, quad(-1.0f), emissiveMaterial(red));
    } else {
      addMesh(s, quad(-1.0f), emissiveMaterial(red));
      addMesh(s, quad(1.0f), emissiveMaterial(green));
    }
    const RenderResult r = render(s);
    EXPECT_EQ(r.image.rgb(16, 16), green);
    EXPECT_EQ(r.image.at(1, 1), glm::vec4(0.0f));  // background, alpha 0
  }
}

TEST(CpuBackend, ScanlineAndTiledBitIdentical) {
  for (Shading shading : {Shading::Flat, Shading::Gouraud, Shading::Phong}) {
    for (Interpolation interp : {Interpolation::Perspective, Interpolation::Screen}) {
      for (int samples : {1, 4}) {
        const scene::PreparedScene s = litScene(shading, interp, samples);
        const RenderResult tiled = render(s, RasterStrategy::Tiled);
        const RenderResult scan = render(s, RasterStrategy::Scanline);
        EXPECT_TRUE(identical(tiled.image, scan.image))
            << scene::toString(shading) << " " << scene::toString(interp) << " x" << samples;
        EXPECT_EQ(tiled.stats.fragmentInvocations, scan.stats.fragmentInvocations);
        EXPECT_GT(tiled.stats.fragmentInvocations, 2000u);
      }
    }
  }
}

// Triangles of every width from 1 to 66 pixels, inside one tile (from its first column:
// width 63.15 covers all 64 of them) and across a tile edge, sloped in depth and lit by a
// near light (phong, so that a wrong pixel, depth or centre offset shows; flat, whose colour
// the rows write themselves; gouraud): the tiled strategy, whose rows of up to 64 columns run
// as AVX-512 vectors on CPUs that have them (wider ones, and others, take the scalar paths),
// gives the scanline strategy's image bit for bit. A triangle in front hides part of each,
// through the depth test.
TEST(CpuBackend, TiledMatchesScanlineForEveryBoxWidth) {
  for (int w = 1; w <= 66; ++w) {
    const float W = float(w) + 0.15f, bottom = 5.7f;
    for (const auto& [left, shading] :
         {std::pair{64.45f, Shading::Phong}, std::pair{64.0f - 0.4f * W - 0.3f, Shading::Phong},
          std::pair{64.45f, Shading::Flat}, std::pair{64.0f - 0.4f * W - 0.3f, Shading::Flat},
          std::pair{64.45f, Shading::Gouraud}}) {
      scene::PreparedScene s = makeScene(128, 128, pixelCamera(128));
      s.render.shading = shading;
      const auto at = [](float x, float y, float z) { return glm::vec3(x - 64.0f, y - 64.0f, z); };
      // A vertical right edge, so that the last column is covered on every row.
      addMesh(s,
              triangles({at(left + W - 0.05f, bottom + W, 30.0f), at(left, bottom + 0.3f * W, -20.0f),
                         at(left + W - 0.05f, bottom + 0.2f, 10.0f)}),
              scene::Material{});
      addMesh(s,
              triangles({at(left + 0.5f * W, bottom - 1.0f, 60.0f), at(left + 0.5f * W + 3.0f, bottom + W, 60.0f),
                         at(left + 0.5f * W - 2.0f, bottom + 0.7f * W, 60.0f)}),
              emissiveMaterial(glm::vec3(0.2f, 0.9f, 0.4f)));
      s.shadingLights.push_back(pointLight(at(left + 0.5f * W, bottom + 0.5f * W, 40.0f)));
      const RenderResult tiled = render(s, RasterStrategy::Tiled);
      const RenderResult scan = render(s, RasterStrategy::Scanline);
      EXPECT_TRUE(identical(tiled.image, scan.image)) << scene::toString(shading) << " width " << w << " at " << left;
      EXPECT_EQ(tiled.stats.fragmentInvocations, scan.stats.fragmentInvocations)
          << scene::toString(shading) << " width " << w << " at " << left;
      EXPECT_GT(tiled.stats.fragmentInvocations, std::uint64_t(w / 3)) << "width " << w;
    }
  }
}

// The kernels compiled for each instruction set this CPU has compute the same image, up to
// the rounding of FMA contraction and of each set's libmvec (measured at most 3.4e-6, the
// baseline's phong; 2e-5 allows for other CPUs' libmvec paths, and a wrong kernel is off by
// far more), and the background exactly. An odd width puts rows off the 64-byte boundaries the resolve streams on.
TEST(CpuBackend, EveryKernelInstructionSetRendersTheSameImage) {
  const CpuIsa native = widestIsa();
  int others = 0;
  for (Shading shading : {Shading::Gouraud, Shading::Phong}) {
    scene::PreparedScene s = litScene(shading, Interpolation::Perspective, 1);
    s.render.width = 97;
    const RenderResult reference = render(s);
    for (CpuIsa isa : {CpuIsa::X86_64, CpuIsa::Avx2, CpuIsa::Avx512}) {
      if (isa == native || !cpuHas(isa)) continue;
      ++others;
      const RenderResult r = render(s, RasterStrategy::Tiled, 2, false, isa);
      float maxDiff = 0.0f;
      for (std::size_t i = 0; i < r.image.pixels().size(); ++i) {
        const glm::vec4 a = reference.image.pixels()[i], b = r.image.pixels()[i];
        if (a.w == 0.0f) {
          ASSERT_EQ(a, b) << toString(isa) << " background, pixel " << i;
        }
        for (int k = 0; k < 4; ++k) maxDiff = std::max(maxDiff, std::abs(a[k] - b[k]));
      }
      EXPECT_LE(maxDiff, 2e-5f) << toString(isa) << " " << scene::toString(shading);
      std::printf("[ measured ] %s against %s, %s: max abs difference %.3g\n", std::string(toString(isa)).c_str(),
                  std::string(toString(native)).c_str(), std::string(scene::toString(shading)).c_str(),
                  double(maxDiff));
      EXPECT_EQ(r.stats.fragmentInvocations, reference.stats.fragmentInvocations) << toString(isa);
    }
  }
  if (native != CpuIsa::X86_64) {
    EXPECT_GE(others, 2);  // at least the baseline set besides the native one, for both shadings
  }
}

TEST(CpuBackend, AnInstructionSetTheCpuLacksIsAUsageError) {
  const scene::PreparedScene s = litScene(Shading::Phong, Interpolation::Perspective, 1);
  for (CpuIsa isa : {CpuIsa::X86_64, CpuIsa::Avx2, CpuIsa::Avx512}) {
    if (cpuHas(isa)) {
      EXPECT_GT(render(s, RasterStrategy::Tiled, 1, false, isa).stats.fragmentInvocations, 2000u) << toString(isa);
      continue;
    }
    try {
      render(s, RasterStrategy::Tiled, 1, false, isa);
      ADD_FAILURE() << toString(isa) << " rendered on a CPU without it";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Usage);
      EXPECT_NE(std::string(e.what()).find(std::string(toString(isa))), std::string::npos) << e.what();
    }
  }
}

// The AVX-512 setup of 16 triangles at a time (setup.cpp, setupBlock16) makes the setup
// triangles the scalar path makes: the same survivors in the same order (flat colours are
// per survivor), write counts and fragments, and the same image up to the kernels' own
// rounding (as above). Tiny and larger triangles of two interpenetrating spheres, triangles
// whose area2 exceeds 32 bits, a floor through the near plane (clipped lanes inside the
// blocks), a translucent sphere (front faces culled in its first step), both cull modes.
TEST(CpuBackend, VectorSetupMakesTheScalarSetupsTriangles) {
  if (!cpuHas(CpuIsa::Avx512)) GTEST_SKIP() << "this CPU has no AVX-512";
  scene::Camera cam;
  cam.position = glm::vec3(0.3f, 0.4f, 4.0f);
  cam.fovY = 50.0f;
  cam.near = 0.5f;
  scene::PreparedScene s = makeScene(320, 240, cam);
  s.render.background = glm::vec3(0.1f, 0.2f, 0.3f);
  scene::Material m;
  m.model = shading::MODEL_BLINN_PHONG;
  addMesh(s, geometry::uvSphere(1.0f, 90, 180), m);  // mostly tiny triangles: 2-3 pixels a side
  addMesh(s, geometry::uvSphere(0.8f, 30, 60), m, glm::translate(glm::mat4(1.0f), glm::vec3(0.9f, 0.3f, 0.2f)));
  addMesh(s, geometry::plane(30.0f, 4), m,  // 32 triangles behind, each of area2 above 2^33
          glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, -3.0f)) *
              glm::rotate(glm::mat4(1.0f), glm::radians(80.0f), glm::vec3(1.0f, 0.0f, 0.0f)));
  addMesh(s, geometry::plane(40.0f, 12), m, glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, -1.2f, 0.0f)));
  scene::Material glass = m;
  glass.opacity = 0.5f;
  addMesh(s, geometry::uvSphere(0.5f, 40, 80), glass, glm::translate(glm::mat4(1.0f), glm::vec3(-1.2f, 0.2f, 1.0f)));
  s.shadingLights.push_back(pointLight(glm::vec3(2.0f, 3.0f, 2.0f)));
  for (Shading shading : {Shading::Flat, Shading::Gouraud}) {
    for (scene::CullMode cull : {scene::CullMode::Back, scene::CullMode::None}) {
      s.render.shading = shading;
      s.render.cull = cull;
      const std::string what = std::string(scene::toString(shading)) + ", cull " + std::string(scene::toString(cull));
      const RenderResult vector = render(s, RasterStrategy::Tiled, 2, true, CpuIsa::Avx512);
      const RenderResult scalar = render(s, RasterStrategy::Tiled, 2, true, CpuIsa::X86_64);
      EXPECT_TRUE(identical(vector.writeCounts, scalar.writeCounts)) << what;
      EXPECT_EQ(vector.stats.trianglesDrawn, scalar.stats.trianglesDrawn) << what;
      EXPECT_EQ(vector.stats.fragmentInvocations, scalar.stats.fragmentInvocations) << what;
      EXPECT_GT(vector.stats.trianglesDrawn, 10000u) << what;
      float maxDiff = 0.0f;
      for (std::size_t i = 0; i < vector.image.pixels().size(); ++i)
        for (int k = 0; k < 4; ++k)
          maxDiff = std::max(maxDiff, std::abs(vector.image.pixels()[i][k] - scalar.image.pixels()[i][k]));
      EXPECT_LE(maxDiff, 2e-5f) << what;
    }
  }
}

// Edges through pixel centres, where the top-left rule alone decides: grids of squares with
// corners on pixel centres, split along alternating diagonals, of 2 pixels a side (tiny
// triangles), 6 (small boxes: the per-pixel rows, or the AVX-512 rows), 10 and 20 (spans),
// with 1 and 4 samples: every pixel of the grid written once (each sample once), by every
// instruction set and the reference path, with both strategies.
TEST(CpuBackend, EdgesThroughPixelCentresAreCoveredExactlyOnce) {
  for (float cell : {2.0f, 6.0f, 10.0f, 20.0f}) {
    scene::PreparedScene grid = makeScene(64, 64, pixelCamera(64));
    grid.render.shading = Shading::Flat;
    grid.render.cull = scene::CullMode::None;
    const int n = int(60.0f / cell);
    std::vector<glm::vec3> p;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const float x0 = 2.5f - 32.0f + cell * float(i), y0 = 2.5f - 32.0f + cell * float(j);
        const glm::vec3 a(x0, y0, 0), b(x0 + cell, y0, 0), c(x0 + cell, y0 + cell, 0), d(x0, y0 + cell, 0);
        if ((i + j) % 2 == 0) p.insert(p.end(), {a, b, c, a, c, d});
        else p.insert(p.end(), {a, b, d, b, c, d});
      }
    addMesh(grid, triangles(p), emissiveMaterial(glm::vec3(1.0f)));
    const int side = int(cell) * n;
    for (int samples : {1, 4}) {
      grid.render.samples = samples;
      for (CpuIsa isa : {CpuIsa::Scalar, CpuIsa::X86_64, CpuIsa::Avx2, CpuIsa::Avx512}) {
        if (!cpuHas(isa)) continue;
        for (RasterStrategy strategy : {RasterStrategy::Tiled, RasterStrategy::Scanline}) {
          const RenderResult r = render(grid, strategy, 1, true, isa);
          const std::string what = "cell " + std::to_string(int(cell)) + ", x" + std::to_string(samples) + ", " +
                                   std::string(toString(isa)) +
                                   (strategy == RasterStrategy::Tiled ? " tiled" : " scanline");
          float most = 0.0f;
          for (const glm::vec4& w : r.writeCounts.pixels()) most = std::max(most, w.x);
          EXPECT_EQ(most, 1.0f) << what;
          if (samples == 1) {
            EXPECT_EQ(r.stats.fragmentInvocations, std::uint64_t(side * side)) << what;
            continue;
          }
          // Every sample of the pixels wholly inside the grid (window [2.5, 62.5]^2) covered.
          int partial = 0;
          for (int row = 2; row < 61; ++row)
            for (int x = 3; x < 62; ++x) partial += r.image.at(x, row).w == 1.0f ? 0 : 1;
          EXPECT_EQ(partial, 0) << what;
        }
      }
    }
  }
}

TEST(CpuBackend, SameImageForAnyThreadCount) {
  // renderCPU honours the requested count even beyond the hardware's.
  for (int samples : {1, 8}) {
    const scene::PreparedScene s = litScene(Shading::Phong, Interpolation::Perspective, samples);
    const RenderResult one = render(s, RasterStrategy::Tiled, 1);
    EXPECT_TRUE(identical(one.image, render(s, RasterStrategy::Tiled, 2).image));
    EXPECT_TRUE(identical(one.image, render(s, RasterStrategy::Tiled, 8).image));
    EXPECT_TRUE(identical(one.image, render(s, RasterStrategy::Scanline, 8).image));
  }
}

// An orthographic camera's rays all run along its view direction: every pixel the sphere
// leaves uncovered shows the map there (environmentBackground at target - position, alpha
// 1), and a pixel it covers is the sphere's colour alone, as without the background.
TEST(CpuBackend, OrthographicEnvironmentBackgroundIsTheViewDirection) {
  const auto chart = [](bool background) {
    return scene::prepareScene(scene::parseSceneText(
        std::string(R"({"camera": {"projection": "orthographic", "position": [1, 2, 5], "target": [0, 0, 0],
          "height": 3, "near": 1, "far": 20},
          "lights": [{"type": "environment", "preset": "studio", "rotation": 30, "background": )") +
        (background ? "true" : "false") + R"(}],
          "objects": [{"mesh": {"primitive": "uv-sphere", "radius": 0.5}}],
          "render": {"width": 40, "height": 30, "samples": 1}})"));
  };
  const scene::PreparedScene s = chart(true);
  const RenderResult shown = render(s), hidden = render(chart(false));
  const shading::EnvironmentShading e{s.environmentLighting, s.environment->sampler()};
  const glm::vec3 expected = e.sampler.environmentBackground(e.light, glm::normalize(glm::vec3(-1.0f, -2.0f, -5.0f)));
  ASSERT_GT(expected.x + expected.y + expected.z, 0.0f);
  int covered = 0;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      const glm::vec4 p = shown.image.at(x, y), q = hidden.image.at(x, y);
      if (q.w == 1.0f) {
        ++covered;
        EXPECT_EQ(std::memcmp(&p, &q, sizeof p), 0) << x << ", " << y;
        continue;
      }
      ASSERT_EQ(q.w, 0.0f) << x << ", " << y;
      EXPECT_EQ(p.w, 1.0f);
      // Relative 1e-3: the direction through the inverse matrix and target - position differ
      // by float rounding, which moves the bilinear lookup by a small fraction of a texel.
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], expected[c], 1e-3f * expected[c]) << x << ", " << y;
    }
  EXPECT_NEAR(covered, 3.14159 * 5.0 * 5.0, 12.0);  // a disc of radius 0.5 / 3 * 30 = 5 pixels
}

// A half-transparent sphere in front of an opaque cube, both emissive (one colour each):
// where they overlap the pixel is the sphere's colour blended over the cube's twice (its back
// faces, then its front faces: render::drawOrder), colour = src a + dst (1 - a), alpha =
// a + dst_a (1 - a); over the background likewise, starting from alpha 0; elsewhere the cube
// alone. The two colours come from rendering each object alone, opaque.
TEST(CpuBackend, TransparentSphereBlendsOverOpaqueCube) {
  const glm::vec3 cubeColor(0.2f, 0.6f, 0.9f), sphereColor(1.0f, 0.3f, 0.1f), background(0.1f, 0.1f, 0.1f);
  const float a = 0.5f;
  const auto makeLayered = [&](bool cube, bool sphere, float opacity) {
    scene::PreparedScene s = makeScene(64, 64, pixelCamera(64));
    s.render.shading = Shading::Flat;
    s.render.background = background;
    if (cube)
      addMesh(s, geometry::cube(24.0f), emissiveMaterial(cubeColor),
              glm::translate(glm::mat4(1.0f), glm::vec3(8.0f, 0.0f, -20.0f)));
    if (sphere) {
      scene::Material glass = emissiveMaterial(sphereColor);
      glass.opacity = opacity;
      addMesh(s, geometry::uvSphere(14.0f, 24, 48), glass,
              glm::translate(glm::mat4(1.0f), glm::vec3(-6.0f, 0.0f, 20.0f)));
    }
    return s;
  };
  const RenderResult cubeAlone = render(makeLayered(true, false, 1.0f));
  const RenderResult sphereAlone = render(makeLayered(false, true, 1.0f));
  const scene::PreparedScene both = makeLayered(true, true, a);
  const RenderResult r = render(both);
  const auto over = [&](glm::vec3 src, glm::vec4 dst) {
    return glm::vec4(src * a + glm::vec3(dst) * (1.0f - a), a + dst.w * (1.0f - a));
  };
  int overlap = 0, sphereOnly = 0, cubeOnly = 0;
  for (int row = 0; row < 64; ++row) {
    for (int x = 0; x < 64; ++x) {
      const glm::vec4 c = cubeAlone.image.at(x, row), sp = sphereAlone.image.at(x, row), got = r.image.at(x, row);
      if (c.w != 1.0f && c.w != 0.0f) continue;  // no partial coverage without MSAA
      glm::vec4 expected = c.w > 0.0f ? glm::vec4(cubeColor, 1.0f) : glm::vec4(background, 0.0f);
      if (sp.w > 0.0f) {
        ASSERT_EQ(glm::vec3(sp), sphereColor);
        expected = over(sphereColor, over(sphereColor, expected));
        ++(c.w > 0.0f ? overlap : sphereOnly);
      } else if (c.w > 0.0f) {
        ++cubeOnly;
      }
      for (int k = 0; k < 4; ++k)
        ASSERT_NEAR(got[k], expected[k], 1e-6f) << "pixel " << x << ", " << row << " channel " << k;
    }
  }
  EXPECT_GT(overlap, 100);
  EXPECT_GT(sphereOnly, 100);
  EXPECT_GT(cubeOnly, 100);
  // Blending is deterministic per tile: any thread count, either strategy, same image.
  EXPECT_TRUE(identical(r.image, render(both, RasterStrategy::Tiled, 1).image));
  EXPECT_TRUE(identical(r.image, render(both, RasterStrategy::Scanline, 8).image));
}

// A transparent object hidden behind an opaque one is tested against its depth and leaves
// the image unchanged; a transparent one in front writes no depth: `near` (z = 5, its bounds'
// centre far to the side, so drawOrder draws it first) does not hide `far` (z = 4, drawn
// after it), which blends over it although it lies behind it, as in GL.
TEST(CpuBackend, TransparentItemsTestButDoNotWriteDepth) {
  scene::PreparedScene s = makeScene(32, 32, pixelCamera(32));
  s.render.shading = Shading::Flat;
  const auto quad = [](float x0, float x1, float z) {
    return triangles({{x0, -10, z}, {x1, -10, z}, {x1, 10, z}, {x0, -10, z}, {x1, 10, z}, {x0, 10, z}});
  };
  scene::Material red = emissiveMaterial(glm::vec3(1.0f, 0.0f, 0.0f));
  red.opacity = 0.25f;
  scene::Material blue = emissiveMaterial(glm::vec3(0.0f, 0.0f, 1.0f));
  blue.opacity = 0.5f;
  addMesh(s, quad(-10, 10, 0.0f), emissiveMaterial(glm::vec3(0.0f, 1.0f, 0.0f)));  // opaque
  addMesh(s, quad(-10, 10, -5.0f), red);                                           // behind it
  EXPECT_EQ(render(s).image.at(16, 16), glm::vec4(0.0f, 1.0f, 0.0f, 1.0f));
  addMesh(s, quad(-10, 190, 5.0f), red);  // near
  addMesh(s, quad(-10, 10, 4.0f), blue);  // far
  ASSERT_EQ(render::drawOrder(s).back().item, 3u);
  const glm::vec4 opaque(0.0f, 1.0f, 0.0f, 1.0f);
  const glm::vec4 nearOver(0.25f, 0.75f * opaque.y, 0.0f, 0.25f + 0.75f * opaque.w);
  const glm::vec4 farOver(0.5f * nearOver.x, 0.5f * nearOver.y, 0.5f, 0.5f + 0.5f * nearOver.w);
  const glm::vec4 got = render(s).image.at(16, 16);
  for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(got[k], farOver[k]) << "channel " << k;
}

TEST(CpuBackend, ExactShadingIsRefused) {
  scene::PreparedScene s = makeScene(8, 8, pixelCamera(8));
  s.render.shading = Shading::Exact;
  EXPECT_THROW(render(s), Error);
}

}  // namespace
}  // namespace shadelab::render::cpu
