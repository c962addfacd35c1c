#include <shadelab/scene/prepared_scene.h>

#include <shadelab/core/error.h>
#include <shadelab/geometry/primitives.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/presets.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/trigonometric.hpp>

#include <chrono>
#include <cmath>

namespace shadelab::scene {
namespace {

using ::testing::HasSubstr;

glm::vec3 apply(const glm::mat4& m, glm::vec3 p) {
  const glm::vec4 q = m * glm::vec4(p, 1.0f);
  return glm::vec3(q) / q.w;
}

Scene oneObject(PrimitiveSpec p, NormalMode normals = NormalMode::Analytic) {
  Scene s;
  Object o;
  o.mesh = p;
  o.normals = normals;
  s.objects.push_back(o);
  return s;
}

PrimitiveSpec primitive(const char* name) {
  PrimitiveSpec p;
  p.primitive = name;
  return p;
}

TEST(ResolveLight, ScalesColourNormalizesDirectionAndTakesConeCosines) {
  Light l;
  l.type = shading::LIGHT_SPOT;
  l.color = {1.0f, 0.5f, 0.25f};
  l.intensity = 2.0f;
  l.position = {1.0f, 2.0f, 3.0f};
  l.direction = {0.0f, -2.0f, 0.0f};
  l.attenuation = {1.0f, 0.5f, 0.25f};
  l.innerCone = 20.0f;
  l.outerCone = 60.0f;
  const shading::PunctualLight r = resolveLight(l);
  EXPECT_EQ(r.type, shading::LIGHT_SPOT);
  EXPECT_EQ(r.radiance, glm::vec3(2.0f, 1.0f, 0.5f));
  EXPECT_EQ(r.position, l.position);
  EXPECT_EQ(r.direction, glm::vec3(0.0f, -1.0f, 0.0f));
  EXPECT_EQ(r.attenuation, l.attenuation);
  EXPECT_NEAR(r.cosInner, std::cos(20.0 * 3.14159265358979 / 180.0), 1e-6);
  EXPECT_NEAR(r.cosOuter, 0.5f, 1e-6f);  // cos 60 degrees: a half-angle, not the full cone
  l.direction = {3.0f, 0.0f, 4.0f};
  const glm::vec3 d = resolveLight(l).direction;
  EXPECT_NEAR(d.x, 0.6f, 1e-6f);
  EXPECT_NEAR(d.z, 0.8f, 1e-6f);
}

TEST(PrepareScene, CameraMatricesAndViewVector) {
  Scene s = defaultScene();
  s.render.width = 800;
  s.render.height = 400;
  const PreparedScene p = prepareScene(s);
  EXPECT_EQ(p.viewFromWorld, s.camera.viewFromWorld());
  EXPECT_EQ(p.clipFromView, s.camera.clipFromView(2.0f));  // aspect = width / height
  EXPECT_EQ(p.clipFromWorld, p.clipFromView * p.viewFromWorld);
  EXPECT_EQ(p.eye, s.camera.position);
  const glm::vec3 toward = glm::normalize(s.camera.position - s.camera.target);
  EXPECT_NEAR(glm::length(p.towardCamera - toward), 0.0f, 1e-6f);
  EXPECT_FALSE(p.orthographic);
  const glm::vec3 ndc = apply(p.clipFromWorld, s.camera.target);
  EXPECT_NEAR(ndc.x, 0.0f, 1e-6f);
  EXPECT_NEAR(ndc.y, 0.0f, 1e-6f);
  s.camera.projection = Projection::Orthographic;
  EXPECT_TRUE(prepareScene(s).orthographic);
}

TEST(PrepareScene, ResolvesLightsInOrder) {
  const Scene s = defaultScene();
  const PreparedScene p = prepareScene(s);
  ASSERT_EQ(p.shadingLights.size(), s.lights.size());
  ASSERT_EQ(p.lights.size(), s.lights.size());
  for (std::size_t i = 0; i < s.lights.size(); ++i) {
    EXPECT_EQ(p.shadingLights[i].type, s.lights[i].type);
    EXPECT_EQ(p.shadingLights[i].radiance, s.lights[i].color * s.lights[i].intensity);
  }
}

// For every triangle: the world-space normal from normalFromObject is perpendicular to the
// triangle's world-space edges. Returns the largest |cos| between the normal and an edge.
float worstNormalEdgeCosine(const geometry::Mesh& mesh, const glm::mat4& world, const glm::mat3& normalMatrix) {
  float worst = 0.0f;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const std::uint32_t* idx = &mesh.indices[3 * t];
    const glm::vec3 a = apply(world, mesh.positions[idx[0]]);
    const glm::vec3 b = apply(world, mesh.positions[idx[1]]);
    const glm::vec3 c = apply(world, mesh.positions[idx[2]]);
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 n = glm::normalize(normalMatrix * mesh.normals[idx[k]]);
      worst =
          std::max({worst, std::abs(glm::dot(n, glm::normalize(b - a))), std::abs(glm::dot(n, glm::normalize(c - a)))});
    }
  }
  return worst;
}

