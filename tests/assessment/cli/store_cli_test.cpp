// The trainee-database commands of `irsim` (app/cli/db_cmd.cpp, report_cmd.cpp), run as a
// program: passwords on standard input, exit codes, messages, and the access rules.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>

#include "files.h"
#include "pg_test.h"

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

namespace {

struct RunResult {
  int code = -1;
  std::string out, err;
};

class StoreCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = folder_.path();
    db_ = folder_.File("t.db");
    if (assesstest::OnPg()) {  // the same commands on a fresh database of the test server
      pg_ = std::make_unique<assesstest::PgDatabase>();
      db_ = pg_->uri();
    }
  }
  static std::string Read(const std::string& p) { return simtest::ReadFile(p); }
  // runs `irsim ARGS` with `input` on standard input
  RunResult Irsim(const std::string& args, const std::string& input, const std::string& env = "") {
    std::ofstream(dir_ + "/in") << input;
    // a server's trainer caches its logins beside the user's data: in the test's folder
    const std::string xdg = env.find("XDG_DATA_HOME=") == std::string::npos ? "XDG_DATA_HOME=" + dir_ + "/xdg " : "";
    const std::string cmd = xdg + env + " " + IRSIM_EXE + " " + args + " < " + dir_ + "/in > " + dir_ + "/out 2> " + dir_ + "/err";
    const int st = std::system(cmd.c_str());
    return RunResult{WIFEXITED(st) ? WEXITSTATUS(st) : -1, Read(dir_ + "/out"), Read(dir_ + "/err")};
  }
  // root (admin), ina (instructor of A), tom (trainee in A), cohort B with no instructor
  void MakeSmallDb() {
    ASSERT_EQ(Irsim("db init --db " + db_ + " --admin root", "rootpass1\n").code, 0);
    ASSERT_EQ(Irsim("user add ina --role instructor --as root --db " + db_, "rootpass1\ninapass12\n").code, 0);
    auto c = Irsim("cohort add A --instructor ina --as root --db " + db_, "rootpass1\n");
    ASSERT_EQ(c.code, 0) << c.err;
    ASSERT_EQ(Irsim("cohort add B --as root --db " + db_, "rootpass1\n").code, 0);
    auto u = Irsim("user add tom --role trainee --cohort A --as root --db " + db_, "rootpass1\ntompass12\n");
    ASSERT_EQ(u.code, 0) << u.err;
    EXPECT_THAT(u.out, HasSubstr("added tom as trainee in A"));
  }
  simtest::TempFolder folder_{"irsim_cli"};  // removed with the fixture
  std::unique_ptr<assesstest::PgDatabase> pg_;
  std::string dir_, db_;
};

}  // namespace

// How many exercises the shipped curriculum's stages name (of one track, or all): the tracks grow
// (issue 28), and the optional exercises on imported anatomy are in none.
size_t CurriculumExercises(const std::string& track = "") {
  std::ifstream f(std::string(IRSIM_SOURCE_DIR) + "/curricula/core.curriculum.json");
  const nlohmann::json cur = nlohmann::json::parse(f);
  size_t n = 0;
  for (const auto& t : cur["tracks"])
    if (track.empty() || t["id"] == track)
      for (const auto& st : t["stages"]) n += st["exercises"].size();
  return n;
}

TEST_F(StoreCli, InitThenCheck) {
  auto init = Irsim("db init --db " + db_ + " --admin root", "rootpass1\n");
  ASSERT_EQ(init.code, 0) << init.err;
  auto check = Irsim("db check --db " + db_, "");
  ASSERT_EQ(check.code, 0) << check.err;
  EXPECT_THAT(check.out, ::testing::ContainsRegex("integrity ok\nschema version [0-9]+\nusers 1\n"));
  EXPECT_THAT(check.out, HasSubstr("attempts complete 0\nattempts aborted 0\nattempts incomplete 0\n"));
  // a second init is refused and the file kept
  auto again = Irsim("db init --db " + db_ + " --admin other", "otherpass1\n");
  EXPECT_EQ(again.code, 1);
  EXPECT_THAT(again.err, HasSubstr("already exists"));
  EXPECT_EQ(Irsim("user list --as root --db " + db_, "rootpass1\n").out, "root admin\n");
}

TEST_F(StoreCli, TheDefaultLocationIsTheXdgDataDirectory) {
  auto init = Irsim("db init --admin root", "rootpass1\n", "XDG_DATA_HOME=" + dir_ + "/xdg");
  ASSERT_EQ(init.code, 0) << init.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/xdg/irsim/trainees.db"));
  EXPECT_EQ(Irsim("db check", "", "XDG_DATA_HOME=" + dir_ + "/xdg").code, 0);
}

TEST_F(StoreCli, UsersCohortsAndTheirAccessRules) {
  MakeSmallDb();
  auto list = Irsim("cohort list --as ina --db " + db_, "inapass12\n");
  ASSERT_EQ(list.code, 0) << list.err;
  EXPECT_THAT(list.out, StartsWith("A\t"));
  EXPECT_EQ(std::count(list.out.begin(), list.out.end(), '\n'), 1);  // ina sees only A
  auto all = Irsim("cohort list --as root --db " + db_, "rootpass1\n");
  EXPECT_THAT(all.out, HasSubstr("\nB\t"));
  // refused: a trainee adding a user, an instructor adding a cohort, a wrong password
  auto t = Irsim("user add eve --role admin --as tom --db " + db_, "tompass12\nevepass12\n");
  EXPECT_EQ(t.code, 1);
  EXPECT_THAT(t.err, HasSubstr("permission denied"));
  auto i = Irsim("cohort add C --as ina --db " + db_, "inapass12\n");
  EXPECT_EQ(i.code, 1);
  EXPECT_THAT(i.err, HasSubstr("permission denied"));
  auto w = Irsim("cohort list --as root --db " + db_, "wrong\n");
  EXPECT_EQ(w.code, 1);
  EXPECT_THAT(w.err, HasSubstr("wrong password"));
  EXPECT_EQ(Irsim("user list --as root --db " + db_, "rootpass1\n").out, "ina instructor\nroot admin\ntom trainee\n");
  // a report on a cohort the instructor does not teach, and on one that does not exist
  auto r = Irsim("report --cohort B --format csv --out " + dir_ + "/b.csv --as ina --db " + db_, "inapass12\n");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("may not report on cohort 'B'"));
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/b.csv"));
  auto z = Irsim("report --cohort Z --format pdf --out " + dir_ + "/z.pdf --as root --db " + db_, "rootpass1\n");
  EXPECT_EQ(z.code, 1);
  EXPECT_THAT(z.err, HasSubstr("no cohort named 'Z'"));
}

