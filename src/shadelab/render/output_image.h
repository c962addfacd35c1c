// The image files of a render (`shadelab render -o`, the public API's saveImage), chosen by
// the extension. All of them start from the exposed image: the renderer's linear output with
// the scene's exposure applied to RGB (alpha, the coverage, kept), which is also what the
// public API returns.
//
//   .png  display-encoded 8-bit: tone map, clamp, encoding (render.tone_map, .encoding);
//         RGB, or RGBA with straight (unassociated) alpha, as PNG defines it, when the
//         background is "none": colour divided by coverage before the transform.
//   .pfm  linear float RGB.
//   .exr  linear half (or float) RGBA, ZIP, premultiplied as OpenEXR's convention is: A is
//         the coverage when the background is "none" and 1 otherwise (the background colour
//         is then part of the picture); the render's metadata as header attributes.
//   .hdr  Radiance RGBE, linear RGB (no alpha).
#pragma once

#include <shadelab/core/image.h>
#include <shadelab/core/image_io.h>
#include <shadelab/scene/prepared_scene.h>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace shadelab::render {

// Throws Error(Usage) unless `path` has one of the extensions above and its folder exists
// (checked before rendering, so that a long render does not fail at the end).
void checkOutputPath(const std::filesystem::path& path);

// RGB times settings.exposure; alpha kept.
Image exposedImage(Image linear, const scene::RenderSettings& settings);

// What made a render, for the EXR header.
struct RenderMetadata {
  std::string backend;        // gl, cpu, exact
  std::string shading;        // flat, gouraud, phong, exact
  std::string interpolation;  // perspective, screen
  std::string models;         // the draw items' reflection models, distinct, in item order, comma-separated
  int samples = 1;
  float exposure = 1.0f;  // applied to the values
  std::string scene;      // the scene or model file; empty for built-in scenes
};
RenderMetadata describeRender(const scene::PreparedScene& scene, std::string_view backend);

// "shadelab/version", then those of "shadelab/backend", "shadelab/shading",
// "shadelab/interpolation", "shadelab/model", "shadelab/samples" (int), "shadelab/exposure"
// (float) and "shadelab/scene" that are known (not empty, samples > 0).
std::vector<ExrAttribute> exrAttributes(const RenderMetadata& metadata);

// Writes `exposed` to `path` by its extension, as the table above says. Throws Error(Usage)
// for an unknown extension, Error(BadInput) when the file cannot be written (nothing is
// left behind: writers go through a temporary file).
void writeOutputImage(const std::filesystem::path& path, const Image& exposed, const scene::RenderSettings& settings,
                      const RenderMetadata& metadata, ExrPixelType exrPixelType = ExrPixelType::Half);

}  // namespace shadelab::render
