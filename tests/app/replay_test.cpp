// Replay records of real exercise runs: verify re-simulates and accepts an honest record, names the
// first mismatch of an edited one (a metric, the input log), rescore applies a new rubric, seeking
// in a re-simulation restores snapshots, and a 10-minute attempt's record stays within 2 MB.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "assess/store.h"
#include "figures.h"
#include "files.h"
#include "cli/exercise_run.h"
#include "cli_run.h"
#include "sim/json_reader.h"

namespace {

std::string Temp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("irsim_replay_test_" + std::to_string(getpid()) + "_" + name)).string();
}


class ReplayFile : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto entry = app::FindExercise("pci-diagnostic-left");
    ASSERT_TRUE(entry.ok()) << entry.error().message;
    exercise_ = new assess::Exercise(entry.value().exercise);
    const std::string script = app::CurriculaDir() + "/exercises/pci-diagnostic-left.expert.txt";
    // ctest runs every case in its own process: the expert's run (the costly part) is made once per
    // build and content, and each case decodes it (a stale or damaged copy is simply made again)
    const std::string cached = CachedRecordPath(exercise_->source, script);
    if (auto bytes = sim::ReadContentFile(cached, 1 << 26); bytes.ok()) {
      if (auto r = assess::DecodeReplay(bytes.value(), cached); r.ok()) record_ = new assess::ReplayRecord(r.value());
    }
    if (!record_) {
      auto run = app::RunExercise(*exercise_, script);
      ASSERT_TRUE(run.ok()) << run.error().message;
      record_ = new assess::ReplayRecord(run.value().record);
      const std::string tmp = cached + "." + std::to_string(getpid());
      simtest::WriteFile(tmp, assess::EncodeReplay(*record_));
      std::filesystem::rename(tmp, cached);  // atomic: a parallel case reads a whole file or none
    }
    path_ = new std::string(Temp("expert.rec"));
    simtest::WriteFile(*path_, assess::EncodeReplay(*record_));
  }
  /// The cache's name: this test binary (its size and time) and the exercise and script texts.
  static std::string CachedRecordPath(const std::string& exercise_file, const std::string& script) {
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    std::string key = exe.string();
    if (!ec) {
      key += std::to_string(std::filesystem::file_size(exe, ec));
      key += std::to_string(std::filesystem::last_write_time(exe, ec).time_since_epoch().count());
    }
    for (const std::string& f : {exercise_file, script})
      if (auto text = sim::ReadContentFile(f); text.ok()) key += text.value();
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016zx", std::hash<std::string>{}(key));
    return (std::filesystem::temp_directory_path() / ("irsim_replay_fixture_" + std::string(hex) + ".rec")).string();
  }
  static void TearDownTestSuite() {
    std::filesystem::remove(*path_);
    delete exercise_;
    delete record_;
    delete path_;
  }
  static assess::Exercise* exercise_;
  static assess::ReplayRecord* record_;
  static std::string* path_;
};
assess::Exercise* ReplayFile::exercise_ = nullptr;
assess::ReplayRecord* ReplayFile::record_ = nullptr;
std::string* ReplayFile::path_ = nullptr;

TEST_F(ReplayFile, InfoAndVerify) {
  auto info = apptest::Irsim({"replay", "info", *path_});
  EXPECT_EQ(info.code, 0) << info.all();
  EXPECT_NE(info.out.find("exercise pci-diagnostic-left version " + std::to_string(exercise_->version)), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("score 100.0, pass"), std::string::npos) << info.out;
  auto v = apptest::Irsim({"replay", "verify", *path_});
  EXPECT_EQ(v.code, 0) << v.all();
  EXPECT_NE(v.out.find("verified: " + std::to_string(record_->hashes.size()) + " state hashes"), std::string::npos) << v.out;
  // without a database, it says what it checked the exercise against, and what not
  EXPECT_NE(v.out.find("checked against the shipped exercise "), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("only (no --db: whether a database stored this record is not checked)"), std::string::npos) << v.out;
}

