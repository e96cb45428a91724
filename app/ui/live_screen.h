// The live screen (issue 14): one frame of the UI thread for a live run, between the backend's
// NewFrame and Present: the hands (keyboard and mouse through Dear ImGui's input state, the
// gamepad through GLFW) published to the loop, pause and help handled, the loop's newest frame
// drawn with LivePanel. `irsim ui --script/--insert/--haptic-port` runs it in a window, the tests
// in an OSMesa context with keys put into ImGui's input state. The fluoroscopy monitor joins it
// in part B (the monitor's image source is one function there).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "input/bindings.h"
#include "realtime/live_session.h"
#include "ui/live_panel.h"

namespace app {

class LiveScreen {
 public:
  explicit LiveScreen(rt::LiveSession& session);
  /// One UI frame (inside an ImGui frame).
  void Frame();
  bool paused() const { return paused_; }
  bool help() const { return help_; }
  /// The frame drawn last.
  const rt::LiveFrame& frame() { return session_.loop().frame(); }
  /// The render thread's World: the loop's newest snapshot restored (never the live World).
  const sim::World* shadow() const { return shadow_.get(); }
  /// Catalog devices that fit in `slot` with what is in now (the World's own nesting rule, tried
  /// on the shadow World); empty for a slot that is taken.
  const std::vector<std::string>& fits(int slot) const { return fits_[slot]; }

 private:
  void UpdateShadow(const rt::LiveFrame& f);
  void DrawCatalog(const rt::LiveFrame& f);

  rt::LiveSession& session_;
  LivePanel panel_;
  input::HandState hands_;
  bool help_ = false, paused_ = false, pad_start_ = false, pad_back_ = false;
  std::unique_ptr<sim::World> shadow_;
  std::string fit_key_ = "?";
  std::vector<std::string> fits_[sim::kMaxInstruments];
  int choice_[sim::kMaxInstruments] = {};
};

}  // namespace app