TEST(PrepareScene, NormalMatrixIsTheInverseTransposeAndKeepsNormalsPerpendicular) {
  PrimitiveSpec pyramid = primitive("pyramid");  // slanted flat faces with exact face normals
  pyramid.sides = 5;
  Scene s = oneObject(pyramid);
  s.objects[0].transform.scale = {3.0f, 0.5f, 1.0f};
  s.objects[0].transform.rotate = {30.0f, 45.0f, 10.0f};
  s.objects[0].transform.translate = {1.0f, -2.0f, 0.5f};
  const PreparedScene p = prepareScene(s);
  const DrawItem& item = p.items.at(0);
  EXPECT_EQ(item.worldFromObject, s.objects[0].transform.matrix());
  const glm::mat3 expected = glm::transpose(glm::inverse(glm::mat3(item.worldFromObject)));
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(item.normalFromObject[c][r], expected[c][r], 1e-5f);
  EXPECT_LT(worstNormalEdgeCosine(*item.mesh, item.worldFromObject, item.normalFromObject), 1e-5f);
  // The test can tell: transforming normals by the model matrix itself tilts them.
  EXPECT_GT(worstNormalEdgeCosine(*item.mesh, item.worldFromObject, glm::mat3(item.worldFromObject)), 0.3f);
}

TEST(PrepareScene, NormalModes) {
  PrimitiveSpec cube = primitive("cube");
  // Analytic: the primitive's own 24 vertices with axis normals.
  const PreparedScene analytic = prepareScene(oneObject(cube));
  EXPECT_EQ(analytic.items[0].mesh->vertexCount(), 24u);
  // Face: three vertices per triangle.
  const PreparedScene face = prepareScene(oneObject(cube, NormalMode::Face));
  EXPECT_EQ(face.items[0].mesh->vertexCount(), 36u);
  // Smooth (uncreased) angle-weighted normals of a cube are its normalized corner
  // directions: each face spans 90 degrees at each corner, however it is triangulated.
  const PreparedScene smooth = prepareScene(oneObject(cube, NormalMode::Angle));
  const geometry::Mesh& m = *smooth.items[0].mesh;
  for (std::size_t v = 0; v < m.vertexCount(); ++v) {
    const glm::vec3 expected = glm::normalize(m.positions[v]);
    EXPECT_NEAR(glm::length(m.normals[v] - expected), 0.0f, 1e-5f) << v;
  }
  // With a 60 degree crease the cube's 90 degree edges stay hard: axis normals again.
  Scene creased = oneObject(cube, NormalMode::Angle);
  creased.objects[0].creaseAngle = 60.0f;
  const PreparedScene creasedScene = prepareScene(creased);
  const geometry::Mesh& c = *creasedScene.items[0].mesh;
  for (std::size_t v = 0; v < c.vertexCount(); ++v) {
    const glm::vec3 n = c.normals[v];
    EXPECT_NEAR(std::abs(n.x) + std::abs(n.y) + std::abs(n.z), 1.0f, 1e-5f) << v;
  }
  // The unweighted mean (thesis eq. 4-12) is not symmetric on a cube whose faces are split
  // into two triangles: the corners on the diagonal count that face twice.
  const PreparedScene mean = prepareScene(oneObject(cube, NormalMode::Mean));
  const geometry::Mesh& mm = *mean.items[0].mesh;
  float worst = 0.0f;
  for (std::size_t v = 0; v < mm.vertexCount(); ++v)
    worst = std::max(worst, glm::length(mm.normals[v] - glm::normalize(mm.positions[v])));
  EXPECT_GT(worst, 0.2f);
  // Every mode leaves normals and tangents on every vertex.
  for (NormalMode mode :
       {NormalMode::Analytic, NormalMode::Face, NormalMode::Mean, NormalMode::Area, NormalMode::Angle}) {
    const PreparedScene p = prepareScene(oneObject(primitive("torus"), mode));
    const geometry::Mesh& mesh = *p.items[0].mesh;
    EXPECT_EQ(mesh.normals.size(), mesh.vertexCount());
    EXPECT_EQ(mesh.tangents.size(), mesh.vertexCount());
  }
}