TEST_F(StoreCli, DemoDatabaseAttemptsAndReports) {
  auto demo = Irsim("demo-db --db " + db_ + " --trainees 10 --attempts 12 --seed 3 --synthetic-only", "adminpass\n");
  ASSERT_EQ(demo.code, 0) << demo.err;
  EXPECT_THAT(demo.out, HasSubstr("120 attempts"));
  // issue 28: the shipped curricula and exercises only, and every account's password said
  // as many as the shipped curriculum's stages name (the tracks grow: issue 28; the optional
  // exercises on imported anatomy are in no curriculum)
  const size_t shipped = CurriculumExercises();
  EXPECT_THAT(demo.out, HasSubstr(std::to_string(shipped) + " shipped exercises in 1 curricula"));
  EXPECT_THAT(demo.out, HasSubstr("has the password 'demo-password'"));
  EXPECT_EQ(Irsim("cohort list --as dr.rossi --db " + db_, "demo-password\n").code, 0);
  EXPECT_EQ(Irsim("cohort list --as director --db " + db_, "demo-password\n").code, 0);
  auto again = Irsim("demo-db --db " + db_ + " --trainees 10 --attempts 12 --seed 3", "adminpass\n");
  EXPECT_EQ(again.code, 1);
  EXPECT_THAT(again.err, HasSubstr("already exists"));
  auto list = Irsim("attempts list --exercise pci-diagnostic-left --as admin --db " + db_, "adminpass\n");
  ASSERT_EQ(list.code, 0) << list.err;
  EXPECT_THAT(list.out, HasSubstr("pci-diagnostic-left v3"));
  EXPECT_THAT(list.out, HasSubstr(" demo\n"));
  EXPECT_THAT(list.out, ::testing::Not(HasSubstr("neuro-")));
  EXPECT_THAT(Irsim("attempts list --as admin --db " + db_, "adminpass\n").out, Not(HasSubstr("radial")));
  auto show = Irsim("attempts show 1 --as admin --db " + db_, "adminpass\n");
  ASSERT_EQ(show.code, 0) << show.err;
  EXPECT_THAT(show.out, HasSubstr("metrics:\n"));
  EXPECT_THAT(show.out, HasSubstr("fluoro_time_s"));
  EXPECT_THAT(show.out, HasSubstr("debrief:\n"));
  EXPECT_THAT(show.out, HasSubstr("replay record:"));
  auto csv = Irsim("report --cohort \"PCI 2026 A\" --format csv --out " + dir_ + "/a.csv --as admin --db " + db_,
                   "adminpass\n");
  ASSERT_EQ(csv.code, 0) << csv.err;
  const std::string text = Read(dir_ + "/a.csv");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1 + 8 * 12);  // cohorts of 8
  auto pdf = Irsim("report --cohort \"PCI 2026 A\" --format pdf --out " + dir_ + "/a.pdf --from 2026-07-01 --to 2026-12-31 --as admin --db " + db_,
                   "adminpass\n");
  ASSERT_EQ(pdf.code, 0) << pdf.err;
  EXPECT_EQ(Read(dir_ + "/a.pdf").rfind("%PDF-", 0), 0u);
  auto bad = Irsim("report --cohort A --format pdf --out x.pdf --from 2026-13-01 --as admin --db " + db_, "adminpass\n");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("'2026-13-01' is not of the form YYYY-MM-DD"));
  auto check = Irsim("db check --db " + db_, "");
  EXPECT_EQ(check.code, 0);
  EXPECT_THAT(check.out, HasSubstr("users 14\ncohorts 2\n"));  // admin, director, 2 instructors, 10 trainees
}

TEST_F(StoreCli, AForeignFileIsRefusedWithItsName) {
  std::ofstream(db_) << "not a database at all, just text\n" << std::string(1000, '#');
  auto c = Irsim("db check --db " + db_, "");
  EXPECT_EQ(c.code, 1);
  EXPECT_THAT(c.err, HasSubstr(db_));
  EXPECT_THAT(c.err, HasSubstr("not an SQLite database"));
  auto m = Irsim("db check --db " + dir_ + "/missing.db", "");
  EXPECT_EQ(m.code, 1);
  EXPECT_THAT(m.err, HasSubstr("no database at"));
}

// issue 16: `irsim run --exercise ID --script FILE --db FILE --as NAME` stores the scored attempt
TEST_F(StoreCli, RunStoresTheScoredAttempt) {
  MakeSmallDb();
  const std::string ex = std::string(IRSIM_SOURCE_DIR) + "/curricula/exercises/";
  auto run = Irsim("run --exercise pci-diagnostic-left --script " + ex +
                       "pci-diagnostic-left.novice-objective-image_rao_cau.txt --db " + db_ + " --as tom",
                   "tompass12\n");
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("stored as attempt 1 of tom"));
  EXPECT_THAT(run.out, HasSubstr("Failed: the objective 'image_rao_cau' was not met."));
  auto list = Irsim("attempts list --as tom --db " + db_, "tompass12\n");
  ASSERT_EQ(list.code, 0) << list.err;
  EXPECT_THAT(list.out, HasSubstr("pci-diagnostic-left v3"));
  EXPECT_THAT(list.out, HasSubstr("complete"));
  auto show = Irsim("attempts show 1 --as ina --db " + db_, "inapass12\n");  // tom's instructor
  ASSERT_EQ(show.code, 0) << show.err;
  EXPECT_THAT(show.out, HasSubstr("contrast_mL"));
  EXPECT_THAT(show.out, HasSubstr("[ ] image_rao_cau: not met"));
  EXPECT_THAT(show.out, HasSubstr("replay record:"));
  // the list gives the procedure's simulated time (the metric), not only the run's wall time
  EXPECT_THAT(list.out, HasSubstr("sim s"));
  EXPECT_THAT(list.out, HasSubstr("wall s"));
  // issue 28: a script's attempt is stored and shown as scripted, and does not count
  EXPECT_THAT(list.out, HasSubstr(" script (not counted)"));
  EXPECT_THAT(show.out, HasSubstr("driven by script (it does not count for progression)"));
  const size_t at = show.out.find("procedure_time_s");
  ASSERT_NE(at, std::string::npos) << show.out;
  const double sim_s = std::strtod(show.out.c_str() + at + std::strlen("procedure_time_s"), nullptr);
  EXPECT_GT(sim_s, 10);
  char cell[32];
  std::snprintf(cell, sizeof cell, " %.1f ", sim_s);
  EXPECT_THAT(list.out, HasSubstr(cell)) << list.out;
  // irsim feedback add (issue 24): tom's instructor at a replay time within the attempt, or on the
  // whole attempt; refused for a time past its end, for the trainee himself, and without text
  auto fb = Irsim("feedback add --attempt 1 --at 12.5 --text \"wire first, then the catheter\" --as ina --db " + db_, "inapass12\n");
  ASSERT_EQ(fb.code, 0) << fb.err;
  EXPECT_THAT(fb.out, HasSubstr("feedback on attempt 1 at 12.5 s of its replay, by ina"));
  EXPECT_EQ(Irsim("feedback add --attempt 1 --text \"good views\" --as ina --db " + db_, "inapass12\n").code, 0);
  auto late = Irsim("feedback add --attempt 1 --at 9999 --text late --as ina --db " + db_, "inapass12\n");
  EXPECT_EQ(late.code, 1);
  EXPECT_THAT(late.err, HasSubstr("the replay time 9999 s of feedback on attempt 1 is outside the attempt (0 to"));
  auto self = Irsim("feedback add --attempt 1 --text mine --as tom --db " + db_, "tompass12\n");
  EXPECT_EQ(self.code, 1);
  EXPECT_THAT(self.err, HasSubstr("permission denied: tom (trainee) may not give feedback on attempt 1"));
  auto empty = Irsim("feedback add --attempt 1 --as ina --db " + db_, "inapass12\n");
  EXPECT_EQ(empty.code, 2);
  EXPECT_THAT(empty.err, HasSubstr("--text \"...\" is required"));
  auto seen = Irsim("attempts show 1 --as tom --db " + db_, "tompass12\n");
  EXPECT_THAT(seen.out, HasSubstr("(at 12.5 s of the replay): wire first, then the catheter"));
  EXPECT_THAT(seen.out, HasSubstr(": good views"));
  EXPECT_THAT(seen.out, Not(HasSubstr("late")));
  // a wrong password stores nothing
  auto bad = Irsim("run --exercise pci-diagnostic-left --script " + ex + "pci-diagnostic-left.expert.txt --db " + db_ +
                       " --as tom",
                   "wrongpass\n");
  EXPECT_EQ(bad.code, 1);
  auto check = Irsim("db check --db " + db_, "");
  EXPECT_THAT(check.out, HasSubstr("attempts complete 1\n"));
}

