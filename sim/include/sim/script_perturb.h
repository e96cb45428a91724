// Perturbed scripts (issue 21, "Tests"): an expert script played by another competent hand. A
// perturbation is a transform of the script itself, not a hand-written variant:
//   slow      every push and pull at 0.7 x its speed      fast      at 1.4 x (at most the World's limit)
//   hold-short every hold 0.7 x as long                    hold-long 1.3 x
//   roll-less every roll 15 deg smaller (at least 1 deg)  roll-more 15 deg larger (same sense)
//   pullback  one extra 5 mm pull-back and re-advance of the instrument a push line moved, right
//             after that line (at most 10 mm/s, the line's own speed if slower)
// The timeline stays the hand's: lines with `+`/`^` follow what they follow anyway, and each line
// with an absolute time moves by the lag the change has put on the line before it (its start's lag
// when the line starts while that one runs, as a shot during a cine; its end's lag otherwise), so a
// slower approach delays the shots after it instead of shooting during the approach.
#pragma once

#include <string>
#include <vector>

#include "sim/script.h"
#include "sim/status.h"
#include "sim/world.h"

namespace sim {

enum class PerturbKind { Slow, Fast, HoldShort, HoldLong, RollLess, RollMore, Pullback };

/// Every kind, in the order above.
const std::vector<PerturbKind>& AllPerturbKinds();
const char* PerturbKindName(PerturbKind k);
/// The kind named `name` (as PerturbKindName), or an error listing the names.
Result<PerturbKind> ParsePerturbKind(const std::string& name);

/// The action indices of `script` where a pull-back can follow: push lines whose next line starts
/// when it ends (`+`) or that end the script (a pull-back during a line that runs alongside, or
/// before an absolute line meant to overlap, would be two hands).
std::vector<int> PullbackSites(const Script& script);
/// True when the kind changes something in `script` (a script with no roll has no roll kinds).
bool PerturbApplies(const Script& script, PerturbKind kind);

/// The text of `script` (parsed from `text`) perturbed by `kind`; for Pullback `site` is an index
/// into PullbackSites (-1: the last). `world` gives the push-speed limit. Refuses a kind that
/// changes nothing in the script and a site out of range.
Result<std::string> PerturbScript(const Script& script, const std::string& text, PerturbKind kind, int site = -1,
                                  const WorldDesc& world = WorldDesc{});

}  // namespace sim