TEST(PrepareScene, TriangleCountsMatchTheEstimate) {
  std::vector<PrimitiveSpec> specs;
  for (const std::string_view name : primitiveNames()) specs.push_back(primitive(std::string(name).c_str()));
  specs[0].stacks = 7;  // uv-sphere
  specs[0].slices = 9;
  specs[1].subdivisions = 2;  // icosphere
  specs[3].sides = 5;         // pyramid
  specs[4].slices = 11;       // cone
  specs[5].slices = 13;       // cylinder
  specs[6].subdivisions = 3;  // plane
  specs[7].slices = 10;       // torus
  specs[7].stacks = 6;
  for (const PrimitiveSpec& spec : specs) {
    const PreparedScene p = prepareScene(oneObject(spec));
    EXPECT_EQ(p.items[0].mesh->triangleCount(), primitiveTriangleCount(spec)) << spec.primitive;
    EXPECT_EQ(p.triangleCount(), primitiveTriangleCount(spec)) << spec.primitive;
    ASSERT_TRUE(p.items[0].primitive);
    EXPECT_EQ(p.items[0].primitive->primitive, spec.primitive);
  }
  EXPECT_EQ(primitiveTriangleCount(specs[0]), 2u * 9u * 6u);
  EXPECT_EQ(primitiveTriangleCount(specs[1]), 320u);
}

TEST(PrepareScene, RejectsHugeMeshesBeforeBuildingThem) {
  PrimitiveSpec p = primitive("uv-sphere");
  p.stacks = 200000;
  p.slices = 64 * 20;
  Scene s = oneObject(primitive("cube"));
  s.objects.push_back(oneObject(p).objects[0]);
  s.sourceFile = "big.json";
  const auto start = std::chrono::steady_clock::now();
  try {
    prepareScene(s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "big.json: objects[1].mesh.stacks: 200000 stacks x 1280 slices would make 512M "
              "triangles; the limit is 50M");
  }
  // Building 512M triangles would take far longer (and ~30 GB).
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  EXPECT_EQ(primitiveTriangleCount(p), 2ull * 1280 * 199999);
}

// The message of the Error prepareScene throws, or "" if it succeeds.
std::string prepareError(const Scene& s, const MeshFileLoader& loader = {}, RenderLimits limits = {}) {
  try {
    prepareScene(s, loader, limits);
  } catch (const Error& e) {
    EXPECT_EQ(e.exitCode(), ExitCode::BadInput);
    return e.what();
  }
  return "";
}

// One budget for the render: a 1.1 kB scene of 20 icospheres at subdivision 9 (5.24M
// triangles each) ran the machine out of memory. Every primitive's triangles are charged
// before anything is built: the file object listed first is never loaded.
TEST(PrepareScene, OneTriangleBudgetCoversEveryPrimitiveBeforeAnythingIsBuilt) {
  Scene s;
  s.sourceFile = "spheres.json";
  Object file;
  file.mesh = FileMeshSpec{"first.obj"};
  s.objects.push_back(file);
  PrimitiveSpec ico = primitive("icosphere");
  ico.subdivisions = 9;
  for (int i = 0; i < 20; ++i) s.objects.push_back(oneObject(ico).objects[0]);
  bool loaded = false;
  const MeshFileLoader loader = [&](const std::filesystem::path&, NormalMode, float, RenderBudget&) {
    loaded = true;
    return std::vector<MeshFilePart>{};
  };
  EXPECT_EQ(prepareError(s, loader),
            "spheres.json: objects[10].mesh: 5.24M triangles and 47.2M elsewhere in the scene; the limit is 50M "
            "(raise it with --max-triangles)");
  EXPECT_FALSE(loaded);
  // The limit is the caller's (--max-triangles): three cubes of 12 triangles.
  Scene cubes;
  for (int i = 0; i < 3; ++i) cubes.objects.push_back(oneObject(primitive("cube")).objects[0]);
  EXPECT_EQ(
      prepareError(cubes, {}, RenderLimits{35, 1ull << 30}),
      "objects[2].mesh: 12 triangles and 24 elsewhere in the scene; the limit is 35 (raise it with --max-triangles)");
  EXPECT_EQ(prepareError(cubes, {}, RenderLimits{36, 1ull << 30}), "");
}

