// The jigsaw board: piece poses, scatter, snapping and collision between piece meshes.
//
// Pieces are general triangle meshes moving rigidly, which is what FCL is for: each piece's mesh
// becomes one OBBRSS bounding-volume tree, built once, and a pose is only a transform on it. A
// move is checked in steps of half the thinner piece's radius (a discrete check cannot miss a
// wall crossing when no step is longer than the thinner of the two tubes is wide); only the
// placed pieces and the frame are obstacles, and only those whose box the moved piece's box meets
// are asked. A piece inside its snap tolerance is never blocked: its neighbours' caps touch it
// exactly at home.
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>

#include "sim/jigsaw.h"
#include "sim/rng.h"

namespace sim {

// [SECTION] poses

Vec3 Apply(const JigsawPose& p, const Vec3& v) {
  const auto& r = p.rotation;
  return {r[0] * v.x + r[1] * v.y + r[2] * v.z + p.position.x, r[3] * v.x + r[4] * v.y + r[5] * v.z + p.position.y,
          r[6] * v.x + r[7] * v.y + r[8] * v.z + p.position.z};
}

std::array<Real, 9> RotationFromVector(const Vec3& v) {
  const Real a = Length(v);
  if (a < 1e-12) return {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const Vec3 k = v / a;
  const Real c = std::cos(a), s = std::sin(a), t = 1 - c;
  // Rodrigues' rotation formula
  return {t * k.x * k.x + c,       t * k.x * k.y - s * k.z, t * k.x * k.z + s * k.y,
          t * k.x * k.y + s * k.z, t * k.y * k.y + c,       t * k.y * k.z - s * k.x,
          t * k.x * k.z - s * k.y, t * k.y * k.z + s * k.x, t * k.z * k.z + c};
}

std::array<Real, 9> Compose(const std::array<Real, 9>& a, const std::array<Real, 9>& b) {
  std::array<Real, 9> m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i * 3 + j] = a[i * 3] * b[j] + a[i * 3 + 1] * b[3 + j] + a[i * 3 + 2] * b[6 + j];
  return m;
}

Real RotationAngle(const std::array<Real, 9>& a, const std::array<Real, 9>& b) {
  // trace(a^T b) = 1 + 2 cos(angle)
  Real tr = 0;
  for (int i = 0; i < 9; ++i) tr += a[i] * b[i];
  return std::acos(std::clamp((tr - 1) * 0.5, -1.0, 1.0));
}

namespace {

// the rotation vector of a^T b (axis * angle), for blending along a move
Vec3 RelativeVector(const std::array<Real, 9>& a, const std::array<Real, 9>& b) {
  std::array<Real, 9> at{a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]};
  const auto r = Compose(at, b);
  const Real angle = RotationAngle({1, 0, 0, 0, 1, 0, 0, 0, 1}, r);
  if (angle < 1e-9) return {};
  Vec3 axis{r[7] - r[5], r[2] - r[6], r[3] - r[1]};
  const Real n = Length(axis);
  if (n < 1e-9) {
    // half a turn: the axis is the column of (r + I) with the largest norm
    Vec3 best{};
    for (int j = 0; j < 3; ++j) {
      Vec3 c{r[j] + (j == 0), r[3 + j] + (j == 1), r[6 + j] + (j == 2)};
      if (Length(c) > Length(best)) best = c;
    }
    return Normalized(best) * angle;
  }
  return axis / n * angle;
}

fcl::Transform3d ToFcl(const JigsawPose& p) {
  fcl::Matrix3d r;
  r << p.rotation[0], p.rotation[1], p.rotation[2], p.rotation[3], p.rotation[4], p.rotation[5], p.rotation[6],
      p.rotation[7], p.rotation[8];
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.linear() = r;
  t.translation() = fcl::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

bool Overlap(const Aabb& a, const Aabb& b) {
  return a.lo.x <= b.hi.x && b.lo.x <= a.hi.x && a.lo.y <= b.hi.y && b.lo.y <= a.hi.y && a.lo.z <= b.hi.z &&
         b.lo.z <= a.hi.z;
}

// Möller-Trumbore ray/triangle distance, or -1
Real RayTriangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, p = Cross(d, e2);
  const Real det = Dot(e1, p);
  if (std::fabs(det) < 1e-18) return -1;
  const Real inv = 1 / det;
  const Vec3 s = o - a;
  const Real u = Dot(s, p) * inv;
  if (u < 0 || u > 1) return -1;
  const Vec3 q = Cross(s, e1);
  const Real v = Dot(d, q) * inv;
  if (v < 0 || u + v > 1) return -1;
  return Dot(e2, q) * inv;
}

}  // namespace

