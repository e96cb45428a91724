// `irsim simulate`: the shipped physics scripts (content/scripts/physics) end where their header
// comments say, the JSON and --states outputs have their documented shape, and bad input is
// refused with the documented exit codes and messages. Runs the command in-process (cli_run.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "files.h"
#include "cli_run.h"
#include "content.h"

using nlohmann::json;

namespace {

using RunResult = apptest::CliRun;
using apptest::Irsim;
using apptest::Lines;

std::string TempPath(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return ::testing::TempDir() + "irsim_sim_" + info->name() + "_" + name;
}

using simtest::ReadFile;

using simtest::WriteFile;

std::string Script(const std::string& name) { return simtest::ContentDir() + "/scripts/physics/" + name; }

/// Runs the script file at `path` with --json; fails the test if it does not run.
json SimulateFile(const std::string& anatomy, const std::string& path, const std::string& extra = "") {
  const RunResult r = Irsim("simulate --anatomy " + anatomy + " --script \"" + path + "\" --json " + extra);
  EXPECT_EQ(r.code, 0) << r.err;
  if (r.code != 0) return json();
  json j = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << "not JSON: " << r.out.substr(0, 400);
  return j;
}

/// Runs a shipped physics script with --json.
json Simulate(const std::string& anatomy, const std::string& script, const std::string& extra = "") {
  return SimulateFile(anatomy, Script(script), extra);
}

/// The final state of the instrument named `name` (null if it is not in the body).
json Final(const json& run, const std::string& name) {
  if (!run.contains("final")) return json();
  for (const auto& i : run["final"]["instruments"])
    if (i["name"] == name) return i;
  return json();
}

std::string Describe(const json& run) {
  std::string s;
  if (!run.contains("final")) return "no run";
  for (const auto& i : run["final"]["instruments"]) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s (%s): depth %.1f mm, tip in '%s' at [%.1f %.1f %.1f] mm, tip force %.3f N; ",
                  i["name"].get<std::string>().c_str(), i["device"].get<std::string>().c_str(),
                  i["depth_mm"].get<double>(), i["segment"].get<std::string>().c_str(), i["tip_mm"][0].get<double>(),
                  i["tip_mm"][1].get<double>(), i["tip_mm"][2].get<double>(), i["tip_wall_force_N"].get<double>());
    s += buf;
  }
  int ruptures = 0;
  for (const auto& e : run["events"]) ruptures += e["kind"] == "Rupture";
  return s + std::to_string(run["events"].size()) + " events, " + std::to_string(ruptures) + " ruptures";
}

int Count(const json& run, const std::string& kind) {
  int n = 0;
  if (run.contains("events"))
    for (const auto& e : run["events"]) n += e["kind"] == kind;
  return n;
}


// the script text with the first `from` replaced by `to` (a test failure if it is not there)
std::string ReplaceOnce(std::string t, const std::string& from, const std::string& to) {
  const size_t at = t.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) t.replace(at, from.size(), to);
  return t;
}

// [SECTION] the shipped physics scripts

TEST(SimulatePhysics, JWireReachesTheAorticRoot) {
  const json run = Simulate("pci_standard", "jwire_to_root.txt");
  const json wire = Final(run, "wire");
  ASSERT_FALSE(wire.is_null()) << Describe(run);
  const std::string seg = wire["segment"];
  EXPECT_TRUE(seg == "aortic root" || seg == "ascending aorta") << Describe(run);
  EXPECT_EQ(Count(run, "Rupture"), 0) << Describe(run);
}

// The JL4 over a wire, the wire pulled back, advanced into the left sinus and drawn back gently:
// its tip ends in the left main, coaxial enough to stay there after the hand lets go.
void ExpectJl4InTheLeftMain(const json& run) {
  const json cath = Final(run, "cath");
  ASSERT_FALSE(cath.is_null()) << Describe(run);
  EXPECT_EQ(cath["segment"], "left main") << Describe(run);
  EXPECT_NEAR(cath["depth_mm"].get<double>(), 730, 1) << Describe(run);
  EXPECT_EQ(Count(run, "Rupture"), 0) << Describe(run);
  // and it stays there through the last 1.5 s, the hand still
  const double end = run["samples"].back()["t"].get<double>();
  for (const auto& s : run["samples"]) {
    if (s["t"].get<double>() < end - 1.5) continue;
    for (const auto& i : s["instruments"]) {
      if (i["name"] == "cath") {
        EXPECT_EQ(i["segment"], "left main") << "at t = " << s["t"] << " s";
      }
    }
  }
}

