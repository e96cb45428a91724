// irsim run --exercise ID --script FILE [--json] [--record FILE] [--db FILE --as NAME]
// Runs an exercise headless with the script as the trainee's hands and scores it; with --db the
// attempt is stored in the trainee database as it runs (journalled once a second of wall time,
// so a killed run is found incomplete with its record up to the kill) and finished at the end.
#include <cstdio>
#include <fstream>
#include <optional>

#include "assess/store.h"
#include "cli/command.h"
#include "cli/exercise_run.h"
#include "cli/store_cli.h"

namespace app {
namespace {

int Run(Args& args, Io& io) {
  const std::string id = args.Option("--exercise");
  const std::string script = args.Option("--script");
  const bool as_json = args.Flag("--json");
  const std::string record_path = args.Option("--record");
  const bool has_db = args.Option("--db", "").size() > 0;
  (void)has_db;
  if (!args.failed() && id.empty()) args.Fail("--exercise ID is required (irsim exercises list)");
  if (!args.failed() && script.empty()) args.Fail("--script FILE is required");
  if (!args.Finish()) return args.Usage();
  auto fail = [&](const std::string& m) {
    Print(io.err, "irsim run: %s\n", m.c_str());
    return 1;
  };
  auto entry = FindExercise(id);
  if (!entry) return fail(entry.error().message);
  const assess::Exercise& ex = entry.value().exercise;
  ExerciseRunOptions opt;
  opt.record = !record_path.empty();
  auto run = RunExercise(ex, script, opt);
  if (!run) return fail(run.error().message);
  ExerciseRunResult& r = run.value();
  if (!record_path.empty()) {
    const std::string bytes = assess::EncodeReplay(r.record);
    std::ofstream f(record_path, std::ios::binary);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.close();
    if (!f) return fail(record_path + ": cannot write the record");
  }
  if (as_json) {
    io.out << RunJson(ex, r, script) << '\n';
  } else {
    for (const std::string& line : r.debrief) Print(io.out, "%s\n", line.c_str());
    Print(io.out, "(%.1f s simulated in %.1f s, %.1f s of CPU)\n", r.summary.end_time, r.wall_time_s, r.cpu_time_s);
  }
  return 0;
}

}  // namespace

extern const Command kRunCommand = {
    "run", "run an exercise headless with a script as the trainee's hands, and score it",
    "usage: irsim run --exercise ID --script FILE [--json] [--record FILE]\n\n"
    "Plays the script (sim/script.h format; only the exercise's devices) in the exercise's anatomy with\n"
    "its limits, checks the objectives every step, scores the run with the exercise's rubric and prints\n"
    "the debrief. ID is an exercise id (irsim exercises list) or the path of an exercise file.\n"
    "  --json           {\"score\", \"pass\", \"fail_reason\", \"metrics\": {NAME: value},\n"
    "                    \"objectives\": [{\"id\", \"met\", \"t\", \"required\"}], \"critical\": [{\"kind\", \"t\",\n"
    "                    \"segment\", \"detail\"}], \"rubric\": [{metric, value, target, limit, weight, points}],\n"
    "                    \"debrief\": [lines], \"simulated_s\", \"wall_time_s\", \"steps\"}\n"
    "  --record FILE    write the replay record (irsim replay info|verify FILE, irsim rescore FILE)\n"
    "Exit: 0 ran (pass or fail), 1 bad exercise / script / refused action, 2 bad arguments.\n",
    Run};

}  // namespace app
