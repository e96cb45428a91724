// Drives the application offscreen as a user would (irsim ui-drive, ui-snapshot, the UI tests):
// the mouse moved onto a button found by its label and clicked, text typed into the focused
// field, keys held, frames drawn on a stepped clock (each frame advances the application's clock
// and the simulation by AppOptions::frame_s, so a loaded machine changes nothing but the wall
// time). Background work (the argon2id check, loading) is waited for before the next action:
// while it runs the clock does not advance.
#pragma once

#include <string>

#include "platform/backend.h"
#include "sim/status.h"
#include "ui/screens/app_state.h"

namespace app {

class UiDriver {
 public:
  UiDriver(Backend& backend, AppState& app, Router& go);
  /// One frame (input state as set), the clock advanced.
  void Frame(bool present = true);
  /// Frames until no background work runs (at most `max_s` of wall time: the bound catches a hang, a
  /// loaded machine's slow build is waited for), then two to settle.
  sim::Status Settle(double max_s = 300);
  sim::Status Click(const std::string& label);
  /// The exercise screen's "Hint (-N points)" button, whatever the next hint costs.
  sim::Status ClickHint();
  /// The left button pressed at (x0, y0), the mouse moved to (x1, y1) over `steps` frames, released.
  sim::Status Drag(float x0, float y0, float x1, float y1, int steps = 24);
  sim::Status Type(const std::string& text);
  /// Holds the key for `seconds` of the clock (one frame when 0). Names: A..Z, 0..9, Up, Down,
  /// Left, Right, Enter, Tab, Space, Escape, Backspace, Delete, Shift, Ctrl, F1..F12, and
  /// punctuation as itself ("[", "]", ...); a chord joins names with '+' ("Shift+Up": slow push).
  sim::Status Key(const std::string& name, double seconds);
  void Wait(double seconds);
  /// True when `text` is on screen (within a few frames); else false and `screen` holds what is.
  bool Expect(const std::string& text, std::string* screen);
  sim::Status Snapshot(const std::string& path);
  /// The screen's text in the last frame (ImGui's rendered text).
  const std::string& screen_text() const;

 private:
  Backend& backend_;
  AppState& app_;
  Router& go_;
  float mouse_x_ = -1, mouse_y_ = -1;
  bool mouse_down_ = false;
};

/// One application frame on `backend` (false when the window was closed); without `present` the
/// frame is drawn and ended (its text and items recorded) but not rasterized onto the backend.
bool AppFrame(Backend& backend, AppState& app, Router& go, bool capture_text, bool present = true);

}  // namespace app