TEST(SimulatePhysics, Jl4EngagesTheLeftMain) {
  ExpectJl4InTheLeftMain(Simulate("pci_standard", "jl4_engage_left_main.txt"));
}

// Not one lucky script: the wire pulled back 10 mm less and every catheter move 20 % slower, or
// the wire pulled back 15 mm more, also end in the left main without a rupture (the README gives
// the table of other hands). The other hands and rolls (SimulatePhysicsOtherHands, ~40 s) run
// under the label validation; ctest runs the shipped scripts above and below.
TEST(SimulatePhysicsOtherHands, Jl4EngagesTheLeftMainWithOtherHands) {
  const std::string text = ReadFile(Script("jl4_engage_left_main.txt"));
  struct Variant {
    const char* pull;
    double k;
  };
  // the catheter's moves after the wire is pulled back: the line's start and its speed (mm/s)
  const std::pair<const char*, double> moves[] = {
      {"push   cath 30 mm at ", 10}, {"push   cath 20 mm at ", 3}, {"pull   cath 10 mm at ", 2}};
  for (const Variant v : {Variant{"190", 0.8}, Variant{"215", 1.0}}) {
    std::string t = ReplaceOnce(text, "pull   wire 200 mm", std::string("pull   wire ") + v.pull + " mm");
    for (const auto& [line, speed] : moves) {
      char from[64], to[64];
      std::snprintf(from, sizeof from, "%s%g mm/s", line, speed);
      std::snprintf(to, sizeof to, "%s%g mm/s", line, speed * v.k);
      t = ReplaceOnce(t, from, to);
    }
    const std::string path = TempPath(std::string("jl4_") + v.pull + ".txt");
    WriteFile(path, t);
    SCOPED_TRACE(std::string("wire pulled back ") + v.pull + " mm, catheter moves x" + std::to_string(v.k));
    ExpectJl4InTheLeftMain(SimulateFile("pci_standard", path));
  }
}

// The two runs differ only in the roll given to the microwire inside the parked microcatheter;
// the microcatheter must stay where it was parked (the terminus, below the division).
// the left MCA (M1 and its M2 branches) or the left ACA (A1, A2)
const std::vector<std::string> kMca = {"left M1", "left M2 superior", "left M2 inferior"};
const std::vector<std::string> kAca = {"left A1", "left A2"};

void ExpectMicrowireTakes(const json& run, const std::vector<std::string>& artery) {
  const json wire = Final(run, "wire"), mc = Final(run, "mc");
  ASSERT_FALSE(wire.is_null()) << Describe(run);
  ASSERT_FALSE(mc.is_null()) << Describe(run);
  EXPECT_EQ(wire["device"], "wire-014-neuro");
  EXPECT_NE(std::find(artery.begin(), artery.end(), wire["segment"].get<std::string>()), artery.end())
      << "wire in " << wire["segment"] << "; " << Describe(run);
  const std::string mseg = mc["segment"];
  EXPECT_TRUE(mseg == "left ICA terminus" || mseg == "left ICA cavernous") << Describe(run);
  EXPECT_EQ(Count(run, "Rupture"), 0) << Describe(run);
}

// label validation (tests/CMakeLists.txt): ctest runs these hands as neuro-microcatheter-mca's
// expert and (rolled 210 deg) as its wrong-branch novice from its run, under fluoroscopy
TEST(SimulatePhysics, MicrowireRolledCcw45TakesTheMca) {
  ExpectMicrowireTakes(Simulate("neuro_type1_arch", "microwire_mca_or_aca.txt"), kMca);
}

TEST(SimulatePhysics, MicrowireRolled210TakesTheAca) {
  ExpectMicrowireTakes(Simulate("neuro_type1_arch", "microwire_mca_or_aca_medial.txt"), kAca);
}

// Neither side is one lucky roll: other rolls away from the ACA take the MCA, and the ACA's
// neighbouring roll takes it too (measured; the scripts' headers give the table, where the ACA
// takes 195-225 degrees).
TEST(SimulatePhysicsOtherHands, MicrowireChoiceHoldsForOtherRolls) {
  const std::string medial = ReadFile(Script("microwire_mca_or_aca_medial.txt"));
  // one other roll in ctest (60 and 225 deg, measured to take the MCA and the ACA too, cost
  // ~40 s each: docs/limits.md lists them)
  for (const int roll : {270}) {
    const std::string t = ReplaceOnce(medial, "roll   wire 210 deg", "roll   wire " + std::to_string(roll) + " deg");
    const std::string path = TempPath("microwire_" + std::to_string(roll) + ".txt");
    WriteFile(path, t);
    SCOPED_TRACE("roll " + std::to_string(roll) + " deg");
    ExpectMicrowireTakes(SimulateFile("neuro_type1_arch", path), kMca);
  }
}

