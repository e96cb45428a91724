// The live screen (issue 14): one frame of the UI thread for a live run, between the backend's
// NewFrame and Present: the hands (keyboard and mouse through Dear ImGui's input state, the
// gamepad through GLFW) published to the loop, pause and help handled, the loop's newest frame
// drawn with LivePanel. `irsim ui --script/--insert/--haptic-port` runs it in a window, the tests
// in an OSMesa context with keys put into ImGui's input state. The fluoroscopy monitor joins it
// in part B (the monitor's image source is one function there).
#pragma once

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

 private:
  rt::LiveSession& session_;
  LivePanel panel_;
  input::HandState hands_;
  bool help_ = false, paused_ = false, pad_start_ = false, pad_back_ = false;
};

}  // namespace app
