// The anatomy jigsaw, reachable from the trainee's home and free practice. A finished game is
// stored for the logged-in user (jigsaw_results) and the home's best results are read again.
#include <imgui.h>

#include "assess/jigsaw_results.h"
#include "ui/jigsaw_screen.h"
#include "ui/screens/screens.h"
#include "ui/screens/widgets.h"

namespace app {

void DrawJigsaw(AppState& app, Router& go) {
  if (!app.jigsaw) app.jigsaw = std::make_unique<JigsawScreen>();
  app.jigsaw->Draw(static_cast<double>(app.NowMs()) * 1e-3);
  if (auto done = app.jigsaw->TakeFinished(); done && app.jigsaw->game()) {
    if (!go.actor || !app.store) {
      app.jigsaw->stored_note = "Not stored: no one is logged in.";
    } else {
      const assess::JigsawResult r = assess::MakeJigsawResult(*app.jigsaw->game(), done->anatomy, done->elapsed_s, app.NowMs());
      if (auto s = app.store->AddJigsawResult(*go.actor, r); !s) {
        app.Dialog("The jigsaw result was not stored", s.error().message);
      } else {
        app.jigsaw->stored_note = "Stored in your record.";
        if (go.actor->role == assess::Role::Trainee) app.RefreshHome(*go.actor);
      }
    }
  }
  if (std::string why = app.jigsaw->error(); !why.empty()) {
    app.Dialog("The jigsaw could not open", why);
    app.jigsaw.reset();
    go.Pop();
    return;
  }
  ImGui::SetNextWindowPos(ImVec2(ImGui::GetMainViewport()->Size.x - 120, 4));
  ImGui::Begin("jigsaw-back", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize);
  if (ui::Button("Back##jigsaw")) {
    app.jigsaw.reset();
    go.Pop();
  }
  ImGui::End();
}

}  // namespace app
