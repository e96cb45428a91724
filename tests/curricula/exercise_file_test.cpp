// The exercise and curriculum validator: every shipped file loads; every kind of bad file is
// refused with its file, JSON path and reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "cli/exercise_run.h"
#include "../app/cli_run.h"
#include "../app/docs_table.h"
#include "content/content.h"
#include "curricula/files.h"
#include "session/exercise_session.h"
#include "assess/progression.h"
#include "session/shipped.h"
#include "files.h"
#include "shared_data.h"

namespace {

using nlohmann::json;

class ExerciseFile : public ::testing::Test {
 protected:
  void SetUp() override {
    auto c = sim::LoadDeviceCatalog(app::DevicesDir());
    ASSERT_TRUE(c.ok()) << c.error().message;
    catalog_ = std::move(c.value());
    index_ = app::AppContentIndex(&catalog_);
  }
  static json Base() {
    return json::parse(R"({
      "format": "irsim-exercise/1", "id": "t", "version": 1, "title": "T", "track": "pci", "briefing": "b",
      "anatomy": "pci_standard", "preset": "lad_prox_70",
      "patient": {"weight_kg": 80, "creatinine_mg_dL": 1.0},
      "devices": ["cath-5f-jl4", "wire-014-workhorse"],
      "objectives": [
        {"id": "engage", "kind": "engage", "instrument": "cath", "segments": ["left main"], "hold_s": 2},
        {"id": "img", "kind": "image", "segments": ["LAD mid"], "view": "LAO 30 CRA 20"},
        {"id": "cross", "kind": "cross", "instrument": "wire", "lesion": "lad_prox_70"}
      ],
      "limits": {"contrast_mL": 40, "fluoro_s": 90},
      "rubric": {"pass_mark": 80, "critical": ["perforation"],
                 "metrics": [{"metric": "fluoro_time_s", "target": 30, "limit": 90, "weight": 10},
                             {"metric": "time_to_engage_s", "target": 30, "limit": 90, "weight": 10}]}
    })");
  }
  std::string Refusal(const json& j) {
    auto r = curricula::ParseExercise(j.dump(), "ex.json", index_);
    EXPECT_FALSE(r.ok());
    return r.ok() ? "" : r.error().message;
  }
  sim::DeviceCatalog catalog_;
  curricula::ContentIndex index_;
};

TEST_F(ExerciseFile, BaseLoads) {
  auto r = curricula::ParseExercise(Base().dump(), "ex.json", index_);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().objectives.size(), 3u);
  EXPECT_EQ(r.value().rubric.metrics[1].metric, "time_to_engage_s");
}

// a CT behind the anatomy: the file and transform exist, the options are known (docs/ct.md)
TEST_F(ExerciseFile, CtEntry) {
  const std::string chest = simtest::CtDataPath("chest_lidc-idri-0001_256x256x133.nii.gz");
  json j = Base();
  j["ct"] = {{"file", chest}, {"transform", "lps"}, {"iodine", "remove"}, {"iodine_hu", 180}};
  auto r = curricula::ParseExercise(j.dump(), "ex.json", index_);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().ct.file, chest);
  EXPECT_EQ(r.value().ct.transform, "lps");
  EXPECT_TRUE(r.value().ct.remove_iodine);
  EXPECT_EQ(r.value().ct.iodine_hu, 180);
  EXPECT_TRUE(curricula::ParseExercise(Base().dump(), "ex.json", index_).value().ct.file.empty());
  // relative paths from the exercise file's folder
  simtest::TempFolder dir;
  simtest::WriteFile(dir.path() + "/p.nii.gz", "x");
  j["ct"] = {{"file", "p.nii.gz"}};
  auto rel = curricula::ParseExercise(j.dump(), dir.path() + "/ex.json", index_);
  ASSERT_TRUE(rel.ok()) << rel.error().message;
  EXPECT_EQ(rel.value().ct.file, dir.path() + "/p.nii.gz");
  auto refused = [&](json ct, const std::string& says) {
    json k = Base();
    k["ct"] = ct;
    const std::string m = Refusal(k);
    EXPECT_NE(m.find(says), std::string::npos) << m;
  };
  refused({{"file", "/no/such/ct.nii.gz"}}, "ex.json: $.ct.file: no CT volume at /no/such/ct.nii.gz");
  refused({{"file", chest.substr(0, chest.size() - 7) + ".mha"}}, "$.ct.file: '");
  refused({{"file", chest}, {"iodine", "strip"}}, "$.ct.iodine: unknown iodine option 'strip'");
  refused({{"file", chest}, {"iodine_hu", 800}}, "$.ct.iodine_hu");
  refused({{"file", chest}, {"transform", "/no/frame.json"}}, "$.ct.transform: no transform file at /no/frame.json");
  refused({{"file", chest}, {"frame", "lps"}}, "$.ct.frame: unknown field 'frame'");
  refused({{"transform", "lps"}}, "$.ct.file");
}

TEST_F(ExerciseFile, UnknownAnatomy) {
  json j = Base();
  j["anatomy"] = "no_such_tree";
  EXPECT_NE(Refusal(j).find("ex.json: $.anatomy: unknown anatomy 'no_such_tree'"), std::string::npos) << Refusal(j);
}

TEST_F(ExerciseFile, UnknownPreset) {
  json j = Base();
  j["preset"] = "lad_prox_99";
  EXPECT_NE(Refusal(j).find("ex.json: $.preset: unknown preset 'lad_prox_99'"), std::string::npos) << Refusal(j);
}

TEST_F(ExerciseFile, UnknownDevice) {
  json j = Base();
  j["devices"][1] = "wire-999";
  EXPECT_NE(Refusal(j).find("ex.json: $.devices[1]: unknown device 'wire-999'"), std::string::npos) << Refusal(j);
}

