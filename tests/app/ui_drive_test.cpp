// The trainee's path through the window, driven by `irsim ui-drive` files (tests/app/ui/*.events)
// on the real screens, offscreen (OSMesa), with a real database: first run, login right, wrong and
// locked, the home with locked and open stages, a briefing, progression opening the next stage
// once the rule is met (and not before), a debrief; then what the store holds afterwards.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>

#include "assess/progression.h"
#include "assess/replay.h"
#include "assess/store.h"
#include "cli/exercise_run.h"
#include "haptic/emulator.h"
#include "haptic/motion_profile.h"
#include "haptic/udp_socket.h"
#include "session/shipped.h"
#include "sim/script.h"
#include "ui/screens/exercise_screen.h"
#include "cli_run.h"
#include "files.h"

using apptest::Irsim;

namespace {

const std::string kEvents = std::string(IRSIM_SOURCE_DIR) + "/tests/app/ui/";
const std::string kAdminPw = "pw-admin-123", kTraineePw = "trainee-pw-1", kInstructorPw = "instr-pw-1";

class UiDrive : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/irsim_ui_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    db_ = dir_ + "/trainees.db";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // a database with the shipped curricula, the admin root and the trainee tom
  void MakeDb() {
    assess::OpenOptions o;
    o.create = true;
    auto s = assess::Store::Open(db_, o);
    ASSERT_TRUE(s.ok()) << s.error().message;
    auto admin = s->SetupAdmin("root", kAdminPw, 0);
    ASSERT_TRUE(admin.ok());
    const app::Registered r = app::RegisterShipped(*s, *admin);
    ASSERT_TRUE(r.problems.empty()) << r.problems.front();
    ASSERT_TRUE(s->AddUser(*admin, "tom", assess::Role::Trainee, kTraineePw).ok());
  }

  // finished attempts of tom, stored as the store stores any (scores and metrics given)
  void AddAttempts(const std::vector<std::pair<std::string, double>>& attempts) {
    auto s = assess::Store::Open(db_);
    ASSERT_TRUE(s.ok());
    auto admin = s->Login("root", kAdminPw, 0);
    ASSERT_TRUE(admin.ok());
    std::vector<assess::BulkAttempt> bulk;
    int64_t t = 1782864000000;
    for (const auto& [id, score] : attempts) {
      assess::BulkAttempt b;
      b.trainee = "tom";
      b.exercise_id = id;
      b.version = app::FindExercise(id).value().exercise.version;  // the shipped version the store registered
      b.start_ms = t += 3600000;
      b.result.end_ms = b.start_ms + 120000;
      b.result.score = score;
      b.result.pass = score >= 80;
      b.result.metrics = {{"procedure_time_s", 110, "s"}, {"fluoro_time_s", 41, "s"}, {"contrast_mL", 18, "mL"}};
      b.result.objectives = {{"engage_lm", true, "met at 41.6 s"}, {"image_rao_cau", score >= 80, score >= 80 ? "met at 80.2 s" : "not met"}};
      b.result.events = {{112, "Debrief", std::string(score >= 80 ? "Passed" : "Failed: the objective 'image_rao_cau' was not met") + "."}};
      bulk.push_back(b);
    }
    ASSERT_TRUE(s->BulkAddAttempts(*admin, bulk).ok());
  }

  apptest::CliRun Drive(const std::string& events) {
    return Irsim({"ui-drive", "--events", kEvents + events, "--db", db_, "--out", dir_ + "/shots"});
  }

  // what a drive stored, as tom sees it: the store opened, tom logged in, his attempts listed
  struct AsTom {
    std::optional<assess::Store> store;
    std::optional<assess::Actor> tom;
    std::vector<assess::AttemptRow> attempts;
  };
  void OpenAsTom(AsTom* as) {
    auto s = assess::Store::Open(db_);
    ASSERT_TRUE(s.ok()) << s.error().message;
    as->store.emplace(std::move(s.value()));
    auto tom = as->store->Login("tom", kTraineePw, 0);
    ASSERT_TRUE(tom.ok()) << tom.error().message;
    as->tom = tom.value();
    auto list = as->store->ListAttempts(*as->tom, {});
    ASSERT_TRUE(list.ok()) << list.error().message;
    as->attempts = list.value();
  }
  // ... and the drive stored exactly one attempt
  void OpenAsTomWithOneAttempt(AsTom* as) {
    ASSERT_NO_FATAL_FAILURE(OpenAsTom(as));
    ASSERT_EQ(as->attempts.size(), 1u);
  }

  // tom's stored attempt `id`, exported by `irsim attempts export`, verifies with `irsim replay verify`
  void ExpectExportedRecordVerifies(int64_t id) {
    std::ofstream(dir_ + "/pw") << kTraineePw << "\n";
    const std::string rec = dir_ + "/window.irsim-replay";
    const std::string cmd = std::string("\"") + IRSIM_EXE + "\" attempts export " + std::to_string(id) + " --record " + rec +
                            " --as tom --db " + db_ + " < " + dir_ + "/pw > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const auto v = Irsim("replay verify " + rec);
    EXPECT_EQ(v.code, 0) << v.all();
  }

