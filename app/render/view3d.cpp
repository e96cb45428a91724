#include "render/view3d.h"

#include <algorithm>
#include <cmath>

#include "render/gl_api.h"

namespace app {

using sim::Vec3;

std::array<float, 3> InstrumentColour(sim::DeviceKind kind) {
  switch (kind) {
    case sim::DeviceKind::Guidewire: return {0.78f, 0.80f, 0.84f};
    case sim::DeviceKind::Catheter: return {0.20f, 0.45f, 0.95f};
    case sim::DeviceKind::GuideCatheter: return {0.98f, 0.55f, 0.12f};
    case sim::DeviceKind::Microcatheter: return {0.95f, 0.88f, 0.25f};
    case sim::DeviceKind::Balloon: return {0.25f, 0.85f, 0.45f};
    case sim::DeviceKind::StentDelivery: return {0.75f, 0.35f, 0.85f};
  }
  return {1, 1, 1};
}

namespace {

struct Vertex {
  float p[3], n[3], c[4];
};

struct Mesh {
  std::vector<Vertex> v;
  void Tri(const Vertex& a, const Vertex& b, const Vertex& c) { v.insert(v.end(), {a, b, c}); }
};

Vertex V(const Vec3& p, const Vec3& n, const std::array<float, 4>& c) {
  return {{float(p.x), float(p.y), float(p.z)}, {float(n.x), float(n.y), float(n.z)}, {c[0], c[1], c[2], c[3]}};
}

Vec3 D3(const Float3& f) { return {f.x, f.y, f.z}; }

// a tube along a polyline (parallel-transported rings), colour per piece
void AddTube(Mesh& m, const std::vector<Vec3>& p, const std::vector<double>& r,
             const std::vector<std::array<float, 4>>& colour, int sides) {
  if (p.size() < 2) return;
  Vec3 t0 = sim::Normalized(p[1] - p[0]);
  Vec3 b = sim::AnyPerpendicular(t0);
  std::vector<Vec3> prev_ring, prev_n;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec3 t = sim::Normalized(i + 1 < p.size() ? p[i + 1] - p[i] : p[i] - p[i - 1]);
    b = sim::Normalized(b - t * sim::Dot(b, t));
    const Vec3 c = sim::Cross(t, b);
    std::vector<Vec3> ring, nr;
    for (int k = 0; k < sides; ++k) {
      const double a = 2 * sim::kPi * k / sides;
      const Vec3 n = b * std::cos(a) + c * std::sin(a);
      nr.push_back(n);
      ring.push_back(p[i] + n * r[std::min(i, r.size() - 1)]);
    }
    if (i > 0) {
      const auto& col = colour[std::min(i - 1, colour.size() - 1)];
      for (int k = 0; k < sides; ++k) {
        const int k1 = (k + 1) % sides;
        m.Tri(V(prev_ring[k], prev_n[k], col), V(ring[k], nr[k], col), V(ring[k1], nr[k1], col));
        m.Tri(V(prev_ring[k], prev_n[k], col), V(ring[k1], nr[k1], col), V(prev_ring[k1], prev_n[k1], col));
      }
    }
    prev_ring = ring;
    prev_n = nr;
  }
}

void AddBox(Mesh& m, const Vec3& c, const Vec3& ax, const Vec3& ay, const Vec3& az, const std::array<float, 4>& col) {
  const Vec3 axes[3] = {ax, ay, az};
  for (int f = 0; f < 3; ++f)
    for (int s : {-1, 1}) {
      const Vec3 n = axes[f] * s, e1 = axes[(f + 1) % 3], e2 = axes[(f + 2) % 3];
      const Vec3 o = c + n;
      const Vec3 q[4] = {o - e1 - e2, o + e1 - e2, o + e1 + e2, o - e1 + e2};
      const Vec3 nn = sim::Normalized(n);
      m.Tri(V(q[0], nn, col), V(q[1], nn, col), V(q[2], nn, col));
      m.Tri(V(q[0], nn, col), V(q[2], nn, col), V(q[3], nn, col));
    }
}

std::array<float, 16> LookAt(const Vec3& eye, const Vec3& at, const Vec3& up, double fov_deg, double aspect) {
  const Vec3 f = sim::Normalized(at - eye), s = sim::Normalized(sim::Cross(f, up)), u = sim::Cross(s, f);
  const double n = 0.01, fa = 10, t = 1 / std::tan(0.5 * fov_deg * sim::kDeg);
  // view depth along f; clip z = za depth - zb, w = depth (gluPerspective)
  const double za = (fa + n) / (fa - n), zb = 2 * fa * n / (fa - n);
  const double rows[4][4] = {
      {t / aspect * s.x, t / aspect * s.y, t / aspect * s.z, -t / aspect * sim::Dot(s, eye)},
      {t * u.x, t * u.y, t * u.z, -t * sim::Dot(u, eye)},
      {za * f.x, za * f.y, za * f.z, -za * sim::Dot(f, eye) - zb},
      {f.x, f.y, f.z, -sim::Dot(f, eye)},
  };
  std::array<float, 16> m{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[c * 4 + r] = float(rows[r][c]);
  return m;
}

struct Buffer {
  GLuint vao = 0, vbo = 0;
  int count = 0, capacity = 0;
  void Make() {
    gl::GenVertexArrays(1, &vao);
    gl::GenBuffers(1, &vbo);
    gl::BindVertexArray(vao);
    gl::BindBuffer(GL_ARRAY_BUFFER, vbo);
    for (int k = 0; k < 3; ++k) gl::EnableVertexAttribArray(k);
    gl::VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(0));
    gl::VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(12));
    gl::VertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(24));
    gl::BindVertexArray(0);
  }
  void Upload(const Mesh& m) {
    gl::BindBuffer(GL_ARRAY_BUFFER, vbo);
    if (int(m.v.size()) > capacity) {
      capacity = int(m.v.size() * 3 / 2 + 64);
      gl::BufferData(GL_ARRAY_BUFFER, GLsizeiptr(capacity * sizeof(Vertex)), nullptr, GL_DYNAMIC_DRAW);
    }
    if (!m.v.empty()) gl::BufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(m.v.size() * sizeof(Vertex)), m.v.data());
    count = int(m.v.size());
  }
  void Draw() const {
    if (!count) return;
    gl::BindVertexArray(vao);
    gl::DrawArrays(GL_TRIANGLES, 0, count);
  }
  void Release() {
    if (vao) gl::DeleteVertexArrays(1, &vao);
    if (vbo) gl::DeleteBuffers(1, &vbo);
    vao = vbo = 0;
  }
};

}  // namespace