TEST_F(ExerciseFile, UnknownSegment) {
  json j = Base();
  j["objectives"][0]["segments"][0] = "left mainn";
  EXPECT_NE(Refusal(j).find("ex.json: $.objectives[0].segments[0]: unknown segment 'left mainn'"), std::string::npos)
      << Refusal(j);
}

TEST_F(ExerciseFile, UnknownLesion) {
  json j = Base();
  j["objectives"][2]["lesion"] = "rca_mid_80";  // a lesion of another preset
  EXPECT_NE(Refusal(j).find("ex.json: $.objectives[2].lesion: unknown lesion 'rca_mid_80'"), std::string::npos)
      << Refusal(j);
}

TEST_F(ExerciseFile, UnknownMetric) {
  json j = Base();
  j["rubric"]["metrics"][0]["metric"] = "fluoro_minutes";
  EXPECT_NE(Refusal(j).find("ex.json: $.rubric.metrics[0].metric: unknown metric 'fluoro_minutes'"), std::string::npos)
      << Refusal(j);
  j = Base();
  j["rubric"]["metrics"][1]["metric"] = "time_to_nothing_s";  // names no objective
  EXPECT_NE(Refusal(j).find("$.rubric.metrics[1].metric: unknown metric 'time_to_nothing_s'"), std::string::npos);
}

TEST_F(ExerciseFile, UnknownView) {
  json j = Base();
  j["objectives"][1]["view"] = "LAO 31 CRA 20";
  EXPECT_NE(Refusal(j).find("ex.json: $.objectives[1].view: unknown view 'LAO 31 CRA 20'"), std::string::npos)
      << Refusal(j);
}

TEST_F(ExerciseFile, MissingField) {
  for (const char* key : {"briefing", "patient", "objectives", "limits", "rubric", "devices"}) {
    json j = Base();
    j.erase(key);
    EXPECT_NE(Refusal(j).find(std::string("ex.json: $.") + key + ": missing required field"), std::string::npos)
        << key << ": " << Refusal(j);
  }
  json j = Base();
  j["objectives"][1].erase("view");
  EXPECT_NE(Refusal(j).find("$.objectives[1].view: missing required field"), std::string::npos) << Refusal(j);
}

TEST_F(ExerciseFile, NegativeLimit) {
  for (const char* key : {"contrast_mL", "fluoro_s", "procedure_s", "injections"}) {
    json j = Base();
    j["limits"][key] = -1;
    const std::string m = Refusal(j);
    EXPECT_NE(m.find(std::string("ex.json: $.limits.") + key + ": "), std::string::npos) << m;
    EXPECT_NE(m.find("-1"), std::string::npos) << m;
  }
  json j = Base();
  j["rubric"]["metrics"][0]["limit"] = 10;  // below its target
  EXPECT_NE(Refusal(j).find("$.rubric.metrics[0].limit: limit 10 must be above the target 30"), std::string::npos)
      << Refusal(j);
}

// $.hints: shown on request in the window, each with its cost; every bad entry refused at its place
TEST_F(ExerciseFile, HintsLoadInOrderAndBadOnesAreRefusedWithTheirPlace) {
  json j = Base();
  j["hints"] = json::array({{{"text", "lead with the wire"}, {"cost_points", 2}}, {{"text", "roll it"}, {"cost_points", 0.5}}});
  auto r = curricula::ParseExercise(j.dump(), "ex.json", index_);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r.value().hints.size(), 2u);
  EXPECT_EQ(r.value().hints[0].text, "lead with the wire");
  EXPECT_EQ(r.value().hints[1].cost_points, 0.5);
  EXPECT_TRUE(curricula::ParseExercise(Base().dump(), "ex.json", index_).value().hints.empty());  // optional

  const auto refused = [&](const json& hints, const std::string& want) {
    json k = Base();
    k["hints"] = hints;
    const std::string m = Refusal(k);
    EXPECT_NE(m.find(want), std::string::npos) << "wanted '" << want << "' in: " << m;
  };
  refused(json::array({{{"text", "a"}, {"cost_points", 2}}, {{"text", "b"}, {"cost_points", -1}}}),
          "ex.json: $.hints[1].cost_points: ");
  refused(json::array({{{"text", "a"}, {"cost_points", "two"}}}), "ex.json: $.hints[0].cost_points: ");
  refused(json::array({{{"text", "a"}}}), "ex.json: $.hints[0].cost_points");
  refused(json::array({{{"text", "  "}, {"cost_points", 1}}}), "ex.json: $.hints[0].text: a hint's text must not be empty");
  refused(json::array({{{"cost_points", 1}}}), "ex.json: $.hints[0].text");
  refused(json::array({{{"text", "a"}, {"cost_points", 1}, {"free", true}}}), "ex.json: $.hints[0].free: unknown field 'free'");
  refused(json::array({"a hint as a bare string"}), "ex.json: $.hints[0]: ");
  refused(json("not a list"), "ex.json: $.hints: ");
  // a hint's cost is charged on its own: a rubric that scored hints too would charge them twice
  json k = Base();
  k["rubric"]["metrics"][0]["metric"] = "hint_points";
  EXPECT_NE(Refusal(k).find("$.rubric.metrics[0].metric: 'hint_points' is not a rubric metric"), std::string::npos)
      << Refusal(k);
}

// a metric's minimum (issue 21 finding 2) is a number at most the target: a minimum above it would
// fail every attempt that earns the metric's full points
TEST_F(ExerciseFile, MetricMinimumRefusedAboveTheTargetOrNotANumber) {
  json j = Base();
  j["rubric"]["metrics"][0]["minimum"] = 40;
  EXPECT_NE(Refusal(j).find("$.rubric.metrics[0].minimum: minimum 40 must not be above the target 30"), std::string::npos)
      << Refusal(j);
  j["rubric"]["metrics"][0]["minimum"] = "some";
  EXPECT_NE(Refusal(j).find("$.rubric.metrics[0].minimum: "), std::string::npos) << Refusal(j);
  j["rubric"]["metrics"][0]["minimum"] = -1;
  EXPECT_NE(Refusal(j).find("$.rubric.metrics[0].minimum: "), std::string::npos) << Refusal(j);
}

