// A tiny OpenGL 3.3 core loader: GLFW makes the context but does not load functions, so every
// function the renderer calls is listed here once and fetched through glfwGetProcAddress.
// Private to src/render. Include this instead of any GL header; GLFW is included without its own
// GL header (GLFW_INCLUDE_NONE) so the names below do not clash with system prototypes.
#pragma once

#include <GL/glcorearb.h>

// X(type, name): every entry point used by src/render.
#define GTR_GL_FUNCTIONS(X)                                                    \
  X(PFNGLACTIVETEXTUREPROC, glActiveTexture)                                   \
  X(PFNGLATTACHSHADERPROC, glAttachShader)                                     \
  X(PFNGLBINDBUFFERPROC, glBindBuffer)                                         \
  X(PFNGLBINDFRAMEBUFFERPROC, glBindFramebuffer)                               \
  X(PFNGLBINDRENDERBUFFERPROC, glBindRenderbuffer)                             \
  X(PFNGLBINDTEXTUREPROC, glBindTexture)                                       \
  X(PFNGLBINDVERTEXARRAYPROC, glBindVertexArray)                               \
  X(PFNGLBLENDFUNCPROC, glBlendFunc)                                           \
  X(PFNGLBLITFRAMEBUFFERPROC, glBlitFramebuffer)                               \
  X(PFNGLBUFFERDATAPROC, glBufferData)                                         \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, glCheckFramebufferStatus)                 \
  X(PFNGLCLEARPROC, glClear)                                                   \
  X(PFNGLCLEARCOLORPROC, glClearColor)                                         \
  X(PFNGLCOMPILESHADERPROC, glCompileShader)                                   \
  X(PFNGLCREATEPROGRAMPROC, glCreateProgram)                                   \
  X(PFNGLCREATESHADERPROC, glCreateShader)                                     \
  X(PFNGLDELETEBUFFERSPROC, glDeleteBuffers)                                   \
  X(PFNGLDELETEFRAMEBUFFERSPROC, glDeleteFramebuffers)                         \
  X(PFNGLDELETEPROGRAMPROC, glDeleteProgram)                                   \
  X(PFNGLDELETERENDERBUFFERSPROC, glDeleteRenderbuffers)                       \
  X(PFNGLDELETESHADERPROC, glDeleteShader)                                     \
  X(PFNGLDELETETEXTURESPROC, glDeleteTextures)                                 \
  X(PFNGLDELETEVERTEXARRAYSPROC, glDeleteVertexArrays)                         \
  X(PFNGLDEPTHFUNCPROC, glDepthFunc)                                           \
  X(PFNGLDEPTHMASKPROC, glDepthMask)                                           \
  X(PFNGLDISABLEPROC, glDisable)                                               \
  X(PFNGLDRAWARRAYSPROC, glDrawArrays)                                         \
  X(PFNGLDRAWELEMENTSPROC, glDrawElements)                                     \
  X(PFNGLENABLEPROC, glEnable)                                                 \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, glEnableVertexAttribArray)               \
  X(PFNGLFINISHPROC, glFinish)                                                 \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, glFramebufferRenderbuffer)               \
  X(PFNGLGENBUFFERSPROC, glGenBuffers)                                         \
  X(PFNGLGENFRAMEBUFFERSPROC, glGenFramebuffers)                               \
  X(PFNGLGENRENDERBUFFERSPROC, glGenRenderbuffers)                             \
  X(PFNGLGENTEXTURESPROC, glGenTextures)                                       \
  X(PFNGLGENVERTEXARRAYSPROC, glGenVertexArrays)                               \
  X(PFNGLGETERRORPROC, glGetError)                                             \
  X(PFNGLGETINTEGERVPROC, glGetIntegerv)                                       \
  X(PFNGLGETPROGRAMINFOLOGPROC, glGetProgramInfoLog)                           \
  X(PFNGLGETPROGRAMIVPROC, glGetProgramiv)                                     \
  X(PFNGLGETSHADERINFOLOGPROC, glGetShaderInfoLog)                             \
  X(PFNGLGETSHADERIVPROC, glGetShaderiv)                                       \
  X(PFNGLGETSTRINGPROC, glGetString)                                           \
  X(PFNGLGETUNIFORMLOCATIONPROC, glGetUniformLocation)                         \
  X(PFNGLLINKPROGRAMPROC, glLinkProgram)                                       \
  X(PFNGLPIXELSTOREIPROC, glPixelStorei)                                       \
  X(PFNGLREADBUFFERPROC, glReadBuffer)                                         \
  X(PFNGLREADPIXELSPROC, glReadPixels)                                         \
  X(PFNGLRENDERBUFFERSTORAGEPROC, glRenderbufferStorage)                       \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, glRenderbufferStorageMultisample) \
  X(PFNGLSHADERSOURCEPROC, glShaderSource)                                     \
  X(PFNGLTEXIMAGE2DPROC, glTexImage2D)                                         \
  X(PFNGLTEXPARAMETERIPROC, glTexParameteri)                                   \
  X(PFNGLUNIFORM1FPROC, glUniform1f)                                           \
  X(PFNGLUNIFORM1IPROC, glUniform1i)                                           \
  X(PFNGLUNIFORM2FPROC, glUniform2f)                                           \
  X(PFNGLUNIFORM3FVPROC, glUniform3fv)                                         \
  X(PFNGLUNIFORM4FVPROC, glUniform4fv)                                         \
  X(PFNGLUNIFORMMATRIX3FVPROC, glUniformMatrix3fv)                             \
  X(PFNGLUNIFORMMATRIX4FVPROC, glUniformMatrix4fv)                             \
  X(PFNGLUSEPROGRAMPROC, glUseProgram)                                         \
  X(PFNGLVERTEXATTRIBPOINTERPROC, glVertexAttribPointer)                       \
  X(PFNGLVIEWPORTPROC, glViewport)