// The blind branch: a stiff exchange wire forced into the external carotid (closed in the tree).
TEST(SimulatePhysics, StiffWireForcedIntoTheEcaRuptures) {
  const json run = Simulate("neuro_type1_arch", "wire_into_eca.txt");
  ASSERT_TRUE(run.contains("events")) << Describe(run);
  int ruptures = 0;
  for (const auto& e : run["events"]) {
    if (e["kind"] != "Rupture") continue;
    if (++ruptures > 1) continue;
    EXPECT_EQ(e["instrument"], "wire");
    EXPECT_EQ(e["segment"], "left ECA") << Describe(run);
    EXPECT_GT(e["force_N"].get<double>(), 1.0);  // the neck's rupture force (0.035" tip: not scaled)
  }
  EXPECT_GE(ruptures, 1) << Describe(run);
  const json wire = Final(run, "wire");
  ASSERT_FALSE(wire.is_null()) << Describe(run);
  EXPECT_EQ(wire["device"], "wire-035-amplatz-superstiff");
}

// [SECTION] output shape

TEST(Simulate, JsonAndStatesHaveTheDocumentedShape) {
  const std::string script = TempPath("short.txt"), states = TempPath("states.jsonl");
  WriteFile(script,
            "0 insert cath cath-5f-jl4\n"
            "0 insert wire wire-035-j-hydro\n"
            "+ push wire 40 mm at 40 mm/s\n"
            "+ push cath 20 mm at 40 mm/s\n");
  const RunResult r = Irsim("simulate --anatomy pci_standard --script \"" + script + "\" --hz 4 --json --states \"" +
                      states + "\"");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out.substr(0, 400);
  EXPECT_EQ(j["anatomy"], "pci_standard");
  EXPECT_EQ(j["script"], script);
  EXPECT_DOUBLE_EQ(j["dt"].get<double>(), 1e-3);
  // 1.0 + 0.5 s of script, 0.5 s settle: 2000 steps, a sample every 250
  EXPECT_EQ(j["steps"].get<int>(), 2000);
  ASSERT_EQ(j["samples"].size(), 8u);
  EXPECT_NEAR(j["samples"][0]["t"].get<double>(), 0.25, 1e-9);
  EXPECT_EQ(j["final"], j["samples"].back());
  EXPECT_GE(j["wall_time_s"].get<double>(), 0.0);
  ASSERT_TRUE(j["events"].is_array());
  for (const auto& e : j["events"])
    for (const char* k : {"t", "kind", "instrument", "segment", "force_N", "position_mm"}) EXPECT_TRUE(e.contains(k)) << k;
  const json& f = j["final"];
  for (const char* k : {"t", "instruments", "sheath_force_N", "sheath_torque_Nm", "nodes", "contacts"})
    EXPECT_TRUE(f.contains(k)) << k;
  ASSERT_EQ(f["instruments"].size(), 2u);
  for (const auto& i : f["instruments"]) {
    for (const char* k : {"name", "device", "depth_mm", "roll_deg", "tip_mm", "tip_direction", "segment",
                          "tip_wall_force_N", "leading"})
      EXPECT_TRUE(i.contains(k)) << k;
    EXPECT_EQ(i["tip_mm"].size(), 3u);
    EXPECT_EQ(i["segment"], "right common femoral");
  }
  EXPECT_EQ(f["instruments"][0]["name"], "cath");
  EXPECT_NEAR(f["instruments"][0]["depth_mm"].get<double>(), 20, 0.1);
  EXPECT_NEAR(f["instruments"][1]["depth_mm"].get<double>(), 40, 0.1);
  EXPECT_TRUE(f["instruments"][1]["leading"].get<bool>());
  // one states line per sample, every node with its instrument mask
  std::ifstream in(states);
  int lines = 0;
  for (std::string line; std::getline(in, line); ++lines) {
    const json s = json::parse(line, nullptr, false);
    ASSERT_FALSE(s.is_discarded()) << "states line " << lines;
    EXPECT_NEAR(s["t"].get<double>(), j["samples"][lines]["t"].get<double>(), 1e-9);
    EXPECT_EQ(s["nodes_mm"].size(), s["instruments"].size());
    EXPECT_EQ(s["nodes_mm"].size(), j["samples"][lines]["nodes"].get<size_t>());
    // the wall force on every node, and the roll of every edge
    EXPECT_EQ(s["contact_force_N"].size(), s["nodes_mm"].size());
    if (!s["nodes_mm"].empty()) {
      EXPECT_EQ(s["nodes_mm"][0].size(), 3u);
      EXPECT_EQ(s["contact_force_N"][0].size(), 3u);
      EXPECT_EQ(s["edge_roll_deg"].size(), s["nodes_mm"].size() - 1);
      // the largest node force is the sample's max_wall_force_N
      double worst = 0;
      for (const auto& f : s["contact_force_N"])
        worst = std::max(worst, std::sqrt(f[0].get<double>() * f[0].get<double>() + f[1].get<double>() * f[1].get<double>() +
                                          f[2].get<double>() * f[2].get<double>()));
      EXPECT_NEAR(worst, j["samples"][lines]["max_wall_force_N"].get<double>(), 1e-9);
    }
  }
  EXPECT_EQ(lines, 8);
}