// $.safety: the deep intubation and forcing thresholds, read into the exercise and onto the
// World's rule for every ostium; each bad value refused at its path
TEST_F(ExerciseFile, SafetyThresholds) {
  json j = Base();
  j["safety"] = {{"intubation_warning_mm", 15}, {"intubation_dissection_mm", 25}, {"forcing_force_N", 0.6},
                 {"forcing_dissection_N_s", 0.4}};
  auto r = curricula::ParseExercise(j.dump(), "ex.json", index_);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().safety.intubation_warning_mm, 15);
  const sim::WorldDesc wd = app::ExerciseWorldDesc(r.value());
  for (const sim::IntubationDesc* d : {&wd.coronary_intubation, &wd.neuro_intubation}) {
    EXPECT_DOUBLE_EQ(d->warning_depth, 15e-3);
    EXPECT_DOUBLE_EQ(d->dissection_depth, 25e-3);
    EXPECT_DOUBLE_EQ(d->forcing_force, 0.6);
    EXPECT_DOUBLE_EQ(d->dissection_impulse, 0.4);
  }
  // absent: the World's defaults
  auto base = curricula::ParseExercise(Base().dump(), "ex.json", index_);
  ASSERT_TRUE(base.ok());
  EXPECT_DOUBLE_EQ(app::ExerciseWorldDesc(base.value()).coronary_intubation.warning_depth,
                   sim::WorldDesc{}.coronary_intubation.warning_depth);
  json bad = Base();
  bad["safety"] = {{"intubation_warning_mm", -1}};
  EXPECT_NE(Refusal(bad).find("ex.json: $.safety.intubation_warning_mm: "), std::string::npos) << Refusal(bad);
  bad["safety"] = {{"intubation_warning_mm", 20}, {"intubation_dissection_mm", 10}};
  EXPECT_NE(Refusal(bad).find("ex.json: $.safety.intubation_dissection_mm: the dissection depth 10"), std::string::npos)
      << Refusal(bad);
  bad["safety"] = {{"depth_mm", 20}};
  EXPECT_NE(Refusal(bad).find("ex.json: $.safety"), std::string::npos) << Refusal(bad);
  bad["safety"] = 3;
  EXPECT_NE(Refusal(bad).find("ex.json: $.safety"), std::string::npos) << Refusal(bad);
}

TEST_F(ExerciseFile, StentCoverageOutOfRange) {
  json j = Base();
  j["objectives"].push_back({{"id", "stent"}, {"kind", "stent"}, {"lesion", "lad_prox_70"}, {"coverage_pct", 150}});
  const std::string m = Refusal(j);
  EXPECT_NE(m.find("ex.json: $.objectives[3].coverage_pct: "), std::string::npos) << m;
  EXPECT_NE(m.find("150"), std::string::npos) << m;
  j["objectives"][3]["coverage_pct"] = 90;
  auto ok = curricula::ParseExercise(j.dump(), "ex.json", index_);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_DOUBLE_EQ(ok.value().objectives[3].coverage_pct, 90);
}

TEST_F(ExerciseFile, UnknownCriticalAndKind) {
  json j = Base();
  j["rubric"]["critical"][0] = "bleeding";
  EXPECT_NE(Refusal(j).find("$.rubric.critical[0]: unknown critical error 'bleeding'"), std::string::npos) << Refusal(j);
  j = Base();
  j["objectives"][0]["kind"] = "park";
  EXPECT_NE(Refusal(j).find("$.objectives[0].kind: unknown objective kind 'park'"), std::string::npos) << Refusal(j);
  j = Base();
  j["format"] = "irsim-exercise/2";
  EXPECT_NE(Refusal(j).find("$.format: 'irsim-exercise/2' is not irsim-exercise/1"), std::string::npos);
}

// $.start: instruments in place (World::PlaceTo's terms), each refusal naming its JSON path
TEST_F(ExerciseFile, StartLoadsInFileOrder) {
  json j = Base();
  j["start"] = {{"instruments",
                 {{{"name", "cath"}, {"device", "cath-5f-jl4"}, {"segment", "left main"}, {"depth_mm", 5}},
                  {{"name", "wire"}, {"device", "wire-014-workhorse"}, {"segment", "LAD distal"}, {"depth_mm", 10}}}}};
  auto r = curricula::ParseExercise(j.dump(), "ex.json", index_);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r.value().start.size(), 2u);
  EXPECT_EQ(r.value().start[1].name, "wire");
  EXPECT_EQ(r.value().start[1].segment, "LAD distal");
  EXPECT_DOUBLE_EQ(r.value().start[1].depth_mm, 10);
  EXPECT_TRUE(curricula::ParseExercise(Base().dump(), "ex.json", index_).value().start.empty());
}

// $.start.flaps: dissection flaps laid at the start (World::LayFlap), each refusal naming its path
TEST_F(ExerciseFile, StartFlapsLoadAndRefusals) {
  const json inst = {{{"name", "cath"}, {"device", "cath-5f-jl4"}, {"segment", "left main"}, {"depth_mm", 5}}};
  auto with = [&](json flap) {
    json j = Base();
    j["start"] = {{"instruments", inst}, {"flaps", {flap}}};
    return j;
  };
  const json ok = {{"segment", "LAD proximal"}, {"from_mm", 21}, {"length_mm", 8}, {"type", "C"}};
  auto r = curricula::ParseExercise(with(ok).dump(), "ex.json", index_);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r.value().start_flaps.size(), 1u);
  EXPECT_EQ(r.value().start_flaps[0].segment, "LAD proximal");
  EXPECT_DOUBLE_EQ(r.value().start_flaps[0].from_mm, 21);
  EXPECT_DOUBLE_EQ(r.value().start_flaps[0].length_mm, 8);
  EXPECT_TRUE(r.value().start_flaps[0].type_c);
  json e = ok;
  e["segment"] = "LAD proximl";
  EXPECT_NE(Refusal(with(e)).find("ex.json: $.start.flaps[0].segment: unknown segment 'LAD proximl'"), std::string::npos)
      << Refusal(with(e));
  e = ok;
  e["from_mm"] = 30;  // 30 + 8 mm past the 32 mm proximal LAD
  EXPECT_NE(Refusal(with(e)).find("$.start.flaps[0].length_mm: the flap runs past the end of 'LAD proximal'"),
            std::string::npos)
      << Refusal(with(e));
  e = ok;
  e["type"] = "D";
  EXPECT_NE(Refusal(with(e)).find("$.start.flaps[0].type: unknown flap type 'D' (NHLBI B or C)"), std::string::npos)
      << Refusal(with(e));
  e = ok;
  e["length_mm"] = 0;
  EXPECT_NE(Refusal(with(e)).find("$.start.flaps[0].length_mm"), std::string::npos) << Refusal(with(e));
}

