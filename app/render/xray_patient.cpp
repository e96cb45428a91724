#include "render/xray_patient.h"

#include <algorithm>
#include <cmath>

namespace app {

using sim::Vec3;

namespace {

// splitmix64: the patient's jitter, reproducible from the seed
struct Jitter {
  uint64_t s;
  double Next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return double((z ^ (z >> 31)) >> 11) / double(1ull << 53);
  }
  double Around(double v, double frac) { return v * (1 + frac * (2 * Next() - 1)); }
};

// a tube along z from z0 to z1 at (x, y)
void AddColumn(const Vec3& base, double height, double r_out, double r_in, float mu, std::vector<XrayTube>& out) {
  AddPolyline({base, base + Vec3{0, 0, height}}, {float(r_out)}, {float(r_in)}, {mu}, out);
}

// spine centre in the AP plane at height z: behind the abdominal aorta, the thoracic aorta and
// (in the neck) the vertebral arteries, from the generator's layout (aorta on x = 0 at z = 0)
Vec3 SpineAt(double z, double z_arch) {
  const double mm = sim::kMm;
  double y;
  if (z < 130 * mm) y = 45 * mm;
  else if (z < z_arch) y = (45 + 23 * (z - 130 * mm) / (z_arch - 130 * mm)) * mm;
  else if (z < z_arch + 130 * mm) y = (68 - 48 * (z - z_arch) / (130 * mm)) * mm;
  else y = 20 * mm;
  return {0, y, z};
}

// where the patient's parts go, from the vessel tree: the aortic root's distal end places the
// heart, the arch top the shoulders; a coronary tree gets the chest, a neuro one the head
struct PatientLayout {
  Vec3 root{0, 0, 250 * sim::kMm};
  double z_arch = 320 * sim::kMm;
  double z_shoulder = 0, trunk_lo = -250 * sim::kMm;
};

PatientLayout LayOutPatient(const sim::Anatomy& anatomy, XrayAnatomy& xa) {
  PatientLayout L;
  const auto& tree = anatomy.tree();
  bool coronary = false, neuro = false;
  for (size_t i = 0; i < tree.segments.size(); ++i) {
    const auto& seg = anatomy.segments()[i];
    if (seg.centerline.empty()) continue;
    if (tree.segments[i].name == "aortic root") L.root = seg.centerline.back();
    if (tree.segments[i].name == "aortic arch") L.z_arch = seg.centerline.front().z;
    coronary |= tree.segments[i].region == "coronary";
    neuro |= tree.segments[i].region == "neuro";
  }
  xa.chest = coronary || !neuro;
  xa.head = neuro;
  L.z_shoulder = L.z_arch + 60 * sim::kMm;
  return L;
}

// The patient's stages below draw from one seeded stream (Jitter) in BuildPatient's order.

void AddTrunk(const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  const double mm = sim::kMm, z_shoulder = L.z_shoulder, trunk_lo = L.trunk_lo;
  // trunk: soft tissue from the pelvis to the shoulders, an elliptic cylinder 30 x 21 cm
  xa.body.push_back(Ellipsoid({0, 10 * mm, (trunk_lo + z_shoulder) / 2}, {150 * mm, 105 * mm, (z_shoulder - trunk_lo) / 2},
                              mu::kSoftTissue));
  // soft tissue that is not uniform: a few faint seeded lumps (fat and muscle differ by ~10 %)
  for (int k = 0; k < 24; ++k) {
    const Vec3 c{(2 * j.Next() - 1) * 110 * mm, (2 * j.Next() - 1) * 60 * mm, trunk_lo + j.Next() * (z_shoulder - trunk_lo)};
    const double r = (40 + 40 * j.Next()) * mm;
    xa.body.push_back(Ellipsoid(c, {r, r * 0.8, r * 1.3}, float((2 * j.Next() - 1) * 0.04 * mu::kSoftTissue)));
  }
}

void AddLungsAndHeart(const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  const double mm = sim::kMm;
  const Vec3 root = L.root;
  // lungs (air) above domed diaphragms, the right dome higher (the liver), the heart between
  const Vec3 heart = root + Vec3{j.Around(28, 0.1) * mm, -18 * mm, -28 * mm};
  for (int side : {-1, 1}) {
    const double dome = side < 0 ? 0 : -12 * mm;  // right (x < 0) hemidiaphragm higher
    xa.body.push_back(Ellipsoid({side * j.Around(78, 0.04) * mm, 20 * mm, heart.z + 55 * mm + dome},
                                {j.Around(62, 0.05) * mm, 78 * mm, j.Around(135, 0.04) * mm}, mu::kAirInLung));
  }
  // heart: tissue where the lungs' air took it, the ventricles tilted down and to the left and
  // the atria above and to the right (two ellipsoids, so its shadow is not a disc)
  for (int part = 0; part < 2; ++part) {
    const Vec3 c = part == 0 ? heart : heart + Vec3{-22 * mm, 15 * mm, 28 * mm};
    XrayEllipsoid h = Ellipsoid(c, {1, 1, 1}, -mu::kAirInLung * (part == 0 ? 1.0f : 0.6f));
    const double rx = j.Around(part == 0 ? 62 : 42, 0.06) * mm, ry = (part == 0 ? 50 : 35) * mm,
                 rz = j.Around(part == 0 ? 52 : 38, 0.06) * mm;
    const double a = (part == 0 ? 35 : 10) * sim::kDeg;
    h.ax = F(Vec3{std::cos(a), 0, -std::sin(a)} * rx);
    h.ay = F(Vec3{0, 1, 0} * ry);
    h.az = F(Vec3{std::sin(a), 0, std::cos(a)} * rz);
    xa.body.push_back(h);
  }
}

void AddSpine(const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  const double mm = sim::kMm, z_arch = L.z_arch, z_shoulder = L.z_shoulder, trunk_lo = L.trunk_lo;
  // spine: vertebral bodies (cortical shell, cancellous core), discs between, posterior elements
  const double z_skull = xa.head ? z_arch + 230 * mm : z_shoulder + 120 * mm;
  double z = trunk_lo;
  while (z < z_skull) {
    const bool cervical = z > z_arch + 110 * mm, lumbar = z < 130 * mm;
    const double r = (cervical ? 9 : lumbar ? 22 : 17) * mm, h = j.Around(cervical ? 14 : lumbar ? 28 : 21, 0.06) * mm;
    const Vec3 c = SpineAt(z, z_arch);
    AddColumn(c, h, r, r - 1.5 * mm, mu::kCorticalExcess, xa.bone_tubes);
    AddColumn(c, h, r - 1.5 * mm, 0, mu::kCancellousExcess, xa.bone_tubes);
    const Vec3 mid = c + Vec3{0, 0, h / 2};
    for (int side : {-1, 1}) {
      xa.body.push_back(Ellipsoid(mid + Vec3{side * r * 0.7, r + 4 * mm, 0}, {4 * mm, 7 * mm, h * 0.35}, mu::kCorticalExcess));
      xa.body.push_back(Ellipsoid(mid + Vec3{side * (r + 10 * mm), r + 6 * mm, 0}, {11 * mm, 4 * mm, 4 * mm},
                                  mu::kCorticalExcess * 0.8f));
    }
    xa.body.push_back(Ellipsoid(mid + Vec3{0, r + 22 * mm, -h * 0.2}, {3.5 * mm, 12 * mm, h * 0.3}, mu::kCorticalExcess));
    z += h + (cervical ? 4 : 6) * mm;
  }
}

void AddRibsAndClavicles(const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  const double mm = sim::kMm, z_arch = L.z_arch, z_shoulder = L.z_shoulder;
  if (xa.chest || xa.head) {
    // ribs: from the transverse processes of the 12 thoracic vertebrae round the trunk, falling
    // toward the front; the upper ones short of the sternum
    for (int k = 0; k < 12; ++k) {
      const double zk = z_arch + 40 * mm - k * j.Around(24, 0.04) * mm;
      const Vec3 back = SpineAt(zk, z_arch);
      const double reach = (k < 1 ? 120 : k < 7 ? 160 : 130 - (k - 7) * 14) * sim::kDeg;  // angle round from the back
      const double ax = (60 + std::min(k, 6) * 12) * mm, ay = (60 + std::min(k, 5) * 8) * mm;
      const double drop = j.Around(55 + 4 * k, 0.08) * mm;
      for (int side : {-1, 1}) {
        std::vector<Vec3> pts;
        const int n = 18;
        for (int i = 0; i <= n; ++i) {
          const double f = double(i) / n, th = f * reach;
          // the rib leaves the spine sideways, then curves forward: an ellipse about a centre in front of the spine
          const Vec3 c{0, back.y - ay + 10 * mm, 0};
          pts.push_back(Vec3{side * (ax * std::sin(th) + 14 * mm * (1 - f)), c.y + ay * std::cos(th), zk - drop * f * f});
        }
        const size_t m = pts.size() - 1;
        AddPolyline(pts, std::vector<float>(m, float(5.5 * mm)), std::vector<float>(m, float(4.3 * mm)),
                    std::vector<float>(m, mu::kCorticalExcess), xa.bone_tubes);
      }
    }
    // clavicles
    for (int side : {-1, 1}) {
      std::vector<Vec3> pts{{side * 20.0 * mm, -60 * mm, z_shoulder - 25 * mm},
                            {side * 80.0 * mm, -50 * mm, z_shoulder - 10 * mm},
                            {side * 140.0 * mm, 0, z_shoulder}};
      AddPolyline(pts, {float(7 * mm), float(7 * mm)}, {float(4 * mm), float(4 * mm)},
                  {mu::kCorticalExcess, mu::kCorticalExcess}, xa.bone_tubes);
    }
  }
}

void AddHead(const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  const double mm = sim::kMm, z_arch = L.z_arch;
  if (xa.head) {
    // neck and head tissue, the skull a shell 7 mm thick, the dense petrous ridges at its base
    const double zn = z_arch + 60 * mm, zh = z_arch + 280 * mm;
    xa.body.push_back(Ellipsoid({0, 10 * mm, zn + 80 * mm}, {60 * mm, 62 * mm, 95 * mm}, mu::kSoftTissue));
    xa.body.push_back(Ellipsoid({0, -5 * mm, zh}, {78 * mm, 98 * mm, 92 * mm}, mu::kSoftTissue));
    xa.body.push_back(Ellipsoid({0, -5 * mm, zh}, {j.Around(73, 0.03) * mm, j.Around(93, 0.03) * mm, 87 * mm},
                                mu::kCorticalExcess, 0.92f));
    for (int side : {-1, 1}) {
      XrayEllipsoid p = Ellipsoid({side * 32.0 * mm, 5 * mm, zh - 40 * mm}, {1, 1, 1}, mu::kCorticalExcess * 1.3f);
      const double a = side * 40 * sim::kDeg;
      p.ax = F(Vec3{std::cos(a), std::sin(a), 0} * (30 * mm));
      p.ay = F(Vec3{-std::sin(a), std::cos(a), 0} * (9 * mm));
      p.az = F(Vec3{0, 0, 9 * mm});
      xa.body.push_back(p);
    }
    // teeth on two arches and the mandible below them
    for (int row = 0; row < 2; ++row) {
      const double zt = zh - (row ? 78 : 62) * mm;
      for (int k = 0; k < 14; ++k) {
        const double th = (-78 + 12 * k) * sim::kDeg;
        const Vec3 c{28 * mm * std::sin(th), -40 * mm - 34 * mm * std::cos(th), zt};
        xa.body.push_back(Ellipsoid(c, {j.Around(3.5, 0.1) * mm, 4 * mm, 8 * mm}, mu::kEnamelExcess));
      }
    }
    std::vector<Vec3> jaw;
    for (int k = 0; k <= 12; ++k) {
      const double th = (-95 + 190.0 * k / 12) * sim::kDeg;
      jaw.push_back({44 * mm * std::sin(th), -30 * mm - 42 * mm * std::cos(th),
                     zh - 95 * mm + 30 * mm * std::pow(std::fabs(std::sin(th)), 3)});
    }
    AddPolyline(jaw, std::vector<float>(12, float(8 * mm)), std::vector<float>(12, float(5 * mm)),
                std::vector<float>(12, mu::kCorticalExcess), xa.bone_tubes);
  }
}

}  // namespace

void BuildPatient(const sim::Anatomy& anatomy, uint64_t seed, XrayAnatomy& xa) {
  Jitter j{seed * 0x2545F4914F6CDD1Dull + 1};
  const PatientLayout L = LayOutPatient(anatomy, xa);
  AddTrunk(L, j, xa);
  AddLungsAndHeart(L, j, xa);
  AddSpine(L, j, xa);
  AddRibsAndClavicles(L, j, xa);
  AddHead(L, j, xa);
}

}  // namespace app
