// Cohort reports (assessment/src/report.cpp, report_pdf.cpp) and the demo cohorts (demo.cpp).
#include <gmock/gmock.h>

#include <fstream>
#include <sstream>

#include "assess/demo.h"
#include "demo_content.h"
#include "assess/jigsaw_results.h"
#include "assess/report.h"
#include "store_fixture.h"

using namespace assess;
using assesstest::StoreTest;
using ::testing::HasSubstr;

namespace {

using simtest::ReadFile;

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t i = s.find(what); i != std::string::npos; i = s.find(what, i + 1)) ++n;
  return n;
}

// a hand-made cohort: stage 1 has one exercise, stage 2 one; the rule is 3 passes in a row; the
// expert benchmark 45 s of fluoroscopy (an attempt's is 100 - its score: every pass reaches it)
CohortData TwoStageCohort() {
  CohortData d;
  d.cohort = "Hand";
  d.trainees = {"ann", "ben", "cat"};
  d.exercises = {ExerciseDesc{"x.one", 1, "One", "PCI", 1, "First", 70, 90, 3, {{"fluoro_time_s", 45, "s"}}},
                 ExerciseDesc{"x.two", 1, "Two", "PCI", 2, "Second", 70, 90, 3, {{"fluoro_time_s", 45, "s"}}}};
  d.metric_names = {"fluoro_time_s"};
  d.metric_units = {"s"};
  auto add = [&](int t, int e, double score, AttemptStatus st = AttemptStatus::Complete) {
    CohortData::Attempt a;
    a.trainee = t;
    a.exercise = e;
    a.start_ms = 1782864000000 + static_cast<int64_t>(d.attempts.size()) * 86400000;
    a.end_ms = a.start_ms + 90500;
    a.status = st;
    a.score = score;
    a.pass = st == AttemptStatus::Complete && score >= 70;
    a.metrics = {100.0 - score};
    d.attempts.push_back(a);
  };
  // ann: passes both stages (an aborted attempt does not break the streak)
  for (double s : {60, 75, 80, 82}) add(0, 0, s);
  add(0, 1, 71);
  add(0, 1, 30, AttemptStatus::Aborted);
  add(0, 1, 72);
  add(0, 1, 79);
  // ben: stage 1 done, flat below the pass mark at stage 2 for 12 attempts: a plateau
  for (double s : {75, 76, 77}) add(1, 0, s);
  for (int i = 0; i < 12; ++i) add(1, 1, 60 + (i % 2));
  // cat: two passes, a fail, one pass: not yet done with stage 1
  for (double s : {72, 74, 50, 71}) add(2, 0, s);
  return d;
}

}  // namespace

TEST(Report, SummaryFollowsTheProgressionRule) {
  const CohortData d = TwoStageCohort();
  const CohortSummary s = Summarize(d);
  ASSERT_EQ(s.trainees.size(), 3u);
  EXPECT_EQ(s.trainees[0].status, "Proficient");
  EXPECT_EQ(s.trainees[0].stages_done, 2);
  EXPECT_EQ(s.trainees[1].status, "Plateau");
  EXPECT_EQ(s.trainees[1].stages_done, 1);
  EXPECT_EQ(s.trainees[1].current, "x.two");
  EXPECT_EQ(s.trainees[2].status, "Progressing");
  EXPECT_EQ(s.trainees[2].stages_done, 0);
  EXPECT_EQ(s.trainees[2].current, "x.one");
  EXPECT_EQ(s.proficient, 1);
  EXPECT_EQ(s.plateau, 1);
  EXPECT_EQ(s.aborted, 1);
  // x.two: 3 passes of 15 complete attempts; x.one: 9 of 11
  ASSERT_EQ(s.struggles.size(), 2u);
  EXPECT_EQ(s.struggles[0].exercise, 1);
  EXPECT_NEAR(s.struggles[0].pass_rate, 3.0 / 15, 1e-12);
  EXPECT_EQ(s.struggles[0].stuck, 1);
  EXPECT_NEAR(s.struggles[1].pass_rate, 9.0 / 11, 1e-12);
  EXPECT_NEAR(s.struggles[1].attempts_to_advance, (4 + 3) / 2.0, 1e-12);  // ann after 4, ben after 3
}

