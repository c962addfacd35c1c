// GLSL programs composed from shader files: "#version 330 core" + defines + shared files
// (e.g. shading/brdf.glsl) + the stage file, each preceded by a #line directive so that a
// compile error names the file and line. Sources come from the binary (embedded at build
// time) or, when SHADELAB_SHADER_DIR is set (the viewer's dev mode), from that folder.
#pragma once

#include <epoxy/gl.h>

#include <string>
#include <unordered_map>
#include <vector>

namespace shadelab::render::gl {

struct StageSource {
  GLenum stage;                    // GL_VERTEX_SHADER, GL_GEOMETRY_SHADER, GL_FRAGMENT_SHADER
  std::vector<std::string> files;  // relative to shaders/, spliced in order
};

// Reads one shader file (embedded, or from SHADELAB_SHADER_DIR). Throws Error.
std::string shaderFileText(const std::string& relativePath);

class Program {
 public:
  // Throws Error with the file name, line and the driver's log on a compile or link error.
  Program(const std::string& name, const std::vector<StageSource>& stages, const std::vector<std::string>& defines);
  // A program of one vertex and one fragment file, without defines.
  Program(const std::string& name, const std::string& vertexFile, const std::string& fragmentFile);
  ~Program();
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;

  GLuint id() const { return m_id; }
  void use() const { glUseProgram(m_id); }
  // Cached; -1 for uniforms the compiler removed (setting them is then a no-op in GL).
  GLint uniform(const std::string& name);

 private:
  GLuint m_id = 0;
  std::unordered_map<std::string, GLint> m_uniforms;
};

// Rewrites "<n>:<line>(<col>)" / "<n>(<line>)" locations in a driver log into
// "<file>:<line>" using the list of spliced files (source string n = files[n - 1]).
std::string annotateShaderLog(const std::string& log, const std::vector<std::string>& files);

}  // namespace shadelab::render::gl
