// irsim ui-drive --events FILE [--db F] [--out DIR] [--realtime]: plays a file of user actions
// on the application offscreen (OSMesa) and exits non-zero at the first expectation that fails.
// One action a line ('#' starts a comment):
//   click "LABEL"        the button or field whose label the user reads
//   type "TEXT"          into the focused field
//   key KEY [for S s]    press (or hold) a key, or a chord (F+Shift+Up)
//   wait S s             let the clock run
//   expect "TEXT"        the text is on screen
//   expect-not "TEXT"    the text is not on screen
//   snapshot NAME        the screen as DIR/NAME.png
//   hint                 the exercise screen's "Hint (-N points)" button: the next hint, at its cost
//   expect-order "A" "B" both on screen, A before B (a sorted table)
//   open "SCREEN" ["ARG"] the screen as a link to it would open it (what a role may not open is
//                        refused by the screen, as for a stale or forged link): cohorts, dashboard,
//                        export, users, audit, trainee "NAME"
//   drag-piece "P" home | by DX DY | through "Q"   the jigsaw: drag piece P by the mouse
//   click-piece "P"      the jigsaw: click on piece P
#include <imgui.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli/command.h"
#include "platform/backend.h"
#include "ui/jigsaw_screen.h"
#include "ui/screens/driver.h"
#include "ui/screens/screens.h"

