// OSMesa offscreen backend: a real OpenGL 3.3 core context rendering into memory (Mesa's
// software rasteriser), for headless runs and UI tests. ImGui gets no input here: the caller
// drives frames and sets the display size and time step.
#include <imgui.h>
#include <backends/imgui_impl_opengl3.h>
#include <backends/imgui_impl_opengl3_loader.h>

#include "platform/backend.h"

// <GL/osmesa.h> pulls in <GL/gl.h>, which clashes with the gl3w loader's declarations; the few
// OSMesa entry points and constants used here are declared from that header instead.
extern "C" {
typedef struct osmesa_context* OSMesaContext;
OSMesaContext OSMesaCreateContextAttribs(const int* attribList, OSMesaContext sharelist);
unsigned char OSMesaMakeCurrent(OSMesaContext ctx, void* buffer, unsigned type, int width, int height);
void OSMesaDestroyContext(OSMesaContext ctx);
typedef void (*OSMESAproc)();
OSMESAproc OSMesaGetProcAddress(const char* funcName);
}
constexpr int OSMESA_RGBA = 0x1908, OSMESA_FORMAT = 0x22, OSMESA_DEPTH_BITS = 0x30, OSMESA_PROFILE = 0x33,
              OSMESA_CORE_PROFILE = 0x34, OSMESA_CONTEXT_MAJOR_VERSION = 0x36, OSMESA_CONTEXT_MINOR_VERSION = 0x37;

namespace app {
namespace {

class OsMesaBackend final : public Backend {
 public:
  ~OsMesaBackend() override {
    ShutdownImGui();
    if (ctx_) OSMesaDestroyContext(ctx_);
  }

  bool Init(int w, int h, std::string* error) {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_) {
      if (error) *error = "OSMesa could not create an OpenGL 3.3 core context";
      return false;
    }
    w_ = w;
    h_ = h;
    buffer_.assign(static_cast<size_t>(w) * h * 4, 0);
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, w, h)) {
      if (error) *error = "OSMesa could not bind its buffer";
      return false;
    }
    return InitGl([](const char* n) { return reinterpret_cast<void*>(OSMesaGetProcAddress(n)); }, error);
  }

  bool NewFrame() override {
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(float(w_), float(h_));
    io.DeltaTime = 1.0f / 60.0f;
    ImGui_ImplOpenGL3_NewFrame();
    ImGui::NewFrame();
    return true;
  }

  void Present() override {
    ImGui::Render();
    glViewport(0, 0, w_, h_);
    glClearColor(0.1f, 0.1f, 0.11f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }

  int width() const override { return w_; }
  int height() const override { return h_; }

 private:
  OSMesaContext ctx_ = nullptr;
  std::vector<uint8_t> buffer_;
  int w_ = 0, h_ = 0;
};

}  // namespace

std::unique_ptr<Backend> CreateOffscreenBackend(int width, int height, std::string* error) {
  auto b = std::make_unique<OsMesaBackend>();
  if (!b->Init(width, height, error)) return nullptr;
  return b;
}

}  // namespace app