const char* DropOutcomeName(DropOutcome o) {
  switch (o) {
    case DropOutcome::Snapped: return "snapped";
    case DropOutcome::Wrong: return "wrong";
    case DropOutcome::Aside: return "aside";
    case DropOutcome::Placed: return "already placed";
  }
  return "?";
}

// [SECTION] collision models

struct JigsawBoard::Collision {
  using Model = fcl::BVHModel<fcl::OBBRSSd>;
  std::vector<std::shared_ptr<Model>> models;  // pieces, then the frame
  static std::shared_ptr<Model> Make(const TriMesh& m) {
    std::vector<fcl::Vector3d> v;
    std::vector<fcl::Triangle> t;
    v.reserve(m.vertices.size());
    t.reserve(m.triangles.size());
    for (const Vec3& p : m.vertices) v.emplace_back(p.x, p.y, p.z);
    for (const auto& tri : m.triangles) t.emplace_back(tri[0], tri[1], tri[2]);
    auto model = std::make_shared<Model>();
    model->beginModel(static_cast<int>(t.size()), static_cast<int>(v.size()));
    model->addSubModel(v, t);
    model->endModel();
    return model;
  }
  bool Collide(int a, const JigsawPose& pa, int b, const JigsawPose& pb) const {
    fcl::CollisionObjectd oa(models[a], ToFcl(pa)), ob(models[b], ToFcl(pb));
    fcl::CollisionRequestd request;  // one contact is enough
    fcl::CollisionResultd result;
    fcl::collide(&oa, &ob, request, result);
    return result.isCollision();
  }
  Real Distance(int a, const JigsawPose& pa, int b, const JigsawPose& pb) const {
    fcl::CollisionObjectd oa(models[a], ToFcl(pa)), ob(models[b], ToFcl(pb));
    fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    fcl::distance(&oa, &ob, request, result);
    return std::max(0.0, result.min_distance);
  }
};

JigsawBoard::~JigsawBoard() = default;

// [SECTION] board

