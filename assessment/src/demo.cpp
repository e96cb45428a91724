// Demo cohorts over the shipped curricula (assess/demo.h).
//
// Model of a trainee: an exercise's score on the k-th attempt follows the exponential learning
// curve of simulator training, s_k = c - (c - s_0) exp(-k / tau) + noise (the shape reported for
// endovascular simulators, e.g. Van Herzeele et al., J Vasc Surg 2007, and Aggarwal et al., Ann
// Surg 2006: steep early gains, then a plateau near the trainee's ceiling). The first score s_0
// sits near the mean of the exercise's novice runs and the ceiling c near its expert run's score
// (both moved by the trainee's ability and the stage's place in the track); a plateauing
// trainee's ceiling sits below the pass mark from some stage on, so they repeat it. Metrics
// worsen from the expert's (DemoExercise::scale) as the score falls. Which exercise is next is
// the progression function's answer over the trainee's attempts so far (ComputeProgress). The
// stages build on each other: each exercise of the track the trainee has already passed shortens
// the next one's learning (tau / (1 + m / 2) after m passed; a demo assumption, not a measured
// figure), so a cohort's year reaches the later stages.
#include "assess/demo.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "assess/progression.h"
#include "sim/rng.h"

namespace assess {

namespace {

const char* const kFirst[] = {"alex", "sam", "priya", "jonas", "mei", "omar", "lucia", "ken", "nadia", "tomas",
                              "aisha", "felix", "ines", "raj", "sofia", "liam", "yuki", "hana", "diego", "emma",
                              "noah", "zara", "ivan", "leila", "marco", "chloe", "ahmed", "julia", "kofi", "elena"};
const char* const kLast[] = {"okafor", "schmidt", "nakamura", "rossi", "haddad", "novak", "silva", "chen",
                             "moreau", "kowalski", "patel", "jensen", "garcia", "ibrahim", "larsen", "tanaka",
                             "costa", "weber", "dubois", "khan", "berg", "mendes", "fischer", "sato"};

// a track of a curriculum, as a cohort follows it
struct Track {
  std::string curriculum, id, short_name;
  std::vector<std::string> exercises;  // in stage order
};

std::vector<Track> Tracks(const std::vector<CurriculumRules>& curricula) {
  std::vector<Track> out;
  for (const CurriculumRules& c : curricula)
    for (const StageRule& st : c.stages) {
      if (out.empty() || out.back().curriculum != c.id || out.back().id != st.track_id) {
        Track t{c.id, st.track_id, st.track_id, {}};
        // "pci" -> "PCI", "neuro" -> "Neuro": the cohorts' names
        for (char& ch : t.short_name) ch = static_cast<char>(t.short_name.size() <= 3 ? std::toupper(ch) : ch);
        if (!t.short_name.empty()) t.short_name[0] = static_cast<char>(std::toupper(t.short_name[0]));
        out.push_back(t);
      }
      out.back().exercises.insert(out.back().exercises.end(), st.exercises.begin(), st.exercises.end());
    }
  return out;
}

// a stage the trainee's passes have opened but for an instructor's sign-off: the `after` stages to sign
std::vector<std::pair<std::string, std::string>> SignOffsWanted(const Progress& p, const std::vector<CurriculumRules>& curricula,
                                                                const std::vector<SignOff>& given) {
  std::vector<std::pair<std::string, std::string>> out;  // (curriculum, stage id)
  for (const TrackProgress& tp : p.tracks)
    for (const StageProgress& sp : tp.stages) {
      if (!sp.waiting_sign_off) continue;
      for (const CurriculumRules& c : curricula)
        for (const StageRule& st : c.stages)
          if (c.id == tp.curriculum && st.stage_id == sp.stage_id)
            for (const std::string& a : st.after) {
              bool had = false;
              for (const SignOff& g : given) had = had || (g.curriculum == c.id && g.stage_id == a);
              for (const auto& w : out) had = had || (w.first == c.id && w.second == a);
              if (!had) out.emplace_back(c.id, a);
            }
    }
  return out;
}

// the exercise the trainee is on: the track's current one, else (every open stage passed) the
// open exercise furthest from proficient, so they keep practising toward the benchmark
std::string Next(const Progress& p, const Track& t) {
  for (const TrackProgress& tp : p.tracks) {
    if (tp.curriculum != t.curriculum || tp.track_id != t.id) continue;
    if (!tp.current.empty()) return tp.current;
    const ExerciseProgress* pick = nullptr;
    for (const StageProgress& s : tp.stages)
      for (const ExerciseProgress& e : s.exercises)
        if (e.state != ProgressState::Locked && (!pick || (pick->proficient && !e.proficient))) pick = &e;
    if (pick) return pick->exercise_id;
  }
  return t.exercises.empty() ? "" : t.exercises.front();
}

// a stage's sign-off the demo's instructor gives, once the attempts are stored
struct PendingSignOff {
  std::string trainee, instructor, curriculum, stage;
  int64_t attempt_start_ms = 0, at_ms = 0;
};

// the exercises and curricula registered, every exercise a curriculum names given
Status AddContent(Store& store, const Actor& admin, const DemoOptions& o, const std::vector<Track>& tracks,
                  std::map<std::string, const DemoExercise*>& by_id, std::vector<ExerciseDesc>& descs) {
  for (const DemoExercise& e : o.exercises) {
    by_id[e.desc.exercise_id] = &e;
    descs.push_back(e.desc);
    if (auto r = store.AddExercise(admin, e.desc); !r) return r.error();
  }
  for (const Track& t : tracks)
    for (const std::string& id : t.exercises)
      if (!by_id.count(id))
        return sim::MakeError(sim::ErrorCode::InvalidArgument, "demo database: the curriculum " + t.curriculum +
                                                                   " names exercise '" + id + "', which was not given");
  for (const CurriculumRules& c : o.curricula)
    if (auto st = store.RegisterCurriculum(admin, c); !st) return st;
  return sim::Ok{};
}

// the cohorts, each with its track and its instructor
struct Cohorts {
  std::vector<std::string> names, instructor;
  std::vector<const Track*> track;
};

Status AddCohorts(Store& store, const Actor& admin, const std::vector<Track>& tracks, int cohorts,
                  const std::string& instructor_pw, Cohorts& out) {
  std::map<const Track*, int> per_track;
  for (int c = 0; c < cohorts; ++c) {
    // two cohorts of the first track (PCI) for each of the others, as fellowship numbers run
    const Track* t = &tracks[tracks.size() == 1 || c % 3 != 2 ? 0 : 1 + (c / 3) % (tracks.size() - 1)];
    const int n = per_track[t]++;
    const std::string name = t->short_name + " 2026 " + static_cast<char>('A' + n % 26) + (n >= 26 ? std::to_string(n / 26) : "");
    out.names.push_back(name);
    out.track.push_back(t);
    if (auto r = store.AddCohort(admin, name); !r) return r.error();
    const std::string instructor = std::string("dr.") + kLast[(c * 7 + 3) % 24];
    const std::string iname = instructor + (c >= 24 ? std::to_string(c) : "");
    if (auto r = store.AddUser(admin, iname, Role::Instructor, instructor_pw); !r) return r.error();
    if (auto st = store.AddToCohort(admin, name, iname); !st) return st;
    out.instructor.push_back(iname);
  }
  return sim::Ok{};
}

// a trainee as the learning curve above draws them
struct Learner {
  double ability = 0;  // z-score
  double tau = 0;      // attempts per e-fold of learning
  bool plateaus = false;
  int plateau_at = 1;
};

// the n-th try of exercise e (the trainee's k-th attempt), on a day after day_ms (advanced): its
// score from the learning curve, metrics worse than the expert's as the score falls, and a real
// run's result where the exercise has them (each run's replay record stored once, `stored`)
BulkAttempt DemoAttempt(const DemoOptions& o, const DemoExercise& e, const Track& track, const Learner& l, int passed, int n,
                        int k, int t, const std::string& name, int64_t& day_ms, sim::Rng& rng, std::vector<bool>& stored) {
  const std::string& id = e.desc.exercise_id;
  const size_t place = std::find(track.exercises.begin(), track.exercises.end(), id) - track.exercises.begin();
  const double difficulty = track.exercises.size() > 1 ? double(place) / (track.exercises.size() - 1) : 0;
  const double pass = e.desc.pass_score;
  double novice = 38.0 - 18.0 * difficulty;
  if (e.runs.size() > 1) {
    novice = 0;
    for (size_t i = 1; i < e.runs.size(); ++i) novice += e.runs[i].score / (e.runs.size() - 1);
  }
  double ceiling = std::min(99.0, e.desc.expert_score - 6.0 * difficulty + 4.0 * l.ability);
  if (l.plateaus && static_cast<int>(place) + 1 >= l.plateau_at) ceiling = pass - rng.Uniform(2.0, 10.0);
  const double first = std::clamp(novice + 8.0 * l.ability, 5.0, std::max(5.0, ceiling));
  const double tau = l.tau / (1.0 + 0.5 * passed);  // the skills of the exercises passed before carry over
  double score = ceiling - (ceiling - first) * std::exp(-n / tau) + 4.5 * rng.Normal();
  score = std::clamp(score, 0.0, 100.0);

  // the day: every 1 to 4 days, at a time between 07:00 and 19:00
  day_ms += static_cast<int64_t>(1 + rng.NextU32() % 4) * 86400000;
  const int64_t start = day_ms + static_cast<int64_t>(rng.Uniform(7, 19) * 3600000.0);
  const double worse = std::max(0.0, (e.desc.expert_score - score) / 35.0);  // 0 at the expert's score
  const double spread = std::exp(0.12 * rng.Normal());
  const double expert_s = e.durations_s.empty() ? 300.0 : e.durations_s[0];

  BulkAttempt b;
  b.trainee = name;
  b.exercise_id = id;
  b.version = e.desc.version;
  b.start_ms = start;
  b.driver = AttemptDriver::Demo;
  AttemptResult& r = b.result;
  r.status = rng.Uniform() < 0.04 ? AttemptStatus::Aborted : AttemptStatus::Complete;
  const double frac = r.status == AttemptStatus::Aborted ? rng.Uniform(0.2, 0.7) : 1.0;
  r.end_ms = start + static_cast<int64_t>(expert_s * (1.0 + 0.9 * worse) * spread * frac * 1000.0);
  r.score = std::round(score * frac * 10) / 10;
  r.pass = r.status == AttemptStatus::Complete && r.score >= pass;
  for (const Metric& m : e.scale) {
    // a count (no unit) or a time, a volume, a force: worse by the same factor, rounded to the unit's step
    const double v = m.value * (1.0 + worse) * spread * frac;
    r.metrics.push_back({m.name, m.unit.empty() ? std::round(v) : std::round(v * 10) / 10, m.unit});
  }
  r.objectives = {{"the exercise's objectives (synthetic attempt)", score >= pass - 8, ""}};
  if (score < 35 && rng.Uniform() < 0.3) r.events.push_back({expert_s * 0.6, "Critical:perforation", "synthetic attempt"});
  r.record = "synthetic demo attempt (no replay): seed " + std::to_string(o.seed) + ", trainee " + std::to_string(t + 1) +
             ", attempt " + std::to_string(k + 1);
  if (!e.runs.empty() && r.status == AttemptStatus::Complete) {
    // a real run: the expert's once the curve is past the pass mark, else one of the novices'
    const size_t novices = e.runs.size() - 1;
    const size_t pick = score >= pass || novices == 0 ? 0 : 1 + rng.NextU32() % novices;
    const std::string note = r.record;
    r = e.runs[pick];
    r.end_ms = start + static_cast<int64_t>(e.durations_s[pick] * 1000.0);
    if (stored[pick]) r.record = note + "; the same run as an earlier attempt's record";
    stored[pick] = true;
  }
  return b;
}

// the attempt as the progression function reads it
AttemptRow RowOf(const BulkAttempt& b, int k) {
  AttemptRow row;
  row.id = k + 1;
  row.exercise_id = b.exercise_id;
  row.version = b.version;
  row.start_ms = b.start_ms;
  row.status = b.result.status;
  row.score = b.result.score;
  row.pass = b.result.pass;
  row.driver = AttemptDriver::Demo;
  row.metrics = b.result.metrics;
  for (const Event& ev : b.result.events) row.critical += ev.kind.rfind("Critical:", 0) == 0;
  return row;
}

// the sign-offs, by each instructor in person, from the stored attempt that made the passes
Status GiveSignOffs(Store& store, const Actor& admin, const std::vector<PendingSignOff>& pending, const std::string& instructor_pw) {
  std::map<std::string, Actor> instructors;
  std::map<std::string, std::vector<AttemptRow>> attempts_of;
  for (const PendingSignOff& p : pending) {
    auto who = instructors.find(p.instructor);
    if (who == instructors.end()) {
      auto a = store.Login(p.instructor, instructor_pw, p.at_ms);
      if (!a) return a.error();
      who = instructors.emplace(p.instructor, *a).first;
    }
    auto rows = attempts_of.find(p.trainee);
    if (rows == attempts_of.end()) {
      AttemptFilter f;
      f.trainee = p.trainee;
      auto list = store.ListAttempts(admin, f);
      if (!list) return list.error();
      rows = attempts_of.emplace(p.trainee, std::move(*list)).first;
    }
    int64_t attempt = 0;
    for (const AttemptRow& r : rows->second)
      if (r.start_ms == p.attempt_start_ms) attempt = r.id;
    if (attempt == 0)
      return sim::MakeError(sim::ErrorCode::NotFound, "demo database: the attempt of " + p.trainee + " a sign-off is given from is not stored");
    if (auto st = store.SignOffStage(who->second, attempt, p.curriculum, p.stage, p.at_ms); !st) return st;
  }
  return sim::Ok{};
}

}  // namespace

Status FillDemo(Store& store, const Actor& admin, const DemoOptions& o) {
  if (o.trainees < 1 || o.attempts < 0)
    return sim::MakeError(sim::ErrorCode::InvalidArgument, "demo database: needs at least 1 trainee and 0 or more attempts, got " +
                                                              std::to_string(o.trainees) + " and " + std::to_string(o.attempts));
  const std::vector<Track> tracks = Tracks(o.curricula);
  if (tracks.empty() || o.exercises.empty())
    return sim::MakeError(sim::ErrorCode::InvalidArgument,
                          "demo database: needs the shipped curricula and their exercises (irsim demo-db reads them)");
  std::map<std::string, const DemoExercise*> by_id;
  std::vector<ExerciseDesc> descs;
  if (auto st = AddContent(store, admin, o, tracks, by_id, descs); !st) return st;
  if (auto r = store.AddUser(admin, "director", Role::Director, o.password); !r) return r.error();
  // the instructors sign off the stages the curriculum asks them to (as themselves: the store takes
  // a sign-off only from an instructor who teaches the trainee); without a demo password
  // (--passwords gives one-time ones afterwards) they log in with a temporary one for it
  bool sign_offs = false;
  for (const CurriculumRules& c : o.curricula)
    for (const StageRule& st : c.stages) sign_offs = sign_offs || (st.sign_off && !st.after.empty());
  std::string instructor_pw = o.password;
  if (sign_offs && instructor_pw.empty()) {
    sim::Rng pw(o.seed, 0x516e0ff);  // a stream of its own: the cohorts' draws stay as they were
    instructor_pw = "demo-signoff-";
    for (int i = 0; i < 16; ++i) instructor_pw += static_cast<char>('a' + pw.NextU32() % 26);
  }
  std::vector<PendingSignOff> pending;

  sim::Rng rng(o.seed, 0x5eed);
  const int size = o.cohort_size > 0 ? o.cohort_size : o.trainees;
  Cohorts cohorts;
  if (auto st = AddCohorts(store, admin, tracks, (o.trainees + size - 1) / size, instructor_pw, cohorts); !st) return st;

  std::vector<std::vector<bool>> record_stored(o.exercises.size());
  for (size_t i = 0; i < o.exercises.size(); ++i) record_stored[i].assign(o.exercises[i].runs.size(), false);
  std::vector<BulkAttempt> batch;
  for (int t = 0; t < o.trainees; ++t) {
    const int c = t / size;
    const Track& track = *cohorts.track[c];
    const std::string name = std::string(kFirst[rng.NextU32() % 30]) + "." + kLast[rng.NextU32() % 24] + "." +
                             std::to_string(t + 1);
    if (auto r = store.AddUser(admin, name, Role::Trainee, o.password); !r) return r.error();
    if (auto st = store.AddToCohort(admin, cohorts.names[c], name); !st) return st;

    Learner l;
    l.ability = rng.Normal();
    l.tau = rng.Uniform(3.0, 9.0) * (1.0 - 0.25 * l.ability);
    l.plateaus = rng.Uniform() < 0.2;
    l.plateau_at = 1 + static_cast<int>(rng.NextU32() % std::max<size_t>(1, track.exercises.size()));
    std::vector<AttemptRow> mine;  // what the progression function reads
    std::vector<SignOff> signed_off;  // and the sign-offs the cohort's instructor gave
    std::map<std::string, int> tries;
    int64_t day_ms = o.start_ms + static_cast<int64_t>(rng.Uniform(0, 14)) * 86400000;
    int64_t last_end_ms = 0;
    // passes that wait for a sign-off get it an hour after the attempt that made them (from that
    // attempt); true when one was given
    const auto sign = [&](const Progress& progress) {
      const auto wanted = SignOffsWanted(progress, o.curricula, signed_off);
      if (wanted.empty() || mine.empty()) return false;
      for (const auto& [curriculum, stage] : wanted) {
        signed_off.push_back(SignOff{curriculum, stage, "", cohorts.instructor[c], last_end_ms + 3600000, 0});
        pending.push_back({name, cohorts.instructor[c], curriculum, stage, mine.back().start_ms, last_end_ms + 3600000});
      }
      return true;
    };
    for (int k = 0; k < o.attempts; ++k) {
      Progress progress = ComputeProgress(o.curricula, mine, signed_off, descs);
      if (sign(progress)) progress = ComputeProgress(o.curricula, mine, signed_off, descs);
      const std::string id = Next(progress, track);
      const DemoExercise& e = *by_id[id];
      const size_t which = static_cast<size_t>(&e - o.exercises.data());
      int passed = 0;  // the track's exercises passed so far
      for (const TrackProgress& tp : progress.tracks)
        if (tp.curriculum == track.curriculum && tp.track_id == track.id)
          for (const StageProgress& sp : tp.stages)
            for (const ExerciseProgress& ep : sp.exercises) passed += ep.passed;
      BulkAttempt b = DemoAttempt(o, e, track, l, passed, tries[id]++, k, t, name, day_ms, rng, record_stored[which]);
      last_end_ms = b.result.end_ms;
      mine.push_back(RowOf(b, k));
      batch.push_back(std::move(b));
    }
    (void)sign(ComputeProgress(o.curricula, mine, signed_off, descs));  // the last attempt's passes too
    if (batch.size() >= 5000) {
      if (auto st = store.BulkAddAttempts(admin, batch); !st) return st;
      batch.clear();
    }
  }
  if (!batch.empty())
    if (auto st = store.BulkAddAttempts(admin, batch); !st) return st;
  return GiveSignOffs(store, admin, pending, instructor_pw);
}

}  // namespace assess
