// irsim exercises list | show ID | check: the exercises of the curricula folder (validated on load).
#include <cstdio>
#include <map>

#include "assess/progression.h"
#include "cli/command.h"
#include "cli/exercise_run.h"
#include "content/content.h"
#include "session/shipped.h"
#include "sim/anatomy.h"
#include "sim/script.h"
#include "sim/script_perturb.h"

namespace app {
namespace {

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

void Show(std::ostream& out, const ExerciseEntry& e) {
  const assess::Exercise& x = e.exercise;
  Print(out, "%s (version %d): %s\n", x.id.c_str(), x.version, x.title.c_str());
  Print(out, "track %s, anatomy %s%s%s, patient %s kg, creatinine %s mg/dL\n", x.track.c_str(), x.anatomy.c_str(),
        x.preset.empty() ? "" : ":", x.preset.c_str(), Num(x.patient_weight_kg).c_str(), Num(x.creatinine_mg_dL).c_str());
  Print(out, "\nBriefing:\n  %s\n", x.briefing.c_str());
  // the start state: where every attempt begins (an empty one: nothing inserted yet)
  Print(out, "\nStart:\n");
  if (x.start.empty()) Print(out, "  nothing inserted: every instrument enters at the access sheath\n");
  for (const auto& s : x.start)
    Print(out, "  %-8s %s, its tip %s mm into the %s\n", s.name.c_str(), s.device.c_str(),
          Num(s.depth_mm).c_str(), s.segment.c_str());
  for (const auto& f : x.start_flaps)
    Print(out, "  a type %s dissection flap in the %s, %s mm long from %s mm\n", f.type_c ? "C" : "B", f.segment.c_str(),
          Num(f.length_mm).c_str(), Num(f.from_mm).c_str());
  Print(out, "\nDevices:");
  for (const auto& d : x.devices) Print(out, " %s", d.c_str());
  Print(out, "\n\nObjectives:\n");
  for (const auto& o : x.objectives) {
    Print(out, "  %-16s %-7s", o.id.c_str(), assess::ObjectiveKindName(o.kind));
    if (!o.instrument.empty()) Print(out, " %s", o.instrument.c_str());
    for (size_t i = 0; i < o.segments.size(); ++i) Print(out, "%s%s", i ? ", " : " in ", o.segments[i].c_str());
    if (!o.lesion.empty()) Print(out, " lesion %s", o.lesion.c_str());
    if (o.kind == assess::ObjectiveKind::Stent) Print(out, ", covering at least %s %%", Num(o.coverage_pct).c_str());
    if (o.kind == assess::ObjectiveKind::Engage && o.hold_s > 0) Print(out, ", held %s s", Num(o.hold_s).c_str());
    if (!o.view.empty()) Print(out, ", C-arm within %s deg of %s", Num(o.tolerance_deg).c_str(), o.view.c_str());
    for (size_t i = 0; i < o.from.size(); ++i) Print(out, "%s%s", i ? ", " : ", injected from ", o.from[i].c_str());
    if (o.when == assess::ObjectiveDesc::When::BeforeTherapy) Print(out, ", before the first inflation (baseline)");
    if (o.when == assess::ObjectiveDesc::When::AfterStent) Print(out, ", after the stent is deployed (final)");
    if (!o.before.empty()) Print(out, ", started before %s is met (a roadmap)", o.before.c_str());
    Print(out, "%s\n", o.required ? "" : " (optional)");
  }
  Print(out, "\nLimits:");
  if (x.limits.macd) Print(out, " contrast: MACD (5 mL x kg / creatinine, at most 300 mL)");
  if (x.limits.contrast_mL > 0) Print(out, " contrast %s mL", Num(x.limits.contrast_mL).c_str());
  if (x.limits.injections > 0) Print(out, ", %d injections", x.limits.injections);
  if (x.limits.fluoro_s > 0) Print(out, ", fluoroscopy %s s", Num(x.limits.fluoro_s).c_str());
  if (x.limits.procedure_s > 0) Print(out, ", procedure %s s", Num(x.limits.procedure_s).c_str());
  Print(out, "\n\nRubric (pass mark %s; critical errors fail:", Num(x.rubric.pass_mark).c_str());
  for (const auto& c : x.rubric.critical) Print(out, " %s", c.c_str());
  Print(out, ")\n");
  for (const auto& m : x.rubric.metrics)
    Print(out, "  %-26s target %-8s limit %-8s weight %s%s%s%s%s\n", m.metric.c_str(), Num(m.target).c_str(),
          Num(m.limit).c_str(), Num(m.weight).c_str(), m.critical.empty() ? "" : ", over the limit: ",
          m.critical.c_str(), m.minimum >= 0 ? ", fails below " : "", m.minimum >= 0 ? Num(m.minimum).c_str() : "");
  Print(out, "\nHints (shown on request in the window, in order; each taken costs its points):\n");
  if (x.hints.empty()) Print(out, "  none\n");
  for (size_t i = 0; i < x.hints.size(); ++i)
    Print(out, "  %zu. (%s points) %s\n", i + 1, Num(x.hints[i].cost_points).c_str(), x.hints[i].text.c_str());
}

// what an exercise needs beyond the repository: an imported anatomy's wall in the shared data
// folder (docs/real_anatomy.md); "" when nothing
std::string Requirement(const assess::Exercise& x, std::map<std::string, std::string>& cache) {
  auto [at, fresh] = cache.emplace(x.anatomy, "");
  if (!fresh) return at->second;
  auto tree = LoadAnatomyByName(x.anatomy);
  if (!tree || !sim::NeedsSharedData(tree.value())) return "";
  auto where = sim::ResolveAnatomyRelative(tree->wall, tree->wall.file);
  at->second = std::string("  [needs the shared real data: ") + (where ? "found" : "absent, running it is refused") + "]";
  return at->second;
}

// by track and stage, as the curricula files order them, each stage with its unlock rule in the
// progression function's words; then any exercise no curriculum names
void List(std::ostream& out, const std::vector<ExerciseEntry>& all) {
  std::vector<std::string> ids;
  for (const auto& e : all) ids.push_back(e.exercise.id);
  std::vector<assess::CurriculumRules> rules;
  for (const auto& path : curricula::CurriculumFiles(CurriculaDir()))
    if (auto c = curricula::LoadCurriculum(path, ids)) rules.push_back(CurriculumRulesOf(c.value(), all));
    else Print(out, "(%s)\n", c.error().message.c_str());
  std::map<std::string, bool> placed;
  std::map<std::string, std::string> needs;
  const assess::Progress map = assess::ComputeProgress(rules, {});
  for (const assess::TrackProgress& t : map.tracks) {
    Print(out, "%s track (%s, curriculum %s)\n", t.title.c_str(), t.track_id.c_str(), t.curriculum.c_str());
    for (size_t k = 0; k < t.stages.size(); ++k) {
      const assess::StageProgress& s = t.stages[k];
      Print(out, "  stage %zu: %s (%s)\n", k + 1, s.title.c_str(), s.rule.c_str());
      for (const assess::ExerciseProgress& x : s.exercises) {
        placed[x.exercise_id] = true;
        int version = 0;
        for (const auto& e : all)
          if (e.exercise.id == x.exercise_id) version = e.exercise.version;
        std::string need;
        for (const auto& e : all)
          if (e.exercise.id == x.exercise_id) need = Requirement(e.exercise, needs);
        Print(out, "    %-28s v%-3d %s%s\n", x.exercise_id.c_str(), version, x.title.c_str(), need.c_str());
      }
    }
  }
  bool header = false;
  for (const auto& e : all) {
    if (placed.count(e.exercise.id)) continue;
    if (!header) Print(out, "in no curriculum (optional practice)\n");
    header = true;
    Print(out, "    %-28s v%-3d %-6s %s%s\n", e.exercise.id.c_str(), e.exercise.version, e.exercise.track.c_str(),
          e.exercise.title.c_str(), Requirement(e.exercise, needs).c_str());
  }
}

int Run(Args& args, Io& io) {
  const std::string verb = args.Positional("a verb: list, show ID, perturb ID KIND or check");
  std::string id, kind_name;
  if (!args.failed() && (verb == "show" || verb == "perturb")) id = args.Positional("the exercise ID");
  if (!args.failed() && verb == "perturb") kind_name = args.Positional("the perturbation KIND");
  const int64_t site = verb == "perturb" ? args.Integer("--site", -1, -1, 1000) : -1;
  if (!args.failed() && verb != "list" && verb != "show" && verb != "check" && verb != "perturb")
    args.Fail("unknown verb '" + verb + "' (list, show ID, perturb ID KIND, check)");
  if (!args.Finish()) return args.Usage();
  if (verb == "perturb") {
    auto kind = sim::ParsePerturbKind(kind_name);
    auto e = kind ? FindExercise(id) : sim::Result<ExerciseEntry>(kind.error());
    auto text = e ? PerturbedExpert(e.value(), kind.value(), static_cast<int>(site)) : sim::Result<std::string>(e.error());
    if (!text) {
      Print(io.err, "irsim exercises: %s\n", text.error().message.c_str());
      return 1;
    }
    Print(io.out, "%s", text.value().c_str());
    return 0;
  }
  if (verb == "show") {
    auto e = FindExercise(id);
    if (!e) {
      Print(io.err, "irsim exercises: %s\n", e.error().message.c_str());
      return 1;
    }
    Show(io.out, e.value());
    return 0;
  }
  auto all = LoadExercises();
  if (!all) {
    Print(io.err, "irsim exercises: %s\n", all.error().message.c_str());
    return 1;
  }
  if (verb == "check") {
    std::vector<std::string> ids;
    for (const auto& e : all.value()) ids.push_back(e.exercise.id);
    int n = 0;
    std::map<std::string, std::string> file_of;  // curriculum id -> its file: two files, one id, is refused
    for (const auto& path : curricula::CurriculumFiles(CurriculaDir())) {
      auto c = curricula::LoadCurriculum(path, ids);
      if (!c) {
        Print(io.err, "irsim exercises: %s\n", c.error().message.c_str());
        return 1;
      }
      if (auto [at, fresh] = file_of.emplace(c.value().id, path); !fresh) {
        Print(io.err, "irsim exercises: %s: $.id: curriculum id %s is also the id of %s\n", path.c_str(),
              sim::QuoteToken(c.value().id).c_str(), at->second.c_str());
        return 1;
      }
      ++n;
    }
    Print(io.out, "%zu exercises and %d curricula valid\n", all.value().size(), n);
    return 0;
  }
  List(io.out, all.value());
  return 0;
}

}  // namespace

extern const Command kExercisesCommand = {
    "exercises", "list the exercises, show one (briefing, objectives, limits, rubric), check every file",
    "usage: irsim exercises list | show ID | perturb ID KIND [--site N] | check\n\n"
    "  list       by track and stage (each stage with its unlock rule), one exercise a line: id,\n"
    "             version, title; then any exercise no curriculum names\n"
    "  show ID    its briefing, start state, devices, objectives, limits, rubric and hints\n"
    "  perturb ID KIND   the expert script played by another hand (sim/script_perturb.h): KIND is\n"
    "             slow, fast (push/pull x0.7, x1.4), hold-short, hold-long (holds -+30 %),\n"
    "             roll-less, roll-more (rolls -+15 deg) or pullback (an extra 5 mm pull-back and\n"
    "             re-advance after push line --site N, default the last); run it with irsim run\n"
    "  check      loads every exercise and curriculum file through the validator\n"
    "The files are curricula/exercises/*.json and curricula/*.curriculum.json ($IRSIM_CURRICULA\n"
    "overrides the folder). Exit: 0 ok, 1 a file refused (file: JSON path: reason), 2 bad arguments.\n",
    Run};

}  // namespace app
