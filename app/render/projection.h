// Projection radiograph of a closed lumen mesh on the CPU: the path length through the lumen
// along each pixel's ray, turned into an angiogram-like image by Beer-Lambert attenuation of
// iodinated contrast. Used by the headless run before the GL fluoroscopy renderer exists and as
// its reference.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/mesh.h"

namespace app {

enum class View { AP, Lateral };  ///< AP: beam posterior->anterior seen from the front; lateral: from the left

struct Projection {
  int width = 0, height = 0;
  std::vector<float> thickness;  ///< path length through the lumen per pixel (unit: m)
};

/// Projects the mesh orthographically over the box [lo, hi] (patient coordinates, m) with square
/// pixels of `pixel` m. For a closed mesh the sum of signed depths of the crossings is the
/// thickness (front faces count negative, back faces positive).
/// `weight` (optional, one per triangle) scales each triangle's contribution: with the weights of
/// a vessel's triangles lowered, it shows faintly, as a selective injection leaves the aorta.
Projection ProjectThickness(const sim::TriMesh& mesh, View view, const sim::Vec3& lo, const sim::Vec3& hi, double pixel,
                            const std::vector<float>* weight = nullptr);
/// Per-triangle weights: 1 for triangles of segments in `region`, `others` for the rest.
std::vector<float> RegionWeights(const sim::TriMesh& mesh, const std::vector<std::string>& segment_regions,
                                 const std::string& region, float others);

/// Grey image: background 220, vessels darken as exp(-mu * thickness) (mu in 1/m; iodine 350
/// mgI/mL at about 60 keV is 270 1/m, DOMAIN.md §5).
std::vector<uint8_t> Angiogram(const Projection& p, double mu = 270.0);

/// Darkens the image along a polyline of device nodes (unit: m), as a radiopaque wire shows on
/// fluoroscopy; `width_px` is the drawn width.
void DrawDevice(std::vector<uint8_t>& image, int width, int height, View view, const sim::Vec3& lo,
                const sim::Vec3& hi, double pixel, const std::vector<sim::Vec3>& nodes, double width_px);

/// Writes an 8-bit grey PNG. Returns false with errno set on failure.
bool WritePngGrey(const std::string& path, int width, int height, const std::vector<uint8_t>& pixels);
/// Writes an 8-bit RGBA PNG (rows top first).
bool WritePngRgba(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba);

}  // namespace app
