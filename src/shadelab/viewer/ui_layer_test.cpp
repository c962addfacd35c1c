// The UI layer (ui_layer.h): where it composites, when it redraws, and that the window looks
// as when ImGui's backend draws straight into it. The GL tests run on a headless EGL context
// (llvmpipe) into an RGBA8 framebuffer that stands in for the window.
#include <shadelab/viewer/ui_layer.h>

#include <shadelab/render/gl/context_egl.h>

#include "support/test_support.h"

#include <imgui.h>
#include <imgui_impl_opengl3.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace shadelab::viewer {
namespace {

// A Dear ImGui context for one test, with its font atlas built.
class ImGuiContextScope {
 public:
  ImGuiContextScope() {
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    ImGui::GetIO().Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
  }
  ~ImGuiContextScope() { ImGui::DestroyContext(); }
};

// Where the last panelFrame() put its window, in screen coordinates.
ImVec2 g_panelPos, g_panelSize;

// One frame of a small panel at (10, 10) in screen coordinates: a translucent window with
// text, a button and a slider, as the viewer's panel has. The third frame of the same
// content is the settled one (an auto-resized window takes two).
ImDrawData& panelFrame(const std::string& text, ImVec2 displaySize, ImVec2 framebufferScale, bool gl = false) {
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = displaySize;
  io.DisplayFramebufferScale = framebufferScale;
  io.DeltaTime = 1.0f / 60.0f;
  if (gl) ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  ImGui::SetNextWindowPos(ImVec2(10.0f, 10.0f));
  ImGui::SetNextWindowBgAlpha(0.85f);
  ImGui::Begin("panel", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings);
  ImGui::TextUnformatted(text.c_str());
  ImGui::Button("a button");
  float value = 0.25f;
  ImGui::SliderFloat("slider", &value, 0.0f, 1.0f);
  g_panelPos = ImGui::GetWindowPos();
  g_panelSize = ImGui::GetWindowSize();
  ImGui::End();
  ImGui::Render();
  return *ImGui::GetDrawData();
}

ImDrawData& settledPanel(const std::string& text, ImVec2 displaySize, ImVec2 framebufferScale, bool gl = false) {
  for (int i = 0; i < 2; ++i) panelFrame(text, displaySize, framebufferScale, gl);
  return panelFrame(text, displaySize, framebufferScale, gl);
}

bool covered(const std::vector<ViewRect>& rects, int x, int y) {  // GL window coordinates
  return std::any_of(rects.begin(), rects.end(), [&](const ViewRect& r) {
    return x >= r.x && x < r.x + r.width && y >= r.y && y < r.y + r.height;
  });
}

TEST(UiCoverage, ABoxCoversItsTilesOnly) {
  UiCoverage c(100, 50);           // 13 x 7 tiles of 8 pixels, the last ones cut by the edge
  c.add(9.5f, 3.0f, 17.0f, 4.0f);  // columns 1-2, row 0 (top)
  const std::vector<ViewRect> r = c.rects();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].x, 8);
  EXPECT_EQ(r[0].width, 16);
  EXPECT_EQ(r[0].y, 50 - 8);  // the top row in GL's bottom-left origin
  EXPECT_EQ(r[0].height, 8);
}

TEST(UiCoverage, RowsWithEqualRunsMergeAndTheEdgesClip) {
  UiCoverage c(100, 50);
  c.add(-5.0f, -5.0f, 20.0f, 30.0f);   // columns 0-2, rows 0-3: one rectangle
  c.add(90.0f, 45.0f, 140.0f, 90.0f);  // the bottom-right tile, cut to 96..100 x 48..50
  c.add(0.0f, 0.0f, 0.0f, 10.0f);      // empty: covers no pixel centre
  std::vector<ViewRect> r = c.rects();
  ASSERT_EQ(r.size(), 2u);
  std::sort(r.begin(), r.end(), [](const ViewRect& a, const ViewRect& b) { return a.x < b.x; });
  EXPECT_EQ(r[0].x, 0);
  EXPECT_EQ(r[0].width, 24);
  EXPECT_EQ(r[0].y, 50 - 32);
  EXPECT_EQ(r[0].height, 32);
  EXPECT_EQ(r[1].x, 88);  // tiles 11 and 12: 88..96 and 96..100
  EXPECT_EQ(r[1].width, 12);
  EXPECT_EQ(r[1].y, 0);
  EXPECT_EQ(r[1].height, 50 - 40);
}

