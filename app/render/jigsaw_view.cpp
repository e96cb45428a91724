#include "render/jigsaw_view.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "render/gl_api.h"

namespace app {

using sim::Vec3;

void JigsawCamera::Basis(Vec3* eye, Vec3* right, Vec3* up, Vec3* forward) const {
  const double az = azimuth_deg * sim::kDeg, el = elevation_deg * sim::kDeg;
  const Vec3 back{std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el), std::sin(el)};
  const Vec3 f = back * -1.0;
  const Vec3 r = sim::Normalized(sim::Cross(f, Vec3{0, 0, 1}) + Vec3{1e-12, 0, 0});
  *eye = target + back * distance;
  *forward = f;
  *right = r;
  *up = sim::Cross(r, f);
}

bool JigsawCamera::Project(const Vec3& p, int w, int h, float* px, float* py) const {
  Vec3 e, r, u, f;
  Basis(&e, &r, &u, &f);
  const Vec3 d = p - e;
  const double z = sim::Dot(d, f);
  if (z <= 1e-6) return false;
  const double t = 1 / std::tan(0.5 * fov_deg * sim::kDeg);
  const double aspect = double(w) / h;
  const double nx = sim::Dot(d, r) / z * t / aspect, ny = sim::Dot(d, u) / z * t;
  *px = float((nx + 1) * 0.5 * w);
  *py = float((1 - ny) * 0.5 * h);
  return true;
}

void JigsawCamera::Ray(float px, float py, int w, int h, Vec3* origin, Vec3* direction) const {
  Vec3 e, r, u, f;
  Basis(&e, &r, &u, &f);
  const double t = std::tan(0.5 * fov_deg * sim::kDeg), aspect = double(w) / h;
  const double nx = (2.0 * px / w - 1) * t * aspect, ny = (1 - 2.0 * py / h) * t;
  *origin = e;
  *direction = sim::Normalized(f + r * nx + u * ny);
}

double JigsawCamera::PixelSize(double depth, int h) const {
  return 2 * depth * std::tan(0.5 * fov_deg * sim::kDeg) / h;
}

JigsawCamera FrameBoard(const sim::JigsawBoard& board) {
  sim::Aabb all = board.assembly_box();
  for (size_t i = 0; i < board.puzzle().pieces.size(); ++i) all.Add(board.WorldBox(int(i), board.pose(int(i))));
  JigsawCamera c;
  c.target = (all.lo + all.hi) * 0.5;
  const double half = 0.5 * std::max(all.hi.x - all.lo.x, all.hi.z - all.lo.z);
  c.distance = half / std::tan(0.5 * c.fov_deg * sim::kDeg) * 1.08 + 0.5 * (all.hi.y - all.lo.y);
  return c;
}

namespace {

struct Vertex {
  float p[3], n[3];
};

// column-major 4x4 of a pose (rotation then translation)
std::array<float, 16> Model(const sim::JigsawPose& p) {
  const auto& r = p.rotation;
  return {float(r[0]), float(r[3]), float(r[6]), 0, float(r[1]), float(r[4]), float(r[7]), 0,
          float(r[2]), float(r[5]), float(r[8]), 0, float(p.position.x), float(p.position.y), float(p.position.z), 1};
}

std::array<float, 16> ViewProj(const JigsawCamera& c, double aspect) {
  Vec3 eye, s, u, f;
  c.Basis(&eye, &s, &u, &f);
  const double n = std::max(1e-3, c.distance * 0.02), fa = c.distance * 6, t = 1 / std::tan(0.5 * c.fov_deg * sim::kDeg);
  const double za = (fa + n) / (fa - n), zb = 2 * fa * n / (fa - n);
  const double rows[4][4] = {
      {t / aspect * s.x, t / aspect * s.y, t / aspect * s.z, -t / aspect * sim::Dot(s, eye)},
      {t * u.x, t * u.y, t * u.z, -t * sim::Dot(u, eye)},
      {za * f.x, za * f.y, za * f.z, -za * sim::Dot(f, eye) - zb},
      {f.x, f.y, f.z, -sim::Dot(f, eye)},
  };
  std::array<float, 16> m{};
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) m[k * 4 + r] = float(rows[r][k]);
  return m;
}

// vertex clustering (Rossignac and Borrel 1993, "Multi-resolution 3D approximations for rendering
// complex scenes"): vertices in one grid cell merge at their mean, triangles that collapse go.
// For drawing only: the result need not be a manifold.
sim::TriMesh ClusterVertices(const sim::TriMesh& m, double cell) {
  std::map<std::array<int64_t, 3>, int> index;
  std::vector<int> to(m.vertices.size());
  sim::TriMesh out;
  std::vector<int> count;
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    const Vec3& p = m.vertices[i];
    const std::array<int64_t, 3> k{int64_t(std::floor(p.x / cell)), int64_t(std::floor(p.y / cell)), int64_t(std::floor(p.z / cell))};
    auto [it, fresh] = index.emplace(k, int(out.vertices.size()));
    if (fresh) out.vertices.push_back({}), count.push_back(0);
    out.vertices[it->second] += p;
    ++count[it->second];
    to[i] = it->second;
  }
  for (size_t i = 0; i < out.vertices.size(); ++i) out.vertices[i] = out.vertices[i] / double(count[i]);
  for (const auto& t : m.triangles) {
    const std::array<int, 3> u{to[t[0]], to[t[1]], to[t[2]]};
    if (u[0] != u[1] && u[1] != u[2] && u[0] != u[2]) out.triangles.push_back(u);
  }
  return out;
}

}  // namespace