// the metrics are compared once every state hash agreed, at the record's end: a 2-second run
// with one injection (not the expert's minute) makes the record re-simulated to its end
TEST_F(ReplayFile, EditedMetricIsCaught) {
  const std::string script = Temp("inject.txt");
  simtest::WriteFile(script, "0 insert cath cath-5f-jl4\n+ push cath 40 mm at 40 mm/s\n+ inject cath 3 mL at 4 mL/s\n+ hold 0.2 s\n");
  auto run = app::RunExercise(*exercise_, script);
  ASSERT_TRUE(run.ok()) << run.error().message;
  assess::ReplayRecord r = run.value().record;
  const assess::MetricValue* given = assess::FindValue(run.value().summary, "contrast_mL");
  ASSERT_TRUE(given);
  EXPECT_NEAR(given->value, 3, 1e-6);
  for (auto& m : r.summary.metrics)
    if (m.name == "contrast_mL") m.value = 1;  // claims less contrast than was given
  const std::string p = Temp("metric.rec");
  simtest::WriteFile(p, assess::EncodeReplay(r));  // a valid checksum: only re-simulation can tell
  auto v = apptest::Irsim({"replay", "verify", p});
  EXPECT_EQ(v.code, 1) << v.all();
  EXPECT_NE(v.err.find("metric contrast_mL recorded 1, re-simulated 3"), std::string::npos) << v.err;
  // the honest record verifies
  simtest::WriteFile(p, assess::EncodeReplay(run.value().record));
  auto honest = apptest::Irsim({"replay", "verify", p});
  EXPECT_EQ(honest.code, 0) << honest.all();
  std::filesystem::remove(p);
  std::filesystem::remove(script);
}

TEST_F(ReplayFile, EditedInputLogIsCaught) {
  assess::ReplayRecord r = *record_;
  bool edited = false;
  for (auto& e : r.inputs)
    if (!edited && e.kind == assess::InputEntry::Kind::Command && e.input.instrument[0].push_velocity > 0) {
      e.input.instrument[0].push_velocity *= 1.01;  // the hand pushed 1 % faster
      edited = true;
    }
  ASSERT_TRUE(edited);
  const std::string p = Temp("inputs.rec");
  simtest::WriteFile(p, assess::EncodeReplay(r));
  auto v = apptest::Irsim({"replay", "verify", p});
  EXPECT_EQ(v.code, 1) << v.all();
  EXPECT_NE(v.err.find(": state hash "), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("differs: recorded"), std::string::npos) << v.err;
  std::filesystem::remove(p);
}

TEST_F(ReplayFile, TruncatedFileRefused) {
  auto bytes = sim::ReadContentFile(*path_, 1 << 26);
  ASSERT_TRUE(bytes.ok());
  const std::string p = Temp("cut.rec");
  simtest::WriteFile(p, bytes.value().substr(0, bytes.value().size() / 2));
  for (const char* verb : {"info", "verify"}) {
    auto v = apptest::Irsim({"replay", verb, p});
    EXPECT_EQ(v.code, 1) << v.all();
    EXPECT_NE(v.err.find(p + ": truncated: the header gives"), std::string::npos) << v.err;
  }
  auto rs = apptest::Irsim({"rescore", p});
  EXPECT_EQ(rs.code, 1);
  std::filesystem::remove(p);
}

TEST_F(ReplayFile, RescoreWithANewRubric) {
  auto same = apptest::Irsim({"rescore", *path_, "--json"});
  ASSERT_EQ(same.code, 0) << same.all();
  EXPECT_EQ(nlohmann::json::parse(same.out)["score"].get<double>(), record_->score);
  // a stricter rubric: the contrast target is 4 mL (the run used 16 of a 40 mL limit)
  auto text = sim::ReadContentFile(exercise_->source);
  ASSERT_TRUE(text.ok());
  nlohmann::json ex = nlohmann::json::parse(text.value());
  for (auto& m : ex["rubric"]["metrics"])
    if (m["metric"] == "contrast_mL") m["target"] = 4;
  const std::string p = Temp("strict.json");
  simtest::WriteFile(p, ex.dump());
  auto strict = apptest::Irsim({"rescore", *path_, "--exercise", p, "--json"});
  ASSERT_EQ(strict.code, 0) << strict.all();
  const double score = nlohmann::json::parse(strict.out)["score"].get<double>();
  EXPECT_NEAR(score, 100 - 20 * (16.0 - 4) / (40 - 4), 0.06);  // contrast weighs 20 of 100
  std::filesystem::remove(p);
}

TEST_F(ReplayFile, SeekingBackRestoresASnapshot) {
  auto sim_r = app::ReplaySimulation::Create(*record_, *exercise_, 5);
  ASSERT_TRUE(sim_r.ok()) << sim_r.error().message;
  app::ReplaySimulation& s = *sim_r.value();
  ASSERT_TRUE(s.Seek(30).ok());
  EXPECT_EQ(s.step(), 30000);
  const uint64_t h30 = s.world().StateHash();
  // the recorded hash at 30 s is this state's
  for (const auto& h : record_->hashes) {
    if (h.step == 30000) EXPECT_EQ(h.hash, h30);
  }
  EXPECT_GE(s.snapshots(), 7);
  const int64_t before = s.steps_computed();
  ASSERT_TRUE(s.Seek(12).ok());  // back: from the 10 s snapshot, 2000 steps
  EXPECT_EQ(s.steps_computed() - before, 2000);
  ASSERT_TRUE(s.Seek(30).ok());  // forward again: from the 30 s snapshot, no step at all
  EXPECT_EQ(s.world().StateHash(), h30);
  EXPECT_EQ(s.steps_computed() - before, 2000);
}

