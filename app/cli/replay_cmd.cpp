// irsim replay info|verify FILE and irsim rescore FILE [--exercise FILE]: what a replay record
// holds, whether the current build reproduces it (every state hash and the score), and a new
// rubric over an old run without re-simulating it.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/exercise_run.h"
#include "content/content.h"
#include "sim/json_reader.h"

#ifndef IRSIM_BUILD_ID
#define IRSIM_BUILD_ID "unknown"
#endif

namespace app {
namespace {

sim::Result<assess::ReplayRecord> ReadRecord(const std::string& path) {
  // records are binary: read them whole, up to 64 MiB (a 10-minute attempt is under 2 MB)
  auto bytes = sim::ReadContentFile(path, std::size_t{64} << 20);
  if (!bytes) return bytes.error();
  return assess::DecodeReplay(bytes.value(), path);
}

sim::Result<assess::Exercise> RecordedExercise(const assess::ReplayRecord& r, const std::string& path) {
  auto catalog = sim::LoadDeviceCatalog(DevicesDir());
  if (!catalog) return catalog.error();
  return curricula::ParseExercise(r.exercise_text, path + " (its exercise " + r.exercise_id + ")",
                                  AppContentIndex(&catalog.value()));
}

std::string G(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

int Info(const std::string& path, Io& io) {
  auto r = ReadRecord(path);
  if (!r) return Print(io.err, "irsim replay: %s\n", r.error().message.c_str()), 1;
  const assess::ReplayRecord& x = r.value();
  int commands = 0;
  for (const auto& e : x.inputs) commands += e.kind == assess::InputEntry::Kind::Command;
  Print(io.out, "%s: exercise %s version %d, build %s, seed %llu\n", path.c_str(), x.exercise_id.c_str(),
        x.exercise_version, x.build_id.c_str(), static_cast<unsigned long long>(x.seed));
  Print(io.out, "anatomy %s, script %s, instruments:", x.anatomy.c_str(), x.script.c_str());
  for (const auto& n : x.slot_names) Print(io.out, " %s", n.c_str());
  Print(io.out, "\n%lld steps of %g s (%.3f s simulated)\n", static_cast<long long>(x.steps), x.dt, x.steps * x.dt);
  Print(io.out, "input log: %zu changes (%d commands, %zu inserts/removals); %zu events; %zu state hashes; %zu display frames\n",
        x.inputs.size(), commands, x.inputs.size() - commands, x.events.size(), x.hashes.size(), x.frames.size());
  Print(io.out, "score %.1f, %s%s%s\n", x.score, x.pass ? "pass" : "fail", x.pass ? "" : ": ", x.fail_reason.c_str());
  for (const auto& o : x.summary.objectives)
    Print(io.out, "  objective %-16s %s\n", o.id.c_str(), o.met ? ("met at " + G(o.t) + " s").c_str() : "not met");
  return 0;
}

int Verify(const std::string& path, Io& io) {
  auto fail = [&](const std::string& m) {
    Print(io.err, "irsim replay verify: %s\n", m.c_str());
    return 1;
  };
  auto r = ReadRecord(path);
  if (!r) return fail(r.error().message);
  const assess::ReplayRecord& x = r.value();
  auto ex = RecordedExercise(x, path);
  if (!ex) return fail(ex.error().message);
  if (ex.value().id != x.exercise_id || ex.value().version != x.exercise_version)
    return fail(path + ": the record says exercise " + x.exercise_id + " version " + std::to_string(x.exercise_version) +
                " but carries " + ex.value().id + " version " + std::to_string(ex.value().version));
  ExerciseRunOptions opt;
  opt.record = false;
  ExerciseRunOptions::Replay replay{&x.inputs, x.steps, x.slot_names};
  opt.replay = &replay;
  auto run = RunExercise(ex.value(), path, opt);
  if (!run) return fail(run.error().message);
  const ExerciseRunResult& v = run.value();
  const std::string build = x.build_id == IRSIM_BUILD_ID ? "" : " (recorded by build " + x.build_id + ", this is " + IRSIM_BUILD_ID + ")";
  // the first mismatch, in the order the run makes them: state hashes, then the scored results
  const auto& got = v.record.hashes;
  for (size_t i = 0; i < x.hashes.size(); ++i) {
    if (i >= got.size())
      return fail(path + ": the re-simulation ended before the recorded hash at step " + std::to_string(x.hashes[i].step) + build);
    if (got[i].step != x.hashes[i].step || got[i].hash != x.hashes[i].hash) {
      char b[200];
      std::snprintf(b, sizeof b, ": state hash %zu at step %lld (t = %.3f s) differs: recorded %016llx, re-simulated %016llx", i,
                    static_cast<long long>(x.hashes[i].step), x.hashes[i].step * x.dt,
                    static_cast<unsigned long long>(x.hashes[i].hash), static_cast<unsigned long long>(got[i].hash));
      return fail(path + b + build);
    }
  }
  if (got.size() != x.hashes.size())
    return fail(path + ": " + std::to_string(got.size()) + " state hashes re-simulated, " + std::to_string(x.hashes.size()) + " recorded");
  const auto& rm = x.summary.metrics;
  const auto& vm = v.summary.metrics;
  for (size_t i = 0; i < std::max(rm.size(), vm.size()); ++i) {
    if (i >= rm.size() || i >= vm.size() || rm[i].name != vm[i].name)
      return fail(path + ": the metrics differ in their list at entry " + std::to_string(i));
    if (rm[i].value != vm[i].value)
      return fail(path + ": metric " + rm[i].name + " recorded " + G(rm[i].value) + ", re-simulated " + G(vm[i].value));
  }
  for (size_t i = 0; i < std::max(x.summary.objectives.size(), v.summary.objectives.size()); ++i) {
    if (i >= x.summary.objectives.size() || i >= v.summary.objectives.size())
      return fail(path + ": the objectives differ in number");
    const auto &a = x.summary.objectives[i], &b = v.summary.objectives[i];
    if (a.id != b.id || a.met != b.met || a.t != b.t)
      return fail(path + ": objective " + a.id + " recorded " + (a.met ? "met at " + G(a.t) : "not met") + ", re-simulated " +
                  (b.met ? "met at " + G(b.t) : "not met"));
  }
  if (x.summary.critical.size() != v.summary.critical.size())
    return fail(path + ": " + std::to_string(x.summary.critical.size()) + " critical errors recorded, " +
                std::to_string(v.summary.critical.size()) + " re-simulated");
  // the score must follow from the recorded summary and from the re-simulated one alike
  const assess::ScoreResult rescored = assess::Score(x.summary, ex.value().rubric);
  if (rescored.score != x.score || rescored.pass != x.pass || rescored.fail_reason != x.fail_reason)
    return fail(path + ": the recorded score " + G(x.score) + (x.pass ? " (pass)" : " (fail)") +
                " does not follow from its metrics: " + G(rescored.score) + (rescored.pass ? " (pass)" : " (fail)"));
  if (v.score.score != x.score || v.score.pass != x.pass)
    return fail(path + ": score recorded " + G(x.score) + ", re-simulated " + G(v.score.score));
  Print(io.out, "%s: verified: %zu state hashes over %lld steps, %zu metrics, score %.1f (%s)%s\n", path.c_str(),
        x.hashes.size(), static_cast<long long>(x.steps), rm.size(), x.score, x.pass ? "pass" : "fail", build.c_str());
  return 0;
}

int ReplayRun(Args& args, Io& io) {
  const std::string verb = args.Positional("a verb: info FILE or verify FILE");
  std::string file;
  if (!args.failed()) file = args.Positional("the record FILE");
  if (!args.failed() && verb != "info" && verb != "verify") args.Fail("unknown verb '" + verb + "' (info, verify)");
  if (!args.Finish()) return args.Usage();
  return verb == "info" ? Info(file, io) : Verify(file, io);
}

int RescoreRun(Args& args, Io& io) {
  const std::string file = args.Positional("the record FILE");
  const std::string exercise_path = args.Option("--exercise");
  const bool as_json = args.Flag("--json");
  if (!args.Finish()) return args.Usage();
  auto fail = [&](const std::string& m) {
    Print(io.err, "irsim rescore: %s\n", m.c_str());
    return 1;
  };
  auto r = ReadRecord(file);
  if (!r) return fail(r.error().message);
  sim::Result<assess::Exercise> ex = sim::MakeError(sim::ErrorCode::NotFound, "");
  if (exercise_path.empty()) {
    ex = RecordedExercise(r.value(), file);
  } else {
    auto catalog = sim::LoadDeviceCatalog(DevicesDir());
    if (!catalog) return fail(catalog.error().message);
    ex = curricula::LoadExercise(exercise_path, AppContentIndex(&catalog.value()));
  }
  if (!ex) return fail(ex.error().message);
  if (ex.value().id != r.value().exercise_id)
    return fail(exercise_path + ": is exercise " + ex.value().id + ", the record is of " + r.value().exercise_id);
  ExerciseRunResult res;
  res.summary = r.value().summary;
  res.score = assess::Score(res.summary, ex.value().rubric);
  res.debrief = assess::Debrief(ex.value(), res.summary, res.score);
  res.steps = r.value().steps;
  if (as_json) {
    io.out << RunJson(ex.value(), res, r.value().script) << '\n';
  } else {
    Print(io.out, "recorded score %.1f (%s), rescored %.1f (%s)\n", r.value().score, r.value().pass ? "pass" : "fail",
          res.score.score, res.score.pass ? "pass" : "fail");
    for (const auto& l : res.debrief) Print(io.out, "%s\n", l.c_str());
  }
  return 0;
}

}  // namespace

extern const Command kReplayCommand = {
    "replay", "what a replay record holds, or re-simulate it and check every state hash and the score",
    "usage: irsim replay info FILE | irsim replay verify FILE\n\n"
    "  info     the exercise and version, build id, seed, input log, events, hashes, frames, score\n"
    "  verify   re-simulates the input log with this build and the exercise the record carries,\n"
    "           compares every state hash (one a simulated second), the metrics, the objectives and\n"
    "           the score; exit 1 naming the first mismatch\n"
    "A truncated, edited or foreign file is refused with the reason (exit 1).\n",
    ReplayRun};

extern const Command kRescoreCommand = {
    "rescore", "score a recorded run with a (new) rubric, without re-simulating",
    "usage: irsim rescore FILE [--exercise EXERCISE.json] [--json]\n\n"
    "Scores the run summary in the replay record with the rubric of EXERCISE.json (default: the\n"
    "exercise the record carries) and prints the debrief, or with --json the same keys as irsim run.\n",
    RescoreRun};

}  // namespace app
