// The jigsaw's 3D view: every piece's mesh uploaded once in its own frame and drawn at its pose
// on the board (one draw call per piece with its model matrix and colour), the frame in grey.
// OpenGL 3.3 core, into its own framebuffer. The camera math (projection of a point, the ray
// under a pixel) is here too, so the screen, the UI driver and the picture agree.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "sim/jigsaw.h"
#include "sim/status.h"

namespace app {

/// An orbit camera around `target` (unit: deg, m). Azimuth 0 looks from the front (-y) toward
/// the back, positive toward the patient's left (+x); the head (+z) is up at elevation 0.
struct JigsawCamera {
  sim::Vec3 target;
  double azimuth_deg = 0;
  double elevation_deg = 0;
  double distance = 0.3;
  double fov_deg = 35;
  /// Eye position and the unit right, up and forward vectors.
  void Basis(sim::Vec3* eye, sim::Vec3* right, sim::Vec3* up, sim::Vec3* forward) const;
  /// Pixel (x right, y down, in a w x h image) of a world point; false behind the eye.
  bool Project(const sim::Vec3& p, int w, int h, float* px, float* py) const;
  /// The ray from the eye through pixel (px, py): origin and unit direction.
  void Ray(float px, float py, int w, int h, sim::Vec3* origin, sim::Vec3* direction) const;
  /// World length of one pixel at distance `depth` along the view (unit: m).
  double PixelSize(double depth, int h) const;
};

/// A camera that shows the whole assembly with the scattered pieces around it.
JigsawCamera FrameBoard(const sim::JigsawBoard& board);

class JigsawRenderer {
 public:
  static sim::Result<std::unique_ptr<JigsawRenderer>> Create();
  ~JigsawRenderer();
  JigsawRenderer(const JigsawRenderer&) = delete;
  JigsawRenderer& operator=(const JigsawRenderer&) = delete;

  /// Uploads the pieces' and the frame's meshes (once per puzzle).
  void SetPuzzle(const sim::JigsawPuzzle& puzzle);
  /// Draws the board: piece i in colours[i] (RGB in [0, 1]), the frame grey.
  void Render(const sim::JigsawBoard& board, const JigsawCamera& camera, const std::vector<std::array<float, 3>>& colours,
              int width, int height);
  unsigned texture() const;
  /// RGBA rows top first.
  std::vector<uint8_t> ReadRgba() const;
  /// Triangles drawn in the last frame.
  int triangles() const;

 private:
  JigsawRenderer();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace app
