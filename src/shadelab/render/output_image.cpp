#include <shadelab/render/output_image.h>

#include <shadelab/core/color.h>
#include <shadelab/core/error.h>
#include <shadelab/shading/shading.h>

#include <algorithm>

namespace shadelab::render {

void checkOutputPath(const std::filesystem::path& path) {
  imageFormatFor(path);  // throws Usage for an unknown extension
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error("output '" + path.string() + "' is a folder; expected the path of an image file", ErrorKind::Usage);
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir))
    throw Error("output '" + path.string() + "': folder '" + dir.string() + "' does not exist", ErrorKind::Usage);
}

Image exposedImage(Image linear, const scene::RenderSettings& settings) {
  for (glm::vec4& p : linear.pixels()) p = glm::vec4(glm::vec3(p) * settings.exposure, p.w);
  return linear;
}

RenderMetadata describeRender(const scene::PreparedScene& scene, std::string_view backend) {
  RenderMetadata m;
  m.backend = std::string(backend);
  m.shading = std::string(scene::toString(scene.render.shading));
  m.interpolation = std::string(scene::toString(scene.render.interpolation));
  std::vector<int> models;
  for (const scene::DrawItem& item : scene.items)
    if (std::find(models.begin(), models.end(), item.material.model) == models.end())
      models.push_back(item.material.model);
  for (int model : models) m.models += (m.models.empty() ? "" : ",") + std::string(shading::modelName(model));
  m.samples = scene.render.samples;
  m.exposure = scene.render.exposure;
  m.scene = scene.sourceFile.string();
  return m;
}

std::vector<ExrAttribute> exrAttributes(const RenderMetadata& m) {
  std::vector<ExrAttribute> a = {{"shadelab/version", std::string(SHADELAB_VERSION)}};
  for (const auto& [name, value] :
       {std::pair{"shadelab/backend", &m.backend}, std::pair{"shadelab/shading", &m.shading},
        std::pair{"shadelab/interpolation", &m.interpolation}, std::pair{"shadelab/model", &m.models}})
    if (!value->empty()) a.push_back({name, *value});
  if (m.samples > 0) {
    a.push_back({"shadelab/samples", m.samples});
    a.push_back({"shadelab/exposure", m.exposure});
  }
  if (!m.scene.empty()) a.push_back({"shadelab/scene", m.scene});
  return a;
}

void writeOutputImage(const std::filesystem::path& path, const Image& exposed, const scene::RenderSettings& settings,
                      const RenderMetadata& metadata, ExrPixelType exrPixelType) {
  const bool transparent = settings.transparentBackground;
  switch (imageFormatFor(path)) {
    case ImageFormat::Png: {
      Image display = exposed;
      if (transparent)
        for (glm::vec4& p : display.pixels()) p = p.w > 0.0f ? glm::vec4(glm::vec3(p) / p.w, p.w) : glm::vec4(0.0f);
      // Exposure is in the values already; multiplying by 1 leaves them bit for bit.
      applyOutputTransform(display, settings.toneMap, 1.0f, settings.encoding);
      writePng(path, display, transparent);
      break;
    }
    case ImageFormat::Pfm: writePfm(path, exposed); break;
    case ImageFormat::Exr: {
      ExrOptions options;
      options.pixelType = exrPixelType;
      options.attributes = exrAttributes(metadata);
      if (transparent) {
        writeExr(path, exposed, options);
      } else {
        Image opaque = exposed;
        for (glm::vec4& p : opaque.pixels()) p.w = 1.0f;
        writeExr(path, opaque, options);
      }
      break;
    }
    case ImageFormat::Hdr: writeHdr(path, exposed); break;
  }
}

}  // namespace shadelab::render
