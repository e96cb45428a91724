// A real GLFW window (on $DISPLAY, else an Xvfb the test starts: CI runs it, never skips) showing
// the application's login screen, compared pixel for pixel with the OSMesa rendering of the same
// screen: the window the trainee sees is the one the offscreen tests and pictures check.
#include <gtest/gtest.h>
#include <imgui.h>

#include <filesystem>

#include "assess/store.h"
#include "platform/backend.h"
#include "ui/screens/driver.h"
#include "ui/screens/screens.h"
#include "xvfb.h"

namespace {

struct ImGuiScope {
  ImGuiScope() {
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::StyleColorsDark();
  }
  ~ImGuiScope() { ImGui::DestroyContext(); }
};

// the login screen of `db` drawn on `backend` (frames on the stepped clock, the same count)
std::vector<uint8_t> LoginPixels(app::Backend& backend, const std::string& db) {
  app::AppOptions o;
  o.db_path = db;
  o.realtime = false;
  app::AppState state(o);
  app::Router go;
  app::OpenFirstScreen(state, go);
  EXPECT_EQ(go.top().screen, app::Screen::Login);
  for (int i = 0; i < 4; ++i) {
    ImGui::GetIO().MousePos = ImVec2(-1, -1);
    app::AppFrame(backend, state, go, false);
    state.AdvanceFrame();
  }
  return backend.ReadPixels();
}

}  // namespace

TEST(Window, TheLoginScreenInAGlfwWindowIsTheOsMesaOneAtEveryPixel) {
  ASSERT_EQ(testsupport::Xvfb::EnsureDisplay(), "");
  const std::string dir = ::testing::TempDir() + "/irsim_window_test";
  std::filesystem::create_directories(dir);
  const std::string db = dir + "/trainees.db";
  std::filesystem::remove(db);
  {
    assess::OpenOptions c;
    c.create = true;
    auto s = assess::Store::Open(db, c);
    ASSERT_TRUE(s.ok());
    ASSERT_TRUE(s->SetupAdmin("root", "pw-admin-123", 0).ok());
  }
  constexpr int kW = 900, kH = 600;
  std::vector<uint8_t> window, offscreen;
  int ww = 0, wh = 0;
  {
    ImGuiScope imgui;
    std::string error;
    auto win = app::CreateWindowBackend(kW, kH, "IR Trainer (window test)", &error);
    ASSERT_TRUE(win) << error;
    win->KeepPresentedFrames(true);
    ww = win->width();
    wh = win->height();
    // the window's own size decides the layout: the offscreen buffer takes the same
    ImGui::GetIO().DisplaySize = ImVec2(float(ww), float(wh));
    window = LoginPixels(*win, db);
  }
  ASSERT_EQ(ww, kW);
  ASSERT_EQ(wh, kH);
  {
    ImGuiScope imgui;
    std::string error;
    auto off = app::CreateOffscreenBackend(ww, wh, &error);
    ASSERT_TRUE(off) << error;
    offscreen = LoginPixels(*off, db);
  }
  ASSERT_EQ(window.size(), offscreen.size());
  size_t differ = 0;
  int worst = 0;
  for (size_t i = 0; i < window.size(); i += 4)
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int(window[i + c]) - int(offscreen[i + c]));
      worst = std::max(worst, d);
      if (d > 0) {
        ++differ;
        break;
      }
    }
  // the screen is not blank: the login's text and fields are drawn
  size_t lit = 0;
  for (size_t i = 0; i < offscreen.size(); i += 4) lit += offscreen[i] > 100;
  EXPECT_GT(lit, 2000u);
  EXPECT_EQ(differ, 0u) << "pixels differing: " << differ << " of " << window.size() / 4 << ", worst channel difference " << worst;
}