// issue 12 in replays, issue 21's start states: a run that starts from the exercise's start and
// inflates balloons records the therapy commands but no start (no place entries: the start is the
// exercise text's, which the record carries), and its record verifies by re-simulation from it.
TEST(ReplayTherapy, BalloonAndStentRunRecordsAndVerifies) {
  auto entry = app::FindExercise("pci-lad-stent");
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  ASSERT_EQ(entry.value().exercise.start.size(), 3u);  // guide, wire, balloon
  auto run = app::RunExercise(entry.value().exercise, app::CurriculaDir() + "/exercises/pci-lad-stent.expert.txt");
  ASSERT_TRUE(run.ok()) << run.error().message;
  const assess::ReplayRecord& rec = run.value().record;
  int places = 0, inflations = 0;
  for (const auto& e : rec.inputs) {
    places += e.kind == assess::InputEntry::Kind::Place;
    inflations += e.kind == assess::InputEntry::Kind::Command && e.input.procedure.inflate;
  }
  EXPECT_EQ(places, 0);
  EXPECT_NE(rec.exercise_text.find("\"start\""), std::string::npos);
  EXPECT_GE(inflations, 2);   // predilation and deployment
  const std::string path = Temp("stent.rec");
  simtest::WriteFile(path, assess::EncodeReplay(rec));
  auto v = apptest::Irsim({"replay", "verify", path});
  EXPECT_EQ(v.code, 0) << v.all();
  EXPECT_NE(v.out.find("verified: " + std::to_string(rec.hashes.size()) + " state hashes"), std::string::npos) << v.out;
  std::filesystem::remove(path);
}

// issue 15: a 10-minute scripted attempt's record is at most 2 MB (and decodes). ctest runs the
// script's first 2 minutes and holds its record to a fifth of that (the record's fixed part counts
// in full, so this is stricter); the whole 10 minutes runs under the validation label
// (tests/validation/replay_size_test.cpp). Its verify is InfoAndVerify's code, on the expert record.
TEST(ReplaySize, TwoMinutesOfALongAttemptWithinAFifthOfTwoMegabytes) {
  auto entry = app::FindExercise("pci-diagnostic-left");
  ASSERT_TRUE(entry.ok());
  assess::Exercise ex = entry.value().exercise;
  ex.limits.procedure_s = 120;  // the attempt ends at 2 minutes
  ex.limits.fluoro_s = 0;
  auto run = app::RunExercise(ex, std::string(IRSIM_SOURCE_DIR) + "/tests/app/ten_minute_attempt.txt");
  ASSERT_TRUE(run.ok()) << run.error().message;
  EXPECT_GE(run.value().summary.end_time, 119.9);
  const std::string bytes = assess::EncodeReplay(run.value().record);
  simtest::RecordFigures("two_minute_attempt", "2-minute attempt: %.1f s simulated, %zu display frames, record %zu bytes, %.1f s CPU\n",
              run.value().summary.end_time, run.value().record.frames.size(), bytes.size(), run.value().cpu_time_s);
  EXPECT_LE(bytes.size(), (2u << 20) / 5);
  auto back = assess::DecodeReplay(bytes, "two.rec");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back.value().frames.size(), run.value().record.frames.size());
  EXPECT_GE(back.value().frames.size(), 30u * 119);
}

// Issue 23: a record whose rubric was edited and whose checksum (FNV-1a, anyone can recompute
// it) was recomputed "verified" with the forged score. Without a database the exercise text is
// checked against the shipped file, and verify says that is all it checked.
TEST_F(ReplayFile, AnEditedRubricIsRefusedWhateverItsChecksum) {
  assess::ReplayRecord r = *record_;
  nlohmann::json ex = nlohmann::json::parse(r.exercise_text);
  ex["rubric"]["pass_mark"] = 0;
  r.exercise_text = ex.dump(2);
  const std::string p = Temp("rubric.rec");
  simtest::WriteFile(p, assess::EncodeReplay(r));
  auto v = apptest::Irsim({"replay", "verify", p});
  EXPECT_EQ(v.code, 1) << v.all();
  EXPECT_NE(v.err.find(p + ": the exercise text in the record ('pci-diagnostic-left' version " + std::to_string(exercise_->version) + ", sha256 "), std::string::npos)
      << v.err;
  EXPECT_NE(v.err.find("is not the shipped "), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("its rubric or objectives were changed"), std::string::npos) << v.err;
  std::filesystem::remove(p);
}

