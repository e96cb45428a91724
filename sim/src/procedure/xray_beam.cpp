// Tube spectrum, material attenuation per energy bin, detector response and AEC (xray_beam.h).
//
// Mass attenuation coefficients mu/rho (cm^2/g) are NIST's: J. H. Hubbell and S. M. Seltzer,
// "Tables of X-Ray Mass Attenuation Coefficients and Mass Energy-Absorption Coefficients"
// (NIST Standard Reference Database 126, version 1.4, 2004), Table 3 (elements) and Table 4
// (ICRU-44 soft tissue, cortical bone, water; air's mu_en/rho), at their 15-150 keV grid points
// with the K edges as two rows (below, above). Where the tables here do not hold an element the
// row says how it is derived from its neighbour (photoelectric ~ Z^4 / A at the same energy, the
// K edge moved to the element's own): Ti from Cr, Co between Fe and Ni, Pt from Au, Ta from W,
// Ba from I; each within ~5-10 % of NIST in 20-100 keV (docs/xray.md).
#include "sim/xray_beam.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace sim::xray {

namespace {

struct Row {
  double kev, mu_rho;  // cm^2/g
};

// [SECTION] tables (keV, cm^2/g) -----------------------------------------------------------------

// NIST Table 3, Z = 1, 6, 7, 8, 16
constexpr Row kH[] = {{15, 0.3764}, {20, 0.3695}, {30, 0.3570}, {40, 0.3458}, {50, 0.3355},
                      {60, 0.3260}, {80, 0.3091}, {100, 0.2944}, {150, 0.2651}};
constexpr Row kC[] = {{15, 0.8071}, {20, 0.4420}, {30, 0.2562}, {40, 0.2076}, {50, 0.1871},
                      {60, 0.1753}, {80, 0.1610}, {100, 0.1514}, {150, 0.1347}};
constexpr Row kN[] = {{15, 1.236}, {20, 0.6178}, {30, 0.3066}, {40, 0.2288}, {50, 0.1980},
                      {60, 0.1817}, {80, 0.1639}, {100, 0.1529}, {150, 0.1353}};
constexpr Row kO[] = {{15, 1.836}, {20, 0.8651}, {30, 0.3779}, {40, 0.2585}, {50, 0.2132},
                      {60, 0.1907}, {80, 0.1678}, {100, 0.1551}, {150, 0.1361}};
constexpr Row kS[] = {{15, 15.50}, {20, 6.708}, {30, 2.113}, {40, 0.9872}, {50, 0.5849},
                      {60, 0.4053}, {80, 0.2585}, {100, 0.2020}, {150, 0.1506}};
// NIST Table 3, Z = 13 (Al), 24 (Cr), 26 (Fe), 28 (Ni), 29 (Cu)
constexpr Row kAl[] = {{15, 7.955}, {20, 3.441}, {30, 1.128}, {40, 0.5685}, {50, 0.3681},
                       {60, 0.2778}, {80, 0.2018}, {100, 0.1704}, {150, 0.1378}};
constexpr Row kCr[] = {{15, 45.71}, {20, 20.38}, {30, 6.434}, {40, 2.856}, {50, 1.550},
                       {60, 0.9639}, {80, 0.4905}, {100, 0.3166}, {150, 0.1788}};
constexpr Row kFe[] = {{15, 57.08}, {20, 25.68}, {30, 8.176}, {40, 3.629}, {50, 1.958},
                       {60, 1.205}, {80, 0.5952}, {100, 0.3717}, {150, 0.1964}};
constexpr Row kNi[] = {{15, 70.81}, {20, 32.20}, {30, 10.34}, {40, 4.600}, {50, 2.474},
                       {60, 1.512}, {80, 0.7306}, {100, 0.4440}, {150, 0.2208}};
constexpr Row kCu[] = {{15, 74.05}, {20, 33.79}, {30, 10.92}, {40, 4.862}, {50, 2.613},
                       {60, 1.593}, {80, 0.7630}, {100, 0.4584}, {150, 0.2217}};
// NIST Table 3, Z = 53 (I, K edge 33.1694 keV), 74 (W, K 69.525), 79 (Au, K 80.7249)
constexpr Row kI[] = {{15, 55.12}, {20, 25.43}, {30, 8.561}, {33.1694, 6.553}, {33.1694, 35.82}, {40, 22.10},
                      {50, 12.32}, {60, 7.579}, {80, 3.510}, {100, 1.942}, {150, 0.6978}};
constexpr Row kW[] = {{15, 138.9}, {20, 65.73}, {30, 22.73}, {40, 10.67}, {50, 5.949}, {60, 3.713},
                      {69.525, 2.552}, {69.525, 11.23}, {80, 7.810}, {100, 4.438}, {150, 1.581}};
constexpr Row kAu[] = {{15, 163.7}, {20, 78.83}, {30, 27.52}, {40, 12.98}, {50, 7.256}, {60, 4.528},
                       {80, 2.185}, {80.7249, 2.137}, {80.7249, 8.904}, {100, 5.158}, {150, 1.860}};
// Pt (Z 78, K edge 78.395 keV): Au x (78/79)^4 x A_Au/A_Pt = 0.960, the edge at Pt's own with Au's jump ratio (4.17)
constexpr Row kPt[] = {{15, 157.2}, {20, 75.68}, {30, 26.42}, {40, 12.46}, {50, 6.966}, {60, 4.347},
                       {78.395, 2.208}, {78.395, 9.20}, {80, 8.73}, {100, 4.952}, {150, 1.786}};
// Ta (Z 73, K edge 67.416 keV): W x (73/74)^4 x A_W/A_Ta = 0.962, the edge at Ta's own with W's jump ratio (4.40)
constexpr Row kTa[] = {{15, 133.6}, {20, 63.23}, {30, 21.87}, {40, 10.26}, {50, 5.723}, {60, 3.572},
                       {67.416, 2.659}, {67.416, 11.70}, {69.525, 10.80}, {80, 7.513}, {100, 4.269}, {150, 1.521}};
// Ba (Z 56, K edge 37.441 keV): I x (56/53)^4 x A_I/A_Ba = 1.152 below the edge, I's jump ratio (5.47) and slope above
constexpr Row kBa[] = {{15, 63.5}, {20, 29.3}, {30, 9.86}, {37.441, 5.47}, {37.441, 29.9}, {40, 25.1},
                       {50, 14.0}, {60, 8.5}, {80, 4.0}, {100, 2.24}, {150, 0.80}};
// CsI (NIST Table 4: Cs K edge 35.9846, I K edge 33.1694 keV)
constexpr Row kCsI[] = {{15, 58.15}, {20, 26.86}, {30, 9.045}, {33.1694, 6.923}, {33.1694, 21.22}, {35.9846, 17.19},
                        {35.9846, 30.27}, {40, 22.97}, {50, 12.87}, {60, 7.921}, {80, 3.677}, {100, 2.035}, {150, 0.7290}};
// NIST Table 4: ICRU-44 soft tissue (1.06), cortical bone (1.92), liquid water (1.00)
constexpr Row kSoft[] = {{15, 1.699}, {20, 0.8230}, {30, 0.3790}, {40, 0.2688}, {50, 0.2264},
                         {60, 0.2048}, {80, 0.1823}, {100, 0.1693}, {150, 0.1492}};
constexpr Row kBone[] = {{15, 9.032}, {20, 4.001}, {30, 1.331}, {40, 0.6655}, {50, 0.4242},
                         {60, 0.3148}, {80, 0.2229}, {100, 0.1855}, {150, 0.1480}};
constexpr Row kWater[] = {{15, 1.673}, {20, 0.8096}, {30, 0.3756}, {40, 0.2683}, {50, 0.2269},
                          {60, 0.2059}, {80, 0.1837}, {100, 0.1707}, {150, 0.1505}};
// NIST Table 4: dry air, mu_en/rho (for kerma)
constexpr Row kAirEn[] = {{15, 1.334}, {20, 0.5389}, {30, 0.1537}, {40, 0.06833}, {50, 0.04098},
                          {60, 0.03041}, {80, 0.02407}, {100, 0.02325}, {150, 0.02496}};

// log-log interpolation; at an edge (two rows of one energy) the row above applies from it on
template <size_t N>
double Interp(const Row (&t)[N], double kev) {
  kev = std::clamp(kev, t[0].kev, t[N - 1].kev);
  size_t i = 0;
  while (i + 2 < N && !(kev < t[i + 1].kev)) ++i;
  if (t[i + 1].kev <= t[i].kev) ++i;  // at an edge row pair: the segment above it
  if (i + 1 >= N) return t[N - 1].mu_rho;
  const double f = std::log(kev / t[i].kev) / std::log(t[i + 1].kev / t[i].kev);
  return std::exp(std::log(t[i].mu_rho) + f * std::log(t[i + 1].mu_rho / t[i].mu_rho));
}

double Ti(double e) { return 0.767 * Interp(kCr, e); }  // (22/24)^4 x A_Cr/A_Ti
double Co(double e) { return std::sqrt(Interp(kFe, e) * Interp(kNi, e)); }
// nylon-6 (C6H11NO by mass: H 0.098, C 0.637, N 0.124, O 0.141), the plain polymer of jackets
double Nylon(double e) {
  return 0.098 * Interp(kH, e) + 0.637 * Interp(kC, e) + 0.124 * Interp(kN, e) + 0.141 * Interp(kO, e);
}
double BaSO4(double e) { return 0.5885 * Interp(kBa, e) + 0.1374 * Interp(kS, e) + 0.2742 * Interp(kO, e); }

// linear attenuation (1/cm)
double MuPerCm(Material m, double e) {
  const double soft = 1.06 * Interp(kSoft, e);
  switch (m) {
    case Material::SoftTissue: return soft;
    case Material::CorticalBone: return 1.92 * Interp(kBone, e) - soft;
    case Material::Iodine350: return 0.35 * Interp(kI, e);  // the solvent ~ the blood it replaces
    case Material::Nitinol: return 6.45 * (0.559 * Interp(kNi, e) + 0.441 * Ti(e)) - soft;
    case Material::StainlessSteel:
      return 7.9 * (0.72 * Interp(kFe, e) + 0.18 * Interp(kCr, e) + 0.10 * Interp(kNi, e)) - soft;
    case Material::PlatinumIridium: return 21.55 * Interp(kPt, e) - soft;  // Ir 10 % as Pt (Z 77 vs 78)
    case Material::CobaltChromium:
      return 9.1 * (0.51 * Co(e) + 0.20 * Interp(kCr, e) + 0.15 * Interp(kW, e) + 0.10 * Interp(kNi, e) +
                    0.04 * Interp(kFe, e)) - soft;
    case Material::Tantalum: return 16.6 * Interp(kTa, e) - soft;
    case Material::Tungsten: return 19.3 * Interp(kW, e) - soft;
    case Material::Gold: return 19.3 * Interp(kAu, e) - soft;
    case Material::TungstenPolymer: return 2.7 * Interp(kW, e) + 0.86 * 1.14 * Nylon(e) - soft;
    case Material::BariumPolymer: return 0.4 * BaSO4(e) + 0.91 * 1.14 * Nylon(e) - soft;
    case Material::Water: return Interp(kWater, e);
    case Material::Count: break;
  }
  return 0;
}

// [SECTION] the spectrum -----------------------------------------------------------------------

constexpr double kEmin = 15;       // keV: below it 3 mm Al passes nothing
constexpr double kStep = 1;        // keV per sample
constexpr double kCsIMass = 0.2;      // g/cm^2: 600 um CsI:Tl at 75 % packing (GK)
constexpr double kJPerKeV = 1.602176634e-16;

struct Sample {
  double e, n;  // keV, photons (relative) after the filtration
};

// Kramers (1923): thick-target bremsstrahlung photons per keV ~ (kVp - E) / E; tungsten K lines
// (Ka2 58.0, Ka1 59.3, Kb 67.2 keV, 0.58 : 1 : 0.33) above the 69.5 keV edge, their yield rising
// as (kV / 69.5 - 1)^1.63 (Green & Cosslett 1968) scaled to ~12 % of the photons above 50 keV at
// 80 kVp (GK); then the filtration's exp(-mu t)
std::vector<Sample> Spectrum(const Technique& t) {
  std::vector<Sample> s;
  double total = 0;
  for (double e = kEmin + 0.5 * kStep; e < t.kvp; e += kStep) {
    const double n = (t.kvp - e) / e;
    s.push_back({e, n});
    total += n;
  }
  if (t.kvp > 69.525) {
    const double k = 0.3 * std::pow(t.kvp / 69.525 - 1, 1.63) * total / 1.91;
    for (auto [e, w] : {std::pair{58.0, 0.58}, {59.3, 1.0}, {67.2, 0.33}})
      for (Sample& x : s)
        if (std::fabs(x.e - e) <= 0.5 * kStep) x.n += k * w;
  }
  for (Sample& x : s)
    x.n *= std::exp(-(Interp(kAl, x.e) * 2.699 * t.al_mm * 0.1 + Interp(kCu, x.e) * 8.96 * t.cu_mm * 0.1));
  return s;
}

double Eta(double e) { return 1 - std::exp(-Interp(kCsI, e) * kCsIMass); }

constexpr double kEdges[kBins + 1] = {kEmin, 33.1694, 45, 60, 1e9};

int BinOf(double e) {
  int b = 0;
  while (b + 1 < kBins && e >= kEdges[b + 1]) ++b;
  return b;
}

// relative tube output (kerma at 1 m per mAs up to a constant) of a technique
double RelativeOutput(const Technique& t, double* fluence_per_kerma) {
  const std::vector<Sample> s = Spectrum(t);
  double kerma = 0, n = 0;
  for (const Sample& x : s) {
    kerma += x.n * x.e * kJPerKeV * Interp(kAirEn, x.e) * 0.1;  // Gy per photon/m^2
    n += x.n;
  }
  if (fluence_per_kerma) *fluence_per_kerma = kerma > 0 ? n / kerma : 0;
  // per unit tube current: Kramers' (kVp - E) / E photons already integrate to ~ Z kVp^2 / 2 of energy
  return kerma;
}

}  // namespace

