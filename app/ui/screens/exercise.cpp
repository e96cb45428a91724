// The exercise in the window. Until the exercise screen (exercise_screen.h, ExerciseSession)
// lands, Start opens the procedure screen on the exercise's anatomy as ungraded practice, and
// says so on screen: nothing is stored and no debrief follows.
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
  if (!app.exercise) app.exercise = std::make_unique<ExerciseView>(card->entry->exercise, app.options.realtime, app.options.frame_s);
  if (!app.exercise->practice.Draw()) {
    app.Dialog("The exercise's anatomy could not open", app.exercise->practice.problem());
    app.exercise.reset();
    go.Pop();
    return;
  }
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(ImVec2(vp->Size.x * 0.5f, vp->Size.y - 8), 0, ImVec2(0.5f, 1));
  ImGui::Begin("exercise-note", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize);
  ui::ColoredText(ui::kAmber, "Ungraded practice on the anatomy of %s: the graded exercise screen is not in this build yet.",
                  card->entry->exercise.title.c_str());
  ImGui::SameLine();
  if (ui::Button("Back to the briefing")) {
    app.exercise.reset();
    go.open_exercise.clear();
    go.Pop();
  }
  ImGui::End();
}

}  // namespace app