struct View3dRenderer::Impl {
  GLuint prog = 0;
  Buffer wall, solid, room, body;
  gl::Target out;
  Vec3 origin;
  int triangles = 0;
  ~Impl() {
    wall.Release();
    solid.Release();
    room.Release();
    body.Release();
    out.Release();
    if (prog) gl::DeleteProgram(prog);
  }
};

View3dRenderer::View3dRenderer() : impl_(std::make_unique<Impl>()) {}
View3dRenderer::~View3dRenderer() = default;

sim::Result<std::unique_ptr<View3dRenderer>> View3dRenderer::Create() {
  std::string error;
  if (!gl::Load(&error)) return sim::MakeError(sim::ErrorCode::NotFound, error);
  std::unique_ptr<View3dRenderer> r(new View3dRenderer());
  if (!(r->impl_->prog = gl::Program("mesh3d.vert", "mesh3d.frag", &error)))
    return sim::MakeError(sim::ErrorCode::NotFound, error);
  r->impl_->wall.Make();
  r->impl_->solid.Make();
  r->impl_->room.Make();
  r->impl_->body.Make();
  return r;
}

void View3dRenderer::SetAnatomy(const XrayAnatomy& a) {
  Impl& m = *impl_;
  m.origin = a.isocentre;
  Mesh mesh;
  // one tube per run of consecutive pieces (a segment), red wall, lesions yellow and denser
  const std::array<float, 4> wall{0.86f, 0.30f, 0.28f, 0.30f}, lesion{1.0f, 0.85f, 0.10f, 0.75f};
  size_t i = 0;
  // (rings at every other lumen sample and 10 sides: triangle setup is what a software
  // rasteriser pays most for here)
  while (i < a.vessels.size()) {
    std::vector<Vec3> p{D3(a.vessels[i].p0) - m.origin};
    std::vector<double> r{a.vessels[i].r_out};
    std::vector<std::array<float, 4>> col;
    size_t j = i;
    bool lesion_run = false;
    for (; j < a.vessels.size(); ++j) {
      const XrayTube& t = a.vessels[j];
      if (j > i && (a.vessel_ref[j].segment != a.vessel_ref[i].segment ||
                    sim::Distance(D3(t.p0), D3(a.vessels[j - 1].p1)) > 1e-6))
        break;
      lesion_run |= a.vessel_lesion[j] != 0;
      const bool last = j + 1 == a.vessels.size() || a.vessel_ref[j + 1].segment != a.vessel_ref[i].segment ||
                        sim::Distance(D3(a.vessels[j + 1].p0), D3(t.p1)) > 1e-6;
      if ((j - i) % 2 == 0 && !last && !a.vessel_lesion[j]) continue;
      p.push_back(D3(t.p1) - m.origin);
      r.push_back(t.r_out);
      col.push_back(lesion_run ? lesion : wall);
      lesion_run = false;
    }
    AddTube(mesh, p, r, col, 10);
    i = j;
  }
  m.wall.Upload(mesh);
}

