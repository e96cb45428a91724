// The staff's review figures (assessment/src/review.cpp): the cohort table's flags and ratios, a
// trainee's learning curves, the dashboard's stage distribution, pass rates and median attempts
// to proficiency; each flag tried with a history that nearly earns it and does not. And the
// report writers' progress and cancel (report.cpp, report_pdf.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <unistd.h>

#include <filesystem>

#include "assess/report.h"
#include "assess/review.h"
#include "store_fixture.h"

using namespace assess;

namespace {

constexpr int64_t kDay = 86400000, kT0 = 1782864000000;

// stage 1 with x.one, stage 2 with x.two, 3 passes in a row at 70 to advance; fluoroscopy and
// contrast benchmarks 100 s and 20 mL
struct Cohort {
  CohortData d;
  Cohort() {
    d.cohort = "Hand";
    d.instructors = {"dr.who"};
    d.exercises = {ExerciseDesc{"x.one", 1, "One", "PCI", 1, "First", 70, 90, 3, {}, ""},
                   ExerciseDesc{"x.two", 1, "Two", "PCI", 2, "Second", 70, 90, 3, {}, ""}};
    for (auto& e : d.exercises) e.expert_metrics = {{"contrast_mL", 20, "mL"}, {"fluoro_time_s", 100, "s"}};
    d.metric_names = {"contrast_mL", "fluoro_time_s"};
    d.metric_units = {"mL", "s"};
  }
  int Trainee(const std::string& name) {
    d.trainees.push_back(name);
    return static_cast<int>(d.trainees.size()) - 1;
  }
  void Add(int t, int e, double score, AttemptStatus st = AttemptStatus::Complete, int critical = 0, int64_t day = -1) {
    CohortData::Attempt a;
    a.trainee = t;
    a.exercise = e;
    a.start_ms = kT0 + (day >= 0 ? day : static_cast<int64_t>(d.attempts.size())) * kDay;
    a.end_ms = a.start_ms + 60000;
    a.status = st;
    a.score = score;
    a.pass = st == AttemptStatus::Complete && score >= 70;
    a.metrics = {40.0, 150.0};  // 2x and 1.5x the expert
    a.critical = critical;
    d.attempts.push_back(a);
  }
  const TraineeReviewRow& Row(const std::string& exercise = "", int64_t now_ms = kT0 + 400 * kDay) {
    review = ReviewCohort(d, exercise, now_ms);
    return review.rows.back();
  }
  CohortReview review;
};

}  // namespace

TEST(Review, ThreeFailsInARowAreStrugglingTwoAndAPassAreNot) {
  Cohort c;
  const int t = c.Trainee("ann");
  for (double s : {80, 50, 40}) c.Add(t, 0, s);
  EXPECT_FALSE(c.Row().struggling) << "two fails";
  c.Add(t, 0, 30, AttemptStatus::Aborted);  // does not count, does not break the run
  EXPECT_FALSE(c.Row().struggling) << "an aborted attempt is not a fail";
  c.Add(t, 0, 20);
  EXPECT_TRUE(c.Row().struggling);
  c.Add(t, 0, 75);
  EXPECT_FALSE(c.Row().struggling) << "a pass ends the run";
}

TEST(Review, PlateauNeedsTenFlatScoresBelowThePassMark) {
  Cohort c;
  const int t = c.Trainee("ben");
  for (int i = 0; i < 9; ++i) c.Add(t, 0, 60 + (i % 2));
  EXPECT_FALSE(c.Row("x.one").plateau) << "nine attempts are not ten";
  c.Add(t, 0, 61);
  EXPECT_TRUE(c.Row("x.one").plateau);
  EXPECT_TRUE(c.Row().plateau) << "x.one is the exercise ben is on";
  // rising by 3 points over the last five: not a plateau
  Cohort r;
  const int u = r.Trainee("cat");
  for (int i = 0; i < 10; ++i) r.Add(u, 0, 50 + (i < 5 ? 0 : 3));
  EXPECT_FALSE(r.Row("x.one").plateau);
  // flat at the pass mark or above: not a plateau, however long
  Cohort p;
  const int v = p.Trainee("dan");
  for (int i = 0; i < 12; ++i) p.Add(v, 0, i < 3 ? 40 : 69.9 + (i % 2) * 0.2);
  EXPECT_FALSE(p.Row("x.one").plateau) << "mean 70.0 is at the pass mark";
}