const char* MaterialName(Material m) {
  static const char* names[kMaterials] = {"soft tissue", "cortical bone", "iodine 350 mgI/mL", "nitinol",
                                          "stainless steel", "platinum-iridium", "cobalt-chromium", "tantalum",
                                          "tungsten", "gold", "tungsten-loaded polymer", "barium-loaded polymer",
                                          "water"};
  return int(m) < kMaterials ? names[int(m)] : "?";
}

Real MuAt(Material m, Real kev) { return MuPerCm(m, kev) * 100; }
Real Mu60(Material m) { return MuAt(m, 60); }

Technique Aec(Real water_eq, bool cine) {
  Technique t;
  const double cm = water_eq * 100;
  t.kvp = std::clamp(65 + 1.8 * (cm - 15), 60.0, 110.0);
  t.cu_mm = cine ? 0.1 : 0.2;
  t.al_mm = 3.0;
  t.pulse_ms = cine ? 6 : 8;
  t.water_eq = water_eq;
  return t;
}

Beam MakeBeam(const Technique& t) {
  Beam b;
  b.tech = t;
  const std::vector<Sample> s = Spectrum(t);
  std::array<double, kBins> sig{}, sq{}, wsum{};
  std::array<std::array<double, kBins>, kMaterials> mu{};
  double signal = 0, detected = 0, photons = 0, mean_e = 0;
  std::array<double, kBins> emean{};
  for (const Sample& x : s) {
    const double eta = Eta(x.e), d = x.n * eta, w_open = d * x.e;
    const int k = BinOf(x.e);
    sig[k] += w_open;
    sq[k] += d * x.e * x.e;
    signal += w_open;
    detected += d;
    photons += x.n;
    mean_e += x.n * x.e;
    // within a bin, each material's mu weighted by the signal behind the patient
    const double w = w_open * std::exp(-MuPerCm(Material::Water, x.e) * t.water_eq * 100);
    wsum[k] += w;
    emean[k] += w * x.e;
    for (int m = 0; m < kMaterials; ++m) mu[m][k] += w * MuPerCm(Material(m), x.e) * 100;
  }
  for (int k = 0; k < kBins; ++k) {
    b.edge_lo[k] = float(kEdges[k]);
    b.edge_hi[k] = float(std::min(kEdges[k + 1], t.kvp));
    b.signal[k] = float(signal > 0 ? sig[k] / signal : 0);
    b.signal_sq[k] = float(signal > 0 ? sq[k] * detected / (signal * signal) : 0);
    // an empty bin (kVp below its edge) takes its lower neighbour's figures with no signal
    const int src = wsum[k] > 0 ? k : std::max(0, k - 1);
    b.mean_kev[k] = float(wsum[src] > 0 ? emean[src] / wsum[src] : kEdges[k]);
    for (int m = 0; m < kMaterials; ++m) b.mu[m][k] = float(wsum[src] > 0 ? mu[m][src] / wsum[src] : MuAt(Material(m), kEdges[k]));
  }
  b.detected_fraction = photons > 0 ? detected / photons : 0;
  b.mean_kev_open = photons > 0 ? mean_e / photons : 0;
  b.signal_per_photon = photons > 0 ? signal / photons : 0;
  double fpk = 0;
  const double rel = RelativeOutput(t, &fpk);
  b.fluence_per_kerma = fpk;
  // absolute output: 80 kVp with 3 mm Al alone gives 50 uGy/mAs at 1 m (GK, typical tube charts)
  static const double ref = [] {
    Technique r;
    r.kvp = 80;
    r.al_mm = 3;
    r.cu_mm = 0;
    return RelativeOutput(r, nullptr);
  }();
  b.kerma_per_mas_1m = 50e-6 * rel / ref;
  return b;
}

