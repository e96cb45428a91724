// `irsim user add|list|passwd|unlock|deactivate|reactivate|role|import`: the trainee database's
// accounts from the command line, for scripts and for sites without a display (the users screen
// does the same in the window). The acting user's password is the first line of standard input,
// a new password the next: never an argument, which other users could read in the process list.
#include <ctime>
#include <optional>
#include <string>

#include "cli/store_cli.h"
#include "session/accounts.h"
#include "sim/script.h"

namespace {

using app::Fail;

const char* const kSubs = "add, list, passwd, unlock, deactivate, reactivate, role or import";

std::string Flags(const assess::UserInfo& u, int64_t now_ms) {
  std::string f;
  if (!u.has_password) f += " (no password)";
  if (u.must_change_password) f += " (one-time password)";
  if (now_ms < u.locked_until_ms) f += " (locked)";
  if (u.deactivated) f += " (deactivated)";
  return f;
}

int List(assess::Store& s, const assess::Actor& actor, app::Io& io) {
  auto l = s.ListUsers(actor);
  if (!l) return Fail("user", l.error().message);
  for (const auto& u : *l) app::Print(io.out, "%s %s%s\n", u.name.c_str(), assess::RoleName(u.role), Flags(u, app::WallMs()).c_str());
  return 0;
}

// an admin resets NAME's password (one-time: NAME chooses their own at next login), or NAME changes their own
int Passwd(assess::Store& s, const assess::Actor& actor, const std::string& name, app::Io& io) {
  std::string pw;
  if (!app::ReadSecretLine(&pw)) return Fail("user", "expected the new password of '" + name + "' on the second line of standard input");
  const bool own = actor.name == name;
  if (auto st = s.SetPassword(actor, name, pw, /*must_change=*/!own); !st) return Fail("user", st.error().message);
  if (own) app::Print(io.out, "changed the password of %s\n", name.c_str());
  else app::Print(io.out, "reset the password of %s: it is one-time, %s chooses their own at next login\n", name.c_str(), name.c_str());
  return 0;
}

int Import(assess::Store& s, const assess::Actor& actor, const std::string& csv, const std::string& passwords,
           bool create_cohorts, app::Io& io) {
  const std::string out = passwords.empty() ? app::DefaultPasswordsPath(csv) : passwords;
  auto r = app::ImportUsersFile(s, actor, csv, out, create_cohorts);
  if (!r) return Fail("user", r.error().message);
  if (!r->problems.empty()) {
    for (const auto& p : r->problems) app::Print(io.err, "irsim user: %s:%d: %s\n", csv.c_str(), p.line, p.reason.c_str());
    return Fail("user", csv + ": " + std::to_string(r->problems.size()) + " bad row" + (r->problems.size() == 1 ? "" : "s") +
                            "; nothing was imported");
  }
  std::string made;
  for (const auto& c : r->cohorts_created) made += (made.empty() ? "" : ", ") + c;
  app::Print(io.out, "imported %zu users from %s%s; their one-time passwords are in %s (mode 0600: only you can read it); "
                     "each chooses their own at first login\n",
             r->users.size(), csv.c_str(), made.empty() ? "" : (" (cohorts created: " + made + ")").c_str(), out.c_str());
  return 0;
}

int UserRun(app::Args& args, app::Io& io) {
  const std::string sub = args.Positional(std::string("subcommand (") + kSubs + ")");
  const bool named = sub == "add" || sub == "passwd" || sub == "unlock" || sub == "deactivate" || sub == "reactivate" ||
                     sub == "role";
  const std::string name = named ? args.Positional("user name") : sub == "import" ? args.Positional("FILE.csv") : "";
  const std::string role_s = args.Option("--role");
  const std::string cohort = args.Option("--cohort");
  const bool one_time = args.Flag("--one-time");
  const std::string passwords = args.Option("--passwords");
  const bool create_cohorts = args.Flag("--create-cohorts");
  // passwd without --as: the user changes their own
  const std::string as = args.Option("--as", sub == "passwd" ? name : "");
  const std::string db = app::DbPathOption(args);
  if (!args.Finish()) return args.Usage();
  if (!named && sub != "list" && sub != "import") {
    args.Fail("unknown subcommand " + sim::QuoteToken(sub) + " (" + kSubs + ")");
    return args.Usage();
  }
  assess::Role role = assess::Role::Trainee;
  if ((sub == "add" || sub == "role") && !assess::ParseRole(role_s, &role)) {
    args.Fail("--role needs trainee, instructor, director or admin, got '" + role_s + "'");
    return args.Usage();
  }
  std::optional<assess::Store> s;
  assess::Actor actor;
  if (int rc = app::OpenAs("user", db, as, &s, &actor)) return rc;
  if (sub == "list") return List(*s, actor, io);
  if (sub == "passwd") return Passwd(*s, actor, name, io);
  if (sub == "import") return Import(*s, actor, name, passwords, create_cohorts, io);
  if (sub == "unlock") {
    auto r = s->UnlockUser(actor, name, app::WallMs());
    if (!r) return Fail("user", r.error().message);
    app::Print(io.out, *r ? "unlocked %s\n" : "%s was not locked (its failed-login count is cleared)\n", name.c_str());
    return 0;
  }
  if (sub == "deactivate" || sub == "reactivate") {
    if (auto st = s->SetActive(actor, name, sub == "reactivate"); !st) return Fail("user", st.error().message);
    app::Print(io.out, sub == "reactivate" ? "reactivated %s\n" : "deactivated %s: they cannot log in; their attempts are kept\n",
               name.c_str());
    return 0;
  }
  if (sub == "role") {
    if (auto st = s->SetRole(actor, name, role); !st) return Fail("user", st.error().message);
    app::Print(io.out, "%s is now %s\n", name.c_str(), assess::RoleName(role));
    return 0;
  }
  std::string pw;
  if (!app::ReadSecretLine(&pw)) return Fail("user", "expected the new user's password on the second line of standard input");
  auto id = s->AddUser(actor, name, role, pw, cohort, one_time);  // one transaction: a refused cohort adds no user
  if (!id) return Fail("user", id.error().message);
  app::Print(io.out, "added %s as %s%s%s\n", name.c_str(), assess::RoleName(role), cohort.empty() ? "" : (" in " + cohort).c_str(),
             one_time ? " (one-time password: they choose their own at first login)" : "");
  return 0;
}

// `irsim audit`: the audit log as a table, filtered as the audit screen filters it
int AuditRun(app::Args& args, app::Io& io) {
  assess::AuditFilter f;
  f.actor = args.Option("--user");
  f.action = args.Option("--action");
  f.target = args.Option("--target");
  const std::string from = args.Option("--from"), to = args.Option("--to");
  f.limit = static_cast<int>(args.Integer("--limit", f.limit, 1, 1000000));
  const std::string as = args.Option("--as");
  const std::string db = app::DbPathOption(args);
  if (!args.Finish()) return args.Usage();
  if (auto st = app::SetAuditDates(from, to, &f); !st) {
    args.Fail(st.error().message);
    return args.Usage();
  }
  std::optional<assess::Store> s;
  assess::Actor actor;
  if (int rc = app::OpenAs("audit", db, as, &s, &actor)) return rc;
  auto rows = s->ReadAudit(actor, f);
  if (!rows) return Fail("audit", rows.error().message);
  for (const auto& r : *rows) {
    const time_t t = static_cast<time_t>(r.at_ms / 1000);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char when[32];
    std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", &tm);
    app::Print(io.out, "%s\t%s\t%s\t%s\n", when, r.actor.c_str(), r.action.c_str(), r.target.c_str());
  }
  return 0;
}

}  // namespace