struct JigsawRenderer::Impl {
  GLuint prog = 0, vao = 0, vbo = 0;
  std::vector<std::pair<int, int>> ranges;  // first vertex, count: pieces, then the frame
  gl::Target out;
  int triangles = 0;
  ~Impl() {
    if (vao) gl::DeleteVertexArrays(1, &vao);
    if (vbo) gl::DeleteBuffers(1, &vbo);
    out.Release();
    if (prog) gl::DeleteProgram(prog);
  }
};

JigsawRenderer::JigsawRenderer() : impl_(std::make_unique<Impl>()) {}
JigsawRenderer::~JigsawRenderer() = default;

sim::Result<std::unique_ptr<JigsawRenderer>> JigsawRenderer::Create() {
  std::string error;
  if (!gl::Load(&error)) return sim::MakeError(sim::ErrorCode::NotFound, error);
  std::unique_ptr<JigsawRenderer> r(new JigsawRenderer());
  if (!(r->impl_->prog = gl::Program("jigsaw.vert", "jigsaw.frag", &error))) return sim::MakeError(sim::ErrorCode::NotFound, error);
  Impl& m = *r->impl_;
  gl::GenVertexArrays(1, &m.vao);
  gl::GenBuffers(1, &m.vbo);
  gl::BindVertexArray(m.vao);
  gl::BindBuffer(GL_ARRAY_BUFFER, m.vbo);
  gl::EnableVertexAttribArray(0);
  gl::EnableVertexAttribArray(1);
  gl::VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(0));
  gl::VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(12));
  gl::BindVertexArray(0);
  return r;
}

void JigsawRenderer::SetPuzzle(const sim::JigsawPuzzle& pz) {
  Impl& m = *impl_;
  std::vector<Vertex> v;
  m.ranges.clear();
  auto add = [&](const sim::TriMesh& full, double cell) {
    const int first = int(v.size());
    const sim::TriMesh mesh = ClusterVertices(full, cell);
    // flat normals: the cut caps are flat and the wall is fine enough
    for (const auto& t : mesh.triangles) {
      const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
      const Vec3 n = sim::Normalized(sim::Cross(b - a, c - a));
      for (const Vec3& p : {a, b, c}) v.push_back({{float(p.x), float(p.y), float(p.z)}, {float(n.x), float(n.y), float(n.z)}});
    }
    m.ranges.emplace_back(first, int(v.size()) - first);
  };
  // the view's copy is coarser than the model's: cells of 0.8 of the piece's thinnest radius
  // (0.35 to 2 mm), so a thin branch keeps its shape and the aortic frame loses most triangles
  auto cell = [](const sim::JigsawPiece& p) { return std::clamp(0.8 * p.min_radius, 0.35e-3, 2e-3); };
  for (const auto& p : pz.pieces) add(p.mesh, cell(p));
  add(pz.frame.mesh, 2e-3);
  gl::BindBuffer(GL_ARRAY_BUFFER, m.vbo);
  gl::BufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.size() * sizeof(Vertex)), v.data(), GL_STATIC_DRAW);
}

void JigsawRenderer::Render(const sim::JigsawBoard& board, const JigsawCamera& cam,
                            const std::vector<std::array<float, 3>>& colours, int width, int height) {
  Impl& m = *impl_;
  if (m.out.width != width || m.out.height != height) m.out.Make(width, height, GL_RGBA8, true);
  m.out.Bind();
  gl::ClearColor(0.08f, 0.09f, 0.11f, 1);
  gl::ClearDepth(1);
  gl::Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl::UseProgram(m.prog);
  gl::Enable(GL_DEPTH_TEST);
  gl::DepthFunc(GL_LESS);
  gl::Disable(GL_BLEND);
  // closed outward meshes: the back faces are never seen
  gl::Enable(GL_CULL_FACE);
  gl::CullFace(GL_BACK);
  const auto vp = ViewProj(cam, double(width) / height);
  Vec3 eye, r, u, f;
  cam.Basis(&eye, &r, &u, &f);
  gl::UniformMatrix4fv(gl::GetUniformLocation(m.prog, "u_viewproj"), 1, GL_FALSE, vp.data());
  gl::Uniform3f(gl::GetUniformLocation(m.prog, "u_eye"), float(eye.x), float(eye.y), float(eye.z));
  const GLint model = gl::GetUniformLocation(m.prog, "u_model"), colour = gl::GetUniformLocation(m.prog, "u_colour");
  gl::BindVertexArray(m.vao);
  m.triangles = 0;
  const size_t n = board.puzzle().pieces.size();
  for (size_t i = 0; i <= n && i < m.ranges.size(); ++i) {
    const sim::JigsawPose pose = i < n ? board.pose(int(i)) : sim::JigsawPose{board.puzzle().frame.home};
    const auto mm = Model(pose);
    gl::UniformMatrix4fv(model, 1, GL_FALSE, mm.data());
    const std::array<float, 3> c = i < n && i < colours.size() ? colours[i] : std::array<float, 3>{0.55f, 0.55f, 0.58f};
    gl::Uniform4f(colour, c[0], c[1], c[2], 1);
    gl::DrawArrays(GL_TRIANGLES, m.ranges[i].first, m.ranges[i].second);
    m.triangles += m.ranges[i].second / 3;
  }
  gl::BindVertexArray(0);
  gl::Disable(GL_CULL_FACE);
  gl::BindFramebuffer(GL_FRAMEBUFFER, 0);
}

unsigned JigsawRenderer::texture() const { return impl_->out.tex; }
int JigsawRenderer::triangles() const { return impl_->triangles; }

std::vector<uint8_t> JigsawRenderer::ReadRgba() const { return impl_->out.ReadRgbaTopDown(); }

}  // namespace app
