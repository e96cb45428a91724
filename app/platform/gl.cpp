// The gl3w loader's storage (Dear ImGui's stripped copy) and what both backends share.
#define IMGL3W_IMPL
#include <imgui.h>
#include <backends/imgui_impl_opengl3.h>
#include <backends/imgui_impl_opengl3_loader.h>

#include "platform/backend.h"

namespace app {

static void* (*g_get_proc)(const char*) = nullptr;
static GL3WglProc GetProc(const char* name) { return reinterpret_cast<GL3WglProc>(g_get_proc(name)); }

void* GlProcAddress(const char* name) { return g_get_proc ? g_get_proc(name) : nullptr; }

bool Backend::InitGl(void* (*get_proc)(const char*), std::string* error) {
  g_get_proc = get_proc;
  if (imgl3wInit2(GetProc) != GL3W_OK || !imgl3wIsSupported(3, 3)) {
    if (error) *error = "OpenGL 3.3 is not available";
    return false;
  }
  // a renderer without ImGui (irsim render, the image tests) makes a context with no ImGui one
  if (!ImGui::GetCurrentContext()) return true;
  if (!ImGui_ImplOpenGL3_Init("#version 330 core")) {
    if (error) *error = "Dear ImGui's OpenGL 3 renderer did not start";
    return false;
  }
  imgui_ready_ = true;
  return true;
}

std::vector<uint8_t> Backend::ReadPixels() const {
  if (keep_presented_ && !presented_.empty()) return presented_;
  const int w = width(), h = height();
  std::vector<uint8_t> rgba(static_cast<size_t>(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  // GL's first row is the bottom one
  for (int y = 0; y < h / 2; ++y)
    for (int x = 0; x < w * 4; ++x) std::swap(rgba[size_t(y) * w * 4 + x], rgba[size_t(h - 1 - y) * w * 4 + x]);
  return rgba;
}

unsigned UploadGreyTexture(const std::vector<uint8_t>& grey, int width, int height, unsigned previous) {
  std::vector<uint8_t> rgba(grey.size() * 4);
  for (size_t i = 0; i < grey.size(); ++i) {
    rgba[4 * i] = rgba[4 * i + 1] = rgba[4 * i + 2] = grey[i];
    rgba[4 * i + 3] = 255;
  }
  GLuint tex = previous;
  if (!tex) glGenTextures(1, &tex);
  glBindTexture(GL_TEXTURE_2D, tex);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glPixelStorei(0x0CF5 /* GL_UNPACK_ALIGNMENT, not in the stripped loader */, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  return tex;
}

void Backend::ShutdownImGui() {
  if (imgui_ready_) ImGui_ImplOpenGL3_Shutdown();
  imgui_ready_ = false;
}

}  // namespace app
