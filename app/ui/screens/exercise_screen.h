// The exercise screen: a graded exercise in the window. It is the procedure screen (live_screen.h)
// in exercise mode: the exercise's anatomy, start state and tray (only its devices offered), an
// objectives checklist that ticks as each is met (with the time), contrast, fluoroscopy and
// procedure time against their limits (amber at 80 %, red at the limit), critical events as a
// banner saying what happened, and Finish and Abort (each with a confirmation).
//
// How the shell (router, briefing, debrief) uses it:
//
//   ExerciseScreen screen;                       // one per open exercise (the router owns it)
//   screen.Open(entry, &store, actor);           // from the briefing's Start
//   ...each UI frame, inside ImGui's NewFrame / Render:
//   const ExerciseOutcome o = screen.Draw();     // draws the whole viewport
//   switch (o.state) {
//     case ExerciseOutcome::State::Opening:      // a progress bar is on screen: keep drawing
//     case ExerciseOutcome::State::Running: break;
//     case ExerciseOutcome::State::Finished:     // o.attempt, *o.result: go to the debrief
//     case ExerciseOutcome::State::Aborted:      // o.attempt stored Aborted: back to the briefing / home
//     case ExerciseOutcome::State::Failed:       // o.message: a dialog with the reason
//   }
//   screen.Abort("window closed");               // when the window closes mid-attempt
//
// The attempt begins when the exercise opens (stored through assess::Store as `irsim run --as`
// does: the exercise version registered first when the actor is an admin or director), is
// journalled at least once a second from a thread of its own (never from the 1 kHz loop's), and
// ends complete (Finish, or a critical error that ends the procedure) or aborted (Abort, the
// window closed). A killed process leaves the journalled attempt, found incomplete. Every step of
// the 1 kHz loop feeds the exercise session (app/session/exercise_session.h): metrics,
// objectives, the replay's input log and hashes, so the stored record verifies with
// `irsim replay verify` exactly as a scripted run's does.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "assess/store.h"

namespace app {

struct ExerciseEntry;      // session/exercise_session.h: an exercise file, validated
struct ExerciseRunResult;  // session/exercise_session.h: summary, score, debrief, record

/// What the exercise screen says after a frame.
struct ExerciseOutcome {
  enum class State {
    Opening,   ///< building the World on a worker (a progress bar is drawn)
    Running,   ///< the attempt runs
    Finished,  ///< complete: `result` holds the score; the attempt is stored Complete
    Aborted,   ///< the trainee aborted (or the window closed): stored Aborted with its record
    Failed,    ///< could not open or store: `message` says why (nothing journalled is lost)
  };
  State state = State::Opening;
  int64_t attempt = 0;                        ///< the stored attempt's id (0: not stored)
  const ExerciseRunResult* result = nullptr;  ///< Finished: valid while the screen lives
  std::string message;                        ///< Failed: the reason; Aborted: why
};

struct ExerciseScreenOptions {
  /// true: the 1 kHz loop runs on its own thread at real time. false: a stepped clock, each Draw
  /// advances the simulation by `frame_s` on the caller's thread (ui-drive, tests), so a loaded
  /// machine changes nothing but the wall time.
  bool realtime = true;
  double frame_s = 1.0 / 60;  ///< stepped clock: simulated seconds per Draw
  bool fifo = true;           ///< ask SCHED_FIFO for the loop's thread (realtime)
  /// Who drives the window: Keyboard (a person; Gamepad once a gamepad moves) or UiDrive
  /// (`irsim ui-drive`'s file of keys), stored with the attempt.
  assess::AttemptDriver driver = assess::AttemptDriver::Keyboard;
  /// >= 0: the instrument tracker over UDP (app/haptic/PROTOCOL.md) moves the instruments,
  /// listening on this port (0: any free one) at tracker_host; the attempt is stored as the
  /// tracker's (ui-drive's stays ui-drive's). -1: the keyboard, mouse and gamepad.
  int tracker_port = -1;
  std::string tracker_host = "0.0.0.0";
};

/// How an attempt opened with `options` is stored as driven: the tracker when it moves the
/// instruments, unless a ui-drive file drives the window (a script through the window, whatever
/// moves the instruments); else options.driver (Keyboard becomes Gamepad at the end once a gamepad
/// moved).
assess::AttemptDriver StoredDriver(const ExerciseScreenOptions& options);

class ExerciseScreen {
 public:
  ExerciseScreen();
  /// An attempt still running is aborted ("screen closed").
  ~ExerciseScreen();
  ExerciseScreen(const ExerciseScreen&) = delete;
  ExerciseScreen& operator=(const ExerciseScreen&) = delete;

  /// Opens `entry` as `actor`'s attempt. `store` may be null (an unstored practice attempt);
  /// otherwise it must outlive the screen and belongs to the screen (its journal thread writes
  /// to it) until Draw reports Finished, Aborted or Failed.
  void Open(const ExerciseEntry& entry, assess::Store* store, const assess::Actor& actor,
            const ExerciseScreenOptions& options = {});
  /// One UI frame (between ImGui::NewFrame and ImGui::Render), over the whole viewport.
  ExerciseOutcome Draw();
  /// Ends a running attempt as aborted (the window closes): stored Aborted with the record so far.
  void Abort(const std::string& why);
  /// The exercise has been opened and not yet finished or aborted.
  bool running() const;
  /// Its World is still being built (Draw shows the progress bar): background work, for ui-drive.
  bool opening() const;

  struct Impl;  ///< exercise_screen.cpp

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace app