// a headless run killed mid-attempt: the next open finds it incomplete, its journal kept
TEST_F(StoreCli, AKilledRunIsIncompleteAfterwards) {
  MakeSmallDb();
  const std::string ex = std::string(IRSIM_SOURCE_DIR) + "/curricula/exercises/";
  // the admin's practice run of a long exercise (locked for a new trainee, so not tom's)
  std::ofstream(dir_ + "/pw") << "rootpass1\n";
  const std::string cmd = IRSIM_EXE + std::string(" run --exercise neuro-microcatheter-mca --script ") + ex +
                          "neuro-microcatheter-mca.expert.txt --db " + db_ + " --as root < " + dir_ + "/pw > " + dir_ +
                          "/run.out 2>&1 & echo $! > " + dir_ + "/pid";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  // let it journal a few times (once a second of wall time), then kill -9
  std::system("sleep 6");
  const std::string pid = Read(dir_ + "/pid");
  ASSERT_FALSE(pid.empty());
  ASSERT_EQ(std::system(("kill -9 " + pid).c_str()), 0) << Read(dir_ + "/run.out");
  std::system("sleep 0.5");
  auto check = Irsim("db check --db " + db_, "");
  ASSERT_EQ(check.code, 0) << check.err;
  EXPECT_THAT(check.out, HasSubstr("integrity ok\n"));
  EXPECT_THAT(check.out, HasSubstr("attempts incomplete 1\n")) << check.out;
  auto show = Irsim("attempts show 1 --as root --db " + db_, "rootpass1\n");
  ASSERT_EQ(show.code, 0) << show.err;
  EXPECT_THAT(show.out, HasSubstr("status incomplete"));
  EXPECT_THAT(show.out, HasSubstr("fluoro_time_s"));  // the journalled metrics
}

// demo-db from real runs of the shipped exercises' scripts: the experts' only (every novice script
// as well takes minutes, and the scripts' scores are the exercise tests' business), of a
// curricula folder ($IRSIM_CURRICULA) whose curriculum keeps one stage a track (the shipped
// exercise files), so the cost does not grow with the tracks: the coronary track's diagnostic
// stage (open from the start, two exercises) is run, the neuro track's first is left out by
// --track; the benchmarks are the expert runs'
TEST_F(StoreCli, DemoDatabaseFromRealRuns) {
  std::ifstream f(std::string(IRSIM_SOURCE_DIR) + "/curricula/core.curriculum.json");
  nlohmann::json cur = nlohmann::json::parse(f);
  size_t n = 0;
  for (auto& t : cur["tracks"]) {
    nlohmann::json kept = t["stages"][0];
    for (const auto& st : t["stages"])
      if (st["id"] == "pci-diagnostic") kept = st;
    t["stages"] = nlohmann::json::array({kept});
    if (t["id"] == "pci") n = t["stages"][0]["exercises"].size();
  }
  ASSERT_GE(n, 2u);
  const std::string curricula = dir_ + "/curricula";
  std::filesystem::create_directories(curricula);
  std::ofstream(curricula + "/core.curriculum.json") << cur.dump(1);
  std::filesystem::create_directory_symlink(std::string(IRSIM_SOURCE_DIR) + "/curricula/exercises", curricula + "/exercises");
  const std::string env = "IRSIM_CURRICULA=" + curricula;
  auto demo = Irsim("demo-db --db " + db_ + " --trainees 6 --attempts 8 --seed 5 --experts-only --track pci", "adminpass\n", env);
  ASSERT_EQ(demo.code, 0) << demo.err;
  EXPECT_THAT(demo.out, HasSubstr("real run pci-diagnostic-left pci-diagnostic-left.expert.txt: score 100.0 pass"));
  EXPECT_THAT(demo.out, HasSubstr("around " + std::to_string(n) + " real runs of the shipped scripts; " + std::to_string(n) +
                                  " shipped exercises in 1 curricula"));
  auto list = Irsim("attempts list --exercise pci-diagnostic-left --as admin --db " + db_, "adminpass\n", env);
  ASSERT_EQ(list.code, 0) << list.err;
  EXPECT_THAT(list.out, HasSubstr("pci-diagnostic-left v3"));
  EXPECT_THAT(list.out, HasSubstr(" demo\n"));
  auto progress = Irsim("progress --json --as admin --db " + db_, "adminpass\n", env);  // the rules and benchmarks
  ASSERT_EQ(progress.code, 0) << progress.err;
  EXPECT_THAT(progress.out, HasSubstr("fluoro_time_s at most 1.25 x "));  // the expert run's values
  EXPECT_THAT(progress.out, Not(HasSubstr("neuro-")));
}

// Issue 23: nothing forged, nothing destroyed, nothing half-done, run as the program.
namespace {

// a copy of a shipped exercise with a pass mark of 0 and no required objective (same id, version)
std::string ForgedExercise(const std::string& dir, const std::string& id = "") {
  std::ifstream f(std::string(IRSIM_SOURCE_DIR) + "/curricula/exercises/pci-diagnostic-left.json");
  std::stringstream ss;
  ss << f.rdbuf();
  std::string text = ss.str();
  auto replace = [&](const std::string& a, const std::string& b) {
    for (size_t at = text.find(a); at != std::string::npos; at = text.find(a, at + b.size())) text.replace(at, a.size(), b);
  };
  replace("\"pass_mark\": 80", "\"pass_mark\": 0");
  if (!id.empty()) replace("\"id\": \"pci-diagnostic-left\"", "\"id\": \"" + id + "\"");
  const std::string p = dir + "/" + (id.empty() ? "forged" : id) + ".json";
  std::ofstream(p) << text;
  return p;
}

}  // namespace

// the "version" a shipped exercise file states (the forged copies keep it)
static int ShippedVersion(const std::string& id) {
  std::ifstream f(std::string(IRSIM_SOURCE_DIR) + "/curricula/exercises/" + id + ".json");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const size_t at = text.find("\"version\":");
  return at == std::string::npos ? 0 : std::atoi(text.c_str() + at + 10);
}

