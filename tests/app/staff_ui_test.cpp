// The staff's screens driven by `irsim ui-drive` files (tests/app/ui/*.events) offscreen on the
// demo database (assess::FillDemo, as `irsim demo-db --synthetic-only` makes it), its staff given
// passwords through the store: an instructor's cohort table, sorted, a trainee's page and an
// attempt's debrief; a director's dashboard and exports (the CSV byte for byte `irsim report`'s);
// a trainee refused every staff screen. Then what the store recorded (the exports in the audit log).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>
#include <chrono>

#include "assess/demo.h"
#include "assess/progression.h"
#include "assess/report.h"
#include "assess/store.h"
#include "cli/exercise_run.h"
#include "cli_run.h"
#include "ui/screens/staff.h"

using apptest::Irsim;

namespace {

const std::string kEvents = std::string(IRSIM_SOURCE_DIR) + "/tests/app/ui/";
const std::string kAdminPw = "pw-admin-123", kStaffPw = "staff-pw-123";

std::string ReadAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

class StaffUi : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/irsim_staff_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    db_ = dir_ + "/trainees.db";
    MakeDemo();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // the demo database (24 trainees x 40 attempts, seed 1) with passwords for its staff and one
  // trainee, and two more attempts of sam.rossi.1: yesterday's failed with a critical error, the
  // day before's a script's run (not counted)
  void MakeDemo() {
    assess::OpenOptions o;
    o.create = true;
    auto s = assess::Store::Open(db_, o);
    ASSERT_TRUE(s.ok()) << s.error().message;
    auto admin = s->SetupAdmin("root", kAdminPw, 0);
    ASSERT_TRUE(admin.ok());
    // the shipped curricula and exercises, no scripts run (as `irsim demo-db --synthetic-only`)
    auto content = app::ShippedDemo(app::DemoRuns::None);
    ASSERT_TRUE(content.ok()) << content.error().message;
    assess::DemoOptions d;
    d.curricula = content->curricula;
    d.exercises = content->exercises;
    ASSERT_TRUE(assess::FillDemo(*s, *admin, d).ok());
    for (const char* u : {"dr.rossi", "director", "sam.rossi.1"}) ASSERT_TRUE(s->SetPassword(*admin, u, kStaffPw).ok()) << u;
    assess::BulkAttempt b;
    b.trainee = "sam.rossi.1";
    b.exercise_id = "pci-diagnostic-left";
    b.version = app::FindExercise("pci-diagnostic-left").value().exercise.version;
    b.start_ms = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count() -
                 86400000;
    b.result.end_ms = b.start_ms + 300000;
    b.result.score = 31;
    b.result.metrics = {{"fluoro_time_s", 260, "s"}, {"contrast_mL", 61, "mL"}};
    b.result.events = {{141, "Critical:Perforation", "the catheter tip perforated the vessel wall"},
                       {300, "Debrief", "Failed: the guide perforated the left main."}};
    // and the day before, a run of a script as sam.rossi.1 (`irsim run --as`): shown as scripted, not counted
    assess::BulkAttempt scripted = b;
    scripted.start_ms -= 86400000;
    scripted.result.end_ms = scripted.start_ms + 120000;
    scripted.result.score = 40;
    scripted.result.events = {{120, "Debrief", "Failed: the objective 'engage_lm' was not met."}};
    scripted.driver = assess::AttemptDriver::Script;
    ASSERT_TRUE(s->BulkAddAttempts(*admin, {b, scripted}).ok());
    // two jigsaw games of sam.rossi.1: his page shows the better one (issue 25)
    auto sam = s->Login("sam.rossi.1", kStaffPw, 0);
    ASSERT_TRUE(sam.ok());
    for (double score : {62.0, 85.0})
      ASSERT_TRUE(s->AddJigsawResult(*sam, assess::JigsawResult{"pci_standard", "assemble", score, 140, b.start_ms, "coronary", 2,
                                                                 score < 80 ? 4 : 1, 0}).ok());
  }

  // ui-drive in the test's folder (where the export dialog saves by default)
  apptest::CliRun Drive(const std::string& events) {
    const auto cwd = std::filesystem::current_path();
    std::filesystem::current_path(dir_);
    auto r = Irsim({"ui-drive", "--events", kEvents + events, "--db", db_, "--out", dir_ + "/shots"});
    std::filesystem::current_path(cwd);
    return r;
  }

  std::string dir_, db_;
};

}  // namespace

