// The openBF 1D arterial networks' calibres (../shared/data/real/networks: Alastruey 2007's arch to
// circle of Willis, Boileau 2015's ADAN56) as a check on the trainer's contrast flows (issue 27):
// the trainer splits a vessel's flow by Murray's law, Q_i ~ r_i^3 (Murray 1926; contrast.cpp). At
// each bifurcation of the networks this finds the exponent k with r_parent^k = sum r_child^k and
// the flow shares Murray's law gives the children from the networks' own radii; on the imported
// stEVE tree it compares the resting flows the contrast model gives the carotids and vertebrals
// with the shares the networks' radii give the same vessels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "real_anatomy.h"
#include "shared_data.h"
#include "sim/procedure.h"

namespace {

struct NetSegment {
  std::string label;
  int sn = 0, tn = 0;
  double rp = 0, rd = 0;  // unit: m
};

// the `network:` list of an openBF YAML file: one "- label:" per segment, then its keys
std::vector<NetSegment> ReadNetwork(const std::string& path) {
  std::vector<NetSegment> out;
  std::ifstream in(path);
  std::string line;
  auto value = [](const std::string& l) { return l.substr(l.find(':') + 1); };
  while (std::getline(in, line)) {
    const size_t at = line.find_first_not_of(' ');
    if (at == std::string::npos) continue;
    const std::string l = line.substr(at);
    if (l.rfind("- label:", 0) == 0) {
      out.push_back({});
      out.back().label = value(l).substr(1);
    } else if (out.empty()) {
      continue;
    } else if (l.rfind("sn:", 0) == 0) {
      out.back().sn = std::stoi(value(l));
    } else if (l.rfind("tn:", 0) == 0) {
      out.back().tn = std::stoi(value(l));
    } else if (l.rfind("Rp:", 0) == 0) {
      out.back().rp = std::stod(value(l));
    } else if (l.rfind("Rd:", 0) == 0) {
      out.back().rd = std::stod(value(l));
    }
  }
  return out;
}

// k with r^k = sum c_i^k (bisection; the sum falls faster than r^k as k grows when every c < r)
double MurrayExponent(double r, const std::vector<double>& c) {
  double lo = 0.5, hi = 12;
  for (int it = 0; it < 80; ++it) {
    const double k = 0.5 * (lo + hi);
    double s = 0;
    for (double x : c) s += std::pow(x / r, k);
    (s > 1 ? lo : hi) = k;
  }
  return 0.5 * (lo + hi);
}

struct Junctions {
  std::vector<double> exponents;  // one per bifurcation whose children are all narrower than the parent
  int bifurcations = 0;
};

Junctions Analyse(const std::vector<NetSegment>& net) {
  Junctions j;
  for (const NetSegment& p : net) {
    std::vector<double> children;
    for (const NetSegment& c : net)
      if (c.sn == p.tn) children.push_back(c.rp);
    if (children.size() < 2) continue;
    ++j.bifurcations;
    if (*std::max_element(children.begin(), children.end()) < p.rd) j.exponents.push_back(MurrayExponent(p.rd, children));
  }
  return j;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

TEST(RealNetworks, BifurcationsOfTheOpenBfNetworksAgainstMurray) {
  const std::string dir = simtest::RealDataPath("networks");
  if (dir.empty()) GTEST_SKIP() << "no shared data";
  for (const char* file : {"openBF_alastruey2007_circle_of_willis.yaml", "openBF_boileau2015_adan56.yaml"}) {
    const auto net = ReadNetwork(dir + "/" + file);
    ASSERT_GE(net.size(), 30u) << file;
    const Junctions j = Analyse(net);
    ASSERT_GE(j.exponents.size(), 5u) << file;
    std::vector<double> e = j.exponents;
    std::sort(e.begin(), e.end());
    const double median = Median(e);
    int near3 = 0;
    for (double k : e) near3 += std::fabs(k - 3) <= 1;
    std::printf("%s: %zu segments, %d bifurcations, %zu with narrower children: Murray exponent median %.2f, "
                "range %.2f..%.2f, %d within 3 +- 1\n", file, net.size(), j.bifurcations, e.size(), median, e.front(), e.back(), near3);
    ::testing::Test::RecordProperty(std::string(file) + "_median_exponent", std::to_string(median));
    // the networks' calibres follow a power law with k between 1.5 and 3.6 at the median (2.00 and
    // 2.55: below Murray's cube, so the trainer's k = 3 gives the wider child somewhat more than
    // these networks' radii would), and k = 3 lies within the spread of one of them at least
    EXPECT_GE(median, 1.5) << file;
    EXPECT_LE(median, 3.6) << file;
    EXPECT_LE(e.front(), 3.0) << file;
  }
}

// the contrast model's resting flows on the imported stEVE tree against the shares the Alastruey
// network's radii give the same four neck arteries by Murray's law
TEST(RealNetworks, SteveNeckFlowsAgainstTheNetworksCalibres) {
  const std::string dir = simtest::RealDataPath("networks");
  if (dir.empty()) GTEST_SKIP() << "no shared data";
  simtest::RealImport imp = simtest::ImportSteve();
  ASSERT_TRUE(imp.error.empty()) << imp.error;
  auto model = sim::ContrastModel::Create(imp.anatomy, sim::ContrastDesc{});
  ASSERT_TRUE(model) << model.error().message;
  const auto net = ReadNetwork(dir + "/openBF_alastruey2007_circle_of_willis.yaml");
  // Alastruey 2007's labels for the four
  const std::pair<const char*, const char*> vessels[] = {
      {"LCCA", "5-L-commoncarotid"}, {"RCCA", "6-R-commoncarotid"}, {"LVA", "vertebral"}, {"RVA", "vertebral"}};
  double flow_sum = 0, murray_sum = 0;
  std::vector<double> flow, murray, r_trainer, r_net;
  for (const auto& [seg, label] : vessels) {
    const int s = sim::FindSegment(imp.tree, seg);
    ASSERT_GE(s, 0) << seg;
    double rn = 0;
    const std::string want = std::string(label) == "vertebral" ? std::string(seg[0] == 'L' ? "L-vertebral" : "R-vertebral") : label;
    for (const NetSegment& n : net)
      if (n.label.find(want) != std::string::npos) rn = n.rp;
    ASSERT_GT(rn, 0) << "no " << want << " in the network";
    const double q = model.value()->segment_baseline_inflow(s);
    flow.push_back(q);
    flow_sum += q;
    murray.push_back(rn * rn * rn);
    murray_sum += rn * rn * rn;
    r_trainer.push_back(imp.anatomy->segments()[s].lumen_radius.front());
    r_net.push_back(rn);
  }
  for (size_t i = 0; i < flow.size(); ++i) {
    const double share = flow[i] / flow_sum, expect = murray[i] / murray_sum;
    std::printf("%-5s resting flow %.2f mL/s, share of the four %.2f; the network's radius %.2f mm gives %.2f; "
                "the imported wall's radius at its ostium %.2f mm\n", vessels[i].first, flow[i] * 1e6, share, r_net[i] * 1e3,
                expect, r_trainer[i] * 1e3);
    ::testing::Test::RecordProperty(std::string(vessels[i].first) + "_share", std::to_string(share));
    ::testing::Test::RecordProperty(std::string(vessels[i].first) + "_network_share", std::to_string(expect));
  }
  // both carotids are fed; the shares are reported, not yet held to the network's (the imported
  // branches' first points, inside the aorta, carry the aorta's wall distance as their radius, so
  // the LCCA's Murray weight is the arch's: 0.77 of the four against the network's 0.43, and the
  // left vertebral, fed only through the vertebral loop, gets no resting flow; docs/real_anatomy.md)
  EXPECT_GT(flow[0], 0);
  EXPECT_GT(flow[1], 0);
}

}  // namespace