TEST(UiCoverage, RectanglesAreDisjointAndCoverEveryTouchedTile) {
  UiCoverage c(64, 64);
  c.add(0.0f, 0.0f, 30.0f, 10.0f);    // an L: a wide top ...
  c.add(0.0f, 10.0f, 10.0f, 40.0f);   // ... and a narrow left side
  c.add(40.0f, 20.0f, 41.0f, 60.0f);  // a thin vertical line apart
  const std::vector<ViewRect> r = c.rects();
  int area = 0;
  for (const ViewRect& v : r) area += v.width * v.height;
  // Tiles: top 4 x 2, side 2 x 3 below it, line 1 x 6 (rows 2-7).
  EXPECT_EQ(area, (4 * 2 + 2 * 3 + 1 * 6) * 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      int n = 0;
      for (const ViewRect& v : r) n += x >= v.x && x < v.x + v.width && y >= v.y && y < v.y + v.height;
      EXPECT_LE(n, 1) << x << "," << y;
    }
  EXPECT_TRUE(covered(r, 5, 63));    // top-left corner (GL y = 63 is the top row)
  EXPECT_TRUE(covered(r, 40, 10));   // on the line (top-left y 53)
  EXPECT_FALSE(covered(r, 30, 30));  // between them
}

TEST(UiCoverage, DrawDataAreMappedByTheFramebufferScale) {
  ImGuiContextScope imgui;
  // HiDPI: 320 x 200 screen coordinates, 640 x 400 pixels.
  const ImDrawData& data = settledPanel("coverage", ImVec2(320.0f, 200.0f), ImVec2(2.0f, 2.0f));
  const std::vector<ViewRect> r = coverageOf(data).rects();
  ASSERT_FALSE(r.empty());
  // The window spans (10, 10) to (10 + w, 10 + h) in screen coordinates: twice that in pixels.
  const int right = int(2.0f * (g_panelPos.x + g_panelSize.x)), bottom = int(2.0f * (g_panelPos.y + g_panelSize.y));
  EXPECT_GT(right, 100);
  for (const ViewRect& v : r) {
    EXPECT_GE(v.x, 16);  // 2 x 10 pixels, down to the tile
    EXPECT_LE(v.x + v.width, right + UiCoverage::kTile);
    EXPECT_LE(v.y + v.height, 400 - 16);
    EXPECT_GE(v.y, 400 - bottom - UiCoverage::kTile);
  }
  EXPECT_TRUE(covered(r, 25, 400 - 25));                   // just inside the top-left corner
  EXPECT_TRUE(covered(r, right - 3, 400 - (bottom - 3)));  // just inside the bottom-right one
  EXPECT_FALSE(covered(r, 600, 20));
}

TEST(DrawDataSnapshot, TheSameFrameIsUnchangedAnotherTextIsNot) {
  ImGuiContextScope imgui;
  DrawDataSnapshot snapshot;
  EXPECT_TRUE(snapshot.changed(settledPanel("frame 16.67 ms", ImVec2(320.0f, 200.0f), ImVec2(1.0f, 1.0f))));
  EXPECT_FALSE(snapshot.changed(panelFrame("frame 16.67 ms", ImVec2(320.0f, 200.0f), ImVec2(1.0f, 1.0f))));
  EXPECT_TRUE(snapshot.changed(panelFrame("frame 16.68 ms", ImVec2(320.0f, 200.0f), ImVec2(1.0f, 1.0f))));
  EXPECT_FALSE(snapshot.changed(panelFrame("frame 16.68 ms", ImVec2(320.0f, 200.0f), ImVec2(1.0f, 1.0f))));
  // The same vertices for another framebuffer scale are other pixels.
  EXPECT_TRUE(snapshot.changed(panelFrame("frame 16.68 ms", ImVec2(320.0f, 200.0f), ImVec2(2.0f, 2.0f))));
  snapshot.clear();
  EXPECT_TRUE(snapshot.changed(panelFrame("frame 16.68 ms", ImVec2(320.0f, 200.0f), ImVec2(2.0f, 2.0f))));
}