namespace app {
namespace {

struct ImGuiScope {
  ImGuiScope() {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::StyleColorsDark();
  }
  ~ImGuiScope() { ImGui::DestroyContext(); }
};

// "quoted text" at the start of `rest`; false when it is not quoted
bool Quoted(const std::string& rest, std::string* out, std::string* tail) {
  const size_t a = rest.find_first_not_of(' ');
  if (a == std::string::npos || rest[a] != '"') return false;
  std::string s;
  size_t i = a + 1;
  for (; i < rest.size() && rest[i] != '"'; ++i) {
    if (rest[i] == '\\' && i + 1 < rest.size()) ++i;
    s += rest[i];
  }
  if (i >= rest.size()) return false;
  *out = s;
  *tail = rest.substr(i + 1);
  return true;
}

// "S s" (seconds); false when not a number followed by s
bool Seconds(const std::string& text, double* s) {
  std::istringstream in(text);
  std::string unit;
  if (!(in >> *s) || !(in >> unit) || unit != "s" || !(*s >= 0 && *s <= 3600)) return false;
  std::string extra;
  return !(in >> extra);
}

// `open "SCREEN" ["ARG"]`: a staff screen opened as its link would (the screen applies the rules)
sim::Status OpenByName(AppState& app, Router& go, const std::string& screen, const std::string& arg) {
  if (!go.actor) return sim::MakeError(sim::ErrorCode::Invalid, "open \"" + screen + "\": nobody is logged in");
  if (screen == "cohorts") OpenCohorts(app, go);
  else if (screen == "dashboard") OpenDashboard(app, go);
  else if (screen == "export") OpenExport(app, go);
  else if (screen == "users") OpenUsers(app, go);
  else if (screen == "audit") OpenAudit(app, go);
  else if (screen == "trainee" && !arg.empty()) OpenTrainee(app, go, arg);
  else
    return sim::MakeError(sim::ErrorCode::InvalidArgument,
                          "open \"" + screen + "\": not a screen to open (cohorts, dashboard, export, users, audit, trainee \"NAME\")");
  return sim::Ok{};
}

// `drag-piece "P" home | by DX DY | through "Q"` and `click-piece "P"`: where the jigsaw screen
// draws the piece (a point of its surface that a click there picks). 0, or the exit code.
int PlayPiece(UiDriver& d, AppState& app, const std::string& verb, const std::string& rest, const std::string& where, Io& io,
              sim::Status& st) {
  std::string text, tail;
  if (!Quoted(rest, &text, &tail)) return Print(io.err, "irsim ui-drive: %s%s needs a \"quoted\" piece name\n", where.c_str(), verb.c_str()), 2;
  if (auto s = d.Settle(); !s) st = s;
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  if (!app.jigsaw || !app.jigsaw->PieceAnchor(text, &x0, &y0))
    return Print(io.err, "irsim ui-drive: %sno piece \"%s\" in view on the jigsaw screen\n", where.c_str(), text.c_str()), 1;
  std::istringstream in(tail);
  std::string how, other, other_tail;
  in >> how;
  if (verb == "click-piece") {
    st = d.Drag(x0, y0, x0, y0, 1);
  } else if (how == "home") {
    app.jigsaw->HomeAnchor(text, &x1, &y1);
    st = d.Drag(x0, y0, x1, y1);
  } else if (how == "by") {
    double dx = 0, dy = 0;
    if (!(in >> dx >> dy)) return Print(io.err, "irsim ui-drive: %sdrag-piece \"P\" by DX DY (pixels)\n", where.c_str()), 2;
    st = d.Drag(x0, y0, x0 + float(dx), y0 + float(dy));
  } else if (how == "through" && Quoted(tail.substr(tail.find("through") + 7), &other, &other_tail)) {
    float ox = 0, oy = 0;
    if (!app.jigsaw->PieceAnchor(other, &ox, &oy))
      return Print(io.err, "irsim ui-drive: %sno piece \"%s\" in view on the jigsaw screen\n", where.c_str(), other.c_str()), 1;
    st = d.Drag(x0, y0, ox + (ox - x0) * 0.6f, oy + (oy - y0) * 0.6f, 48);
  } else {
    return Print(io.err, "irsim ui-drive: %sdrag-piece \"P\" home | by DX DY | through \"Q\"\n", where.c_str()), 2;
  }
  return 0;
}

// One line of the file: its action played, 0, or the exit code (2: the line is malformed, 1: it
// failed, with what the screen showed).
int PlayLine(UiDriver& d, AppState& app, Router& go, const std::string& line, const std::string& where,
             const std::string& out, Io& io) {
  const size_t sp = line.find(' ');
  const std::string verb = line.substr(0, sp), rest = sp == std::string::npos ? "" : line.substr(sp + 1);
  std::string text, tail;
  sim::Status st = sim::Ok{};
  if (verb == "click" || verb == "type" || verb == "expect" || verb == "expect-not") {
    // `expect "TEXT" within S s`: what another process brings about (a tracker connecting)
    double within = 0;
    if (!Quoted(rest, &text, &tail))
      return Print(io.err, "irsim ui-drive: %s%s needs one \"quoted\" text\n", where.c_str(), verb.c_str()), 2;
    if (tail.find_first_not_of(' ') != std::string::npos) {
      std::istringstream in(tail);
      std::string word, seconds;
      in >> word;
      std::getline(in, seconds);
      if (verb != "expect" || word != "within" || !Seconds(seconds, &within))
        return Print(io.err, "irsim ui-drive: %s%s needs one \"quoted\" text%s, got '%s'\n", where.c_str(), verb.c_str(),
                     verb == "expect" ? " [within S s]" : "", line.c_str()), 2;
    }
    if (verb == "click") st = d.Click(text);
    else if (verb == "type") st = d.Type(text);
    else {
      std::string screen;
      bool seen = d.Expect(text, &screen);
      for (double waited = 0; verb == "expect" && !seen && waited < within; waited += 0.25) {
        d.Wait(0.25);
        seen = d.Expect(text, &screen);
      }
      if (seen != (verb == "expect")) {
        if (verb == "expect") screen = d.screen_text();
        Print(io.err, "irsim ui-drive: %s%s \"%s\" failed: %s on screen (%s). The screen shows:\n%s\n", where.c_str(),
              verb.c_str(), text.c_str(), seen ? "it is" : "it is not", ScreenName(go.top().screen), d.screen_text().c_str());
        if (auto s = d.Snapshot(out + "/failed.png"); s) Print(io.err, "(picture: %s/failed.png)\n", out.c_str());
        return 1;
      }
    }
  } else if (verb == "expect-order" || verb == "open") {
    std::string second, tail2;
    const bool two = Quoted(rest, &text, &tail) && (tail.find_first_not_of(' ') == std::string::npos ||
                                                   (Quoted(tail, &second, &tail2) && tail2.find_first_not_of(' ') == std::string::npos));
    if (!two || (verb == "expect-order" && second.empty()))
      return Print(io.err, "irsim ui-drive: %s%s needs %s\n", where.c_str(), verb.c_str(),
                   verb == "open" ? "\"SCREEN\" [\"ARG\"]" : "two \"quoted\" texts"), 2;
    if (verb == "open") {
      st = d.Settle();
      if (st) st = OpenByName(app, go, text, second);
      if (st) st = d.Settle();
    } else {
      std::string screen;
      const bool seen = d.Expect(text, &screen) && d.Expect(second, &screen);
      const std::string& now = d.screen_text();
      const size_t a = now.find(text), b = now.find(second);
      if (!seen || a == std::string::npos || b == std::string::npos || a > b) {
        Print(io.err, "irsim ui-drive: %sexpect-order \"%s\" before \"%s\" failed (%s). The screen shows:\n%s\n", where.c_str(),
              text.c_str(), second.c_str(), !seen ? "not both on screen" : "in the other order", now.c_str());
        return 1;
      }
    }
  } else if (verb == "key") {
    std::istringstream in(rest);
    std::string key, word;
    in >> key;
    double s = 0;
    if (in >> word) {
      std::string restk;
      std::getline(in, restk);
      if (word != "for" || !Seconds(restk, &s))
        return Print(io.err, "irsim ui-drive: %skey KEY [for S s], got '%s'\n", where.c_str(), line.c_str()), 2;
    }
    st = d.Key(key, s);
  } else if (verb == "wait") {
    double s = 0;
    if (!Seconds(rest, &s)) return Print(io.err, "irsim ui-drive: %swait S s, got '%s'\n", where.c_str(), line.c_str()), 2;
    d.Wait(s);
  } else if (verb == "drag-piece" || verb == "click-piece") {
    if (int rc = PlayPiece(d, app, verb, rest, where, io, st)) return rc;
  } else if (verb == "hint") {
    // the exercise screen's "Hint (-N points)" button, whatever the next hint costs
    if (rest.find_first_not_of(' ') != std::string::npos)
      return Print(io.err, "irsim ui-drive: %shint takes nothing after it\n", where.c_str()), 2;
    st = d.ClickHint();
  } else if (verb == "snapshot") {
    if (rest.empty() || rest.find('/') != std::string::npos)
      return Print(io.err, "irsim ui-drive: %ssnapshot NAME (a file name, no folder)\n", where.c_str()), 2;
    st = d.Snapshot(out + "/" + rest + ".png");
    if (st) Print(io.out, "snapshot %s/%s.png\n", out.c_str(), rest.c_str());
  } else {
    return Print(io.err, "irsim ui-drive: %sunknown action '%s' (click, type, key, wait, expect, expect-not, expect-order, open, "
                         "hint, snapshot, drag-piece, click-piece)\n",
                 where.c_str(), verb.c_str()), 2;
  }
  if (!st) {
    Print(io.err, "irsim ui-drive: %s%s\n", where.c_str(), st.error().message.c_str());
    return 1;
  }
  return 0;
}

int Drive(Args& args, Io& io) {
  const std::string events = args.Option("--events");
  const std::string db = args.Option("--db", assess::DefaultDbPath());
  const std::string out = args.Option("--out", ".");
  const bool realtime = args.Flag("--realtime");
  const double w = args.Number("--width", 1500), h = args.Number("--height", 900);
  const int64_t tracker_port = args.Integer("--tracker-port", AppOptions::kDefaultTrackerPort, 0, 65535);
  if (!args.failed() && events.empty()) args.Fail("--events FILE is required");
  if (!args.failed() && !(w >= 320 && h >= 240 && w <= 4096 && h <= 4096))
    args.Fail("--width/--height must be within 320x240 .. 4096x4096");
  if (!args.Finish()) return args.Usage();
  std::ifstream f(events);
  if (!f) return Print(io.err, "irsim ui-drive: cannot read %s\n", events.c_str()), 1;
  std::vector<std::string> lines;
  for (std::string l; std::getline(f, l);) lines.push_back(l);

  ImGuiScope imgui;
  std::string error;
  auto backend = CreateOffscreenBackend(static_cast<int>(w), static_cast<int>(h), &error);
  if (!backend) return Print(io.err, "irsim ui-drive: %s\n", error.c_str()), 1;
  AppOptions o;
  o.db_path = db;
  o.realtime = realtime;
  o.driver = assess::AttemptDriver::UiDrive;  // a file of keys: its attempts are stored as ui-drive's, not counted
  o.tracker_port = static_cast<int>(tracker_port);  // the briefing's "Instrument tracker" listens here
  AppState app(o);
  Router go;
  OpenFirstScreen(app, go);
  UiDriver d(*backend, app, go);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);