// Pointers are named gtr_glX; the macros let the renderer's code read as plain GL.
#define GTR_GL_DECLARE(type, name) extern type gtr_##name;
GTR_GL_FUNCTIONS(GTR_GL_DECLARE)
#undef GTR_GL_DECLARE

#define glActiveTexture gtr_glActiveTexture
#define glAttachShader gtr_glAttachShader
#define glBindBuffer gtr_glBindBuffer
#define glBindFramebuffer gtr_glBindFramebuffer
#define glBindRenderbuffer gtr_glBindRenderbuffer
#define glBindTexture gtr_glBindTexture
#define glBindVertexArray gtr_glBindVertexArray
#define glBlendFunc gtr_glBlendFunc
#define glBlitFramebuffer gtr_glBlitFramebuffer
#define glBufferData gtr_glBufferData
#define glCheckFramebufferStatus gtr_glCheckFramebufferStatus
#define glClear gtr_glClear
#define glClearColor gtr_glClearColor
#define glCompileShader gtr_glCompileShader
#define glCreateProgram gtr_glCreateProgram
#define glCreateShader gtr_glCreateShader
#define glDeleteBuffers gtr_glDeleteBuffers
#define glDeleteFramebuffers gtr_glDeleteFramebuffers
#define glDeleteProgram gtr_glDeleteProgram
#define glDeleteRenderbuffers gtr_glDeleteRenderbuffers
#define glDeleteShader gtr_glDeleteShader
#define glDeleteTextures gtr_glDeleteTextures
#define glDeleteVertexArrays gtr_glDeleteVertexArrays
#define glDepthFunc gtr_glDepthFunc
#define glDepthMask gtr_glDepthMask
#define glDisable gtr_glDisable
#define glDrawArrays gtr_glDrawArrays
#define glDrawElements gtr_glDrawElements
#define glEnable gtr_glEnable
#define glEnableVertexAttribArray gtr_glEnableVertexAttribArray
#define glFinish gtr_glFinish
#define glFramebufferRenderbuffer gtr_glFramebufferRenderbuffer
#define glGenBuffers gtr_glGenBuffers
#define glGenFramebuffers gtr_glGenFramebuffers
#define glGenRenderbuffers gtr_glGenRenderbuffers
#define glGenTextures gtr_glGenTextures
#define glGenVertexArrays gtr_glGenVertexArrays
#define glGetError gtr_glGetError
#define glGetIntegerv gtr_glGetIntegerv
#define glGetProgramInfoLog gtr_glGetProgramInfoLog
#define glGetProgramiv gtr_glGetProgramiv
#define glGetShaderInfoLog gtr_glGetShaderInfoLog
#define glGetShaderiv gtr_glGetShaderiv
#define glGetString gtr_glGetString
#define glGetUniformLocation gtr_glGetUniformLocation
#define glLinkProgram gtr_glLinkProgram
#define glPixelStorei gtr_glPixelStorei
#define glReadBuffer gtr_glReadBuffer
#define glReadPixels gtr_glReadPixels
#define glRenderbufferStorage gtr_glRenderbufferStorage
#define glRenderbufferStorageMultisample gtr_glRenderbufferStorageMultisample
#define glShaderSource gtr_glShaderSource
#define glTexImage2D gtr_glTexImage2D
#define glTexParameteri gtr_glTexParameteri
#define glUniform1f gtr_glUniform1f
#define glUniform1i gtr_glUniform1i
#define glUniform2f gtr_glUniform2f
#define glUniform3fv gtr_glUniform3fv
#define glUniform4fv gtr_glUniform4fv
#define glUniformMatrix3fv gtr_glUniformMatrix3fv
#define glUniformMatrix4fv gtr_glUniformMatrix4fv
#define glUseProgram gtr_glUseProgram
#define glVertexAttribPointer gtr_glVertexAttribPointer
#define glViewport gtr_glViewport

namespace gtr::render::detail {
// Loads every function for the current context (call after glfwMakeContextCurrent). Throws
// std::runtime_error naming the first missing function.
void load_gl_functions();
}  // namespace gtr::render::detail
