// Progression (assess/progression.h): the stage rules a curriculum registered, over a trainee's
// attempts. Read the definitions at the top of the header; this file is their only code.
#include "assess/progression.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <nlohmann/json.hpp>

namespace assess {

const char* ProgressStateName(ProgressState s) {
  switch (s) {
    case ProgressState::Locked: return "locked";
    case ProgressState::Open: return "open";
    case ProgressState::Passed: return "passed";
    case ProgressState::Proficient: return "proficient";
  }
  return "locked";
}

namespace {

std::string Times(int n) {
  if (n == 1) return "once";
  if (n == 2) return "twice";
  return std::to_string(n) + " times";
}

std::string Score(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", s);
  return b;
}

// one exercise's complete attempts, oldest first: (score, pass)
struct History {
  std::vector<std::pair<double, bool>> complete;
  int attempts = 0;
  int64_t last_id = 0;
};

// the longest and the current run of passes at min_score or more
void Streaks(const History& h, double min_score, int* current, int* best) {
  int run = 0, top = 0;
  for (const auto& [score, pass] : h.complete) {
    run = pass && score >= min_score ? run + 1 : 0;
    top = std::max(top, run);
  }
  *current = run;
  *best = top;
}

// the rule's sentence: "pass Diagnostic coronary angiography twice in a row at 80 or more"
std::string RuleText(const StageRule& st, const std::map<std::string, const StageRule*>& by_id) {
  if (st.after.empty()) return "open from the start";
  std::string names;
  bool several = false;
  for (size_t i = 0; i < st.after.size(); ++i) {
    auto it = by_id.find(st.after[i]);
    const StageRule* a = it == by_id.end() ? nullptr : it->second;
    if (i) names += i + 1 == st.after.size() ? " and " : ", ";
    names += a ? a->title : st.after[i];
    several = several || (a && a->exercises.size() > 1);
  }
  return std::string("pass ") + (several ? "every exercise of " : "") + names + " " + Times(st.passes_in_a_row) +
         " in a row at " + Score(st.min_score) + " or more" + (st.sign_off ? ", then an instructor's sign-off" : "");
}

}  // namespace

Progress ComputeProgress(const std::vector<CurriculumRules>& curricula, const std::vector<AttemptRow>& attempts_in,
                         const std::vector<SignOff>& sign_offs) {
  // the attempts in the order they were made
  std::vector<const AttemptRow*> attempts;
  for (const AttemptRow& a : attempts_in) attempts.push_back(&a);
  std::stable_sort(attempts.begin(), attempts.end(), [](const AttemptRow* a, const AttemptRow* b) {
    return a->start_ms != b->start_ms ? a->start_ms < b->start_ms : a->id < b->id;
  });
  std::map<std::string, History> hist;
  for (const AttemptRow* a : attempts) {
    History& h = hist[a->exercise_id];
    ++h.attempts;
    h.last_id = a->id;
    if (a->status == AttemptStatus::Complete) h.complete.emplace_back(a->score, a->pass);
  }
  Progress p;
  if (!attempts.empty()) p.trainee = attempts.front()->trainee;
  std::map<std::string, int> placed;

  for (const CurriculumRules& c : curricula) {
    std::map<std::string, const StageRule*> by_id;
    for (const StageRule& st : c.stages) by_id[st.stage_id] = &st;
    for (const StageRule& st : c.stages)
      for (const std::string& e : st.exercises) placed[e] = 1;
    // the rule each stage is judged by for the stages after it: the strictest of theirs
    std::map<std::string, std::pair<int, double>> judged;
    for (const StageRule& st : c.stages)
      for (const std::string& a : st.after) {
        auto& r = judged[a];
        r.first = std::max(r.first, st.passes_in_a_row);
        r.second = std::max(r.second, st.min_score);
      }
    auto signed_off = [&](const std::string& stage) -> const SignOff* {
      for (const SignOff& so : sign_offs)
        if (so.curriculum == c.id && so.stage_id == stage) return &so;
      return nullptr;
    };
    std::map<std::string, bool> asked;  // stages a sign-off rule waits for
    for (const StageRule& st : c.stages)
      if (st.sign_off)
        for (const std::string& a : st.after) asked[a] = true;
    // stages whose completion another stage waits for, per rule: the passes met?
    auto met_for = [&](const StageRule& next) {
      for (const std::string& a : next.after) {
        auto it = by_id.find(a);
        if (it == by_id.end()) return false;
        for (const std::string& e : it->second->exercises) {
          int cur = 0, best = 0;
          Streaks(hist[e], next.min_score, &cur, &best);
          if (best < next.passes_in_a_row) return false;
        }
      }
      return true;
    };

    TrackProgress* track = nullptr;
    for (const StageRule& st : c.stages) {
      if (!track || track->track_id != st.track_id) {
        p.tracks.push_back(TrackProgress{c.id, st.track_id, st.track_title, {}, 0, false, ""});
        track = &p.tracks.back();
      }
      StageProgress sp;
      sp.stage_id = st.stage_id;
      sp.title = st.title;
      for (const std::string& a : st.after) sp.after.push_back(by_id.count(a) ? by_id[a]->title : a);
      sp.passes_in_a_row = st.passes_in_a_row;
      sp.min_score = st.min_score;
      sp.rule = RuleText(st, by_id);
      const bool passes = st.after.empty() || met_for(st);
      bool signs = true;
      for (const std::string& a : st.after) signs = signs && (!st.sign_off || signed_off(a));
      const bool open = passes && signs;
      sp.needs_sign_off = st.sign_off && !st.after.empty();
      sp.waiting_sign_off = passes && !signs;
      sp.sign_off_asked = asked.count(st.stage_id) > 0;
      if (const SignOff* so = signed_off(st.stage_id)) sp.signed_off_by = so->instructor, sp.signed_off_ms = so->at_ms;
      // judged by the strictest rule of the stages after it, else by its own
      sp.streak_needed = st.passes_in_a_row;
      sp.streak_score = st.min_score;
      if (auto j = judged.find(st.stage_id); j != judged.end()) {
        sp.streak_needed = j->second.first;
        sp.streak_score = j->second.second;
      }
      bool all_passed = !st.exercises.empty();
      for (size_t i = 0; i < st.exercises.size(); ++i) {
        ExerciseProgress ep;
        ep.exercise_id = st.exercises[i];
        ep.title = i < st.exercise_titles.size() && !st.exercise_titles[i].empty() ? st.exercise_titles[i] : ep.exercise_id;
        const History& h = hist[ep.exercise_id];
        ep.attempts = h.attempts;
        ep.complete = static_cast<int>(h.complete.size());
        ep.has_score = ep.complete > 0;
        ep.last_attempt = h.last_id;
        for (const auto& [score, pass] : h.complete) ep.best = std::max(ep.best, score);
        if (ep.has_score) ep.last = h.complete.back().first;
        Streaks(h, sp.streak_score, &ep.streak, &ep.best_streak);
        ep.passed = ep.best_streak >= sp.streak_needed;
        ep.state = !open ? ProgressState::Locked : ep.passed ? ProgressState::Passed : ProgressState::Open;
        all_passed = all_passed && ep.passed;
        sp.exercises.push_back(std::move(ep));
      }
      sp.state = !open ? ProgressState::Locked : all_passed ? ProgressState::Passed : ProgressState::Open;
      if (sp.state == ProgressState::Passed) ++track->stages_passed;
      if (open && track->current.empty())
        for (const ExerciseProgress& ep : sp.exercises)
          if (!ep.passed) {
            track->current = ep.exercise_id;
            break;
          }
      track->stages.push_back(std::move(sp));
    }
  }
  // proficient: every stage of the track passed
  for (TrackProgress& t : p.tracks) {
    t.proficient = !t.stages.empty() && t.stages_passed == static_cast<int>(t.stages.size());
    if (!t.proficient) continue;
    for (StageProgress& s : t.stages) {
      s.state = ProgressState::Proficient;
      for (ExerciseProgress& e : s.exercises) e.state = ProgressState::Proficient;
    }
  }
  for (const auto& [id, h] : hist)
    if (!placed.count(id)) p.unplaced_attempts += h.attempts;
  return p;
}

Result<Progress> ReadProgress(Store& store, const Actor& actor, const std::string& trainee) {
  auto rules = store.ReadCurricula(actor);
  if (!rules) return rules.error();
  AttemptFilter f;
  f.trainee = trainee;
  auto rows = store.ListAttempts(actor, f);
  if (!rows) return rows.error();
  auto signs = store.ListSignOffs(actor, trainee);
  if (!signs) return signs.error();
  Progress p = ComputeProgress(*rules, *rows, *signs);
  p.trainee = trainee;
  return p;
}

std::vector<CurriculumRules> RulesFromExercises(const std::vector<ExerciseDesc>& exercises) {
  std::map<std::string, std::map<int, std::vector<const ExerciseDesc*>>> by;
  std::vector<std::string> order;
  for (const ExerciseDesc& e : exercises) {
    if (!by.count(e.curriculum)) order.push_back(e.curriculum);
    auto& list = by[e.curriculum][e.stage];
    // one entry per exercise id (the newest version's title)
    auto it = std::find_if(list.begin(), list.end(), [&](const ExerciseDesc* d) { return d->exercise_id == e.exercise_id; });
    if (it == list.end()) list.push_back(&e);
    else if ((*it)->version < e.version) *it = &e;
  }
  std::vector<CurriculumRules> out;
  for (const std::string& name : order) {
    CurriculumRules c{name, name, {}};
    const StageRule* prev = nullptr;
    std::vector<const ExerciseDesc*> prev_ex;
    int seq = 0;
    for (const auto& [stage, list] : by[name]) {
      StageRule st;
      st.track_id = st.track_title = name;
      st.stage_id = name + ":" + std::to_string(stage);
      st.title = list.front()->stage_name;
      st.seq = seq++;
      for (const ExerciseDesc* e : list) {
        st.exercises.push_back(e->exercise_id);
        st.exercise_titles.push_back(e->title);
      }
      // the rule to pass the stage before (for the first stage: its own exercises')
      if (prev) st.after = {prev->stage_id};
      st.passes_in_a_row = 1;
      st.min_score = 0;
      for (const ExerciseDesc* e : prev ? prev_ex : list) {
        st.passes_in_a_row = std::max(st.passes_in_a_row, e->passes_to_advance);
        st.min_score = std::max(st.min_score, e->pass_score);
      }
      c.stages.push_back(st);
      prev = &c.stages.back();
      prev_ex = list;
    }
    out.push_back(std::move(c));
  }
  return out;
}

std::string ProgressChange(const Progress& before, const Progress& after, const std::string& exercise_id) {
  std::string opened, toward;
  for (size_t t = 0; t < after.tracks.size(); ++t) {
    const TrackProgress& ta = after.tracks[t];
    const TrackProgress* tb = t < before.tracks.size() ? &before.tracks[t] : nullptr;
    for (size_t s = 0; s < ta.stages.size(); ++s) {
      const StageProgress& sa = ta.stages[s];
      const bool was_locked = !tb || s >= tb->stages.size() || tb->stages[s].state == ProgressState::Locked;
      if (was_locked && sa.state != ProgressState::Locked)
        opened += (opened.empty() ? "" : "; ") + sa.title + " is now open";
      if (tb && s < tb->stages.size() && tb->stages[s].state != ProgressState::Proficient &&
          sa.state == ProgressState::Proficient && s + 1 == ta.stages.size())
        opened += (opened.empty() ? "" : "; ") + ta.title + " track: proficient";
    }
    // the streak of the exercise this attempt was, toward what it opens
    for (const StageProgress& sa : ta.stages)
      for (const ExerciseProgress& e : sa.exercises) {
        if (e.exercise_id != exercise_id) continue;
        std::string next;
        bool already = true;
        for (const StageProgress& n : ta.stages)
          if (std::find(n.after.begin(), n.after.end(), sa.title) != n.after.end()) {
            next += (next.empty() ? "" : " and ") + n.title;
            already = already && n.state != ProgressState::Locked;
          }
        char b[256];
        std::snprintf(b, sizeof b, "%d of %d passes in a row at %s or more", std::min(e.streak, sa.streak_needed),
                      sa.streak_needed, Score(sa.streak_score).c_str());
        toward = b;
        if (opened.empty() && !next.empty()) toward += already ? " (" + next + " already open)" : " toward " + next;
      }
  }
  if (!opened.empty()) return (toward.empty() ? "" : toward + ": ") + opened;
  if (!toward.empty()) return toward;
  return "no change to progression";
}

std::string ProgressJson(const Progress& p) {
  nlohmann::ordered_json j;
  j["trainee"] = p.trainee;
  j["tracks"] = nlohmann::ordered_json::array();
  for (const TrackProgress& t : p.tracks) {
    nlohmann::ordered_json jt;
    jt["curriculum"] = t.curriculum;
    jt["track"] = t.track_id;
    jt["title"] = t.title;
    jt["proficient"] = t.proficient;
    jt["stages_passed"] = t.stages_passed;
    jt["current"] = t.current;
    jt["stages"] = nlohmann::ordered_json::array();
    for (const StageProgress& s : t.stages) {
      nlohmann::ordered_json js;
      js["stage"] = s.stage_id;
      js["title"] = s.title;
      js["state"] = ProgressStateName(s.state);
      js["rule"] = s.rule;
      if (s.needs_sign_off) js["waiting_sign_off"] = s.waiting_sign_off;
      if (!s.signed_off_by.empty()) js["signed_off_by"] = s.signed_off_by;
      js["exercises"] = nlohmann::ordered_json::array();
      for (const ExerciseProgress& e : s.exercises) {
        nlohmann::ordered_json je;
        je["exercise"] = e.exercise_id;
        je["title"] = e.title;
        je["state"] = ProgressStateName(e.state);
        je["attempts"] = e.attempts;
        je["complete"] = e.complete;
        if (e.has_score) {
          je["best"] = e.best;
          je["last"] = e.last;
        }
        je["streak"] = e.streak;
        je["streak_needed"] = s.streak_needed;
        je["streak_score"] = s.streak_score;
        js["exercises"].push_back(je);
      }
      jt["stages"].push_back(js);
    }
    j["tracks"].push_back(jt);
  }
  j["unplaced_attempts"] = p.unplaced_attempts;
  return j.dump(2);
}

}  // namespace assess
