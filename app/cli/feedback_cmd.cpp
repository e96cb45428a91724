// irsim feedback add --attempt N [--at S] --text "..." --as NAME [--db F]: an instructor's
// comment on an attempt, optionally at a time of its replay (the player shows it as a marker on
// the timeline; the trainee sees it on their home and debrief). The store's access rules decide
// (an instructor of the trainee's cohort, a director or an admin).
#include <cmath>
#include <optional>

#include "cli/store_cli.h"

namespace app {
namespace {

int Feedback(Args& args, Io& io) {
  const std::string verb = args.Positional("a verb: add");
  const std::string as = args.Option("--as");
  const std::string text = args.Option("--text");
  const double attempt = args.Number("--attempt", 0);
  const bool has_at = args.HasOption("--at");
  const double at = args.Number("--at", -1);
  const std::string db = DbPathOption(args);
  if (!args.failed() && verb != "add") args.Fail("unknown verb " + sim::QuoteToken(verb) + " (add)");
  if (!args.failed() && !(attempt >= 1 && attempt <= 9.0e15 && attempt == std::floor(attempt)))
    args.Fail("--attempt N is required: the attempt's number (irsim attempts list)");
  if (!args.failed() && has_at && !(std::isfinite(at) && at >= 0)) args.Fail("--at S must be a replay time in seconds, >= 0");
  if (!args.failed() && text.find_first_not_of(" \t") == std::string::npos) args.Fail("--text \"...\" is required (the comment)");
  if (!args.failed() && as.empty()) args.Fail("--as NAME is required (the acting user; password on standard input)");
  if (!args.Finish()) return args.Usage();
  std::optional<assess::Store> store;
  assess::Actor actor;
  if (int rc = OpenAs("feedback", db, as, &store, &actor)) return rc;
  const int64_t id = static_cast<int64_t>(attempt);
  if (auto st = store->AddFeedback(actor, id, text, WallMs(), has_at ? at : -1); !st) return Fail("feedback", st.error().message);
  if (has_at) Print(io.out, "feedback on attempt %lld at %.1f s of its replay, by %s\n", static_cast<long long>(id), at, as.c_str());
  else Print(io.out, "feedback on attempt %lld, by %s\n", static_cast<long long>(id), as.c_str());
  return 0;
}

}  // namespace

extern const Command kFeedbackCommand = {"feedback", "an instructor's comment on an attempt, optionally at a replay time",
              "usage: irsim feedback add --attempt N [--at S] --text \"...\" --as NAME [--db FILE]\n\n"
              "Stores a comment on attempt N (irsim attempts list); --at S ties it to S seconds of the attempt's\n"
              "replay (within the attempt), shown as a marker on the replay player's timeline. The trainee sees it\n"
              "on their home and debrief. Allowed for an instructor of the trainee's cohort, a director or an\n"
              "admin; the password on standard input.\n",
              Feedback};

}  // namespace app
