#include "session/shipped.h"

namespace app {

assess::CurriculumRules CurriculumRulesOf(const curricula::Curriculum& c, const std::vector<ExerciseEntry>& exercises) {
  assess::CurriculumRules r{c.id, c.title, {}};
  for (const curricula::Track& t : c.tracks)
    for (size_t k = 0; k < t.stages.size(); ++k) {
      const curricula::Stage& s = t.stages[k];
      assess::StageRule st;
      st.track_id = t.id;
      st.track_title = t.title;
      st.stage_id = s.id;
      st.title = s.title;
      st.seq = static_cast<int>(k);
      st.exercises = s.exercises;
      for (const std::string& id : s.exercises) {
        std::string title;
        for (const ExerciseEntry& e : exercises)
          if (e.exercise.id == id) title = e.exercise.title;
        st.exercise_titles.push_back(title);
      }
      st.after = s.unlock.after;
      st.passes_in_a_row = s.unlock.passes_in_a_row;
      st.min_score = s.unlock.min_score;
      st.sign_off = s.unlock.sign_off;
      r.stages.push_back(std::move(st));
    }
  return r;
}

Registered RegisterShipped(assess::Store& store, const assess::Actor& actor) {
  Registered out;
  auto all = LoadExercises();
  if (!all) {
    out.problems.push_back(all.error().message);
    return out;
  }
  std::vector<std::string> ids;
  for (const ExerciseEntry& e : all.value()) {
    ids.push_back(e.exercise.id);
    if (auto r = store.AddExercise(actor, StoreExerciseDesc(e.exercise)); r) ++out.exercises;
    else out.problems.push_back(r.error().message);
  }
  for (const std::string& path : curricula::CurriculumFiles(CurriculaDir())) {
    auto c = curricula::LoadCurriculum(path, ids);
    if (!c) {
      out.problems.push_back(c.error().message);
      continue;
    }
    if (auto st = store.RegisterCurriculum(actor, CurriculumRulesOf(c.value(), all.value())); st) ++out.curricula;
    else out.problems.push_back(path + ": " + st.error().message);
  }
  return out;
}

}  // namespace app
