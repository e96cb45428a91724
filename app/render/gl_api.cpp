#include "render/gl_api.h"

#include <algorithm>

#include "platform/backend.h"
#include "render/assets.h"

namespace app::gl {

#define IRSIM_GL_DEFINE(type, name) type name = nullptr;
IRSIM_GL_FUNCTIONS(IRSIM_GL_DEFINE)
#undef IRSIM_GL_DEFINE

bool Load(std::string* error) {
  // every entry point must resolve: a missing one is a context older than 3.3 core
#define IRSIM_GL_LOAD(type, fn)                                                      \
  fn = reinterpret_cast<type>(GlProcAddress("gl" #fn));                             \
  if (!fn) {                                                                        \
    if (error) *error = "OpenGL 3.3 function gl" #fn " is not available (no GL context?)"; \
    return false;                                                                   \
  }
  IRSIM_GL_FUNCTIONS(IRSIM_GL_LOAD)
#undef IRSIM_GL_LOAD
  return true;
}

static GLuint Compile(GLenum type, const std::string& name, std::string* error, const std::string& defines = "") {
  auto text = ReadAsset("shaders/" + name);
  if (!text) {
    if (error) *error = text.error().message;
    return 0;
  }
  const GLuint sh = CreateShader(type);
  std::string code = text.value();
  if (!defines.empty()) {
    const size_t eol = code.find('\n');
    code.insert(eol == std::string::npos ? code.size() : eol + 1, defines);
  }
  const char* src = code.c_str();
  ShaderSource(sh, 1, &src, nullptr);
  CompileShader(sh);
  GLint ok = 0;
  GetShaderiv(sh, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    GetShaderInfoLog(sh, sizeof log, nullptr, log);
    if (error) *error = "assets/shaders/" + name + " does not compile: " + log;
    DeleteShader(sh);
    return 0;
  }
  return sh;
}

GLuint Program(const std::string& vert, const std::string& frag, std::string* error, const std::string& defines) {
  const GLuint vs = Compile(GL_VERTEX_SHADER, vert, error);
  if (!vs) return 0;
  const GLuint fs = Compile(GL_FRAGMENT_SHADER, frag, error, defines);
  if (!fs) {
    DeleteShader(vs);
    return 0;
  }
  const GLuint prog = CreateProgram();
  AttachShader(prog, vs);
  AttachShader(prog, fs);
  LinkProgram(prog);
  DeleteShader(vs);
  DeleteShader(fs);
  GLint ok = 0;
  GetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    GetProgramInfoLog(prog, sizeof log, nullptr, log);
    if (error) *error = "shaders " + vert + " + " + frag + " do not link: " + log;
    DeleteProgram(prog);
    return 0;
  }
  return prog;
}

bool Target::Make(int w, int h, GLenum internal_format, bool with_depth) {
  Release();
  width = w;
  height = h;
  GenTextures(1, &tex);
  BindTexture(GL_TEXTURE_2D, tex);
  const GLenum format = internal_format == GL_R32F ? GL_RED : internal_format == GL_RG32F ? GL_RG : GL_RGBA;
  const GLenum type = internal_format == GL_RGBA8 ? GL_UNSIGNED_BYTE : GL_FLOAT;
  TexImage2D(GL_TEXTURE_2D, 0, internal_format, w, h, 0, format, type, nullptr);
  TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  GenFramebuffers(1, &fbo);
  BindFramebuffer(GL_FRAMEBUFFER, fbo);
  FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
  if (with_depth) {
    GenRenderbuffers(1, &depth);
    BindRenderbuffer(GL_RENDERBUFFER, depth);
    RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  }
  const bool ok = CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  BindFramebuffer(GL_FRAMEBUFFER, 0);
  return ok;
}

void Target::Release() {
  if (fbo) DeleteFramebuffers(1, &fbo);
  if (tex) DeleteTextures(1, &tex);
  if (depth) DeleteRenderbuffers(1, &depth);
  fbo = tex = depth = 0;
}

void Target::Bind() const {
  BindFramebuffer(GL_FRAMEBUFFER, fbo);
  Viewport(0, 0, width, height);
}

std::vector<uint8_t> Target::ReadRgbaTopDown() const {
  std::vector<uint8_t> rgba(size_t(width) * height * 4), flipped(rgba.size());
  BindFramebuffer(GL_FRAMEBUFFER, fbo);
  PixelStorei(GL_PACK_ALIGNMENT, 1);
  ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  BindFramebuffer(GL_FRAMEBUFFER, 0);
  for (int y = 0; y < height; ++y)
    std::copy_n(&rgba[size_t(y) * width * 4], width * 4, &flipped[size_t(height - 1 - y) * width * 4]);
  return flipped;
}

std::string RendererName() {
  if (!GetString) return "";
  const GLubyte* s = GetString(GL_RENDERER);
  return s ? reinterpret_cast<const char*>(s) : "";
}

}  // namespace app::gl
