// The 3D view in visible light: the vessel wall as a semi-transparent shaded tube surface along
// the lumen pieces (lesions highlighted), the instruments as opaque tubes in their colours with
// their radiopaque bands dark, and the C-arm (source, arc, detector) and table beside the
// patient in an inset seen from afar. OpenGL 3.3 core, into its own framebuffer.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "render/xray_renderer.h"
#include "render/xray_scene.h"
#include "sim/status.h"

namespace app {

/// RGB in [0, 1] of an instrument kind in the 3D view (the catalog gives no colours: guidewires
/// steel grey, diagnostic catheters blue, guides orange, microcatheters yellow, balloons green,
/// stent systems violet).
std::array<float, 3> InstrumentColour(sim::DeviceKind kind);

/// Where the 3D camera is: orbiting the isocentre (unit: deg, m).
struct Camera3d {
  double azimuth_deg = -30;   ///< about the patient's z from anterior (0) toward the patient's left (+)
  double elevation_deg = 15;  ///< toward the head
  double distance = 0.24;     ///< from the isocentre (unit: m)
  double fov_deg = 40;        ///< vertical field of view
  bool inset = true;          ///< the room view (C-arm and table) in the lower right, 2/5 of each side
};

class View3dRenderer {
 public:
  static sim::Result<std::unique_ptr<View3dRenderer>> Create();
  ~View3dRenderer();
  View3dRenderer(const View3dRenderer&) = delete;
  View3dRenderer& operator=(const View3dRenderer&) = delete;

  /// The wall surface from the anatomy's lumen pieces (built once).
  void SetAnatomy(const XrayAnatomy& anatomy);
  /// Draws the frame's instruments in the wall, with the C-arm of `view`, into texture().
  void Render(const XrayFrame& frame, const XrayView& view, const Camera3d& camera, int width, int height);

  unsigned texture() const;
  /// RGBA rows top first.
  std::vector<uint8_t> ReadRgba() const;
  /// Triangles drawn in the last frame.
  int triangles() const;

 private:
  View3dRenderer();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace app