TEST_F(ExerciseFile, StartRefusals) {
  const json ok = {{"name", "cath"}, {"device", "cath-5f-jl4"}, {"segment", "left main"}, {"depth_mm", 5}};
  auto with = [&](std::vector<json> list) {
    json j = Base();
    j["start"] = {{"instruments", list}};
    return Refusal(j);
  };
  json e = ok;
  e["segment"] = "left mainn";
  EXPECT_NE(with({e}).find("ex.json: $.start.instruments[0].segment: unknown segment 'left mainn'"), std::string::npos)
      << with({e});
  e = ok;
  e["device"] = "cath-5f-jr4";  // in the catalog, not in the exercise
  EXPECT_NE(with({e}).find("$.start.instruments[0].device: device 'cath-5f-jr4' is not in the exercise's devices"),
            std::string::npos)
      << with({e});
  e = ok;
  e["depth_mm"] = -3;
  EXPECT_NE(with({e}).find("$.start.instruments[0].depth_mm: "), std::string::npos) << with({e});
  e = ok;
  e.erase("segment");
  EXPECT_NE(with({e}).find("$.start.instruments[0].segment: missing required field"), std::string::npos) << with({e});
  e = ok;
  e["path"] = {"aorta"};  // the old path-based start's key
  EXPECT_NE(with({e}).find("$.start.instruments[0]"), std::string::npos) << with({e});
  json w = {{"name", "cath"}, {"device", "wire-014-workhorse"}, {"segment", "LAD distal"}, {"depth_mm", 10}};
  EXPECT_NE(with({ok, w}).find("$.start.instruments[1].name: instrument name 'cath' is used twice"), std::string::npos)
      << with({ok, w});
  w["name"] = "wire";
  w["segment"] = "RCA proximal";  // not on the left main's path
  const std::string m = with({ok, w});
  EXPECT_NE(m.find("].segment: '"), std::string::npos) << m;
  EXPECT_NE(m.find("is not on the path to"), std::string::npos) << m;
  json four = ok;
  EXPECT_NE(with({ok, four, four, four}).find("$.start.instruments: "), std::string::npos) << with({ok, four, four, four});
  json j = Base();
  j["start"] = {{"instruments", json::array()}};
  EXPECT_NE(Refusal(j).find("$.start.instruments: "), std::string::npos) << Refusal(j);
}

// an image objective's selective terms: where the injection starts, the peak it needs
TEST_F(ExerciseFile, ImageFromAndPeak) {
  json j = Base();
  auto r = curricula::ParseExercise(j.dump(), "ex.json", index_);
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r.value().objectives[1].min_peak_pct, assess::kDefaultSelectivePeakPct);
  j["objectives"][1]["from"] = {"left main"};
  j["objectives"][1]["min_peak_pct"] = 25;
  r = curricula::ParseExercise(j.dump(), "ex.json", index_);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().objectives[1].from, std::vector<std::string>{"left main"});
  EXPECT_DOUBLE_EQ(r.value().objectives[1].min_peak_pct, 25);
  j["objectives"][1]["from"] = {"left mian"};
  EXPECT_NE(Refusal(j).find("ex.json: $.objectives[1].from[0]: unknown segment 'left mian'"), std::string::npos) << Refusal(j);
  j["objectives"][1]["from"] = {"left main"};
  j["objectives"][1]["min_peak_pct"] = 0;
  EXPECT_NE(Refusal(j).find("ex.json: $.objectives[1].min_peak_pct: "), std::string::npos) << Refusal(j);
}

// a roadmap shot before a named objective (pci-lad-wire): it must name another objective
TEST_F(ExerciseFile, ImageBeforeNamesAnotherObjective) {
  json j = Base();
  j["objectives"][1]["before"] = j["objectives"][0]["id"];
  auto r = curricula::ParseExercise(j.dump(), "ex.json", index_);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().objectives[1].before, j["objectives"][0]["id"].get<std::string>());
  j["objectives"][1]["before"] = "nothing_like_it";
  EXPECT_NE(Refusal(j).find("ex.json: $.objectives[1].before: names no other objective of this exercise: 'nothing_like_it'"),
            std::string::npos)
      << Refusal(j);
  j["objectives"][1]["before"] = j["objectives"][1]["id"];
  EXPECT_NE(Refusal(j).find("names no other objective"), std::string::npos) << Refusal(j);
}

// a stenting exercise's baseline and final shots: when the injection must start (issue 21)
TEST_F(ExerciseFile, ImageWhen) {
  json j = Base();
  auto r = curricula::ParseExercise(j.dump(), "ex.json", index_);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value().objectives[1].when, assess::ObjectiveDesc::When::Any);
  j["objectives"][1]["when"] = "before-therapy";
  r = curricula::ParseExercise(j.dump(), "ex.json", index_);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().objectives[1].when, assess::ObjectiveDesc::When::BeforeTherapy);
  j["objectives"][1]["when"] = "after-stent";
  r = curricula::ParseExercise(j.dump(), "ex.json", index_);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().objectives[1].when, assess::ObjectiveDesc::When::AfterStent);
  j["objectives"][1]["when"] = "afterwards";
  EXPECT_NE(Refusal(j).find("ex.json: $.objectives[1].when: "), std::string::npos) << Refusal(j);
  EXPECT_NE(Refusal(j).find("after-stent"), std::string::npos) << Refusal(j);
}

