#include "render/projection.h"

#include <algorithm>
#include <cmath>

#include <stb_image_write.h>

namespace app {

using sim::Vec3;

Projection ProjectThickness(const sim::TriMesh& mesh, View view, const Vec3& lo, const Vec3& hi, double pixel,
                            const std::vector<float>* weight) {
  // image axes: AP: u = x (patient left on the image right, as radiographs are read), v = -z,
  // depth = y; lateral: u = -y (anterior on the left), v = -z, depth = x
  auto uvd = [&](const Vec3& p, double& u, double& v, double& d) {
    if (view == View::AP) {
      u = (p.x - lo.x) / pixel;
      d = p.y;
    } else {
      u = (hi.y - p.y) / pixel;
      d = p.x;
    }
    v = (hi.z - p.z) / pixel;
  };
  Projection out;
  out.width = static_cast<int>(std::ceil(((view == View::AP) ? hi.x - lo.x : hi.y - lo.y) / pixel));
  out.height = static_cast<int>(std::ceil((hi.z - lo.z) / pixel));
  out.thickness.assign(static_cast<size_t>(out.width) * out.height, 0.0f);
  std::vector<double> acc(out.thickness.size(), 0.0);
  for (size_t ti = 0; ti < mesh.triangles.size(); ++ti) {
    const auto& t = mesh.triangles[ti];
    const double wt = weight ? (*weight)[ti] : 1.0;
    double u[3], v[3], d[3];
    for (int k = 0; k < 3; ++k) uvd(mesh.vertices[t[k]], u[k], v[k], d[k]);
    const double area = (u[1] - u[0]) * (v[2] - v[0]) - (u[2] - u[0]) * (v[1] - v[0]);
    if (std::fabs(area) < 1e-12) continue;
    // the sign of the projected area tells front from back
    const double sign = area > 0 ? wt : -wt;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({u[0], u[1], u[2]}))));
    const int x1 = std::min(out.width - 1, static_cast<int>(std::ceil(std::max({u[0], u[1], u[2]}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({v[0], v[1], v[2]}))));
    const int y1 = std::min(out.height - 1, static_cast<int>(std::ceil(std::max({v[0], v[1], v[2]}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        // barycentric weights; top-left style half-open test so shared edges count once
        const double w0 = ((u[1] - px) * (v[2] - py) - (u[2] - px) * (v[1] - py)) / area;
        const double w1 = ((u[2] - px) * (v[0] - py) - (u[0] - px) * (v[2] - py)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0 || (w0 == 0 && w1 == 0)) continue;
        acc[static_cast<size_t>(y) * out.width + x] += sign * (w0 * d[0] + w1 * d[1] + w2 * d[2]);
      }
  }
  for (size_t i = 0; i < acc.size(); ++i) out.thickness[i] = static_cast<float>(std::fabs(acc[i]));
  return out;
}

std::vector<float> RegionWeights(const sim::TriMesh& mesh, const std::vector<std::string>& segment_regions,
                                 const std::string& region, float others) {
  std::vector<float> w(mesh.triangles.size(), 1.0f);
  for (size_t i = 0; i < w.size() && i < mesh.triangle_segment.size(); ++i) {
    const int s = mesh.triangle_segment[i];
    if (s >= 0 && s < static_cast<int>(segment_regions.size()) && segment_regions[s] != region) w[i] = others;
  }
  return w;
}

std::vector<uint8_t> Angiogram(const Projection& p, double mu) {
  std::vector<uint8_t> img(p.thickness.size());
  for (size_t i = 0; i < img.size(); ++i) {
    const double t = std::min<double>(p.thickness[i], 0.05);
    img[i] = static_cast<uint8_t>(std::lround(15 + 205 * std::exp(-mu * t)));
  }
  return img;
}

void DrawDevice(std::vector<uint8_t>& image, int width, int height, View view, const Vec3& lo, const Vec3& hi,
                double pixel, const std::vector<Vec3>& nodes, double width_px) {
  auto uv = [&](const Vec3& p, double& u, double& v) {
    u = view == View::AP ? (p.x - lo.x) / pixel : (hi.y - p.y) / pixel;
    v = (hi.z - p.z) / pixel;
  };
  for (size_t i = 1; i < nodes.size(); ++i) {
    double u0, v0, u1, v1;
    uv(nodes[i - 1], u0, v0);
    uv(nodes[i], u1, v1);
    const double len = std::hypot(u1 - u0, v1 - v0);
    const int steps = std::max(1, static_cast<int>(std::ceil(len * 2)));
    for (int k = 0; k <= steps; ++k) {
      const double u = u0 + (u1 - u0) * k / steps, v = v0 + (v1 - v0) * k / steps;
      const int r = static_cast<int>(std::ceil(width_px / 2));
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const int x = static_cast<int>(u) + dx, y = static_cast<int>(v) + dy;
          if (x < 0 || y < 0 || x >= width || y >= height || dx * dx + dy * dy > r * r) continue;
          uint8_t& px = image[static_cast<size_t>(y) * width + x];
          px = static_cast<uint8_t>(px / 5);
        }
    }
  }
}

bool WritePngGrey(const std::string& path, int width, int height, const std::vector<uint8_t>& pixels) {
  return stbi_write_png(path.c_str(), width, height, 1, pixels.data(), width) != 0;
}

bool WritePngRgba(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba) {
  return stbi_write_png(path.c_str(), width, height, 4, rgba.data(), width * 4) != 0;
}

}  // namespace app
