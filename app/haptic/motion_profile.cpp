#include "haptic/motion_profile.h"

#include <algorithm>
#include <cmath>

namespace app::haptic {

sim::Result<MotionProfile> MotionProfile::Create(const sim::Script& script) {
  MotionProfile p;
  double depth[sim::kMaxInstruments] = {};
  double prev_start = 0, prev_end = 0;
  const auto fail = [&](const sim::ScriptAction& a, const std::string& why) {
    return sim::MakeError(sim::ErrorCode::Invalid, script.source + ":" + std::to_string(a.line) + ": " + why);
  };
  for (const sim::ScriptAction& a : script.actions) {
    const double start = !a.relative ? a.start : a.from_start ? prev_start + a.start : prev_end + a.start;
    int ch = -1;
    if (!a.instrument.empty()) {
      auto it = std::find(p.names_.begin(), p.names_.end(), a.instrument);
      if (it == p.names_.end()) {
        if (p.names_.size() >= static_cast<size_t>(sim::kMaxInstruments))
          return fail(a, "instrument '" + a.instrument + "' is one more than the tracker's " +
                             std::to_string(sim::kMaxInstruments) + " channels");
        p.names_.push_back(a.instrument);
        p.devices_.push_back(a.device);
        it = p.names_.end() - 1;
      }
      ch = static_cast<int>(it - p.names_.begin());
    }
    double end = start + a.duration;
    Move m;
    m.channel = ch;
    m.start = start;
    switch (a.verb) {
      case sim::ActionVerb::Push:
      case sim::ActionVerb::Pull:
        m.depth_from = depth[ch];
        m.depth_to = std::max(0.0, depth[ch] + (a.verb == sim::ActionVerb::Push ? a.distance : -a.distance));
        end = start + a.distance / a.speed;
        depth[ch] = m.depth_to;
        break;
      case sim::ActionVerb::Roll:
        m.roll_only = true;
        m.roll = a.angle;
        end = start + std::fabs(a.angle) / a.rate;
        break;
      case sim::ActionVerb::Withdraw:
        m.depth_from = depth[ch];
        m.depth_to = 0;
        end = start + depth[ch] / a.speed;
        depth[ch] = 0;
        break;
      case sim::ActionVerb::Exchange:
        m.depth_from = m.depth_to = depth[ch];
        m.exchange = true;
        end = start + 2 * depth[ch] / a.speed;
        break;
      case sim::ActionVerb::Fluoro:
        if (a.on) p.levels_.push_back({sim::kFluoroPedal, start, 1e300});
        else
          for (Level& l : p.levels_)
            if (l.bit == sim::kFluoroPedal && l.end > start) l.end = start;
        break;
      case sim::ActionVerb::Cine: p.levels_.push_back({sim::kCinePedal, start, end}); break;
      case sim::ActionVerb::Inject:
        p.levels_.push_back({sim::kInjectButton, start, start + 0.05});
        break;
      case sim::ActionVerb::Carm: {
        int index = -1;
        for (int i = 0; i < sim::kCarmPresetCount; ++i)
          if (sim::kCarmPresets[i].lao_deg == a.lao_deg && sim::kCarmPresets[i].cra_deg == a.cra_deg) index = i;
        if (index < 0) return fail(a, "carm angles are not one of the tracker's presets (AP, LAO 30, RAO 30, "
                                      "LAO 45 CRA 20, RAO 30 CAU 20, lateral)");
        p.presets_.push_back({start, index});
        break;
      }
      case sim::ActionVerb::Insert:
      case sim::ActionVerb::Hold: break;
    }
    m.end = end;
    const bool moves = a.verb == sim::ActionVerb::Push || a.verb == sim::ActionVerb::Pull || a.verb == sim::ActionVerb::Roll ||
                       a.verb == sim::ActionVerb::Withdraw || a.verb == sim::ActionVerb::Exchange;
    if (moves) p.moves_.push_back(m);
    prev_start = start;
    prev_end = end;
    p.length_ = std::max(p.length_, end);
  }
  return p;
}

void MotionProfile::At(double t, double (&depth)[sim::kMaxInstruments], double (&roll)[sim::kMaxInstruments],
                       sim::PanelState& panel) const {
  for (int k = 0; k < sim::kMaxInstruments; ++k) depth[k] = roll[k] = 0;
  double last_depth[sim::kMaxInstruments] = {};
  // moves in file order: a channel's depth is that of its latest move started by t
  for (const Move& m : moves_) {
    if (t < m.start) continue;
    const double u = m.end > m.start ? std::clamp((t - m.start) / (m.end - m.start), 0.0, 1.0) : 1.0;
    double d = m.depth_from + u * (m.depth_to - m.depth_from);
    if (m.exchange) d = m.depth_from * std::fabs(1 - 2 * u);
    if (!m.roll_only) last_depth[m.channel] = d;
    roll[m.channel] += u * m.roll;
  }
  for (int k = 0; k < sim::kMaxInstruments; ++k) depth[k] = last_depth[k];
  panel = sim::PanelState{};
  for (const Level& l : levels_)
    if (t >= l.start && t < l.end) panel.held |= l.bit;
  for (const Preset& p : presets_)
    if (t >= p.start) panel.carm_preset = p.index;
}

}  // namespace app::haptic