TEST(Review, ACriticalErrorFlagsOnlyWithinTheLastSevenDays) {
  Cohort c;
  const int t = c.Trainee("eve");
  c.Add(t, 0, 30, AttemptStatus::Complete, 1, 10);
  c.Add(t, 0, 80, AttemptStatus::Complete, 0, 16);
  EXPECT_TRUE(c.Row("", kT0 + 16 * kDay).critical);
  EXPECT_FALSE(c.Row("", kT0 + 17 * kDay + 1).critical) << "seven days and a moment later";
  EXPECT_FALSE(c.Row("x.two", kT0 + 16 * kDay).critical) << "filtered to another exercise";
}

TEST(Review, CountsScoresAndRatiosFollowTheExerciseFilter) {
  Cohort c;
  const int t = c.Trainee("fay");
  for (double s : {72, 74, 76}) c.Add(t, 0, s);
  c.Add(t, 1, 40, AttemptStatus::Incomplete);
  c.Add(t, 1, 55);
  const TraineeReviewRow& all = c.Row();
  EXPECT_EQ(all.attempts, 5);
  EXPECT_EQ(all.complete, 4);
  EXPECT_DOUBLE_EQ(all.best, 76);
  EXPECT_DOUBLE_EQ(all.last, 55);
  EXPECT_DOUBLE_EQ(all.pass_rate, 0.75);
  EXPECT_DOUBLE_EQ(all.fluoro_x, 1.5);
  EXPECT_DOUBLE_EQ(all.contrast_x, 2.0);
  EXPECT_EQ(all.stage, 2);  // three passes in a row opened stage 2, where fay is now
  EXPECT_EQ(all.stage_title, "Second");
  const TraineeReviewRow& two = c.Row("x.two");
  EXPECT_EQ(two.attempts, 2);
  EXPECT_DOUBLE_EQ(two.best, 55);
  EXPECT_DOUBLE_EQ(two.pass_rate, 0);
  EXPECT_EQ(two.stage, 2) << "the stage is the trainee's, whatever the filter";
  // no metric measured: not a ratio of zero
  Cohort n;
  n.d.metric_names.clear();
  n.d.metric_units.clear();
  const int u = n.Trainee("gus");
  n.Add(u, 0, 50);
  n.d.attempts.back().metrics.clear();
  EXPECT_TRUE(std::isnan(n.Row().fluoro_x));
}

TEST(Review, TheDashboardPlacesTraineesAndFindsTheMedianAttemptsToProficiency) {
  Cohort c;
  const int a = c.Trainee("ann"), b = c.Trainee("ben"), n = c.Trainee("new"), s = c.Trainee("sue");
  // ann: proficient after 6 attempts (3 + 3 passes); ben after 10 (a fail breaks his first run)
  for (int i = 0; i < 3; ++i) c.Add(a, 0, 80);
  for (int i = 0; i < 3; ++i) c.Add(a, 1, 85);
  c.Add(a, 1, 20);  // after proficiency: changes nothing
  for (double v : {80, 80, 50, 80, 80, 80}) c.Add(b, 0, v);
  for (int i = 0; i < 4; ++i) c.Add(b, 1, i == 0 ? 60 : 90);
  // sue: on stage 2; new: not started
  for (int i = 0; i < 3; ++i) c.Add(s, 0, 75);
  c.Add(s, 1, 50);
  (void)n;
  // ann and ben at the expert's fluoroscopy and contrast: their passes reach the benchmark (proficiency)
  for (CohortData::Attempt& at : c.d.attempts)
    if (at.trainee == a || at.trainee == b) at.metrics = {20.0, 100.0};
  const CohortOverview o = OverviewCohort(c.d);
  EXPECT_EQ(o.curriculum, "PCI");
  ASSERT_EQ(o.stage_counts.size(), 4u);
  EXPECT_EQ(o.stage_counts[0], 1);  // new
  EXPECT_EQ(o.stage_counts[1], 0);
  EXPECT_EQ(o.stage_counts[2], 1);  // sue
  EXPECT_EQ(o.stage_counts[3], 2);  // ann, ben
  EXPECT_EQ(o.proficient, 2);
  EXPECT_DOUBLE_EQ(o.median_to_proficiency, 8);  // of 6 and 10
  // stage 1: 11 of 12 complete attempts passed; stage 2: 6 of 9
  EXPECT_EQ(o.stage_complete[0], 12);
  EXPECT_DOUBLE_EQ(o.stage_pass_rate[0], 11.0 / 12);
  EXPECT_DOUBLE_EQ(o.stage_pass_rate[1], 6.0 / 9);
  ASSERT_FALSE(o.curve.empty());
  EXPECT_EQ(o.curve.front().k, 1);
  EXPECT_EQ(o.curve.front().n, 6);  // each trainee's first attempt at each exercise they tried
}

