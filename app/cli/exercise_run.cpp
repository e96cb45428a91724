// Exercise runs (exercise_run.h): the World, the script player (or a recorded input log), the
// metrics engine and the replay record, one step at a time.
#include "cli/exercise_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "session/shipped.h"
#include "content/content.h"
#include "run/run_builder.h"
#include "sim/json_reader.h"
#include "sim/script.h"
#include "sim/script_player.h"

#ifndef IRSIM_CURRICULA_DIR
#define IRSIM_CURRICULA_DIR "curricula"
#endif

namespace app {

namespace {

constexpr double kSettle = 0.5;         // simulated seconds after the script ends (as simulate)

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}


/// An input log entry's insert, removal or start-state placement, in the World.
sim::Status ApplyEntry(sim::World& world, const assess::InputEntry& e) {
  if (e.kind == assess::InputEntry::Kind::Hint) return sim::Ok{};  // the metrics engine's, not the World's
  if (e.kind == assess::InputEntry::Kind::Insert) return world.Insert(e.slot, e.device);
  if (e.kind == assess::InputEntry::Kind::Remove) return world.Remove(e.slot);
  if (sim::Status s = world.Insert(e.slot, e.device); !s) return s;
  return world.PlaceTo(e.slot, e.segment, e.into);
}

}  // namespace

namespace {

// the script (checked against the exercise's devices: no place, the start is the exercise's)
sim::Result<sim::Script> ExerciseScript(const assess::Exercise& ex, const std::string& script_path) {
  std::vector<std::string> start_names;
  for (const assess::StartInstrument& si : ex.start) start_names.push_back(si.name);
  auto script = sim::LoadScript(script_path, start_names);
  if (!script) return script.error();
  for (const sim::ScriptAction& a : script.value().actions) {
    // the start state is the exercise's: a script that placed its own could start anywhere
    if (a.verb == sim::ActionVerb::Place)
      return sim::MakeError(sim::ErrorCode::Invalid,
                            script_path + ":" + std::to_string(a.line) + ": place is not allowed in an exercise run: " +
                                "every attempt starts from the exercise's start state (" + ex.source + ": $.start)");
    if ((a.verb == sim::ActionVerb::Insert || a.verb == sim::ActionVerb::Exchange) &&
        std::find(ex.devices.begin(), ex.devices.end(), a.device) == ex.devices.end())
      return sim::MakeError(sim::ErrorCode::Invalid, script_path + ":" + std::to_string(a.line) + ": device '" + a.device +
                                                         "' is not one the exercise allows (" + ex.source + ": $.devices)");
  }
  return script;
}

// a recorded step's inserts, removals, command and hints, in log order
sim::Status ApplyLogged(ExerciseSession& session, const assess::InputLog& log, int64_t step, size_t& next,
                        sim::StepInput& in) {
  sim::World& world = session.world();
  for (; next < log.size() && log[next].step == step; ++next) {
    const assess::InputEntry& e = log[next];
    sim::Status s = sim::Ok{};
    if (e.kind == assess::InputEntry::Kind::Command) in = e.input;
    else if (e.kind == assess::InputEntry::Kind::Hint) {
      if (!session.RequestHint()) s = sim::MakeError(sim::ErrorCode::Invalid, "a hint the exercise does not have");
    } else s = ApplyEntry(world, e);
    if (!s) return sim::MakeError(sim::ErrorCode::Invalid, "input log entry " + std::to_string(next) + " (step " +
                                                               std::to_string(step) + "): " + s.error().message);
  }
  if (next < log.size() && log[next].step < step)
    return sim::MakeError(sim::ErrorCode::Invalid, "input log entry " + std::to_string(next) + " is out of step order");
  return sim::Ok{};
}

}  // namespace

