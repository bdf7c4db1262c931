// The few OpenGL 3.3 core functions the renderers call, loaded at run time through the
// context's own loader (OSMesaGetProcAddress for prt-render, glfwGetProcAddress for prt-view).
// They live in a table (`gl.CreateShader(...)`) rather than as global gl* symbols so that they
// can never interpose on the symbols of libOSMesa or libGL.
#pragma once

#include <GL/glcorearb.h>

#include <string>

namespace prt_render {

// OpenGL 1.0/1.1 entry points: their glcorearb.h typedefs are skipped when GL/gl.h (which
// GL/osmesa.h includes) came first, so they are declared here under their own names.
typedef const GLubyte*(APIENTRYP PRT_PFNGLGETSTRINGPROC)(GLenum name);
typedef void(APIENTRYP PRT_PFNGLGETINTEGERVPROC)(GLenum pname, GLint* data);
typedef GLenum(APIENTRYP PRT_PFNGLGETERRORPROC)(void);
typedef void(APIENTRYP PRT_PFNGLVIEWPORTPROC)(GLint x, GLint y, GLsizei width, GLsizei height);
typedef void(APIENTRYP PRT_PFNGLCLEARCOLORPROC)(GLfloat r, GLfloat g, GLfloat b, GLfloat a);
typedef void(APIENTRYP PRT_PFNGLCLEARPROC)(GLbitfield mask);
typedef void(APIENTRYP PRT_PFNGLENABLEPROC)(GLenum cap);
typedef void(APIENTRYP PRT_PFNGLDISABLEPROC)(GLenum cap);
typedef void(APIENTRYP PRT_PFNGLDEPTHFUNCPROC)(GLenum func);
typedef void(APIENTRYP PRT_PFNGLDEPTHMASKPROC)(GLboolean flag);
typedef void(APIENTRYP PRT_PFNGLFINISHPROC)(void);
typedef void(APIENTRYP PRT_PFNGLPIXELSTOREIPROC)(GLenum pname, GLint param);
typedef void(APIENTRYP PRT_PFNGLREADPIXELSPROC)(GLint x, GLint y, GLsizei width, GLsizei height, GLenum format, GLenum type, void* pixels);
typedef void(APIENTRYP PRT_PFNGLREADBUFFERPROC)(GLenum src);
typedef void(APIENTRYP PRT_PFNGLDRAWARRAYSPROC)(GLenum mode, GLint first, GLsizei count);
typedef void(APIENTRYP PRT_PFNGLGENTEXTURESPROC)(GLsizei n, GLuint* textures);
typedef void(APIENTRYP PRT_PFNGLDELETETEXTURESPROC)(GLsizei n, const GLuint* textures);
typedef void(APIENTRYP PRT_PFNGLBINDTEXTUREPROC)(GLenum target, GLuint texture);
typedef void(APIENTRYP PRT_PFNGLTEXPARAMETERIPROC)(GLenum target, GLenum pname, GLint param);

#define PRT_GL_FUNCTIONS(X)                                                       \
  X(PRT_PFNGLGETSTRINGPROC, GetString, glGetString)                                   \
  X(PRT_PFNGLGETINTEGERVPROC, GetIntegerv, glGetIntegerv)                             \
  X(PRT_PFNGLGETERRORPROC, GetError, glGetError)                                      \
  X(PRT_PFNGLVIEWPORTPROC, Viewport, glViewport)                                      \
  X(PRT_PFNGLCLEARCOLORPROC, ClearColor, glClearColor)                                \
  X(PRT_PFNGLCLEARPROC, Clear, glClear)                                               \
  X(PRT_PFNGLENABLEPROC, Enable, glEnable)                                            \
  X(PRT_PFNGLDISABLEPROC, Disable, glDisable)                                         \
  X(PRT_PFNGLDEPTHFUNCPROC, DepthFunc, glDepthFunc)                                   \
  X(PRT_PFNGLDEPTHMASKPROC, DepthMask, glDepthMask)                                   \
  X(PRT_PFNGLFINISHPROC, Finish, glFinish)                                            \
  X(PRT_PFNGLPIXELSTOREIPROC, PixelStorei, glPixelStorei)                             \
  X(PRT_PFNGLREADPIXELSPROC, ReadPixels, glReadPixels)                                \
  X(PRT_PFNGLREADBUFFERPROC, ReadBuffer, glReadBuffer)                                \
  X(PRT_PFNGLDRAWARRAYSPROC, DrawArrays, glDrawArrays)                                \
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
  X(PRT_PFNGLGENTEXTURESPROC, GenTextures, glGenTextures)                             \
  X(PRT_PFNGLDELETETEXTURESPROC, DeleteTextures, glDeleteTextures)                    \
  X(PRT_PFNGLBINDTEXTUREPROC, BindTexture, glBindTexture)                             \
  X(PRT_PFNGLTEXPARAMETERIPROC, TexParameteri, glTexParameteri)                       \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture, glActiveTexture)                       \
  X(PFNGLTEXIMAGE3DPROC, TexImage3D, glTexImage3D)                                \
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
