#include "render/xray_patient.h"

#include <algorithm>
#include <cmath>

namespace app {

using sim::Vec3;

namespace {

constexpr double mm = sim::kMm, deg = sim::kDeg;
constexpr double kTrunkY = 25 * mm;  // the trunk's centre: the spine lies in its back third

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

// [SECTION] bone primitives ----------------------------------------------------------------------

// every primitive names its material (sim/xray_beam.h): soft tissue for the body, its fat, air
// (as missing tissue) and blood; cortical bone, at its mu's share of the cortex's excess, for
// cortex, marrow, cartilage and teeth
XrayEllipsoid Soft(XrayEllipsoid e) {
  e.material = Mat(Material::SoftTissue);
  return e;
}
XrayEllipsoid Bone(XrayEllipsoid e) {
  e.material = Mat(Material::CorticalBone);
  return e;
}
void Tag(std::vector<XrayTube>& tubes, size_t first, Material m) {
  for (size_t i = first; i < tubes.size(); ++i) tubes[i].material = Mat(m);
}

// a bone along a polyline: a cortical annulus `shell` thick round a marrow (cancellous) core,
// radius r[i] per piece (mitred, so a curved bone is one continuous tube)
void AddBone(const std::vector<Vec3>& p, const std::vector<double>& r, double shell, XrayAnatomy& xa,
             float cortical = mu::kCorticalExcess, float marrow = mu::kCancellousExcess) {
  if (p.size() < 2) return;
  const size_t m = p.size() - 1;
  std::vector<float> ro(m), ri(m), core(m), mc(m, cortical), mm_(m, marrow), zero(m, 0);
  for (size_t i = 0; i < m; ++i) {
    const double ri_i = r[std::min(i, r.size() - 1)];
    ro[i] = float(ri_i);
    ri[i] = float(std::max(0.0, ri_i - shell));
    core[i] = ri[i];
  }
  const size_t first = xa.bone_tubes.size();
  AddPolyline(p, ro, ri, mc, xa.bone_tubes);
  if (marrow != 0) AddPolyline(p, core, zero, mm_, xa.bone_tubes);
  Tag(xa.bone_tubes, first, Material::CorticalBone);
}

void AddBone(const std::vector<Vec3>& p, double r, double shell, XrayAnatomy& xa, float cortical = mu::kCorticalExcess,
             float marrow = mu::kCancellousExcess) {
  AddBone(p, std::vector<double>{r}, shell, xa, cortical, marrow);
}

// an ellipsoid with axes along the columns of (ax, ay, az) (unit vectors times semi-axes)
XrayEllipsoid Oriented(const Vec3& c, const Vec3& ax, const Vec3& ay, const Vec3& az, float m, float inner = 0) {
  XrayEllipsoid e = Ellipsoid(c, {1, 1, 1}, m, inner);
  e.ax = F(ax);
  e.ay = F(ay);
  e.az = F(az);
  return e;
}

// a soft-edged ellipsoid: three nested copies (100 %, 92 %, 84 % of the size) of a third of the
// attenuation each, so its border fades over ~15 % of its radius instead of ending at a chord
void AddSoft(const XrayEllipsoid& e, std::vector<XrayEllipsoid>& out) {
  for (float k : {1.0f, 0.92f, 0.84f}) {
    XrayEllipsoid s = e;
    s.ax = {e.ax.x * k, e.ax.y * k, e.ax.z * k};
    s.ay = {e.ay.x * k, e.ay.y * k, e.ay.z * k};
    s.az = {e.az.x * k, e.az.y * k, e.az.z * k};
    s.mu = e.mu / 3;
    out.push_back(s);
  }
}

// spine centre (the vertebral bodies' axis) in the AP plane at height z: behind the abdominal
// aorta, the thoracic aorta and (in the neck) the vertebral arteries, from the generator's
// layout (aorta on x = 0 at z = 0)
Vec3 SpineAt(double z, double z_arch) {
  double y;
  if (z < 130 * mm) y = 45 * mm;
  else if (z < z_arch) y = (45 + 23 * (z - 130 * mm) / (z_arch - 130 * mm)) * mm;
  else if (z < z_arch + 130 * mm) y = (68 - 48 * (z - z_arch) / (130 * mm)) * mm;
  else y = 20 * mm;
  return {0, y, z};
}

// [SECTION] layout -------------------------------------------------------------------------------

// One vertebra's size (mm) by level, from the quantitative anatomy of Panjabi et al. (cervical:
// Spine 1991;16:861; thoracic: Spine 1991;16:888; lumbar: Spine 1992;17:299), rounded: body
// width / depth / height, the disc below it, pedicle width / height / length, spinous process
// length and its downward slope, transverse process length.
struct Level {
  const char* name;
  double w, d, h, disc, pw, ph, pl, sl, slope_deg, tl;
};
const Level kLevels[] = {
    {"C3", 16, 15, 14, 5, 5.5, 7, 5, 16, 15, 10},   {"C4", 17, 15, 14, 5, 5.5, 7, 5, 16, 15, 10},
    {"C5", 17, 16, 13, 5, 5.5, 7, 5, 17, 15, 11},   {"C6", 18, 16, 13, 5, 5.5, 7, 5, 19, 15, 12},
    {"C7", 20, 16, 15, 5, 6, 7.5, 6, 30, 20, 15},   {"T1", 24, 16, 16, 4, 8, 9, 8, 34, 25, 18},
    {"T2", 25, 17, 17, 4, 7, 11, 10, 36, 35, 17},   {"T3", 26, 19, 18, 4, 5.5, 12, 10, 38, 45, 16},
    {"T4", 26, 21, 18, 4.5, 5, 12, 10, 40, 55, 15}, {"T5", 27, 23, 19, 4.5, 5, 12, 11, 40, 60, 14},
    {"T6", 28, 24, 19, 4.5, 5, 12, 11, 40, 60, 14}, {"T7", 29, 26, 20, 5, 5, 12, 11, 40, 60, 13},
    {"T8", 31, 27, 21, 5, 5.5, 13, 11, 38, 55, 12}, {"T9", 33, 28, 21, 5, 6, 13, 11, 36, 45, 11},
    {"T10", 35, 29, 22, 5.5, 6.5, 14, 12, 34, 35, 10}, {"T11", 38, 30, 23, 6, 7.5, 15, 12, 32, 25, 8},
    {"T12", 40, 30, 24, 8, 7.5, 15, 12, 30, 15, 8}, {"L1", 42, 30, 25, 10, 9, 15, 13, 30, 5, 15},
    {"L2", 44, 31, 26, 11, 9, 15, 13, 30, 5, 20},   {"L3", 46, 32, 26, 11, 10, 15, 13, 30, 5, 25},
    {"L4", 48, 33, 26, 12, 12, 15, 13, 30, 5, 22},  {"L5", 50, 35, 26, 12, 16, 14, 13, 28, 5, 20},
};
constexpr int kT1 = 5, kT4 = 8, kL1 = 17, kLevelCount = int(sizeof kLevels / sizeof kLevels[0]);

// a body habitus drawn once: slim, average or heavy trunk and its soft tissue (unit: m)
struct Habitus {
  double half_width = 150 * mm, half_depth = 105 * mm;  // the trunk's semi-axes at the chest
  double fat = 1;                                        // subcutaneous fat, times average
};

// where the patient's parts go, from the vessel tree: the aortic root's distal end places the
// heart, the arch the T4 level (the arch lies at T4, the sternal angle at T4-T5) and the
// shoulders; a coronary tree gets the chest, a neuro one the head
struct PatientLayout {
  Vec3 root{0, 0, 250 * mm};
  double z_arch = 320 * mm;
  double z_shoulder = 0, trunk_lo = -250 * mm;
  double level_z[kLevelCount] = {};  // each vertebral body's lower endplate
  Habitus hab;
};

PatientLayout LayOutPatient(const sim::Anatomy& anatomy, Jitter& j, XrayAnatomy& xa) {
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
  L.z_shoulder = L.z_arch + 60 * mm;
  // the spine stacked from T4's lower endplate (at the arch) both ways, each level seeded +-4 %
  const double scale = j.Around(1.0, 0.04);
  L.level_z[kT4] = L.z_arch - 8 * mm;
  for (int k = kT4 + 1; k < kLevelCount; ++k)
    L.level_z[k] = L.level_z[k - 1] - (kLevels[k].h + kLevels[k].disc) * mm * scale;
  for (int k = kT4 - 1; k >= 0; --k) L.level_z[k] = L.level_z[k + 1] + (kLevels[k + 1].h + kLevels[k].disc) * mm * scale;
  const double h = j.Next();
  L.hab.half_width = (140 + 30 * h) * mm;
  L.hab.half_depth = (95 + 25 * h) * mm;
  L.hab.fat = 0.6 + 1.0 * h;
  return L;
}

// The patient's stages below draw from one seeded stream (Jitter) in BuildPatient's order.

// [SECTION] soft tissue, lungs, heart ------------------------------------------------------------

void AddTrunk(const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  const double z_shoulder = L.z_shoulder, trunk_lo = L.trunk_lo;
  const Habitus& hb = L.hab;
  // trunk: soft tissue from the pelvis to the shoulders, an elliptic cylinder by habitus, its
  // outer shell the subcutaneous fat (~6 % less attenuating than muscle at 60 keV, GK)
  const Vec3 c{0, kTrunkY, (trunk_lo + z_shoulder) / 2};
  xa.body.push_back(Soft(Ellipsoid(c, {hb.half_width, hb.half_depth, (z_shoulder - trunk_lo) / 2}, mu::kSoftTissue)));
  const double fat = 12 * mm * hb.fat;
  xa.body.push_back(Soft(Ellipsoid(c, {hb.half_width, hb.half_depth, (z_shoulder - trunk_lo) / 2}, -0.06f * mu::kSoftTissue,
                              float(1 - fat / hb.half_depth))));
  // paravertebral muscles either side of the spine (erector spinae): a broad denser band
  for (int side : {-1, 1})
    xa.body.push_back(Soft(Ellipsoid({side * 45 * mm, 105 * mm, (trunk_lo + z_shoulder) / 2}, {40 * mm, 30 * mm, 280 * mm},
                                0.2f * mu::kSoftTissue)));
  // soft tissue that is not uniform: a few faint seeded lumps (fat and muscle differ by ~10 %)
  for (int k = 0; k < 16; ++k) {
    const Vec3 p{(2 * j.Next() - 1) * 110 * mm, (2 * j.Next() - 1) * 60 * mm, trunk_lo + j.Next() * (z_shoulder - trunk_lo)};
    const double r = (40 + 40 * j.Next()) * mm;
    xa.body.push_back(Soft(Ellipsoid(p, {r, r * 0.8, r * 1.3}, float((2 * j.Next() - 1) * 0.04 * mu::kSoftTissue))));
  }
}

// pulmonary vessels from each hilum: soft tissue (blood) in the lung's air, tapering outward
void AddLungMarkings(const Vec3& hilum, int side, Jitter& j, XrayAnatomy& xa) {
  const float blood = -mu::kAirInLung;
  for (int b = 0; b < 7; ++b) {
    const double az = (-70 + 140.0 * b / 6 + (2 * j.Next() - 1) * 10) * deg;  // fan up and down
    const double reach = j.Around(85, 0.2) * mm;
    std::vector<Vec3> pts;
    std::vector<float> r, ri, m;
    for (int i = 0; i <= 4; ++i) {
      const double f = i / 4.0;
      pts.push_back(hilum + Vec3{side * std::cos(az) * reach * f, (2 * j.Next() - 1) * 15 * mm * f, std::sin(az) * reach * f});
    }
    for (int i = 0; i < 4; ++i) {
      r.push_back(float((4.5 - 0.9 * i) * mm));
      ri.push_back(0);
      m.push_back(blood);
    }
    const size_t first = xa.bone_tubes.size();
    AddPolyline(pts, r, ri, m, xa.bone_tubes);
    Tag(xa.bone_tubes, first, Material::SoftTissue);
  }
}

void AddLungsAndHeart(const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  const Vec3 root = L.root;
  // lungs (air) above domed diaphragms, the right dome ~15 mm higher (the liver), the heart
  // between; each lung an ellipsoid whose lower surface is its hemidiaphragm's dome
  const Vec3 heart = root + Vec3{j.Around(28, 0.1) * mm, -18 * mm, -28 * mm};
  const double w = L.hab.half_width / (150 * mm);
  for (int side : {-1, 1}) {
    const double dome = side < 0 ? 0 : -15 * mm;  // right (x < 0) hemidiaphragm higher
    const Vec3 c{side * j.Around(84, 0.04) * mm * w, 28 * mm, heart.z + 45 * mm + dome};
    const Vec3 semi{j.Around(60, 0.05) * mm * w, 85 * mm, j.Around(145, 0.04) * mm};
    xa.body.push_back(Soft(Ellipsoid(c, semi, mu::kAirInLung)));
    AddLungMarkings(Vec3{side * 45 * mm, 20 * mm, heart.z + 50 * mm}, side, j, xa);
  }
  // heart: tissue where the lungs' air took it, the ventricles tilted down and to the left and
  // the atria above and to the right; soft-edged (a beating heart's border blurs over a pulse)
  for (int part = 0; part < 2; ++part) {
    const Vec3 c = part == 0 ? heart : heart + Vec3{-22 * mm, 15 * mm, 28 * mm};
    const double rx = j.Around(part == 0 ? 62 : 42, 0.06) * mm, ry = (part == 0 ? 60 : 40) * mm,
                 rz = j.Around(part == 0 ? 52 : 38, 0.06) * mm;
    const double a = (part == 0 ? 35 : 10) * deg;
    AddSoft(Soft(Oriented(c, Vec3{std::cos(a), 0, -std::sin(a)} * rx, Vec3{0, 1, 0} * ry, Vec3{std::sin(a), 0, std::cos(a)} * rz,
                     -mu::kAirInLung * (part == 0 ? 1.0f : 0.8f))),
            xa.body);
  }
}

// [SECTION] the spine ----------------------------------------------------------------------------

// one vertebra of kLevels[k] whose body's lower endplate is at z: the body (a cortical shell
// 1 mm round cancellous bone, dense endplates), pedicles (cortical rings end on in AP: the
// "eyes"), laminae meeting in the spinous process, transverse processes
void AddVertebra(int k, double z, const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  const Level& v = kLevels[k];
  const double h = v.h * mm, r = 0.25 * (v.w + v.d) * mm;
  const Vec3 c = SpineAt(z, L.z_arch);
  const Vec3 up{0, 0, 1};
  AddBone({c, c + up * h}, r, 1.0 * mm, xa);
  for (double e : {0.0, h - 1.2 * mm}) {  // endplates
    const size_t first = xa.bone_tubes.size();
    AddPolyline({c + up * e, c + up * (e + 1.2 * mm)}, {float(r - 0.5 * mm)}, {0}, {mu::kCorticalExcess * 0.8f}, xa.bone_tubes);
    Tag(xa.bone_tubes, first, Material::CorticalBone);
  }
  const Vec3 mid = c + up * (0.6 * h);
  const double pr = 0.25 * (v.pw + v.ph) * mm, pl = v.pl * mm;
  const double canal = (k < kT1 ? 14 : k < kL1 ? 16 : 18) * mm;  // canal depth, body to lamina
  for (int side : {-1, 1}) {
    const Vec3 p0 = mid + Vec3{side * (r - pr) * 0.8, r * 0.6, 0};
    const Vec3 p1 = p0 + Vec3{side * 2 * mm, pl + canal * 0.3, 0};
    AddBone({p0, p1}, pr, 1.6 * mm, xa);
    // lamina to the spinous process' base
    const Vec3 base = mid + Vec3{0, r + canal, -0.1 * h};
    AddBone({p1, base}, 3.0 * mm, 1.2 * mm, xa);
    // transverse process, backward and out (a thoracic one meets its rib's tubercle)
    const double tl = v.tl * mm;
    const Vec3 tp = p1 + Vec3{side * tl, k >= kT1 && k < kL1 ? 0.4 * tl : 0.05 * tl, 0};
    AddBone({p1, tp}, (k >= kL1 ? 4.0 : 3.5) * mm, 1.2 * mm, xa);
  }
  const Vec3 base = mid + Vec3{0, r + canal, -0.1 * h};
  const double sl = j.Around(v.sl, 0.06) * mm, a = v.slope_deg * deg;
  const Vec3 tip = base + Vec3{0, std::cos(a) * sl, -std::sin(a) * sl};
  AddBone({base, base + (tip - base) * 0.5, tip}, std::vector<double>{(k >= kL1 ? 5.0 : 3.5) * mm, 3.0 * mm}, 1.2 * mm, xa);
}

// the atlas (a ring round the dens) and the axis (its body with the dens rising into the ring)
void AddAtlasAxis(const PatientLayout& L, XrayAnatomy& xa) {
  const double z2 = L.level_z[0] + (kLevels[0].h + 5) * mm;  // C2's lower endplate
  const Vec3 c2 = SpineAt(z2, L.z_arch);
  AddBone({c2, c2 + Vec3{0, 0, 20 * mm}}, 8.5 * mm, 1.0 * mm, xa);
  AddBone({c2 + Vec3{0, 0, 20 * mm}, c2 + Vec3{0, 0, 33 * mm}}, 5 * mm, 1.0 * mm, xa);  // the dens
  AddBone({c2 + Vec3{0, 8 * mm, 12 * mm}, c2 + Vec3{0, 40 * mm, 8 * mm}}, 5 * mm, 1.2 * mm, xa);  // C2's large spine
  std::vector<Vec3> ring;
  for (int i = 0; i <= 12; ++i) {
    const double t = 2 * sim::kPi * i / 12;
    ring.push_back(c2 + Vec3{24 * mm * std::sin(t), 10 * mm + 20 * mm * -std::cos(t), 30 * mm});
  }
  AddBone(ring, 4.5 * mm, 1.2 * mm, xa);
}

void AddSpine(const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  // the lumbar spine only as far as the trunk goes, the cervical for a head
  const int top = xa.head ? 0 : kT1 - 1;
  for (int k = top; k < kLevelCount; ++k)
    if (L.level_z[k] > L.trunk_lo) AddVertebra(k, L.level_z[k], L, j, xa);
  if (xa.head) AddAtlasAxis(L, xa);
}

// [SECTION] ribs, clavicles, scapulae ------------------------------------------------------------

// rib n (1..12) from its head on T_n's body, over its transverse process' tip, round the chest
// wall (the posterior angle ~5 cm from the midline) and down to its anterior end 2-4 levels
// lower, where costal cartilage (faint) carries it to the sternum (ribs 1-7) or the costal
// margin (8-10); 11 and 12 float
void AddRib(int n, int side, const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  const int k = kT1 + n - 1;
  const double zh = L.level_z[k] + 0.7 * kLevels[k].h * mm;
  const Vec3 head = SpineAt(zh, L.z_arch) + Vec3{side * 0.25 * (kLevels[k].w + kLevels[k].d) * mm, 4 * mm, 0};
  // the chest wall's ellipse at this rib: narrow at the top, widest at ribs 7-8
  const double f8 = std::min(1.0, (n - 1) / 6.0), w = L.hab.half_width / (150 * mm);
  const double ax = (70 + 65 * std::sqrt(f8) - (n > 9 ? (n - 9) * 8 : 0)) * mm * w - 14 * mm * L.hab.fat;
  const double ay = (52 + 40 * std::sqrt(f8)) * mm * (L.hab.half_depth / (105 * mm)) - 10 * mm * L.hab.fat;
  const double y_back = head.y + 30 * mm, yc = y_back - ay;
  // angle round from the back: where the rib's bony end is
  const double end = (n == 1 ? 135 : n <= 7 ? 143 + 2 * n : n <= 10 ? 160 - 8 * (n - 7) : 110 - 15 * (n - 11)) * deg;
  const double start = std::asin(std::min(0.9, 45 * mm / ax));
  const double drop = j.Around(n == 1 ? 25 : n <= 8 ? 45 + 5 * n : 80 - 5 * (n - 8), 0.08) * mm;
  std::vector<Vec3> pts{head, head + Vec3{side * 22 * mm, 16 * mm, -2 * mm}};
  const int steps = 14;
  for (int i = 0; i <= steps; ++i) {
    const double f = double(i) / steps, th = start + (end - start) * f;
    pts.push_back({side * ax * std::sin(th), yc + ay * std::cos(th), zh - 4 * mm - drop * std::pow(f, 1.4)});
  }
  // a flat rib (~12 x 6 mm) as a tube ~9 mm round, thinner toward the front, 0.9 mm cortex
  std::vector<double> r;
  for (size_t i = 0; i + 1 < pts.size(); ++i) r.push_back((n == 1 ? 4.0 : 4.6 - 1.0 * double(i) / pts.size()) * mm);
  AddBone(pts, r, 0.9 * mm, xa);
  if (n > 10) return;
  // costal cartilage: on toward the sternum (rising again for the lower ribs), ~30 % of bone's
  // excess where partly calcified (GK)
  const Vec3 a = pts.back();
  const Vec3 sternum{side * (n <= 7 ? 14 : 40 + 12 * (n - 8)) * mm, yc - ay * 0.98, a.z + (n <= 7 ? -4 + 1.5 * n : 25) * mm};
  const size_t first = xa.bone_tubes.size();
  AddPolyline({a, (a + sternum) * 0.5 + Vec3{0, -4 * mm, 0}, sternum}, {float(5 * mm), float(5 * mm)}, {0, 0},
              {0.3f * mu::kCancellousExcess, 0.3f * mu::kCancellousExcess}, xa.bone_tubes);
  Tag(xa.bone_tubes, first, Material::CorticalBone);
}

void AddShoulderGirdle(const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  const double zs = L.level_z[kT1] + 10 * mm;  // the sternal notch, at T2's upper border
  const double w = L.hab.half_width / (150 * mm);
  for (int side : {-1, 1}) {
    // clavicle: an S from the manubrium out and up to the acromion, ~14 cm
    AddBone({{side * 22.0 * mm, -70 * mm, zs}, {side * 60.0 * mm, -72 * mm, zs + 10 * mm},
             {side * 110.0 * mm * w, -55 * mm, zs + 22 * mm}, {side * 150.0 * mm * w, -20 * mm, zs + 30 * mm}},
            6 * mm, 1.5 * mm, xa);
    // scapula: a thin plate on the back of ribs 2-7 (an ellipsoid of averaged bone), its lateral
    // border and spine as thicker bars, the glenoid and the humeral head at the shoulder
    const Vec3 sc{side * 95 * mm * w, 95 * mm, zs - 75 * mm};
    const double tilt = side * 30 * deg;
    xa.body.push_back(Bone(Oriented(sc, Vec3{std::cos(tilt), std::sin(tilt), 0} * (50 * mm), Vec3{-std::sin(tilt), std::cos(tilt), 0} * (6 * mm),
                               Vec3{0, 0, j.Around(75, 0.05) * mm}, 0.35f * mu::kCorticalExcess)));
    AddBone({sc + Vec3{side * 45 * mm * w, -25 * mm, 60 * mm}, sc + Vec3{side * 20 * mm, 0, -20 * mm}, sc + Vec3{-side * 5 * mm, 8 * mm, -75 * mm}},
            5 * mm, 1.5 * mm, xa);
    AddBone({sc + Vec3{-side * 45 * mm, 12 * mm, 45 * mm}, sc + Vec3{side * 55 * mm * w, -5 * mm, 60 * mm}}, 5 * mm, 1.5 * mm, xa);
    const Vec3 hum{side * 165 * mm * w, 5 * mm, zs - 5 * mm};
    xa.body.push_back(Bone(Ellipsoid(hum, {24 * mm, 24 * mm, 25 * mm}, mu::kCorticalExcess, 0.9f)));
    xa.body.push_back(Bone(Ellipsoid(hum, {22 * mm, 22 * mm, 23 * mm}, mu::kCancellousExcess)));
    // (the arms' shafts are left out: raised or beside the table, out of a cardiac field)
  }
}

void AddRibsAndClavicles(const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  for (int n = 1; n <= 12; ++n)
    for (int side : {-1, 1}) AddRib(n, side, L, j, xa);
  // the sternum (manubrium and body) in front, seen in the lateral view
  const double zs = L.level_z[kT1] + 10 * mm, front = kTrunkY - L.hab.half_depth + 18 * mm * L.hab.fat + 10 * mm;
  AddBone({{0, front, zs}, {0, front - 8 * mm, zs - 60 * mm}, {0, front - 14 * mm, zs - 170 * mm}},
          std::vector<double>{12 * mm, 10 * mm}, 1.5 * mm, xa);
  AddShoulderGirdle(L, j, xa);
}

// [SECTION] the head -----------------------------------------------------------------------------

// the cranial vault: outer and inner tables of cortical bone with the diploe between (~7 mm in
// all), the skull base's dense parts: the petrous ridges, the clivus, the sphenoid wings, the
// orbits' rims and the air of the sinuses
void AddSkull(const Vec3& c, Jitter& j, XrayAnatomy& xa) {
  const Vec3 s{j.Around(72, 0.03) * mm, j.Around(92, 0.03) * mm, 86 * mm};
  const double k1 = 1 - 2.0 * mm / s.x, k2 = 1 - 5.0 * mm / s.x, k3 = 1 - 7.0 * mm / s.x;
  const Vec3 cv = c + Vec3{0, 0, 8 * mm};  // the vault; the face hangs below its front
  xa.body.push_back(Bone(Ellipsoid(cv, s, mu::kCorticalExcess, float(k1))));
  xa.body.push_back(Bone(Ellipsoid(cv, s * k1, mu::kCancellousExcess, float(k2 / k1))));
  xa.body.push_back(Bone(Ellipsoid(cv, s * k2, mu::kCorticalExcess, float(k3 / k2))));
  // the petrous ridges: dense pyramids from the mastoids forward and inward to the clivus
  for (int side : {-1, 1}) {
    const double a = side * 45 * deg;
    const Vec3 p = c + Vec3{side * 32 * mm, 12 * mm, -38 * mm};
    xa.body.push_back(Bone(Oriented(p, Vec3{std::cos(a), -std::sin(a), 0} * (28 * mm), Vec3{std::sin(a), std::cos(a), 0} * (6.5 * mm),
                               Vec3{0.15, 0, 1} * (8 * mm), mu::kCorticalExcess)));
    // the greater sphenoid wing: the oblique line across the orbit in AP
    AddBone({c + Vec3{side * 20 * mm, -40 * mm, -30 * mm}, c + Vec3{side * 50 * mm, -25 * mm, -5 * mm}}, 3 * mm, 1.5 * mm, xa);
    // the orbit's rim: a ring ~38 x 35 mm at the front of the face
    std::vector<Vec3> rim;
    const Vec3 oc = c + Vec3{side * 33 * mm, -85 * mm, -25 * mm};
    for (int i = 0; i <= 12; ++i) {
      const double t = 2 * sim::kPi * i / 12;
      rim.push_back(oc + Vec3{19 * mm * std::cos(t), 4 * mm * std::sin(t), 17.5 * mm * std::sin(t)});
    }
    AddBone(rim, 3.5 * mm, 1.5 * mm, xa);
    // the orbit (fat, lighter than the brain) and the maxillary sinus below it (air)
    xa.body.push_back(Soft(Ellipsoid(oc + Vec3{0, 20 * mm, 0}, {16 * mm, 22 * mm, 15 * mm}, -0.1f * mu::kSoftTissue)));
    xa.body.push_back(Soft(Ellipsoid(oc + Vec3{-side * 2 * mm, 18 * mm, -32 * mm}, {14 * mm, 17 * mm, 15 * mm}, -mu::kSoftTissue)));
  }
  xa.body.push_back(Soft(Ellipsoid(c + Vec3{0, -88 * mm, 10 * mm}, {14 * mm, 8 * mm, 10 * mm}, -mu::kSoftTissue)));  // frontal sinus
  xa.body.push_back(Soft(Ellipsoid(c + Vec3{0, -60 * mm, -30 * mm}, {11 * mm, 20 * mm, 13 * mm}, -0.6f * mu::kSoftTissue)));  // ethmoid cells
  xa.body.push_back(Soft(Ellipsoid(c + Vec3{0, -20 * mm, -40 * mm}, {12 * mm, 11 * mm, 10 * mm}, -mu::kSoftTissue)));  // sphenoid sinus
  xa.body.push_back(Soft(Ellipsoid(c + Vec3{0, -75 * mm, -60 * mm}, {9 * mm, 22 * mm, 18 * mm}, -0.7f * mu::kSoftTissue)));  // nasal cavity
  // the clivus from the dorsum sellae down to the foramen magnum; the hard palate (a plate)
  AddBone({c + Vec3{0, -10 * mm, -30 * mm}, c + Vec3{0, 15 * mm, -62 * mm}}, 7 * mm, 2 * mm, xa);
  xa.body.push_back(Bone(Ellipsoid(c + Vec3{0, -75 * mm, -75 * mm}, {18 * mm, 25 * mm, 3 * mm}, mu::kCorticalExcess * 0.8f)));
}

// the mandible (a U of cortical bone round marrow, up its rami to the condyles before the ears)
// and 16 teeth per arch, each an enamel crown on a root set in the alveolar bone
void AddJawAndTeeth(const Vec3& c, Jitter& j, XrayAnatomy& xa) {
  const double z_occl = c.z - 92 * mm;
  std::vector<Vec3> jaw;
  jaw.push_back(c + Vec3{-50 * mm, -5 * mm, -45 * mm});  // right condyle
  for (int k = 0; k <= 12; ++k) {
    const double th = (-90 + 180.0 * k / 12) * deg;
    jaw.push_back({c.x + 46 * mm * std::sin(th), c.y - 35 * mm - 55 * mm * std::cos(th), z_occl - 22 * mm});
  }
  jaw.push_back(c + Vec3{50 * mm, -5 * mm, -45 * mm});  // left condyle
  std::vector<double> r(jaw.size() - 1, 6 * mm);
  r.front() = r.back() = 4.5 * mm;
  AddBone(jaw, r, 2.0 * mm, xa);
  // the maxilla's alveolar ridge above the upper teeth
  std::vector<Vec3> ridge;
  for (int k = 0; k <= 10; ++k) {
    const double th = (-85 + 170.0 * k / 10) * deg;
    ridge.push_back({c.x + 32 * mm * std::sin(th), c.y - 40 * mm - 50 * mm * std::cos(th), z_occl + 16 * mm});
  }
  AddBone(ridge, 7 * mm, 1.5 * mm, xa);
  for (int row = 0; row < 2; ++row) {
    const double dir = row == 0 ? 1 : -1;  // roots up in the maxilla, down in the mandible
    for (int k = 0; k < 16; ++k) {
      const double u = (k + 0.5) / 16 - 0.5;  // -0.5 right molar .. +0.5 left molar
      const double th = u * 170 * deg;
      const Vec3 p{c.x + 30 * mm * std::sin(th), c.y - 40 * mm - 50 * mm * std::cos(th), z_occl};
      const bool molar = std::fabs(u) > 0.3;
      const double cw = (molar ? 5.0 : 3.5) * mm;
      // the crown: an enamel cap ~1.5 mm thick over dentin (about cortical bone); the root below
      const Vec3 crown = p + Vec3{0, 0, dir * 4 * mm}, semi{j.Around(cw, 0.08), cw, 4.5 * mm};
      xa.body.push_back(Bone(Ellipsoid(crown, semi, mu::kEnamelExcess - mu::kCorticalExcess, float(1 - 1.5 * mm / cw))));
      xa.body.push_back(Bone(Ellipsoid(crown, semi, mu::kCorticalExcess)));
      xa.body.push_back(Bone(Ellipsoid(p + Vec3{0, 0, dir * 14 * mm}, {cw * 0.55, cw * 0.55, 7.5 * mm}, mu::kCorticalExcess * 0.8f)));
    }
  }
}

void AddHead(const PatientLayout& L, Jitter& j, XrayAnatomy& xa) {
  if (!xa.head) return;
  // neck and head tissue
  const double zn = L.z_arch + 60 * mm, zh = L.z_arch + 280 * mm;
  // (where the neck runs into the head their lens-shaped overlap is taken out once, or it would
  // count its tissue twice)
  xa.body.push_back(Soft(Ellipsoid({0, 10 * mm, zn + 80 * mm}, {58 * mm, 62 * mm, 95 * mm}, mu::kSoftTissue)));
  xa.body.push_back(Soft(Ellipsoid({0, 5 * mm, zn + 152 * mm}, {40 * mm, 45 * mm, 24 * mm}, -mu::kSoftTissue)));
  xa.body.push_back(Soft(Ellipsoid({0, -5 * mm, zh}, {78 * mm, 98 * mm, 92 * mm}, mu::kSoftTissue)));
  xa.body.push_back(Soft(Ellipsoid({0, -65 * mm, zh - 108 * mm}, {48 * mm, 40 * mm, 28 * mm}, mu::kSoftTissue)));  // chin and floor of mouth
  const Vec3 c{0, -5 * mm, zh};
  AddSkull(c, j, xa);
  AddJawAndTeeth(c, j, xa);
}

}  // namespace

void BuildPatient(const sim::Anatomy& anatomy, uint64_t seed, XrayAnatomy& xa) {
  Jitter j{seed * 0x2545F4914F6CDD1Dull + 1};
  const PatientLayout L = LayOutPatient(anatomy, j, xa);
  AddTrunk(L, j, xa);
  AddLungsAndHeart(L, j, xa);
  AddSpine(L, j, xa);
  AddRibsAndClavicles(L, j, xa);
  AddHead(L, j, xa);
}

}  // namespace app