sim::Result<ExerciseRunResult> RunExercise(const assess::Exercise& ex, const std::string& script_path,
                                           const ExerciseRunOptions& options) {
  // the hands: the script's player (its instrument names name the slots) or the recorded log
  std::optional<sim::Script> script;
  SessionDesc sd;
  sd.record = options.record;
  sd.script = std::filesystem::path(script_path).filename().string();
  sd.driver = options.replay ? options.replay->driver : "script";
  if (!options.replay) {
    auto s = ExerciseScript(ex, script_path);
    if (!s) return s.error();
    script.emplace(std::move(s.value()));
  } else {
    sd.slot_names = options.replay->slot_names;
  }
  std::vector<sim::PlacedInstrument> placed;
  for (const assess::StartInstrument& si : ex.start) placed.push_back({si.name, si.device});
  // the player's names are known once it is made, and it needs a catalog: the session's, so the
  // session is made first with the start's names and the script's own (in the player's order)
  if (script) {
    std::vector<std::string> names;
    for (const sim::PlacedInstrument& p : placed) names.push_back(p.name);
    for (const sim::ScriptAction& a : script->actions)
      if (!a.instrument.empty() && std::find(names.begin(), names.end(), a.instrument) == names.end()) names.push_back(a.instrument);
    sd.slot_names = names;
  }
  auto session_r = ExerciseSession::Create(ex, sd);
  if (!session_r) return session_r.error();
  ExerciseSession& session = *session_r.value();
  sim::World& world = session.world();
  std::optional<sim::ScriptPlayer> player;
  if (script) {
    auto p = sim::ScriptPlayer::Create(*script, &session.content().catalog(), session.world_desc(), placed);
    if (!p) return p.error();
    player.emplace(std::move(p.value()));
    for (int k = 0; k < player->slot_count() && k < static_cast<int>(sd.slot_names.size()); ++k)
      if (player->name(k) != sd.slot_names[k])
        return sim::MakeError(sim::ErrorCode::Invalid, script_path + ": the player's slot " + std::to_string(k) + " is " +
                                                            player->name(k) + ", the session's " + sd.slot_names[k]);
  }
  session.JournalInline(options.journal);

  sim::StepInput in;
  sim::StepOutput out;
  const double dt = session.world_desc().dt;
  const int64_t max_steps = std::llround((sim::kMaxScriptTime + kSettle) / dt);
  const int64_t settle = std::llround(kSettle / dt);
  int64_t done_at = -1, step = 0;
  size_t next_input = 0, next_hint = 0, next_hash = 0;
  const int64_t hash_every = std::max<int64_t>(1, std::llround(1.0 / dt));  // the session's
  bool stop_when_failed = options.stop_when_failed;
  std::optional<sim::ScriptPlayer> before;  // the player before this step's Advance (branch only)
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = ThreadCpuSeconds();
  while (step < max_steps) {
    if (player) {
      if (done_at >= 0 && step >= done_at + settle) break;
      if (session.time_up()) break;
      if (options.branch) before = *player;
      if (sim::Status s = player->Advance(world, in); !s) return s.error();
      if (const ExerciseRunOptions::Branch* b = options.branch ? options.branch(*before, *player) : nullptr) {
        auto other = ExerciseScript(ex, b->script_path);
        if (!other) return other.error();
        auto q = before->Branch(other.value(), b->line, &session.content().catalog(), session.world_desc(), placed);
        if (!q) return q.error();
        player.emplace(std::move(q.value()));
        if (sim::Status s = player->Advance(world, in); !s) return s.error();
        stop_when_failed = b->stop_when_failed;
        done_at = -1;
      }
      for (; next_hint < options.hint_at_s.size() && options.hint_at_s[next_hint] <= static_cast<double>(step) * dt + 1e-9;
           ++next_hint)
        (void)session.RequestHint();  // none left: asking again changes nothing
    } else {
      if (step >= options.replay->steps) break;
      if (sim::Status s = ApplyLogged(session, *options.replay->log, step, next_input, in); !s) return s.error();
    }
    const sim::StepStatus st = world.Step(in, out);
    if (st == sim::StepStatus::BadInput) {
      const char* why = world.CheckInput(in);
      return sim::MakeError(sim::ErrorCode::Invalid, script_path + ": step " + std::to_string(step) +
                                                         ": the world refused the step's commands: " +
                                                         (why ? why : "a command no state accepts"));
    }
    if (player && done_at < 0 && player->done()) done_at = step;
    ++step;
    session.Record(in, out);
    if (stop_when_failed && session.failed()) break;
    if (options.replay && options.replay->hashes && step % hash_every == 0) {
      const auto& h = *options.replay->hashes;
      while (next_hash < h.size() && h[next_hash].step < step) ++next_hash;
      if (next_hash < h.size() && h[next_hash].step == step && h[next_hash].hash != world.StateHash()) break;
    }
    if (options.progress && step % 1000 == 0 && !options.progress(step, options.replay ? options.replay->steps : max_steps))
      return sim::MakeError(sim::ErrorCode::InvalidArgument, "cancelled");
  }
  auto res = session.Finish();
  if (!res) return res.error();
  res.value().wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.value().cpu_time_s = ThreadCpuSeconds() - cpu0;
  return res;
}

}  // namespace app

