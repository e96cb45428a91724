// Shared by the assessment tests: a fresh database in its own temporary folder (or, with
// IRSIM_TEST_PG_HOST set, a fresh database on the test PostgreSQL cluster: pg_test.h), with an
// admin, and a small cohort (two trainees, one instructor, a director) when a test asks for one.
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "assess/store.h"
#include "files.h"
#include "pg_test.h"

namespace assesstest {

inline const std::string kPw = "correct horse battery";

class StoreTest : public ::testing::Test {
 public:
  void TestBody() override {}

 protected:
  void SetUp() override {
    dir_ = folder_.path();
    path_ = folder_.File("trainees.db");
    if (OnPg()) {
      pg_ = std::make_unique<PgDatabase>();
      path_ = pg_->uri();
    }
  }

  assess::Store OpenNew(assess::OpenOptions o = {}) {
    o.create = true;
    auto s = assess::Store::Open(path_, o);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
    return std::move(s).value();
  }

  // admin + instructor "ina" teaching cohort "A" with trainees "tom", "tia"; trainee "bob" in
  // cohort "B" taught by "ivo"; director "dora"; one exercise
  void MakeCohorts(assess::Store& s) {
    auto a = s.SetupAdmin("root", kPw, 0);
    ASSERT_TRUE(a.ok()) << a.error().message;
    admin_ = *a;
    for (auto [name, role] : {std::pair{"ina", assess::Role::Instructor}, {"ivo", assess::Role::Instructor},
                              {"tom", assess::Role::Trainee}, {"tia", assess::Role::Trainee},
                              {"bob", assess::Role::Trainee}, {"dora", assess::Role::Director}})
      ASSERT_TRUE(s.AddUser(admin_, name, role, kPw).ok());
    ASSERT_TRUE(s.AddCohort(admin_, "A").ok());
    ASSERT_TRUE(s.AddCohort(admin_, "B").ok());
    for (auto [c, u] : {std::pair{"A", "ina"}, {"A", "tom"}, {"A", "tia"}, {"B", "ivo"}, {"B", "bob"}})
      ASSERT_TRUE(s.AddToCohort(admin_, c, u).ok());
    assess::ExerciseDesc e;
    e.exercise_id = "pci.engage_lmca";
    e.title = "Engage the left main";
    e.curriculum = "PCI";
    e.stage_name = "Coronary engagement";
    ASSERT_TRUE(s.AddExercise(admin_, e).ok());
  }

  // the cohorts of MakeCohorts, copied from a file built once per process (argon2id hashing
  // of seven passwords takes seconds on a loaded machine)
  assess::Store OpenCohorts(assess::OpenOptions o = {}) {
    if (OnPg()) {
      // a template database on the server, made once per process, copied per test
      static const std::string tmpl = [] {
        const std::string name = PgNewName("tmpl");
        EXPECT_EQ(PgAdmin("CREATE DATABASE " + name), "");
        StoreTest maker;
        {
          assess::OpenOptions c;
          c.create = true;
          auto s = assess::Store::Open(PgUri(name), c);
          EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
          if (s.ok()) maker.MakeCohorts(*s);
        }
        static std::string drop = name;
        std::atexit([] { PgAdmin("DROP DATABASE IF EXISTS " + drop + " WITH (FORCE)"); });
        return name;
      }();
      pg_->Create(tmpl);
    } else {
      std::filesystem::copy_file(Template(), path_, std::filesystem::copy_options::overwrite_existing);
    }
    auto s = assess::Store::Open(path_, o);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
    admin_ = As(*s, "root");
    return std::move(s).value();
  }

  static std::string Template() {
    static const std::string tmpl = [] {
      char t[] = "/tmp/irsim_store_tmpl_XXXXXX";
      EXPECT_NE(mkdtemp(t), nullptr);
      const std::string p = std::string(t) + "/template.db";
      StoreTest maker;
      {
        assess::OpenOptions c;
        c.create = true;
        auto s = assess::Store::Open(p, c);
        EXPECT_TRUE(s.ok());
        maker.MakeCohorts(*s);
      }  // closing the last connection checkpoints the WAL into the file
      static std::string dir = t;
      std::atexit([] { std::filesystem::remove_all(dir); });
      return p;
    }();
    return tmpl;
  }

  assess::Actor As(assess::Store& s, const std::string& name) {
    auto a = s.Login(name, kPw, 0);
    EXPECT_TRUE(a.ok()) << (a.ok() ? "" : a.error().message);
    return a.ok() ? *a : assess::Actor{};
  }

  // a finished attempt of `who`
  int64_t Attempt(assess::Store& s, const assess::Actor& who, double score, int64_t t0 = 1000) {
    auto id = s.BeginAttempt(who, "pci.engage_lmca", 1, t0);
    EXPECT_TRUE(id.ok()) << (id.ok() ? "" : id.error().message);
    assess::AttemptResult r;
    r.end_ms = t0 + 60000;
    r.score = score;
    r.pass = score >= 70;
    r.metrics = {{"fluoro_time_s", 42.5, "s"}, {"contrast_ml", 18, "mL"}};
    r.objectives = {{"engage LMCA", true, "at 31 s"}};
    r.events = {{12.0, "WallContact", "0.4 N"}};
    r.record = "replay:" + who.name + ":" + std::to_string(score);
    EXPECT_TRUE(s.FinishAttempt(who, *id, r).ok());
    return *id;
  }

  // a raw connection for damaging or locking the file as another program would
  sqlite3* Raw() {
    if (OnPg()) ADD_FAILURE() << "a test of the SQLite file ran on PostgreSQL: list it in tests/CMakeLists.txt's kSqliteOnly";
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    return db;
  }

  simtest::TempFolder folder_{"irsim_store"};  // removed with the fixture
  std::unique_ptr<PgDatabase> pg_;             // on PostgreSQL: this test's database
  std::string dir_, path_;
  assess::Actor admin_;
};

}  // namespace assesstest
