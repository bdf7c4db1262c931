#include "gl.hpp"

#include <cstdio>
#include <stdexcept>

namespace prt_render {

GL gl;

void load_gl(GLGetProc get_proc) {
#define PRT_GL_LOAD(type, member, name)                                              \
  gl.member = reinterpret_cast<type>(get_proc(#name));                               \
  if (!gl.member) throw std::runtime_error("OpenGL function " #name " is not available");
  PRT_GL_FUNCTIONS(PRT_GL_LOAD)
#undef PRT_GL_LOAD
}

void check_gl(const std::string& what) {
  const GLenum e = gl.GetError();
  if (e == GL_NO_ERROR) return;
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", unsigned(e));
  throw std::runtime_error(what + ": OpenGL error " + code);
}

}  // namespace prt_render

// Under LeakSanitizer (cmake -DPRT_SANITIZE=ON): the OpenGL drivers (Mesa's OSMesa, GLX, LLVM)
// and GLFW keep allocations for the life of the process; they are not prt's leaks.
extern "C" __attribute__((visibility("default"), used)) const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\nleak:libgallium\nleak:libLLVM\nleak:libGLX_mesa.so\nleak:libglfw.so\n"
         "leak:libX11.so\nleak:libEGL_mesa.so\nleak:swrast_dri.so\nleak:libdrm\n";
}
