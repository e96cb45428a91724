#include "run/live_session.h"

#include "haptic/haptic_driver.h"
#include "haptic/motion_profile.h"
#include "realtime/script_driver.h"
#include "sim/script.h"
#include "sim/script_player.h"

namespace app::rt {

LiveSession::~LiveSession() {
  if (loop_) loop_->Stop();
}

sim::Result<std::unique_ptr<LiveSession>> LiveSession::Build(const LiveDesc& desc) {
  std::unique_ptr<LiveSession> s(new LiveSession());
  s->desc_ = desc;
  if (!desc.settings_path.empty()) {
    auto st = sim::LoadInputSettings(desc.settings_path);
    if (!st) return st.error();
    s->settings_ = std::move(st.value());
  }
  sim::WorldDesc wd;
  if (desc.world) {
    // a graded attempt: the session's World at its rate, the tray left to the trainee
    if (desc.source == LiveDesc::Source::Script || !desc.content || !desc.world_desc)
      return sim::MakeError(sim::ErrorCode::InvalidArgument,
                            "a World made elsewhere is driven by the hands or the instrument tracker, with its content");
    s->content_ = desc.content;
    s->world_ = desc.world;
    wd = *desc.world_desc;
    s->desc_.rate_hz = 1.0 / wd.dt;
    s->desc_.anatomy = desc.content->name();
    s->desc_.insert.clear();
  } else {
    auto content = RunContent::Load(desc.anatomy);
    if (!content) return content.error();
    s->own_content_ = std::move(content.value());
    s->content_ = s->own_content_.get();
    wd.dt = 1.0 / desc.rate_hz;
    auto world = s->content_->MakeWorld(wd);
    if (!world) return world.error();
    s->own_world_ = std::move(world.value());
    s->world_ = s->own_world_.get();
  }
  s->world_desc_ = wd;
  const sim::MappingDesc md = sim::MakeMappingDesc(s->settings_, wd.dt, wd.max_push_speed, wd.max_roll_rate);

  std::vector<std::string> devices = s->desc_.insert;
  if (desc.source == LiveDesc::Source::Haptic && !desc.profile_path.empty()) {
    auto script = sim::LoadScript(desc.profile_path);
    if (!script) return script.error();
    auto profile = haptic::MotionProfile::Create(script.value());
    if (!profile) return profile.error();
    for (int k = 0; k < profile->channels(); ++k) devices.push_back(profile->device(k));
  }
  if (desc.source != LiveDesc::Source::Script) {
    if (devices.size() > static_cast<size_t>(sim::kMaxInstruments))
      return sim::MakeError(sim::ErrorCode::InvalidArgument, std::to_string(devices.size()) + " instruments, the World holds " +
                                                                 std::to_string(sim::kMaxInstruments));
    for (size_t k = 0; k < devices.size(); ++k)
      if (sim::Status st = s->world_->Insert(static_cast<int>(k), devices[k]); !st)
        return sim::MakeError(st.error().code, "--insert " + devices[k] + ": " + st.error().message);
  }
  switch (desc.source) {
    case LiveDesc::Source::Script: {
      auto script = sim::LoadScript(desc.script_path);
      if (!script) return script.error();
      auto player = sim::ScriptPlayer::Create(script.value(), &s->content_->catalog(), wd);
      if (!player) return player.error();
      s->driver_ = std::make_unique<ScriptDriver>(std::move(player.value()));
      break;
    }
    case LiveDesc::Source::Haptic: {
      haptic::BridgeDesc bd;
      bd.host = desc.host;
      bd.port = static_cast<uint16_t>(desc.haptic_port);
      bd.sim_rate_hz = static_cast<uint16_t>(desc.rate_hz);
      bd.calibration = s->settings_.tracker;
      s->bridge_ = std::make_unique<haptic::HapticBridge>(bd);
      std::string error;
      if (!s->bridge_->Open(&error)) return sim::MakeError(sim::ErrorCode::Io, error);
      s->driver_ = std::make_unique<haptic::HapticDriver>(*s->bridge_, md, s->settings_.tracker);
      break;
    }
    case LiveDesc::Source::Hands: {
      auto hands = std::make_unique<input::HandDriver>(s->settings_, md);
      s->hands_ = hands.get();
      s->driver_ = std::move(hands);
      break;
    }
  }
  LoopDesc ld;
  ld.rate_hz = s->desc_.rate_hz;
  ld.try_fifo = desc.fifo;
  ld.snapshot_every = desc.snapshot_every;
  s->loop_ = std::make_unique<SimLoop>(*s->world_, *s->driver_, ld);
  if (desc.observer) s->loop_->set_observer(desc.observer);
  return s;
}

}  // namespace app::rt