TEST(Review, ATraineesCurvesAreScoreFluoroAndContrastPerCompleteAttemptWithARunningMean) {
  std::vector<ExerciseDesc> ex = {ExerciseDesc{"x.one", 1, "One", "PCI", 1, "First", 70, 90, 3, {}, ""},
                                  ExerciseDesc{"x.one", 2, "One, again", "PCI", 1, "First", 72, 91, 3, {}, ""}};
  ex[1].expert_metrics = {{"fluoro_time_s", 100, "s"}};
  std::vector<AttemptRow> rows;
  for (int i = 0; i < 7; ++i) {
    AttemptRow r;
    r.id = i + 1;
    r.exercise_id = "x.one";
    r.status = i == 3 ? AttemptStatus::Aborted : AttemptStatus::Complete;
    r.score = 10.0 * (i + 1);
    r.fluoro_s = i == 5 ? -1 : 200;
    rows.push_back(r);
  }
  const auto curves = TraineeCurves(rows, ex);
  ASSERT_EQ(curves.size(), 1u);
  const ExerciseCurve& c = curves[0];
  EXPECT_EQ(c.title, "One, again");  // the newest version's
  EXPECT_DOUBLE_EQ(c.pass_score, 72);
  EXPECT_DOUBLE_EQ(c.expert_fluoro_s, 100);
  EXPECT_DOUBLE_EQ(c.expert_contrast_mL, -1);
  ASSERT_EQ(c.score.size(), 6u);  // the aborted one left out
  EXPECT_EQ(c.attempt[3], 5);
  EXPECT_DOUBLE_EQ(c.fluoro_s[4], -1);
  // the mean of the last five: 20, 30, 50, 60, 70
  EXPECT_DOUBLE_EQ(c.running_mean.back(), (20 + 30 + 50 + 60 + 70) / 5.0);
  EXPECT_DOUBLE_EQ(c.running_mean.front(), 10);
}

TEST(Review, AReportWriterToldToStopWritesNothingAndSaysSo) {
  Cohort c;
  const int t = c.Trainee("ann");
  for (int i = 0; i < 600; ++i) c.Add(t, i % 2, 50 + i % 40);
  const std::string dir = std::filesystem::temp_directory_path() / ("irsim_review_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const char* fmt : {"csv", "pdf"}) {
    const std::string path = dir + "/r." + fmt;
    std::vector<double> seen;
    // stop at the second report of progress
    auto stop = [&](double f) {
      seen.push_back(f);
      return seen.size() < 2;
    };
    auto st = std::string(fmt) == "csv" ? WriteCohortCsv(c.d, path, stop) : WriteCohortPdf(c.d, path, stop);
    ASSERT_FALSE(st.ok()) << fmt;
    EXPECT_TRUE(IsCancelled(st.error())) << st.error().message;
    EXPECT_FALSE(std::filesystem::exists(path)) << fmt;
    EXPECT_FALSE(std::filesystem::exists(path + ".part")) << fmt;
    // and let go, it is written with progress up to 1
    seen.clear();
    auto go = [&](double f) {
      seen.push_back(f);
      return true;
    };
    ASSERT_TRUE((std::string(fmt) == "csv" ? WriteCohortCsv(c.d, path, go) : WriteCohortPdf(c.d, path, go)).ok()) << fmt;
    EXPECT_TRUE(std::filesystem::exists(path));
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  }
  std::filesystem::remove_all(dir);
}