// Issue 28: the cohort report says how the attempts were driven (the PDF's "driven by" line is
// made of TraineeProgress::drivers and uncounted): ann's last two passes of stage 1, run by a
// script, are counted apart and open nothing (her stage 1 streak stops at 60, 75: not proficient);
// one run as practice likewise
TEST(Report, TheSummarySaysHowTheAttemptsWereDrivenAndCountsNoScriptsPasses) {
  CohortData d = TwoStageCohort();
  const CohortSummary before = Summarize(d);
  d.attempts[2].driver = d.attempts[3].driver = AttemptDriver::Script;  // ann's 80 and 82
  d.attempts[4].practice = true;                                          // ann's 71 at stage 2
  const CohortSummary s = Summarize(d);
  const TraineeProgress& ann = s.trainees[0];
  ASSERT_EQ(ann.name, "ann");
  EXPECT_EQ(ann.uncounted, 3);
  EXPECT_EQ(ann.drivers.at("script"), 2);
  EXPECT_EQ(ann.drivers.at("unrecorded"), 6);  // the practice attempt's driver is the window's default
  EXPECT_EQ(before.trainees[0].status, "Proficient");
  EXPECT_NE(ann.status, "Proficient");
  EXPECT_EQ(ann.stages_done, 0);
  EXPECT_EQ(s.uncounted, 3);
  EXPECT_EQ(s.passes, before.passes - 3);
}

TEST_F(StoreTest, TheCsvHasOneRowPerAttemptWithEveryMetric) {
  const CohortData d = TwoStageCohort();
  const std::string out = dir_ + "/r.csv";
  ASSERT_TRUE(WriteCohortCsv(d, out).ok());
  const std::string csv = ReadFile(out);
  EXPECT_EQ(Count(csv, "\r\n"), 1 + static_cast<int>(d.attempts.size()));
  EXPECT_EQ(csv.rfind("trainee,exercise,version,curriculum,stage,date,start_utc,duration_s,status,score,pass,driver,counted,"
                      "fluoro_time_s (s)\r\n",
                      0),
            0u);
  EXPECT_THAT(csv, HasSubstr("ann,x.one,1,PCI,1,2026-07-01,00:00:00,90.5,complete,60.0,no,unrecorded,yes,40\r\n"));
  EXPECT_THAT(csv, HasSubstr(",aborted,30.0,no,unrecorded,yes,70\r\n"));
}

TEST_F(StoreTest, TheCsvQuotesNamesWithCommasAndQuotes) {
  CohortData d = TwoStageCohort();
  d.trainees[0] = "Smith, \"Ann\"";
  const std::string out = dir_ + "/q.csv";
  ASSERT_TRUE(WriteCohortCsv(d, out).ok());
  EXPECT_THAT(ReadFile(out), HasSubstr("\"Smith, \"\"Ann\"\"\",x.one,"));
}

TEST_F(StoreTest, AReportToAnUnwritablePlaceSaysWhereAndWhy) {
  const CohortData d = TwoStageCohort();
  auto st = WriteCohortCsv(d, dir_ + "/no/such/folder/r.csv");
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr(dir_ + "/no/such/folder/r.csv"));
  auto pdf = WriteCohortPdf(d, dir_ + "/no/such/folder/r.pdf");
  ASSERT_FALSE(pdf.ok());
  EXPECT_THAT(pdf.error().message, HasSubstr("r.pdf"));
}

TEST_F(StoreTest, ThePdfHasASummaryPageAndOnePageForEachFourTrainees) {
  const CohortData d = TwoStageCohort();
  const std::string out = dir_ + "/r.pdf";
  ASSERT_TRUE(WriteCohortPdf(d, out).ok());
  const std::string pdf = ReadFile(out);
  EXPECT_EQ(pdf.rfind("%PDF-", 0), 0u);
  EXPECT_EQ(Count(pdf, "/Type /Page\n") + Count(pdf, "/Type /Page "), 2) << "1 summary + ceil(3 / 4)";
  EXPECT_FALSE(std::filesystem::exists(out + ".part"));
}

TEST(Report, DatesParseAsUtcDaysAndBadOnesAreNamed) {
  EXPECT_EQ(*ParseDate("2026-07-01"), 1782864000000);
  EXPECT_EQ(FormatDate(1782864000000 + 86399999), "2026-07-01");
  EXPECT_THAT(ParseDate("2026-13-01").error().message, HasSubstr("'2026-13-01' is not of the form YYYY-MM-DD"));
  EXPECT_THAT(ParseDate("2026-02-30").error().message, HasSubstr("does not exist"));
  EXPECT_FALSE(ParseDate("1 July").ok());
  EXPECT_FALSE(ParseDate("2026-07-01x").ok());
}

