// Screen-space (affine) interpolation of triangles that the near plane and the guard band
// clip, on both backends: a floor far larger than the view, running behind the eye, and a
// wall far wider than llvmpipe's guard band. Each pixel must be finite (llvmpipe's
// noperspective varyings were NaN on such triangles), the backends must agree within the
// cross-backend criterion, and Gouraud's colours must be the affine interpolation between
// the projected vertices, evaluated here in double precision from the ray through each
// pixel (docs/ARCHITECTURE.md, "The pipeline, exactly", step 7).
#include "support/render_support.h"
#include "support/scenes.h"

#include <shadelab/core/color.h>
#include <shadelab/core/texture.h>
#include <shadelab/shading/frame.h>
#include <shadelab/shading/shading.h>

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>

#include <cmath>
#include <sstream>

namespace shadelab {
namespace {

using render::BackendKind;

struct ClippedCase {
  std::string name;
  scene::Scene scene;
  // How far the plane's four vertex normals are tilted apart (a plane's are all alike), so
  // that the vertices' colours differ and the interpolation shows. A vertex behind the eye
  // (clip w < 0) makes screen-space interpolation extrapolate, by up to its |w| over the
  // near distance: there the colours differ little, so that the image stays in range.
  float tilt;
  // The CPU backend's clipper gives a vertex cut at the guard band the screen parameter of
  // the first clip-space coordinate that differs along the edge rather than of a projected
  // one: an edge at constant view x and y (running away from the eye) gets the perspective
  // parameter (docs/ARCHITECTURE.md, "known gaps"). Checked on the GL backend only.
  bool cpuGuardBandGap = false;
};

void PrintTo(const ClippedCase& c, std::ostream* os) { *os << c.name; }

// The plane primitive, two triangles: each one crosses the clipping planes.
scene::Object planeObject(float size, glm::vec3 at, glm::vec3 rotate) {
  scene::Object o = test::primitiveObject("plane", at, size, "m");
  o.transform.rotate = rotate;
  return o;
}

scene::Scene baseScene() {
  scene::Scene s;
  s.lights = {test::light(shading::LIGHT_AMBIENT, {}, {0, -1, 0}, 0.5f),
              test::light(shading::LIGHT_DIRECTIONAL, {}, {-0.3f, -1.0f, -0.2f}, 1.5f)};
  s.render.width = 128;
  s.render.height = 96;
  s.render.cull = scene::CullMode::None;
  s.render.interpolation = scene::Interpolation::Screen;
  s.materials["m"] = test::suiteMaterial(shading::MODEL_BLINN_PHONG);
  return s;
}

std::vector<ClippedCase> clippedCases() {
  std::vector<ClippedCase> out;
  auto floorScene = [](float size, float nearEdgeZ) {
    scene::Scene s = baseScene();
    s.camera.position = {0.0f, 0.5f, 0.0f};
    s.camera.target = {0.0f, 0.3f, -2.0f};
    s.camera.near = 0.5f;
    s.objects = {planeObject(size, {0.0f, 0.0f, nearEdgeZ - 0.5f * size}, {0.0f, 0.0f, 0.0f})};
    return s;
  };
  // The floor under the camera, running behind the eye (near plane; two vertices at clip
  // w = -50) and far past the sides (guard band): the floor.
  out.push_back({"floorBehindTheEye", floorScene(100.0f, 50.0f), 0.01f});
  // Floors whose near edge lies between the eye and the near plane (clip w 0.25), so that
  // the near plane cuts them without extrapolation; 100 and 1000 units wide and deep.
  for (float size : {100.0f, 1000.0f})
    out.push_back({"floorAcrossTheNearPlane" + std::to_string(int(size)), floorScene(size, -0.2f), 1.0f});
  {
    // A wall along the view, wholly in front of the eye (clip w from 0.6 to 400) and 36,000
    // pixels tall at its near edge: guard band only.
    scene::Scene s = baseScene();
    s.camera.position = {0.0f, 0.0f, 0.0f};
    s.camera.target = {0.0f, 0.0f, -1.0f};
    s.camera.near = 0.5f;
    s.lights[1].direction = {-1.0f, -0.3f, -0.2f};
    s.objects = {planeObject(400.0f, {-1.0f, 0.0f, -200.6f}, {0.0f, 0.0f, -90.0f})};
    out.push_back({"wallAlongTheView", s, 1.0f, true});
  }
  return out;
}

// The case's scene with its plane's vertex normals tilted apart.
scene::PreparedScene preparedWithTiltedNormals(const ClippedCase& c) {
  scene::PreparedScene p = scene::prepareScene(c.scene);
  geometry::Mesh mesh = *p.items.at(0).mesh;
  const glm::vec3 tilts[] = {{0.9f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.9f}, {-0.6f, 0.0f, -0.6f}, {0.3f, 0.0f, -0.9f}};
  for (std::size_t i = 0; i < mesh.normals.size(); ++i) {
    mesh.normals[i] = glm::normalize(mesh.normals[i] + c.tilt * tilts[i % 4]);
    const glm::vec3 t = glm::vec3(mesh.tangents[i]);
    mesh.tangents[i] =
        glm::vec4(glm::normalize(t - glm::dot(t, mesh.normals[i]) * mesh.normals[i]), mesh.tangents[i].w);
  }
  p.items[0].mesh = std::make_shared<const geometry::Mesh>(std::move(mesh));
  return p;
}

test::Rendered render(const scene::PreparedScene& p, BackendKind backend) {
  render::RenderOptions o;
  o.backend = backend;
  render::RenderResult r = test::sharedRenderer().render(p, o);
  test::Rendered out;
  out.linear = r.image;
  out.encoded = std::move(r.image);
  applyOutputTransform(out.encoded, p.render.toneMap, p.render.exposure, p.render.encoding);
  return out;
}

bool allFinite(const Image& image) {
  for (const glm::vec4& p : image.pixels())
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.w)) return false;
  return true;
}

