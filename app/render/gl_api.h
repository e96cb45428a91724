// The OpenGL 3.3 core entry points the renderers use, loaded from the current context (GLFW or
// OSMesa) through platform's GlProcAddress. ImGui's gl3w loader holds only what ImGui needs;
// this table is the renderers' own, so they need no libGL dispatch either. Only render/*.cpp
// include it (it pulls in <GL/glcorearb.h>, which clashes with the ImGui loader's declarations).
#pragma once

#include <GL/glcorearb.h>

#include <cstdint>
#include <string>
#include <vector>

// X-macro: every function the renderers call, as (PFN type, name without the gl prefix)
#define IRSIM_GL_FUNCTIONS(X)                                                                         \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture) X(PFNGLATTACHSHADERPROC, AttachShader)                    \
  X(PFNGLBINDBUFFERPROC, BindBuffer) X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                    \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer) X(PFNGLBINDTEXTUREPROC, BindTexture)                \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray) X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer) X(PFNGLBLENDEQUATIONPROC, BlendEquation)              \
  X(PFNGLBLENDFUNCPROC, BlendFunc) X(PFNGLBUFFERDATAPROC, BufferData)                                \
  X(PFNGLBUFFERSUBDATAPROC, BufferSubData) X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus) \
  X(PFNGLCLEARPROC, Clear) X(PFNGLCLEARCOLORPROC, ClearColor) X(PFNGLCLEARDEPTHPROC, ClearDepth)     \
  X(PFNGLCOMPILESHADERPROC, CompileShader) X(PFNGLCREATEPROGRAMPROC, CreateProgram)                  \
  X(PFNGLCREATESHADERPROC, CreateShader) X(PFNGLCULLFACEPROC, CullFace)                              \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers) X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)        \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram) X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)      \
  X(PFNGLDELETESHADERPROC, DeleteShader) X(PFNGLDELETETEXTURESPROC, DeleteTextures)                  \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays) X(PFNGLDEPTHFUNCPROC, DepthFunc)                \
  X(PFNGLDEPTHMASKPROC, DepthMask) X(PFNGLDISABLEPROC, Disable)                                      \
  X(PFNGLDRAWARRAYSPROC, DrawArrays) X(PFNGLDRAWARRAYSINSTANCEDPROC, DrawArraysInstanced)            \
  X(PFNGLDRAWELEMENTSPROC, DrawElements) X(PFNGLENABLEPROC, Enable)                                  \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray) X(PFNGLFINISHPROC, Finish)            \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                                       \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D) X(PFNGLGENBUFFERSPROC, GenBuffers)          \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers) X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)        \
  X(PFNGLGENTEXTURESPROC, GenTextures) X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                  \
  X(PFNGLGETERRORPROC, GetError) X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                    \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv) X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)              \
  X(PFNGLGETSHADERIVPROC, GetShaderiv) X(PFNGLGETSTRINGPROC, GetString)                              \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation) X(PFNGLLINKPROGRAMPROC, LinkProgram)            \
  X(PFNGLPIXELSTOREIPROC, PixelStorei) X(PFNGLREADBUFFERPROC, ReadBuffer)                            \
  X(PFNGLREADPIXELSPROC, ReadPixels) X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)            \
  X(PFNGLSCISSORPROC, Scissor) X(PFNGLSHADERSOURCEPROC, ShaderSource) X(PFNGLTEXIMAGE2DPROC, TexImage2D)                          \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri) X(PFNGLUNIFORM1FPROC, Uniform1f)                          \
  X(PFNGLUNIFORM1IPROC, Uniform1i) X(PFNGLUNIFORM1UIPROC, Uniform1ui) X(PFNGLUNIFORM2FPROC, Uniform2f) \
  X(PFNGLUNIFORM3FPROC, Uniform3f) X(PFNGLUNIFORM4FPROC, Uniform4f)                                  \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv) X(PFNGLUSEPROGRAMPROC, UseProgram)                  \
  X(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor) X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer) \
  X(PFNGLVIEWPORTPROC, Viewport)

namespace app::gl {

#define IRSIM_GL_DECLARE(type, name) extern type name;
IRSIM_GL_FUNCTIONS(IRSIM_GL_DECLARE)
#undef IRSIM_GL_DECLARE

/// Fills the table from the current context. False with the first missing function's name.
bool Load(std::string* error);

/// Compiles and links assets/shaders/VERT with assets/shaders/FRAG (`defines`, e.g. "#define DSA 1\n",
/// inserted after the fragment shader's #version line); 0 with the file and the compiler's log in *error.
GLuint Program(const std::string& vert, const std::string& frag, std::string* error, const std::string& defines = "");

/// A colour render target: a texture of `internal_format` (GL_R32F, GL_RG32F, GL_RGBA8) of the
/// size with nearest filtering, and its framebuffer (with a depth buffer when `depth`).
struct Target {
  GLuint tex = 0, fbo = 0, depth = 0;
  int width = 0, height = 0;
  /// (Re)creates it at this size and format; false when the framebuffer is incomplete.
  bool Make(int width, int height, GLenum internal_format, bool with_depth);
  void Release();
  /// Binds its framebuffer and sets the viewport to it.
  void Bind() const;
  /// Its RGBA8 pixels, top row first (GL reads bottom-up); the framebuffer is unbound after.
  std::vector<uint8_t> ReadRgbaTopDown() const;
};

/// GL_RENDERER of the current context ("llvmpipe (LLVM 15.0.7, 256 bits)", ...), "" before Load.
std::string RendererName();

}  // namespace app::gl