// A header that would cost an hour of re-simulation, or gigabytes, is refused before any work.
TEST_F(ReplayFile, HeaderLiesAreRefusedBeforeAnyWork) {
  auto refused = [&](assess::ReplayRecord r, const std::string& why) {
    const std::string p = Temp("header.rec");
    simtest::WriteFile(p, assess::EncodeReplay(r));
    auto v = apptest::Irsim({"replay", "verify", p});
    EXPECT_EQ(v.code, 1) << v.all();
    EXPECT_NE(v.err.find(p + ": " + why), std::string::npos) << v.err;
    std::filesystem::remove(p);
  };
  assess::ReplayRecord r = *record_;
  r.steps = 3600000;  // an hour, for a run of about a minute
  refused(r, "the header's steps 3600000 needs 3600 state hashes");
  r = *record_;
  r.steps = 36000000000;
  refused(r, "the header's steps 36000000000 is outside 0..3601000");
  r = *record_;
  r.anatomy = "nowhere";
  refused(r, "the record's anatomy 'nowhere' is not its exercise's");
  r = *record_;
  r.inputs.back().step = r.steps + 10;
  refused(r, "input log entry " + std::to_string(r.inputs.size() - 1) + " is at step");
  // a payload size of 2 GiB, and one more than deflate could make of the compressed bytes
  auto bytes = sim::ReadContentFile(*path_, 1 << 26);
  ASSERT_TRUE(bytes.ok());
  for (const uint32_t raw : {uint32_t{1} << 31, static_cast<uint32_t>(bytes.value().size() * 1100)}) {
    std::string b = bytes.value();
    for (int i = 0; i < 4; ++i) b[8 + i] = static_cast<char>(raw >> (8 * i));
    const std::string p = Temp("size.rec");
    simtest::WriteFile(p, b);
    auto v = apptest::Irsim({"replay", "verify", p});
    EXPECT_EQ(v.code, 1) << v.all();
    EXPECT_NE(v.err.find(p + ": payload size " + std::to_string(raw) + " is implausible"), std::string::npos) << v.err;
    std::filesystem::remove(p);
  }
}

// With the database: the record must be one the store wrote (its MAC), the exercise the version
// the database registered, and verify says so. A 0.7 s run keeps the two re-simulations cheap.
TEST_F(ReplayFile, VerifyWithTheDatabaseChecksTheMacAndTheRegisteredVersion) {
  const std::string script = Temp("short.txt");
  simtest::WriteFile(script, "0 fluoro on 7.5 pps\n0.2 fluoro off\n");
  auto run = app::RunExercise(*exercise_, script);
  ASSERT_TRUE(run.ok()) << run.error().message;
  const assess::ReplayRecord& rec = run.value().record;
  const std::string file = Temp("short.rec");
  simtest::WriteFile(file, assess::EncodeReplay(rec));
  const std::string db = Temp("verify.db");
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db + ext);
  {
    assess::OpenOptions o;
    o.create = true;
    auto s = assess::Store::Open(db, o);
    ASSERT_TRUE(s.ok()) << s.error().message;
    auto root = s->SetupAdmin("root", "rootpass1", 0);
    ASSERT_TRUE(root.ok());
    ASSERT_TRUE(s->AddExercise(*root, app::StoreExerciseDesc(*exercise_)).ok());
    ASSERT_TRUE(s->AddUser(*root, "tom", assess::Role::Trainee, "tompass12").ok());
    auto tom = s->Login("tom", "tompass12", 0);
    ASSERT_TRUE(tom.ok());
    auto id = s->BeginAttempt(*tom, exercise_->id, exercise_->version, 0, app::ExerciseContentSha256(*exercise_));
    ASSERT_TRUE(id.ok()) << id.error().message;
    assess::AttemptResult ar;
    ar.end_ms = 1000;
    ar.score = rec.score;
    ar.pass = rec.pass;
    ar.record = assess::EncodeReplay(rec);
    ASSERT_TRUE(s->FinishAttempt(*tom, *id, ar).ok());
  }
  auto as_tom = [&](const std::vector<std::string>& args) {
    std::istringstream in("tompass12\n");
    std::streambuf* old = std::cin.rdbuf(in.rdbuf());
    auto r = apptest::Irsim(args);
    std::cin.rdbuf(old);
    return r;
  };
  auto stored = as_tom({"replay", "verify", "--attempt", "1", "--db", db, "--as", "tom"});
  EXPECT_EQ(stored.code, 0) << stored.all();
  EXPECT_NE(stored.out.find("as " + db + " registered it (sha256 "), std::string::npos) << stored.out;
  EXPECT_NE(stored.out.find("the record stored as attempt 1 (MAC ok)"), std::string::npos) << stored.out;
  // a file: found in the store by its bytes and MAC (the same bytes as the stored record)
  auto by_file = as_tom({"replay", "verify", file, "--db", db, "--as", "tom"});
  EXPECT_EQ(by_file.code, 0) << by_file.all();
  EXPECT_NE(by_file.out.find("attempt 1 (MAC ok)"), std::string::npos) << by_file.out;
  // a record the store did not write is refused before anything is re-simulated
  assess::ReplayRecord r = rec;
  r.fail_reason += " ";
  const std::string p = Temp("other.rec");
  simtest::WriteFile(p, assess::EncodeReplay(r));
  auto other = as_tom({"replay", "verify", p, "--db", db, "--as", "tom"});
  EXPECT_EQ(other.code, 1) << other.all();
  EXPECT_NE(other.err.find("holds no record with these bytes and its MAC that 'tom' may see"), std::string::npos) << other.err;
  auto usage = apptest::Irsim({"replay", "verify", "--attempt", "1"});
  EXPECT_EQ(usage.code, 2);
  EXPECT_NE(usage.err.find("--attempt N needs --db FILE"), std::string::npos) << usage.err;
  std::filesystem::remove(p);
  std::filesystem::remove(file);
  std::filesystem::remove(script);
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db + ext);
}

}  // namespace

