// The anatomy atlas, reachable from the home, the login screen and free practice.
#include <imgui.h>

#include "ui/atlas_screen.h"
#include "ui/screens/screens.h"
#include "ui/screens/widgets.h"

namespace app {

void DrawAtlas(AppState& app, Router& go) {
  if (!app.atlas) {
    app.atlas = std::make_unique<AtlasScreen>();
    if (!app.atlas->Select("pci_standard")) app.Dialog("The atlas could not open the anatomy", app.atlas->status());
  }
  app.atlas->Draw();
  ImGui::SetNextWindowPos(ImVec2(ImGui::GetMainViewport()->Size.x - 120, 4));
  ImGui::Begin("atlas-back", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize);
  if (ui::Button("Back##atlas")) {
    app.atlas.reset();
    go.Pop();
  }
  ImGui::End();
}

}  // namespace app
