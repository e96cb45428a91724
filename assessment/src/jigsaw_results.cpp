#include "assess/jigsaw_results.h"

#include <cstdio>

namespace assess {

JigsawResult MakeJigsawResult(const sim::JigsawGame& game, const std::string& anatomy, double elapsed_s, int64_t at_ms) {
  JigsawResult r;
  r.anatomy = anatomy;
  r.mode = sim::JigsawModeName(game.mode());
  r.score = sim::JigsawScore(game.mode(), game.tally(), elapsed_s);
  r.duration_s = elapsed_s;
  r.at_ms = at_ms;
  r.region = sim::JigsawRegionName(game.puzzle().region);
  r.level = game.puzzle().level;
  r.wrong = game.tally().wrong;
  r.hints = game.tally().hints;
  return r;
}

std::vector<JigsawBest> BestJigsawResults(const std::vector<JigsawResult>& results) {
  std::vector<JigsawBest> out;
  for (sim::JigsawRegion region : {sim::JigsawRegion::Coronary, sim::JigsawRegion::Arch, sim::JigsawRegion::Willis})
    for (sim::JigsawMode mode : {sim::JigsawMode::Assemble, sim::JigsawMode::Name, sim::JigsawMode::Route}) {
      JigsawBest b{sim::JigsawRegionName(region), sim::JigsawModeName(mode), {}, 0};
      for (const JigsawResult& r : results) {
        if (r.region != b.region || r.mode != b.mode) continue;
        if (b.games++ == 0 || r.score > b.best.score) b.best = r;
      }
      if (b.games) out.push_back(b);
    }
  return out;
}

std::string JigsawLine(const std::vector<JigsawResult>& results) {
  const std::vector<JigsawBest> best = BestJigsawResults(results);
  if (best.empty()) return "";
  std::string line = "jigsaw best:";
  int games = 0;
  for (size_t i = 0; i < best.size(); ++i) {
    char score[16];
    std::snprintf(score, sizeof score, "%.0f", best[i].best.score);
    line += (i ? ", " : " ") + best[i].region + " " + best[i].mode + " " + score;
    games += best[i].games;
  }
  return line + " (" + std::to_string(games) + (games == 1 ? " game)" : " games)");
}

}  // namespace assess
