// The exercise in the window: the exercise screen (exercise_screen.h) opened on the briefing's
// exercise for the logged-in actor, its attempt stored as it runs; finished, the debrief opens
// with what the attempt did to progression; aborted, back to the briefing; failed, a dialog.
#include <imgui.h>

#include "ui/screens/screens.h"
#include "ui/screens/views.h"
#include "ui/screens/widgets.h"

namespace app {

void DrawExercise(AppState& app, Router& go) {
  const ExerciseCard* card = app.Card(go.top().exercise);
  if (!card || !card->entry) {
    app.Dialog("The exercise cannot open", card ? card->problem : "no exercise file has the id " + go.top().exercise);
    go.Pop();
    return;
  }
  if (!app.exercise) {
    app.exercise = std::make_unique<ExerciseView>();
    if (app.store && go.actor)
      if (auto p = assess::ReadProgress(*app.store, *go.actor, go.actor->name)) app.exercise->before = std::move(*p);
    ExerciseScreenOptions o;
    o.realtime = app.options.realtime;
    o.frame_s = app.options.frame_s;
    o.driver = app.options.driver;
    if (app.use_tracker) o.tracker_port = app.options.tracker_port;
    app.exercise->screen.Open(*card->entry, app.store ? &*app.store : nullptr, go.actor.value_or(assess::Actor{}), o);
  }
  const ExerciseOutcome out = app.exercise->screen.Draw();
  if (out.state == ExerciseOutcome::State::Opening || out.state == ExerciseOutcome::State::Running) return;
  std::string change;
  if (out.state == ExerciseOutcome::State::Finished && app.exercise->before && app.store && go.actor)
    if (auto after = assess::ReadProgress(*app.store, *go.actor, go.actor->name))
      change = assess::ProgressChange(*app.exercise->before, *after, card->entry->exercise.id);
  app.exercise.reset();
  go.open_exercise.clear();
  go.Pop();  // back to the briefing (the debrief goes on top of it: Retry is the briefing's Start)
  if (out.state == ExerciseOutcome::State::Finished && out.attempt > 0) GoDebrief(app, go, out.attempt, change);
  else if (out.state == ExerciseOutcome::State::Failed) app.Dialog("The attempt could not go on", out.message);
}

}  // namespace app