json Curriculum() {
  return json::parse(R"({"format": "irsim-curriculum/1", "id": "c", "title": "C", "tracks": [
    {"id": "pci", "title": "PCI", "stages": [
      {"id": "s1", "title": "one", "exercises": ["a"]},
      {"id": "s2", "title": "two", "exercises": ["b"], "unlock": {"passes_in_a_row": 2, "min_score": 80}}]}]})");
}

TEST(CurriculumFile, LoadsAndChainsStages) {
  auto c = curricula::ParseCurriculum(Curriculum().dump(), "c.json", {"a", "b"});
  ASSERT_TRUE(c.ok()) << c.error().message;
  ASSERT_EQ(c.value().tracks[0].stages[1].unlock.after.size(), 1u);
  EXPECT_EQ(c.value().tracks[0].stages[1].unlock.after[0], "s1");
}

TEST(CurriculumFile, MissingExercise) {
  auto c = curricula::ParseCurriculum(Curriculum().dump(), "c.json", {"a"});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("c.json: $.tracks[0].stages[1].exercises[0]: no exercise 'b'"), std::string::npos)
      << c.error().message;
}

TEST(CurriculumFile, Cycle) {
  json j = Curriculum();
  j["tracks"][0]["stages"][0]["unlock"] = {{"after", {"s2"}}};
  auto c = curricula::ParseCurriculum(j.dump(), "c.json", {"a", "b"});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("c.json: $.tracks[0].stages["), std::string::npos) << c.error().message;
  EXPECT_NE(c.error().message.find("the unlock rules form a cycle: s1 -> s2 -> s1"), std::string::npos)
      << c.error().message;
}

TEST(CurriculumFile, UnknownStage) {
  json j = Curriculum();
  j["tracks"][0]["stages"][1]["unlock"]["after"] = {"s9"};
  auto c = curricula::ParseCurriculum(j.dump(), "c.json", {"a", "b"});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("c.json: $.tracks[0].stages[1].unlock.after[0]: no stage 's9'"), std::string::npos)
      << c.error().message;
}

// every shipped exercise and curriculum file goes through the validator
TEST(ShippedCurricula, EveryFileValidates) {
  auto all = app::LoadExercises();
  ASSERT_TRUE(all.ok()) << all.error().message;
  EXPECT_GE(all.value().size(), 4u);
  std::vector<std::string> ids;
  for (const auto& e : all.value()) {
    ids.push_back(e.exercise.id);
    const auto scripts = curricula::ScriptsOf(e.path, e.exercise.id);
    EXPECT_FALSE(scripts.expert.empty()) << e.path << ": no expert script";
    EXPECT_GE(scripts.novices.size(), 2u) << e.path << ": fewer than two novice scripts";
    EXPECT_FALSE(e.exercise.hints.empty()) << e.path << ": no hints (issue 28: every exercise has hints, shown on request)";
  }
  const auto files = curricula::CurriculumFiles(app::CurriculaDir());
  ASSERT_FALSE(files.empty());
  for (const auto& f : files) {
    auto c = curricula::LoadCurriculum(f, ids);
    EXPECT_TRUE(c.ok()) << c.error().message;
  }
}

