// GLFW window backend.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <backends/imgui_impl_opengl3_loader.h>

#include "platform/backend.h"

namespace app {
namespace {

class GlfwBackend final : public Backend {
 public:
  ~GlfwBackend() override {
    ShutdownImGui();
    if (glfw_ready_) ImGui_ImplGlfw_Shutdown();
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
  }

  bool Init(int w, int h, const char* title, std::string* error) {
    if (!glfwInit()) {
      if (error) *error = "no display (GLFW could not start)";
      return false;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    window_ = glfwCreateWindow(w, h, title, nullptr, nullptr);
    if (!window_) {
      if (error) *error = "no OpenGL 3.3 window could be created";
      return false;
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(1);
    if (ImGui::GetCurrentContext()) {
      if (!ImGui_ImplGlfw_InitForOpenGL(window_, true)) {
        if (error) *error = "Dear ImGui's GLFW backend did not start";
        return false;
      }
      glfw_ready_ = true;
    }
    return InitGl([](const char* n) { return reinterpret_cast<void*>(glfwGetProcAddress(n)); }, error);
  }

  bool NewFrame() override {
    glfwPollEvents();
    if (glfwWindowShouldClose(window_)) return false;
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    return true;
  }

  void Present() override {
    ImGui::Render();
    int w, h;
    glfwGetFramebufferSize(window_, &w, &h);
    glViewport(0, 0, w, h);
    glClearColor(0.1f, 0.1f, 0.11f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (keep_presented_) {
      presented_.clear();
      presented_ = ReadPixels();
    }
    glfwSwapBuffers(window_);
  }

  int width() const override {
    int w, h;
    glfwGetFramebufferSize(window_, &w, &h);
    return w;
  }
  int height() const override {
    int w, h;
    glfwGetFramebufferSize(window_, &w, &h);
    return h;
  }

 private:
  GLFWwindow* window_ = nullptr;
  bool glfw_ready_ = false;
};

}  // namespace

std::unique_ptr<Backend> CreateWindowBackend(int width, int height, const char* title, std::string* error) {
  auto b = std::make_unique<GlfwBackend>();
  if (!b->Init(width, height, title, error)) return nullptr;
  return b;
}

}  // namespace app
