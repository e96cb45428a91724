// Synthetic cohorts for demos and benchmarks (assess/demo.h).
//
// Model of a trainee: an exercise's score on the k-th attempt follows the power-law-like
// exponential learning curve of simulator training, s_k = c - (c - s_0) exp(-k / tau) + noise
// (the shape reported for endovascular simulators, e.g. Van Herzeele et al., J Vasc Surg 2007,
// and Aggarwal et al., Ann Surg 2006: steep early gains, then a plateau near the trainee's
// ceiling). The ceiling c and the first score s_0 follow the trainee's ability and the
// exercise's difficulty; a plateauing trainee's ceiling sits below the pass mark from some
// stage on, so they repeat it. Metrics (fluoroscopy time, contrast, peak tip force, wall
// contacts) worsen from the expert's values as the score falls. Progression: the curriculum's
// rule, `passes_to_advance` passes in a row at the pass mark.
#include "assess/demo.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "sim/rng.h"

namespace assess {

namespace {

struct DemoExercise {
  ExerciseDesc desc;
  const RealExercise* real = nullptr;  // attempts from its real runs
  double difficulty;      // 0 easy .. 1 hard
  double fluoro_s;        // expert fluoroscopy time
  double contrast_ml;     // expert contrast volume
  double tip_force_n;     // expert peak tip force
  double duration_s;      // expert procedure time
};

std::vector<DemoExercise> Exercises() {
  auto e = [](const char* id, const char* title, const char* cur, int stage, const char* stage_name, double pass,
              double expert, double diff, double fl, double co, double tf, double du) {
    ExerciseDesc d{id, 1, title, cur, stage, stage_name, pass, expert, 3, {}, {}};
    d.expert_metrics = {{"fluoro_time_s", fl, "s"}, {"contrast_mL", co, "mL"}, {"max_tip_force_N", tf, "N"}};
    return DemoExercise{d, nullptr, diff, fl, co, tf, du};
  };
  return {
      e("pci.radial_access", "Radial access and sheath", "PCI", 1, "Access", 70, 93, 0.1, 20, 0, 0.15, 240),
      e("pci.engage_lmca_jl4", "Engage the left main (JL4)", "PCI", 2, "Coronary engagement", 70, 91, 0.3, 95, 22, 0.35, 420),
      e("pci.engage_rca_jr4", "Engage the RCA (JR4)", "PCI", 2, "Coronary engagement", 70, 90, 0.4, 110, 25, 0.35, 450),
      e("pci.wire_lad", "Wire the LAD lesion", "PCI", 3, "Wiring", 72, 90, 0.55, 180, 35, 0.30, 600),
      e("pci.stent_lad", "Predilate and stent the LAD", "PCI", 4, "Balloon and stent", 75, 89, 0.7, 300, 70, 0.40, 1100),
      e("pci.bifurcation", "Provisional bifurcation stenting", "PCI", 5, "Complex lesions", 75, 87, 0.9, 480, 110, 0.45, 1700),
      e("neuro.arch_type1", "Select the left CCA, type I arch", "Neuro", 1, "Arch navigation", 70, 93, 0.2, 60, 15, 0.25, 360),
      e("neuro.arch_type3", "Select the left CCA, type III arch", "Neuro", 2, "Difficult arch", 70, 90, 0.5, 150, 28, 0.30, 600),
      e("neuro.m1_microcatheter", "Microcatheter to the M1", "Neuro", 3, "Intracranial navigation", 72, 89, 0.65, 240, 30, 0.12, 900),
      e("neuro.coil_aneurysm", "Coil a paraophthalmic aneurysm", "Neuro", 4, "Aneurysm", 75, 88, 0.8, 420, 60, 0.10, 1800),
      e("neuro.m1_thrombectomy", "M1 thrombectomy", "Neuro", 5, "Stroke", 75, 87, 0.85, 360, 70, 0.20, 1500),
  };
}

const char* const kFirst[] = {"alex", "sam", "priya", "jonas", "mei", "omar", "lucia", "ken", "nadia", "tomas",
                              "aisha", "felix", "ines", "raj", "sofia", "liam", "yuki", "hana", "diego", "emma",
                              "noah", "zara", "ivan", "leila", "marco", "chloe", "ahmed", "julia", "kofi", "elena"};
const char* const kLast[] = {"okafor", "schmidt", "nakamura", "rossi", "haddad", "novak", "silva", "chen",
                             "moreau", "kowalski", "patel", "jensen", "garcia", "ibrahim", "larsen", "tanaka",
                             "costa", "weber", "dubois", "khan", "berg", "mendes", "fischer", "sato"};

}  // namespace

std::vector<ExerciseDesc> DemoCurriculum() {
  std::vector<ExerciseDesc> out;
  for (const auto& e : Exercises()) out.push_back(e.desc);
  return out;
}

Status FillDemo(Store& store, const Actor& admin, const DemoOptions& o) {
  if (o.trainees < 1 || o.attempts < 0)
    return sim::MakeError(sim::ErrorCode::InvalidArgument, "demo database: needs at least 1 trainee and 0 or more attempts, got " +
                                                              std::to_string(o.trainees) + " and " + std::to_string(o.attempts));
  auto exercises = Exercises();
  for (const RealExercise& re : o.real) {
    if (re.runs.empty()) continue;
    for (auto& e : exercises)
      if (e.desc.exercise_id == re.replaces && !e.real) {
        const int stage = e.desc.stage;
        const std::string stage_name = e.desc.stage_name, curriculum = e.desc.curriculum;
        e.desc = re.desc;
        e.desc.curriculum = curriculum;  // its place in the demo curriculum
        e.desc.stage = stage;
        e.desc.stage_name = stage_name;
        e.real = &re;
      }
  }
  std::vector<std::vector<bool>> record_stored(o.real.size());
  for (size_t i = 0; i < o.real.size(); ++i) record_stored[i].assign(o.real[i].runs.size(), false);
  for (const auto& e : exercises)
    if (auto r = store.AddExercise(admin, e.desc); !r) return r.error();
  if (auto r = store.AddUser(admin, "director", Role::Director, ""); !r) return r.error();

  sim::Rng rng(o.seed, 0x5eed);
  const int size = o.cohort_size > 0 ? o.cohort_size : o.trainees;
  const int cohorts = (o.trainees + size - 1) / size;
  std::vector<std::string> cohort_names, cohort_track;
  for (int c = 0; c < cohorts; ++c) {
    // two PCI cohorts for each neuro one, as fellowship numbers run
    const bool neuro = c % 3 == 2;
    const int n = neuro ? c / 3 : c - c / 3;
    const std::string name = std::string(neuro ? "Neuro" : "PCI") + " 2026 " + static_cast<char>('A' + n % 26) +
                             (n >= 26 ? std::to_string(n / 26) : "");
    cohort_names.push_back(name);
    cohort_track.push_back(neuro ? "Neuro" : "PCI");
    if (auto r = store.AddCohort(admin, name); !r) return r.error();
    const std::string instructor = std::string("dr.") + kLast[(c * 7 + 3) % 24];
    const std::string iname = instructor + (c >= 24 ? std::to_string(c) : "");
    if (auto r = store.AddUser(admin, iname, Role::Instructor, ""); !r) return r.error();
    if (auto st = store.AddToCohort(admin, name, iname); !st) return st;
  }

  std::vector<BulkAttempt> batch;
  for (int t = 0; t < o.trainees; ++t) {
    const int c = t / size;
    const std::string name = std::string(kFirst[rng.NextU32() % 30]) + "." + kLast[rng.NextU32() % 24] + "." +
                             std::to_string(t + 1);
    if (auto r = store.AddUser(admin, name, Role::Trainee, ""); !r) return r.error();
    if (auto st = store.AddToCohort(admin, cohort_names[c], name); !st) return st;

    // the trainee
    const double ability = rng.Normal();                       // z-score
    const double tau = rng.Uniform(3.0, 9.0) * (1.0 - 0.25 * ability);  // attempts per e-fold of learning
    const bool plateaus = rng.Uniform() < 0.2;
    const int plateau_stage = 2 + static_cast<int>(rng.NextU32() % 3);
    std::vector<const DemoExercise*> track;
    for (const auto& e : exercises)
      if (e.desc.curriculum == cohort_track[c]) track.push_back(&e);

    size_t current = 0;
    int streak = 0, tries = 0;
    int64_t day_ms = o.start_ms + static_cast<int64_t>(rng.Uniform(0, 14)) * 86400000;
    for (int k = 0; k < o.attempts; ++k) {
      const DemoExercise& e = *track[current];
      const double pass = e.desc.pass_score;
      double ceiling = std::min(99.0, e.desc.expert_score - 6.0 * e.difficulty + 4.0 * ability);
      if (plateaus && e.desc.stage >= plateau_stage) ceiling = pass - rng.Uniform(2.0, 10.0);
      const double first = std::clamp(38.0 + 8.0 * ability - 18.0 * e.difficulty, 5.0, ceiling);
      double score = ceiling - (ceiling - first) * std::exp(-tries / tau) + 4.5 * rng.Normal();
      score = std::clamp(score, 0.0, 100.0);
      ++tries;

      // the day: every 1 to 4 days, at a time between 07:00 and 19:00
      day_ms += static_cast<int64_t>(1 + rng.NextU32() % 4) * 86400000;
      const int64_t start = day_ms + static_cast<int64_t>(rng.Uniform(7, 19) * 3600000.0);
      const double worse = (100.0 - score) / 35.0;  // 0 at a perfect score
      const double spread = std::exp(0.15 * rng.Normal());
      const double duration = e.duration_s * (1.0 + 0.9 * worse) * spread;

      BulkAttempt b;
      b.trainee = name;
      b.exercise_id = e.desc.exercise_id;
      b.version = e.desc.version;  // a real exercise's own version (the shipped files are past 1)
      b.start_ms = start;
      AttemptResult& r = b.result;
      const double u = rng.Uniform();
      r.status = u < 0.04 ? AttemptStatus::Aborted : AttemptStatus::Complete;
      const double frac = r.status == AttemptStatus::Aborted ? rng.Uniform(0.2, 0.7) : 1.0;
      r.end_ms = start + static_cast<int64_t>(duration * frac * 1000.0);
      r.score = r.status == AttemptStatus::Aborted ? std::round(score * frac * 10) / 10 : std::round(score * 10) / 10;
      r.pass = r.status == AttemptStatus::Complete && r.score >= pass;
      r.metrics = {
          {"fluoro_time_s", std::round(e.fluoro_s * (1.0 + worse) * spread * frac), "s"},
          {"contrast_mL", std::round(e.contrast_ml * (1.0 + 0.8 * worse) * spread * frac), "mL"},
          {"max_tip_force_N", std::round(e.tip_force_n * (1.0 + 0.9 * worse) * std::exp(0.2 * rng.Normal()) * 100) / 100, "N"},
          {"wall_contacts", std::round(std::max(0.0, 3.0 + 14.0 * worse * spread + 2.0 * rng.Normal())), ""},
      };
      r.objectives = {{"reach the target", score >= pass - 8, ""},
                      {"stay within the contrast limit", worse < 1.4, ""}};
      if (score < 35 && rng.Uniform() < 0.3) r.events.push_back({duration * 0.6, "Rupture", "vessel wall"});
      r.record = "synthetic demo attempt (no replay): seed " + std::to_string(o.seed) + ", trainee " +
                 std::to_string(t + 1) + ", attempt " + std::to_string(k + 1);
      if (e.real && r.status == AttemptStatus::Complete) {
        // a real run: the expert's once the curve is past the pass mark, else one of the novices'
        const RealExercise& re = *e.real;
        const size_t novices = re.runs.size() - 1;
        const size_t pick = score >= pass || novices == 0 ? 0 : 1 + rng.NextU32() % novices;
        const std::string note = r.record;
        r = re.runs[pick];
        r.end_ms = start + static_cast<int64_t>(re.durations_s[pick] * 1000.0);
        const size_t which = static_cast<size_t>(&re - o.real.data());
        // each run's replay record is stored once (a demo of thousands of attempts stays small)
        if (record_stored[which][pick]) r.record = note + "; the same run as an earlier attempt's record";
        record_stored[which][pick] = true;
      }
      batch.push_back(std::move(b));

      // progression: passes in a row
      if (r.status == AttemptStatus::Complete) streak = r.pass ? streak + 1 : 0;
      if (streak >= e.desc.passes_to_advance && current + 1 < track.size()) {
        ++current;
        streak = 0;
        tries = 0;
      }
    }
    if (batch.size() >= 5000) {
      if (auto st = store.BulkAddAttempts(admin, batch); !st) return st;
      batch.clear();
    }
  }
  if (!batch.empty())
    if (auto st = store.BulkAddAttempts(admin, batch); !st) return st;
  return sim::Ok{};
}

}  // namespace assess