// Issue 28, "Tracks": the shipped curricula hold a coronary track of at least 8 exercises over at
// least 4 stages and a neurovascular one of at least 7 over 4, each exercise in its own track and
// ready for a trainee (a briefing, the patient, objectives, a contrast and a fluoroscopy limit, a
// rubric, hints, an expert, two novices failing for different reasons, a gaming script), and the
// content the issue names is there, each where it puts it (a renamed, emptied or moved exercise
// fails here, not silently in the count). No run: ~0.1 s.
TEST_F(ExerciseFile, TheShippedTracksHoldWhatIssue28NamesEachComplete) {
  auto all = app::LoadExercises();
  ASSERT_TRUE(all.ok()) << all.error().message;
  std::map<std::string, const app::ExerciseEntry*> by_id;
  std::vector<std::string> ids;
  for (const auto& e : all.value()) by_id[e.exercise.id] = &e, ids.push_back(e.exercise.id);
  std::map<std::string, std::string> track_of;  // exercise -> its track in the curriculum
  std::map<std::string, std::pair<int, int>> size;  // track -> stages, exercises
  for (const auto& f : curricula::CurriculumFiles(app::CurriculaDir())) {
    auto c = curricula::LoadCurriculum(f, ids);
    ASSERT_TRUE(c.ok()) << c.error().message;
    for (const auto& t : c.value().tracks)
      for (const auto& st : t.stages) {
        size[t.id].first += !st.exercises.empty();
        for (const auto& x : st.exercises) ++size[t.id].second, track_of[x] = t.id;
      }
  }
  EXPECT_GE(size["pci"].second, 8);
  EXPECT_GE(size["pci"].first, 4);
  EXPECT_GE(size["neuro"].second, 7);
  EXPECT_GE(size["neuro"].first, 4);
  for (const auto& [id, track] : track_of) {
    ASSERT_TRUE(by_id.count(id)) << id;
    const assess::Exercise& x = by_id[id]->exercise;
    EXPECT_EQ(x.track, track) << id << " is in the " << track << " track";
    EXPECT_GT(x.briefing.size(), 200u) << id << ": a briefing with the clinical case";
    EXPECT_TRUE(x.patient_weight_kg > 0 && x.creatinine_mg_dL > 0) << id << ": the patient's data";
    EXPECT_FALSE(x.objectives.empty()) << id;
    EXPECT_TRUE(x.limits.contrast_mL > 0 && x.limits.fluoro_s > 0) << id << ": a contrast and a fluoroscopy limit";
    EXPECT_FALSE(x.rubric.metrics.empty()) << id;
    EXPECT_FALSE(x.hints.empty()) << id;
    const auto scripts = curricula::ScriptsOf(by_id[id]->path, id);
    EXPECT_FALSE(scripts.expert.empty()) << id;
    EXPECT_GE(std::set<std::string>(scripts.reasons.begin(), scripts.reasons.end()).size(), 2u)
        << id << ": two novices failing for different reasons";
    EXPECT_FALSE(scripts.gaming.empty()) << id;
  }
  auto device = [](const assess::Exercise& x, const std::string& prefix) {
    for (const auto& d : x.devices)
      if (d.rfind(prefix, 0) == 0) return true;
    return false;
  };
  // the first objective of `kind` (any kind: Reach) naming `segment`, its index; -1 when none
  auto aims = [](const assess::Exercise& x, const std::string& segment, int kind = -1) {
    for (size_t i = 0; i < x.objectives.size(); ++i)
      for (const auto& s : x.objectives[i].segments)
        if (s == segment && (kind < 0 || x.objectives[i].kind == static_cast<assess::ObjectiveKind>(kind))) return static_cast<int>(i);
    return -1;
  };
  auto has_kind = [](const assess::Exercise& x, assess::ObjectiveKind k) {
    for (const auto& o : x.objectives)
      if (o.kind == k) return true;
    return false;
  };
  auto views = [](const assess::Exercise& x) {
    std::set<std::string> v;
    for (const auto& o : x.objectives)
      if (o.kind == assess::ObjectiveKind::Image) v.insert(o.view);
    return v;
  };
  const int engage = static_cast<int>(assess::ObjectiveKind::Engage);
  struct Named {
    const char* what;
    const char* id;
    const char* track;
    std::function<bool(const assess::Exercise&)> has;
  };
  const std::vector<Named> named = {
      {"femoral access to the aortic root, a J wire leading a diagnostic catheter", "pci-aortic-root", "pci",
       [&](const auto& x) { return device(x, "wire-035-j") && device(x, "cath-5f-") && aims(x, "aortic root") >= 0; }},
      {"the left main engaged with a JL4", "pci-diagnostic-left", "pci",
       [&](const auto& x) { return device(x, "cath-5f-jl4") && aims(x, "left main", engage) >= 0; }},
      {"the RCA engaged with a JR4", "pci-diagnostic-right", "pci",
       [&](const auto& x) { return device(x, "cath-5f-jr4") && aims(x, "RCA proximal", engage) >= 0; }},
      {"the left coronary in LAO cranial, RAO caudal, AP cranial and LAO caudal (spider)", "pci-left-four-views", "pci",
       [&](const auto& x) { return views(x) == std::set<std::string>{"LAO 30 CRA 20", "RAO 30 CAU 20", "AP CRA 30", "LAO 45 CAU 30"}; }},
      {"the LAD wired past a 70 % proximal stenosis, a wrong branch (the diagonal) critical", "pci-lad-wire", "pci",
       [&](const auto& x) {
         return x.preset == "lad_prox_70" && aims(x, "LAD distal") >= 0 &&
                std::count(x.rubric.critical.begin(), x.rubric.critical.end(), "wrong-branch") == 1;
       }},
      {"predilation and a stent sized to the 3.7 mm LAD", "pci-lad-stent", "pci",
       [&](const auto& x) { return device(x, "balloon-") && device(x, "stent-375") && has_kind(x, assess::ObjectiveKind::Stent); }},
      {"a left-dominant circumflex and its PDA", "pci-left-dominant", "pci",
       [&](const auto& x) { return x.anatomy == "pci_left_dominant" && aims(x, "PDA") >= 0; }},
      {"a dissection flap after predilation bailed out with a stent", "pci-dissection-bailout", "pci",
       [&](const auto& x) { return !x.start_flaps.empty() && has_kind(x, assess::ObjectiveKind::Flap) && device(x, "stent-35"); }},
      {"a type I arch to the left common carotid", "neuro-diagnostic-carotid", "neuro",
       [&](const auto& x) { return x.anatomy == "neuro_type1_arch" && aims(x, "left common carotid", engage) >= 0; }},
      {"the left common carotid through a type III arch with a reverse-curve (Simmons) catheter", "neuro-type3-lcca", "neuro",
       [&](const auto& x) { return x.anatomy == "neuro_type3_arch" && device(x, "cath-5f-sim") && aims(x, "left common carotid", engage) >= 0; }},
      {"four-vessel angiography: both common carotids and a vertebral", "neuro-four-vessel", "neuro",
       [&](const auto& x) {
         return aims(x, "left common carotid", engage) >= 0 && aims(x, "right common carotid", engage) >= 0 &&
                aims(x, "left vertebral", engage) >= 0;
       }},
      {"a microcatheter and a microwire through the siphon to the ICA terminus", "neuro-microcatheter-mca", "neuro",
       [&](const auto& x) { return device(x, "microcath-") && device(x, "wire-014-neuro") && aims(x, "left ICA terminus") >= 0; }},
      {"the M1, then a named M2", "neuro-m2-select", "neuro",
       [&](const auto& x) { return aims(x, "left M1") >= 0 && aims(x, "left M2 superior") > aims(x, "left M1"); }},
      {"carotid stenting of an ICA origin stenosis", "neuro-carotid-stent", "neuro",
       [&](const auto& x) { return x.preset == "left_ica_origin_stenosis" && device(x, "stent-se-") && has_kind(x, assess::ObjectiveKind::Stent); }},
      {"a flow diverter across an MCA aneurysm's neck", "neuro-flow-diverter-mca", "neuro",
       [&](const auto& x) { return x.preset == "mca_bifurcation_aneurysm" && device(x, "fd-") && has_kind(x, assess::ObjectiveKind::Stent); }},
  };
  for (const Named& n : named) {
    ASSERT_TRUE(by_id.count(n.id)) << n.what << ": no exercise " << n.id;
    EXPECT_EQ(track_of[n.id], n.track) << n.what << ": " << n.id;
    EXPECT_TRUE(n.has(by_id[n.id]->exercise)) << n.what << ": " << n.id << " does not hold it";
  }
  // the stents the coronary track sizes with (issue 28: 3.5 and 4.0 mm beside the 3.0)
  for (const char* id : {"stent-35x18", "stent-35x23", "stent-375x18", "stent-40x18"}) EXPECT_NE(catalog_.Find(id), nullptr) << id;
}

