#include <shadelab/render/gl/program.h>

#include <shadelab/core/embedded_files.h>
#include <shadelab/core/error.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

namespace shadelab::render::gl {

std::string shaderFileText(const std::string& path) {
  if (const char* dir = std::getenv("SHADELAB_SHADER_DIR"); dir && *dir) {
    std::ifstream in(std::string(dir) + "/" + path, std::ios::binary);
    if (!in) throw Error("shader file '" + std::string(dir) + "/" + path + "' not found (SHADELAB_SHADER_DIR)");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  const auto& files = embedded::files();
  auto it = files.find(path);
  if (it == files.end()) throw Error("shader file '" + path + "' is not embedded in this binary", ErrorKind::Internal);
  return std::string(it->second);
}

std::string annotateShaderLog(const std::string& log, const std::vector<std::string>& files) {
  // Mesa: "2:14(7): error: ..."; NVIDIA: "2(14) : error ...".
  static const std::regex location(R"((\d+)(?::(\d+)\((\d+)\)|\((\d+)\)))");
  std::string out;
  std::istringstream lines(log);
  std::string line;
  while (std::getline(lines, line)) {
    std::smatch m;
    if (std::regex_search(line, m, location) && m.position(0) == 0) {
      const std::size_t n = std::stoul(m[1].str());
      const std::string lineNo = m[2].matched ? m[2].str() : m[4].str();
      const std::string file = n >= 1 && n <= files.size() ? files[n - 1] : "<header>";
      const std::string column = m[3].matched ? "(" + m[3].str() + ")" : "";
      line = file + ":" + lineNo + column + m.suffix().str();
    }
    out += "  " + line + "\n";
  }
  return out;
}

namespace {

// The info log of a shader or a program, up to its terminating NUL: `getIv` and `getLog` are
// glGetShaderiv and glGetShaderInfoLog, or glGetProgramiv and glGetProgramInfoLog.
template <class GetIv, class GetLog>
std::string infoLog(GLuint object, GetIv getIv, GetLog getLog) {
  GLint len = 0;
  getIv(object, GL_INFO_LOG_LENGTH, &len);
  std::string log(std::size_t(len > 0 ? len : 1), '\0');
  getLog(object, GLsizei(log.size()), nullptr, log.data());
  return std::string(log.c_str());
}

GLuint compileStage(const std::string& programName, const StageSource& src, const std::vector<std::string>& defines) {
  std::string text = "#version 330 core\n";
  for (const std::string& d : defines) text += "#define " + d + "\n";
  text += "#define SL_INLINE\n#define SL_IN(Type) Type\n";
  for (std::size_t i = 0; i < src.files.size(); ++i) {
    text += "#line 1 " + std::to_string(i + 1) + "\n";
    text += shaderFileText(src.files[i]);
    text += "\n";
  }
  const GLuint shader = glCreateShader(src.stage);
  const char* p = text.c_str();
  glShaderSource(shader, 1, &p, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    const std::string log = infoLog(shader, glGetShaderiv, glGetShaderInfoLog);
    glDeleteShader(shader);
    throw Error("shader compile error in program '" + programName + "' (" + src.files.back() + "):\n" +
                    annotateShaderLog(log, src.files),
                ErrorKind::Internal);
  }
  return shader;
}

}  // namespace

Program::Program(const std::string& name, const std::string& vertexFile, const std::string& fragmentFile)
    : Program(name, {{GL_VERTEX_SHADER, {vertexFile}}, {GL_FRAGMENT_SHADER, {fragmentFile}}}, {}) {}

Program::Program(const std::string& name, const std::vector<StageSource>& stages,
                 const std::vector<std::string>& defines) {
  std::vector<GLuint> shaders;
  try {
    for (const StageSource& s : stages) shaders.push_back(compileStage(name, s, defines));
  } catch (...) {
    for (GLuint s : shaders) glDeleteShader(s);
    throw;
  }
  m_id = glCreateProgram();
  for (GLuint s : shaders) glAttachShader(m_id, s);
  glBindAttribLocation(m_id, 0, "a_position");
  glBindAttribLocation(m_id, 1, "a_normal");
  glBindAttribLocation(m_id, 2, "a_tangent");
  glBindAttribLocation(m_id, 3, "a_uv");
  glBindAttribLocation(m_id, 4, "a_uv1");
  glBindAttribLocation(m_id, 5, "a_color");
  glLinkProgram(m_id);
  for (GLuint s : shaders) {
    glDetachShader(m_id, s);
    glDeleteShader(s);
  }
  GLint ok = 0;
  glGetProgramiv(m_id, GL_LINK_STATUS, &ok);
  if (!ok) {
    const std::string log = infoLog(m_id, glGetProgramiv, glGetProgramInfoLog);
    glDeleteProgram(m_id);
    m_id = 0;
    throw Error("shader link error in program '" + name + "':\n" + log, ErrorKind::Internal);
  }
}

Program::~Program() {
  if (m_id) glDeleteProgram(m_id);
}

GLint Program::uniform(const std::string& name) {
  auto it = m_uniforms.find(name);
  if (it != m_uniforms.end()) return it->second;
  const GLint loc = glGetUniformLocation(m_id, name.c_str());
  m_uniforms.emplace(name, loc);
  return loc;
}

}  // namespace shadelab::render::gl
