// irsim jigsaw --region coronary|arch|willis --mode assemble|name|route [--anatomy NAME]
//              [--level N] [--seed S] --events FILE [--json] [--as NAME [--db FILE]]
// Plays a file of jigsaw actions without a window on the same model the screen draws
// (sim/jigsaw.h), and prints each action's outcome and the score. Every line is checked before
// any is played: a bad one is refused with its line number and reason.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/store_cli.h"
#include "content/jigsaw_content.h"
#include "assess/jigsaw_results.h"

namespace app {
namespace {

// one action of the events file
struct JigsawAction {
  int line = 0;
  std::string verb;          // put, move, drop, name, find, click, hint, wait
  int piece = -1;
  bool at_home = false;      // put/move P home [dx dy dz [rx ry rz]]
  sim::Vec3 p_mm, r_deg;     // position (or offset from home) and rotation vector
  std::string text;          // a name, a segment
  double seconds = 0;
};

int PieceIndex(const sim::JigsawPuzzle& pz, const std::string& word, std::string* why) {
  char* end = nullptr;
  const long v = std::strtol(word.c_str(), &end, 10);
  if (word.empty() || *end || v < 0 || v >= static_cast<long>(pz.pieces.size())) {
    *why = "'" + word + "' is not a piece number (0 to " + std::to_string(pz.pieces.size() - 1) + ")";
    return -1;
  }
  return static_cast<int>(v);
}

bool Numbers(std::istringstream& in, std::vector<double>& out, std::string* why) {
  std::string w;
  while (in >> w) {
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (*end || !std::isfinite(v)) {
      *why = "'" + w + "' is not a number";
      return false;
    }
    out.push_back(v);
  }
  return true;
}

std::string Rest(std::istringstream& in) {
  std::string rest;
  std::getline(in, rest);
  const size_t a = rest.find_first_not_of(" \t");
  return a == std::string::npos ? "" : rest.substr(a, rest.find_last_not_of(" \t\r") - a + 1);
}

// one line, or a reason
bool ParseLine(const sim::JigsawPuzzle& pz, sim::JigsawMode mode, const std::string& text, JigsawAction& a,
               std::string* why) {
  std::istringstream in(text);
  in >> a.verb;
  auto need_mode = [&](sim::JigsawMode m) {
    if (mode == m) return true;
    *why = "'" + a.verb + "' is a " + sim::JigsawModeName(m) + " action, this game is " + sim::JigsawModeName(mode);
    return false;
  };
  auto piece = [&]() {
    std::string w;
    in >> w;
    a.piece = PieceIndex(pz, w, why);
    return a.piece >= 0;
  };
  if (a.verb == "put" || a.verb == "move") {
    if (!need_mode(sim::JigsawMode::Assemble) || !piece()) return false;
    std::streampos at = in.tellg();
    std::string w;
    if (in >> w && w == "home") a.at_home = true;
    else in.clear(), in.seekg(at);
    std::vector<double> v;
    if (!Numbers(in, v, why)) return false;
    if (!(v.size() == 3 || v.size() == 6 || (a.at_home && v.empty()))) {
      *why = a.verb + " P [home] X Y Z [RX RY RZ]: three position numbers (mm), optionally three rotation (deg)";
      return false;
    }
    if (v.size() >= 3) a.p_mm = {v[0], v[1], v[2]};
    if (v.size() == 6) a.r_deg = {v[3], v[4], v[5]};
    return true;
  }
  if (a.verb == "drop") return need_mode(sim::JigsawMode::Assemble) && piece();
  if (a.verb == "hint") return piece();
  if (a.verb == "name") {
    if (!need_mode(sim::JigsawMode::Name) || !piece()) return false;
    a.text = Rest(in);
    if (a.text.empty()) *why = "name P NAME: the name is missing";
    return !a.text.empty();
  }
  if (a.verb == "find") return need_mode(sim::JigsawMode::Name) && piece();
  if (a.verb == "click") {
    if (!need_mode(sim::JigsawMode::Route)) return false;
    a.text = Rest(in);
    for (int s : pz.region_segments)
      if (pz.segment_names[s] == a.text) return true;
    *why = "click SEGMENT: '" + a.text + "' is not a segment of the " + sim::JigsawRegionName(pz.region) + " region";
    return false;
  }
  if (a.verb == "wait") {
    std::vector<double> v;
    if (!Numbers(in, v, why)) return false;
    if (v.size() != 1 || v[0] < 0) {
      *why = "wait SECONDS: one number, not negative";
      return false;
    }
    a.seconds = v[0];
    return true;
  }
  *why = "unknown action '" + a.verb + "' (put, move, drop, name, find, click, hint, wait)";
  return false;
}

sim::JigsawPose PoseOf(const sim::JigsawPuzzle& pz, const JigsawAction& a) {
  sim::JigsawPose p;
  p.position = a.p_mm * sim::kMm + (a.at_home ? pz.pieces[a.piece].home : sim::Vec3{});
  p.rotation = sim::RotationFromVector(a.r_deg * sim::kDeg);
  return p;
}

// plays one action; its outcome as JSON
nlohmann::json Play(sim::JigsawGame& g, const JigsawAction& a, double& elapsed) {
  const sim::JigsawPuzzle& pz = g.puzzle();
  nlohmann::json j{{"line", a.line}, {"action", a.verb}};
  if (a.piece >= 0) j["piece"] = a.piece;
  sim::JigsawOutcome o{true, false, "ok"};
  if (a.verb == "put") o = g.PutPiece(a.piece, PoseOf(pz, a));
  else if (a.verb == "move") o = g.MovePiece(a.piece, PoseOf(pz, a));
  else if (a.verb == "drop") o = g.DropPiece(a.piece);
  else if (a.verb == "name") o = g.NamePiece(a.piece, a.text), j["name"] = a.text;
  else if (a.verb == "find") j["asked"] = g.Prompt(), o = g.FindPiece(a.piece);
  else if (a.verb == "click") {
    j["target"] = g.RouteTarget();
    j["segment"] = a.text;
    int s = -1;
    for (int k : pz.region_segments)
      if (pz.segment_names[k] == a.text) s = k;
    o = g.ClickSegment(s);
  } else if (a.verb == "hint") {
    const int parent = g.Hint(a.piece);
    o.what = parent < 0 ? "parent: the frame" : "parent: " + pz.pieces[parent].name;
    j["parent"] = parent;
  } else if (a.verb == "wait") {
    elapsed += a.seconds;
  }
  j["ok"] = o.ok;
  j["counted"] = o.counted;
  j["outcome"] = o.what;
  if (a.piece >= 0 && (a.verb == "put" || a.verb == "move")) {
    const sim::Vec3 p = g.board().pose(a.piece).position / sim::kMm;
    j["at_mm"] = {p.x, p.y, p.z};
  }
  return j;
}

int Jigsaw(Args& args, Io& io) {
  const std::string region_s = args.Option("--region"), mode_s = args.Option("--mode");
  std::string anatomy = args.Option("--anatomy");
  const int64_t level_opt = args.Integer("--level", 0, 0, 100);
  const int64_t seed = args.Integer("--seed", 1, 0, int64_t(1) << 53);
  const std::string events = args.Option("--events");
  const bool json = args.Flag("--json");
  const std::string as = args.Option("--as");
  const std::string stl_dir = args.Option("--stl");
  const std::string db = DbPathOption(args);
  if (!args.failed() && region_s.empty()) args.Fail("--region coronary|arch|willis is required");
  if (!args.failed() && mode_s.empty()) args.Fail("--mode assemble|name|route is required");
  if (!args.failed() && events.empty()) args.Fail("--events FILE is required");
  auto region = sim::ParseJigsawRegion(region_s);
  auto mode = sim::ParseJigsawMode(mode_s);
  if (!args.failed() && !region) args.Fail(region.error().message);
  if (!args.failed() && !mode) args.Fail(mode.error().message);
  if (!args.Finish()) return args.Usage();
  if (anatomy.empty()) anatomy = DefaultJigsawAnatomy(*region);
  const int levels = sim::JigsawLevels(*region);
  const int level = *mode == sim::JigsawMode::Route ? levels : (level_opt ? static_cast<int>(level_opt) : levels);
  if (level > levels) {
    Print(io.err, "irsim jigsaw: the %s jigsaw has levels 1 to %d, not %d\n", region_s.c_str(), levels, level);
    return 2;
  }
  std::ifstream file(events);
  if (!file) {
    Print(io.err, "irsim jigsaw: cannot read the events file %s\n", events.c_str());
    return 1;
  }
  JigsawLoadInfo load;
  auto pz = LoadJigsawPuzzle(anatomy, *region, level, &load);
  if (!pz) {
    Print(io.err, "irsim jigsaw: %s\n", pz.error().message.c_str());
    return 1;
  }
  if (!stl_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(stl_dir, ec);
    const auto& pieces = pz.value()->pieces;
    for (size_t i = 0; i <= pieces.size(); ++i) {
      sim::TriMesh m = i < pieces.size() ? pieces[i].mesh : pz.value()->frame.mesh;
      const sim::Vec3 home = i < pieces.size() ? pieces[i].home : pz.value()->frame.home;
      for (sim::Vec3& v : m.vertices) v += home;
      const std::string path = stl_dir + "/" + (i < pieces.size() ? "piece" + std::to_string(i) : std::string("frame")) + ".stl";
      if (auto w = sim::WriteStl(m, path); !w) {
        Print(io.err, "irsim jigsaw: %s\n", w.error().message.c_str());
        return 1;
      }
    }
  }
  // every line checked before any is played
  std::vector<JigsawAction> actions;
  std::string text;
  for (int n = 1; std::getline(file, text); ++n) {
    const size_t a = text.find_first_not_of(" \t\r");
    if (a == std::string::npos || text[a] == '#') continue;
    JigsawAction act;
    act.line = n;
    std::string why;
    if (!ParseLine(*pz.value(), *mode, text, act, &why)) {
      Print(io.err, "irsim jigsaw: %s:%d: %s\n", events.c_str(), n, why.c_str());
      return 1;
    }
    actions.push_back(act);
  }
  sim::JigsawGame game(pz.value(), *mode, static_cast<uint64_t>(seed));
  nlohmann::json out{{"anatomy", anatomy},  {"region", region_s},      {"mode", mode_s},
                     {"level", level},      {"seed", seed},            {"wall_from_cache", load.wall.from_cache},
                     {"wall_s", load.wall.seconds}, {"cut_s", load.cut_seconds}};
  for (size_t i = 0; i < game.puzzle().pieces.size(); ++i) {
    const auto& p = game.puzzle().pieces[i];
    nlohmann::json segs = nlohmann::json::array();
    for (int s : p.segments) segs.push_back(game.puzzle().segment_names[s]);
    out["pieces"].push_back({{"index", i}, {"name", p.name}, {"segments", segs},
                             {"home_mm", {p.home.x / sim::kMm, p.home.y / sim::kMm, p.home.z / sim::kMm}},
                             {"triangles", p.mesh.triangles.size()}});
  }
  double elapsed = 0;
  out["actions"] = nlohmann::json::array();
  for (const JigsawAction& a : actions) out["actions"].push_back(Play(game, a, elapsed));
  const sim::JigsawTally& t = game.tally();
  const double score = sim::JigsawScore(*mode, t, elapsed);
  out["tally"] = {{"items", t.items}, {"done", t.done}, {"wrong", t.wrong}, {"hints", t.hints}};
  out["elapsed_s"] = elapsed;
  out["finished"] = game.finished();
  out["score"] = score;
  if (!as.empty()) {
    std::optional<assess::Store> store;
    assess::Actor actor;
    if (int rc = OpenAs("jigsaw", db, as, &store, &actor)) return rc;
    if (auto s = store->AddJigsawResult(actor, assess::MakeJigsawResult(game, anatomy, elapsed, WallMs())); !s)
      return Fail("jigsaw", s.error().message);
    out["stored"] = true;
  }
  if (json) {
    Print(io.out, "%s\n", out.dump(2).c_str());
    return 0;
  }
  Print(io.out, "%s jigsaw on %s, %s, level %d of %d: %zu pieces (wall %s in %.1f s, cut in %.2f s)\n", region_s.c_str(),
        anatomy.c_str(), mode_s.c_str(), level, levels, game.puzzle().pieces.size(),
        load.wall.from_cache ? "read" : "meshed", load.wall.seconds, load.cut_seconds);
  for (const auto& a : out["actions"])
    Print(io.out, "  line %d %s: %s\n", a["line"].get<int>(), a["action"].get<std::string>().c_str(),
          a["outcome"].get<std::string>().c_str());
  Print(io.out, "%d of %d done, %d wrong, %d hints, %.0f s: score %.1f\n", t.done, t.items, t.wrong, t.hints, elapsed, score);
  return 0;
}

}  // namespace

extern const Command kJigsawCommand = {
    "jigsaw", "plays an anatomy jigsaw from a file of actions (assemble, name, route)",
    "usage: irsim jigsaw --region coronary|arch|willis --mode assemble|name|route [--anatomy NAME]\n"
    "                    [--level N] [--seed S] --events FILE [--json] [--stl DIR] [--as NAME [--db FILE]]\n\n"
    "Cuts the region of the anatomy (default pci_standard for coronary, neuro_type1_arch for arch and\n"
    "willis) into pieces at level N (default the finest; route is always the finest), scatters them\n"
    "from the seed, plays the actions and prints each outcome and the score (docs/jigsaw.md). The wall\n"
    "mesh is meshed once and kept in $IRSIM_CACHE (default ~/.cache/irsim). One action a line:\n"
    "  put P [home] X Y Z [RX RY RZ]   lift piece P and put it down at X Y Z mm (or home + X Y Z),\n"
    "                                  turned by the rotation vector RX RY RZ deg, and release it\n"
    "  move P [home] X Y Z [RX RY RZ]  push it there along the straight path (placed pieces stop it)\n"
    "  drop P                          release it where it is\n"
    "  name P NAME                     name piece P;   find P   answer the asked name with piece P\n"
    "  click SEGMENT                   the next segment of the route\n"
    "  hint P                          show P's parent (costs 10 points);   wait S   S seconds pass\n"
    "P is a piece number as --json lists them. --stl DIR writes each piece and the frame at home as\n"
    "DIR/pieceN.stl and DIR/frame.stl (mm). With --as the result is stored for that user (the\n"
    "password on standard input).\n",
    Jigsaw};

}  // namespace app
