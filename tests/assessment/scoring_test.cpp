// Rubric scoring and the debrief as pure functions of a run summary; the replay record's
// encoding, its refusals and the display-track playback.
#include <gtest/gtest.h>

#include "assess/replay.h"
#include "assess/scoring.h"

namespace {

assess::RunSummary SampleRun() {
  assess::RunSummary r;
  r.exercise_id = "x";
  r.exercise_version = 1;
  r.end_time = 100;
  r.metrics = {{"fluoro_time_s", 60, "s"}, {"contrast_mL", 10, "mL"}, {"wrong_branch_entries", 1, ""}};
  r.objectives = {{"engage", true, 40, true}, {"image", true, 50, true}, {"extra", false, -1, false}};
  return r;
}

assess::Rubric Rubric() {
  assess::Rubric b;
  b.pass_mark = 80;
  b.critical = {"perforation"};
  b.metrics = {{"fluoro_time_s", 30, 90, 50, ""}, {"contrast_mL", 10, 40, 30, ""}, {"wrong_branch_entries", 0, 2, 20, "wrong-branch"}};
  return b;
}

TEST(Scoring, PointsAreLinearBetweenTargetAndLimit) {
  const assess::ScoreResult s = assess::Score(SampleRun(), Rubric());
  ASSERT_EQ(s.items.size(), 3u);
  EXPECT_DOUBLE_EQ(s.items[0].points, 25);  // 60 s is half way from 30 to 90
  EXPECT_DOUBLE_EQ(s.items[1].points, 30);  // at the target
  EXPECT_DOUBLE_EQ(s.items[2].points, 10);  // 1 of 0..2
  EXPECT_DOUBLE_EQ(s.score, 65);
  EXPECT_FALSE(s.pass);
  EXPECT_EQ(s.fail_reason, "score");
}

TEST(Scoring, PassNeedsObjectivesAndNoCriticalError) {
  assess::RunSummary r = SampleRun();
  r.metrics[0].value = 30;
  assess::ScoreResult s = assess::Score(r, Rubric());
  EXPECT_DOUBLE_EQ(s.score, 90);
  EXPECT_TRUE(s.pass) << s.fail_reason;  // the optional objective "extra" does not count

  r.objectives[1].met = false;
  s = assess::Score(r, Rubric());
  EXPECT_FALSE(s.pass);
  EXPECT_EQ(s.fail_reason, "objective-image");

  r = SampleRun();
  r.metrics[0].value = 30;
  r.critical.push_back({"perforation", 12.5, "LAD mid", "the wire perforated"});
  r.critical.push_back({"fluoro-limit", 80, "", "not named by the rubric"});
  s = assess::Score(r, Rubric());
  EXPECT_FALSE(s.pass);
  EXPECT_EQ(s.fail_reason, "perforation");
  ASSERT_EQ(s.critical.size(), 1u);  // only what the rubric names fails
  EXPECT_DOUBLE_EQ(s.score, 90);     // a critical error fails without changing the points
}

TEST(Scoring, MetricOverItsCriticalLimitFails) {
  assess::RunSummary r = SampleRun();
  r.metrics[0].value = 30;
  r.metrics[2].value = 3;
  const assess::ScoreResult s = assess::Score(r, Rubric());
  EXPECT_FALSE(s.pass);
  EXPECT_EQ(s.fail_reason, "wrong-branch");
}

TEST(Scoring, MissingMetricScoresNothing) {
  assess::RunSummary r = SampleRun();
  r.metrics.erase(r.metrics.begin());
  const assess::ScoreResult s = assess::Score(r, Rubric());
  EXPECT_FALSE(s.items[0].present);
  EXPECT_DOUBLE_EQ(s.items[0].points, 0);
}

TEST(Scoring, DebriefSaysEverythingInWords) {
  assess::Exercise ex;
  ex.title = "Test exercise";
  ex.rubric = Rubric();
  ex.objectives = {{"engage", assess::ObjectiveKind::Engage, "cath", {"left main"}}, {"image", assess::ObjectiveKind::Image}};
  assess::RunSummary r = SampleRun();
  r.critical.push_back({"perforation", 12.5, "LAD mid", "the wire perforated the vessel wall"});
  const auto s = assess::Score(r, ex.rubric);
  const auto d = assess::Debrief(ex, r, s);
  std::string all;
  for (const auto& l : d) all += l + "\n";
  EXPECT_NE(all.find("score 65 of 100, pass mark 80. Failed: a critical error (perforation)."), std::string::npos) << all;
  EXPECT_NE(all.find("Perforation at 12.5 s in the LAD mid: the wire perforated the vessel wall."), std::string::npos) << all;
  EXPECT_NE(all.find("Objective engage 'engage' (left main): met at 40 s."), std::string::npos) << all;
  EXPECT_NE(all.find("fluoroscopy time: 60 s (target 30 s, limit 90 s): 25.0 of 50 points, above the target."),
            std::string::npos)
      << all;
}

assess::ReplayRecord Record() {
  assess::ReplayRecord r;
  r.exercise_id = "x";
  r.exercise_version = 2;
  r.exercise_text = "{}";
  r.build_id = "b";
  r.anatomy = "pci_standard";
  r.slot_names = {"cath", "wire"};
  r.steps = 3000;
  r.summary = SampleRun();
  r.summary.timeline = {{1.0, "Injection", "cath", "left main", 8}, {2.5, "Cine", "", "", 0}};
  r.summary.curves = {{0, 0.1f, 0}, {0.1f, 0.2f, 1}};
  r.score = 65;
  r.fail_reason = "score";
  assess::InputEntry ins;
  ins.kind = assess::InputEntry::Kind::Insert;
  ins.slot = 0;
  ins.device = "cath-5f-jl4";
  r.inputs.push_back(ins);
  assess::InputEntry cmd;
  cmd.step = 10;
  cmd.input.instrument[0].push_velocity = 0.04;
  cmd.input.procedure.inject = true;
  cmd.input.procedure.inject_mL = 8;
  cmd.input.procedure.fluoro = sim::ProcedureCommand::Pedal::On;
  r.inputs.push_back(cmd);
  r.events.push_back({100, 3, 0, 0.1, 11, 0, 8});
  r.hashes = {{1000, 0x0123456789abcdefull}, {2000, 42}, {3000, ~0ull}};
  for (int i = 0; i < 90; ++i) {
    assess::DisplayFrame f;
    f.t = i / 30.f;
    f.depth[0] = 0.5f + i * 1e-3f;
    f.depth[1] = -1;
    f.lao_deg = 30;
    f.fluoro = i > 10;
    for (int k = 0; k < 100 + i; ++k) f.centreline.push_back({k * 2e-3f, 0.1f, i < 45 ? 0.f : 0.01f});
    f.opacity.assign(30, static_cast<uint8_t>(i));
    r.frames.push_back(f);
  }
  return r;
}

TEST(Replay, RoundTrip) {
  const assess::ReplayRecord r = Record();
  const std::string bytes = assess::EncodeReplay(r);
  auto d = assess::DecodeReplay(bytes, "r.rec");
  ASSERT_TRUE(d.ok()) << d.error().message;
  const assess::ReplayRecord& x = d.value();
  EXPECT_EQ(x.exercise_id, "x");
  EXPECT_EQ(x.exercise_version, 2);
  EXPECT_EQ(x.slot_names, r.slot_names);
  ASSERT_EQ(x.inputs.size(), 2u);
  EXPECT_EQ(x.inputs[0].device, "cath-5f-jl4");
  EXPECT_EQ(x.inputs[1].input.instrument[0].push_velocity, 0.04);  // bit for bit
  EXPECT_EQ(x.inputs[1].input.procedure.fluoro, sim::ProcedureCommand::Pedal::On);
  EXPECT_TRUE(x.inputs[1].input.procedure.inject);
  ASSERT_EQ(x.hashes.size(), 3u);
  EXPECT_EQ(x.hashes[0].hash, 0x0123456789abcdefull);
  EXPECT_EQ(x.hashes[2].hash, ~0ull);
  EXPECT_EQ(x.summary.metrics[0].value, 60);
  EXPECT_EQ(x.summary.timeline[0].segment, "left main");
  ASSERT_EQ(x.frames.size(), 90u);
  EXPECT_NEAR(x.frames[89].centreline.back().x, r.frames[89].centreline.back().x, 1e-4);
  // the display sample that moved 10 mm (frame 45) follows; sub-dead-band jitter would not
  EXPECT_NEAR(x.frames[50].centreline[3].z, 0.01, 1e-4);
  EXPECT_EQ(x.frames[60].opacity[5], 60);
  EXPECT_FLOAT_EQ(x.frames[0].depth[1], -1);
}

TEST(Replay, TruncatedRefused) {
  const std::string bytes = assess::EncodeReplay(Record());
  auto d = assess::DecodeReplay(bytes.substr(0, bytes.size() - 10), "r.rec");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("r.rec: truncated: the header gives"), std::string::npos) << d.error().message;
  d = assess::DecodeReplay(bytes.substr(0, 5), "r.rec");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("not a replay record"), std::string::npos);
}