class ClippedScreenInterpolation : public testing::TestWithParam<ClippedCase> {};

// A checker base colour texture in 2 x 2 texel squares, repeated `repeat` times (a
// KHR_texture_transform scale) over the plane.
std::shared_ptr<const scene::MaterialTextures> checkerTexture(float repeat) {
  MipLevel l;
  l.width = l.height = 8;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      l.texels.push_back((x / 2 + y / 2) % 2 ? glm::vec4(0.9f, 0.3f, 0.1f, 1.0f) : glm::vec4(0.1f, 0.6f, 0.5f, 1.0f));
  scene::TextureBinding b;
  b.texture = test::textureOf(std::move(l));
  b.wrapS = b.wrapT = Wrap::Repeat;
  b.uvTransform = glm::mat3(repeat, 0.0f, 0.0f, 0.0f, repeat, 0.0f, 0.0f, 0.0f, 1.0f);
  auto t = std::make_shared<scene::MaterialTextures>();
  t->baseColor = std::move(b);
  return t;
}

TEST_P(ClippedScreenInterpolation, IsFiniteAndTheBackendsAgree) {
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  const scene::PreparedScene base = preparedWithTiltedNormals(GetParam());
  const float planeSize = std::get<scene::PrimitiveSpec>(GetParam().scene.objects.at(0).mesh).size;
  const auto checker = checkerTexture(planeSize);  // one texel square per half unit
  for (bool textured : {false, true})
    for (scene::Shading shading : {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong})
      for (int model = 0; model < shading::kModelCount; ++model)
        for (int samples : {1, 4}) {
          if (textured && model != shading::MODEL_BLINN_PHONG) continue;  // the UVs, not the models
          scene::PreparedScene p = base;
          p.render.shading = shading;
          p.render.samples = samples;
          p.items[0].material = test::suiteMaterial(model);
          if (textured) p.items[0].textures = checker;
          std::ostringstream trace;
          trace << GetParam().name << (textured ? " textured" : "") << " shading=" << scene::toString(shading)
                << " model=" << shading::modelName(model) << " samples=" << samples;
          SCOPED_TRACE(trace.str());
          const test::Rendered gl = render(p, BackendKind::Gl);
          const test::Rendered cpu = render(p, BackendKind::Cpu);
          EXPECT_TRUE(allFinite(gl.linear));
          EXPECT_TRUE(allFinite(cpu.linear));
          // Not vacuous: the surface fills much of the view, and interpolation makes
          // Lambert's colours vary (some models see the far parts at grazing angles, lit by
          // ambient only). The checker is no help there: the view sees a sliver of each
          // projected triangle near its far vertex, where the affine UVs barely change.
          std::size_t covered = 0;
          float lo = 1.0f, hi = 0.0f;
          for (int y = 0; y < gl.encoded.height(); ++y)
            for (int x = 0; x < gl.encoded.width(); ++x) {
              if (gl.linear.at(x, y).w == 0.0f) continue;
              ++covered;
              lo = std::min(lo, gl.encoded.at(x, y).y);
              hi = std::max(hi, gl.encoded.at(x, y).y);
            }
          EXPECT_GT(double(covered) / double(gl.linear.pixelCount()), 0.4);
          if (shading != scene::Shading::Flat && (textured || model == shading::MODEL_LAMBERT)) {
            EXPECT_GT(hi - lo, 0.02f);
          }
          // Flat shading without textures interpolates nothing, so it agrees even there.
          if (GetParam().cpuGuardBandGap && (textured || shading != scene::Shading::Flat)) continue;
          const test::ImageDiff d = test::compareImages(gl.encoded, cpu.encoded, test::kCrossBackendPixelTolerance);
          EXPECT_LE(d.meanAbs, test::kCrossBackendMeanTolerance);
          EXPECT_GE(d.fractionWithin, test::kCrossBackendFractionWithin);
        }
}