// the store's side: who may review, the cohorts read as a view (audited so, refused by name), the
// attempts' new columns (fluoroscopy, contrast, the debrief's reason, critical errors)
class ReviewStore : public assesstest::StoreTest {};

TEST_F(ReviewStore, OnlyStaffMayReviewAndAnInstructorOnlyTheCohortsTheyTeach) {
  Store s = OpenCohorts();
  const Actor tom = As(s, "tom"), ina = As(s, "ina"), dora = As(s, "dora");
  auto st = s.MayReview(tom);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("tom (trainee) may not review cohorts or trainees"), std::string::npos);
  EXPECT_TRUE(s.MayReview(ina).ok());
  auto trainee = ReadReviewCohorts(s, tom, 0, 0, "test");
  ASSERT_FALSE(trainee.ok()) << "a trainee in cohort A still may not read it";
  auto mine = ReadReviewCohorts(s, ina, 0, 0, "cohorts screen");
  ASSERT_TRUE(mine.ok()) << mine.error().message;
  ASSERT_EQ(mine->size(), 1u);
  EXPECT_EQ(mine->front().cohort, "A");
  auto all = ReadReviewCohorts(s, dora, 0, 0, "program dashboard");
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 2u);
  auto other = s.ReadCohort(ina, "B", 0, 0, "cohorts screen", "view");
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.error().message.find("ina (instructor) may not view cohort 'B'"), std::string::npos) << other.error().message;
  auto audit = s.ReadAudit(dora);
  ASSERT_TRUE(audit.ok());
  int views = 0, exports = 0;
  for (const auto& a : *audit) {
    views += a.action == "view";
    exports += a.action == "export";
  }
  EXPECT_EQ(views, 3);  // ina's A, dora's A and B
  EXPECT_EQ(exports, 0);
}

TEST_F(ReviewStore, ListAttemptsCarriesFluoroContrastTheReasonAndCriticalErrors) {
  Store s = OpenCohorts();
  const Actor ina = As(s, "ina");
  BulkAttempt b;
  b.trainee = "tom";
  b.exercise_id = "pci.engage_lmca";
  b.start_ms = 5000;
  b.result.end_ms = 9000;
  b.result.score = 20;
  b.result.metrics = {{"fluoro_time_s", 88, "s"}, {"contrast_mL", 17, "mL"}};
  b.result.events = {{1, "Critical:Perforation", "perforated"}, {2, "Critical:Dissection", "dissected"},
                     {3, "Debrief", "Failed: two critical errors."}};
  BulkAttempt quiet = b;
  quiet.start_ms = 10000;
  quiet.result.metrics.clear();
  quiet.result.events.clear();
  ASSERT_TRUE(s.BulkAddAttempts(admin_, {b, quiet}).ok());
  AttemptFilter f;
  f.trainee = "tom";
  auto rows = s.ListAttempts(ina, f);
  ASSERT_TRUE(rows.ok()) << rows.error().message;
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_DOUBLE_EQ(rows->at(0).fluoro_s, 88);
  EXPECT_DOUBLE_EQ(rows->at(0).contrast_mL, 17);
  EXPECT_EQ(rows->at(0).reason, "Failed: two critical errors.");
  EXPECT_EQ(rows->at(0).critical, 2);
  EXPECT_DOUBLE_EQ(rows->at(1).fluoro_s, -1);
  EXPECT_EQ(rows->at(1).reason, "");
  EXPECT_EQ(rows->at(1).critical, 0);
  auto d = s.ReadCohort(ina, "A", 0, 0, "test", "view");
  ASSERT_TRUE(d.ok());
  ASSERT_EQ(d->attempts.size(), 2u);
  EXPECT_EQ(d->attempts[0].critical + d->attempts[1].critical, 2);
  auto ex = s.ListExercises(As(s, "tom"));
  ASSERT_TRUE(ex.ok());
  ASSERT_EQ(ex->size(), 1u);
  EXPECT_EQ(ex->front().exercise_id, "pci.engage_lmca");
}
