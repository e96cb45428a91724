// The live run's panels (issue 14), drawn from the loop's published frame only (the UI thread
// never touches the World): the instruments (which is in, which one is selected, depth, roll, tip
// segment, tip force against the segment's warning level, the force fed back), the procedure's
// readouts (fluoroscopy time, contrast against its limit, dose, C-arm), the events (warnings in
// amber, a rupture in red, each with what happened), the loop's and the device link's status,
// and a banner while paused or held (a silent device). The procedure screen (issue 14 part B)
// puts the fluoroscopy monitor beside them.
#pragma once

#include "realtime/sim_loop.h"
#include "sim/anatomy_desc.h"

namespace app {

class LivePanel {
 public:
  explicit LivePanel(const sim::VesselTreeDesc& tree) : tree_(tree) {}
  /// The instruments and readouts in the current ImGui window; `selected` is the hands' slot
  /// (-1: none); `developer` adds the engineering figures (force fed back, nodes, contacts).
  void DrawInstruments(const rt::LiveFrame& f, int selected, bool developer = false);
  void DrawReadouts(const rt::LiveFrame& f, bool developer = false);
  void DrawEvents(const rt::LiveFrame& f);
  void DrawStatus(const rt::LiveFrame& f);
  /// The paused / held banner (nothing when running).
  void DrawBanner(const rt::LiveFrame& f);
  /// The balloon and stent panel for what the instruments carry (`world`: the render thread's
  /// World, for the balloon and stent state): the indeflator's target slider (`target_atm`, in atm,
  /// the chart's nominal and rated burst pressure marked), the pressure and diameter reached, a
  /// burst, dissection or perforation in red with what happened; the sheath pulled back of a
  /// self-expanding stent; the deployed stents with coverage, margins and residual stenosis.
  /// `note`: why the last balloon or stent press was refused ("" none). Returns the balloon's
  /// slot the slider sets (-1: no balloon in).
  int DrawTherapy(const rt::LiveFrame& f, const sim::World& world, int selected, float& target_atm, const char* note);

 private:
  const char* Segment(int i) const;
  const sim::DeviceDesc* target_device_ = nullptr;  ///< the device the slider was last set for
  double device_since_ = 0;  ///< simulated time it was first seen (unit: s): earlier events were another device's
  const sim::VesselTreeDesc& tree_;
};

}  // namespace app