namespace app {

namespace {

// the expert's script text and its parse (with the start's names placed)
sim::Result<std::pair<sim::Script, std::string>> ExpertScript(const ExerciseEntry& entry) {
  const std::string path = curricula::ScriptsOf(entry.path, entry.exercise.id).expert;
  if (path.empty())
    return sim::MakeError(sim::ErrorCode::NotFound, entry.path + ": exercise " + entry.exercise.id + " has no expert script");
  auto script = ExerciseScript(entry.exercise, path);
  if (!script) return script.error();
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return std::make_pair(std::move(script.value()), text.str());
}

}  // namespace

sim::Result<std::string> PerturbedExpert(const ExerciseEntry& entry, sim::PerturbKind kind, int site) {
  auto expert = ExpertScript(entry);
  if (!expert) return expert.error();
  return sim::PerturbScript(expert.value().first, expert.value().second, kind, site);
}

int ExpertPullbackSites(const ExerciseEntry& entry) {
  auto expert = ExpertScript(entry);
  return expert ? static_cast<int>(sim::PullbackSites(expert.value().first).size()) : 0;
}

std::string RunJson(const assess::Exercise& ex, const ExerciseRunResult& run, const std::string& script) {
  using nlohmann::json;
  json metrics = json::object(), objectives = json::array(), critical = json::array(), items = json::array();
  for (const assess::MetricValue& m : run.summary.metrics) metrics[m.name] = m.value;
  for (const assess::ObjectiveResult& o : run.summary.objectives)
    objectives.push_back({{"id", o.id}, {"met", o.met}, {"t", o.met ? json(o.t) : json(nullptr)}, {"required", o.required}});
  for (const assess::CriticalEvent& c : run.score.critical)
    critical.push_back({{"kind", c.kind}, {"t", c.t}, {"segment", c.segment}, {"detail", c.detail}});
  for (const assess::ScoredMetric& m : run.score.items)
    items.push_back({{"metric", m.metric}, {"value", m.present ? json(m.value) : json(nullptr)}, {"target", m.target},
                     {"limit", m.limit}, {"weight", m.weight}, {"points", m.points}});
  const double sim_time = run.summary.end_time;
  json j = {{"exercise", ex.id},
            {"version", ex.version},
            {"script", script},
            {"score", run.score.score},
            {"pass", run.score.pass},
            {"fail_reason", run.score.fail_reason},
            {"metrics", metrics},
            {"objectives", objectives},
            {"critical", critical},
            {"rubric", items},
            {"hints", {{"taken", run.score.hints}, {"points", run.score.hint_points}}},
            {"debrief", run.debrief},
            {"simulated_s", sim_time},
            {"wall_time_s", run.wall_time_s},
            {"cpu_time_s", run.cpu_time_s},
            {"steps", run.steps}};
  return j.dump(1, ' ', false, json::error_handler_t::replace);
}

}  // namespace app

namespace app {

struct ReplaySimulation::Snap {
  sim::WorldSnapshot world;
  int64_t step = 0;
  size_t next_input = 0;
  sim::StepInput in;
};

ReplaySimulation::~ReplaySimulation() = default;

sim::Result<std::unique_ptr<ReplaySimulation>> ReplaySimulation::Create(const assess::ReplayRecord& record,
                                                                        const assess::Exercise& exercise,
                                                                        double snapshot_every_s) {
  std::unique_ptr<ReplaySimulation> r(new ReplaySimulation());
  r->record_ = &record;
  auto content = RunContent::Load(record.anatomy);
  if (!content) return content.error();
  r->content_ = std::move(content.value());
  sim::WorldDesc wd = ExerciseWorldDesc(exercise);
  wd.dt = record.dt;
  auto world = r->content_->MakeWorld(wd);
  if (!world) return world.error();
  if (sim::Status s = PlaceStart(*world.value(), exercise); !s) return s.error();
  r->world_ = std::move(world.value());
  r->every_ = std::max<int64_t>(1, std::llround(snapshot_every_s / record.dt));
  r->snaps_.push_back({r->world_->Snapshot(), 0, 0, {}});
  return r;
}

double ReplaySimulation::time() const { return world_->time(); }
int ReplaySimulation::snapshots() const { return static_cast<int>(snaps_.size()); }

sim::Result<bool> ReplaySimulation::StepOnce() {
  if (step_ >= record_->steps) return false;
  const assess::InputLog& log = record_->inputs;
  for (; next_input_ < log.size() && log[next_input_].step == step_; ++next_input_) {
    const assess::InputEntry& e = log[next_input_];
    sim::Status s = sim::Ok{};
    if (e.kind == assess::InputEntry::Kind::Command) in_ = e.input;
    else s = ApplyEntry(*world_, e);
    if (!s) return s.error();
  }
  sim::StepOutput out;
  if (world_->Step(in_, out) == sim::StepStatus::BadInput) {
    const char* why = world_->CheckInput(in_);
    return sim::MakeError(sim::ErrorCode::Invalid, "step " + std::to_string(step_) + ": the world refused the recorded input: " +
                                                       (why ? why : "a command no state accepts"));
  }
  ++step_;
  ++computed_;
  if (step_ % every_ == 0 && snaps_.back().step < step_) snaps_.push_back({world_->Snapshot(), step_, next_input_, in_});
  return true;
}

sim::Status ReplaySimulation::Seek(double t) {
  const int64_t target = std::clamp<int64_t>(static_cast<int64_t>(std::floor(t / record_->dt + 1e-9)), 0, record_->steps);
  if (target < step_ || (target - step_ > every_)) {
    // the nearest snapshot at or before the target, if it is ahead of where we are or we must go back
    const Snap* best = nullptr;
    for (const Snap& s : snaps_)
      if (s.step <= target && (!best || s.step > best->step)) best = &s;
    if (best && (target < step_ || best->step > step_)) {
      if (sim::Status s = world_->Restore(best->world); !s) return s.error();
      step_ = best->step;
      next_input_ = best->next_input;
      in_ = best->in;
    }
  }
  while (step_ < target) {
    auto r = StepOnce();
    if (!r) return r.error();
    if (!r.value()) break;
  }
  return sim::Ok{};
}

}  // namespace app