// Gouraud colours at each pixel centre, in double precision, independently of both
// backends: the ray through the centre meets the plane at P; with P's barycentrics l_i in
// its world triangle and the vertices' clip w_i, the screen-space barycentrics are
// m_i = l_i w_i / sum_j l_j w_j (P's projection is sum m_i times the projected vertices, also
// for a vertex behind the eye, w_i < 0), and the colour is sum m_i c_i. With
// `perspective`, the colour is sum l_i c_i instead.
struct ExpectedImage {
  int width = 0, height = 0;
  std::vector<glm::dvec3> color;  // per pixel, row 0 at the top
  std::vector<int> triangle;      // the one seen by the centre, -1 none
  std::vector<bool> valid;        // ... and by the four neighbours' (coverage decides the rest)
  glm::dvec3 at(int x, int row) const { return color[std::size_t(row * width + x)]; }
  int triangleAt(int x, int row) const {
    return x >= 0 && row >= 0 && x < width && row < height ? triangle[std::size_t(row * width + x)] : -1;
  }
  bool validAt(int x, int row) const { return triangleAt(x, row) >= 0 && valid[std::size_t(row * width + x)]; }
};

ExpectedImage expectedGouraud(const scene::PreparedScene& prepared, bool screen) {
  const scene::DrawItem& item = prepared.items.at(0);
  const geometry::Mesh& mesh = *item.mesh;
  const glm::dmat4 clipFromObject = glm::dmat4(prepared.clipFromWorld) * glm::dmat4(item.worldFromObject);
  const glm::dmat4 objectFromClip = glm::inverse(clipFromObject);
  // The vertex colours: what the vertex stage lights (shadeAll with the vertex normal).
  const shading::SurfaceMaterial m = item.material.toSurface();
  std::vector<glm::dvec3> vertexColor(mesh.positions.size());
  std::vector<double> vertexW(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::vec3 p = glm::vec3(item.worldFromObject * glm::vec4(mesh.positions[i], 1.0f));
    const glm::vec3 n = glm::normalize(item.normalFromObject * mesh.normals[i]);
    const glm::vec4 t(glm::mat3(item.worldFromObject) * glm::vec3(mesh.tangents[i]), mesh.tangents[i].w);
    const shading::ShadingFrame f = shading::makeShadingFrame(n, glm::vec3(t), t.w, 1.0f, 0.0f);
    const glm::vec3 v = glm::normalize(prepared.eye - p);
    glm::vec3 c = item.material.emissive;
    for (const shading::PunctualLight& l : prepared.shadingLights)
      c += shading::shadeLight(m, l, p, f.n, f.t, f.b, v, 1.0f);
    vertexColor[i] = glm::dvec3(c);
    vertexW[i] = (clipFromObject * glm::dvec4(glm::dvec3(mesh.positions[i]), 1.0)).w;
  }
  const int w = prepared.render.width, h = prepared.render.height;
  const std::size_t n = std::size_t(w * h);
  ExpectedImage out{w, h, std::vector<glm::dvec3>(n), std::vector<int>(n, -1), std::vector<bool>(n, true)};
  for (int row = 0; row < h; ++row)
    for (int x = 0; x < w; ++x) {
      const double nx = (x + 0.5) / w * 2.0 - 1.0, ny = (h - row - 0.5) / h * 2.0 - 1.0;
      const glm::dvec4 a = objectFromClip * glm::dvec4(nx, ny, -1.0, 1.0),
                       b = objectFromClip * glm::dvec4(nx, ny, 1.0, 1.0);
      const glm::dvec3 o = glm::dvec3(a) / a.w, d = glm::dvec3(b) / b.w - o;
      if (std::abs(d.y) < 1e-12) continue;
      const double t = -o.y / d.y;  // the plane is y = 0 in object space
      if (t <= 0.0 || t >= 1.0) continue;
      const glm::dvec3 q = o + t * d;
      for (std::size_t tri = 0; tri + 2 < mesh.indices.size(); tri += 3) {
        const std::uint32_t i0 = mesh.indices[tri], i1 = mesh.indices[tri + 1], i2 = mesh.indices[tri + 2];
        const glm::dvec2 p0(mesh.positions[i0].x, mesh.positions[i0].z), p1(mesh.positions[i1].x, mesh.positions[i1].z),
            p2(mesh.positions[i2].x, mesh.positions[i2].z), pq(q.x, q.z);
        auto cross = [](glm::dvec2 u, glm::dvec2 v) { return u.x * v.y - u.y * v.x; };
        const double area = cross(p1 - p0, p2 - p0);
        const glm::dvec3 l(cross(p1 - pq, p2 - pq) / area, cross(p2 - pq, p0 - pq) / area,
                           cross(p0 - pq, p1 - pq) / area);
        if (l.x < 0.0 || l.y < 0.0 || l.z < 0.0) continue;
        glm::dvec3 mu = l;
        if (screen) {
          mu = l * glm::dvec3(vertexW[i0], vertexW[i1], vertexW[i2]);
          mu /= mu.x + mu.y + mu.z;
        }
        const std::size_t k = std::size_t(row * w + x);
        out.color[k] = mu.x * vertexColor[i0] + mu.y * vertexColor[i1] + mu.z * vertexColor[i2];
        out.triangle[k] = int(tri / 3);
        break;
      }
    }
  for (int row = 0; row < h; ++row)
    for (int x = 0; x < w; ++x)
      for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}})
        if (out.triangleAt(x + dx, row + dy) != out.triangleAt(x, row)) out.valid[std::size_t(row * w + x)] = false;
  return out;
}