void View3dRenderer::Render(const XrayFrame& f, const XrayView& view, const Camera3d& cam, int width, int height) {
  Impl& m = *impl_;
  if (m.out.width != width || m.out.height != height) m.out.Make(width, height, GL_RGBA8, true);
  // instruments: tubes in their colours, radiopaque bands dark
  Mesh solid;
  for (const InstrumentLine& line : f.instruments) {
    std::vector<Vec3> p;
    std::vector<double> r;
    std::vector<std::array<float, 4>> col;
    const auto c = InstrumentColour(line.kind);
    double s = 0;
    for (size_t k = 0; k < line.points.size(); ++k) {
      p.push_back(D3(line.points[k]) - m.origin);
      r.push_back(line.radius);
      if (k == 0) continue;
      const double s1 = s + sim::Distance(p[k], p[k - 1]);
      bool band = false;
      for (const auto& mk : line.markers) band |= s1 > mk.first && s < mk.second;
      col.push_back(band ? std::array<float, 4>{0.15f, 0.15f, 0.17f, 1} : std::array<float, 4>{c[0], c[1], c[2], 1});
      s = s1;
    }
    AddTube(solid, p, r, col, 8);
  }
  // stents: their struts as fine metal wires
  const std::array<float, 4> metal{0.72f, 0.74f, 0.78f, 1};
  for (const XrayTube& t : f.struts) {
    const double r = std::max<double>(t.r_out * 1.5, 0.06e-3);
    AddTube(solid, {D3(t.p0) - m.origin, D3(t.p1) - m.origin}, {r, r}, {metal}, 4);
  }
  m.solid.Upload(solid);
  // the room: C-arm arc from the source housing round to the detector, table under the patient
  Mesh room;
  const sim::CarmFrame& fr = view.frame;
  const Vec3 iso = fr.isocentre - m.origin, src = fr.source - m.origin, det = fr.detector - m.origin;
  const std::array<float, 4> grey{0.82f, 0.83f, 0.86f, 1}, dark{0.35f, 0.36f, 0.40f, 1}, panel{0.15f, 0.2f, 0.3f, 1};
  const double sod = sim::Distance(fr.source, fr.isocentre), reach = std::max(sod, fr.sid - sod) + 0.12;
  std::vector<Vec3> arc;
  for (int k = 0; k <= 32; ++k) {
    const double th = sim::kPi * k / 32;
    arc.push_back(iso - fr.d * (reach * std::cos(th)) - fr.u * (reach * std::sin(th) * 1.05));
  }
  AddTube(room, arc, std::vector<double>(arc.size(), 0.045), std::vector<std::array<float, 4>>(arc.size(), grey), 12);
  AddTube(room, {iso - fr.d * reach, src}, {0.05, 0.05}, {grey}, 12);
  AddTube(room, {iso + fr.d * reach, det + fr.d * 0.06}, {0.05, 0.05}, {grey}, 12);
  AddBox(room, src, fr.u * 0.09, fr.v * 0.09, fr.d * 0.08, dark);
  AddBox(room, det + fr.d * 0.03, fr.u * (0.5 * fr.field + 0.03), fr.v * (0.5 * fr.field + 0.03), fr.d * 0.03, panel);
  AddBox(room, Vec3{0, 0.135, -0.15} - m.origin, Vec3{0.25, 0, 0}, Vec3{0, 0.02, 0}, Vec3{0, 0, 0.8},
         {0.55f, 0.56f, 0.6f, 1});
  m.room.Upload(room);
  // the patient's outline (a soft capsule) for the room view, translucent
  Mesh body;
  AddTube(body, {Vec3{0, 0.01, -0.55} - m.origin, Vec3{0, 0.01, 0.45} - m.origin}, {0.14, 0.14},
          {std::array<float, 4>{0.85f, 0.7f, 0.6f, 0.25f}}, 24);
  m.body.Upload(body);
  m.triangles = (m.wall.count + m.solid.count + m.room.count) / 3;

  m.out.Bind();
  gl::ClearColor(0.06f, 0.07f, 0.09f, 1);
  gl::ClearDepth(1);
  gl::Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl::UseProgram(m.prog);
  const GLint mvp = gl::GetUniformLocation(m.prog, "u_mvp"), eye_loc = gl::GetUniformLocation(m.prog, "u_eye");
  auto pass = [&](const Camera3d& c, int x, int y, int w, int h, bool with_room) {
    gl::Viewport(x, y, w, h);
    const double az = c.azimuth_deg * sim::kDeg, el = c.elevation_deg * sim::kDeg;
    // the patient's view: azimuth 0 from the front (-y), positive toward the patient's left
    // (+x), the head up; the room's: from the patient's left, above the table, anterior up
    Vec3 eye = iso + Vec3{std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el), std::sin(el)} * c.distance;
    Vec3 up{0, 0, 1};
    if (with_room) {
      eye = iso + sim::Normalized(Vec3{0.9, -0.75, 0.55}) * c.distance;
      up = {0, -1, 0};
    }
    const auto mat = LookAt(eye, iso, up, c.fov_deg, double(w) / h);
    gl::UniformMatrix4fv(mvp, 1, GL_FALSE, mat.data());
    gl::Uniform3f(eye_loc, float(eye.x), float(eye.y), float(eye.z));
    // opaque first, then the translucent wall's front faces without depth writes (its back faces
    // would double the fill for little: the rim's opacity already reads as a tube)
    gl::Enable(GL_DEPTH_TEST);
    gl::DepthFunc(GL_LESS);
    gl::DepthMask(GL_TRUE);
    gl::Disable(GL_BLEND);
    gl::Disable(GL_CULL_FACE);
    m.solid.Draw();
    if (with_room) m.room.Draw();
    gl::Enable(GL_BLEND);
    gl::BlendEquation(GL_FUNC_ADD);
    gl::BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl::DepthMask(GL_FALSE);
    gl::Enable(GL_CULL_FACE);
    gl::CullFace(GL_BACK);
    if (!with_room) m.wall.Draw();  // the room view is too far to see the vessels: the patient's outline instead
    if (with_room) m.body.Draw();
    gl::DepthMask(GL_TRUE);
    gl::Disable(GL_CULL_FACE);
    gl::Disable(GL_BLEND);
  };
  pass(cam, 0, 0, width, height, false);
  if (cam.inset) {
    // the room from afar, lower right, framed
    const int w = width * 2 / 5, h = height * 2 / 5;
    gl::Enable(GL_SCISSOR_TEST);
    Camera3d far = cam;
    far.distance = 2.6;
    far.fov_deg = 45;
    gl::Scissor(width - w - 8, 8, w, h);
    gl::ClearColor(0.12f, 0.13f, 0.16f, 1);
    gl::Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    pass(far, width - w - 8, 8, w, h, true);
    gl::Disable(GL_SCISSOR_TEST);
  }
  gl::BindFramebuffer(GL_FRAMEBUFFER, 0);
}

unsigned View3dRenderer::texture() const { return impl_->out.tex; }
int View3dRenderer::triangles() const { return impl_->triangles; }

std::vector<uint8_t> View3dRenderer::ReadRgba() const { return impl_->out.ReadRgbaTopDown(); }

}  // namespace app
