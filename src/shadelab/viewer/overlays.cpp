#include <shadelab/viewer/overlays.h>

#include <shadelab/render/gl/program.h>
#include <shadelab/shading/shading.h>

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>

namespace shadelab::viewer {

namespace {

constexpr int kCircleSegments = 24;

// A unit vector perpendicular to the unit vector `d` (Hughes and Moller 1999, "Building an
// orthonormal basis from a unit vector": cross with the axis d is least aligned with).
glm::vec3 perpendicular(glm::vec3 d) {
  const glm::vec3 axis = std::abs(d.x) < 0.57f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  return glm::normalize(glm::cross(d, axis));
}

glm::vec3 displayColor(glm::vec3 c) {
  const float m = std::max({c.x, c.y, c.z});
  return m > 0.0f ? c / m : glm::vec3(1.0f);
}

void addOctahedron(ColoredLines& out, glm::vec3 p, float s, glm::vec3 color) {
  const glm::vec3 axes[3] = {{s, 0, 0}, {0, s, 0}, {0, 0, s}};
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j)
      for (float a : {-1.0f, 1.0f})
        for (float b : {-1.0f, 1.0f}) out.add(p + a * axes[i], p + b * axes[j], color);
}

void addCone(ColoredLines& out, glm::vec3 apex, glm::vec3 dir, float length, float halfAngleDegrees, glm::vec3 color,
             bool withRays) {
  const float r = length * std::tan(glm::radians(std::clamp(halfAngleDegrees, 0.0f, 89.0f)));
  const glm::vec3 u = perpendicular(dir);
  const glm::vec3 v = glm::cross(dir, u);
  const glm::vec3 c = apex + length * dir;
  auto at = [&](int i) {
    const float a = 6.28318530718f * float(i) / float(kCircleSegments);
    return c + r * (std::cos(a) * u + std::sin(a) * v);
  };
  for (int i = 0; i < kCircleSegments; ++i) out.add(at(i), at(i + 1), color);
  if (withRays)
    for (int i = 0; i < kCircleSegments; i += kCircleSegments / 4) out.add(apex, at(i), color);
}

}  // namespace

void ColoredLines::add(glm::vec3 a, glm::vec3 b, glm::vec3 color) {
  points.push_back(a);
  points.push_back(b);
  colors.push_back(color);
  colors.push_back(color);
}

ColoredLines lightGizmos(const std::vector<scene::Light>& lights, glm::vec3 center, float radius) {
  ColoredLines out;
  const float s = 0.06f * radius;
  for (const scene::Light& l : lights) {
    const glm::vec3 color = displayColor(l.color);
    const float len = glm::length(l.direction);
    const glm::vec3 dir = len > 0.0f ? l.direction / len : glm::vec3(0.0f, -1.0f, 0.0f);
    if (l.type == shading::LIGHT_POINT) {
      addOctahedron(out, l.position, s, color);
    } else if (l.type == shading::LIGHT_SPOT) {
      addOctahedron(out, l.position, s, color);
      addCone(out, l.position, dir, 0.5f * radius, l.outerCone, color, true);
      addCone(out, l.position, dir, 0.5f * radius, l.innerCone, 0.5f * color, false);
    } else if (l.type == shading::LIGHT_DIRECTIONAL) {
      // The arrow points where the light travels and ends just outside the scene's sphere.
      const glm::vec3 tip = center - 1.1f * radius * dir;
      const glm::vec3 tail = tip - 0.5f * radius * dir;
      out.add(tail, tip, color);
      const glm::vec3 u = perpendicular(dir);
      const glm::vec3 v = glm::cross(dir, u);
      for (glm::vec3 side : {u, -u, v, -v}) out.add(tip, tip - 2.0f * s * dir + s * side, color);
    }
  }
  return out;
}

OverlayRenderer::OverlayRenderer() {
  m_program = std::make_unique<render::gl::Program>("viewer lines", "viewer/lines.vert", "viewer/lines.frag");
  m_offsetLocation = glGetAttribLocation(m_program->id(), "a_offset");
  m_colorLocation = glGetAttribLocation(m_program->id(), "a_color");
  glGenVertexArrays(1, &m_gizmoVao);
  glGenBuffers(1, &m_gizmoBuffer);
}

OverlayRenderer::~OverlayRenderer() {
  for (auto& [key, m] : m_meshes) destroy(m);
  glDeleteVertexArrays(1, &m_gizmoVao);
  glDeleteBuffers(1, &m_gizmoBuffer);
}

