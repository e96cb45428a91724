// irsim simulate --anatomy NAME[:PRESET] --script FILE [--hz N] [--duration S] [--states FILE] [--json]
// Runs an input script headless through the real World (WorldDesc defaults, 1 kHz) and reports
// where each instrument went: samples of the instruments' state, the events, the final state.
// Used to author and tune scripts (content/scripts/) and by the app tests.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "run/run_builder.h"

namespace app {
namespace {

using nlohmann::json;

constexpr double kSettle = 0.5;  // simulated seconds after the script ends (unit: s)

/// nlohmann's dump, with bytes that are not UTF-8 (a file name, an anatomy argument) written as
/// U+FFFD instead of throwing type_error.316 after the whole run.
std::string Dump(const json& j, int indent) { return j.dump(indent, ' ', false, json::error_handler_t::replace); }

json Mm3(const sim::Vec3& v) { return json::array({v.x * 1e3, v.y * 1e3, v.z * 1e3}); }
json Unit3(const sim::Vec3& v) { return json::array({v.x, v.y, v.z}); }

std::string SegmentName(const sim::Anatomy& a, int seg) {
  const auto& s = a.tree().segments;
  return seg >= 0 && seg < static_cast<int>(s.size()) ? s[seg].name : "";
}

json Sample(const sim::World& world, const sim::StepOutput& out, const sim::ScriptPlayer& player, double t) {
  json inst = json::array();
  for (int k = 0; k < player.slot_count(); ++k) {
    const sim::InstrumentState& st = out.instrument[k];
    if (!st.present) continue;
    inst.push_back({{"name", player.name(k)},
                    {"slot", k},
                    {"device", st.device ? st.device->id : ""},
                    {"depth_mm", st.depth * 1e3},
                    {"roll_deg", st.roll / sim::kDeg},
                    {"tip_mm", Mm3(st.tip)},
                    {"tip_direction", Unit3(st.tip_direction)},
                    {"segment", SegmentName(world.anatomy(), st.tip_segment)},
                    {"tip_wall_force_N", st.tip_wall_force},
                    {"leading", st.leading}});
  }
  return {{"t", t},
          {"instruments", inst},
          {"sheath_force_N", out.sheath_force},
          {"sheath_torque_Nm", out.sheath_torque},
          {"nodes", out.nodes},
          {"contacts", out.contacts},
          {"max_wall_force_N", out.max_wall_force}};
}

json States(const sim::World& world, double t) {
  json nodes = json::array(), masks = json::array(), forces = json::array(), rolls = json::array();
  const int n = world.node_count();
  std::vector<sim::Real> edge_roll(std::max(n - 1, 0));
  world.edge_rolls(edge_roll);
  for (int i = 0; i < n; ++i) {
    nodes.push_back(Mm3(world.node(i)));
    masks.push_back(world.node_instruments(i));
    forces.push_back(Unit3(world.node_contact_force(i)));
    if (i + 1 < n) rolls.push_back(edge_roll[i] / sim::kDeg);
  }
  return {{"t", t}, {"nodes_mm", nodes}, {"instruments", masks}, {"contact_force_N", forces}, {"edge_roll_deg", rolls}};
}

std::string Quoted(const json& s) {
  std::string q(1, '\'');
  q += s.get<std::string>();
  q += '\'';
  return q;
}

void PrintSummary(std::ostream& out, const json& r) {
  Print(out, "%s on %s: %lld steps (%.3f s simulated) in %.2f s\n", r["script"].get<std::string>().c_str(),
              r["anatomy"].get<std::string>().c_str(), static_cast<long long>(r["steps"].get<int64_t>()),
              r["final"]["t"].get<double>(), r["wall_time_s"].get<double>());
  Print(out, "final:\n");
  for (const auto& i : r["final"]["instruments"])
    Print(out, "  %-12s %-28s depth %7.1f mm  roll %7.1f deg  tip in %-24s wall force %.3f N%s\n",
                i["name"].get<std::string>().c_str(), i["device"].get<std::string>().c_str(),
                i["depth_mm"].get<double>(), i["roll_deg"].get<double>(),
                Quoted(i["segment"]).c_str(), i["tip_wall_force_N"].get<double>(),
                i["leading"].get<bool>() ? "  (leading)" : "");
  if (r["final"]["instruments"].empty()) Print(out, "  no instrument in the body\n");
  Print(out, "  sheath force %.3f N, torque %.2e N*m, %d nodes, %d contacts\n",
              r["final"]["sheath_force_N"].get<double>(), r["final"]["sheath_torque_Nm"].get<double>(),
              r["final"]["nodes"].get<int>(), r["final"]["contacts"].get<int>());
  Print(out, "events: %zu\n", r["events"].size());
  for (const auto& e : r["events"])
    Print(out, "  %8.3f s  %-16s %-12s in %-24s %.3f N\n", e["t"].get<double>(), e["kind"].get<std::string>().c_str(),
                e["instrument"].get<std::string>().c_str(), Quoted(e["segment"]).c_str(),
                e["force_N"].get<double>());
}

int Run(Args& args, Io& io) {
  RunDesc desc;
  desc.anatomy = args.Option("--anatomy");
  desc.script_path = args.Option("--script");
  const double hz = args.Number("--hz", 10);
  const double duration = args.Number("--duration", 0);
  const std::string states_path = args.Option("--states");
  const bool as_json = args.Flag("--json");
  if (!args.failed() && desc.anatomy.empty()) args.Fail("--anatomy NAME[:PRESET] is required");
  if (!args.failed() && desc.script_path.empty()) args.Fail("--script FILE is required");
  // at least one sample per script length (past it the sample interval overflows a step count)
  if (!args.failed() && !(hz >= 1 / sim::kMaxScriptTime && hz <= 1000)) args.Fail("--hz must be in [1/3600, 1000]");
  if (!args.failed() && !(duration >= 0 && duration <= sim::kMaxScriptTime))
    args.Fail("--duration must be in [0, 3600] s (0: until the script ends)");
  if (!args.Finish()) return args.Usage();

  auto fail = [&](const std::string& m) {
    Print(io.err, "irsim simulate: %s\n", m.c_str());
    return 1;
  };
  auto built = ScriptedRun::Build(desc);
  if (!built) return fail(built.error().message);
  ScriptedRun& run = *built.value();
  const sim::World& world = run.world();
  const sim::ScriptPlayer& player = run.player();
  const double dt = desc.world.dt;
  std::ofstream states;
  if (!states_path.empty()) {
    states.open(states_path, std::ios::binary);
    if (!states) return fail(states_path + ": cannot write the file");
  }

  // run: the script, then a settle, or --duration
  json result = {{"anatomy", desc.anatomy}, {"script", desc.script_path}, {"dt", dt}};
  json samples = json::array(), events = json::array();
  const int64_t every = std::max<int64_t>(1, std::llround(1.0 / (hz * dt)));
  const int64_t max_steps = std::llround((duration > 0 ? duration : sim::kMaxScriptTime + kSettle) / dt);
  const int64_t settle_steps = std::llround(kSettle / dt);
  int64_t done_at = -1, steps = 0;
  int diverged = 0;
  sim::StepOutput out;
  bool sampled_last = false;
  const auto t0 = std::chrono::steady_clock::now();
  while (steps < max_steps) {
    if (done_at >= 0 && steps >= done_at + settle_steps) break;
    auto st = run.Step(out);
    if (!st) return fail(st.error().message);
    // the step in which the last action ends commands nothing: the settle starts with it
    if (done_at < 0 && player.done()) done_at = steps;
    ++steps;
    if (st.value() == sim::StepStatus::Diverged) {
      ++diverged;
      events.push_back({{"t", out.time}, {"kind", "Diverged"}, {"instrument", ""}, {"segment", ""},
                        {"force_N", 0.0}, {"position_mm", json::array({0.0, 0.0, 0.0})}});
    }
    for (int e = 0; e < out.event_count && e < sim::kMaxEvents; ++e) {
      const sim::Event& ev = out.events[e];
      events.push_back({{"t", ev.time},
                        {"kind", sim::EventKindName(ev.kind)},
                        {"instrument", player.name(ev.instrument)},
                        {"segment", SegmentName(world.anatomy(), ev.segment)},
                        {"force_N", ev.force},
                        {"position_mm", Mm3(ev.position)}});
    }
    sampled_last = steps % every == 0;
    if (sampled_last) {
      samples.push_back(Sample(world, out, player, steps * dt));
      if (states.is_open()) states << Dump(States(world, steps * dt), -1) << '\n';
    }
  }
  if (steps == 0) return fail("nothing to simulate");
  if (!sampled_last) {
    samples.push_back(Sample(world, out, player, steps * dt));
    if (states.is_open()) states << Dump(States(world, steps * dt), -1) << '\n';
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result["samples"] = samples;
  result["events"] = events;
  result["final"] = samples.back();
  result["steps"] = steps;
  result["script_done"] = player.done();
  result["diverged_steps"] = diverged;
  result["wall_time_s"] = wall;
  if (states.is_open()) {
    states.close();
    if (!states) return fail(states_path + ": write failed");
  }
  if (as_json) io.out << Dump(result, 1) << '\n';
  else PrintSummary(io.out, result);
  return 0;
}

}  // namespace

extern const Command kSimulateCommand = {"simulate", "run an input script headless through the World and report where the tips went",
              "usage: irsim simulate --anatomy NAME[:PRESET] --script FILE [--hz N] [--duration S]\n"
              "                      [--states FILE] [--json]\n\n"
              "Plays the input script (content/scripts/*, format in sim/script.h) into the World at 1 kHz\n"
              "(WorldDesc defaults) until the script has ended plus 0.5 s of settling, or for --duration S\n"
              "simulated seconds. NAME is a shipped anatomy (irsim anatomy list) or an anatomy .json path;\n"
              "PRESET applies one of its lesion presets.\n\n"
              "  --hz N          samples per simulated second (default 10), plus the final state\n"
              "  --duration S    stop after S simulated seconds (default: when the script ends)\n"
              "  --states FILE   one JSON line per sample with every node of the shared centreline:\n"
              "                  {\"t\", \"nodes_mm\": [[x,y,z],...], \"instruments\": [slot bit mask per node],\n"
              "                   \"contact_force_N\": [[fx,fy,fz] per node], \"edge_roll_deg\": [per edge]}\n"
              "  --json          print the run as JSON: anatomy, script, dt, samples (t, instruments with\n"
              "                  name, device, depth_mm, roll_deg, tip_mm, tip_direction, segment,\n"
              "                  tip_wall_force_N, leading; sheath_force_N, sheath_torque_Nm, nodes,\n"
              "                  contacts), events (t, kind, instrument, segment, force_N, position_mm),\n"
              "                  final (the last sample), steps, wall_time_s\n"
              "Without --json: a summary (each instrument's final depth and tip segment, the events).\n"
              "Exit: 0 ran, 1 bad anatomy / script / device or a refused action (file:line), 2 bad arguments.\n",
              Run};

}  // namespace app