std::unique_ptr<JigsawBoard> JigsawBoard::Create(std::shared_ptr<const JigsawPuzzle> puzzle, uint64_t seed) {
  std::unique_ptr<JigsawBoard> b(new JigsawBoard());
  b->puzzle_ = std::move(puzzle);
  const JigsawPuzzle& pz = *b->puzzle_;
  b->collision_ = std::make_unique<Collision>();
  for (const auto& p : pz.pieces) b->collision_->models.push_back(Collision::Make(p.mesh));
  b->collision_->models.push_back(Collision::Make(pz.frame.mesh));
  const JigsawPose frame_home{pz.frame.home};
  b->assembly_ = b->WorldBox(-1, frame_home);
  for (size_t i = 0; i < pz.pieces.size(); ++i) b->assembly_.Add(b->WorldBox(int(i), JigsawPose{pz.pieces[i].home}));
  b->placed_.assign(pz.pieces.size(), 0);

  // scatter on a ring around the assembly in the coronal (x-z) plane, each randomly turned
  Rng rng(seed, 0x6a16);
  const Vec3 c = (b->assembly_.lo + b->assembly_.hi) * 0.5, h = (b->assembly_.hi - b->assembly_.lo) * 0.5;
  const size_t n = pz.pieces.size();
  const bool finest = pz.level >= JigsawLevels(pz.region);
  const Real offset = rng.Uniform(0, 2 * kPi);
  for (size_t i = 0; i < n; ++i) {
    const JigsawPiece& p = pz.pieces[i];
    const Real reach = 0.5 * Length(p.box_hi - p.box_lo) + 2e-3;
    const Real a = offset + 2 * kPi * (static_cast<Real>(i) + rng.Uniform(0.1, 0.9)) / static_cast<Real>(n);
    Vec3 axis{rng.Normal(), rng.Normal(), rng.Normal()};
    axis = Normalized(axis);
    const Real turn = rng.Uniform(0.5, kPi), depth = rng.Uniform(-0.5, 0.5) * h.y;
    // harder levels turn the pieces more: level 1 not at all and at the depth of home (a drag in
    // the front view's plane is all it needs), middle levels about the front view's axis only,
    // the finest level about any axis and at any depth
    JigsawPose pose;
    Real y = p.home.y;
    if (finest) pose.rotation = RotationFromVector(axis * turn), y = c.y + depth;
    else if (pz.level > 1) pose.rotation = RotationFromVector(Vec3{0, 1, 0} * (turn - 0.5 * kPi));
    // the ring ellipse just outside the assembly's box, the piece's reach beyond it
    pose.position = Vec3{c.x + std::cos(a) * (h.x + reach), y, c.z + std::sin(a) * (h.z + reach)};
    b->poses_.push_back(pose);
  }
  return b;
}

int JigsawBoard::placed_count() const { return static_cast<int>(std::count(placed_.begin(), placed_.end(), 1)); }

Aabb JigsawBoard::WorldBox(int piece, const JigsawPose& pose) const {
  const JigsawPiece& p = piece < 0 ? puzzle_->frame : puzzle_->pieces[piece];
  Aabb box;
  for (int k = 0; k < 8; ++k)
    box.Add(Apply(pose, {k & 1 ? p.box_hi.x : p.box_lo.x, k & 2 ? p.box_hi.y : p.box_lo.y, k & 4 ? p.box_hi.z : p.box_lo.z}));
  return box;
}

bool JigsawBoard::Collides(int piece, const JigsawPose& pose) const {
  const JigsawPuzzle& pz = *puzzle_;
  const int frame = static_cast<int>(pz.pieces.size());
  const Aabb box = WorldBox(piece, pose);
  // a piece slides into its junctions: within half its extent of home, the pieces it joins (its
  // parent, the frame among them, and its children) do not stop it
  const JigsawPiece& p = pz.pieces[piece];
  const bool joining = Distance(pose.position, p.home) < 0.5 * p.extent;
  auto joins = [&](int j) { return joining && (p.parent == j || pz.pieces[j].parent == piece); };
  if (!(joining && p.parent < 0) && Overlap(box, WorldBox(-1, JigsawPose{pz.frame.home})) &&
      collision_->Collide(piece, pose, frame, JigsawPose{pz.frame.home}))
    return true;
  for (size_t j = 0; j < pz.pieces.size(); ++j) {
    if (!placed_[j] || static_cast<int>(j) == piece || joins(int(j))) continue;
    if (Overlap(box, WorldBox(int(j), poses_[j])) && collision_->Collide(piece, pose, int(j), poses_[j])) return true;
  }
  return false;
}

Real JigsawBoard::Clearance(int piece) const {
  const JigsawPuzzle& pz = *puzzle_;
  Real d = collision_->Distance(piece, poses_[piece], int(pz.pieces.size()), JigsawPose{pz.frame.home});
  for (size_t j = 0; j < pz.pieces.size(); ++j)
    if (placed_[j] && static_cast<int>(j) != piece)
      d = std::min(d, collision_->Distance(piece, poses_[piece], int(j), poses_[j]));
  return d;
}