// The largest error of `linear` against `expected`, in units of the tolerance: 1/10 of the
// colour's change to the next pixel (both backends interpolate in single precision over
// triangles hundreds of times the near distance, with weights up to 100 where a vertex is
// behind the eye) plus 1e-4 of the value.
double worstError(const Image& linear, const ExpectedImage& expected, std::size_t& checked) {
  double worst = 0.0;
  checked = 0;
  for (int row = 0; row < linear.height(); ++row)
    for (int x = 0; x < linear.width(); ++x) {
      if (!expected.validAt(x, row)) continue;
      ++checked;
      const glm::dvec3 e = expected.at(x, row);
      double step = 0.0;
      for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}})
        step = std::max(step, glm::length(expected.at(x + dx, row + dy) - e));  // the same triangle's
      const double tolerance = 0.1 * step + 1e-4 * glm::length(e) + 1e-7;
      worst = std::max(worst, glm::length(glm::dvec3(linear.rgb(x, row)) - e) / tolerance);
    }
  return worst;
}

TEST_P(ClippedScreenInterpolation, GouraudIsTheAffineInterpolationOfTheProjectedVertices) {
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  scene::PreparedScene p = preparedWithTiltedNormals(GetParam());
  p.render.shading = scene::Shading::Gouraud;
  const ExpectedImage screen = expectedGouraud(p, true);
  const ExpectedImage perspective = expectedGouraud(p, false);
  for (BackendKind backend : {BackendKind::Gl, BackendKind::Cpu}) {
    if (backend == BackendKind::Cpu && GetParam().cpuGuardBandGap) continue;
    SCOPED_TRACE(std::string(GetParam().name) + " " + std::string(render::toString(backend)));
    const Image linear = render(p, backend).linear;
    std::size_t checked = 0;
    EXPECT_LT(worstError(linear, screen, checked), 1.0);
    EXPECT_GT(checked, std::size_t(linear.width() * linear.height() / 3));
    // Not vacuous: the perspective-correct interpolation is many tolerances away.
    EXPECT_GT(worstError(linear, perspective, checked), 20.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Planes, ClippedScreenInterpolation, testing::ValuesIn(clippedCases()),
                         [](const testing::TestParamInfo<ClippedCase>& i) { return i.param.name; });

}  // namespace
}  // namespace shadelab