namespace app {

sim::Result<ShippedDemoContent> ShippedDemo(DemoRuns runs, const std::function<void(const std::string&)>& said,
                                            const std::string& track) {
  auto all = LoadExercises();
  if (!all) return all.error();
  std::vector<std::string> ids;
  for (const ExerciseEntry& e : all.value()) ids.push_back(e.exercise.id);
  ShippedDemoContent out;
  std::vector<std::string> named;
  for (const std::string& path : curricula::CurriculumFiles(CurriculaDir())) {
    auto c = curricula::LoadCurriculum(path, ids);
    if (!c) return c.error();
    assess::CurriculumRules rules = CurriculumRulesOf(c.value(), all.value());
    if (!track.empty())
      std::erase_if(rules.stages, [&](const assess::StageRule& st) { return st.track_id != track; });
    if (rules.stages.empty()) continue;
    for (const assess::StageRule& st : rules.stages) named.insert(named.end(), st.exercises.begin(), st.exercises.end());
    out.curricula.push_back(std::move(rules));
  }
  if (out.curricula.empty())
    return sim::MakeError(sim::ErrorCode::NotFound, "no curriculum in " + CurriculaDir() + " has a track " + sim::QuoteToken(track));
  for (const ExerciseEntry& e : all.value()) {
    if (std::find(named.begin(), named.end(), e.exercise.id) == named.end()) continue;
    assess::DemoExercise d;
    d.desc = StoreExerciseDesc(e.exercise);
    // without an expert run the synthetic metrics scale from the rubric's targets (no benchmark is registered)
    for (const assess::RubricMetric& m : e.exercise.rubric.metrics) {
      const assess::MetricInfo* info = assess::FindMetric(m.metric);
      d.scale.push_back({m.metric, m.target, info ? info->unit : std::string(m.metric.ends_with("_s") ? "s" : "")});
    }
    const auto scripts = curricula::ScriptsOf(e.path, e.exercise.id);
    std::vector<std::string> paths;
    if (runs != DemoRuns::None && !scripts.expert.empty()) paths.push_back(scripts.expert);
    if (runs == DemoRuns::All && !paths.empty()) paths.insert(paths.end(), scripts.novices.begin(), scripts.novices.end());
    for (size_t i = 0; i < paths.size(); ++i) {
      auto run = RunExercise(e.exercise, paths[i]);
      if (!run) return run.error();
      if (i == 0) {
        d.desc = StoreExerciseDesc(e.exercise, &run.value());
        d.scale = d.desc.expert_metrics;
      }
      d.runs.push_back(StoreResult(run.value()));
      d.durations_s.push_back(run.value().summary.end_time);
      ++out.runs;
      if (said)
        said("real run " + e.exercise.id + " " + std::filesystem::path(paths[i]).filename().string() + ": score " +
             [&] {
               char b[32];
               std::snprintf(b, sizeof b, "%.1f", run.value().score.score);
               return std::string(b);
             }() +
             (run.value().score.pass ? " pass" : " fail: " + run.value().score.fail_reason));
    }
    out.exercises.push_back(std::move(d));
  }
  return out;
}

}  // namespace app
