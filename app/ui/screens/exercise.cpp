// The exercise in the window: the exercise screen (exercise_screen.h) opened on the briefing's
// exercise as the logged-in trainee's attempt; when it ends, the debrief (Finished, with what the
// attempt did to progression), back to the briefing (Aborted), or a dialog with the reason (Failed).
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
    app.exercise->before = app.progress;
    ExerciseScreenOptions o;
    o.realtime = app.options.realtime;
    o.frame_s = app.options.frame_s;
    o.fifo = app.options.realtime;
    // without a logged-in user (a snapshot of the screen) the attempt is not stored
    app.exercise->screen.Open(*card->entry, go.actor && app.store ? &*app.store : nullptr, go.actor.value_or(assess::Actor{}), o);
  }
  const ExerciseOutcome out = app.exercise->screen.Draw();
  app.exercise->state = out.state;
  switch (out.state) {
    case ExerciseOutcome::State::Opening:
    case ExerciseOutcome::State::Running: return;
    case ExerciseOutcome::State::Finished: {
      const std::string id = go.top().exercise;
      std::string change;
      if (go.actor && go.actor->role == assess::Role::Trainee) {
        const std::optional<assess::Progress> before = app.exercise->before;
        app.exercise.reset();
        if (app.RefreshHome(*go.actor) && before && app.progress) change = assess::ProgressChange(*before, *app.progress, id);
      }
      app.exercise.reset();
      go.open_exercise.clear();
      go.Pop();  // the debrief goes on the briefing: Retry and Back to home lead on from there
      if (out.attempt > 0) GoDebrief(app, go, out.attempt, change);
      return;
    }
    case ExerciseOutcome::State::Aborted:
      app.Dialog("Attempt " + std::to_string(out.attempt) + " aborted",
                 (out.message.empty() ? std::string("ended by you") : out.message) +
                     ". It is stored as aborted with its record so far and does not count toward progression.");
      break;
    case ExerciseOutcome::State::Failed:
      app.Dialog("The exercise could not run", out.message);
      break;
  }
  app.exercise.reset();
  go.open_exercise.clear();
  if (go.actor && go.actor->role == assess::Role::Trainee) app.RefreshHome(*go.actor);
  go.Pop();
}

}  // namespace app