  // tom's attempt of pci-diagnostic-left played by its contrast-limit novice script (a critical
  // error at 64.4 s), stored with its record as `irsim run --as tom` stores it; ines teaches tom
  // and ann (cohort c1), ivan teaches nobody; ann has an attempt of her own (attempt 2)
  void MakeReviewDb() {
    MakeDb();
    static const int version = app::FindExercise("pci-diagnostic-left").value().exercise.version;
    static const app::ExerciseRunResult run = [] {
      auto ex = app::FindExercise("pci-diagnostic-left");
      auto r = app::RunExercise(ex.value().exercise,
                                app::CurriculaDir() + "/exercises/pci-diagnostic-left.novice-contrast-limit.txt");
      return r.ok() ? std::move(r.value()) : app::ExerciseRunResult{};
    }();
    ASSERT_FALSE(run.summary.critical.empty()) << "the novice run ends in its critical error";
    auto s = assess::Store::Open(db_);
    ASSERT_TRUE(s.ok());
    auto admin = s->Login("root", kAdminPw, 0);
    ASSERT_TRUE(admin.ok());
    ASSERT_TRUE(s->AddUser(*admin, "ines", assess::Role::Instructor, kInstructorPw).ok());
    ASSERT_TRUE(s->AddUser(*admin, "ivan", assess::Role::Instructor, kInstructorPw).ok());
    ASSERT_TRUE(s->AddCohort(*admin, "c1", "ines").ok());
    ASSERT_TRUE(s->AddToCohort(*admin, "c1", "tom").ok());
    ASSERT_TRUE(s->AddUser(*admin, "ann", assess::Role::Trainee, kTraineePw, "c1").ok());
    assess::BulkAttempt tom{"tom", "pci-diagnostic-left", version, 1782864000000, app::StoreResult(run)};
    tom.result.end_ms = tom.start_ms + 70000;
    assess::BulkAttempt ann = tom;
    ann.trainee = "ann";
    ann.start_ms += 3600000;
    ann.result.end_ms += 3600000;
    ASSERT_TRUE(s->BulkAddAttempts(*admin, {tom, ann}).ok());
    critical_t_ = run.summary.critical.front().t;
  }

  // `irsim ui-snapshot --screen player` as `who` (the password on standard input)
  int SnapshotPlayer(const std::string& who, const std::string& pw, int64_t attempt, std::string* said) {
    std::ofstream(dir_ + "/pw") << pw << "\n";
    const std::string cmd = std::string("\"") + IRSIM_EXE + "\" ui-snapshot --screen player --db " + db_ + " --as " + who +
                            " --attempt " + std::to_string(attempt) + " --at 64.4 --out " + dir_ + "/" + who + ".png < " +
                            dir_ + "/pw 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    char buf[512];
    said->clear();
    while (size_t n = fread(buf, 1, sizeof buf, p)) said->append(buf, n);
    return pclose(p);
  }

  std::string dir_, db_;
  double critical_t_ = 0;
};

}  // namespace

TEST_F(UiDrive, FirstRunCreatesTheDatabaseWithItsAdminAndTheCurricula) {
  const auto r = Drive("first_run.events");
  ASSERT_EQ(r.code, 0) << r.all();
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/shots/admin-home.png"));
  // the window's database: the admin logs in, the shipped curriculum's rules are there
  auto s = assess::Store::Open(db_);
  ASSERT_TRUE(s.ok()) << s.error().message;
  auto admin = s->Login("root", kAdminPw, 0);
  ASSERT_TRUE(admin.ok()) << admin.error().message;
  auto rules = s->ReadCurricula(*admin);
  ASSERT_TRUE(rules.ok());
  ASSERT_FALSE(rules->empty());
  EXPECT_EQ(rules->at(0).id, "core");
}

TEST_F(UiDrive, AWrongPasswordSaysSoAndTheRightOneOpensTheHome) {
  MakeDb();
  const auto r = Drive("login.events");
  EXPECT_EQ(r.code, 0) << r.all();
}

TEST_F(UiDrive, TheAtlasBuildsItsAnatomyOffTheUiThreadAndShowsIt) {
  MakeDb();
  const auto r = Drive("atlas.events");
  EXPECT_EQ(r.code, 0) << r.all();
}

TEST_F(UiDrive, FiveWrongPasswordsLockTheAccountAndTheScreenSaysForHowLong) {
  MakeDb();
  const auto r = Drive("locked.events");
  EXPECT_EQ(r.code, 0) << r.all();
}

TEST_F(UiDrive, TheHomeShowsLockedAndOpenStagesAndTheBriefingTheExercise) {
  MakeDb();
  const auto r = Drive("home_briefing.events");
  EXPECT_EQ(r.code, 0) << r.all();
}

