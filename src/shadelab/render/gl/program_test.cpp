#include <shadelab/render/gl/program.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace shadelab::render::gl {
namespace {

TEST(ShaderLog, MesaLocationsNameTheSplicedFileAndLine) {
  const std::vector<std::string> files = {"shading/brdf.glsl", "gl/lighting.glsl", "gl/scene.frag"};
  const std::string log = "3:14(7): error: `foo' undeclared\n1:2(1): warning: bar\n";
  const std::string out = annotateShaderLog(log, files);
  EXPECT_THAT(out, testing::HasSubstr("gl/scene.frag:14(7): error: `foo' undeclared"));
  EXPECT_THAT(out, testing::HasSubstr("shading/brdf.glsl:2(1): warning: bar"));
}

TEST(ShaderLog, NvidiaLocationsNameTheSplicedFileAndLine) {
  const std::string out = annotateShaderLog("2(30) : error C1008: undefined variable\n", {"a.glsl", "b.vert"});
  EXPECT_THAT(out, testing::HasSubstr("b.vert:30 : error C1008"));
}

}  // namespace
}  // namespace shadelab::render::gl
