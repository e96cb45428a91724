// Every screen of the trainer application, one file each in app/ui/screens/, one entry point
// each (STYLE.md §11). DrawApp draws the router's top screen and the error dialog over it.
#pragma once

#include "ui/screens/app_state.h"

namespace app {

void DrawFirstRun(AppState& app, Router& go);   ///< first_run.cpp: the first admin
void DrawLogin(AppState& app, Router& go);      ///< login.cpp
void DrawHome(AppState& app, Router& go);       ///< home.cpp: the trainee's curriculum map
void DrawStaffHome(AppState& app, Router& go);  ///< staff_home.cpp: instructor, director, admin
void DrawBriefing(AppState& app, Router& go);   ///< briefing.cpp
void DrawExercise(AppState& app, Router& go);   ///< exercise.cpp: the attempt in the window
void DrawDebrief(AppState& app, Router& go);    ///< debrief.cpp
void DrawPractice(AppState& app, Router& go);   ///< practice.cpp: free practice (the procedure screen)
void DrawAtlas(AppState& app, Router& go);      ///< atlas.cpp
void DrawPlayer(AppState& app, Router& go);     ///< player.cpp: the replay player of a stored attempt
void DrawJigsaw(AppState& app, Router& go);     ///< jigsaw.cpp: the anatomy jigsaw
void DrawCohorts(AppState& app, Router& go);    ///< cohorts.cpp: the cohorts an instructor teaches (all for a director)
void DrawTrainee(AppState& app, Router& go);    ///< trainee.cpp: one trainee's attempts and learning curves
void DrawDashboard(AppState& app, Router& go);  ///< dashboard.cpp: the program director's dashboard
void DrawExport(AppState& app, Router& go);     ///< export.cpp: a cohort report to a file, in the background

/// Open a staff screen (push it and read what it shows, off the UI thread); the store's refusal,
/// for a role that may not, is the screen's message.
void OpenCohorts(AppState& app, Router& go);
void OpenTrainee(AppState& app, Router& go, const std::string& trainee);
void OpenDashboard(AppState& app, Router& go);
void OpenExport(AppState& app, Router& go);

void DrawChangePassword(AppState& app, Router& go);  ///< login.cpp: a one-time password's replacement
void DrawUsers(AppState& app, Router& go);      ///< users.cpp: the admin's users and cohorts
void DrawAudit(AppState& app, Router& go);      ///< audit.cpp: the audit log

/// Opens the users screen (reads what it shows; the store refuses anyone but an admin, and the
/// screen then shows why).
void OpenUsers(AppState& app, Router& go);
/// Opens the audit log (director or admin; anyone else sees the store's refusal).
void OpenAudit(AppState& app, Router& go);

/// One frame of the application (between ImGui::NewFrame and ImGui::Render).
void DrawApp(AppState& app, Router& go);

/// Goes to the home the actor's role opens (and reads what it shows); an actor with a one-time
/// password goes to choose their own first.
void GoHome(AppState& app, Router& go, const assess::Actor& actor);
/// Opens the debrief of `attempt` (reads it and the progression sentence).
void GoDebrief(AppState& app, Router& go, int64_t attempt, const std::string& change = "");

/// Opens the replay player on `attempt` with its cursor at `at_s` (the debrief's Watch replay,
/// the trainee page's attempts): the store's access rules decide (a denial is a dialog and the
/// screen stays); the record is decoded and its anatomy built on a worker behind a progress bar.
void OpenPlayer(AppState& app, Router& go, int64_t attempt, double at_s = 0);

/// The stage sign-off of `row`'s exercise where a stage after it asks for one (the player's and
/// the debrief's): who signed it and when, or for an instructor who teaches the trainee the
/// "Sign off STAGE" button (its result in `message`; `progress`, the trainee's, is re-read).
/// True when the button was pressed.
bool DrawStageSignOff(AppState& app, Router& go, const assess::AttemptRow& row, std::optional<assess::Progress>& progress,
                      std::string& message);
/// The newest attempts the actor may see, each with its Watch button (the staff home's way to
/// the player until the trainee pages list them).
void DrawRecentReplays(AppState& app, Router& go, int count = 5);

/// The first screen: first run when the database is missing or has no user, else login.
void OpenFirstScreen(AppState& app, Router& go);

/// A full-viewport window with no decoration (each screen draws into one).
bool BeginScreen(const char* id);
void EndScreen();
/// A home's first line: "Welcome, NAME" (with `role` beside it when given), then Free practice,
/// Atlas and Log out. False when the user logged out (the screen is ended: return at once).
bool DrawHomeHeader(AppState& app, Router& go, const char* role);

}  // namespace app