TEST(PrepareScene, OneByteBudgetCoversPrimitivesAndFiles) {
  PrimitiveSpec sphere = primitive("uv-sphere");  // 32 slices x 16 stacks: 960 triangles, 559 vertices
  Scene s = oneObject(sphere);
  s.sourceFile = "s.json";
  const std::uint64_t held = prepareScene(s).items[0].mesh->byteSize();
  EXPECT_EQ(held, 559u * 48u + 960u * 12u);
  // Checked before building against an upper bound (2 vertices per triangle + 64 with the
  // analytic normals), charged exactly once built.
  const std::uint64_t bound = (2 * 960 + 64) * 48 + 960 * 12;
  EXPECT_EQ(prepareError(s, {}, RenderLimits{1000000, bound - 1}),
            "s.json: objects[0].mesh: needs " + humanBytes(double(bound)) + " more (0 B already); the limit is " +
                humanBytes(double(bound - 1)) + " (raise it with --max-bytes)");
  EXPECT_EQ(prepareError(s, {}, RenderLimits{1000000, bound}), "");
  // A model file draws from the same budget: what the sphere holds is already spent.
  Object file;
  file.mesh = FileMeshSpec{"model.obj"};
  s.objects.push_back(file);
  std::uint64_t before = 0;
  const MeshFileLoader loader = [&](const std::filesystem::path&, NormalMode, float, RenderBudget& budget) {
    before = budget.bytes();
    budget.chargeBytes(bound - before + 1, "model.obj: f");
    return std::vector<MeshFilePart>{};
  };
  EXPECT_EQ(prepareError(s, loader, RenderLimits{1000000, bound}),
            "s.json: objects[1].mesh.file: model.obj: f: needs " + humanBytes(double(bound - held + 1)) + " more (" +
                humanBytes(double(held)) + " already); the limit is " + humanBytes(double(bound)) +
                " (raise it with --max-bytes)");
  EXPECT_EQ(before, held);
}

// A file that cannot load: the loader's message (the model file and its line) after the
// scene file and the JSON path of the object that names it.
TEST(PrepareScene, LoaderErrorsNameTheSceneFileAndTheObject) {
  Scene s = oneObject(primitive("cube"));
  s.sourceFile = "dir/scene.json";
  Object file;
  file.mesh = FileMeshSpec{"dir/missing.obj"};
  s.objects.push_back(file);
  const MeshFileLoader loader = [&](const std::filesystem::path& p, NormalMode, float,
                                    RenderBudget&) -> std::vector<MeshFilePart> {
    throw Error(p.string() + ": cannot open the file: No such file or directory");
  };
  EXPECT_EQ(prepareError(s, loader),
            "dir/scene.json: objects[1].mesh.file: dir/missing.obj: cannot open the file: No such file or directory");
}

TEST(PrepareScene, MeshFilesNeedALoader) {
  Scene s;
  Object o;
  o.mesh = FileMeshSpec{"models/bunny.obj"};
  s.objects.push_back(o);
  try {
    prepareScene(s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "scene: objects[0].mesh.file: 'models/bunny.obj': this program reads no model files");
  }
}

TEST(PrepareScene, FilePartsBecomeDrawItemsUnderTheObjectTransform) {
  Scene s;
  Object o;
  o.name = "lamp";
  o.mesh = FileMeshSpec{"lamp.gltf"};
  o.transform.translate = {1.0f, 0.0f, 0.0f};
  s.objects.push_back(o);
  std::filesystem::path asked;
  const MeshFileLoader loader = [&](const std::filesystem::path& p, NormalMode, float, RenderBudget&) {
    asked = p;
    geometry::Mesh cube = geometry::cube(1.0f);
    auto mesh = std::make_shared<const geometry::Mesh>(std::move(cube));
    Material red;
    red.diffuse = {1.0f, 0.0f, 0.0f};
    MeshFilePart a{"base", mesh, glm::mat4(1.0f), red};
    MeshFilePart b{"shade", mesh, glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 2.0f, 0.0f)), std::nullopt};
    return std::vector<MeshFilePart>{a, b};
  };
  const PreparedScene p = prepareScene(s, loader);
  EXPECT_EQ(asked, std::filesystem::path("lamp.gltf"));
  ASSERT_EQ(p.items.size(), 2u);
  EXPECT_EQ(p.items[0].name, "lamp/base");
  EXPECT_EQ(p.items[0].material.diffuse, glm::vec3(1.0f, 0.0f, 0.0f));  // the file's material
  EXPECT_EQ(p.items[1].material.diffuse, Material{}.diffuse);           // the default
  EXPECT_EQ(glm::vec3(p.items[1].worldFromObject[3]), glm::vec3(1.0f, 2.0f, 0.0f));
  EXPECT_FALSE(p.items[0].primitive.has_value());
  // An object that names a material overrides the file's.
  s.materials["blue"].diffuse = {0.0f, 0.0f, 1.0f};
  s.objects[0].material = "blue";
  EXPECT_EQ(prepareScene(s, loader).items[0].material.diffuse, glm::vec3(0.0f, 0.0f, 1.0f));
}