TEST_F(StaffUi, AnInstructorSortsTheCohortTheyTeachOpensATraineeAndAnAttemptsDebrief) {
  const auto r = Drive("instructor_cohorts.events");
  ASSERT_EQ(r.code, 0) << r.all();
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/shots/trainee.png"));
  // the views were audited as views, not as exports
  auto s = assess::Store::Open(db_);
  ASSERT_TRUE(s.ok());
  auto root = s->Login("root", kAdminPw, 0);
  ASSERT_TRUE(root.ok());
  auto audit = s->ReadAudit(*root);
  ASSERT_TRUE(audit.ok());
  int views = 0, exports = 0;
  for (const auto& a : *audit) {
    views += a.actor == "dr.rossi" && a.action == "view" && a.target == "cohorts screen of cohort PCI 2026 A";
    exports += a.action == "export";
  }
  EXPECT_EQ(views, 3);  // opened, opened again, dates applied (the refused date reads nothing)
  EXPECT_EQ(exports, 0);
}

TEST_F(StaffUi, ADirectorExportsAPdfAndACsvThatIsIrsimReportsByteForByte) {
  const auto r = Drive("director_export.events");
  ASSERT_EQ(r.code, 0) << r.all();
  const std::string csv = dir_ + "/PCI_2026_A.csv", pdf = dir_ + "/PCI_2026_A.pdf";
  ASSERT_TRUE(std::filesystem::exists(csv)) << r.all();
  ASSERT_TRUE(std::filesystem::exists(pdf)) << r.all();
  EXPECT_EQ(ReadAll(pdf).substr(0, 5), "%PDF-");
  EXPECT_FALSE(std::filesystem::exists(csv + ".part"));
  // the same cohort from the command line
  std::ofstream(dir_ + "/pw") << kStaffPw << "\n";
  const std::string cli = dir_ + "/cli.csv";
  const std::string cmd = std::string("\"") + IRSIM_EXE + "\" report --cohort \"PCI 2026 A\" --format csv --out " + cli +
                          " --as director --db " + db_ + " < " + dir_ + "/pw > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string window = ReadAll(csv), command = ReadAll(cli);
  EXPECT_GT(window.size(), 1000u);
  EXPECT_TRUE(window == command) << "the window's CSV (" << window.size() << " bytes) differs from irsim report's ("
                                 << command.size() << " bytes)";
  // issue 28: the report says how each attempt was driven and whether it counted (driver, counted)
  EXPECT_NE(window.find(",pci-diagnostic-left,"), std::string::npos);
  EXPECT_NE(window.find(",script,no,"), std::string::npos) << "sam.rossi.1's scripted attempt";
  EXPECT_NE(window.find(",demo,yes,"), std::string::npos);
  // each export is in the audit log, by the director
  auto s = assess::Store::Open(db_);
  ASSERT_TRUE(s.ok());
  auto root = s->Login("root", kAdminPw, 0);
  auto audit = s->ReadAudit(*root);
  ASSERT_TRUE(audit.ok());
  int exports = 0;
  for (const auto& a : *audit) exports += a.actor == "director" && a.action == "export";
  EXPECT_EQ(exports, 3);  // the window's CSV and PDF, the command's CSV; the refused date range none
}

TEST_F(StaffUi, ATraineeIsRefusedEveryStaffScreenWithAMessage) {
  const auto r = Drive("trainee_staff_refused.events");
  EXPECT_EQ(r.code, 0) << r.all();
}