TEST_F(UiDrive, TheNextStageOpensOnlyOnceTheRuleIsMet) {
  MakeDb();
  // two passes of the left, one of the right at 80+ with a fail between: still locked
  AddAttempts({{"pci-diagnostic-left", 85}, {"pci-diagnostic-left", 90}, {"pci-diagnostic-right", 84},
               {"pci-diagnostic-right", 60}, {"pci-diagnostic-right", 86}});
  auto locked = Drive("stage_locked.events");
  EXPECT_EQ(locked.code, 0) << locked.all();
  // the second pass in a row of the right opens the wiring stage (stenting waits for it)
  AddAttempts({{"pci-diagnostic-right", 88}});
  auto open = Drive("stage_open.events");
  EXPECT_EQ(open.code, 0) << open.all();
  // irsim progress says the same (the same function)
  std::ofstream(dir_ + "/pw") << kTraineePw << "\n";
  const std::string cmd = std::string("\"") + IRSIM_EXE + "\" progress --as tom --db " + db_ + " < " + dir_ + "/pw";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  EXPECT_EQ(pclose(p), 0) << out;
  EXPECT_NE(out.find("stage 4 Wiring a coronary lesion from the guide: open"), std::string::npos) << out;
  EXPECT_NE(out.find("stage 5 Coronary intervention: balloon and stent: locked"), std::string::npos) << out;
}

// Issue 28: a trainee learns to wire a lesion before the balloon and the stent. Past the diagnostic
// stage but not the wiring one, `irsim run --as` refuses tom the stenting exercise naming the wiring
// stage's rule and stores nothing (the wiring stage is open to him: TheNextStageOpensOnlyOnceTheRuleIsMet);
// two passes in a row of the wiring open it. (~2.5 s of CPU: two logins, one 0.2 s run)
TEST_F(UiDrive, StentingOpensOnlyOnceTheWiringStagesRuleIsMet) {
  MakeDb();
  AddAttempts({{"pci-diagnostic-left", 85}, {"pci-diagnostic-left", 90}, {"pci-diagnostic-right", 84},
               {"pci-diagnostic-right", 88}});
  std::ofstream(dir_ + "/pw") << kTraineePw << "\n";
  std::ofstream(dir_ + "/short.txt") << "0 fluoro on 7.5 pps\n0.2 fluoro off\n";
  const auto run_as_tom = [&](const std::string& exercise) {
    const std::string cmd = std::string("\"") + IRSIM_EXE + "\" run --exercise " + exercise + " --script " + dir_ +
                            "/short.txt --as tom --db " + db_ + " < " + dir_ + "/pw 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::pair<int, std::string> r{-1, ""};
    if (!p) return r;
    char buf[512];
    while (size_t n = fread(buf, 1, sizeof buf, p)) r.second.append(buf, n);
    const int st = pclose(p);
    r.first = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
  };
  const auto locked = run_as_tom("pci-lad-stent");
  EXPECT_EQ(locked.first, 1) << locked.second;
  EXPECT_NE(locked.second.find("locked: pass Wiring a coronary lesion from the guide twice in a row at 80 or more: exercise "
                               "'pci-lad-stent' is not open to 'tom' yet; nothing was stored"),
            std::string::npos)
      << locked.second;
  AddAttempts({{"pci-lad-wire", 92}, {"pci-lad-wire", 95}});
  const auto open = run_as_tom("pci-lad-stent");
  EXPECT_EQ(open.first, 0) << open.second;
  AsTom as;
  ASSERT_NO_FATAL_FAILURE(OpenAsTom(&as));
  int stents = 0;
  for (const auto& a : as.attempts) stents += a.exercise_id == "pci-lad-stent";
  EXPECT_EQ(stents, 1);  // the refused run stored nothing, the open one its attempt
}

TEST_F(UiDrive, AnExerciseFinishedBeforeItsObjectivesIsStoredNotPassedForThatReason) {
  MakeDb();
  const auto r = Drive("exercise_fail.events");
  ASSERT_EQ(r.code, 0) << r.all();
  AsTom as;
  ASSERT_NO_FATAL_FAILURE(OpenAsTom(&as));
  auto d = as.store->GetAttempt(*as.tom, 1);
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(d->row.status, assess::AttemptStatus::Complete);
  EXPECT_FALSE(d->row.pass);
  EXPECT_TRUE(d->record_ok) << d->record_problem;  // the window's record, checksummed as a scripted one's
}

// The exercise screen driven by keys through ui-drive (stepped clock, OSMesa): Finish stores the
// scored attempt, Complete, with a record that `irsim replay verify` accepts after `irsim attempts
// export`; Abort stores it Aborted with its record
TEST_F(UiDrive, AnExerciseDrivenByKeysIsFinishedScoredStoredAndItsRecordVerifies) {
  MakeDb();
  const auto r = Drive("exercise_finish.events");
  ASSERT_EQ(r.code, 0) << r.all();
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/shots/exercise.png"));
  AsTom as;
  ASSERT_NO_FATAL_FAILURE(OpenAsTomWithOneAttempt(&as));
  assess::Store* s = &*as.store;
  const assess::Actor* tom = &*as.tom;
  const assess::AttemptRow& a = as.attempts.front();
  EXPECT_EQ(a.status, assess::AttemptStatus::Complete);
  EXPECT_FALSE(a.pass);
  // issue 28: driven by ui-drive's file of keys, stored so and not counted
  EXPECT_EQ(a.driver, assess::AttemptDriver::UiDrive);
  EXPECT_FALSE(a.counts());
  auto d = s->GetAttempt(*tom, a.id);
  ASSERT_TRUE(d.ok());
  const assess::Metric* contrast = nullptr;
  for (const auto& m : d->metrics)
    if (m.name == "contrast_mL") contrast = &m;
  ASSERT_NE(contrast, nullptr);
  EXPECT_GT(contrast->value, 0) << "the I key's injection is in the stored metrics";
  // the hint taken: its cost stored with the attempt, an entry of the record's input log, and the
  // record says how the attempt was driven
  double hint_points = -1;
  for (const auto& m : d->metrics)
    if (m.name == "hint_points") hint_points = m.value;
  EXPECT_EQ(hint_points, 2);
  auto bytes = s->ReadRecord(*tom, a.id);
  ASSERT_TRUE(bytes.ok()) << bytes.error().message;
  auto rec = assess::DecodeReplay(bytes.value(), "stored");
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  EXPECT_EQ(rec->driver, "ui-drive");
  int hints = 0;
  for (const auto& e : rec->inputs) hints += e.kind == assess::InputEntry::Kind::Hint;
  EXPECT_EQ(hints, 1);
  // the stored record, exported, verifies as a scripted one does (the hint re-taken at its step)
  ExpectExportedRecordVerifies(a.id);
}