// issue 28's briefing, as `irsim exercises show` prints it: the start state (instruments and a
// flap laid at the start, or the access sheath when nothing is inserted) and the hints with their
// cost (~0.1 s: two calls, no run)
TEST(ShippedCurricula, ExercisesShowGivesTheStartStateAndTheHints) {
  auto r = apptest::Irsim(std::vector<std::string>{"exercises", "show", "pci-dissection-bailout"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\nStart:\n  guide    guide-6f-jl4, its tip 8 mm into the left main\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  a type B dissection flap in the LAD proximal, 8 mm long from 21 mm\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nHints (shown on request in the window, in order; each taken costs its points):\n  1. ("),
            std::string::npos)
      << r.out;
  auto sheath = apptest::Irsim(std::vector<std::string>{"exercises", "show", "pci-diagnostic-left"});
  ASSERT_EQ(sheath.code, 0) << sheath.err;
  EXPECT_NE(sheath.out.find("\nStart:\n  nothing inserted: every instrument enters at the access sheath\n"), std::string::npos)
      << sheath.out;
}

// Issue 28, "the exercise table in docs/ comes from the tests": docs/exercises.md has one row per
// curriculum exercise, of its version, naming every novice and gaming script shipped and no
// other (the figures are the runs': the expert's is held to its run in exercise_scripts_test.cpp,
// the others come from the runs' gtest XML through scripts/exercise_table.py). First on a made-up
// table that gets each wrong. No run: ~10 ms.
TEST(ShippedCurricula, TheDocsExerciseTableHasEveryExerciseAndScript) {
  const auto made_up = docstable::Read(
      "## The exercise table\n\n| exercise | expert | novices | gaming |\n|---|---|---|---|\n"
      "| ex-a (v2) | 98.4 | slow 60 (over the limit, twice), lost 45 | do-nothing 60 (objective-x); root-shot 60 (a, b) |\n"
      "## Next\n| ex-b (v1) | 100 | a 60 | b 60 |\n");
  ASSERT_EQ(made_up.size(), 1u);  // ex-b's row is outside the table
  EXPECT_EQ(made_up.at("ex-a").expert, "98.4");
  EXPECT_EQ(made_up.at("ex-a").novices, (std::map<std::string, std::string>{{"lost", "45"}, {"slow", "60"}}));
  EXPECT_EQ(made_up.at("ex-a").gaming.size(), 2u);
  const auto bad = docstable::Problems(made_up, "ex-a", 3, {"slow", "perforation"}, {"do-nothing", "root-shot"});
  ASSERT_EQ(bad.size(), 3u) << ::testing::PrintToString(bad);
  EXPECT_EQ(bad[0], "docs/exercises.md:5: ex-a: the row is of v2, the exercise is v3");
  EXPECT_EQ(bad[1], "docs/exercises.md:5: ex-a: the novice script 'perforation' is not in the row");
  EXPECT_EQ(bad[2], "docs/exercises.md:5: ex-a: the row names a novice script 'lost' that is not shipped");
  EXPECT_EQ(docstable::Problems(made_up, "ex-b", 1, {}, {}).size(), 1u);
  EXPECT_EQ(docstable::Figure(98.44), "98.4");
  EXPECT_EQ(docstable::Figure(99.96), "100");

  const auto rows = docstable::ReadShipped();
  auto all = app::LoadExercises();
  ASSERT_TRUE(all.ok()) << all.error().message;
  std::vector<std::string> ids;
  for (const auto& e : all.value()) ids.push_back(e.exercise.id);
  std::set<std::string> in_curricula;
  for (const auto& f : curricula::CurriculumFiles(app::CurriculaDir()))
    if (auto c = curricula::LoadCurriculum(f, ids))
      for (const auto& t : c.value().tracks)
        for (const auto& st : t.stages) in_curricula.insert(st.exercises.begin(), st.exercises.end());
  ASSERT_GE(in_curricula.size(), 15u);
  for (const auto& e : all.value()) {
    if (!in_curricula.count(e.exercise.id)) continue;
    const auto scripts = curricula::ScriptsOf(e.path, e.exercise.id);
    for (const std::string& p : docstable::Problems(rows, e.exercise.id, e.exercise.version, scripts.reasons, scripts.gaming_kinds))
      ADD_FAILURE() << p;
  }
  for (const auto& [id, row] : rows)
    EXPECT_TRUE(in_curricula.count(id)) << "docs/exercises.md:" << row.line << ": a row for " << id << ", in no curriculum";
}

// Issue 28, proficiency "the expert benchmark reached on the rubric's metrics": what registering a
// shipped exercise with its expert's run stores (StoreExerciseDesc, as irsim demo-db and the
// headless run do) is the expert's value of every rubric metric, with fluoroscopy and contrast;
// two passes at the expert's values are proficient, two at 100 whose time to engage the left main
// (a rubric metric, not fluoroscopy or contrast) is 1.3 x the expert's are not. No run: ~5 ms.
TEST(ShippedCurricula, TheBenchmarkIsTheExpertsValueOfEveryRubricMetric) {
  auto all = app::LoadExercises();
  ASSERT_TRUE(all.ok()) << all.error().message;
  auto entry = app::FindExercise("pci-diagnostic-left");
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  const assess::Exercise& x = entry.value().exercise;
  app::ExerciseRunResult expert;  // the expert's run as its summary gives it (figures of a real run)
  expert.score.score = 100;
  std::set<std::string> want = {"fluoro_time_s", "contrast_mL"};
  for (const auto& m : x.rubric.metrics) {
    want.insert(m.metric);
    expert.summary.metrics.push_back({m.metric, m.metric == "time_to_engage_lm_s" ? 41.6 : 10.0, "s"});
  }
  expert.summary.metrics.push_back({"contrast_mL", 16, "mL"});
  expert.summary.metrics.push_back({"max_tip_force_N", 0.43, "N"});  // measured, in no rubric: no benchmark
  ASSERT_TRUE(want.count("time_to_engage_lm_s"));
  const assess::ExerciseDesc d = app::StoreExerciseDesc(x, &expert);
  std::set<std::string> got;
  for (const auto& m : d.expert_metrics) got.insert(m.name);
  EXPECT_EQ(got, want);

  std::vector<assess::CurriculumRules> rules;
  std::vector<std::string> ids;
  for (const auto& e : all.value()) ids.push_back(e.exercise.id);
  for (const auto& f : curricula::CurriculumFiles(app::CurriculaDir()))
    if (auto c = curricula::LoadCurriculum(f, ids)) rules.push_back(app::CurriculumRulesOf(c.value(), all.value()));
  auto proficient = [&](double engage_factor) {
    std::vector<assess::AttemptRow> rows;
    for (int i = 0; i < 2; ++i) {
      assess::AttemptRow r;
      r.id = i + 1;
      r.exercise_id = x.id;
      r.version = x.version;
      r.start_ms = 1000 * (i + 1);
      r.status = assess::AttemptStatus::Complete;
      r.score = 100;
      r.pass = true;
      r.driver = assess::AttemptDriver::Keyboard;
      for (const auto& m : d.expert_metrics)
        r.metrics.push_back({m.name, m.name == "time_to_engage_lm_s" ? m.value * engage_factor : m.value, m.unit});
      rows.push_back(r);
    }
    const assess::Progress p = assess::ComputeProgress(rules, rows, {}, {d});
    for (const auto& t : p.tracks)
      for (const auto& st : t.stages)
        for (const auto& e : st.exercises)
          if (e.exercise_id == x.id) return e.proficient;
    ADD_FAILURE() << x.id << " is in no track";
    return false;
  };
  EXPECT_TRUE(proficient(1.0));
  EXPECT_FALSE(proficient(1.3));
}

// Issue 23: accepted without complaint before
TEST_F(ExerciseFile, IdsThatAreNotNamesAreRefused) {
  json j = Base();
  j["id"] = std::string(10000, 'x');
  const std::string big = Refusal(j);
  EXPECT_NE(big.find("ex.json: $.id: exercise id 'xxxx"), std::string::npos) << big.substr(0, 200);
  EXPECT_NE(big.find("(10000 bytes) must be 1 to 64 letters, digits"), std::string::npos) << big.substr(0, 200);
  EXPECT_LT(big.size(), 300u);
  j["id"] = "pci\x1b[2J\nx";
  const std::string ctl = Refusal(j);
  EXPECT_NE(ctl.find("'pci\\x1B[2J\\x0Ax'"), std::string::npos) << ctl;
  EXPECT_EQ(ctl.find('\x1b'), std::string::npos);
}

TEST_F(ExerciseFile, ADeviceListedTwiceIsRefused) {
  json j = Base();
  j["devices"].push_back("cath-5f-jl4");
  EXPECT_NE(Refusal(j).find("ex.json: $.devices[2]: device 'cath-5f-jl4' is listed twice"), std::string::npos) << Refusal(j);
}

TEST(CurriculumFile, AnExerciseInTwoStagesOrATrackTwiceIsRefused) {
  json j = Curriculum();
  j["tracks"][0]["stages"][1]["exercises"].push_back("a");
  auto c = curricula::ParseCurriculum(j.dump(), "c.json", {"a", "b"});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("c.json: $.tracks[0].stages[1].exercises[1]: exercise 'a' is already in a stage "
                                   "($.tracks[0].stages[0].exercises[0])"),
            std::string::npos)
      << c.error().message;
  j = Curriculum();
  j["tracks"].push_back(j["tracks"][0]);
  j["tracks"][1]["stages"][0]["id"] = "s3";
  j["tracks"][1]["stages"][1]["id"] = "s4";
  c = curricula::ParseCurriculum(j.dump(), "c.json", {"a", "b"});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("c.json: $.tracks[1].id: track id 'pci' is used twice (also $.tracks[0])"),
            std::string::npos)
      << c.error().message;
}

}  // namespace

// Issue 24: "sign_off" in unlock, a boolean, and only where there is a stage to sign off
TEST(CurriculumFile, SignOffIsABooleanOfARuleWithAStageBeforeIt) {
  json j = Curriculum();
  j["tracks"][0]["stages"][1]["unlock"]["sign_off"] = true;
  auto c = curricula::ParseCurriculum(j.dump(), "c.json", {"a", "b"});
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_TRUE(c.value().tracks[0].stages[1].unlock.sign_off);
  EXPECT_FALSE(c.value().tracks[0].stages[0].unlock.sign_off);
  j["tracks"][0]["stages"][1]["unlock"]["sign_off"] = "yes";
  auto bad = curricula::ParseCurriculum(j.dump(), "c.json", {"a", "b"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("c.json: $.tracks[0].stages[1].unlock.sign_off"), std::string::npos) << bad.error().message;
  json first = Curriculum();
  first["tracks"][0]["stages"][0]["unlock"] = {{"sign_off", true}};
  auto none = curricula::ParseCurriculum(first.dump(), "c.json", {"a", "b"});
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("c.json: $.tracks[0].stages[0].unlock.sign_off: a sign-off is of the stages this one "
                                      "comes after, and it comes after none"),
            std::string::npos)
      << none.error().message;
}