namespace {
bool NearHome(const JigsawPiece& p, const JigsawPose& pose) {
  const Real tol = std::max(kJigsawSnapMinM, kJigsawSnapFraction * p.extent);
  return Distance(pose.position, p.home) <= tol &&
         RotationAngle(pose.rotation, {1, 0, 0, 0, 1, 0, 0, 0, 1}) <= kJigsawSnapAngle;
}
}  // namespace

bool JigsawBoard::Move(int piece, const JigsawPose& target) {
  if (placed_[piece]) return false;
  const JigsawPiece& p = puzzle_->pieces[piece];
  const JigsawPose from = poses_[piece];
  const Vec3 dv = target.position - from.position, dr = RelativeVector(from.rotation, target.rotation);
  // step: half the thinnest radius on the board, along the farthest-moving point
  Real thin = p.min_radius;
  for (const auto& q : puzzle_->pieces) thin = std::min(thin, q.min_radius);
  const Real step = std::max(0.2e-3, 0.5 * thin);
  const Real sweep = Length(dv) + Length(dr) * 0.5 * Length(p.box_hi - p.box_lo);
  const int n = std::max(1, static_cast<int>(std::ceil(sweep / step)));
  // a piece already cutting into another (released inside the snap zone, then pulled) may leave
  const bool stuck = Collides(piece, from);
  for (int i = 1; i <= n; ++i) {
    const Real f = static_cast<Real>(i) / n;
    JigsawPose at;
    at.position = from.position + dv * f;
    at.rotation = i == n ? target.rotation : Compose(from.rotation, RotationFromVector(dr * f));
    if (!stuck && !NearHome(p, at) && Collides(piece, at)) return false;
    poses_[piece] = at;
  }
  return true;
}

bool JigsawBoard::Put(int piece, const JigsawPose& pose) {
  if (placed_[piece]) return false;
  if (!NearHome(puzzle_->pieces[piece], pose) && Collides(piece, pose)) return false;
  poses_[piece] = pose;
  return true;
}

DropOutcome JigsawBoard::Drop(int piece) {
  if (placed_[piece]) return DropOutcome::Placed;
  const JigsawPiece& p = puzzle_->pieces[piece];
  if (NearHome(p, poses_[piece])) {
    poses_[piece] = JigsawPose{p.home};
    placed_[piece] = 1;
    return DropOutcome::Snapped;
  }
  // over the assembly (its centre inside the assembled tree's box): an attempt that missed
  const Vec3 c = poses_[piece].position;
  const Aabb& a = assembly_;
  const bool over = c.x >= a.lo.x && c.x <= a.hi.x && c.y >= a.lo.y && c.y <= a.hi.y && c.z >= a.lo.z && c.z <= a.hi.z;
  return over ? DropOutcome::Wrong : DropOutcome::Aside;
}

void JigsawBoard::PlaceAll() {
  for (size_t i = 0; i < poses_.size(); ++i) {
    poses_[i] = JigsawPose{puzzle_->pieces[i].home};
    placed_[i] = 1;
  }
}

int JigsawBoard::Pick(const Vec3& o, const Vec3& dir, Real* t_out) const {
  const Vec3 d = Normalized(dir);
  int best = -1;
  Real best_t = 1e300;
  auto test = [&](int index, const JigsawPiece& p, const JigsawPose& pose) {
    for (const auto& tri : p.mesh.triangles) {
      const Real t = RayTriangle(o, d, Apply(pose, p.mesh.vertices[tri[0]]), Apply(pose, p.mesh.vertices[tri[1]]),
                                 Apply(pose, p.mesh.vertices[tri[2]]));
      if (t > 0 && t < best_t) best_t = t, best = index;
    }
  };
  for (size_t i = 0; i < poses_.size(); ++i) test(static_cast<int>(i), puzzle_->pieces[i], poses_[i]);
  test(-2, puzzle_->frame, JigsawPose{puzzle_->frame.home});
  if (t_out) *t_out = best_t;
  return best;
}

}  // namespace sim