TEST(Replay, EditedRefused) {
  std::string bytes = assess::EncodeReplay(Record());
  for (size_t at : {size_t{30}, bytes.size() / 2, bytes.size() - 3}) {
    std::string e = bytes;
    e[at] = static_cast<char>(e[at] ^ 0x40);
    auto d = assess::DecodeReplay(e, "r.rec");
    ASSERT_FALSE(d.ok()) << at;
    const std::string& m = d.error().message;
    EXPECT_TRUE(m.find("damaged") != std::string::npos || m.find("checksum mismatch") != std::string::npos) << m;
  }
  std::string foreign = "PK\x03\x04 not a record at all, but long enough";
  EXPECT_FALSE(assess::DecodeReplay(foreign, "r.rec").ok());
}

TEST(Replay, PlaybackSeeksStepsAndPlays) {
  const assess::ReplayRecord r = Record();
  assess::Playback p(r);
  EXPECT_NEAR(p.duration(), 89 / 30.0, 1e-6);
  p.Seek(1.0);
  EXPECT_EQ(p.frame_index(), 30);
  EXPECT_TRUE(p.Step(2));
  EXPECT_EQ(p.frame_index(), 32);
  EXPECT_TRUE(p.Step(-10));
  EXPECT_EQ(p.frame_index(), 22);
  p.Play(2.0);
  p.Advance(0.5);  // 1 s of replay at twice the speed
  EXPECT_NEAR(p.time(), 22 / 30.0 + 1.0, 1e-6);
  p.Advance(10);
  EXPECT_FALSE(p.playing());  // stopped at the end
  EXPECT_EQ(p.frame_index(), 89);
  EXPECT_FALSE(p.Step(1));
  const auto ev = p.EventsBetween(0, 3);
  EXPECT_EQ(p.EventsBetween(2, 3).size(), 1u);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[1].kind, "Cine");
  EXPECT_EQ(p.curves().size(), 2u);
}

}  // namespace
