#include <shadelab/viewer/layout.h>

#include <shadelab/core/error.h>
#include <shadelab/shading/shading.h>

#include <algorithm>

namespace shadelab::viewer {

bool ViewRect::containsTopLeft(double px, double py, int framebufferHeight) const {
  const double top = double(framebufferHeight - (y + height));
  return px >= double(x) && px < double(x + width) && py >= top && py < top + double(height);
}

std::vector<ViewRect> layoutViewports(int count, int width, int height) {
  count = std::clamp(count, 1, kMaxViewports);
  const int columns = count == 4 ? 2 : count;
  const int rows = count == 4 ? 2 : 1;
  std::vector<ViewRect> out;
  for (int r = 0; r < rows; ++r) {
    // Row 0 is the top row; GL's y grows upward.
    const int y0 = height - (r + 1) * height / rows;
    const int y1 = height - r * height / rows;
    for (int c = 0; c < columns; ++c) {
      const int x0 = c * width / columns;
      const int x1 = (c + 1) * width / columns;
      out.push_back({x0, y0, x1 - x0, y1 - y0});
    }
  }
  return out;
}

double WindowGeometry::scaleX() const {
  return windowWidth > 0 && framebufferWidth > 0 ? double(framebufferWidth) / double(windowWidth) : 1.0;
}

double WindowGeometry::scaleY() const {
  return windowHeight > 0 && framebufferHeight > 0 ? double(framebufferHeight) / double(windowHeight) : 1.0;
}

int WindowGeometry::viewportAt(int count, double windowX, double windowY) const {
  if (!drawable() || windowWidth <= 0 || windowHeight <= 0) return -1;
  const double px = windowX * scaleX(), py = windowY * scaleY();
  const std::vector<ViewRect> rects = viewports(count);
  for (std::size_t i = 0; i < rects.size(); ++i)
    if (rects[i].containsTopLeft(px, py, framebufferHeight)) return int(i);
  return -1;
}

WindowRect WindowGeometry::toWindow(const ViewRect& r) const {
  const double sx = scaleX(), sy = scaleY();
  return {float(double(r.x) / sx), float(double(framebufferHeight - r.y - r.height) / sy),
          float(double(r.x + r.width) / sx), float(double(framebufferHeight - r.y) / sy)};
}

float WindowGeometry::heightInWindowUnits(const ViewRect& r) const { return float(double(r.height) / scaleY()); }

float WindowGeometry::uiScale(float contentScale) const {
  return contentScale > 0.0f ? contentScale / float(scaleY()) : 1.0f;
}

std::string ViewportSettings::label() const {
  std::string s(scene::toString(shading));
  if (model) s += " / " + std::string(shading::modelName(*model));
  if (interpolation == scene::Interpolation::Screen) s += " / screen";
  return s;
}

ViewportSettings defaultSplitSettings(int index) {
  SHADELAB_ASSERT(index >= 0 && index < kMaxViewports, "viewer::defaultSplitSettings(): index out of range");
  ViewportSettings v;
  constexpr scene::Shading kShadings[] = {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong,
                                          scene::Shading::Phong};
  v.shading = kShadings[index];
  if (index == 3) v.interpolation = scene::Interpolation::Screen;
  return v;
}

}  // namespace shadelab::viewer