// pci-diagnostic-left to a pass by keys, clicks and waits after its expert script: the C-arm
// offers the exercise's views as preset buttons, so the image objectives can be met from the window
TEST_F(UiDrive, AnExerciseDrivenByKeysAfterItsExpertScriptPassesAndItsRecordVerifies) {
  MakeDb();
  const auto r = Drive("exercise_pass.events");
  ASSERT_EQ(r.code, 0) << r.all();
  AsTom as;
  ASSERT_NO_FATAL_FAILURE(OpenAsTomWithOneAttempt(&as));
  const assess::AttemptRow& a = as.attempts.front();
  EXPECT_EQ(a.status, assess::AttemptStatus::Complete);
  EXPECT_TRUE(a.pass);
  EXPECT_GE(a.score, 80);
  RecordProperty("score", std::to_string(a.score));
  auto d = as.store->GetAttempt(*as.tom, a.id);
  ASSERT_TRUE(d.ok());
  for (const auto& o : d->objectives) EXPECT_TRUE(o.met || o.name == "wire_to_root") << o.name << ": " << o.detail;
  ExpectExportedRecordVerifies(a.id);
}

// a chord holds its keys together; a key it does not know is refused by name and line
TEST_F(UiDrive, AnUnknownKeyInAChordIsRefusedByNameAndLine) {
  const std::string events = dir_ + "/chord.events";
  std::ofstream(events) << "key Shift+Up for 0.1 s\nkey F+Nope for 1 s\n";
  const auto r = Irsim({"ui-drive", "--events", events, "--db", db_, "--out", dir_ + "/shots"});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.all().find("unknown key 'Nope' in 'F+Nope'"), std::string::npos) << r.all();
  EXPECT_NE(r.all().find("chord.events:2"), std::string::npos) << r.all();
}

// `expect "TEXT" within S s` waits for what another process brings about; anything else after an
// expect's text, or a `within` on another verb, is refused with its line
TEST_F(UiDrive, AnExpectsWithinIsRefusedUnlessItIsSecondsByLine) {
  const std::string events = dir_ + "/within.events";
  for (const std::string& bad : {std::string("expect \"Name\" within soon\n"), std::string("expect \"Name\" soon\n"),
                                 std::string("click \"Name\" within 2 s\n")}) {
    std::ofstream(events) << "wait 0.1 s\n" << bad;
    const auto r = Irsim({"ui-drive", "--events", events, "--db", db_, "--out", dir_ + "/shots"});
    EXPECT_EQ(r.code, 2) << bad << r.all();
    EXPECT_NE(r.all().find("within.events:2: "), std::string::npos) << r.all();
    EXPECT_NE(r.all().find("needs one \"quoted\" text"), std::string::npos) << r.all();
  }
  // a text that never comes is a failure once its time is up, named by its line
  std::ofstream(events) << "expect \"Nothing like this\" within 0.5 s\n";
  const auto r = Irsim({"ui-drive", "--events", events, "--db", db_, "--out", dir_ + "/shots"});
  EXPECT_EQ(r.code, 1) << r.all();
  EXPECT_NE(r.all().find("within.events:1: expect \"Nothing like this\" failed"), std::string::npos) << r.all();
}

TEST_F(UiDrive, AnAbortedExerciseIsStoredAbortedWithItsRecord) {
  MakeDb();
  const auto r = Drive("exercise_abort.events");
  ASSERT_EQ(r.code, 0) << r.all();
  AsTom as;
  ASSERT_NO_FATAL_FAILURE(OpenAsTomWithOneAttempt(&as));
  EXPECT_EQ(as.attempts.front().status, assess::AttemptStatus::Aborted);
  auto rec = as.store->ReadRecord(*as.tom, as.attempts.front().id);
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  EXPECT_GT(rec->size(), 100u);
}