  for (size_t n = 0; n < lines.size(); ++n) {
    std::string line = lines[n];
    if (const size_t c = line.find_first_not_of(" \t"); c == std::string::npos || line[c] == '#') continue;
    line = line.substr(line.find_first_not_of(" \t"));
    const std::string where = events + ":" + std::to_string(n + 1) + ": ";
    if (int rc = PlayLine(d, app, go, line, where, out, io)) return rc;
  }
  if (!app.dialog_title.empty())
    Print(io.out, "dialog on screen at the end: %s: %s\n", app.dialog_title.c_str(), app.dialog_text.c_str());
  Print(io.out, "played %s: %zu lines, ended on the %s screen\n", events.c_str(), lines.size(), ScreenName(go.top().screen));
  return 0;
}

}  // namespace

extern const Command kUiDriveCommand = {"ui-drive", "play a file of user actions on the window, offscreen",
              "usage: irsim ui-drive --events FILE [--db FILE] [--out DIR] [--realtime] [--width W] [--height H]\n"
              "                      [--tracker-port P]\n\n"
              "Plays user actions on the trainer's window drawn offscreen (OSMesa), one a line:\n"
              "  click \"LABEL\"      a button or field, by the label the user reads\n"
              "  type \"TEXT\"        into the focused field\n"
              "  key KEY [for S s]  press or hold a key (A..Z, 0..9, Up, Down, Left, Right, Enter, Tab, Space,\n"
              "                     Escape, Backspace, Shift, Ctrl, F1..F12, [ ]); a chord joins them with +:\n"
              "                     key F+Shift+Up for 5 s\n"
              "  wait S s           let the clock run\n"
              "  expect \"TEXT\" [within S s]  the text is on screen (within: waiting up to S s for it;\n"
              "                     expect-not: it is not)\n"
              "  snapshot NAME      the screen as DIR/NAME.png\n"
              "  hint               on the exercise screen, ask for the next hint (its \"Hint (-N points)\"\n"
              "                     button: shown, recorded in the attempt and charged in the score)\n"
              "  expect-order \"A\" \"B\"  both on screen, A before B\n"
              "  open \"SCREEN\" [\"ARG\"]  a screen as a link would open it: cohorts, dashboard, export, users,\n"
              "                     audit, trainee \"NAME\" (a role that may not open it sees the store's refusal)\n"
              "  drag-piece \"P\" home | by DX DY | through \"Q\"   on the jigsaw: drag piece P by the mouse to\n"
              "                     its place, by DX DY pixels, or across piece Q and beyond\n"
              "  click-piece \"P\"    on the jigsaw: click on piece P\n"
              "--tracker-port P: where the exercise listens for the instrument tracker when the briefing's\n"
              "\"Instrument tracker\" is clicked (default 5600).\n"
              "The clock is stepped: each frame advances the application and the simulation by 1/60 s, and\n"
              "background work (the password check, loading) is waited for, so a loaded machine changes only\n"
              "the wall time; --realtime runs on the wall clock instead. Exit 1 at the first action that fails\n"
              "(what the screen showed is printed, the picture in DIR/failed.png), 2 for a bad events file.\n",
              Drive};

}  // namespace app
