// The anatomy atlas, reachable from the home, the login screen and free practice.
#include <imgui.h>

#include "ui/atlas_screen.h"
#include "ui/screens/screens.h"
#include "ui/screens/widgets.h"

namespace app {

void DrawAtlas(AppState& app, Router& go) {
  if (!app.atlas) {
    app.atlas = std::make_unique<AtlasScreen>();
    app.atlas->Request("pci_standard");  // built off the UI thread; the screen shows its progress
  }
  app.atlas->Draw();
  if (std::string why = app.atlas->TakeError(); !why.empty()) app.Dialog("The atlas could not open the anatomy", why);
  ImGui::SetNextWindowPos(ImVec2(ImGui::GetMainViewport()->Size.x - 120, 4));
  ImGui::Begin("atlas-back", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize);
  if (ui::Button("Back##atlas")) {
    app.atlas.reset();
    go.Pop();
  }
  ImGui::End();
}

}  // namespace app