// A window killed (SIGKILL) mid-attempt: the journal the session's thread wrote at least once a
// second is what remains; the next open of the database finds the attempt incomplete, its record
// readable up to the last journal
TEST_F(UiDrive, AWindowKilledMidAttemptLeavesTheJournalledAttemptIncomplete) {
  MakeDb();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string events = kEvents + "exercise_long.events";
    std::freopen((dir_ + "/drive.log").c_str(), "w", stdout);
    std::freopen((dir_ + "/drive.err").c_str(), "w", stderr);
    execl(IRSIM_EXE, IRSIM_EXE, "ui-drive", "--events", events.c_str(), "--db", db_.c_str(), nullptr);
    _exit(127);
  }
  // until the attempt has been journalled twice (its record grows), at most 120 s on a loaded machine
  int64_t first = -1, bytes = 0;
  for (int i = 0; i < 60 && (first < 0 || bytes <= first); ++i) {
    sleep(2);  // a look every 2 s, on a connection of its own (the window's process is alive: it stays running)
    auto look = assess::Store::Open(db_);
    if (!look.ok()) continue;
    auto root = look->Login("root", kAdminPw, 0);
    if (!root.ok()) continue;
    auto list = look->ListAttempts(*root, {});
    if (!list.ok() || list->empty()) continue;
    auto d = look->GetAttempt(*root, list->front().id);
    if (!d.ok() || d->record_bytes == 0) continue;
    if (first < 0) first = d->record_bytes;
    bytes = d->record_bytes;
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_GT(first, 0) << "the attempt was journalled while it ran; ui-drive said: " << [&] {
    std::ifstream f(dir_ + "/drive.err");
    return std::string(std::istreambuf_iterator<char>(f), {});
  }();
  ASSERT_GT(bytes, first) << "and again, its record grown";
  AsTom as;
  ASSERT_NO_FATAL_FAILURE(OpenAsTomWithOneAttempt(&as));
  EXPECT_EQ(as.store->recovered_attempts(), 1);
  EXPECT_EQ(as.attempts.front().status, assess::AttemptStatus::Incomplete);
  auto rec = as.store->ReadRecord(*as.tom, as.attempts.front().id);
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  auto decoded = assess::DecodeReplay(*rec, "journal");
  ASSERT_TRUE(decoded.ok()) << decoded.error().message;
  EXPECT_GT(decoded->steps, 0);
}

// The review of a stored attempt (issue 24), on one review database (its novice run, ~10 s, made
// once): first the player opens only what the store lets the user see, then the instructor
// leaves feedback at its critical error.
// 1. The player opens only what the store lets the user see: a trainee another trainee's attempt,
// an instructor the attempt of a trainee they do not teach, each refused with the store's reason
// (through ui-snapshot, the window's OpenPlayer); the instructor who teaches tom opens it.
// 2. Issue 24: the instructor plays tom's attempt, jumps to its critical error by its marker and
// leaves feedback at that time (player_feedback.events); tom sees it on his home and debrief and
// opens the player there. The store holds the comment at the critical error's replay time.
TEST_F(UiDrive, TheReplayPlayerOpensOnlyWhatTheUserMaySeeAndAnInstructorLeavesFeedbackAtItsCriticalError) {
  MakeReviewDb();
  {
    std::string said;
    EXPECT_NE(SnapshotPlayer("ann", kTraineePw, 1, &said), 0);
    EXPECT_NE(said.find("Cannot open the replay of attempt 1: permission denied: ann may not see attempt 1: it is another trainee's"),
              std::string::npos) << said;
    EXPECT_NE(SnapshotPlayer("tom", kTraineePw, 2, &said), 0);
    EXPECT_NE(said.find("permission denied: tom may not see attempt 2"), std::string::npos) << said;
    EXPECT_NE(SnapshotPlayer("ivan", kInstructorPw, 1, &said), 0);
    EXPECT_NE(said.find("permission denied: ivan may not see attempt 1"), std::string::npos) << said;
    EXPECT_FALSE(std::filesystem::exists(dir_ + "/ivan.png"));
    ASSERT_EQ(SnapshotPlayer("ines", kInstructorPw, 1, &said), 0) << said;
    EXPECT_NE(said.find("the player screen"), std::string::npos) << said;
    EXPECT_TRUE(std::filesystem::exists(dir_ + "/ines.png"));
  }
  // then the instructor's review, on the same database (ines has only seen attempt 1 so far)
  const auto r = Drive("player_feedback.events");
  ASSERT_EQ(r.code, 0) << r.all();
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/shots/player-feedback.png"));
  auto s = assess::Store::Open(db_);
  ASSERT_TRUE(s.ok());
  auto tom = s->Login("tom", kTraineePw, 0);
  ASSERT_TRUE(tom.ok());
  auto d = s->GetAttempt(*tom, 1);
  ASSERT_TRUE(d.ok()) << d.error().message;
  ASSERT_EQ(d->feedback.size(), 1u);
  EXPECT_EQ(d->feedback[0].author, "ines");
  EXPECT_NEAR(d->feedback[0].replay_s, critical_t_, 1e-6) << "at the critical error the marker jumped to";
  EXPECT_NE(d->feedback[0].text.find("contrast limit"), std::string::npos);
  auto ann = s->Login("ann", kTraineePw, 0);
  ASSERT_TRUE(ann.ok());
  auto theirs = s->ListFeedback(*ann, "ann");
  ASSERT_TRUE(theirs.ok());
  EXPECT_TRUE(theirs->empty()) << "ann's attempt got none";
}

// [SECTION] the admin's screens (issue 24): users and cohorts, the audit log, and who may open them

