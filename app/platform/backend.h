// Where the trainer draws: a GLFW window where there is a display, an OSMesa offscreen buffer for
// headless runs and tests. Both are built in and chosen at run time. OpenGL functions come
// through Dear ImGui's gl3w loader, filled from the backend's own GetProcAddress, so the same
// binary drives GLX and OSMesa contexts without linking libGL's dispatch directly.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace app {

class Backend {
 public:
  virtual ~Backend() = default;
  /// Starts an ImGui frame. False when the user closed the window.
  virtual bool NewFrame() = 0;
  /// Renders the ImGui draw data and shows it (swap or finish).
  virtual void Present() = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  /// The last presented frame as RGBA rows, top row first.
  std::vector<uint8_t> ReadPixels() const;
  /// A window keeps each frame's pixels, read before the swap (after it the back buffer is
  /// undefined), so ReadPixels returns what the window showed (the window tests).
  void KeepPresentedFrames(bool keep) { keep_presented_ = keep; }
  /// Shuts ImGui's backends down; called by the destructors.
  void ShutdownImGui();

 protected:
  /// Loads GL entry points and starts ImGui's OpenGL 3 renderer. False with a reason on failure.
  bool InitGl(void* (*get_proc)(const char*), std::string* error);
  bool imgui_ready_ = false;
  bool keep_presented_ = false;
  std::vector<uint8_t> presented_;
};

/// A window with an OpenGL 3.3 context, or null with the reason (no display, no GL).
std::unique_ptr<Backend> CreateWindowBackend(int width, int height, const char* title, std::string* error);
/// An offscreen OSMesa OpenGL 3.3 core context of the given size, or null with the reason.
std::unique_ptr<Backend> CreateOffscreenBackend(int width, int height, std::string* error);

/// The current context's GL entry point `name` (from GLFW or OSMesa, whichever made the context),
/// or null before any backend made one; for renderers that need more of GL than ImGui's loader.
void* GlProcAddress(const char* name);

/// Uploads an 8-bit grey image as an RGBA texture; returns the GL texture name (0 on failure).
unsigned UploadGreyTexture(const std::vector<uint8_t>& grey, int width, int height, unsigned previous = 0);

}  // namespace app
