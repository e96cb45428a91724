// Staff review figures (assess/review.h): pure functions over CohortData and AttemptRow.
#include "assess/review.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "assess/progression.h"

namespace assess {

namespace {

// the expert's value of `metric` for exercise `e`, or -1
double Expert(const ExerciseDesc& e, const char* metric) {
  for (const Metric& m : e.expert_metrics)
    if (m.name == metric && m.value > 0) return m.value;
  return -1;
}

int MetricIndex(const CohortData& d, const char* name) {
  const auto it = std::find(d.metric_names.begin(), d.metric_names.end(), name);
  return it == d.metric_names.end() ? -1 : static_cast<int>(it - d.metric_names.begin());
}

// the counts, scores and ratios of one trainee's attempts in the filter
void Tally(const CohortData& d, const std::vector<const CohortData::Attempt*>& list, int64_t now_ms, TraineeReviewRow& r) {
  const int fi = MetricIndex(d, "fluoro_time_s"), ci = MetricIndex(d, "contrast_mL");
  double fsum = 0, csum = 0;
  int fn = 0, cn = 0, passes = 0, fails_in_a_row = 0;
  for (const auto* a : list) {
    ++r.attempts;
    if (a->critical > 0 && a->start_ms >= now_ms - kCriticalWindowMs) r.critical = true;
    // a script's or a practice attempt is shown (counted apart), never taken for the trainee's form
    if (!a->counts()) {
      ++r.uncounted;
      continue;
    }
    if (a->status != AttemptStatus::Complete) continue;
    const ExerciseDesc& e = d.exercises[a->exercise];
    ++r.complete;
    r.last = a->score;
    r.best = r.has_score ? std::max(r.best, a->score) : a->score;
    r.has_score = true;
    passes += a->pass;
    fails_in_a_row = a->pass ? 0 : fails_in_a_row + 1;
    const double ef = Expert(e, "fluoro_time_s"), ec = Expert(e, "contrast_mL");
    if (fi >= 0 && ef > 0 && std::isfinite(a->metrics[fi])) fsum += a->metrics[fi] / ef, ++fn;
    if (ci >= 0 && ec > 0 && std::isfinite(a->metrics[ci])) csum += a->metrics[ci] / ec, ++cn;
  }
  r.pass_rate = r.complete ? static_cast<double>(passes) / r.complete : 0;
  r.fluoro_x = fn ? fsum / fn : std::nan("");
  r.contrast_x = cn ? csum / cn : std::nan("");
  r.struggling = fails_in_a_row >= kStrugglingFails;
}

// the stage a trainee is at, from the report's summary (the progression function's answer)
void Place(const CohortData& d, const TraineeProgress& p, TraineeReviewRow& r) {
  if (p.status == "Not started") {
    r.stage = 0;
    r.stage_title = "not started";
    return;
  }
  int stages = 0;
  for (const ExerciseDesc& e : d.exercises)
    if (e.curriculum == p.track) stages = std::max(stages, e.stage);
  if (p.status == "Proficient") {
    r.stage = stages + 1;
    r.stage_title = "proficient";
    return;
  }
  for (const ExerciseDesc& e : d.exercises)
    if (e.exercise_id == p.current) {
      r.stage = e.stage;
      r.stage_title = e.stage_name;
      return;
    }
  // every stage passed, the expert benchmark not yet reached: at the last stage still
  if (p.stages_total > 0 && p.stages_done >= p.stages_total) {
    r.stage = p.stages_total;
    r.stage_title = "passed, not yet proficient";
    return;
  }
  r.stage = p.stages_done + 1;
  r.stage_title = "stage " + std::to_string(r.stage);
}

}  // namespace

Result<std::vector<CohortData>> ReadReviewCohorts(Store& store, const Actor& actor, int64_t from_ms, int64_t to_ms,
                                                  const std::string& what) {
  if (auto st = store.MayReview(actor); !st) return st.error();
  auto cohorts = store.ListCohorts(actor);
  if (!cohorts) return cohorts.error();
  if (cohorts->empty())
    return sim::MakeError(sim::ErrorCode::NotFound,
                          actor.role == Role::Instructor
                              ? actor.name + " teaches no cohort yet: an admin or a program director adds you to one"
                              : std::string("there are no cohorts yet: an admin or a program director creates them"));
  std::vector<CohortData> out;
  for (const CohortInfo& c : *cohorts) {
    auto d = store.ReadCohort(actor, c.name, from_ms, to_ms, what, "view");
    if (!d) return d.error();
    out.push_back(std::move(*d));
  }
  return out;
}

CohortReview ReviewCohort(const CohortData& d, const std::string& exercise_id, int64_t now_ms) {
  CohortReview out;
  out.cohort = d.cohort;
  out.instructors = d.instructors;
  const CohortSummary summary = Summarize(d);
  std::vector<std::vector<const CohortData::Attempt*>> mine(d.trainees.size());
  std::vector<bool> tried(d.exercises.size(), false);
  for (const auto& a : d.attempts) {
    tried[a.exercise] = true;
    if (exercise_id.empty() || d.exercises[a.exercise].exercise_id == exercise_id) mine[a.trainee].push_back(&a);
  }
  for (size_t e = 0; e < d.exercises.size(); ++e)
    if (tried[e] && std::find(out.exercises.begin(), out.exercises.end(), d.exercises[e].exercise_id) == out.exercises.end())
      out.exercises.push_back(d.exercises[e].exercise_id);
  for (size_t t = 0; t < d.trainees.size(); ++t) {
    TraineeReviewRow r;
    r.name = d.trainees[t];
    Place(d, summary.trainees[t], r);
    Tally(d, mine[t], now_ms, r);
    if (exercise_id.empty()) {
      r.plateau = summary.trainees[t].status == "Plateau";
    } else {
      std::vector<double> scores;
      double pass_score = 0;
      for (const auto* a : mine[t])
        if (a->status == AttemptStatus::Complete && a->counts()) {
          scores.push_back(a->score);
          pass_score = d.exercises[a->exercise].pass_score;
        }
      r.plateau = OnPlateau(scores, pass_score);
    }
    out.rows.push_back(std::move(r));
  }
  return out;
}

std::vector<ExerciseCurve> TraineeCurves(const std::vector<AttemptRow>& attempts, const std::vector<ExerciseDesc>& exercises) {
  // the newest registered version of each exercise gives the title, pass mark and benchmarks
  std::map<std::string, const ExerciseDesc*> desc;
  std::vector<std::string> order;
  for (const ExerciseDesc& e : exercises) {
    auto& slot = desc[e.exercise_id];
    if (!slot) order.push_back(e.exercise_id);
    if (!slot || slot->version < e.version) slot = &e;
  }
  std::map<std::string, ExerciseCurve> by;
  for (const AttemptRow& a : attempts) {
    if (a.status != AttemptStatus::Complete || !a.counts()) continue;  // a learning curve is of counted attempts
    ExerciseCurve& c = by[a.exercise_id];
    if (c.exercise_id.empty()) {
      c.exercise_id = c.title = a.exercise_id;
      if (const ExerciseDesc* e = desc[a.exercise_id]) {
        c.title = e->title;
        c.pass_score = e->pass_score;
        c.expert_score = e->expert_score;
        c.expert_fluoro_s = Expert(*e, "fluoro_time_s");
        c.expert_contrast_mL = Expert(*e, "contrast_mL");
      }
    }
    c.attempt.push_back(a.id);
    c.score.push_back(a.score);
    c.fluoro_s.push_back(a.fluoro_s);
    c.contrast_mL.push_back(a.contrast_mL);
    const size_t n = c.score.size(), k = std::min<size_t>(n, kRunningMean);
    double m = 0;
    for (size_t i = n - k; i < n; ++i) m += c.score[i] / static_cast<double>(k);
    c.running_mean.push_back(m);
  }
  std::vector<ExerciseCurve> out;
  for (const std::string& id : order)
    if (by.count(id)) out.push_back(std::move(by[id]));
  for (auto& [id, c] : by)  // attempts at exercises the registry no longer lists
    if (!desc.count(id)) out.push_back(std::move(c));
  return out;
}

CohortOverview OverviewCohort(const CohortData& d) {
  CohortOverview o;
  o.cohort = d.cohort;
  o.instructors = d.instructors;
  o.trainees = static_cast<int>(d.trainees.size());
  o.attempts = static_cast<int>(d.attempts.size());
  // the cohort's curriculum: the one most of its attempts are in
  std::map<std::string, int> per;
  for (const auto& a : d.attempts) ++per[d.exercises[a.exercise].curriculum];
  for (const auto& [name, n] : per)
    if (o.curriculum.empty() || n > per[o.curriculum]) o.curriculum = name;
  int stages = 0;
  for (const ExerciseDesc& e : d.exercises)
    if (e.curriculum == o.curriculum) stages = std::max(stages, e.stage);
  o.stage_titles.assign(stages, "");
  for (const ExerciseDesc& e : d.exercises)
    if (e.curriculum == o.curriculum && e.stage >= 1 && o.stage_titles[e.stage - 1].empty()) o.stage_titles[e.stage - 1] = e.stage_name;
  o.stage_counts.assign(stages + 2, 0);
  o.stage_pass_rate.assign(stages, 0);
  o.stage_complete.assign(stages, 0);
  std::vector<int> passes(stages, 0);
  for (const auto& a : d.attempts) {
    const ExerciseDesc& e = d.exercises[a.exercise];
    if (a.status != AttemptStatus::Complete || e.curriculum != o.curriculum || e.stage < 1 || e.stage > stages) continue;
    ++o.stage_complete[e.stage - 1];
    passes[e.stage - 1] += a.pass;
  }
  for (int s = 0; s < stages; ++s) o.stage_pass_rate[s] = o.stage_complete[s] ? double(passes[s]) / o.stage_complete[s] : 0;

  // where each trainee is (the cohort table's answer) and, once proficient, after how many attempts:
  // the shortest prefix of their attempts the progression function calls proficient (proficiency
  // never goes back, so a bisection finds it)
  const CohortReview review = ReviewCohort(d, "", 0);
  const std::vector<CurriculumRules> rules = ReportRules(d);
  std::vector<double> to_proficiency;
  for (size_t t = 0; t < d.trainees.size(); ++t) {
    const int place = std::clamp(review.rows[t].stage, 0, stages + 1);
    ++o.stage_counts[place];
    if (review.rows[t].stage_title != "proficient") continue;
    ++o.proficient;
    const std::vector<AttemptRow> rows = TraineeAttemptRows(d, static_cast<int>(t));
    auto proficient_after = [&](size_t n) {
      const Progress p = ComputeProgress(rules, std::vector<AttemptRow>(rows.begin(), rows.begin() + n),
                                         t < d.sign_offs.size() ? d.sign_offs[t] : std::vector<SignOff>{}, d.exercises);
      return std::any_of(p.tracks.begin(), p.tracks.end(), [](const TrackProgress& tp) { return tp.proficient; });
    };
    size_t lo = 1, hi = rows.size();
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      if (proficient_after(mid)) hi = mid;
      else lo = mid + 1;
    }
    to_proficiency.push_back(static_cast<double>(lo));
  }
  if (!to_proficiency.empty()) {
    std::sort(to_proficiency.begin(), to_proficiency.end());
    const size_t n = to_proficiency.size();
    o.median_to_proficiency = n % 2 ? to_proficiency[n / 2] : 0.5 * (to_proficiency[n / 2 - 1] + to_proficiency[n / 2]);
  }
  o.curve = CohortLearningCurve(d, 30);
  return o;
}

}  // namespace assess