TEST_F(StoreCli, AForgedExerciseFileIsRefusedAndStoresNothing) {
  MakeSmallDb();
  std::ofstream(dir_ + "/short.txt") << "0 fluoro on 7.5 pps\n0.2 fluoro off\n";
  const std::string forged = ForgedExercise(dir_);
  ASSERT_NE(Read(forged).find("\"pass_mark\": 0"), std::string::npos);
  auto run = Irsim("run --exercise " + forged + " --script " + dir_ + "/short.txt --db " + db_ + " --as tom", "tompass12\n");
  EXPECT_EQ(run.code, 1) << run.out;
  const std::string v = "version " + std::to_string(ShippedVersion("pci-diagnostic-left"));
  EXPECT_THAT(run.err, HasSubstr("exercise 'pci-diagnostic-left' " + v + ": this file's content"));
  EXPECT_THAT(run.err, HasSubstr("is not the version " + db_ + " registered"));
  EXPECT_THAT(run.err, HasSubstr("nothing was stored"));
  // a new id enters only by an admin's command, and then by its content
  const std::string other = ForgedExercise(dir_, "pci-easy-pass");
  auto unknown = Irsim("run --exercise " + other + " --script " + dir_ + "/short.txt --db " + db_ + " --as tom", "tompass12\n");
  EXPECT_EQ(unknown.code, 1);
  EXPECT_THAT(unknown.err, HasSubstr("no exercise 'pci-easy-pass' " + v));
  EXPECT_THAT(unknown.err, HasSubstr("irsim db register"));
  auto by_trainee = Irsim("db register " + other + " --as tom --db " + db_, "tompass12\n");
  EXPECT_EQ(by_trainee.code, 1);
  EXPECT_THAT(by_trainee.err, HasSubstr("permission denied"));
  auto check = Irsim("db check --db " + db_, "");
  EXPECT_THAT(check.out, HasSubstr("attempts complete 0\nattempts aborted 0\nattempts incomplete 0\n"));
  auto reg = Irsim("db register " + other + " --as root --db " + db_, "rootpass1\n");
  ASSERT_EQ(reg.code, 0) << reg.err;
  EXPECT_THAT(reg.out, HasSubstr("registered 'pci-easy-pass' " + v + " (sha256 "));
  // the shipped file itself is stored against
  auto ok = Irsim("run --exercise pci-diagnostic-left --script " + dir_ + "/short.txt --db " + db_ + " --as tom", "tompass12\n");
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_THAT(ok.out, HasSubstr("stored as attempt 1 of tom"));
  auto show = Irsim("attempts show 1 --as tom --db " + db_, "tompass12\n");
  EXPECT_THAT(show.out, HasSubstr("not passed"));
  EXPECT_THAT(show.out, HasSubstr("journalled"));
  EXPECT_THAT(show.out, HasSubstr("checksum and MAC ok"));
}

TEST_F(StoreCli, AReportIsNeverRenamedOverWhatIsNotARegularFile) {
  MakeSmallDb();
  ASSERT_EQ(mkfifo((dir_ + "/fifo").c_str(), 0600), 0);
  std::ofstream(dir_ + "/target.csv") << "keep me\n";
  std::filesystem::create_symlink(dir_ + "/target.csv", dir_ + "/link.csv");
  std::filesystem::create_directory(dir_ + "/folder");
  for (const auto& [out, kind] : {std::pair<std::string, std::string>{dir_ + "/fifo", "a pipe"},
                                  {dir_ + "/link.csv", "a symbolic link"},
                                  {dir_ + "/folder", "a folder"},
                                  {"/dev/null", "a device"}}) {
    auto r = Irsim("report --cohort A --format csv --out " + out + " --as root --db " + db_, "rootpass1\n");
    EXPECT_EQ(r.code, 1) << out;
    EXPECT_THAT(r.err, HasSubstr("will not write the report to " + out + ": " + out + " exists and is " + kind)) << r.err;
    EXPECT_THAT(r.out, Not(HasSubstr("wrote")));
  }
  EXPECT_TRUE(std::filesystem::is_fifo(dir_ + "/fifo"));
  EXPECT_TRUE(std::filesystem::is_symlink(dir_ + "/link.csv"));
  EXPECT_EQ(Read(dir_ + "/target.csv"), "keep me\n");
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/null"));
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/fifo.part"));
  // a regular file is replaced, as asked
  auto ok = Irsim("report --cohort A --format csv --out " + dir_ + "/target.csv --as root --db " + db_, "rootpass1\n");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(Read(dir_ + "/target.csv"), "keep me\n");
}

TEST_F(StoreCli, OnlyTheCreatingCommandsMakeADatabase) {
  { std::ofstream f(db_); }  // an empty file
  for (const std::string& cmd : {"db check --db " + db_, "attempts list --as root --db " + db_,
                                 "user list --as root --db " + db_, "cohort list --as root --db " + db_}) {
    auto r = Irsim(cmd, "rootpass1\n");
    EXPECT_EQ(r.code, 1) << cmd;
    EXPECT_THAT(r.err, HasSubstr("database " + db_ + ": the file is empty (0 bytes), not a trainee database")) << cmd;
  }
  EXPECT_EQ(std::filesystem::file_size(db_), 0u);
  EXPECT_FALSE(std::filesystem::exists(db_ + "-wal"));
  EXPECT_FALSE(std::filesystem::exists(db_ + "-shm"));
  // a server address is a server's (a host that does not resolve is named), never a folder
  // 'postgresql:'; a URI scheme the store does not speak is named
  auto uri = Irsim("db check --db postgresql://db.example/trainees", "", "cd " + dir_ + " &&");
  EXPECT_EQ(uri.code, 1);
  EXPECT_THAT(uri.err, HasSubstr("database postgresql://db.example/trainees: "));
  EXPECT_THAT(uri.err, HasSubstr("db.example"));
  EXPECT_THAT(uri.err, HasSubstr("nothing was opened"));
  auto init_pg = Irsim("db init --db postgresql://db.example/trainees --admin root", "rootpass1\n", "cd " + dir_ + " &&");
  EXPECT_EQ(init_pg.code, 1);
  EXPECT_THAT(init_pg.err, HasSubstr("nothing was opened"));
  auto init = Irsim("db init --db irsim-x://host/t.db --admin root", "rootpass1\n", "cd " + dir_ + " &&");
  EXPECT_EQ(init.code, 1);
  EXPECT_THAT(init.err, HasSubstr("not 'irsim-x://' addresses"));
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/postgresql:"));
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/irsim-x:"));
  // a refused db init (a short admin password) leaves no database, no -wal, no -shm
  const std::string fresh = dir_ + "/fresh.db";
  auto refused = Irsim("db init --db " + fresh + " --admin root", "short\n");
  EXPECT_EQ(refused.code, 1);
  EXPECT_THAT(refused.err, HasSubstr("needs at least 8"));
  for (const char* ext : {"", "-wal", "-shm", "-journal"}) EXPECT_FALSE(std::filesystem::exists(fresh + ext)) << ext;
}

TEST_F(StoreCli, ARefusedCommandChangesNothing) {
  MakeSmallDb();
  const std::string users = Irsim("user list --as root --db " + db_, "rootpass1\n").out;
  const std::string cohorts = Irsim("cohort list --as root --db " + db_, "rootpass1\n").out;
  auto u = Irsim("user add eve --role trainee --cohort NOPE --as root --db " + db_, "rootpass1\nevepass12\n");
  EXPECT_EQ(u.code, 1);
  EXPECT_THAT(u.err, HasSubstr("user 'eve' not added: no cohort named 'NOPE'"));
  for (const char* who : {"nobody", "root", "tom"}) {
    auto c = Irsim(std::string("cohort add C --instructor ") + who + " --as root --db " + db_, "rootpass1\n");
    EXPECT_EQ(c.code, 1) << who;
    EXPECT_THAT(c.err, HasSubstr("cohort 'C' not added")) << who;
  }
  EXPECT_EQ(Irsim("user list --as root --db " + db_, "rootpass1\n").out, users);
  EXPECT_EQ(Irsim("cohort list --as root --db " + db_, "rootpass1\n").out, cohorts);
  // a name with terminal control bytes is echoed escaped, a 10 kB one cut
  auto esc = Irsim("user add \"$(printf '\\033[2Jx\\ny')\" --role trainee --as root --db " + db_, "rootpass1\nevepass12\n");
  EXPECT_EQ(esc.code, 1);
  EXPECT_THAT(esc.err, HasSubstr("'\\x1B[2Jx\\x0Ay'"));
  EXPECT_EQ(std::count(esc.err.begin(), esc.err.end(), '\n'), 1) << esc.err;
  auto big = Irsim("attempts list --as " + std::string(10000, 'n') + " --db " + db_, "x\n");
  EXPECT_EQ(big.code, 1);
  EXPECT_LT(big.err.size(), 300u);
  // numbers: whole, in range, or refused before anything is opened
  auto huge = Irsim("attempts show 99999999999999999999 --as root --db " + db_, "rootpass1\n");
  EXPECT_EQ(huge.code, 2);
  EXPECT_THAT(huge.err, HasSubstr("attempt number must be a whole number from 1 to 9223372036854775807, got "
                                  "'99999999999999999999'"));
  for (const auto& [opts, why] : {std::pair<std::string, std::string>{"--trainees 2.5", "--trainees needs a whole number from 1 to 100000, got '2.5'"},
                                  {"--seed -1", "--seed needs a whole number from 0 to"},
                                  {"--seed 1e300", "--seed needs a whole number from 0 to"},
                                  {"--cohort-size 1e10", "--cohort-size needs a whole number from 0 to 100000"},
                                  {"--synthetic-only --experts-only", "exclude each other"}}) {
    auto d = Irsim("demo-db --db " + dir_ + "/demo.db " + opts, "adminpass\n");
    EXPECT_EQ(d.code, 2) << opts;
    EXPECT_THAT(d.err, HasSubstr(why)) << opts;
    EXPECT_FALSE(std::filesystem::exists(dir_ + "/demo.db")) << opts;
  }
}

