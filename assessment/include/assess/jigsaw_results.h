// The anatomy jigsaw's results: a finished (or abandoned) game as the store keeps it, and the best
// result per region and mode that the trainee's home shows.
#pragma once

#include <string>
#include <vector>

#include "assess/store.h"
#include "sim/jigsaw.h"

namespace assess {

/// The result of `game` after `elapsed_s` seconds, scored by sim::JigsawScore.
JigsawResult MakeJigsawResult(const sim::JigsawGame& game, const std::string& anatomy, double elapsed_s, int64_t at_ms);

/// The best result of one region and mode.
struct JigsawBest {
  std::string region, mode;
  JigsawResult best;  ///< highest score; the earlier one on a tie
  int games = 0;
};

/// Best per (region, mode), in the order coronary, arch, willis then assemble, name, route;
/// results without a region (stored before schema 5) are left out.
std::vector<JigsawBest> BestJigsawResults(const std::vector<JigsawResult>& results);

/// The cohort report's jigsaw line of a trainee: "jigsaw best: coronary assemble 85, arch name 70
/// (5 games)", or "" when they played none.
std::string JigsawLine(const std::vector<JigsawResult>& results);

}  // namespace assess
