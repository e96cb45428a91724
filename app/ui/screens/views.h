// The screens that own heavy state: free practice (a live procedure on an anatomy: the
// procedure screen of issue 14) and the open exercise. Each is built on a worker while the
// window shows a progress bar.
#pragma once

#include <future>
#include <memory>
#include <optional>
#include <string>

#include "assess/exercise.h"
#include "assess/progression.h"
#include "run/live_session.h"
#include "ui/live_screen.h"
#include "ui/screens/exercise_screen.h"

namespace app {

class PracticeView {
 public:
  /// Starts building a live session on `anatomy`; realtime false: the loop is stepped by Draw.
  PracticeView(std::string anatomy, bool realtime, double frame_s);
  ~PracticeView();
  /// One frame: the progress bar while building, then the procedure screen. False when the
  /// session could not be built (problem() says why).
  bool Draw();
  bool ready() const { return screen_ != nullptr; }
  const std::string& problem() const { return problem_; }
  const std::string& anatomy() const { return anatomy_; }
  /// The procedure screen's Atlas button was pressed.
  bool TakeAtlasRequest() { return screen_ && screen_->TakeAtlasRequest(); }

 private:
  std::string anatomy_, problem_;
  bool realtime_;
  double frame_s_;
  int64_t t0_ns_ = 0;
  std::future<sim::Result<std::unique_ptr<rt::LiveSession>>> pending_;
  std::unique_ptr<rt::LiveSession> session_;
  std::unique_ptr<LiveScreen> screen_;
};

/// The open exercise: the exercise screen (the graded attempt) and the trainee's progress before
/// it, for the debrief's sentence on what the attempt changed.
struct ExerciseView {
  ExerciseScreen screen;
  std::optional<assess::Progress> before;
};

/// A progress bar in the middle of the viewport (long work whose end is not known: it
/// approaches full with time).
void DrawProgress(const std::string& what, double seconds);

}  // namespace app
