// Exercise runs (exercise_run.h): the World, the script player (or a recorded input log), the
// metrics engine and the replay record, one step at a time.
#include "cli/exercise_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "content/content.h"
#include "run/run_builder.h"
#include "sim/json_reader.h"
#include "sim/script.h"
#include "sim/script_player.h"

#ifndef IRSIM_CURRICULA_DIR
#define IRSIM_CURRICULA_DIR "curricula"
#endif
#ifndef IRSIM_BUILD_ID
#define IRSIM_BUILD_ID "unknown"
#endif

namespace app {

namespace {

constexpr double kSettle = 0.5;         // simulated seconds after the script ends (as simulate)
constexpr int kOpacityEvery = 10;       // steps between opacity reads (10 ms)
constexpr double kFrameRate = 30;       // display track (Hz)
constexpr double kCentrelineStep = 2e-3;  // display centreline spacing (unit: m)

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool SameInput(const sim::StepInput& a, const sim::StepInput& b) {
  for (int k = 0; k < sim::kMaxInstruments; ++k)
    if (a.instrument[k].push_velocity != b.instrument[k].push_velocity ||
        a.instrument[k].roll_rate != b.instrument[k].roll_rate)
      return false;
  const sim::ProcedureCommand &p = a.procedure, &q = b.procedure;
  return p.inject == q.inject && p.inject_slot == q.inject_slot && p.inject_mL == q.inject_mL &&
         p.inject_rate_mL_s == q.inject_rate_mL_s && p.stop_injection == q.stop_injection && p.fluoro == q.fluoro &&
         p.pulse_rate == q.pulse_rate && p.cine == q.cine && p.stop_cine == q.stop_cine && p.cine_fps == q.cine_fps &&
         p.cine_s == q.cine_s && p.carm == q.carm && p.lao_deg == q.lao_deg && p.cra_deg == q.cra_deg &&
         p.therapy_slot == q.therapy_slot && p.inflate == q.inflate && p.inflate_atm == q.inflate_atm &&
         p.inflate_s == q.inflate_s && p.deflate == q.deflate && p.deflate_s == q.deflate_s &&
         p.unsheathe == q.unsheathe && p.unsheathe_m == q.unsheathe_m && p.unsheathe_speed == q.unsheathe_speed;
}

/// An input log entry's insert, removal or start-state placement, in the World.
sim::Status ApplyEntry(sim::World& world, const assess::InputEntry& e) {
  if (e.kind == assess::InputEntry::Kind::Insert) return world.Insert(e.slot, e.device);
  if (e.kind == assess::InputEntry::Kind::Remove) return world.Remove(e.slot);
  if (sim::Status s = world.Insert(e.slot, e.device); !s) return s;
  return world.PlaceTo(e.slot, e.segment, e.into);
}

/// Segments opacified now: contrast at the segment's middle at least the opacified fraction of
/// the last injection's inlet fraction (ContrastDesc::opacified_fraction, 5 %).
void Opacity(const sim::World& world, const sim::VesselTreeDesc& tree, std::vector<uint8_t>& opaque,
             std::vector<uint8_t>* level) {
  const sim::ContrastModel& c = world.procedure().contrast();
  const sim::ContrastState& st = c.state();
  const int used = std::min(st.injections, static_cast<int>(st.log.size()));
  const double inlet = used > 0 ? st.log[used - 1].inlet_fraction : 0;
  const double threshold = c.desc().opacified_fraction * inlet;
  for (size_t s = 0; s < tree.segments.size(); ++s) {
    const double f = used > 0 ? c.FractionAt(static_cast<int>(s), 0.5 * sim::SegmentLengthMm(tree.segments[s]) * 1e-3) : 0;
    opaque[s] = used > 0 && f >= threshold && f > 0;
    if (level) (*level)[s] = static_cast<uint8_t>(std::clamp(inlet > 0 ? f / inlet : 0.0, 0.0, 1.0) * 255 + 0.5);
  }
}

assess::DisplayFrame Frame(const sim::World& world, const sim::StepOutput& out, const sim::VesselTreeDesc& tree) {
  assess::DisplayFrame f;
  f.t = static_cast<float>(out.time);
  for (int k = 0; k < sim::kMaxInstruments; ++k)
    f.depth[k] = out.instrument[k].present ? static_cast<float>(out.instrument[k].depth) : -1.f;
  f.lao_deg = static_cast<float>(out.procedure.lao_deg);
  f.cra_deg = static_cast<float>(out.procedure.cra_deg);
  f.fluoro = out.procedure.fluoro_on;
  f.cine = out.procedure.cine_on;
  f.injecting = out.procedure.injecting;
  const int n = world.node_count();
  if (n >= 2) {
    // resampled from the sheath end (node n-1) by arc length: the part already in place keeps
    // its samples from frame to frame while the tip advances
    const double total = world.node_u(n - 1);
    int i = n - 1;
    for (double s = 0; s <= total + 1e-9; s += kCentrelineStep) {
      const double u = total - s;  // arc from the tip
      while (i > 0 && world.node_u(i - 1) > u) --i;
      const int a = std::max(i - 1, 0), b = i;
      const double ua = world.node_u(a), ub = world.node_u(b);
      const double w = ub > ua ? (u - ua) / (ub - ua) : 0;
      const sim::Vec3 pa = world.node(a), pb = world.node(b);
      f.centreline.push_back({static_cast<float>(pa.x + w * (pb.x - pa.x)), static_cast<float>(pa.y + w * (pb.y - pa.y)),
                              static_cast<float>(pa.z + w * (pb.z - pa.z))});
    }
    const sim::Vec3 tip = world.node(0);
    f.centreline.push_back({static_cast<float>(tip.x), static_cast<float>(tip.y), static_cast<float>(tip.z)});
  }
  f.opacity.assign(tree.segments.size(), 0);
  std::vector<uint8_t> opaque(tree.segments.size());
  Opacity(world, tree, opaque, &f.opacity);
  return f;
}

}  // namespace

std::string CurriculaDir() {
  if (const char* env = std::getenv("IRSIM_CURRICULA"); env && *env) return env;
  return IRSIM_CURRICULA_DIR;
}

curricula::ContentIndex AppContentIndex(const sim::DeviceCatalog* catalog) {
  curricula::ContentIndex c;
  c.anatomy = [](const std::string& name) { return LoadAnatomyByName(name); };
  c.catalog = catalog;
  return c;
}

static sim::Result<sim::DeviceCatalog> Catalog() { return sim::LoadDeviceCatalog(DevicesDir()); }

sim::Result<std::vector<ExerciseEntry>> LoadExercises() {
  // a missing folder or a file is not "0 exercises valid"
  const std::string dir = CurriculaDir();
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    return sim::MakeError(sim::ErrorCode::NotFound,
                          dir + ": the curricula folder" + (std::getenv("IRSIM_CURRICULA") ? " ($IRSIM_CURRICULA)" : "") +
                              (std::filesystem::exists(dir, ec) ? " is not a folder" : " is not a folder: it does not exist"));
  auto catalog = Catalog();
  if (!catalog) return catalog.error();
  const curricula::ContentIndex index = AppContentIndex(&catalog.value());
  std::vector<ExerciseEntry> list;
  for (const std::string& path : curricula::ExerciseFiles(CurriculaDir())) {
    auto ex = curricula::LoadExercise(path, index);
    if (!ex) return ex.error();
    for (const ExerciseEntry& e : list)
      if (e.exercise.id == ex.value().id)
        return sim::MakeError(sim::ErrorCode::Invalid, path + ": $.id: exercise id '" + ex.value().id +
                                                           "' is also the id of " + e.path);
    list.push_back({path, std::move(ex.value())});
  }
  return list;
}

sim::Result<ExerciseEntry> FindExercise(const std::string& id_or_path) {
  if (id_or_path.find('/') != std::string::npos || id_or_path.ends_with(".json")) {
    auto catalog = Catalog();
    if (!catalog) return catalog.error();
    auto ex = curricula::LoadExercise(id_or_path, AppContentIndex(&catalog.value()));
    if (!ex) return ex.error();
    return ExerciseEntry{id_or_path, std::move(ex.value())};
  }
  auto all = LoadExercises();
  if (!all) return all.error();
  std::string known;
  for (ExerciseEntry& e : all.value()) {
    if (e.exercise.id == id_or_path) return std::move(e);
    known += (known.empty() ? "" : ", ") + e.exercise.id;
  }
  return sim::MakeError(sim::ErrorCode::NotFound, "no exercise '" + id_or_path + "' (known: " + known + ")");
}

std::string ExerciseContentSha256(const assess::Exercise& ex) {
  auto text = sim::ReadContentFile(ex.source);
  return text ? assess::Sha256Hex(text.value()) : "unreadable";
}

std::vector<assess::ExerciseDesc> ShippedExerciseDescs() {
  std::vector<assess::ExerciseDesc> out;
  if (auto all = LoadExercises())
    for (const auto& e : all.value()) out.push_back(StoreExerciseDesc(e.exercise));
  return out;
}

assess::ExerciseDesc StoreExerciseDesc(const assess::Exercise& ex, const ExerciseRunResult* expert) {
  assess::ExerciseDesc d;
  d.exercise_id = ex.id;
  d.content_sha256 = ExerciseContentSha256(ex);
  d.version = ex.version;
  d.title = ex.title;
  d.curriculum = ex.track == "pci" ? "PCI" : "Neuro";
  d.stage = 1;
  d.stage_name = ex.track;
  d.pass_score = ex.rubric.pass_mark;
  std::vector<std::string> ids;
  if (auto all = LoadExercises())
    for (const auto& e : all.value()) ids.push_back(e.exercise.id);
  for (const std::string& path : curricula::CurriculumFiles(CurriculaDir())) {
    auto c = curricula::LoadCurriculum(path, ids);
    if (!c) continue;
    for (const auto& t : c.value().tracks)
      for (size_t k = 0; k < t.stages.size(); ++k)
        if (std::find(t.stages[k].exercises.begin(), t.stages[k].exercises.end(), ex.id) != t.stages[k].exercises.end()) {
          d.curriculum = t.title;
          d.stage = static_cast<int>(k) + 1;
          d.stage_name = t.stages[k].title;
          if (k + 1 < t.stages.size()) d.passes_to_advance = t.stages[k + 1].unlock.passes_in_a_row;
        }
  }
  if (expert) {
    d.expert_score = expert->score.score;
    for (const char* key : {"fluoro_time_s", "contrast_mL", "max_tip_force_N", "procedure_time_s"})
      if (const assess::MetricValue* v = assess::FindValue(expert->summary, key)) d.expert_metrics.push_back({v->name, v->value, v->unit});
  }
  return d;
}

assess::AttemptResult StoreResult(const ExerciseRunResult& r) {
  assess::AttemptResult ar;
  ar.status = assess::AttemptStatus::Complete;
  ar.score = r.score.score;
  ar.pass = r.score.pass;
  for (const auto& m : r.summary.metrics) ar.metrics.push_back({m.name, m.value, m.unit});
  for (const auto& o : r.summary.objectives) {
    char b[64];
    std::snprintf(b, sizeof b, "met at %.1f s", o.t);
    ar.objectives.push_back({o.id, o.met, o.met ? b : (o.required ? "not met" : "not met (optional)")});
  }
  for (const auto& c : r.score.critical) ar.events.push_back({c.t, "Critical:" + c.kind, c.detail});
  for (const auto& e : r.summary.timeline)
    ar.events.push_back({e.t, e.kind, e.instrument + (e.segment.empty() ? "" : " in " + e.segment)});
  for (const auto& l : r.debrief) ar.events.push_back({r.summary.end_time, "Debrief", l});
  ar.record = assess::EncodeReplay(r.record);
  return ar;
}

sim::WorldDesc ExerciseWorldDesc(const assess::Exercise& ex) {
  sim::WorldDesc wd;
  wd.procedure.contrast.volume_limit_mL = ex.limits.contrast_mL;
  wd.procedure.contrast.injection_limit = ex.limits.injections;
  if (ex.limits.macd) {
    wd.patient_weight_kg = ex.patient_weight_kg;
    wd.creatinine_mg_dL = ex.creatinine_mg_dL;
  }
  return wd;
}

sim::Result<ExerciseRunResult> RunExercise(const assess::Exercise& ex, const std::string& script_path,
                                           const ExerciseRunOptions& options) {
  const std::string anatomy_name = ex.preset.empty() ? ex.anatomy : ex.anatomy + ":" + ex.preset;
  auto anatomy = LoadAnatomy(anatomy_name);
  if (!anatomy) return anatomy.error();
  auto catalog = Catalog();
  if (!catalog) return catalog.error();
  if (!ex.start_instruments.empty())
    return sim::MakeError(sim::ErrorCode::Invalid,
                          ex.source + ": $.start: a start with instruments in place is not playable yet (the script "
                                      "player cannot take over pre-placed slots)");

  const sim::WorldDesc wd = ExerciseWorldDesc(ex);

  // the script (checked against the exercise's devices) or the recorded input log
  std::optional<sim::ScriptPlayer> player;
  std::vector<std::string> slot_names;
  std::vector<sim::ScriptAction> places;
  if (!options.replay) {
    auto script = sim::LoadScript(script_path);
    if (!script) return script.error();
    for (const sim::ScriptAction& a : script.value().actions) {
      // the start state: place lines (LoadScript keeps them before any motion, at time 0)
      if (a.verb == sim::ActionVerb::Place) places.push_back(a);
      if ((a.verb == sim::ActionVerb::Insert || a.verb == sim::ActionVerb::Exchange || a.verb == sim::ActionVerb::Place) &&
          std::find(ex.devices.begin(), ex.devices.end(), a.device) == ex.devices.end())
        return sim::MakeError(sim::ErrorCode::Invalid, script_path + ":" + std::to_string(a.line) + ": device '" + a.device +
                                                           "' is not one the exercise allows (" + ex.source + ": $.devices)");
    }
    auto p = sim::ScriptPlayer::Create(script.value(), &catalog.value(), wd);
    if (!p) return p.error();
    player.emplace(std::move(p.value()));
    for (int k = 0; k < player->slot_count(); ++k) slot_names.push_back(player->name(k));
  } else {
    slot_names = options.replay->slot_names;
  }
  auto world_r = sim::World::Create(wd, anatomy.value().anatomy, &catalog.value());
  if (!world_r) return world_r.error();
  sim::World& world = *world_r.value();
  const sim::VesselTreeDesc& tree = anatomy.value().tree;

  ExerciseRunResult res;
  assess::ReplayRecord& rec = res.record;
  auto engine_r = assess::MetricsEngine::Create(ex, tree, slot_names);
  if (!engine_r) return engine_r.error();
  std::unique_ptr<assess::MetricsEngine> engine = std::move(engine_r.value());

  if (options.record) {
    auto text = sim::ReadContentFile(ex.source);
    if (!text) return text.error();
    rec.exercise_text = text.value();
  }
  rec.exercise_id = ex.id;
  rec.exercise_version = ex.version;
  rec.build_id = IRSIM_BUILD_ID;
  rec.dt = wd.dt;
  rec.anatomy = anatomy_name;
  rec.script = std::filesystem::path(script_path).filename().string();
  rec.slot_names = slot_names;

  sim::StepInput in, last_in;
  sim::StepOutput out;
  std::vector<uint8_t> opaque(tree.segments.size());
  const sim::DeviceDesc* held[sim::kMaxInstruments] = {};
  const int64_t max_steps = std::llround((sim::kMaxScriptTime + kSettle) / wd.dt);
  const int64_t settle = std::llround(kSettle / wd.dt);
  const int64_t hash_every = std::llround(1.0 / wd.dt);
  int64_t done_at = -1, step = 0;
  size_t next_input = 0;
  double next_frame = 0;
  int64_t last_journal = NowMs() - 1000;  // the first journal at the first step: even a short run has one
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = ThreadCpuSeconds();
  while (step < max_steps) {
    if (player) {
      if (done_at >= 0 && step >= done_at + settle) break;
      if (engine->time_up()) break;
      if (sim::Status s = player->Advance(world, in); !s) return s.error();
      // the start state's place lines (played in the first step, in file order), then the inserts
      // and removals the player made, into the log
      if (step == 0)
        for (const sim::ScriptAction& a : places) {
          const int k = player->SlotOf(a.instrument);
          rec.inputs.push_back({0, assess::InputEntry::Kind::Place, k, a.device, {}, a.segment, a.distance});
          held[k] = world.instrument(k).device;
        }
      for (int k = 0; k < sim::kMaxInstruments; ++k) {
        const sim::InstrumentState& st = world.instrument(k);
        const sim::DeviceDesc* now = st.present ? st.device : nullptr;
        if (now == held[k]) continue;
        if (held[k]) rec.inputs.push_back({step, assess::InputEntry::Kind::Remove, k, "", {}});
        if (now) rec.inputs.push_back({step, assess::InputEntry::Kind::Insert, k, now->id, {}});
        held[k] = now;
      }
      if (step == 0 || !SameInput(in, last_in)) rec.inputs.push_back({step, assess::InputEntry::Kind::Command, -1, "", in});
      last_in = in;
    } else {
      if (step >= options.replay->steps) break;
      const assess::InputLog& log = *options.replay->log;
      for (; next_input < log.size() && log[next_input].step == step; ++next_input) {
        const assess::InputEntry& e = log[next_input];
        sim::Status s = sim::Ok{};
        if (e.kind == assess::InputEntry::Kind::Command) in = e.input;
        else s = ApplyEntry(world, e);
        if (!s) return sim::MakeError(sim::ErrorCode::Invalid, "input log entry " + std::to_string(next_input) +
                                                                   " (step " + std::to_string(step) + "): " + s.error().message);
      }
      if (next_input < log.size() && log[next_input].step < step)
        return sim::MakeError(sim::ErrorCode::Invalid, "input log entry " + std::to_string(next_input) + " is out of step order");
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
    for (int e = 0; e < out.event_count && e < sim::kMaxEvents; ++e) {
      const sim::Event& ev = out.events[e];
      rec.events.push_back({step, static_cast<int>(ev.kind), ev.instrument, ev.time, ev.segment, ev.force, ev.value});
    }
    const bool read_opacity = step % kOpacityEvery == 0;
    if (read_opacity) Opacity(world, tree, opaque, nullptr);
    engine->Feed(out, read_opacity ? std::span<const uint8_t>(opaque) : std::span<const uint8_t>(),
                 world.procedure().stents());
    if (step % hash_every == 0) rec.hashes.push_back({step, world.StateHash()});
    if (options.record && out.time + 1e-9 >= next_frame) {
      next_frame += 1.0 / kFrameRate;
      rec.frames.push_back(Frame(world, out, tree));
    }
    if (options.journal && NowMs() - last_journal >= 1000) {
      last_journal = NowMs();
      rec.steps = step;
      rec.summary = engine->Summary();
      options.journal(rec.summary, assess::EncodeReplay(rec));
    }
  }
  if (rec.hashes.empty() || rec.hashes.back().step != step) rec.hashes.push_back({step, world.StateHash()});
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.cpu_time_s = ThreadCpuSeconds() - cpu0;
  res.steps = step;
  res.summary = engine->Summary();
  res.score = assess::Score(res.summary, ex.rubric);
  res.debrief = assess::Debrief(ex, res.summary, res.score);
  rec.steps = step;
  rec.summary = res.summary;
  rec.score = res.score.score;
  rec.pass = res.score.pass;
  rec.fail_reason = res.score.fail_reason;
  return res;
}

}  // namespace app

namespace app {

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
  auto anatomy = LoadAnatomy(record.anatomy);
  if (!anatomy) return anatomy.error();
  r->anatomy_ = anatomy.value().anatomy;
  auto catalog = Catalog();
  if (!catalog) return catalog.error();
  r->catalog_ = std::make_unique<sim::DeviceCatalog>(std::move(catalog.value()));
  sim::WorldDesc wd = ExerciseWorldDesc(exercise);
  wd.dt = record.dt;
  auto world = sim::World::Create(wd, r->anatomy_, r->catalog_.get());
  if (!world) return world.error();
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