// the export's worker: the report writers of `irsim report`, cancellable; a job's CSV is the
// writer's own, and the instructor may export only the cohort they teach
TEST_F(StaffUi, AnExportJobWritesTheReportAndRefusesACohortTheInstructorDoesNotTeach) {
  auto s = assess::Store::Open(db_);
  ASSERT_TRUE(s.ok());
  auto rossi = s->Login("dr.rossi", kStaffPw, 0);
  ASSERT_TRUE(rossi.ok());
  {
    app::ExportJob job(*s, *rossi, "PCI 2026 A", {}, "csv", dir_ + "/a.csv");
    while (job.running()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_EQ(job.problem(), "");
    EXPECT_DOUBLE_EQ(job.fraction(), 1.0);
  }
  auto d = s->ReadCohort(*rossi, "PCI 2026 A", 0, 0, "test");
  ASSERT_TRUE(d.ok());
  ASSERT_TRUE(assess::WriteCohortCsv(*d, dir_ + "/b.csv").ok());
  EXPECT_EQ(ReadAll(dir_ + "/a.csv"), ReadAll(dir_ + "/b.csv"));
  app::ExportJob other(*s, *rossi, "PCI 2026 B", {}, "pdf", dir_ + "/b.pdf");
  while (other.running()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_NE(other.problem().find("dr.rossi (instructor) may not report on cohort 'PCI 2026 B'"), std::string::npos)
      << other.problem();
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/b.pdf"));
}

// the headless tools' own refusals: a trainee page without a trainee, ui-drive's open of an
// unknown screen, and expect-order naming the order it saw
TEST_F(StaffUi, TheStaffScreensToolsRefuseWhatIsMissingOrWrongByName) {
  auto r = Irsim({"ui-snapshot", "--screen", "trainee", "--db", db_, "--as", "dr.rossi", "--out", dir_ + "/t.png"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--screen trainee needs --trainee NAME"), std::string::npos) << r.all();
  r = Irsim({"ui-snapshot", "--screen", "cohorts", "--trainee", "x", "--db", db_, "--as", "dr.rossi", "--out", dir_ + "/t.png"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--trainee goes with --screen trainee"), std::string::npos) << r.all();
  const std::string events = dir_ + "/open.events";
  std::ofstream(events) << "click \"Name\"\ntype \"dr.rossi\"\nclick \"Password\"\ntype \"" << kStaffPw
                        << "\"\nclick \"Log in\"\nclick \"Cohorts you teach\"\nexpect-order \"sam.rossi.1\" \"chloe.silva.2\"\n";
  r = Irsim({"ui-drive", "--events", events, "--db", db_, "--out", dir_ + "/shots"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("open.events:7: expect-order \"sam.rossi.1\" before \"chloe.silva.2\" failed (in the other order)"),
            std::string::npos)
      << r.all();
  std::ofstream(events) << "open \"cohorts\"\n";
  r = Irsim({"ui-drive", "--events", events, "--db", db_, "--out", dir_ + "/shots"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("open.events:1: open \"cohorts\": nobody is logged in"), std::string::npos) << r.all();
  std::ofstream(events) << "open\n";
  r = Irsim({"ui-drive", "--events", events, "--db", db_, "--out", dir_ + "/shots"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("open needs \"SCREEN\" [\"ARG\"]"), std::string::npos) << r.all();
}

// Issue 28: the demo's progression is complete: where the curriculum asks for an instructor's
// sign-off (the carotid stenting stage waits for the neuro diagnostic stage's), the cohort's
// instructor gave it, from the trainee's attempt that made the passes, so no demo trainee waits
// for one and the neuro trainees reach carotid stenting
TEST_F(StaffUi, TheDemosInstructorsGiveTheSignOffsTheCurriculumAsksFor) {
  auto s = assess::Store::Open(db_);
  ASSERT_TRUE(s.ok()) << s.error().message;
  auto root = s->Login("root", kAdminPw, 0);
  ASSERT_TRUE(root.ok());
  auto all = s->ListAttempts(*root, {});
  ASSERT_TRUE(all.ok());
  std::set<std::string> trainees;
  int carotid = 0;
  for (const auto& a : *all) {
    trainees.insert(a.trainee);
    carotid += a.exercise_id == "neuro-carotid-stent";
  }
  int signed_stages = 0;
  for (const std::string& t : trainees) {
    auto p = assess::ReadProgress(*s, *root, t);
    ASSERT_TRUE(p.ok()) << t;
    for (const auto& track : p->tracks)
      for (const auto& st : track.stages) {
        EXPECT_FALSE(st.waiting_sign_off) << t << " waits for a sign-off of " << st.title;
        if (!st.signed_off_by.empty()) {
          ++signed_stages;
          // the stages whose next stage asks for a sign-off: carotid stenting after the diagnostic
          // stage, flow diversion after the microcatheter stage
          EXPECT_TRUE(st.stage_id == "neuro-diagnostic" || st.stage_id == "neuro-microcatheter") << st.stage_id;
          EXPECT_EQ(st.signed_off_by.rfind("dr.", 0), 0u) << st.signed_off_by;
        }
      }
    auto signs = s->ListSignOffs(*root, t);
    ASSERT_TRUE(signs.ok());
    for (const auto& so : *signs) EXPECT_GT(so.attempt, 0) << "given from the attempt that made the passes";
  }
  EXPECT_GT(signed_stages, 0);
  EXPECT_GT(carotid, 0) << "the neuro trainees reach carotid stenting";
}