namespace {

class AdminDrive : public UiDrive {
 protected:
  // MakeDb's root and tom, the instructor ina teaching cohort A (tom in it), tom's two attempts
  void SetUp() override {
    UiDrive::SetUp();
    MakeDb();
    auto s = assess::Store::Open(db_);
    ASSERT_TRUE(s.ok());
    auto root = s->Login("root", kAdminPw, 0);
    ASSERT_TRUE(root.ok());
    ASSERT_TRUE(s->AddUser(*root, "ina", assess::Role::Instructor, "instructor-pw-1").ok());
    ASSERT_TRUE(s->AddCohort(*root, "A", "ina").ok());
    ASSERT_TRUE(s->AddToCohort(*root, "A", "tom").ok());
  }
  // the events file with $DIR replaced by the test's folder (where the test writes its CSV files)
  apptest::CliRun DriveHere(const std::string& events) {
    std::ifstream in(kEvents + events);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    for (size_t at; (at = text.find("$DIR")) != std::string::npos;) text.replace(at, 4, dir_);
    std::ofstream(dir_ + "/" + events) << text;
    return Irsim({"ui-drive", "--events", dir_ + "/" + events, "--db", db_, "--out", dir_ + "/shots"});
  }
  std::vector<assess::UserInfo> Users() {
    auto s = assess::Store::Open(db_);
    auto root = s->Login("root", kAdminPw, 0);
    auto l = s->ListUsers(*root);
    return l.ok() ? *l : std::vector<assess::UserInfo>{};
  }
  const assess::UserInfo* User(const std::vector<assess::UserInfo>& all, const std::string& name) {
    for (const auto& u : all)
      if (u.name == name) return &u;
    return nullptr;
  }
};

}  // namespace

TEST_F(AdminDrive, AnImportWithABadRowStoresNothingThenTheGoodFileImportsEveryone) {
  std::ofstream(dir_ + "/bad.csv") << "name,role,cohort\nzoe.good,trainee,A\nbo.bad,surgeon,A\ncy.bad,trainee,Nowhere\n";
  std::ofstream(dir_ + "/good.csv") << "name,role,cohort\nana.lima,trainee,A\nben.okafor,trainee,A\ndr.sato,instructor,A\n";
  const auto r = DriveHere("admin_import.events");
  ASSERT_EQ(r.code, 0) << r.all();
  const auto users = Users();
  EXPECT_EQ(users.size(), 6u);
  EXPECT_EQ(User(users, "zoe.good"), nullptr) << "a good row of the refused file was stored";
  ASSERT_NE(User(users, "ana.lima"), nullptr);
  EXPECT_TRUE(User(users, "ana.lima")->must_change_password);
  EXPECT_EQ(User(users, "ana.lima")->cohorts, std::vector<std::string>{"A"});
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/bad.csv.passwords"));
  // the one-time passwords, for the admin alone; each logs in (to choose its own)
  const std::string file = dir_ + "/good.csv.passwords";
  struct stat st;
  ASSERT_EQ(::stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  std::ifstream in(file);
  int logins = 0;
  auto s = assess::Store::Open(db_);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    auto a = s->Login(line.substr(0, line.find('\t')), line.substr(line.find('\t') + 1), 0);
    ASSERT_TRUE(a.ok()) << line << ": " << a.error().message;
    EXPECT_TRUE(a->must_change_password);
    ++logins;
  }
  EXPECT_EQ(logins, 3);
}

TEST_F(AdminDrive, AResetPasswordMustBeChangedAtTheNextLogin) {
  const auto r = Drive("admin_reset.events");
  ASSERT_EQ(r.code, 0) << r.all();
  auto s = assess::Store::Open(db_);
  EXPECT_FALSE(s->Login("tom", "temporary-pw-1", 0).ok());
  EXPECT_FALSE(s->Login("tom", kTraineePw, 0).ok());
  auto tom = s->Login("tom", "toms-own-pw-1", 0);
  ASSERT_TRUE(tom.ok()) << tom.error().message;
  EXPECT_FALSE(tom->must_change_password);
}

TEST_F(AdminDrive, ALockedUserIsUnlockedAndLogsInAtOnce) {
  const auto r = Drive("admin_unlock.events");
  EXPECT_EQ(r.code, 0) << r.all();
}

TEST_F(AdminDrive, ADeactivatedUserIsRefusedAndTheirAttemptsAreKept) {
  AddAttempts({{"pci-diagnostic-left", 85}, {"pci-diagnostic-left", 60}});
  const auto r = Drive("admin_deactivate.events");
  ASSERT_EQ(r.code, 0) << r.all();
  const auto users = Users();
  ASSERT_NE(User(users, "tom"), nullptr);
  EXPECT_TRUE(User(users, "tom")->deactivated);
  EXPECT_EQ(User(users, "tom")->attempts, 2);
}

TEST_F(AdminDrive, ATraineeAndAnInstructorAreRefusedTheUsersAndAuditScreens) {
  const auto r = Drive("admin_denied.events");
  EXPECT_EQ(r.code, 0) << r.all();
}

TEST_F(AdminDrive, TheAuditLogIsFilteredByUserActionAndDate) {
  {
    auto s = assess::Store::Open(db_);
    EXPECT_FALSE(s->Login("tom", "wrong-1", 0).ok());
    EXPECT_FALSE(s->Login("tom", "wrong-2", 0).ok());
  }
  const auto r = Drive("admin_audit.events");
  EXPECT_EQ(r.code, 0) << r.all();
}

