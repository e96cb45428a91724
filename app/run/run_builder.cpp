#include "run/run_builder.h"

#include <cmath>
#include <cstdio>

#include "content/content.h"

namespace app {

sim::Result<LoadedAnatomy> LoadAnatomy(const std::string& name) {
  auto tree = LoadAnatomyByName(name);
  if (!tree) return tree.error();
  auto anatomy = sim::Anatomy::Build(tree.value());
  if (!anatomy) return anatomy.error();
  return LoadedAnatomy{std::move(tree.value()), std::move(anatomy.value())};
}

sim::Result<std::unique_ptr<RunContent>> RunContent::Load(const std::string& anatomy) {
  std::unique_ptr<RunContent> c(new RunContent());
  c->name_ = anatomy;
  auto loaded = LoadAnatomy(anatomy);
  if (!loaded) return loaded.error();
  c->anatomy_ = std::move(loaded.value());
  auto catalog = sim::LoadDeviceCatalog(DevicesDir());
  if (!catalog) return catalog.error();
  c->catalog_ = std::move(catalog.value());
  return c;
}

sim::Result<std::unique_ptr<sim::World>> RunContent::MakeWorld(const sim::WorldDesc& desc) const {
  return sim::World::Create(desc, anatomy_.anatomy, &catalog_);
}

sim::Result<std::unique_ptr<ScriptedRun>> ScriptedRun::Build(const RunDesc& desc) {
  std::unique_ptr<ScriptedRun> run(new ScriptedRun());
  run->desc_ = desc;
  auto content = RunContent::Load(desc.anatomy);
  if (!content) return content.error();
  run->content_ = std::move(content.value());
  auto script = sim::LoadScript(desc.script_path);
  if (!script) return script.error();
  // the player checks every line against the World's limits before the first step
  auto player = sim::ScriptPlayer::Create(script.value(), &run->content_->catalog(), desc.world);
  if (!player) return player.error();
  run->player_.emplace(std::move(player.value()));
  auto world = run->content_->MakeWorld(desc.world);
  if (!world) return world.error();
  run->world_ = std::move(world.value());
  return run;
}

sim::Result<sim::StepStatus> ScriptedRun::Step(sim::StepOutput& out) {
  if (sim::Status s = player_->Advance(*world_, in_); !s) return s.error();
  const sim::StepStatus st = world_->Step(in_, out);
  ++steps_;
  if (st != sim::StepStatus::BadInput) return st;
  // the refused step left the World as it was: it says why, then what was sent
  const char* why = world_->CheckInput(in_);
  std::string cmds = std::string(why ? why : "a command no state accepts") + "; the step's input: ";
  for (int k = 0; k < sim::kMaxInstruments; ++k) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%sslot %d push %.17g m/s roll %.17g rad/s", k ? ", " : "", k,
                  in_.instrument[k].push_velocity, in_.instrument[k].roll_rate);
    cmds += buf;
  }
  const sim::ProcedureCommand& pc = in_.procedure;
  if (pc.inject || pc.fluoro != sim::ProcedureCommand::Pedal::Keep || pc.cine || pc.carm) {
    char buf[256];
    std::snprintf(buf, sizeof buf, ", procedure: inject %d (slot %d, %.17g mL at %.17g mL/s), fluoro %d at %.17g pps, cine %d "
                  "(%.17g s at %.17g fps), carm %d (LAO %.17g, CRA %.17g deg)", pc.inject, pc.inject_slot, pc.inject_mL,
                  pc.inject_rate_mL_s, static_cast<int>(pc.fluoro), pc.pulse_rate, pc.cine, pc.cine_s, pc.cine_fps, pc.carm,
                  pc.lao_deg, pc.cra_deg);
    cmds += buf;
  }
  if (pc.inflate || pc.deflate || pc.unsheathe) {
    char buf[256];
    const char* therapy_why = world_->CheckProcedure(pc);
    std::snprintf(buf, sizeof buf, ", therapy: slot %d inflate %d (%.17g atm over %.17g s), deflate %d, unsheathe %d "
                  "(%.17g m at %.17g m/s): %s", pc.therapy_slot, pc.inflate, pc.inflate_atm, pc.inflate_s, pc.deflate,
                  pc.unsheathe, pc.unsheathe_m, pc.unsheathe_speed, therapy_why ? therapy_why : "accepted now");
    cmds += buf;
  }
  char limits[160];
  std::snprintf(limits, sizeof limits, "limits %.17g m/s, %.17g rad/s", desc_.world.max_push_speed,
                desc_.world.max_roll_rate);
  return sim::MakeError(sim::ErrorCode::Invalid, desc_.script_path + ": step " + std::to_string(steps_) + " (t = " +
                                                     std::to_string(world_->time()) + " s): the world refused " +
                                                     cmds + " (" + limits + ")");
}

}  // namespace app
