#include <shadelab/core/error.h>

#include <cstdio>
#include <cstdlib>

namespace shadelab {

ExitCode Error::exitCode() const {
  switch (m_kind) {
    case ErrorKind::Usage: return ExitCode::Usage;
    case ErrorKind::BadInput: return ExitCode::BadInput;
    case ErrorKind::NoOpenGL: return ExitCode::NoOpenGL;
    case ErrorKind::Internal: return ExitCode::Internal;
  }
  return ExitCode::Internal;
}

void assertionFailed(const char* condition, const char* message, const char* file, int line) {
  std::fprintf(stderr, "shadelab: internal error: %s (%s) at %s:%d\n", message, condition, file, line);
  std::abort();
}

}  // namespace shadelab
