// Errors: input errors throw shadelab::Error (caught once, in the command, and turned into
// a message and an exit code); programmer errors trip SHADELAB_ASSERT.
#pragma once

#include <stdexcept>
#include <string>

namespace shadelab {

// Exit codes of the `shadelab` command, documented in the README.
enum class ExitCode : int {
  Ok = 0,
  Internal = 1,       // a bug in shadelab (an assertion, an unexpected exception)
  Usage = 2,          // bad command line
  BadInput = 3,       // a scene or model file that cannot be used
  NoOpenGL = 4,       // no OpenGL context could be created
  Interrupted = 130,  // stopped by SIGINT (128 + 2, the shell's convention); work done is kept
};

enum class ErrorKind { Usage, BadInput, NoOpenGL, Internal };

class Error : public std::runtime_error {
 public:
  explicit Error(std::string message, ErrorKind kind = ErrorKind::BadInput)
      : std::runtime_error(std::move(message)), m_kind(kind) {}
  // An error about one value of a scene file: `jsonPath` is its path ("objects[2].mesh.radius",
  // "(root)"), which the message also names; the public API hands it on (docs/api.md).
  Error(std::string message, ErrorKind kind, std::string jsonPath)
      : std::runtime_error(std::move(message)), m_kind(kind), m_jsonPath(std::move(jsonPath)) {}
  ErrorKind kind() const { return m_kind; }
  ExitCode exitCode() const;
  // Empty when the error is not about one value of a scene (a syntax error names line:column).
  const std::string& jsonPath() const { return m_jsonPath; }

 private:
  ErrorKind m_kind;
  std::string m_jsonPath;
};

[[noreturn]] void assertionFailed(const char* condition, const char* message, const char* file, int line);

}  // namespace shadelab

// Always-on precondition check; the message names the function first, e.g.
// SHADELAB_ASSERT(n % 3 == 0, "geometry::flatNormals(): index count not divisible by 3").
#define SHADELAB_ASSERT(condition, message)                                                 \
  do {                                                                                      \
    if (!(condition)) ::shadelab::assertionFailed(#condition, message, __FILE__, __LINE__); \
  } while (false)
