#include <shadelab/shading/shading.h>

#include <array>

namespace shadelab::shading {

namespace {
constexpr std::array<std::string_view, kModelCount> kModelNames = {
    "lambert",    "phong",      "blinn-phong", "blinn-phong-normalized", "cook-torrance", "ward", "ashikhmin-shirley",
    "kajiya-kay", "oren-nayar", "unlit"};
static_assert(MODEL_UNLIT + 1 == kModelCount, "kModelNames must list every MODEL_*");
}  // namespace

std::optional<int> parseModel(std::string_view name) {
  for (int i = 0; i < kModelCount; ++i)
    if (kModelNames[std::size_t(i)] == name) return i;
  return std::nullopt;
}

std::string_view modelName(int model) {
  if (model < 0 || model >= kModelCount) return "unknown";
  return kModelNames[std::size_t(model)];
}

}  // namespace shadelab::shading
