// OpenGL status and error codes as messages print them: "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT
// (0x8CD6)", "GL_OUT_OF_MEMORY (0x0505)"; a code without a known name in hex alone.
#pragma once

#include <epoxy/gl.h>

#include <string>

namespace shadelab::render::gl {

std::string glCodeText(GLenum code);

}  // namespace shadelab::render::gl
