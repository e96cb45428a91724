// World: the step pipeline (DESIGN.md, "One step of the simulation").
//
//   validate input -> sheath: insert / retract / roll each instrument -> composite layout (who is
//   where along the shared centreline; lead changes re-label the nodes) -> wall contacts (lumen
//   query per node, cached) -> implicit rod step (contact + friction inside) -> forces at the tip
//   and the sheath -> rupture and warnings -> output.
//
// All buffers are sized in Create; Step allocates nothing and reads no clock.
#include "sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "contact/wall_contact.h"
#include "device/rod.h"

namespace sim {

namespace {

constexpr Real kMinRodLength = 3e-3;  // the rod exists once the leading tip is this far in (unit: m)
constexpr int kMaxRuptures = 8;
constexpr Real kGripHold = 0.02;  // a grip slips under a load held this long (unit: s)
constexpr Real kGripRelease = 0.25;  // and counts as holding again after this long without a slip (unit: s)

// how far along a device (from its tip) its shape and soft tip reach: the range to refresh on the
// rod when its tip moves along it (unit: m)
Real ShapeExtent(const DeviceDesc& d) {
  Real e = 0.03;
  for (const TipArc& a : d.tip.arcs) e = std::max(e, a.to_mm * kMm + 0.005);
  for (const StiffnessSection& s : d.sections)
    if (s.from_mm * kMm < 0.2) e = std::max(e, std::min(s.to_mm * kMm, 0.2));
  return std::min(e, 0.25);
}

uint64_t Fnv(uint64_t h, const void* data, size_t n) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace

const char* EventKindName(EventKind k) {
  switch (k) {
    case EventKind::WallForceWarning: return "WallForceWarning";
    case EventKind::Rupture: return "Rupture";
    case EventKind::Blocked: return "Blocked";
  }
  return "";
}

struct World::Impl {
  explicit Impl(Rod r) : rod(std::move(r)) {}

  WorldDesc desc;
  const DeviceCatalog* catalog = nullptr;
  Rod rod;
  bool rod_built = false;
  int leader = -1;          // slot whose material the nodes are
  Real rod_insertion = 0;   // the rod's proximal s (= leader depth when last laid out)

  struct Slot {
    Real last_tip_u = -1, last_rel_roll = 0;
    Real over_rupture = 0;  // time the tip force has been above the rupture force (unit: s)
    Real over_warning = 0;  // time the tip force has been above the warning force (unit: s)
    Real over_grip = 0;     // time the sheath force has been above the hand's grip (unit: s)
    Real since_slip = 1e9;  // time since the grip last slipped (unit: s)
    Real below_warning = 0; // time the tip force has been below 80 % of the warning (unit: s)
    bool warned = false, blocked = false;
    Real extent = 0.03;
  };
  Slot slot[kMaxInstruments];

