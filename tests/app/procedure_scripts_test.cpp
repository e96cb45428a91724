// The shipped procedure scripts (content/scripts/procedure/) run through `irsim simulate --json`
// in-process, each checked against the outcome its header promises; and simulate's procedure
// options and their refusals.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "content.h"

using nlohmann::json;
using apptest::Irsim;

namespace {

json Simulate(const std::string& script, const std::string& extra = "") {
  const apptest::CliRun r = Irsim("simulate --anatomy pci_standard --script \"" + simtest::ContentDir() +
                                  "/scripts/procedure/" + script + "\" --json --hz 1" + extra);
  EXPECT_EQ(r.code, 0) << r.err;
  return r.code == 0 ? json::parse(r.out) : json::object();
}

double First(const json& injection, const char* segment) {
  const json& f = injection["first_opacified_s"];
  return f.contains(segment) ? f[segment].get<double>() : -1;
}

int Count(const json& run, const char* kind) {
  int n = 0;
  for (const json& e : run["events"]) n += e["kind"] == kind;
  return n;
}

}  // namespace

// The engaged JL4's injection fills the LAD and the LCx, proximal before distal, as scripted.
TEST(ProcedureScripts, LeftCoronaryInjectionFillsTheLadAndLcx) {
  const json r = Simulate("left_coronary_injection.txt");
  ASSERT_TRUE(r.contains("injections"));
  ASSERT_EQ(r["injections"].size(), 1u);
  const json& inj = r["injections"][0];
  EXPECT_EQ(inj["catheter"], "cath");
  EXPECT_EQ(inj["segment"], "left main");
  EXPECT_TRUE(inj["engaged"].get<bool>());
  EXPECT_EQ(inj["mL"], 8.0);
  EXPECT_EQ(inj["rate_mL_s"], 4.0);
  for (const char* s : {"LAD proximal", "LAD mid", "LAD distal", "LCx proximal", "LCx distal"})
    EXPECT_GE(First(inj, s), 0) << s << " never opacified";
  EXPECT_LT(First(inj, "LAD proximal"), First(inj, "LAD mid"));
  EXPECT_LT(First(inj, "LAD mid"), First(inj, "LAD distal"));
  EXPECT_LT(First(inj, "LCx proximal"), First(inj, "LCx distal"));
  EXPECT_LT(First(inj, "LAD distal"), 1.5);
  EXPECT_EQ(First(inj, "RCA proximal"), -1);  // the right coronary is not injected
  const json& p = r["final"]["procedure"];
  EXPECT_NEAR(p["contrast_mL"].get<double>(), 8.0, 1e-6);
  EXPECT_EQ(p["injections"], 1);
  EXPECT_NEAR(p["fluoro_s"].get<double>(), 3.0, 1e-9);
  EXPECT_EQ(p["cine_runs"], 1);
  EXPECT_EQ(p["carm"]["lao_deg"], 30.0);
  EXPECT_EQ(p["carm"]["cra_deg"], 20.0);
  EXPECT_GT(p["air_kerma_mGy"].get<double>(), 0);
  EXPECT_GT(p["dap_Gy_cm2"].get<double>(), 0);
  EXPECT_EQ(Count(r, "InjectionStarted"), 1);
  EXPECT_EQ(Count(r, "InjectionEnded"), 1);
  EXPECT_EQ(Count(r, "CineStarted"), 1);
  EXPECT_EQ(Count(r, "Rupture"), 0);
  // every sample carries the procedure's totals
  for (const json& s : r["samples"]) ASSERT_TRUE(s.contains("procedure"));
}

// From the root the bolus goes down the aorta: the LAD fills later than from the engaged
// catheter, if at all, and the right coronary gets its share too.
TEST(ProcedureScripts, CuspShotFillsTheLadOnlyFaintly) {
  const json r = Simulate("cusp_shot.txt");
  ASSERT_EQ(r["injections"].size(), 1u);
  const json& inj = r["injections"][0];
  EXPECT_EQ(inj["segment"], "aortic root");
  EXPECT_FALSE(inj["engaged"].get<bool>());
  // the engaged shot's LAD proximal opacifies within 0.05 s (left_coronary_injection.txt)
  const double lad = First(inj, "LAD proximal");
  EXPECT_TRUE(lad < 0 || lad > 0.1) << lad;
  EXPECT_GE(First(inj, "descending thoracic aorta"), 0);  // most of it goes downstream
  const json& p = r["final"]["procedure"];
  EXPECT_NEAR(p["contrast_mL"].get<double>(), 8.0, 1e-6);
  EXPECT_NEAR(p["fluoro_s"].get<double>(), 3.0, 1e-9);
  EXPECT_EQ(p["cine_runs"], 0);
}

// --contrast-limit: the cusp shot's 8 mL against a 5 mL limit warns, reaches it and is cut.
TEST(ProcedureScripts, ContrastLimitOption) {
  const json r = Simulate("cusp_shot.txt", " --contrast-limit 5");
  EXPECT_EQ(Count(r, "ContrastWarning"), 1);
  EXPECT_EQ(Count(r, "ContrastLimit"), 1);
  EXPECT_NEAR(r["final"]["procedure"]["contrast_mL"].get<double>(), 5.0, 1e-6);
  EXPECT_TRUE(r["injections"][0]["cut_by_limit"].get<bool>());
  for (const json& e : r["events"])
    if (e["kind"] == "ContrastWarning") EXPECT_NEAR(e["value_mL"].get<double>(), 4.0, 1e-3);
}

TEST(ProcedureScripts, SimulateRefusesBadProcedureOptions) {
  const std::string run = "simulate --anatomy pci_standard --script \"" + simtest::ContentDir() +
                          "/scripts/procedure/cusp_shot.txt\"";
  auto r = Irsim(run + " --contrast-limit -5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--contrast-limit must be in (0, 10000] mL"), std::string::npos) << r.err;
  r = Irsim(run + " --contrast-limit nan");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--contrast-limit needs a number"), std::string::npos) << r.err;
  r = Irsim(run + " --patient-weight 70");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("go together"), std::string::npos) << r.err;
  r = Irsim(run + " --patient-weight 70 --creatinine 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--creatinine must be in [0.1, 20] mg/dL"), std::string::npos) << r.err;
}

// The physics scripts' JSON gains nothing: no "procedure" and no "injections" without a
// procedure verb or a limit.
TEST(ProcedureScripts, PhysicsScriptsJsonHasNoProcedure) {
  const apptest::CliRun r = Irsim("simulate --anatomy pci_standard --script \"" + simtest::ContentDir() +
                                  "/scripts/physics/jwire_to_root.txt\" --json --hz 1 --duration 1");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_FALSE(j.contains("injections"));
  EXPECT_FALSE(j["final"].contains("procedure"));
}
