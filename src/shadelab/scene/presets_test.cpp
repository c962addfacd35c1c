#include <shadelab/scene/presets.h>

#include <shadelab/scene/validate.h>

#include <gtest/gtest.h>

#include <set>

namespace shadelab::scene {
namespace {

void expectVec(glm::vec3 actual, glm::vec3 expected) {
  EXPECT_FLOAT_EQ(actual.x, expected.x);
  EXPECT_FLOAT_EQ(actual.y, expected.y);
  EXPECT_FLOAT_EQ(actual.z, expected.z);
}

// Values from Kilgard's teapots.c table (devernay.free.fr/cours/opengl/materials.html).
TEST(Presets, ClassicGoldMatchesTheTable) {
  const std::optional<Material> gold = materialPreset("gold");
  ASSERT_TRUE(gold);
  EXPECT_EQ(gold->model, shading::MODEL_PHONG);
  expectVec(gold->ambient, {0.24725f, 0.1995f, 0.0745f});
  expectVec(gold->diffuse, {0.75164f, 0.60648f, 0.22648f});
  expectVec(gold->specular, {0.628281f, 0.555802f, 0.366065f});
  EXPECT_FLOAT_EQ(gold->shininess, 51.2f);  // 0.4 * 128
}

TEST(Presets, ClassicShininessIsTheTableValueTimes128) {
  EXPECT_FLOAT_EQ(materialPreset("emerald")->shininess, 76.8f);
  EXPECT_FLOAT_EQ(materialPreset("pearl")->shininess, 11.264f);
  EXPECT_FLOAT_EQ(materialPreset("brass")->shininess, 27.897436f);
  EXPECT_FLOAT_EQ(materialPreset("black-rubber")->shininess, 10.0f);
  EXPECT_FLOAT_EQ(materialPreset("white-plastic")->shininess, 32.0f);
  expectVec(materialPreset("cyan-plastic")->diffuse, {0.0f, 0.50980392f, 0.50980392f});
  expectVec(materialPreset("red-rubber")->specular, {0.7f, 0.04f, 0.04f});
  expectVec(materialPreset("pearl")->diffuse, {1.0f, 0.829f, 0.829f});
  expectVec(materialPreset("obsidian")->ambient, {0.05375f, 0.05f, 0.06625f});
}

TEST(Presets, AllTwentyFourClassicMaterialsExist) {
  for (const char* name :
       {"emerald",       "jade",         "obsidian",      "pearl",       "ruby",          "turquoise",
        "brass",         "bronze",       "chrome",        "copper",      "gold",          "silver",
        "black-plastic", "cyan-plastic", "green-plastic", "red-plastic", "white-plastic", "yellow-plastic",
        "black-rubber",  "cyan-rubber",  "green-rubber",  "red-rubber",  "white-rubber",  "yellow-rubber"}) {
    const std::optional<Material> m = materialPreset(name);
    ASSERT_TRUE(m) << name;
    EXPECT_EQ(m->model, shading::MODEL_PHONG) << name;
  }
  EXPECT_FALSE(materialPreset("black plastic"));  // names use '-'
  EXPECT_FALSE(materialPreset("Gold"));
}

// RTR4 Table 9.2 linear F0.
TEST(Presets, MeasuredMetalsAreCookTorranceWithF0AsBaseColor) {
  const std::optional<Material> gold = materialPreset("metal-gold");
  ASSERT_TRUE(gold);
  EXPECT_EQ(gold->model, shading::MODEL_COOK_TORRANCE);
  EXPECT_FLOAT_EQ(gold->metallic, 1.0f);
  expectVec(gold->baseColor, {1.0f, 0.782f, 0.344f});
  expectVec(materialPreset("metal-aluminium")->baseColor, {0.913f, 0.922f, 0.924f});
  expectVec(materialPreset("metal-titanium")->baseColor, {0.542f, 0.497f, 0.449f});
  for (const char* name :
       {"metal-silver", "metal-copper", "metal-iron", "metal-chromium", "metal-nickel", "metal-platinum"}) {
    ASSERT_TRUE(materialPreset(name)) << name;
    EXPECT_EQ(materialPreset(name)->metallic, 1.0f) << name;
  }
}

TEST(Presets, ThesisSurfacesDifferOnlyInRoughness) {
  const Material ideal = *materialPreset("ideal");
  const Material medium = *materialPreset("medium-rough");
  const Material rough = *materialPreset("rough");
  EXPECT_FLOAT_EQ(ideal.roughness, 0.05f);
  EXPECT_FLOAT_EQ(medium.roughness, 0.4f);
  EXPECT_FLOAT_EQ(rough.roughness, 0.8f);
  for (const Material& m : {ideal, medium, rough}) {
    EXPECT_EQ(m.model, shading::MODEL_COOK_TORRANCE);
    EXPECT_EQ(m.metallic, 0.0f);
    EXPECT_EQ(m.baseColor, ideal.baseColor);
    EXPECT_FLOAT_EQ(0.16f * m.reflectance * m.reflectance, 0.04f);  // dielectric F0
  }
  EXPECT_FLOAT_EQ(materialPreset("plastic")->roughness, 0.3f);
  EXPECT_FLOAT_EQ(materialPreset("brushed-aluminium")->anisotropy, 0.8f);
  EXPECT_EQ(materialPreset("hair")->model, shading::MODEL_KAJIYA_KAY);
  EXPECT_EQ(materialPreset("rubber")->model, shading::MODEL_OREN_NAYAR);
}

TEST(Presets, DefaultIsTheStructDefault) {
  const Material d = *materialPreset("default");
  const Material m;
  EXPECT_EQ(d.model, m.model);
  EXPECT_EQ(d.diffuse, m.diffuse);
  EXPECT_EQ(d.shininess, m.shininess);
}

TEST(Presets, NamesAreUniqueAndEveryPresetIsValid) {
  const std::vector<std::string> names = presetNames();
  EXPECT_EQ(names.size(), 1u + 24u + 9u + 7u);
  EXPECT_EQ(names.front(), "default");
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  Scene s;
  for (const std::string& n : names) {
    ASSERT_TRUE(materialPreset(n)) << n;
    s.materials[n] = *materialPreset(n);
    Object o;
    o.material = n;
    s.objects.push_back(o);
  }
  EXPECT_NO_THROW(validateScene(s));
}

TEST(Presets, SceneMaterialsShadowPresets) {
  Scene s;
  Material mine;
  mine.diffuse = {0.1f, 0.2f, 0.3f};
  s.materials["gold"] = mine;
  EXPECT_EQ(lookUpMaterial(s, "gold")->diffuse, mine.diffuse);
  EXPECT_EQ(lookUpMaterial(s, "metal-gold")->model, shading::MODEL_COOK_TORRANCE);
  EXPECT_EQ(lookUpMaterial(s, "")->model, Material{}.model);
  EXPECT_FALSE(lookUpMaterial(s, "nothing"));
}

}  // namespace
}  // namespace shadelab::scene
