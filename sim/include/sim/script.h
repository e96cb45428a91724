// Input scripts: timed operator actions in the vocabulary of StepInput, used for expert and
// novice runs, benchmarks, tests and the haptic driver's scripted device.
//
// Format: plain text, one action per line; `#` starts a comment; blank lines are ignored.
//   TIME VERB [INSTRUMENT] ARGUMENTS
// TIME is seconds from the start (`2.5`), or `+` for "when the previous action ends", or `+1.5`
// for "1.5 s after the previous action ends", or `^0.5` for "0.5 s after the previous action
// starts" (an injection half a second into a cine). Lengths in mm, angles in degrees, as a hand moves:
//   0    insert   wire  wire-035-j-hydro       a new instrument named `wire`, at the sheath
//   +    push     wire  400 mm at 50 mm/s      advance (speed optional, default 20 mm/s)
//   +    pull     wire  20 mm at 10 mm/s       retract
//   +    roll     wire  90 deg at 180 deg/s    turn clockwise seen from the operator (negative: ccw)
//   +    hold     2 s                          nothing for a while
//   +    withdraw wire at 50 mm/s              pull all the way out and remove
//   +    exchange wire  wire-035-stiff at 50 mm/s   withdraw it, insert the new device as `wire`,
//                                              push it back to the depth the old one had
// The procedure's verbs (issue 12; the World's procedure stage, sim/procedure.h):
//   +    inject   guide 8 mL at 4 mL/s         contrast out of the instrument's tip (rate optional,
//                                              default 3 mL/s; `ml` is mL too); lasts
//                                              volume / rate (refused by the World, with an
//                                              InjectionRefused event, once the limit is reached)
//   +    fluoro   on 15 pps                    pedal down at 3.75, 7.5, 15 or 30 pulses/s (default 15;
//                                              `on at 15 pps` too)
//   +    fluoro   off                          pedal up
//   +    cine     4 s at 15 fps                a cine run of 4 s at 15 or 30 frames/s (default 15)
//   +    carm     LAO 30 CRA 20                C-arm angles (RAO / CAU the other way; either part
//   +    carm     RAO 20 CAU 10                may be left out, meaning 0); `carm AP` is 0, 0
//   +    carm     AP
//   +    carm     lateral                      LAO 90; `CRA 20 LAO 30` is LAO 30 CRA 20 (either order)
// Start state, balloons and stents (issue 12; World::PlaceTo, the World's therapy):
//   0    place    guide guide-6f-jl4 to "left main" 5 mm   insert the device as `guide` and lay it
//                                              along the path from the access, its tip 5 mm beyond
//                                              the segment's ostium (quotes: a name with spaces)
//   0    place    wire wire-014-workhorse to "LAD distal" 10 mm   several place lines build a
//                                              coaxial start state (outer first, then what goes
//                                              inside it, on the same path); only before the
//                                              first other line, at time 0 (or +)
//   +    inflate  balloon 12 atm over 5 s      the balloon (a balloon catheter's or a stent
//                                              delivery system's) to 12 atm, ramped over 5 s
//                                              (`over` optional: at once); lasts the ramp
//   +    deflate  balloon over 3 s             lasts the ramp (optional)
//   +    unsheathe stent 40 mm at 5 mm/s       pull a self-expanding stent's or flow diverter's
//                                              sheath back (speed optional, default 5 mm/s)
// fluoro and carm take no time (the next `+` line starts in the same step); inject lasts its
// volume / rate and cine its length, so a cine meant to record an injection starts first, e.g.
// `+ cine 4 s` then `+0.5 inject ...` would wait for the cine's end: write `^0.5 inject ...` (0.5 s
// after the cine starts). `sec` is s too.
// Numbers are whole tokens (`10mm` or `10\0xyz` is not 10), finite; instrument names and device ids
// are UTF-8 without control characters. A script lasts at most kMaxScriptTime: a line that would
// start or end later (a start of 1e300 s, `hold 1e9 s`, a push of 1e12 mm) is refused, since
// it would only run the World empty or toward the cap. The World's own limits (speeds, rates,
// travel) are checked by the ScriptPlayer, which knows them.
// Errors name the file, the line, the value and the limit or reason; a token from the file is
// echoed at most 40 characters long (QuoteToken).
#pragma once

#include <string>
#include <vector>

#include "sim/status.h"
#include "sim/types.h"

namespace sim {

/// The longest a script may run, from its start to the end of its last timed action (unit: s).
constexpr Real kMaxScriptTime = 3600;

enum class ActionVerb {
  Insert, Push, Pull, Roll, Hold, Withdraw, Exchange, Inject, Fluoro, Cine, Carm, Place, Inflate, Deflate, Unsheathe
};

/// One line of a script, in SI units.
struct ScriptAction {
  /// Absolute start (unit: s), or with `relative` the delay after the previous line's action ends
  /// (known only when played: a withdrawal lasts as long as the depth it has to pull back).
  Real start = 0;
  bool relative = false;
  bool from_start = false;  ///< relative to the previous line's start (`^DELAY`), not its end
  Real duration = 0;       ///< unit: s (0 for insert; withdraw/exchange: computed when played)
  ActionVerb verb = ActionVerb::Hold;
  std::string instrument;  ///< instrument name ("" for hold)
  std::string device;      ///< device id for insert / exchange
  Real distance = 0;       ///< push/pull: unit: m (> 0)
  Real speed = 0;          ///< push/pull/withdraw/exchange: unit: m/s (> 0)
  Real angle = 0;          ///< roll: unit: rad (signed)
  Real rate = 0;           ///< roll: unit: rad/s (> 0)
  Real volume_mL = 0;      ///< inject: unit: mL (> 0)
  Real rate_mL_s = 0;      ///< inject: unit: mL/s (> 0)
  bool on = false;         ///< fluoro: pedal down
  Real frame_rate = 0;     ///< fluoro on: pulses/s; cine: frames/s
  Real lao_deg = 0;        ///< carm: LAO +, RAO - (unit: deg)
  Real cra_deg = 0;        ///< carm: CRA +, CAU - (unit: deg)
  std::string segment;     ///< place: target segment name
  Real pressure_atm = 0;   ///< inflate: unit: atm (> 0)
  int line = 0;            ///< line number in the file
};

struct Script {
  std::string source;  ///< file name, for messages
  std::vector<ScriptAction> actions;  ///< in file order
};

/// Parses script text; `source` names it in errors ("f.txt:12: ..."). `placed`: names of
/// instruments already in the body when the script starts (an exercise's start state), which its
/// lines may use without inserting them.
Result<Script> ParseScript(const std::string& text, const std::string& source,
                           const std::vector<std::string>& placed = {});
Result<Script> LoadScript(const std::string& path, const std::vector<std::string>& placed = {});
const char* ActionVerbName(ActionVerb v);
/// True when the script uses a procedure verb (inject, fluoro, cine, carm, inflate, deflate, unsheathe).
bool UsesProcedure(const Script& script);

/// A token from user input, quoted for a message: 'token', cut to 40 characters plus "...", with
/// control and non-UTF-8 bytes shown as \xNN (a 1 MB or binary token must not flood a message).
std::string QuoteToken(const std::string& token);
/// True when `s` is well-formed UTF-8 (no overlong forms, no surrogates, at most U+10FFFF).
bool IsUtf8(const std::string& s);

}  // namespace sim