TEST(PrepareScene, ValidatesFirst) {
  Scene s = defaultScene();
  s.render.samples = 3;  // as a command-line flag might set it
  EXPECT_THROW(prepareScene(s), Error);
  s = defaultScene();
  s.objects[0].material = "missing";
  try {
    prepareScene(s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("objects[0].material: unknown material 'missing'"));
  }
}

TEST(PrepareScene, MaterialsAndNames) {
  Scene s = defaultScene();
  s.objects.push_back(oneObject(primitive("plane")).objects[0]);
  s.objects.back().name = "";
  s.objects[1].material = "metal-gold";
  const PreparedScene p = prepareScene(s);
  ASSERT_EQ(p.items.size(), 3u);
  EXPECT_EQ(p.items[0].name, "sphere");
  EXPECT_EQ(p.items[0].material.model, shading::MODEL_PHONG);
  EXPECT_EQ(p.items[1].material.baseColor, materialPreset("metal-gold")->baseColor);
  EXPECT_EQ(p.items[2].name, "objects[2]");  // unnamed objects get their path
  EXPECT_EQ(p.items[2].material.model, materialPreset("default")->model);
}

// The built-in figure: both objects inside the frame, sphere left and cube right, and the
// cube turned so that exactly three faces face the camera.
TEST(DefaultScene, FramesBothObjectsAndShowsThreeCubeFaces) {
  const Scene s = defaultScene();
  const PreparedScene p = prepareScene(s);
  ASSERT_EQ(p.items.size(), 2u);
  EXPECT_EQ(s.render.width, 640);
  EXPECT_EQ(s.render.height, 480);
  EXPECT_EQ(p.items[0].mesh->triangleCount(), 2u * 24u * 11u);  // coarse: 12 x 24
  float minX[2] = {1e9f, 1e9f}, maxX[2] = {-1e9f, -1e9f};
  for (int i = 0; i < 2; ++i) {
    const DrawItem& item = p.items[std::size_t(i)];
    for (glm::vec3 pos : item.mesh->positions) {
      const glm::vec3 ndc = apply(p.clipFromWorld * item.worldFromObject, pos);
      EXPECT_LT(std::abs(ndc.x), 0.95f);
      EXPECT_LT(std::abs(ndc.y), 0.95f);
      minX[i] = std::min(minX[i], ndc.x);
      maxX[i] = std::max(maxX[i], ndc.x);
    }
  }
  EXPECT_LT(maxX[0], 0.0f);  // sphere entirely left of centre
  EXPECT_GT(minX[1], 0.0f);  // cube entirely right
  const DrawItem& cube = p.items[1];
  const glm::vec3 centre = apply(cube.worldFromObject, glm::vec3(0.0f));
  int facing = 0;
  for (glm::vec3 axis : {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)})
    for (float sign : {1.0f, -1.0f}) {
      const glm::vec3 n = glm::normalize(cube.normalFromObject * (sign * axis));
      const glm::vec3 faceCentre = centre + 0.8f * glm::normalize(glm::mat3(cube.worldFromObject) * (sign * axis));
      if (glm::dot(n, p.eye - faceCentre) > 0.1f * glm::length(p.eye - faceCentre)) ++facing;
    }
  EXPECT_EQ(facing, 3);
}

TEST(DefaultScene, PanelsHaveOneCentredObject) {
  for (const Scene& s : {sphereScene(), cubeScene()}) {
    const PreparedScene p = prepareScene(s);
    ASSERT_EQ(p.items.size(), 1u);
    const glm::vec3 ndc = apply(p.clipFromWorld * p.items[0].worldFromObject, glm::vec3(0.0f));
    EXPECT_NEAR(ndc.x, 0.0f, 1e-6f);
    EXPECT_NEAR(ndc.y, 0.0f, 1e-6f);
    EXPECT_EQ(p.lights.size(), defaultScene().lights.size());
  }
  EXPECT_EQ(std::get<PrimitiveSpec>(sphereScene().objects[0].mesh).primitive, "uv-sphere");
  EXPECT_EQ(std::get<PrimitiveSpec>(cubeScene().objects[0].mesh).primitive, "cube");
}

}  // namespace
}  // namespace shadelab::scene
