#include <shadelab/viewer/layout.h>

#include <shadelab/shading/shading.h>

#include <gtest/gtest.h>

namespace shadelab::viewer {
namespace {

TEST(Layout, OneViewportIsTheWholeFramebuffer) {
  const std::vector<ViewRect> r = layoutViewports(1, 1280, 720);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].x, 0);
  EXPECT_EQ(r[0].y, 0);
  EXPECT_EQ(r[0].width, 1280);
  EXPECT_EQ(r[0].height, 720);
  EXPECT_FLOAT_EQ(r[0].aspect(), 1280.0f / 720.0f);
}

TEST(Layout, ColumnsSplitTheWidthExactly) {
  const std::vector<ViewRect> r = layoutViewports(3, 1000, 300);  // 1000 / 3 is not whole
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].x, 0);
  EXPECT_EQ(r[0].width, 333);
  EXPECT_EQ(r[1].x, 333);
  EXPECT_EQ(r[1].width, 333);
  EXPECT_EQ(r[2].x, 666);
  EXPECT_EQ(r[2].width, 334);
  for (const ViewRect& v : r) {
    EXPECT_EQ(v.y, 0);
    EXPECT_EQ(v.height, 300);
  }
}

TEST(Layout, FourIsAGridFromTheTopLeft) {
  const std::vector<ViewRect> r = layoutViewports(4, 801, 601);
  ASSERT_EQ(r.size(), 4u);
  // GL's origin is the bottom left: the first row is the upper one.
  EXPECT_EQ(r[0].x, 0);
  EXPECT_EQ(r[0].y, 601 - 300);
  EXPECT_EQ(r[0].y + r[0].height, 601);
  EXPECT_EQ(r[1].x, 400);
  EXPECT_EQ(r[1].x + r[1].width, 801);
  EXPECT_EQ(r[2].y, 0);
  EXPECT_EQ(r[2].height, 601 - 300);
  EXPECT_EQ(r[3].x, 400);
}

TEST(Layout, CountIsClamped) {
  EXPECT_EQ(layoutViewports(0, 100, 100).size(), 1u);
  EXPECT_EQ(layoutViewports(9, 100, 100).size(), 4u);
}

TEST(Layout, CursorHitTestUsesTopLeftCoordinates) {
  const std::vector<ViewRect> r = layoutViewports(4, 200, 100);
  // Cursor (10, 10) from the top left is in the upper-left cell, (150, 90) in the lower right.
  EXPECT_TRUE(r[0].containsTopLeft(10, 10, 100));
  EXPECT_FALSE(r[2].containsTopLeft(10, 10, 100));
  EXPECT_TRUE(r[3].containsTopLeft(150, 90, 100));
  EXPECT_FALSE(r[3].containsTopLeft(150, 49.9, 100));
  EXPECT_TRUE(r[3].containsTopLeft(100, 50, 100));  // edges belong to the right/lower cell
}

TEST(ViewportSettings, LabelsNameWhatDiffers) {
  EXPECT_EQ(defaultSplitSettings(0).label(), "flat");
  EXPECT_EQ(defaultSplitSettings(1).label(), "gouraud");
  EXPECT_EQ(defaultSplitSettings(2).label(), "phong");
  EXPECT_EQ(defaultSplitSettings(3).label(), "phong / screen");
  ViewportSettings v;
  v.shading = scene::Shading::Gouraud;
  v.model = shading::MODEL_COOK_TORRANCE;
  EXPECT_EQ(v.label(), "gouraud / cook-torrance");
}

}  // namespace
}  // namespace shadelab::viewer

namespace shadelab::viewer {
namespace {

// HiDPI as macOS and Wayland have it at scale 2: the framebuffer has twice the window's
// screen coordinates in each direction (Xvfb cannot show this, so it is checked here).
WindowGeometry retina() { return {640, 360, 1280, 720}; }

TEST(WindowGeometry, ViewportsAndScreenshotsUseFramebufferPixels) {
  const WindowGeometry g = retina();
  EXPECT_DOUBLE_EQ(g.scaleX(), 2.0);
  EXPECT_DOUBLE_EQ(g.scaleY(), 2.0);
  const ViewRect all = g.framebufferRect();  // what a screenshot reads
  EXPECT_EQ(all.width, 1280);
  EXPECT_EQ(all.height, 720);
  const std::vector<ViewRect> r = g.viewports(3);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].width + r[1].width + r[2].width, 1280);
  for (const ViewRect& v : r) EXPECT_EQ(v.height, 720);
}

TEST(WindowGeometry, TheCursorIsScaledToFramebufferPixels) {
  const WindowGeometry g = retina();
  // Three columns of 426, 427 and 427 pixels: 213, 213.5 and 213.5 screen coordinates.
  EXPECT_EQ(g.viewportAt(3, 212.9, 10.0), 0);
  EXPECT_EQ(g.viewportAt(3, 213.0, 10.0), 1);  // pixel 426, the second column's first
  EXPECT_EQ(g.viewportAt(3, 426.4, 359.9), 1);
  EXPECT_EQ(g.viewportAt(3, 426.5, 359.9), 2);
  EXPECT_EQ(g.viewportAt(3, 639.9, 0.0), 2);
  EXPECT_EQ(g.viewportAt(3, 640.0, 10.0), -1);
  EXPECT_EQ(g.viewportAt(3, -0.1, 10.0), -1);
  // The 2 x 2 grid: the lower right cell from the window's centre on.
  EXPECT_EQ(g.viewportAt(4, 319.9, 179.9), 0);
  EXPECT_EQ(g.viewportAt(4, 320.0, 180.0), 3);
}

TEST(WindowGeometry, ViewportsInScreenCoordinatesForTheUi) {
  const WindowGeometry g = retina();
  const std::vector<ViewRect> r = g.viewports(4);
  const WindowRect lowerRight = g.toWindow(r[3]);  // pixels (640, 0)-(1280, 360), GL origin
  EXPECT_FLOAT_EQ(lowerRight.left, 320.0f);
  EXPECT_FLOAT_EQ(lowerRight.right, 640.0f);
  EXPECT_FLOAT_EQ(lowerRight.top, 180.0f);
  EXPECT_FLOAT_EQ(lowerRight.bottom, 360.0f);
  // A drag over the viewport's height in screen coordinates turns by 360 degrees.
  EXPECT_FLOAT_EQ(g.heightInWindowUnits(r[3]), 180.0f);
  EXPECT_FLOAT_EQ(g.heightInWindowUnits(g.viewports(1)[0]), 360.0f);
}

TEST(WindowGeometry, UiScaleCountsThePixelDensityOnce) {
  // macOS / Wayland at scale 2: the framebuffer scale already doubles ImGui's pixels.
  EXPECT_FLOAT_EQ(retina().uiScale(2.0f), 1.0f);
  // X11 / Windows at scale 2: one unit is one pixel, the UI is enlarged instead.
  const WindowGeometry x11{1280, 720, 1280, 720};
  EXPECT_FLOAT_EQ(x11.uiScale(2.0f), 2.0f);
  EXPECT_FLOAT_EQ(x11.uiScale(1.0f), 1.0f);
}

TEST(WindowGeometry, AMinimizedWindowHasNothingToDraw) {
  const WindowGeometry g{0, 0, 0, 0};
  EXPECT_FALSE(g.drawable());
  EXPECT_DOUBLE_EQ(g.scaleX(), 1.0);
  EXPECT_EQ(g.viewportAt(1, 0.0, 0.0), -1);
  EXPECT_FLOAT_EQ(g.uiScale(1.5f), 1.5f);
}

}  // namespace
}  // namespace shadelab::viewer
