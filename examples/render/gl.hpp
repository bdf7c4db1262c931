// The few OpenGL 3.3 core functions the renderers call, loaded at run time through the
// context's own loader (OSMesaGetProcAddress for prt-render, glfwGetProcAddress for prt-view).
// They live in a table (`gl.CreateShader(...)`) rather than as global gl* symbols so that they
// can never interpose on the symbols of libOSMesa or libGL.
#pragma once

#include <GL/glcorearb.h>

#include <string>

namespace prt_render {

#define PRT_GL_FUNCTIONS(X)                                                       \
  X(PFNGLGETSTRINGPROC, GetString, glGetString)                                   \
  X(PFNGLGETINTEGERVPROC, GetIntegerv, glGetIntegerv)                             \
  X(PFNGLGETERRORPROC, GetError, glGetError)                                      \
  X(PFNGLVIEWPORTPROC, Viewport, glViewport)                                      \
  X(PFNGLCLEARCOLORPROC, ClearColor, glClearColor)                                \
  X(PFNGLCLEARPROC, Clear, glClear)                                               \
  X(PFNGLENABLEPROC, Enable, glEnable)                                            \
  X(PFNGLDISABLEPROC, Disable, glDisable)                                         \
  X(PFNGLDEPTHFUNCPROC, DepthFunc, glDepthFunc)                                   \
  X(PFNGLDEPTHMASKPROC, DepthMask, glDepthMask)                                   \
  X(PFNGLFINISHPROC, Finish, glFinish)                                            \
  X(PFNGLPIXELSTOREIPROC, PixelStorei, glPixelStorei)                             \
  X(PFNGLREADPIXELSPROC, ReadPixels, glReadPixels)                                \
  X(PFNGLREADBUFFERPROC, ReadBuffer, glReadBuffer)                                \
  X(PFNGLDRAWARRAYSPROC, DrawArrays, glDrawArrays)                                \
  X(PFNGLCREATESHADERPROC, CreateShader, glCreateShader)                          \
  X(PFNGLSHADERSOURCEPROC, ShaderSource, glShaderSource)                          \
  X(PFNGLCOMPILESHADERPROC, CompileShader, glCompileShader)                       \
  X(PFNGLGETSHADERIVPROC, GetShaderiv, glGetShaderiv)                             \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog, glGetShaderInfoLog)              \
  X(PFNGLDELETESHADERPROC, DeleteShader, glDeleteShader)                          \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram, glCreateProgram)                       \
  X(PFNGLATTACHSHADERPROC, AttachShader, glAttachShader)                          \
  X(PFNGLLINKPROGRAMPROC, LinkProgram, glLinkProgram)                             \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv, glGetProgramiv)                          \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog, glGetProgramInfoLog)           \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram, glDeleteProgram)                       \
  X(PFNGLUSEPROGRAMPROC, UseProgram, glUseProgram)                                \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation, glGetUniformLocation)        \
  X(PFNGLUNIFORM1IPROC, Uniform1i, glUniform1i)                                   \
  X(PFNGLUNIFORM1FPROC, Uniform1f, glUniform1f)                                   \
  X(PFNGLUNIFORM3FPROC, Uniform3f, glUniform3f)                                   \
  X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv, glUniformMatrix3fv)              \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv, glUniformMatrix4fv)              \
  X(PFNGLGENBUFFERSPROC, GenBuffers, glGenBuffers)                                \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers, glDeleteBuffers)                       \
  X(PFNGLBINDBUFFERPROC, BindBuffer, glBindBuffer)                                \
  X(PFNGLBUFFERDATAPROC, BufferData, glBufferData)                                \
  X(PFNGLBUFFERSUBDATAPROC, BufferSubData, glBufferSubData)                       \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays, glGenVertexArrays)                 \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays, glDeleteVertexArrays)        \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray, glBindVertexArray)                 \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray, glEnableVertexAttribArray) \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer, glVertexAttribPointer)     \
  X(PFNGLVERTEXATTRIBIPOINTERPROC, VertexAttribIPointer, glVertexAttribIPointer)  \
  X(PFNGLGENTEXTURESPROC, GenTextures, glGenTextures)                             \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures, glDeleteTextures)                    \
  X(PFNGLBINDTEXTUREPROC, BindTexture, glBindTexture)                             \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture, glActiveTexture)                       \
  X(PFNGLTEXBUFFERPROC, TexBuffer, glTexBuffer)                                   \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers, glGenFramebuffers)                 \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers, glDeleteFramebuffers)        \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer, glBindFramebuffer)                 \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer, glFramebufferRenderbuffer) \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus, glCheckFramebufferStatus) \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers, glGenRenderbuffers)              \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers, glDeleteRenderbuffers)     \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer, glBindRenderbuffer)              \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample, glRenderbufferStorageMultisample) \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer, glBlitFramebuffer)

struct GL {
#define PRT_GL_MEMBER(type, member, name) type member = nullptr;
  PRT_GL_FUNCTIONS(PRT_GL_MEMBER)
#undef PRT_GL_MEMBER
};

// The table; filled by load_gl.
extern GL gl;

using GLProc = void (*)();
using GLGetProc = GLProc (*)(const char* name);

// Loads every function of the table through get_proc; throws std::runtime_error naming the first
// one missing. Call with the context current.
void load_gl(GLGetProc get_proc);

// Throws std::runtime_error("<what>: GL error 0x...") when glGetError reports one.
void check_gl(const std::string& what);

}  // namespace prt_render