// Issue 28: hints taken in a real run (`irsim run --hints-at`, as the window's Hint button does):
// each is an entry of the input log at its step, charged exactly its points, the physics untouched
// (the same state hashes as the run without them)
TEST_F(ReplayFile, HintsTakenCostExactlyTheirPointsAndLeaveThePhysicsAlone) {
  ASSERT_GE(exercise_->hints.size(), 2u);
  app::ExerciseRunOptions o;
  o.hint_at_s = {5, 20};
  auto run = app::RunExercise(*exercise_, app::CurriculaDir() + "/exercises/pci-diagnostic-left.expert.txt", o);
  ASSERT_TRUE(run.ok()) << run.error().message;
  const double cost = exercise_->hints[0].cost_points + exercise_->hints[1].cost_points;
  EXPECT_EQ(run->score.hints, 2);
  EXPECT_DOUBLE_EQ(run->score.hint_points, cost);
  EXPECT_DOUBLE_EQ(record_->score - run->score.score, cost);  // the expert's 100 less exactly the hints
  EXPECT_TRUE(run->score.pass);
  std::vector<int64_t> steps;
  for (const auto& e : run->record.inputs)
    if (e.kind == assess::InputEntry::Kind::Hint) steps.push_back(e.step);
  EXPECT_EQ(steps, (std::vector<int64_t>{5000, 20000}));
  ASSERT_EQ(run->record.hashes.size(), record_->hashes.size());
  EXPECT_EQ(run->record.hashes.back().hash, record_->hashes.back().hash);
  EXPECT_EQ(run->record.driver, "script");
  bool line = false;
  for (const auto& l : run->debrief)
    line = line || (l.rfind("Hints taken: 2 (at 5", 0) == 0 && l.ends_with("): -5 points."));
  EXPECT_TRUE(line);
}

TEST(RunHints, BadHintTimesAreRefusedByName) {
  const std::string script = app::CurriculaDir() + "/exercises/pci-diagnostic-left.expert.txt";
  auto r = apptest::Irsim({"run", "--exercise", "pci-diagnostic-left", "--script", script, "--hints-at", "5,x"});
  EXPECT_EQ(r.code, 2) << r.all();
  EXPECT_NE(r.err.find("--hints-at: 'x' is not a time in seconds"), std::string::npos) << r.err;
  r = apptest::Irsim({"run", "--exercise", "pci-diagnostic-left", "--script", script, "--hints-at", "20,5"});
  EXPECT_EQ(r.code, 2) << r.all();
  EXPECT_NE(r.err.find("'5' is not a time in seconds (0..3600, ascending"), std::string::npos) << r.err;
  r = apptest::Irsim({"run", "--exercise", "pci-diagnostic-left", "--script", script, "--hints-at", "1,2,3,4,5,6,7,8,9"});
  EXPECT_EQ(r.code, 2) << r.all();
  EXPECT_NE(r.err.find("--hints-at asks for 9 hints; exercise pci-diagnostic-left has"), std::string::npos) << r.err;
}
