#include <shadelab/viewer/ui_layer.h>

#include <shadelab/core/error.h>
#include <shadelab/render/gl/gl_status.h>
#include <shadelab/render/gl/program.h>

#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace shadelab::viewer {

namespace {

void appendBytes(std::vector<std::uint8_t>& out, const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  out.insert(out.end(), p, p + size);
}

template <typename T>
void append(std::vector<std::uint8_t>& out, const T& value) {
  appendBytes(out, &value, sizeof(T));
}

}  // namespace

UiCoverage::UiCoverage(int framebufferWidth, int framebufferHeight)
    : m_width(std::max(framebufferWidth, 0)),
      m_height(std::max(framebufferHeight, 0)),
      m_columns((m_width + kTile - 1) / kTile),
      m_rows((m_height + kTile - 1) / kTile),
      m_covered(std::size_t(m_columns) * std::size_t(m_rows), 0) {}

void UiCoverage::add(float x0, float y0, float x1, float y1) {
  // Pixels whose centres lie in the box: from floor(x0) to ceil(x1) is a superset.
  const int px0 = std::max(int(std::floor(x0)), 0), py0 = std::max(int(std::floor(y0)), 0);
  const int px1 = std::min(int(std::ceil(x1)), m_width), py1 = std::min(int(std::ceil(y1)), m_height);
  if (px0 >= px1 || py0 >= py1) return;
  for (int r = py0 / kTile; r <= (py1 - 1) / kTile; ++r)
    std::fill_n(m_covered.begin() + std::ptrdiff_t(r) * m_columns + px0 / kTile, (px1 - 1) / kTile - px0 / kTile + 1,
                std::uint8_t(1));
}

std::vector<ViewRect> UiCoverage::rects() const {
  // Runs of covered tiles per row, as [first, end) columns; a run that the row above had too
  // extends that rectangle downward.
  struct Open {
    int first, end, topRow, rows;
  };
  std::vector<Open> open, next, closed;
  for (int r = 0; r <= m_rows; ++r) {
    next.clear();
    for (int c = 0; r < m_rows && c < m_columns;) {
      if (!m_covered[std::size_t(r) * std::size_t(m_columns) + std::size_t(c)]) {
        ++c;
        continue;
      }
      const int first = c;
      while (c < m_columns && m_covered[std::size_t(r) * std::size_t(m_columns) + std::size_t(c)]) ++c;
      const auto above =
          std::find_if(open.begin(), open.end(), [&](const Open& o) { return o.first == first && o.end == c; });
      if (above != open.end()) {
        next.push_back({first, c, above->topRow, above->rows + 1});
        above->rows = 0;  // taken
      } else {
        next.push_back({first, c, r, 1});
      }
    }
    for (const Open& o : open)
      if (o.rows > 0) closed.push_back(o);
    open.swap(next);
  }
  std::vector<ViewRect> out;
  for (const Open& o : closed) {
    const int x0 = o.first * kTile, x1 = std::min(o.end * kTile, m_width);
    const int top = o.topRow * kTile, bottom = std::min((o.topRow + o.rows) * kTile, m_height);
    out.push_back({x0, m_height - bottom, x1 - x0, bottom - top});
  }
  return out;
}

UiCoverage coverageOf(const ImDrawData& data) {
  const ImVec2 offset = data.DisplayPos, scale = data.FramebufferScale;
  UiCoverage coverage(int(data.DisplaySize.x * scale.x), int(data.DisplaySize.y * scale.y));
  for (int l = 0; l < data.CmdListsCount; ++l) {
    const ImDrawList& list = *data.CmdLists[l];
    for (const ImDrawCmd& cmd : list.CmdBuffer) {
      if (cmd.UserCallback || cmd.ElemCount == 0) continue;
      const float cx0 = (cmd.ClipRect.x - offset.x) * scale.x, cy0 = (cmd.ClipRect.y - offset.y) * scale.y;
      const float cx1 = (cmd.ClipRect.z - offset.x) * scale.x, cy1 = (cmd.ClipRect.w - offset.y) * scale.y;
      for (unsigned int i = 0; i + 2 < cmd.ElemCount; i += 3) {
        float x0 = cx1, y0 = cy1, x1 = cx0, y1 = cy0;
        for (unsigned int k = 0; k < 3; ++k) {
          const ImDrawVert& v = list.VtxBuffer[int(cmd.VtxOffset + list.IdxBuffer[int(cmd.IdxOffset + i + k)])];
          const float x = (v.pos.x - offset.x) * scale.x, y = (v.pos.y - offset.y) * scale.y;
          x0 = std::min(x0, x);
          y0 = std::min(y0, y);
          x1 = std::max(x1, x);
          y1 = std::max(y1, y);
        }
        coverage.add(std::max(x0, cx0), std::max(y0, cy0), std::min(x1, cx1), std::min(y1, cy1));
      }
    }
  }
  return coverage;
}