// Twenty trainees start an attempt at the same moment against one file, while the instructor
// lists attempts and the director exports a report: every attempt is stored, journalled and
// finished (each run 0.7 s simulated: the cost is the processes' argon2id and start-up).
TEST_F(StoreCli, TwentyTraineesStartAtOnce) {
  MakeSmallDb();
  std::ofstream(dir_ + "/short.txt") << "0 fluoro on 7.5 pps\n0.2 fluoro off\n";
  std::ofstream(dir_ + "/tom") << "tompass12\n";
  std::ofstream(dir_ + "/ina") << "inapass12\n";
  std::ofstream(dir_ + "/root") << "rootpass1\n";
  std::string script = "cd " + dir_ + " && for i in $(seq 1 20); do (" + IRSIM_EXE + " run --exercise pci-diagnostic-left --script short.txt --db " +
                       db_ + " --as tom < tom > run.$i.out 2>&1; echo $? > run.$i.rc) & done; "
                       "(" + IRSIM_EXE + " attempts list --as ina --db " + db_ + " < ina > list.out 2>&1; echo $? > list.rc) & "
                       "(" + IRSIM_EXE + " report --cohort A --format csv --out a.csv --as root --db " + db_ +
                       " < root > report.out 2>&1; echo $? > report.rc) & wait";
  ASSERT_EQ(std::system(script.c_str()), 0);
  for (int i = 1; i <= 20; ++i) {
    const std::string p = dir_ + "/run." + std::to_string(i);
    EXPECT_EQ(Read(p + ".rc"), "0\n") << Read(p + ".out");
  }
  EXPECT_EQ(Read(dir_ + "/list.rc"), "0\n") << Read(dir_ + "/list.out");
  EXPECT_EQ(Read(dir_ + "/report.rc"), "0\n") << Read(dir_ + "/report.out");
  auto check = Irsim("db check --db " + db_, "");
  EXPECT_THAT(check.out, HasSubstr("integrity ok\n"));
  EXPECT_THAT(check.out, HasSubstr("attempts complete 20\nattempts aborted 0\nattempts incomplete 0\n")) << check.out;
  EXPECT_THAT(check.out, HasSubstr("replay records failing their checksum or MAC 0\n"));
  for (int id = 1; id <= 20; ++id) {
    auto show = Irsim("attempts show " + std::to_string(id) + " --as tom --db " + db_, "tompass12\n");
    EXPECT_THAT(show.out, HasSubstr("journalled")) << id;
    EXPECT_THAT(show.out, HasSubstr("status complete")) << id;
  }
}

// kill -9 at any moment of a command that changes the store: all of it or none of it
TEST_F(StoreCli, AKilledCommandLeavesAllOrNothing) {
  MakeSmallDb();
  std::ofstream(dir_ + "/in") << "rootpass1\nevepass12\n";
  for (int k = 0; k < 8; ++k) {
    const std::string name = "eve" + std::to_string(k);
    const std::string cmd = IRSIM_EXE + (" user add " + name) + " --role trainee --cohort A --as root --db " + db_ + " < " +
                            dir_ + "/in > /dev/null 2>&1 & pid=$!; sleep 0." + std::to_string(1 + k) + "; kill -9 $pid; wait $pid";
    std::system(cmd.c_str());
    const std::string users = Irsim("user list --as root --db " + db_, "rootpass1\n").out;
    const std::string cohorts = Irsim("cohort list --as root --db " + db_, "rootpass1\n").out;
    const bool added = users.find(name + " trainee") != std::string::npos;
    // cohort A's trainee count: tom, plus every eve that was added
    int eves = 0;
    for (int j = 0; j <= k; ++j) eves += users.find("eve" + std::to_string(j) + " trainee") != std::string::npos;
    EXPECT_THAT(cohorts, HasSubstr("A\ttrainees " + std::to_string(1 + eves) + "\t")) << k << (added ? " added" : " not added");
  }
  auto check = Irsim("db check --db " + db_, "");
  EXPECT_EQ(check.code, 0) << check.out << check.err;
  EXPECT_THAT(check.out, HasSubstr("integrity ok\n"));
}