Real Beam::WaterTransmission(Real water_m) const {
  // the detected signal through water, relative to the open beam's: per bin from its mean mu
  double s = 0;
  for (int k = 0; k < kBins; ++k) s += signal[k] * std::exp(-mu[int(Material::Water)][k] * water_m);
  return s;
}

namespace {
// signal per unit air kerma of the open beam (CsI-absorbed energy per photon x photons per Gy)
double SignalPerKerma(const Beam& b) {
  return b.fluence_per_kerma * b.signal_per_photon;
}

struct RatioTable {
  static constexpr double kLo = 0.05, kHi = 0.80, kDx = 0.002;
  std::vector<double> v;  // reference-free: signal per kerma x transmission at each thickness
  explicit RatioTable(bool cine) {
    for (double x = kLo; x <= kHi + 1e-9; x += kDx) {
      const Beam b = MakeBeam(Aec(x, cine));
      v.push_back(SignalPerKerma(b) * b.WaterTransmission(x));
    }
  }
  double At(double x) const {
    const double f = (std::clamp(x, kLo, kHi) - kLo) / kDx;
    const size_t i = std::min(size_t(f), v.size() - 2);
    return v[i] + (v[i + 1] - v[i]) * (f - double(i));
  }
};
}  // namespace

Real AecKermaRatio(Real water_m, Real ref_water_m, bool cine) {
  // built once (deterministic), then two lookups: cheap enough for every step
  static const RatioTable fluoro(false), cine_t(true);
  const RatioTable& t = cine ? cine_t : fluoro;
  return t.At(ref_water_m) / t.At(water_m);
}

}  // namespace sim::xray