  CompositeSectionSource src;
  std::vector<LumenCache> caches;
  std::vector<int> node_segment;
  std::vector<RodContact> contacts;
  std::vector<Real> tmp_s;
  std::vector<Vec3> tmp_x;
  std::vector<Vec3> tmp_m1;
  RuptureSite ruptures[kMaxRuptures];
  int rupture_count = 0;
  int contact_count = 0;
  RodStepReport last_report;
  Real last_sheath_force = 0;  // axial force at the sheath after the last step (unit: N)
};

World::~World() = default;

Result<std::unique_ptr<World>> World::Create(const WorldDesc& desc, std::shared_ptr<const Anatomy> anatomy,
                                             const DeviceCatalog* catalog) {
  if (!anatomy) return MakeError(ErrorCode::InvalidArgument, "World::Create: no anatomy");
  if (!catalog) return MakeError(ErrorCode::InvalidArgument, "World::Create: no device catalog");
  if (!(desc.dt > 0 && desc.dt <= 0.01)) return MakeError(ErrorCode::InvalidArgument, "World::Create: dt must be in (0, 10 ms]");
  if (!(desc.warning_hold >= 0) || !(desc.rupture_hold >= 0))
    return MakeError(ErrorCode::InvalidArgument, "World::Create: warning_hold and rupture_hold must be >= 0 s");
  if (!(desc.rupture_tip_diameter > 0))
    return MakeError(ErrorCode::InvalidArgument, "World::Create: rupture_tip_diameter must be > 0");
  if (!(desc.wall_stiffness > 0)) return MakeError(ErrorCode::InvalidArgument, "World::Create: wall_stiffness must be > 0 N/m");
  if (!(desc.wall_yield > 0)) return MakeError(ErrorCode::InvalidArgument, "World::Create: wall_yield must be > 0");
  RodParams rp = desc.rod;
  rp.dt = desc.dt;
  if (!(rp.contact_stiffness > 0)) {
    rp.contact_stiffness = desc.wall_stiffness;
    rp.contact_yield = desc.wall_yield;
  }
  auto rod = Rod::Create(rp);
  if (!rod) return rod.error();
  std::unique_ptr<World> w(new World());
  w->anatomy_ = std::move(anatomy);
  w->impl_ = std::make_unique<Impl>(std::move(rod.value()));
  Impl& m = *w->impl_;
  m.desc = desc;
  m.desc.rod = rp;
  m.catalog = catalog;
  const int cap = rp.max_nodes + 1;
  m.caches.assign(cap, LumenCache{});
  m.node_segment.assign(cap, -1);
  m.contacts.assign(cap, RodContact{});
  m.tmp_s.assign(cap, 0);
  m.tmp_x.assign(cap, Vec3{});
  m.tmp_m1.assign(cap, Vec3{});
  return w;
}

// [SECTION] instruments ------------------------------------------------------------------------

// slots ordered from the outermost instrument inwards (largest outer diameter first)
static int NestingOrder(const InstrumentState* st, int* order) {
  int n = 0;
  for (int k = 0; k < kMaxInstruments; ++k)
    if (st[k].present) order[n++] = k;
  std::sort(order, order + n, [&](int a, int b) {
    const Real da = st[a].device->outer_diameter_mm, db = st[b].device->outer_diameter_mm;
    return da > db || (da == db && a < b);
  });
  return n;
}

// the composite's layers, outermost first, for the instruments inside the body: each one's tip
// in the shared coordinate u (from the leading tip) and its roll against the leader's; layer i is
// the instrument in slot slot_of[i]
static int BuildLayers(const InstrumentState* st, const int* order, int n_inst, int leader, CoaxialLayer* layers,
                       int* slot_of) {
  const Real lead = st[leader].depth;
  int nl = 0;
  for (int i = 0; i < n_inst; ++i) {
    const int k = order[i];
    if (st[k].depth <= 0) continue;
    slot_of[nl] = k;
    layers[nl++] = CoaxialLayer{st[k].device, lead - st[k].depth, lead + 1.0, st[k].roll - st[leader].roll};
  }
  return nl;
}

Status World::Insert(int slot, const std::string& device_id) {
  if (slot < 0 || slot >= kMaxInstruments)
    return MakeError(ErrorCode::InvalidArgument, "instrument slot " + std::to_string(slot) + " does not exist (0.." +
                                                     std::to_string(kMaxInstruments - 1) + ")");
  if (state_[slot].present)
    return MakeError(ErrorCode::InvalidArgument, "slot " + std::to_string(slot) + " already holds '" +
                                                     state_[slot].device->id + "'");
  const DeviceDesc* d = impl_->catalog->Find(device_id);
  if (!d) return MakeError(ErrorCode::NotFound, "no device '" + device_id + "' in the catalog");
  // it must nest with what is already in the sheath: each instrument inside the next larger one
  InstrumentState trial[kMaxInstruments];
  for (int k = 0; k < kMaxInstruments; ++k) trial[k] = state_[k];
  trial[slot].present = true;
  trial[slot].device = d;
  int order[kMaxInstruments];
  const int n = NestingOrder(trial, order);
  for (int i = 0; i + 1 < n; ++i) {
    const DeviceDesc* outer = trial[order[i]].device;
    const DeviceDesc* inner = trial[order[i + 1]].device;
    if (inner->outer_diameter_mm > outer->inner_diameter_mm + 1e-9) {
      char buf[320];
      std::snprintf(buf, sizeof buf, "'%s' (outer diameter %.2f mm) does not fit inside '%s' (lumen %.2f mm)",
                    inner->id.c_str(), inner->outer_diameter_mm, outer->id.c_str(), outer->inner_diameter_mm);
      return MakeError(ErrorCode::InvalidArgument, buf);
    }
  }
  InstrumentState& s = state_[slot];
  s = InstrumentState{};
  s.present = true;
  s.device = d;
  s.tip = anatomy_->AccessPoint();
  s.tip_direction = anatomy_->AccessDirection();
  // a new instrument enters with the roll of the one it slides over, so nothing jumps
  impl_->slot[slot] = Impl::Slot{};
  impl_->slot[slot].extent = ShapeExtent(*d);
  return Ok{};
}

Status World::Remove(int slot) {
  if (slot < 0 || slot >= kMaxInstruments || !state_[slot].present)
    return MakeError(ErrorCode::InvalidArgument, "no instrument in slot " + std::to_string(slot));
  if (state_[slot].depth > 1e-9)
    return MakeError(ErrorCode::InvalidArgument, "'" + state_[slot].device->id + "' is still " +
                                                     std::to_string(state_[slot].depth / kMm) +
                                                     " mm inside; withdraw it first");
  state_[slot] = InstrumentState{};
  return Ok{};
}

Status World::PlaceOnPath(const std::vector<std::string>& chain, const Real* depths, Real spacing) {
  Impl& m = *impl_;
  const VesselTreeDesc& tree = anatomy_->tree();
  // the path's polyline: each segment's centreline from where it leaves the one before
  std::vector<Vec3> path;
  int prev = -1;
  for (const std::string& name : chain) {
    const int seg = FindSegment(tree, name);
    if (seg < 0) return MakeError(ErrorCode::NotFound, "no segment '" + name + "' in " + tree.name);
    const SegmentGeometry& g = anatomy_->segments()[seg];
    if (prev < 0 ? seg != 0 : g.parent != prev)
      return MakeError(ErrorCode::InvalidArgument, "segment '" + name + "' does not continue the path (its parent is '" +
                                                       (g.parent >= 0 ? tree.segments[g.parent].name : "") + "')");
    if (!path.empty()) {
      size_t cut = 0;
      for (size_t i = 0; i < path.size(); ++i)
        if (LengthSq(path[i] - g.centerline.front()) < LengthSq(path[cut] - g.centerline.front())) cut = i;
      path.resize(cut);
    }
    path.insert(path.end(), g.centerline.begin(), g.centerline.end());
    prev = seg;
  }
  std::vector<Real> arc(path.size(), 0);
  for (size_t i = 1; i < path.size(); ++i) arc[i] = arc[i - 1] + Distance(path[i], path[i - 1]);
  auto at = [&](Real w) {
    w = std::clamp(w, 0.0, arc.back());
    size_t i = std::upper_bound(arc.begin(), arc.end(), w) - arc.begin();
    i = std::clamp<size_t>(i, 1, arc.size() - 1);
    const Real f = (w - arc[i - 1]) / std::max(arc[i] - arc[i - 1], 1e-12);
    return path[i - 1] * (1 - f) + path[i] * f;
  };
  // depths, the leader and the layers
  int leader = -1;
  for (int k = 0; k < kMaxInstruments; ++k) {
    if (!state_[k].present) continue;
    state_[k].depth = std::clamp(depths[k], 0.0, std::min(arc.back(), state_[k].device->length_mm * kMm));
    if (leader < 0 || state_[k].depth > state_[leader].depth) leader = k;
  }
  if (leader < 0 || state_[leader].depth < kMinRodLength)
    return MakeError(ErrorCode::InvalidArgument, "nothing is inserted far enough to place");
  const Real lead = state_[leader].depth;
  int order[kMaxInstruments];
  const int n_inst = NestingOrder(state_, order);
  CoaxialLayer layers[kMaxInstruments];
  int layer_slot[kMaxInstruments];
  const int nl = BuildLayers(state_, order, n_inst, leader, layers, layer_slot);
  m.src = CompositeSectionSource(layers, nl);
  if (spacing > 0) m.rod.SetSpacing(spacing, spacing, 0);
  // material stations from the tip at the rod's spacing, positions on the path
  int n = 0;
  Real s = 0;
  while (s < lead && n + 1 < m.rod.capacity()) {
    m.tmp_s[n] = s;
    m.tmp_x[n++] = at(lead - s);
    s += m.rod.TargetSpacing(s, 0);
  }
  m.tmp_s[n] = lead;
  m.tmp_x[n++] = at(0);
  RodBoundary b;
  b.position = anatomy_->AccessPoint();
  b.direction = anatomy_->AccessDirection();
  b.roll = state_[leader].roll;
  b.insertion = lead;
  if (auto st = m.rod.BuildFromPoints(m.src, m.tmp_s.data(), m.tmp_x.data(), n, b); !st) return st;
  m.rod_built = true;
  m.leader = leader;
  m.rod_insertion = lead;
  for (auto& c : m.caches) c.Reset();
  for (int i = 0; i < nl; ++i) {
    m.slot[layer_slot[i]].last_tip_u = layers[i].tip_u;
    m.slot[layer_slot[i]].last_rel_roll = layers[i].roll;
  }
  return Ok{};
}

// [SECTION] step -------------------------------------------------------------------------------

StepStatus World::Step(const StepInput& in, StepOutput& out) {
  Impl& m = *impl_;
  const Real dt = m.desc.dt;
  out.event_count = 0;
  auto emit = [&](EventKind kind, int slot, const Vec3& p, Real force, int segment) {
    if (out.event_count < kMaxEvents) out.events[out.event_count++] = Event{kind, slot, static_cast<Real>(steps_ + 1) * dt, p, force, segment};
  };

  // validate input before touching state
  for (int k = 0; k < kMaxInstruments; ++k) {
    const InstrumentCommand& c = in.instrument[k];
    if (!std::isfinite(c.push_velocity) || !std::isfinite(c.roll_rate) ||
        std::fabs(c.push_velocity) > m.desc.max_push_speed || std::fabs(c.roll_rate) > m.desc.max_roll_rate)
      return StepStatus::BadInput;
  }

  // sheath: each instrument's depth and roll, within its travel and behind a closed tip ahead of it
  int order[kMaxInstruments];
  const int n_inst = NestingOrder(state_, order);
  Real speed[kMaxInstruments] = {};  // insertion speed this step (unit: m/s)
  const Real lead_depth0 = m.leader >= 0 ? state_[m.leader].depth : 0;  // before this step's moves
  for (int i = 0; i < n_inst; ++i) {
    const int k = order[i];
    InstrumentState& s = state_[k];
    const InstrumentCommand& c = in.instrument[k];
    Real depth = s.depth + c.push_velocity * dt;
    // the instrument slips in the hand when the sheath has resisted with more than a grip holds
    // for kGripHold (a held load, not a one-step transient). The lead carries the rod's axial
    // force (positive resists insertion), and so does every instrument level with it: otherwise
    // two pushed together hand the lead to each other step by step and neither grip ever gives.
    Impl::Slot& sl = m.slot[k];
    const bool at_lead = m.leader >= 0 && s.depth >= lead_depth0 - 1e-9;  // the lead itself too
    const Real resist = at_lead ? m.last_sheath_force : 0;
    // (not while a shaped tip is pulled into the sheath: the rod model straightens it there with
    // transient forces far above the real introducer's, which the hand does not feel; a push
    // near the sheath slips like any other, or a device stopped early builds force without bound)
    const bool over = (c.push_velocity > 0 && resist > m.desc.max_hand_force) ||
                      (c.push_velocity < 0 && resist < -m.desc.max_hand_force && s.depth > sl.extent);
    // the time held over the grip decays as it builds, so a push hovering at the grip keeps
    // slipping; a slipping hand gives back: the instrument slides back in the fingers at the
    // push speed while the sheath force is above the grip (a held depth would keep a compressed
    // rod's force, far above any hand's, for as long as the push lasts)
    sl.over_grip = over ? sl.over_grip + dt : std::max(0.0, sl.over_grip - dt);
    const bool slips = over && sl.over_grip >= kGripHold;
    if (slips) depth = s.depth - c.push_velocity * dt;
    sl.since_slip = slips ? 0 : sl.since_slip + dt;
    Real hi = s.device->length_mm * kMm;
    if (i > 0 && state_[order[i - 1]].device->closed_tip) hi = std::min(hi, state_[order[i - 1]].depth);
    const Real clamped = std::clamp(depth, 0.0, hi);
    // (one Blocked while a push stays at the grip, not one per slip)
    const bool blocked = c.push_velocity != 0 && (clamped != depth || sl.since_slip < kGripRelease);
    if (blocked && !sl.blocked) emit(EventKind::Blocked, k, s.tip, 0, s.tip_segment);
    sl.blocked = blocked;
    speed[k] = (clamped - s.depth) / dt;
    s.depth = clamped;
    s.roll += c.roll_rate * dt;
  }

  // composite layout: the leading instrument and the layers along the shared coordinate u
  int leader = -1;
  for (int k = 0; k < kMaxInstruments; ++k) {
    if (!state_[k].present) continue;
    if (leader < 0 || state_[k].depth > state_[leader].depth ||
        (state_[k].depth == state_[leader].depth && k == m.leader))
      leader = k;
  }
  const Real lead_depth = leader >= 0 ? state_[leader].depth : 0;
  CoaxialLayer layers[kMaxInstruments];
  int layer_slot[kMaxInstruments];
  const int nl = leader >= 0 ? BuildLayers(state_, order, n_inst, leader, layers, layer_slot) : 0;
  m.src = CompositeSectionSource(layers, nl);
  RodBoundary boundary;
  boundary.mode = ProximalMode::Clamped;
  boundary.position = anatomy_->AccessPoint();
  boundary.direction = anatomy_->AccessDirection();
  boundary.roll = leader >= 0 ? state_[leader].roll : 0;
  boundary.insertion = lead_depth;

  if (lead_depth < kMinRodLength) {
    m.rod_built = false;
    m.leader = leader;
  } else if (!m.rod_built) {
    if (!m.rod.Build(m.src, 0, boundary)) return StepStatus::BadInput;
    m.rod_built = true;
    m.leader = leader;
    for (auto& c : m.caches) c.Reset();
  } else if (leader != m.leader) {
    // the lead passed to another instrument: re-label the nodes with its material coordinate,
    // keeping every position (distance from the sheath w = old insertion - s is what is shared)
    const int n = m.rod.node_count();
    const Real shift = lead_depth - m.rod_insertion;
    int out_n = 0;
    if (shift > 0) {
      // the new leader is ahead: new nodes in front of the first node, along its direction, each
      // at its material distance from it (the first node is at s = 0, see below, but measure)
      const Vec3 tip = m.rod.tip(), dir = m.rod.tip_direction();
      const Real ahead = shift + m.rod.material_s(0);
      const int extra = std::max(1, static_cast<int>(std::ceil(ahead / m.desc.rod.spacing_tip)));
      for (int e = 0; e < extra; ++e) {
        const Real s = ahead * e / extra;
        m.tmp_s[out_n] = s;
        m.tmp_x[out_n++] = tip + dir * (ahead - s);
      }
    }
    for (int i = 0; i < n && out_n < m.rod.capacity(); ++i) {
      const Real s = m.rod.material_s(i) + shift;
      if (s < 0) continue;  // beyond the new leader's tip: the old leader withdrew from there
      if (out_n == 0 && s > 1e-7 && i > 0) {
        // the new leader's tip lies between two old nodes: a node exactly there, so that the
        // rod starts at the tip (a first node behind it would be taken for the tip, and a later
        // lead change measured from it would build an edge far shorter than its rest length)
        const Real s0 = m.rod.material_s(i - 1) + shift;
        const Real w = s / (s - s0);
        m.tmp_s[out_n] = 0;
        m.tmp_x[out_n++] = m.rod.position(i) * (1 - w) + m.rod.position(i - 1) * w;
        if (s < 0.2 * m.desc.rod.spacing_tip) continue;  // too close to the new node: drop it
      }
      if (out_n > 0 && s <= m.tmp_s[out_n - 1] + 1e-7) continue;
      m.tmp_s[out_n] = s;
      m.tmp_x[out_n++] = m.rod.position(i);
    }
    // each new edge keeps the material frame of the old edge at its middle, turned by the roll of
    // the new leader relative to the old one (the shared frame is the leader's material frame):
    // the composite's twist state (a shaped catheter's curves settled in their plane, a wire's
    // tip turned inside a catheter) survives the re-labelling
    for (int j = 0, e = 0; j + 1 < out_n; ++j) {
      const Real mid = 0.5 * (m.tmp_s[j] + m.tmp_s[j + 1]) - shift;  // old material coordinate
      while (e + 2 < n && m.rod.material_s(e + 1) < mid) ++e;
      m.tmp_m1[j] = m.rod.material_m1(e);
    }
    const Real turn = state_[m.leader].roll - state_[leader].roll;  // material angle = -roll
    if (out_n < 2 || !m.rod.BuildFromPoints(m.src, m.tmp_s.data(), m.tmp_x.data(), out_n, boundary,
                                            m.tmp_m1.data(), turn)) {
      if (!m.rod.Build(m.src, 0, boundary)) return StepStatus::BadInput;
    }
    m.leader = leader;
    for (auto& c : m.caches) c.Reset();
  } else {
    m.rod.SetBoundary(boundary);
    // layers whose tip or roll moved along the rod: their stiffness and rest shape moved there
    for (int i = 0; i < nl; ++i) {
      const int k = layer_slot[i];
      const Real tip_u = layers[i].tip_u, rel = layers[i].roll;
      Impl::Slot& sl = m.slot[k];
      if (k != leader && (tip_u != sl.last_tip_u || rel != sl.last_rel_roll)) {
        const Real lo = std::min(tip_u, sl.last_tip_u < 0 ? tip_u : sl.last_tip_u) - 2e-3;
        const Real hi = std::max(tip_u, sl.last_tip_u) + sl.extent;
        m.rod.RefreshProperties(m.src, lo, hi);
      }
    }
  }
  for (int i = 0; i < nl; ++i) {
    m.slot[layer_slot[i]].last_tip_u = layers[i].tip_u;
    m.slot[layer_slot[i]].last_rel_roll = layers[i].roll;
  }

  out.sheath_force = 0;
  out.sheath_torque = 0;
  out.max_wall_force = 0;
  m.contact_count = 0;
  if (m.rod_built) {
    // wall contacts, then the implicit rod step with them
    if (m.desc.resample_every > 0 && steps_ % m.desc.resample_every == 0) m.rod.Resample(m.src);
    m.contact_count = FindWallContacts(anatomy_->lumen(), m.rod, m.desc.contact_margin, dt, m.ruptures, m.rupture_count,
                                       m.desc.rupture_radius, m.caches.data(), m.node_segment.data(),
                                       m.contacts.data(), static_cast<int>(m.contacts.size()));
    // the surface against the wall is the outermost layer there; where that is not the leading
    // instrument (whose material the nodes are), it slides relative to the nodes at the two
    // instruments' difference in insertion speed, along the rod toward the tip
    for (int c = 0; c < m.contact_count; ++c) {
      RodContact& ct = m.contacts[c];
      const int layer = m.src.Outermost(m.rod.material_s(ct.node));
      const int k = layer >= 0 ? layer_slot[layer] : leader;
      const Real rel = speed[k] - speed[leader];
      if (rel == 0) continue;
      const Vec3 distal = ct.node > 0 ? Normalized(m.rod.position(ct.node - 1) - m.rod.position(ct.node))
                                      : m.rod.tip_direction();
      ct.surface_slip = distal * rel;
    }
    // the hand slides and turns the instruments against the wall at its push speed and roll rate
    // (Coulomb friction then resists with mu N, see Rod::SetSlipFloor)
    Real push = 0, turn = 0;
    for (int k = 0; k < kMaxInstruments; ++k)
      if (state_[k].present) {
        push = std::max(push, std::fabs(in.instrument[k].push_velocity));
        turn = std::max(turn, std::fabs(in.instrument[k].roll_rate));
      }
    m.rod.SetSlipFloor(push);
    m.rod.SetRollSlipFloor(turn);
    m.last_report = m.rod.Step(m.src, m.contacts.data(), m.contact_count);
    m.rod_insertion = lead_depth;
    if (!m.last_report.ok) {
      ++steps_;
      time_ = static_cast<Real>(steps_) * dt;
      return StepStatus::Diverged;
    }
    out.sheath_force = m.last_report.axial_force;
    m.last_sheath_force = out.sheath_force;
    out.sheath_torque = m.last_report.torque;
    for (int i = 0; i < m.rod.node_count(); ++i) out.max_wall_force = std::max(out.max_wall_force, Length(m.rod.contact_force(i)));
  }

  // instruments' tips along the rod
  const int n = m.rod_built ? m.rod.node_count() : 0;
  for (int k = 0; k < kMaxInstruments; ++k) {
    InstrumentState& s = state_[k];
    if (!s.present) continue;
    s.leading = k == leader;
    if (n < 2 || s.depth <= 0) {
      s.tip = anatomy_->AccessPoint();
      s.tip_direction = anatomy_->AccessDirection();
      s.tip_wall_force = 0;
      s.tip_segment = 0;
      continue;
    }
    const Real u = lead_depth - s.depth;
    int i = 0;
    while (i + 1 < n - 1 && m.rod.material_s(i + 1) <= u) ++i;
    const Real s0 = m.rod.material_s(i), s1 = m.rod.material_s(i + 1);
    const Real w = s1 > s0 ? std::clamp((u - s0) / (s1 - s0), 0.0, 1.0) : 0;
    s.tip = m.rod.position(i) * (1 - w) + m.rod.position(i + 1) * w;
    s.tip_direction = Normalized(m.rod.position(i) - m.rod.position(i + 1));
    s.tip_wall_force = Length(m.rod.contact_force(w < 0.5 ? i : i + 1));
    // the segment the wall-contact pass found for the nearest node (a fresh query per tip costs
    // a full uncached lumen evaluation)
    s.tip_segment = k == leader ? m.node_segment[0] : m.node_segment[w < 0.5 ? i : i + 1];
  }

  // wall force at the leading tip: warning, then rupture when it is held
  if (leader >= 0 && n >= 2 && state_[leader].tip_segment >= 0) {
    InstrumentState& s = state_[leader];
    Impl::Slot& sl = m.slot[leader];
    const SegmentDesc& seg = anatomy_->tree().segments[s.tip_segment];
    const Real f = s.tip_wall_force;
    const Real scale = std::max(1.0, s.device->outer_diameter_mm * kMm / m.desc.rupture_tip_diameter);
    const Real warning = seg.warning_force_N * scale, rupture = seg.rupture_force_N * scale;
    // one warning per episode, once the force has been held above the warning force for
    // warning_hold; re-armed once it has stayed below 80 % for half a second
    sl.over_warning = f > warning ? sl.over_warning + dt : 0;
    if (sl.over_warning >= m.desc.warning_hold - 1e-9 && f > warning && !sl.warned) {
      sl.warned = true;
      emit(EventKind::WallForceWarning, leader, s.tip, f, s.tip_segment);
    }
    sl.below_warning = f < 0.8 * warning ? sl.below_warning + dt : 0;
    if (sl.below_warning >= 0.5) sl.warned = false;
    sl.over_rupture = f > rupture ? sl.over_rupture + dt : 0;
    if (sl.over_rupture >= m.desc.rupture_hold && m.rupture_count < kMaxRuptures) {
      m.ruptures[m.rupture_count++] = RuptureSite{s.tip, s.tip_segment};
      emit(EventKind::Rupture, leader, s.tip, f, s.tip_segment);
      sl.over_rupture = 0;
    }
  }

  ++steps_;
  time_ = static_cast<Real>(steps_) * dt;  // no drift from summing dt
  out.time = time_;
  for (int k = 0; k < kMaxInstruments; ++k) out.instrument[k] = state_[k];
  out.nodes = n;
  out.contacts = m.contact_count;
  return StepStatus::Ok;
}

// [SECTION] state ------------------------------------------------------------------------------

uint64_t World::StateHash() const {
  const Impl& m = *impl_;
  uint64_t h = 1469598103934665603ULL;
  h = Fnv(h, &time_, sizeof time_);
  h = Fnv(h, &steps_, sizeof steps_);
  for (const InstrumentState& s : state_) {
    h = Fnv(h, &s.present, sizeof s.present);
    h = Fnv(h, &s.depth, sizeof s.depth);
    h = Fnv(h, &s.roll, sizeof s.roll);
  }
  const int n = m.rod_built ? m.rod.node_count() : 0;
  h = Fnv(h, &n, sizeof n);
  for (int i = 0; i < n; ++i) {
    const Vec3& x = m.rod.position(i);
    const Vec3& v = m.rod.velocity(i);
    const Real s = m.rod.material_s(i);
    h = Fnv(h, &x, sizeof x);
    h = Fnv(h, &v, sizeof v);
    h = Fnv(h, &s, sizeof s);
    if (i + 1 < n) {
      const Real t = m.rod.twist(i);
      h = Fnv(h, &t, sizeof t);
    }
  }
  h = Fnv(h, &m.rupture_count, sizeof m.rupture_count);
  h = Fnv(h, &m.last_sheath_force, sizeof m.last_sheath_force);
  for (const auto& sl : m.slot) {
    h = Fnv(h, &sl.over_grip, sizeof sl.over_grip);
    h = Fnv(h, &sl.since_slip, sizeof sl.since_slip);
    h = Fnv(h, &sl.over_rupture, sizeof sl.over_rupture);
    h = Fnv(h, &sl.below_warning, sizeof sl.below_warning);
    h = Fnv(h, &sl.over_warning, sizeof sl.over_warning);
  }
  return h;
}

int World::node_count() const { return impl_->rod_built ? impl_->rod.node_count() : 0; }
Vec3 World::node(int i) const { return impl_->rod.position(i); }
Real World::node_u(int i) const { return impl_->rod.material_s(i); }

Vec3 World::node_contact_force(int i) const { return impl_->rod.contact_force(i); }
void World::edge_rolls(Real* out) const {
  if (node_count() >= 2) impl_->rod.EdgeRolls(out);
}

unsigned World::node_instruments(int i) const {
  const Real u = impl_->rod.material_s(i);
  const Real lead = impl_->leader >= 0 ? state_[impl_->leader].depth : 0;
  unsigned mask = 0;
  for (int k = 0; k < kMaxInstruments; ++k)
    if (state_[k].present && state_[k].depth > 0 && u >= lead - state_[k].depth - 1e-9) mask |= 1u << k;
  return mask;
}

}  // namespace sim
