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
void DrawJigsaw(AppState& app, Router& go);     ///< jigsaw.cpp: the anatomy jigsaw

/// One frame of the application (between ImGui::NewFrame and ImGui::Render).
void DrawApp(AppState& app, Router& go);

/// Goes to the home the actor's role opens (and reads what it shows).
void GoHome(AppState& app, Router& go, const assess::Actor& actor);
/// Opens the debrief of `attempt` (reads it and the progression sentence).
void GoDebrief(AppState& app, Router& go, int64_t attempt, const std::string& change = "");

/// The first screen: first run when the database is missing or has no user, else login.
void OpenFirstScreen(AppState& app, Router& go);

/// A full-viewport window with no decoration (each screen draws into one).
bool BeginScreen(const char* id);
void EndScreen();
/// A home's first line: "Welcome, NAME" (with `role` beside it when given), then Free practice,
/// Atlas and Log out. False when the user logged out (the screen is ended: return at once).
bool DrawHomeHeader(AppState& app, Router& go, const char* role);

}  // namespace app
