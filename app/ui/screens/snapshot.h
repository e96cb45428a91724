// One application screen drawn offscreen with a database's real data, to a PNG (irsim
// ui-snapshot --screen, the headless run's out/screens/, docs/img/).
#pragma once

#include <cstdint>
#include <string>

#include "sim/status.h"
#include "ui/screens/app_state.h"

namespace app {

struct SnapshotRequest {
  Screen screen = Screen::Login;
  std::string db;                                  ///< the database (first-run: a path without one)
  std::string as, password;                        ///< who is logged in (home, staff-home, debrief need one)
  std::string exercise = "pci-diagnostic-left";    ///< briefing, exercise
  int64_t attempt = 0;                             ///< debrief, player (0: the newest the user may see)
  double at_s = 0;                                 ///< player: the replay time shown (unit: s)
  std::string trainee;                             ///< trainee: whose page
  std::string jigsaw;                              ///< jigsaw: "REGION:MODE:LEVEL" starts a game ("": the choice)
  int hints = 0;                                   ///< exercise: the Hint button clicked this many times
  int width = 1500, height = 900;
  std::string out;                                 ///< PNG path
};

/// Draws the screen and writes the PNG; `summary` says what was drawn.
sim::Status SnapshotScreen(const SnapshotRequest& request, std::string* summary);

}  // namespace app
