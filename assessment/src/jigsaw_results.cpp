#include "assess/jigsaw_results.h"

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

}  // namespace assess
