// Dear ImGui's output drawn through a cached layer. On llvmpipe the UI's cost is almost all
// rasterization (the panel's translucent background and its glyphs, each pixel a filtered
// font-atlas lookup and a blend), not ImGui's CPU side nor its few draw calls
// (docs/viewer.md, "Speed"). So the draw data are rendered into an RGBA8 texture of the
// framebuffer's size only when they differ from the last frame's, and each frame composites
// that texture over the window with one texel fetch and one blend per pixel, only inside the
// tiles that the UI draws on.
//
// Same picture: ImGui blends (SRC_ALPHA, ONE_MINUS_SRC_ALPHA) for colour and (ONE,
// ONE_MINUS_SRC_ALPHA) for alpha, so drawing into a transparent layer leaves the layer's
// colour premultiplied by its alpha and 1 - alpha the product of the (1 - a) of every
// primitive; compositing with (ONE, ONE_MINUS_SRC_ALPHA) is then the same sum as drawing the
// primitives onto the window one after another. Only the rounding of the intermediate 8-bit
// values differs: by 1/255 on some translucent pixels, 2/255 where three translucent layers
// meet; pixels outside the UI are untouched (ui_layer_test.cpp measures both).
#pragma once

#include <shadelab/viewer/layout.h>

#include <epoxy/gl.h>
#include <imgui.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace shadelab::render::gl {
class Program;
}

namespace shadelab::viewer {

// Where a UI frame draws: the tiles (kTile x kTile framebuffer pixels) that the bounding box
// of some triangle touches, merged into few rectangles.
class UiCoverage {
 public:
  static constexpr int kTile = 8;
  UiCoverage(int framebufferWidth, int framebufferHeight);
  // A box in framebuffer pixels, origin at the top left (ImGui's orientation); clipped to
  // the framebuffer.
  void add(float x0, float y0, float x1, float y1);
  // The covered tiles as rectangles in framebuffer pixels with GL's origin (bottom left),
  // clipped to the framebuffer, disjoint: each row's runs of covered tiles, and runs that
  // repeat in the next rows merged into one rectangle.
  std::vector<ViewRect> rects() const;

 private:
  int m_width, m_height, m_columns, m_rows;
  std::vector<std::uint8_t> m_covered;  // m_columns x m_rows, row 0 at the top
};

// The coverage of `data` in its framebuffer (DisplaySize x FramebufferScale pixels): each
// triangle's bounding box, clipped by its command's clip rectangle, both taken from ImGui's
// coordinates (DisplayPos at the top left) to pixels by FramebufferScale, as the OpenGL
// backend maps them.
UiCoverage coverageOf(const ImDrawData& data);

// The draw data as bytes (display, commands, vertices, indices): two frames draw the same
// pixels when their snapshots are equal and the textures they reference hold the same texels.
class DrawDataSnapshot {
 public:
  // Whether `data` differ from the last call's (always after clear()); remembers them.
  bool changed(const ImDrawData& data);
  void clear() { m_last.clear(); }

 private:
  std::vector<std::uint8_t> m_last, m_scratch;
};

class UiLayer {
 public:
  UiLayer();  // compiles shaders/viewer/ui_layer.*; throws Error on a shader failure
  ~UiLayer();
  UiLayer(const UiLayer&) = delete;
  UiLayer& operator=(const UiLayer&) = delete;

  // Draws `data` over the bound draw framebuffer (the window's back buffer), redrawing the
  // layer first when the draw data changed. Returns whether it was redrawn.
  bool draw(ImDrawData& data);
  // Draws `data` straight into the bound draw framebuffer, as ImGui's OpenGL backend does
  // without the layer (the benchmark's comparison).
  void drawDirect(ImDrawData& data);
  // A texture the UI shows changed its texels under the same name: redraw next time.
  void invalidate() { m_snapshot.clear(); }
  // The rectangles composited each frame (for tests and the benchmark).
  const std::vector<ViewRect>& compositeRects() const { return m_rects; }

 private:
  void ensureTarget(int width, int height);

  DrawDataSnapshot m_snapshot;
  int m_width = 0, m_height = 0;
  GLuint m_fbo = 0, m_texture = 0;
  GLuint m_vao = 0, m_vbo = 0;
  std::vector<ViewRect> m_rects;
  std::unique_ptr<render::gl::Program> m_composite;
};

}  // namespace shadelab::viewer