void OverlayRenderer::destroy(MeshLines& m) {
  glDeleteVertexArrays(1, &m.wireVao);
  glDeleteBuffers(2, m.wireBuffers);
  glDeleteVertexArrays(1, &m.faceVao);
  glDeleteBuffers(1, &m.faceBuffer);
  glDeleteVertexArrays(1, &m.vertexVao);
  glDeleteBuffers(1, &m.vertexBuffer);
}

void OverlayRenderer::releaseUnusedMeshes() {
  for (auto it = m_meshes.begin(); it != m_meshes.end();) {
    if (it->second.mesh.use_count() == 1) {
      destroy(it->second);
      it = m_meshes.erase(it);
    } else {
      ++it;
    }
  }
}

OverlayRenderer::MeshLines& OverlayRenderer::lines(const std::shared_ptr<const geometry::Mesh>& mesh) {
  auto it = m_meshes.find(mesh.get());
  if (it != m_meshes.end()) return it->second;
  MeshLines m;
  m.mesh = mesh;
  // The wireframe reuses the triangles themselves, drawn with glPolygonMode(GL_LINE).
  glGenVertexArrays(1, &m.wireVao);
  glGenBuffers(2, m.wireBuffers);
  glBindVertexArray(m.wireVao);
  glBindBuffer(GL_ARRAY_BUFFER, m.wireBuffers[0]);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(mesh->positions.size() * sizeof(glm::vec3)), mesh->positions.data(),
               GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.wireBuffers[1]);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(mesh->indices.size() * sizeof(std::uint32_t)), mesh->indices.data(),
               GL_STATIC_DRAW);
  m.wireIndexCount = GLsizei(mesh->indices.size());
  glBindVertexArray(0);
  return m_meshes.emplace(mesh.get(), std::move(m)).first->second;
}

void OverlayRenderer::buildNormalLines(MeshLines& m, bool face) {
  // Interleaved position, normal, offset: both ends of a line share the first two.
  const geometry::Mesh& mesh = *m.mesh;
  std::vector<float> data;
  auto emit = [&](glm::vec3 p, glm::vec3 n) {
    for (float offset : {0.0f, 1.0f}) data.insert(data.end(), {p.x, p.y, p.z, n.x, n.y, n.z, offset});
  };
  if (face) {
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const glm::vec3 a = mesh.positions[mesh.indices[t]];
      const glm::vec3 b = mesh.positions[mesh.indices[t + 1]];
      const glm::vec3 c = mesh.positions[mesh.indices[t + 2]];
      const glm::vec3 n = glm::cross(b - a, c - a);  // thesis eq. 4-4; zero-area faces get no line
      if (glm::dot(n, n) > 0.0f) emit((a + b + c) * (1.0f / 3.0f), glm::normalize(n));
    }
  } else {
    for (std::size_t i = 0; i < mesh.normals.size(); ++i) emit(mesh.positions[i], mesh.normals[i]);
  }
  GLuint& vao = face ? m.faceVao : m.vertexVao;
  GLuint& buffer = face ? m.faceBuffer : m.vertexBuffer;
  (face ? m.faceVertexCount : m.vertexVertexCount) = GLsizei(data.size() / 7);
  glGenVertexArrays(1, &vao);
  glGenBuffers(1, &buffer);
  glBindVertexArray(vao);
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
  const GLsizei stride = 7 * sizeof(float);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(GLuint(m_offsetLocation));
  glVertexAttribPointer(GLuint(m_offsetLocation), 1, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(6 * sizeof(float)));
  glBindVertexArray(0);
}

void OverlayRenderer::setConstantAttributes(glm::vec3 color, float offset) {
  // Attributes without an array read these current values (context state in GL 3.3).
  glVertexAttrib3f(GLuint(m_colorLocation), color.x, color.y, color.z);
  glVertexAttrib1f(GLuint(m_offsetLocation), offset);
}