namespace app {

extern const Command kAuditCommand = {"audit", "the audit log: who viewed, exported or changed what, when (director or admin)",
              "usage: irsim audit [--user NAME] [--action ACTION] [--target TEXT] [--from YYYY-MM-DD] [--to YYYY-MM-DD]\n"
              "                   [--limit N] --as NAME [--db FILE]\n"
              "One entry a line, newest first: time (UTC), who, action, what (tab-separated). --user and\n"
              "--action match exactly (login, login-failed, view, replay, export, add-user, import-users,\n"
              "reset-password, unlock, deactivate, ...), --target a part of what was acted on (any case),\n"
              "--to includes its day; --limit (default 2000) the newest entries. The acting user's password\n"
              "on standard input.\n",
              AuditRun};

extern const Command kUserCommand = {"user", "manage the users of the trainee database (admin; passwd: anyone's own)",
              "usage: irsim user add NAME --role trainee|instructor|director|admin [--cohort NAME] [--one-time] --as ADMIN [--db FILE]\n"
              "       irsim user list --as ADMIN [--db FILE]\n"
              "       irsim user passwd NAME [--as ADMIN] [--db FILE]\n"
              "       irsim user unlock|deactivate|reactivate NAME --as ADMIN [--db FILE]\n"
              "       irsim user role NAME --role ROLE --as ADMIN [--db FILE]\n"
              "       irsim user import FILE.csv [--passwords OUT] [--create-cohorts] --as ADMIN [--db FILE]\n"
              "Standard input: the acting user's password, then (add, passwd) the new password, one a line.\n"
              "passwd: without --as, NAME changes their own password (the current one first); an admin's\n"
              "  --as resets it to a one-time password NAME must change at next login.\n"
              "unlock: clears a lock after failed logins. deactivate: NAME cannot log in (attempts kept).\n"
              "import: rows 'name,role,cohort' (an optional header line; an empty cohort is none). Every bad\n"
              "  row is refused with its line and reason and then nothing is imported; else every user gets a\n"
              "  random one-time password, written to OUT (default FILE.csv.passwords; a new file, mode 0600).\n"
              "  A cohort that does not exist is refused unless --create-cohorts.\n"
              "--one-time (add): the password given is one-time (the user chooses their own at first login).\n",
              UserRun};

}  // namespace app