TEST_F(AdminDrive, ACohortAUserInItAndARoleAreSetInTheWindow) {
  const auto r = Drive("admin_roles.events");
  ASSERT_EQ(r.code, 0) << r.all();
  const auto users = Users();
  ASSERT_NE(User(users, "zed"), nullptr);
  EXPECT_EQ(User(users, "zed")->role, assess::Role::Instructor);
  EXPECT_TRUE(User(users, "zed")->must_change_password);
  EXPECT_EQ(User(users, "zed")->cohorts, std::vector<std::string>{"B"});
  EXPECT_EQ(User(users, "tom")->role, assess::Role::Instructor);
  EXPECT_TRUE(User(users, "tom")->cohorts.empty());
  EXPECT_EQ(User(users, "ina")->cohorts, (std::vector<std::string>{"A", "B"}));
}

// The anatomy jigsaw in the window (issue 25): the finished games are stored for the trainee with
// their mode, region, level, wrong attempts and hints, and the home shows the best of each.
TEST_F(UiDrive, TheJigsawSnapsAPieceHomeStopsOneAtAPlacedPieceAndStoresTheGame) {
  MakeDb();
  const auto r = Drive("jigsaw_assemble.events");
  ASSERT_EQ(r.code, 0) << r.all();
  auto s = assess::Store::Open(db_);
  ASSERT_TRUE(s.ok());
  auto tom = s->Login("tom", kTraineePw, 0);
  ASSERT_TRUE(tom.ok());
  auto games = s->ListJigsawResults(*tom, "tom");
  ASSERT_TRUE(games.ok());
  ASSERT_EQ(games->size(), 1u);
  const assess::JigsawResult& g = games->front();
  EXPECT_EQ(g.mode, "assemble");
  EXPECT_EQ(g.region, "coronary");
  EXPECT_EQ(g.level, 1);
  EXPECT_EQ(g.anatomy, "pci_standard");
  // two of three placed in a few seconds, no hint; the stopped piece's release may count once
  EXPECT_LE(g.wrong, 1);
  EXPECT_EQ(g.hints, 0);
  EXPECT_NEAR(g.score, 100.0 * 2 / 3 - 5 * g.wrong, 1e-9);
}

TEST_F(UiDrive, TheJigsawCountsAWrongNameAndAStepOffTheRoute) {
  MakeDb();
  const auto r = Drive("jigsaw_name_route.events");
  ASSERT_EQ(r.code, 0) << r.all();
  auto s = assess::Store::Open(db_);
  ASSERT_TRUE(s.ok());
  auto tom = s->Login("tom", kTraineePw, 0);
  ASSERT_TRUE(tom.ok());
  auto games = s->ListJigsawResults(*tom, "tom");
  ASSERT_TRUE(games.ok());
  ASSERT_EQ(games->size(), 2u);
  EXPECT_EQ((*games)[0].mode, "name");
  EXPECT_EQ((*games)[0].wrong, 1);
  EXPECT_EQ((*games)[1].mode, "route");
  EXPECT_EQ((*games)[1].wrong, 1);
  EXPECT_EQ((*games)[1].level, 3);  // route: every segment
}

// Issue 24: a stage whose rule asks for an instructor's sign-off stays locked on the passes alone
// (the credit without the instructor), and opens once the trainee's instructor signs it off from
// the debrief (signoff.events); the store holds the sign-off and progression agrees
// the neuro track's carotid stenting stage (the one that asks for a sign-off)
const assess::StageProgress& CarotidStenting(const assess::Progress& p) {
  for (const assess::TrackProgress& t : p.tracks)
    for (const assess::StageProgress& st : t.stages)
      if (st.stage_id == "neuro-carotid-stenting") return st;
  throw std::runtime_error("no neuro-carotid-stenting stage in the progress");
}

TEST_F(UiDrive, AStageWaitingForASignOffOpensOnceTheInstructorSignsItOff) {
  MakeDb();
  AddAttempts({{"neuro-diagnostic-carotid", 85}, {"neuro-diagnostic-carotid", 90}});
  {
    auto s = assess::Store::Open(db_);
    ASSERT_TRUE(s.ok());
    auto admin = s->Login("root", kAdminPw, 0);
    ASSERT_TRUE(admin.ok());
    ASSERT_TRUE(s->AddUser(*admin, "ines", assess::Role::Instructor, kInstructorPw).ok());
    ASSERT_TRUE(s->AddCohort(*admin, "c1", "ines").ok());
    ASSERT_TRUE(s->AddToCohort(*admin, "c1", "tom").ok());
    auto before = assess::ReadProgress(*s, *admin, "tom");
    ASSERT_TRUE(before.ok());
    EXPECT_TRUE(CarotidStenting(*before).waiting_sign_off);
  }
  const auto r = Drive("signoff.events");
  ASSERT_EQ(r.code, 0) << r.all();
  auto s = assess::Store::Open(db_);
  ASSERT_TRUE(s.ok());
  auto tom = s->Login("tom", kTraineePw, 0);
  ASSERT_TRUE(tom.ok());
  auto so = s->ListSignOffs(*tom, "tom");
  ASSERT_TRUE(so.ok());
  ASSERT_EQ(so->size(), 1u);
  EXPECT_EQ(so->at(0).instructor, "ines");
  EXPECT_EQ(so->at(0).stage_id, "neuro-diagnostic");
  EXPECT_EQ(so->at(0).attempt, 2);
  auto p = assess::ReadProgress(*s, *tom, "tom");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(CarotidStenting(*p).state, assess::ProgressState::Open);
}