// `irsim user import`: a file with bad rows is refused row by row (line and reason) and stores
// nothing; a good one gives every user a one-time password in a new 0600 file, which logs in only
// to choose their own (`irsim user passwd NAME`)
TEST_F(StoreCli, UserImportRefusesBadRowsThenGivesOneTimePasswords) {
  MakeSmallDb();
  const std::string users = Irsim("user list --as root --db " + db_, "rootpass1\n").out;
  std::ofstream(dir_ + "/bad.csv") << "name,role,cohort\nana,trainee,A\nbo,surgeon,A\ncy,trainee\nana,trainee,B\n";
  auto bad = Irsim("user import " + dir_ + "/bad.csv --as root --db " + db_, "rootpass1\n");
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("bad.csv:3: unknown role 'surgeon'"));
  EXPECT_THAT(bad.err, HasSubstr("bad.csv:4: missing column"));
  EXPECT_THAT(bad.err, HasSubstr("bad.csv:5: duplicate name 'ana' (also on line 2)"));
  EXPECT_THAT(bad.err, HasSubstr("3 bad rows; nothing was imported"));
  EXPECT_EQ(Irsim("user list --as root --db " + db_, "rootpass1\n").out, users);  // not even ana
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/bad.csv.passwords"));

  std::ofstream(dir_ + "/good.csv") << "ana,trainee,A\nbo,instructor,C\n";
  auto no_cohort = Irsim("user import " + dir_ + "/good.csv --as root --db " + db_, "rootpass1\n");
  EXPECT_EQ(no_cohort.code, 1);
  EXPECT_THAT(no_cohort.err, HasSubstr("good.csv:2: no cohort named 'C'"));
  const std::string pw_file = dir_ + "/handout.txt";
  auto good = Irsim("user import " + dir_ + "/good.csv --create-cohorts --passwords " + pw_file + " --as root --db " + db_,
                    "rootpass1\n");
  ASSERT_EQ(good.code, 0) << good.err;
  EXPECT_THAT(good.out, HasSubstr("imported 2 users"));
  EXPECT_THAT(good.out, HasSubstr("cohorts created: C"));
  struct stat st;
  ASSERT_EQ(::stat(pw_file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  std::string ana_pw;
  {
    std::istringstream in(Read(pw_file));
    for (std::string line; std::getline(in, line);)
      if (line.rfind("ana\t", 0) == 0) ana_pw = line.substr(4);
  }
  ASSERT_GE(ana_pw.size(), 12u);
  // the same import again: the names are taken, and the passwords file is never overwritten
  auto twice = Irsim("user import " + dir_ + "/good.csv --passwords " + pw_file + " --as root --db " + db_, "rootpass1\n");
  EXPECT_EQ(twice.code, 1);
  EXPECT_THAT(twice.err, HasSubstr("already exists"));
  // the one-time password opens nothing but the change
  auto before = Irsim("attempts list --as ana --db " + db_, ana_pw + "\n");
  EXPECT_EQ(before.code, 1);
  EXPECT_THAT(before.err, HasSubstr("'ana' has a one-time password: choose a new one first"));
  auto change = Irsim("user passwd ana --db " + db_, ana_pw + "\nana-own-pass\n");
  ASSERT_EQ(change.code, 0) << change.err;
  EXPECT_EQ(Irsim("attempts list --as ana --db " + db_, "ana-own-pass\n").code, 0);
  EXPECT_EQ(Irsim("attempts list --as ana --db " + db_, ana_pw + "\n").code, 1);
}

// `irsim user passwd|unlock|deactivate|reactivate`: what an admin does, what a user does, and the refusals
TEST_F(StoreCli, PasswdUnlockAndDeactivate) {
  MakeSmallDb();
  // a user changes their own; a trainee may not reset another's
  ASSERT_EQ(Irsim("user passwd tom --db " + db_, "tompass12\ntom-new-pass\n").code, 0);
  auto other = Irsim("user passwd ina --as tom --db " + db_, "tom-new-pass\nhijacked-1\n");
  EXPECT_EQ(other.code, 1);
  EXPECT_THAT(other.err, HasSubstr("may not set the password of 'ina': only an admin"));
  // an admin's reset is one-time
  auto reset = Irsim("user passwd tom --as root --db " + db_, "rootpass1\ntemporary-9\n");
  ASSERT_EQ(reset.code, 0) << reset.err;
  EXPECT_THAT(reset.out, HasSubstr("tom chooses their own at next login"));
  EXPECT_THAT(Irsim("user list --as root --db " + db_, "rootpass1\n").out, HasSubstr("tom trainee (one-time password)"));
  EXPECT_EQ(Irsim("attempts list --as tom --db " + db_, "temporary-9\n").code, 1);
  ASSERT_EQ(Irsim("user passwd tom --db " + db_, "temporary-9\ntom-third-pw\n").code, 0);
  // five wrong passwords lock ina; an admin unlocks her at once
  for (int i = 0; i < 5; ++i) Irsim("cohort list --as ina --db " + db_, "wrong\n");
  auto locked = Irsim("cohort list --as ina --db " + db_, "inapass12\n");
  EXPECT_EQ(locked.code, 1);
  EXPECT_THAT(locked.err, HasSubstr("is locked after 5 failed logins"));
  EXPECT_THAT(Irsim("user list --as root --db " + db_, "rootpass1\n").out, HasSubstr("ina instructor (locked)"));
  auto unlock = Irsim("user unlock ina --as root --db " + db_, "rootpass1\n");
  EXPECT_EQ(unlock.out, "unlocked ina\n");
  EXPECT_EQ(Irsim("cohort list --as ina --db " + db_, "inapass12\n").code, 0);
  EXPECT_EQ(Irsim("user unlock ina --as ina --db " + db_, "inapass12\n").code, 1);
  // deactivated: refused with a clear message; the admin may not deactivate themselves
  ASSERT_EQ(Irsim("user deactivate tom --as root --db " + db_, "rootpass1\n").code, 0);
  auto gone = Irsim("attempts list --as tom --db " + db_, "tom-third-pw\n");
  EXPECT_EQ(gone.code, 1);
  EXPECT_THAT(gone.err, HasSubstr("the account 'tom' has been deactivated by an admin (its attempts are kept"));
  auto self = Irsim("user deactivate root --as root --db " + db_, "rootpass1\n");
  EXPECT_EQ(self.code, 1);
  EXPECT_THAT(self.err, HasSubstr("cannot deactivate their own account"));
  ASSERT_EQ(Irsim("user reactivate tom --as root --db " + db_, "rootpass1\n").code, 0);
  EXPECT_EQ(Irsim("attempts list --as tom --db " + db_, "tom-third-pw\n").code, 0);
  // no password on the command line: a stray argument is a usage error, not a password
  EXPECT_EQ(Irsim("user passwd tom secret123 --as root --db " + db_, "rootpass1\n").code, 2);
}

// `irsim demo-db --passwords FILE`: every account but the admin gets a one-time password in a new
// 0600 file, so the demo's instructors and director can log in (once, to choose their own)
TEST_F(StoreCli, DemoDbPasswordsLetItsStaffLogIn) {
  const std::string pw_file = dir_ + "/demo.passwords";
  auto demo = Irsim("demo-db --db " + db_ + " --trainees 3 --attempts 2 --synthetic-only --passwords " + pw_file, "adminpass\n");
  ASSERT_EQ(demo.code, 0) << demo.err;
  EXPECT_THAT(demo.out, HasSubstr("one-time passwords of the 5 other accounts in " + pw_file));
  struct stat st;
  ASSERT_EQ(::stat(pw_file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  std::string director_pw, instructor, instructor_pw;
  std::istringstream in(Read(pw_file));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const std::string name = line.substr(0, line.find('\t')), pw = line.substr(line.find('\t') + 1);
    if (name == "director") director_pw = pw;
    if (name.rfind("dr.", 0) == 0) instructor = name, instructor_pw = pw;
  }
  ASSERT_FALSE(director_pw.empty());
  ASSERT_FALSE(instructor.empty());
  ASSERT_EQ(Irsim("user passwd director --db " + db_, director_pw + "\ndirector-own-1\n").code, 0);
  auto d = Irsim("cohort list --as director --db " + db_, "director-own-1\n");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_THAT(d.out, HasSubstr("PCI 2026 A"));
  ASSERT_EQ(Irsim("user passwd " + instructor + " --db " + db_, instructor_pw + "\ninstructor-own-1\n").code, 0);
  EXPECT_EQ(Irsim("attempts list --as " + instructor + " --db " + db_, "instructor-own-1\n").code, 0);
  // an existing passwords file is refused before anything is made
  auto again = Irsim("demo-db --db " + dir_ + "/other.db --trainees 1 --synthetic-only --passwords " + pw_file, "adminpass\n");
  EXPECT_EQ(again.code, 1);
  EXPECT_THAT(again.err, HasSubstr("already exists"));
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/other.db"));
}

// `irsim audit`: the log filtered by who, what and when; a trainee is refused with the rule
TEST_F(StoreCli, TheAuditLogFromTheCommandLine) {
  MakeSmallDb();
  Irsim("cohort list --as tom --db " + db_, "wrong\n");
  auto tom = Irsim("audit --user tom --as root --db " + db_, "rootpass1\n");
  ASSERT_EQ(tom.code, 0) << tom.err;
  EXPECT_THAT(tom.out, HasSubstr("\ttom\tlogin-failed\ttom\n"));
  EXPECT_THAT(tom.out, Not(HasSubstr("\troot\t")));
  auto adds = Irsim("audit --action add-user --target TOM --as root --db " + db_, "rootpass1\n");
  ASSERT_EQ(adds.code, 0) << adds.err;
  EXPECT_EQ(std::count(adds.out.begin(), adds.out.end(), '\n'), 1) << adds.out;
  EXPECT_THAT(adds.out, HasSubstr("\troot\tadd-user\ttom as trainee\n"));
  EXPECT_EQ(Irsim("audit --from 2999-01-01 --as root --db " + db_, "rootpass1\n").out, "");
  auto denied = Irsim("audit --as tom --db " + db_, "tompass12\n");
  EXPECT_EQ(denied.code, 1);
  EXPECT_THAT(denied.err, HasSubstr("tom (trainee) may not read the audit log: only a director or an admin"));
  auto bad = Irsim("audit --to 2026-13-01 --as root --db " + db_, "rootpass1\n");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("'2026-13-01' is not of the form YYYY-MM-DD"));
}

// Issue 28: `irsim run --as` refuses a trainee's locked exercise, naming the rule, and stores
// nothing; an admin's run of it is practice, never counted; `irsim exercises list` groups the
// exercises by track and stage. (~3 s: the refusal comes before any step, the admin's run is 0.2 s)
TEST_F(StoreCli, RunRefusesALockedExerciseNamingTheRuleAndTheStaffPractise) {
  MakeSmallDb();
  std::ofstream(dir_ + "/short.txt") << "0 fluoro on 7.5 pps\n0.2 fluoro off\n";
  auto locked = Irsim("run --exercise pci-lad-stent --script " + dir_ + "/short.txt --db " + db_ + " --as tom", "tompass12\n");
  EXPECT_EQ(locked.code, 1);
  EXPECT_THAT(locked.err, HasSubstr("locked: pass Wiring a coronary lesion from the guide twice in a row at 80 or "
                                    "more: exercise 'pci-lad-stent' is not open to 'tom' yet; nothing was stored"));
  EXPECT_THAT(Irsim("db check --db " + db_, "").out, HasSubstr("attempts complete 0\n"));
  auto practice = Irsim("run --exercise pci-lad-stent --script " + dir_ + "/short.txt --db " + db_ + " --as root", "rootpass1\n");
  ASSERT_EQ(practice.code, 0) << practice.err;
  auto show = Irsim("attempts show 1 --as root --db " + db_, "rootpass1\n");
  EXPECT_THAT(show.out, HasSubstr("driven by script (practice: it does not count for progression)"));
  auto list = Irsim("exercises list", "");
  ASSERT_EQ(list.code, 0) << list.err;
  EXPECT_THAT(list.out, HasSubstr("Coronary track (pci, curriculum core)\n  stage 1: Femoral access to the aortic root (open "
                                  "from the start)\n    pci-aortic-root "));
  EXPECT_THAT(list.out, HasSubstr("  stage 2: Diagnostic coronary angiography (open from the start)\n    pci-diagnostic-left "));
  EXPECT_THAT(list.out, HasSubstr("  stage 4: Wiring a coronary lesion from the guide (pass every exercise of Diagnostic "
                                  "coronary angiography twice in a row at 80 or more)\n    pci-lad-wire "));
  EXPECT_THAT(list.out, HasSubstr("  stage 5: Coronary intervention: balloon and stent (pass Wiring a coronary lesion from "
                                  "the guide twice in a row at 80 or more)\n    pci-lad-stent "));
  EXPECT_THAT(list.out, HasSubstr("Neurovascular track (neuro, curriculum core)\n"));
  // an image objective's conditions, its `before` among them (the roadmap before the wire is in the LAD)
  auto wire = Irsim("exercises show pci-lad-wire", "");
  ASSERT_EQ(wire.code, 0) << wire.err;
  EXPECT_THAT(wire.out, HasSubstr("C-arm within 10 deg of AP CRA 30, injected from left main, started before wire_in_lad "
                                  "is met (a roadmap)\n"));
}

// Issue 29: `irsim feedback list`, by the window's rules: a trainee's own, their instructor's view
// of them and of one attempt; refused for a trainee asking for another's, an instructor for a
// cohort they do not teach, and an attempt not theirs to see (~4 s: a 0.2 s run, 10 logins)
TEST_F(StoreCli, FeedbackListFollowsTheAccessRules) {
  MakeSmallDb();
  std::ofstream(dir_ + "/short.txt") << "0 fluoro on 7.5 pps\n0.2 fluoro off\n";
  auto run = Irsim("run --exercise pci-diagnostic-left --script " + dir_ + "/short.txt --db " + db_ + " --as tom", "tompass12\n");
  ASSERT_EQ(run.code, 0) << run.err;
  auto add = Irsim("feedback add --attempt 1 --at 0.1 --text \"wire first\" --as ina --db " + db_, "inapass12\n");
  ASSERT_EQ(add.code, 0) << add.err;
  auto mine = Irsim("feedback list --as tom --db " + db_, "tompass12\n");
  ASSERT_EQ(mine.code, 0) << mine.err;
  EXPECT_THAT(mine.out, HasSubstr("feedback on the attempts of tom, newest first:\n  attempt 1 pci-diagnostic-left, "));
  EXPECT_THAT(mine.out, HasSubstr(" UTC, ina at 0.1 s of the replay: wire first\n"));
  auto one = Irsim("feedback list --attempt 1 --as ina --db " + db_, "inapass12\n");
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_THAT(one.out, HasSubstr("feedback on attempt 1 (tom, pci-diagnostic-left), oldest first:\n  attempt 1 "));
  EXPECT_THAT(one.out, HasSubstr("wire first"));
  auto other = Irsim("feedback list --trainee ina --as tom --db " + db_, "tompass12\n");
  EXPECT_EQ(other.code, 1);
  EXPECT_THAT(other.err, HasSubstr("permission denied: tom may not see the feedback of ina"));
  EXPECT_EQ(other.out, "");
  auto untaught = Irsim("feedback list --trainee root --as ina --db " + db_, "inapass12\n");
  EXPECT_EQ(untaught.code, 1);
  EXPECT_THAT(untaught.err, HasSubstr("permission denied: ina may not see the feedback of root"));
  ASSERT_EQ(Irsim("user add ann --role trainee --cohort B --as root --db " + db_, "rootpass1\nannpass12\n").code, 0);
  auto theirs = Irsim("feedback list --attempt 1 --as ann --db " + db_, "annpass12\n");
  EXPECT_EQ(theirs.code, 1);
  EXPECT_THAT(theirs.err, HasSubstr("ann may not see attempt 1: it is another trainee's"));
  EXPECT_THAT(theirs.out, Not(HasSubstr("wire first")));
  auto both = Irsim("feedback list --attempt 1 --trainee tom --as tom --db " + db_, "");
  EXPECT_EQ(both.code, 2);
  EXPECT_THAT(both.err, HasSubstr("--trainee and --attempt: give one"));
  auto verb = Irsim("feedback show --as tom --db " + db_, "");
  EXPECT_EQ(verb.code, 2);
  EXPECT_THAT(verb.err, HasSubstr("unknown verb 'show' (add, list)"));
}

// Issue 29: a trainer while the program's server is away, on ctest's cluster for such cases
// (IRSIM_TEST_PG_OFFLINE, fixture pg_offline: they take turns halting it) or, run by hand, one
// of its own: `irsim run --as` queues the attempt (a cached login), `db check` says how many
// wait, `feedback list` and `progress` show the feedback as cached at tom's last online login and
// say so, the window's login and home screens say the server is away and whose copy the feedback
// is (a user never seen here is refused with the reason; a debrief, on the server, refused), and
// the next connection sends the attempt, once.
TEST(StoreCliOffline, ARunWhileTheServerIsAwayIsQueuedShownAndSentOnce) {
  simtest::TempFolder folder{"irsim_cli_off"};
  const std::string dir = folder.path();
  ::chmod(dir.c_str(), 0755);  // the server runs as the postgres user
  const char* shared = std::getenv("IRSIM_TEST_PG_OFFLINE");
  const bool own = !(shared && *shared);
  const std::string c = own ? dir + "/c" : std::string(shared);
  const std::string script = std::string(IRSIM_SOURCE_DIR) + "/tests/assessment/pg_cluster.sh";
  auto sh = [&](const std::string& cmd) { return std::system(("sh " + script + " " + cmd + " " + c + " > /dev/null").c_str()); };
  auto psql = [&](const std::string& sql) {
    return std::system(("/usr/lib/postgresql/15/bin/psql -qAt -h " + c + " -U postgres -d postgres -c '" + sql + "' > /dev/null").c_str());
  };
  if (own) ASSERT_EQ(sh("start"), 0);
  const std::string db = assesstest::PgNewName("cli_off");
  // the cluster as the next case needs it, whatever fails here: running, without this database
  struct Leave {
    std::function<void()> fn;
    ~Leave() { fn(); }
  } leave{[&] {
    if (own) return (void)sh("stop");
    if (::access((c + "/data/postmaster.pid").c_str(), F_OK) != 0) sh("resume");
    psql("DROP DATABASE IF EXISTS " + db + " WITH (FORCE)");
  }};
  std::string host;
  for (char ch : c) host += ch == '/' ? std::string("%2F") : std::string(1, ch);
  const std::string uri = "postgresql://postgres@" + host + ":5432/" + db;
  ASSERT_EQ(psql("CREATE DATABASE " + db), 0);
  auto irsim = [&](const std::string& args, const std::string& input) {
    std::ofstream(dir + "/in") << input;
    const std::string cmd = "XDG_DATA_HOME=" + dir + "/xdg " + IRSIM_EXE + " " + args + " < " + dir + "/in > " + dir + "/out 2> " +
                            dir + "/err";
    const int st = std::system(cmd.c_str());
    return RunResult{WIFEXITED(st) ? WEXITSTATUS(st) : -1, simtest::ReadFile(dir + "/out"), simtest::ReadFile(dir + "/err")};
  };
  ASSERT_EQ(irsim("db init --db " + uri + " --admin root", "rootpass1\n").code, 0);
  ASSERT_EQ(irsim("user add ina --role instructor --as root --db " + uri, "rootpass1\ninapass12\n").code, 0);
  ASSERT_EQ(irsim("cohort add A --instructor ina --as root --db " + uri, "rootpass1\n").code, 0);
  ASSERT_EQ(irsim("user add tom --role trainee --cohort A --as root --db " + uri, "rootpass1\ntompass12\n").code, 0);
  // online: tom's attempt 1 and ina's feedback on it, listed from the server
  std::ofstream(dir + "/short.txt") << "0 fluoro on 7.5 pps\n0.2 fluoro off\n";
  const std::string run_args = "run --exercise pci-diagnostic-left --script " + dir + "/short.txt --db " + uri + " --as tom";
  ASSERT_EQ(irsim(run_args, "tompass12\n").code, 0);
  ASSERT_EQ(irsim("feedback add --attempt 1 --text \"aim the tip at the ostium\" --as ina --db " + uri, "inapass12\n").code, 0);
  auto listed = irsim("feedback list --trainee tom --as ina --db " + uri, "inapass12\n");
  ASSERT_EQ(listed.code, 0) << listed.err;
  EXPECT_THAT(listed.out, HasSubstr("attempt 1 pci-diagnostic-left, "));
  EXPECT_THAT(listed.out, HasSubstr(", ina: aim the tip at the ostium\n"));
  ASSERT_EQ(irsim("attempts list --as tom --db " + uri, "tompass12\n").code, 0);  // tom's login, cached here with the feedback
  ASSERT_EQ(sh("halt"), 0);
  auto check = irsim("db check --db " + uri, "");
  EXPECT_EQ(check.code, 1);
  EXPECT_THAT(check.out, HasSubstr("server away: database " + uri));
  EXPECT_THAT(check.out, HasSubstr("attempts waiting for the server 0"));
  auto run = irsim(run_args, "tompass12\n");
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("working offline as tom (a cached login)"));
  EXPECT_THAT(run.out, HasSubstr("queued as attempt -2 of tom in the local queue (1 waiting")) << run.out;  // -1: his first, cached
  EXPECT_THAT(irsim("db check --db " + uri, "").out, HasSubstr("attempts waiting for the server 1"));
  // the feedback as cached at tom's last online login, said so; anyone else's needs the server
  const std::string cached = "sign-offs and feedback as cached here at tom's last online login (";
  auto fb = irsim("feedback list --as tom --db " + uri, "tompass12\n");
  ASSERT_EQ(fb.code, 0) << fb.err;
  EXPECT_THAT(fb.out, StartsWith("the server is away: " + cached));
  EXPECT_THAT(fb.out, HasSubstr(" UTC), read-only\n"));
  EXPECT_THAT(fb.out, HasSubstr(", ina: aim the tip at the ostium\n"));
  EXPECT_THAT(irsim("progress --as tom --db " + uri, "tompass12\n").out, HasSubstr("the server is away: " + cached));
  auto others = irsim("feedback list --trainee tom --as ina --db " + uri, "inapass12\n");
  EXPECT_EQ(others.code, 1);
  EXPECT_THAT(others.err, HasSubstr("listing the feedback of another user needs it"));
  // the window: a stranger refused with the reason, tom in with his cached login, the count shown,
  // the feedback his copy as of his last online login; a debrief (on the server) refused
  std::ofstream(dir + "/off.events")
      << "expect \"The server is away: only a user who logged in on this trainer before can log in;\"\n"
         "click \"Name\"\ntype \"ann\"\nclick \"Password\"\ntype \"annpass12\"\nclick \"Log in\"\n"
         "expect \"login refused: unknown user or wrong password for 'ann' (the server\"\n"
         "click \"Name\"\nkey Backspace for 0.5 s\ntype \"tom\"\nclick \"Password\"\ntype \"tompass12\"\nclick \"Log in\"\n"
         "expect \"Welcome, tom\"\n"
         "expect \"The server is away: working offline; 1 attempt(s) waiting in this trainer's queue\"\n"
         "expect \"Sign-offs and feedback as cached here at tom's last online login\"\n"
         "expect \"aim the tip at the ostium\"\n"
         "snapshot offline-home\n"
         "click \"Attempt 2\"\n"
         "expect \"Cannot open the debrief of attempt 2\"\n";
  auto ui = irsim("ui-drive --events " + dir + "/off.events --db " + uri + " --out " + dir + "/shots", "");
  EXPECT_EQ(ui.code, 0) << ui.out << ui.err;
  if (const char* keep = std::getenv("IRSIM_TEST_KEEP_SNAPSHOT"))  // to look at it: the PNG copied there
    std::filesystem::copy_file(dir + "/shots/offline-home.png", keep, std::filesystem::copy_options::overwrite_existing);
  // the server back: the next connection sends it, once
  ASSERT_EQ(sh("resume"), 0);
  check = irsim("db check --db " + uri, "");
  EXPECT_EQ(check.code, 0) << check.err;
  EXPECT_THAT(check.out, HasSubstr("sent 1 queued attempts from this trainer's local queue"));
  EXPECT_THAT(check.out, HasSubstr("attempts complete 2\n"));
  EXPECT_THAT(check.out, HasSubstr("attempts waiting for the server 0"));
  check = irsim("db check --db " + uri, "");
  EXPECT_THAT(check.out, Not(HasSubstr("sent ")));
  EXPECT_THAT(check.out, HasSubstr("attempts complete 2\n"));
  auto list = irsim("attempts list --as tom --db " + uri, "tompass12\n");
  EXPECT_EQ(std::count(list.out.begin(), list.out.end(), '\n') - 1, 2) << list.out;  // a header and his two
}