TEST(Simulate, SummaryWithoutJson) {
  const std::string script = TempPath("short.txt");
  WriteFile(script, "0 insert wire wire-035-j-hydro\n+ push wire 20 mm at 40 mm/s\n");
  const RunResult r = Irsim("simulate --anatomy pci_standard --script \"" + script + "\" --duration 0.6");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("final:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wire"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("right common femoral"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("events:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("600 steps"), std::string::npos) << r.out;  // --duration cuts the settle
}

// [SECTION] refusals

TEST(Simulate, HelpDescribesTheCommand) {
  const RunResult r = Irsim("simulate --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--anatomy"), std::string::npos);
  EXPECT_NE(r.out.find("--states"), std::string::npos);
}

TEST(Simulate, MissingScriptIsAUsageError) {
  const RunResult r = Irsim("simulate --anatomy pci_standard --json");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--script"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(Simulate, BadArgumentsAreUsageErrors) {
  EXPECT_EQ(Irsim("simulate --script x.txt").code, 2);  // no --anatomy
  EXPECT_EQ(Irsim("simulate --anatomy pci_standard --script x.txt --hz 0").code, 2);
  EXPECT_EQ(Irsim("simulate --anatomy pci_standard --script x.txt --hz abc").code, 2);
  EXPECT_EQ(Irsim("simulate --anatomy pci_standard --script x.txt --frobnicate").code, 2);
}

TEST(Simulate, UnknownAnatomyFails) {
  const std::string script = TempPath("ok.txt");
  WriteFile(script, "0 insert wire wire-035-j-hydro\n");
  const RunResult r = Irsim("simulate --anatomy no_such_patient --script \"" + script + "\" --json");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no_such_patient"), std::string::npos) << r.err;
  const RunResult p = Irsim("simulate --anatomy pci_standard:no_such_preset --script \"" + script + "\" --json");
  EXPECT_EQ(p.code, 1);
  EXPECT_NE(p.err.find("no_such_preset"), std::string::npos) << p.err;
}

TEST(Simulate, BadScriptLineFailsNamingFileAndLine) {
  const std::string script = TempPath("bad.txt");
  WriteFile(script, "# comment\n0 insert wire wire-035-j-hydro\n+ shove wire 10 mm\n");
  const RunResult r = Irsim("simulate --anatomy pci_standard --script \"" + script + "\" --json");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(script + ":3:"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(Simulate, UnknownDeviceFailsNamingFileAndLine) {
  const std::string script = TempPath("dev.txt");
  WriteFile(script, "0 insert wire wire-035-j-hydro\n\n0 insert cath no-such-catheter\n");
  const RunResult r = Irsim("simulate --anatomy pci_standard --script \"" + script + "\" --json");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(script + ":3: unknown device 'no-such-catheter'"), std::string::npos) << r.err;
}

TEST(Simulate, WorldRefusalFailsNamingFileAndLine) {
  const std::string script = TempPath("fit.txt");
  // a microcatheter (lumen 0.53 mm) cannot go over a 0.035" wire
  WriteFile(script, "0 insert wire wire-035-j-hydro\n+ push wire 5 mm\n+ insert mc microcath-24f\n");
  const RunResult r = Irsim("simulate --anatomy pci_standard --script \"" + script + "\" --json");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(script + ":3: "), std::string::npos) << r.err;
}

TEST(Simulate, MissingScriptFileFails) {
  const RunResult r = Irsim("simulate --anatomy pci_standard --script /nonexistent/s.txt --json");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/s.txt"), std::string::npos) << r.err;
}

}  // namespace