// Issue 28: the instrument tracker offered in the window. The briefing's "Instrument tracker"
// opens the exercise on the UDP bridge; the screen says it is not connected and the simulation
// holds until a tracker says Hello over a real UDP socket (here the emulator, playing a catheter
// push); then its packets move the catheter. ui-drive's file drove the window, so the attempt is
// stored as ui-drive's; a person's tracker attempt is stored as the tracker's (StoredDriver).
TEST_F(UiDrive, TheTrackerChosenInTheWindowWaitsForItsPacketsOverUdpThenMovesTheCatheter) {
  using app::ExerciseScreenOptions;
  ExerciseScreenOptions o;
  EXPECT_EQ(app::StoredDriver(o), assess::AttemptDriver::Keyboard);
  o.tracker_port = 0;
  EXPECT_EQ(app::StoredDriver(o), assess::AttemptDriver::Tracker);
  o.driver = assess::AttemptDriver::UiDrive;
  EXPECT_EQ(app::StoredDriver(o), assess::AttemptDriver::UiDrive);

  MakeDb();
  uint16_t port = 0;
  {
    app::haptic::UdpSocket probe;  // a free port, handed to the window
    std::string error;
    ASSERT_TRUE(probe.Open("127.0.0.1", 0, &error)) << error;
    port = probe.port();
  }
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string events = kEvents + "exercise_tracker.events", shots = dir_ + "/shots";
    const std::string p = std::to_string(port);
    std::freopen((dir_ + "/drive.log").c_str(), "w", stdout);
    std::freopen((dir_ + "/drive.err").c_str(), "w", stderr);
    // on the wall clock: the 1 kHz loop polls the bridge on its own thread, as the window's does
    execl(IRSIM_EXE, IRSIM_EXE, "ui-drive", "--events", events.c_str(), "--db", db_.c_str(), "--out", shots.c_str(),
          "--tracker-port", p.c_str(), "--realtime", nullptr);
    _exit(127);
  }
  const auto said = [&](const std::string& file) {
    std::ifstream f(dir_ + "/" + file);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  int early = 0;
  // the window has said "not connected" (its snapshot is written): now the tracker connects
  const std::string waiting = dir_ + "/shots/tracker-waiting.png";
  for (int i = 0; i < 1200 && !std::filesystem::exists(waiting) && waitpid(pid, &early, WNOHANG) == 0; ++i)
    usleep(100000);
  ASSERT_TRUE(std::filesystem::exists(waiting)) << said("drive.log") << said("drive.err");
  simtest::WriteFile(dir_ + "/profile.txt", "0 insert cath cath-5f-jl4\n0.2 push cath 200 mm at 50 mm/s\n");
  auto script = sim::LoadScript(dir_ + "/profile.txt");
  ASSERT_TRUE(script.ok()) << script.error().message;
  auto profile = app::haptic::MotionProfile::Create(script.value());
  ASSERT_TRUE(profile.ok()) << profile.error().message;
  app::haptic::EmulatorDesc ed;
  ed.port = port;
  ed.rate_hz = 500;
  ed.seconds = 120;
  ed.print_every = 0;
  app::haptic::HapticEmulator emulator(profile.value(), ed);
  std::string error;
  ASSERT_TRUE(emulator.Connect(&error, 60)) << error << "\n" << said("drive.err");
  std::thread device([&] { emulator.Run(nullptr); });
  int status = 0;
  for (int i = 0; i < 3000 && waitpid(pid, &status, WNOHANG) == 0; ++i) usleep(100000);
  emulator.RequestStop();
  device.join();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << said("drive.log") << said("drive.err");
  EXPECT_GT(emulator.stats().acks, 0);
  EXPECT_GT(emulator.stats().forces, 0) << "the window's bridge answered with force commands";
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/shots/tracker-connected.png"));

  AsTom as;
  ASSERT_NO_FATAL_FAILURE(OpenAsTomWithOneAttempt(&as));
  EXPECT_EQ(as.attempts.front().driver, assess::AttemptDriver::UiDrive);
  auto bytes = as.store->ReadRecord(*as.tom, as.attempts.front().id);
  ASSERT_TRUE(bytes.ok()) << bytes.error().message;
  auto rec = assess::DecodeReplay(bytes.value(), "stored");
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  EXPECT_EQ(rec->driver, "ui-drive");
  // the tracker's counts pushed the catheter: the input log commands slot 0 forward
  double fastest = 0;
  for (const auto& e : rec->inputs)
    if (e.kind == assess::InputEntry::Kind::Command) fastest = std::max(fastest, e.input.instrument[0].push_velocity);
  EXPECT_GT(fastest, 0.005) << "the catheter was pushed by the tracker (m/s)";
  float deepest = 0;
  for (const auto& f : rec->frames) deepest = std::max(deepest, f.depth[0]);
  EXPECT_GT(deepest, 0.01f) << "the catheter went in by the tracker's push (m)";
}