TEST_F(StoreTest, DemoCohortsAreDeterministicLearnAndSomePlateau) {
  auto make = [&](const std::string& p, uint64_t seed) {
    OpenOptions o;
    o.create = true;
    auto s = Store::Open(p, o);
    auto a = s->SetupAdmin("admin", assesstest::kPw, 0);
    DemoOptions d = testdemo::Options();
    d.trainees = 30;
    d.attempts = 60;
    d.seed = seed;
    d.cohort_size = 0;
    EXPECT_TRUE(FillDemo(*s, *a, d).ok());
    auto c = s->ReadCohort(*a, "PCI 2026 A", 0, 0, "test");
    EXPECT_TRUE(c.ok());
    return std::move(c).value();
  };
  const CohortData a = make(dir_ + "/a.db", 5), b = make(dir_ + "/b.db", 5), c = make(dir_ + "/c.db", 6);
  ASSERT_TRUE(WriteCohortCsv(a, dir_ + "/a.csv").ok());
  ASSERT_TRUE(WriteCohortCsv(b, dir_ + "/b.csv").ok());
  ASSERT_TRUE(WriteCohortCsv(c, dir_ + "/c.csv").ok());
  EXPECT_EQ(ReadFile(dir_ + "/a.csv"), ReadFile(dir_ + "/b.csv"));
  EXPECT_NE(ReadFile(dir_ + "/a.csv"), ReadFile(dir_ + "/c.csv"));
  ASSERT_EQ(a.attempts.size(), 30u * 60u);
  // practice helps: the mean first score of an exercise is well below the mean 8th
  std::vector<std::map<int, int>> tries(a.trainees.size());
  double first = 0, eighth = 0;
  int nf = 0, ne = 0;
  for (const auto& t : a.attempts) {
    if (t.status != AttemptStatus::Complete) continue;
    const int k = tries[t.trainee][t.exercise]++;
    if (k == 0) first += t.score, ++nf;
    if (k == 7) eighth += t.score, ++ne;
  }
  ASSERT_GT(nf, 0);
  ASSERT_GT(ne, 0);
  EXPECT_GT(eighth / ne - first / nf, 10.0);
  const CohortSummary s = Summarize(a);
  EXPECT_GE(s.proficient, 1);
  EXPECT_GE(s.plateau, 1);
  EXPECT_LT(s.plateau, 15);
}

// Issue 25: the cohort report has a jigsaw line per trainee: ReadCohort brings each trainee's
// games (only the cohort's), the line names the best per region and mode, and the PDF is written
TEST_F(StoreTest, TheCohortReportCarriesEachTraineesJigsawGames) {
  Store s = OpenCohorts();
  const Actor tom = As(s, "tom"), bob = As(s, "bob"), ina = As(s, "ina");
  ASSERT_TRUE(s.AddJigsawResult(tom, JigsawResult{"pci_standard", "assemble", 62, 140, 1000, "coronary", 2, 4, 0}).ok());
  ASSERT_TRUE(s.AddJigsawResult(tom, JigsawResult{"pci_standard", "assemble", 85, 120, 2000, "coronary", 2, 1, 0}).ok());
  ASSERT_TRUE(s.AddJigsawResult(tom, JigsawResult{"neuro_type1_arch", "name", 70, 90, 3000, "willis", 1, 2, 1}).ok());
  ASSERT_TRUE(s.AddJigsawResult(bob, JigsawResult{"pci_standard", "route", 99, 60, 4000, "coronary", 3, 0, 0}).ok());
  auto d = s.ReadCohort(ina, "A", 0, 0, "test");
  ASSERT_TRUE(d.ok()) << d.error().message;
  ASSERT_EQ(d->jigsaw.size(), d->trainees.size());
  for (size_t t = 0; t < d->trainees.size(); ++t) {
    const std::string line = JigsawLine(d->jigsaw[t]);
    if (d->trainees[t] == "tom") EXPECT_EQ(line, "jigsaw best: coronary assemble 85, willis name 70 (3 games)");
    else EXPECT_EQ(line, "") << d->trainees[t] << " played none (bob's game is in cohort B)";
  }
  ASSERT_TRUE(WriteCohortPdf(*d, dir_ + "/a.pdf").ok());
  EXPECT_EQ(ReadFile(dir_ + "/a.pdf").rfind("%PDF-", 0), 0u);
}