bool DrawDataSnapshot::changed(const ImDrawData& data) {
  std::vector<std::uint8_t>& s = m_scratch;
  s.clear();
  append(s, data.DisplayPos);
  append(s, data.DisplaySize);
  append(s, data.FramebufferScale);
  append(s, data.CmdListsCount);
  for (int l = 0; l < data.CmdListsCount; ++l) {
    const ImDrawList& list = *data.CmdLists[l];
    append(s, list.CmdBuffer.Size);
    for (const ImDrawCmd& cmd : list.CmdBuffer) {
      // Field by field: ImDrawCmd has padding, whose bytes are not the command's.
      append(s, cmd.ClipRect);
      append(s, cmd.TextureId);
      append(s, cmd.VtxOffset);
      append(s, cmd.IdxOffset);
      append(s, cmd.ElemCount);
      append(s, cmd.UserCallback);
      append(s, cmd.UserCallbackData);
    }
    append(s, list.VtxBuffer.Size);
    appendBytes(s, list.VtxBuffer.Data, std::size_t(list.VtxBuffer.Size) * sizeof(ImDrawVert));
    append(s, list.IdxBuffer.Size);
    appendBytes(s, list.IdxBuffer.Data, std::size_t(list.IdxBuffer.Size) * sizeof(ImDrawIdx));
  }
  if (s == m_last) return false;
  m_last.swap(s);
  return true;
}

UiLayer::UiLayer() {
  m_composite =
      std::make_unique<render::gl::Program>("viewer ui layer", "viewer/ui_layer.vert", "viewer/ui_layer.frag");
  glGenVertexArrays(1, &m_vao);
  glGenBuffers(1, &m_vbo);
  glBindVertexArray(m_vao);
  glBindBuffer(GL_ARRAY_BUFFER, m_vbo);
  glEnableVertexAttribArray(0);  // a_position (render/gl/program.cpp binds it to 0)
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

UiLayer::~UiLayer() {
  glDeleteFramebuffers(1, &m_fbo);
  glDeleteTextures(1, &m_texture);
  glDeleteBuffers(1, &m_vbo);
  glDeleteVertexArrays(1, &m_vao);
}

void UiLayer::ensureTarget(int width, int height) {
  if (width == m_width && height == m_height) return;
  glDeleteFramebuffers(1, &m_fbo);
  glDeleteTextures(1, &m_texture);
  glGenTextures(1, &m_texture);
  glBindTexture(GL_TEXTURE_2D, m_texture);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, 0);
  GLint drawFbo = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &drawFbo);
  glGenFramebuffers(1, &m_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m_fbo);
  glFramebufferTexture2D(GL_DRAW_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, m_texture, 0);
  const GLenum status = glCheckFramebufferStatus(GL_DRAW_FRAMEBUFFER);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(drawFbo));
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw Error("viewer: the UI layer's framebuffer " + std::to_string(width) + "x" + std::to_string(height) +
                    " is incomplete (status " + render::gl::glCodeText(status) + ")",
                ErrorKind::Internal);
  m_width = width;
  m_height = height;
  m_snapshot.clear();
}

void UiLayer::drawDirect(ImDrawData& data) {
  ImGui_ImplOpenGL3_RenderDrawData(&data);
  m_snapshot.clear();  // the layer no longer holds the last frame
}

bool UiLayer::draw(ImDrawData& data) {
  // The framebuffer size as ImGui's OpenGL backend computes its viewport.
  const int width = int(data.DisplaySize.x * data.FramebufferScale.x);
  const int height = int(data.DisplaySize.y * data.FramebufferScale.y);
  if (width <= 0 || height <= 0) return false;
  ensureTarget(width, height);
  const bool redraw = m_snapshot.changed(data);
  if (redraw) {
    m_rects = coverageOf(data).rects();
    GLint drawFbo = 0;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &drawFbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m_fbo);
    // Only the texels the composite reads are cleared: those of the covered rectangles.
    glEnable(GL_SCISSOR_TEST);
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    for (const ViewRect& r : m_rects) {
      glScissor(r.x, r.y, r.width, r.height);
      glClear(GL_COLOR_BUFFER_BIT);
    }
    glDisable(GL_SCISSOR_TEST);
    ImGui_ImplOpenGL3_RenderDrawData(&data);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(drawFbo));
    std::vector<float> corners;
    corners.reserve(m_rects.size() * 12);
    for (const ViewRect& r : m_rects) {
      const float x0 = float(r.x), y0 = float(r.y), x1 = float(r.x + r.width), y1 = float(r.y + r.height);
      corners.insert(corners.end(), {x0, y0, x1, y0, x1, y1, x0, y0, x1, y1, x0, y1});
    }
    glBindBuffer(GL_ARRAY_BUFFER, m_vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(corners.size() * sizeof(float)), corners.data(), GL_STATIC_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
  }
  if (m_rects.empty()) return redraw;

  glViewport(0, 0, width, height);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  m_composite->use();
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, m_texture);
  glUniform1i(m_composite->uniform("u_layer"), 0);
  glUniform2f(m_composite->uniform("u_framebufferSize"), float(width), float(height));
  glBindVertexArray(m_vao);
  glDrawArrays(GL_TRIANGLES, 0, GLsizei(m_rects.size() * 6));
  glBindVertexArray(0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glUseProgram(0);
  glDisable(GL_BLEND);
  return redraw;
}

}  // namespace shadelab::viewer
