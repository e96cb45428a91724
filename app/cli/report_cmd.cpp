// `irsim report --cohort NAME --format csv|pdf --out FILE [--from DATE --to DATE]`: the cohort
// report (assess/report.h) as the acting user, who must be one of the cohort's instructors, a
// program director or an admin; the export is written to the audit log.
#include <cstdio>
#include <string>

#include "assess/report.h"
#include "cli/store_cli.h"

namespace {

int ReportRun(app::Args& args, app::Io& io) {
  const std::string cohort = args.Option("--cohort");
  const std::string format = args.Option("--format", "pdf");
  const std::string out = args.Option("--out");
  const std::string from = args.Option("--from");
  const std::string to = args.Option("--to");
  const std::string as = args.Option("--as");
  const std::string db = app::DbPathOption(args);
  if (!args.Finish()) return args.Usage();
  if (cohort.empty() || out.empty()) {
    args.Fail("needs --cohort NAME and --out FILE");
    return args.Usage();
  }
  if (format != "csv" && format != "pdf") {
    args.Fail("--format needs csv or pdf, got '" + format + "'");
    return args.Usage();
  }
  auto range = assess::ParseDateRange(from, to, "--from", "--to");  // --to is inclusive: the whole day
  if (!range) {
    args.Fail(range.error().message);
    return args.Usage();
  }
  const int64_t from_ms = range->from_ms, to_ms = range->to_ms;
  // refused before the store is opened: a refused export is not in the audit log as one
  if (auto st = assess::CheckReportDestination(out); !st) return app::Fail("report", st.error().message);
  std::optional<assess::Store> s;
  assess::Actor actor;
  if (int rc = app::OpenAs("report", db, as, &s, &actor)) return rc;
  auto d = s->ReadCohort(actor, cohort, from_ms, to_ms, format + " report to " + out);
  if (!d) return app::Fail("report", d.error().message);
  auto st = format == "csv" ? assess::WriteCohortCsv(*d, out) : assess::WriteCohortPdf(*d, out);
  if (!st) return app::Fail("report", st.error().message);
  app::Print(io.out, "wrote %s: cohort %s, %zu trainees, %zu attempts\n", out.c_str(), cohort.c_str(), d->trainees.size(),
              d->attempts.size());
  return 0;
}

}  // namespace

namespace app {

extern const Command kReportCommand = {"report", "cohort report as CSV or PDF",
              "usage: irsim report --cohort NAME --format csv|pdf --out FILE [--from YYYY-MM-DD] [--to YYYY-MM-DD]\n"
              "                    --as NAME [--db FILE]\n"
              "CSV: one row per attempt (trainee, exercise, version, date, duration, score, pass, each metric).\n"
              "PDF: cohort summary, progress through the stages, learning curves against the expert benchmark,\n"
              "proficiency status, the exercises where the cohort struggles most. The acting user's password\n"
              "on standard input; only the cohort's instructors, a program director or an admin may.\n",
              ReportRun};

}  // namespace app