void OverlayRenderer::drawDepth(const scene::PreparedScene& scene) {
  render::gl::Program& p = *m_program;
  p.use();
  glUniformMatrix4fv(p.uniform("u_clipFromWorld"), 1, GL_FALSE, glm::value_ptr(scene.clipFromWorld));
  glUniform1f(p.uniform("u_normalLength"), 0.0f);
  glDisable(GL_BLEND);
  if (scene.render.cull == scene::CullMode::Back) {
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  setConstantAttributes(glm::vec3(0.0f), 0.0f);
  for (const scene::DrawItem& item : scene.items) {
    if (item.material.opacity < 1.0f) continue;  // blended items write no depth
    MeshLines& m = lines(item.mesh);
    glUniformMatrix4fv(p.uniform("u_worldFromObject"), 1, GL_FALSE, glm::value_ptr(item.worldFromObject));
    glUniformMatrix3fv(p.uniform("u_normalFromObject"), 1, GL_FALSE, glm::value_ptr(item.normalFromObject));
    glBindVertexArray(m.wireVao);
    glDrawElements(GL_TRIANGLES, m.wireIndexCount, GL_UNSIGNED_INT, nullptr);
  }
  glBindVertexArray(0);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDisable(GL_CULL_FACE);
}

void OverlayRenderer::draw(const scene::PreparedScene& scene, const OverlaySettings& s, glm::vec3 sceneCenter,
                           float sceneRadius, float colorScale) {
  render::gl::Program& p = *m_program;
  p.use();
  glUniform1f(p.uniform("u_colorScale"), colorScale);
  glUniformMatrix4fv(p.uniform("u_clipFromWorld"), 1, GL_FALSE, glm::value_ptr(scene.clipFromWorld));
  glUniform1f(p.uniform("u_normalLength"), s.normalLength * sceneRadius);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_FALSE);

  if (s.wireframe || s.faceNormals || s.vertexNormals) {
    for (const scene::DrawItem& item : scene.items) {
      MeshLines& m = lines(item.mesh);
      glUniformMatrix4fv(p.uniform("u_worldFromObject"), 1, GL_FALSE, glm::value_ptr(item.worldFromObject));
      glUniformMatrix3fv(p.uniform("u_normalFromObject"), 1, GL_FALSE, glm::value_ptr(item.normalFromObject));
      if (s.wireframe) {
        // Pulled toward the eye so the edges win the depth test against their own faces.
        glEnable(GL_POLYGON_OFFSET_LINE);
        glPolygonOffset(-1.0f, -1.0f);
        glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
        setConstantAttributes(s.wireColor, 0.0f);
        glBindVertexArray(m.wireVao);
        glDrawElements(GL_TRIANGLES, m.wireIndexCount, GL_UNSIGNED_INT, nullptr);
        glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
        glDisable(GL_POLYGON_OFFSET_LINE);
      }
      for (bool face : {true, false}) {
        if (face ? !s.faceNormals : !s.vertexNormals) continue;
        if ((face ? m.faceVao : m.vertexVao) == 0) buildNormalLines(m, face);
        const glm::vec3 c = face ? s.faceNormalColor : s.vertexNormalColor;
        glVertexAttrib3f(GLuint(m_colorLocation), c.x, c.y, c.z);
        glBindVertexArray(face ? m.faceVao : m.vertexVao);
        glDrawArrays(GL_LINES, 0, face ? m.faceVertexCount : m.vertexVertexCount);
      }
    }
  }

  if (s.lightGizmos) {
    const ColoredLines g = lightGizmos(scene.lights, sceneCenter, sceneRadius);
    if (!g.points.empty()) {
      std::vector<float> data;
      data.reserve(g.points.size() * 6);
      for (std::size_t i = 0; i < g.points.size(); ++i)
        data.insert(data.end(),
                    {g.points[i].x, g.points[i].y, g.points[i].z, g.colors[i].x, g.colors[i].y, g.colors[i].z});
      const glm::mat4 identity(1.0f);
      const glm::mat3 identity3(1.0f);
      glUniformMatrix4fv(p.uniform("u_worldFromObject"), 1, GL_FALSE, glm::value_ptr(identity));
      glUniformMatrix3fv(p.uniform("u_normalFromObject"), 1, GL_FALSE, glm::value_ptr(identity3));
      glVertexAttrib1f(GLuint(m_offsetLocation), 0.0f);
      glBindVertexArray(m_gizmoVao);
      glBindBuffer(GL_ARRAY_BUFFER, m_gizmoBuffer);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(float)), data.data(), GL_STREAM_DRAW);
      const GLsizei stride = 6 * sizeof(float);
      glEnableVertexAttribArray(0);
      glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
      glEnableVertexAttribArray(GLuint(m_colorLocation));
      glVertexAttribPointer(GLuint(m_colorLocation), 3, GL_FLOAT, GL_FALSE, stride,
                            reinterpret_cast<const void*>(3 * sizeof(float)));
      // Gizmos stay visible behind objects: a light inside or behind the geometry is still found.
      glDisable(GL_DEPTH_TEST);
      glDrawArrays(GL_LINES, 0, GLsizei(g.points.size()));
      glEnable(GL_DEPTH_TEST);
    }
  }
  glBindVertexArray(0);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
}

}  // namespace shadelab::viewer
