// The viewer's overlays, drawn into the linear scene buffer after the scene: the wireframe,
// face and vertex normals as lines, and the lights as gizmos. One small line program
// (shaders/viewer/lines.*); the line buffers of each mesh are built on first use and kept
// while the mesh lives.
#pragma once

#include <shadelab/scene/prepared_scene.h>

#include <epoxy/gl.h>

#include <glm/vec3.hpp>

#include <map>
#include <memory>
#include <vector>

namespace shadelab::render::gl {
class Program;
}

namespace shadelab::viewer {

struct OverlaySettings {
  bool wireframe = false;
  bool faceNormals = false;
  bool vertexNormals = false;
  bool lightGizmos = false;   // on in the panel's Overlays
  float normalLength = 0.1f;  // times the scene's radius
  glm::vec3 wireColor{0.02f, 0.02f, 0.02f};
  glm::vec3 faceNormalColor{1.0f, 0.8f, 0.0f};
  glm::vec3 vertexNormalColor{0.0f, 0.6f, 1.0f};
};

// A line segment list in world space with a colour per vertex, as the gizmos are drawn.
struct ColoredLines {
  std::vector<glm::vec3> points;  // two per segment
  std::vector<glm::vec3> colors;  // one per point
  void add(glm::vec3 a, glm::vec3 b, glm::vec3 color);
};

// The gizmo of every light except ambient ones, sized by the scene's radius: point lights an
// octahedron around the position; spot lights the octahedron and their outer (and inner)
// cone as four lines and a circle at `radius` along the axis; directional lights an arrow
// along the direction that ends at `center`. Colours are the light's colour scaled so that
// its largest component is 1 (any intensity stays visible).
ColoredLines lightGizmos(const std::vector<scene::Light>& lights, glm::vec3 center, float radius);

class OverlayRenderer {
 public:
  OverlayRenderer();  // compiles the line program; throws Error on a shader failure
  ~OverlayRenderer();
  OverlayRenderer(const OverlayRenderer&) = delete;
  OverlayRenderer& operator=(const OverlayRenderer&) = delete;

  // Draws into the bound framebuffer and the current viewport with the scene's matrices;
  // `sceneCenter` and `sceneRadius` size the normals and gizmos; the colours are multiplied
  // by `colorScale` (the exposure, where it is not applied afterwards). Leaves depth test on,
  // polygon mode filled, no blending.
  void draw(const scene::PreparedScene& scene, const OverlaySettings& settings, glm::vec3 sceneCenter,
            float sceneRadius, float colorScale = 1.0f);
  // Writes the scene's depth (no colour) into the bound framebuffer and the current
  // viewport, for overlays over a frame the CPU backend drew: the same transform and depth
  // test as the GL renderer, so the wireframe and normals are hidden where it hides them.
  void drawDepth(const scene::PreparedScene& scene);
  // Drops the buffers of meshes that no prepared scene references any more.
  void releaseUnusedMeshes();

 private:
  struct MeshLines {
    std::shared_ptr<const geometry::Mesh> mesh;  // keeps the key alive
    GLuint wireVao = 0, wireBuffers[2] = {0, 0};
    GLsizei wireIndexCount = 0;
    GLuint faceVao = 0, faceBuffer = 0;  // 2 vertices per triangle
    GLsizei faceVertexCount = 0;
    GLuint vertexVao = 0, vertexBuffer = 0;  // 2 vertices per mesh vertex
    GLsizei vertexVertexCount = 0;
  };
  MeshLines& lines(const std::shared_ptr<const geometry::Mesh>& mesh);
  void buildNormalLines(MeshLines& m, bool face);
  void destroy(MeshLines& m);
  void setConstantAttributes(glm::vec3 color, float offset);

  std::unique_ptr<render::gl::Program> m_program;
  GLint m_offsetLocation = -1;
  GLint m_colorLocation = -1;
  std::map<const geometry::Mesh*, MeshLines> m_meshes;
  GLuint m_gizmoVao = 0, m_gizmoBuffer = 0;
};

}  // namespace shadelab::viewer