// An RGBA8 framebuffer in place of the window, refilled with a colourful background before
// each draw so that blending shows.
class FakeWindow {
 public:
  FakeWindow(int width, int height) : m_width(width), m_height(height) {
    glGenTextures(1, &m_texture);
    glBindTexture(GL_TEXTURE_2D, m_texture);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glGenFramebuffers(1, &m_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, m_fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, m_texture, 0);
  }
  ~FakeWindow() {
    glDeleteFramebuffers(1, &m_fbo);
    glDeleteTextures(1, &m_texture);
  }
  void fill() {
    std::vector<std::uint8_t> bytes(std::size_t(m_width) * std::size_t(m_height) * 4);
    for (int y = 0; y < m_height; ++y)
      for (int x = 0; x < m_width; ++x) {
        std::uint8_t* p = &bytes[(std::size_t(y) * std::size_t(m_width) + std::size_t(x)) * 4];
        p[0] = std::uint8_t(x * 255 / m_width);
        p[1] = std::uint8_t(y * 255 / m_height);
        p[2] = std::uint8_t((x + y) % 256);
        p[3] = 255;
      }
    glBindTexture(GL_TEXTURE_2D, m_texture);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, m_width, m_height, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
    glBindFramebuffer(GL_FRAMEBUFFER, m_fbo);
  }
  std::vector<std::uint8_t> read() const {
    std::vector<std::uint8_t> bytes(std::size_t(m_width) * std::size_t(m_height) * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m_fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, m_width, m_height, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
    return bytes;
  }

 private:
  int m_width, m_height;
  GLuint m_texture = 0, m_fbo = 0;
};

class UiLayerGl : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
    m_context = render::gl::HeadlessContext::create("auto");
    m_context->makeCurrent();
    m_imgui = std::make_unique<ImGuiContextScope>();
    ASSERT_TRUE(ImGui_ImplOpenGL3_Init("#version 330 core"));
  }
  void TearDown() override {
    if (!m_context) return;
    ImGui_ImplOpenGL3_Shutdown();
    m_imgui.reset();
    m_context.reset();
  }

  // Compares the layer's picture with ImGui drawing straight into the window, at a
  // framebuffer `scale` times the display size.
  void expectSamePicture(float scale) {
    const ImVec2 display(240.0f, 160.0f);
    const int width = int(display.x * scale), height = int(display.y * scale);
    FakeWindow window(width, height);
    UiLayer layer;
    ImDrawData& data = settledPanel("frame 16.67 ms (60 fps)", display, ImVec2(scale, scale), true);

    window.fill();
    layer.drawDirect(data);
    const std::vector<std::uint8_t> direct = window.read();
    window.fill();
    EXPECT_TRUE(layer.draw(data));
    const std::vector<std::uint8_t> layered = window.read();
    window.fill();
    const std::vector<std::uint8_t> background = window.read();
    ASSERT_EQ(glGetError(), GLenum(GL_NO_ERROR));

    int twos = 0;
    int differing = 0, changed = 0, maxDifference = 0, outsideChanged = 0;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const std::size_t i = (std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4;
        int d = 0;
        bool drawn = false;
        for (int c = 0; c < 3; ++c) {
          d = std::max(d, std::abs(int(direct[i + c]) - int(layered[i + c])));
          drawn |= direct[i + c] != background[i + c];
        }
        maxDifference = std::max(maxDifference, d);
        differing += d > 0;
        twos += d > 1;
        changed += drawn;
        if (!covered(layer.compositeRects(), x, y))
          outsideChanged +=
              layered[i] != background[i] || layered[i + 1] != background[i + 1] || layered[i + 2] != background[i + 2];
      }
    // The panel covers a good part of the window; only rounding tells the two apart.
    EXPECT_GT(changed, width * height / 10);
    // Each translucent primitive rounds to 8 bits once either way, in another order: 1/255
    // apart on some pixels, 2/255 where three translucent layers meet (measured: 12 to 15 %
    // of the drawn pixels by one step, one pixel in 90,000 by two).
    EXPECT_LE(maxDifference, 2);
    EXPECT_LE(twos, changed / 1000);
    EXPECT_LT(differing, changed / 4);
    EXPECT_EQ(outsideChanged, 0);

    // The next frame of the same UI comes from the cache and looks the same to the byte.
    EXPECT_FALSE(layer.draw(panelFrame("frame 16.67 ms (60 fps)", display, ImVec2(scale, scale), true)));
    EXPECT_EQ(window.read(), layered);
    // Another text redraws it, and the picture changes.
    window.fill();
    EXPECT_TRUE(layer.draw(panelFrame("frame 33.33 ms (30 fps)", display, ImVec2(scale, scale), true)));
    EXPECT_NE(window.read(), layered);
    // So does invalidate(), for a texture changed under the same name.
    layer.invalidate();
    window.fill();
    EXPECT_TRUE(layer.draw(panelFrame("frame 33.33 ms (30 fps)", display, ImVec2(scale, scale), true)));
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
  }

  std::unique_ptr<render::gl::HeadlessContext> m_context;
  std::unique_ptr<ImGuiContextScope> m_imgui;
};

TEST_F(UiLayerGl, LooksAsImGuiDrawingStraightIntoTheWindow) { expectSamePicture(1.0f); }

TEST_F(UiLayerGl, LooksAsImGuiDrawingStraightIntoTheWindowOnHiDpi) { expectSamePicture(2.0f); }

}  // namespace
}  // namespace shadelab::viewer
