// The exercise screen (exercise_screen.h): opening (the World built on a worker behind a
// progress bar), the attempt begun in the store, the procedure screen with the exercise's panel
// (objectives, limits, Finish / Abort) and banner, and the end: the session finished, scored and
// stored. The screen draws and posts; the session (app/session/) and assessment/ decide.
#include "ui/screens/exercise_screen.h"

#include <imgui.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <mutex>

#include "session/exercise_session.h"
#include "sim/script.h"
#include "realtime/clock.h"
#include "run/live_session.h"
#include "ui/live_screen.h"
#include "ui/screens/widgets.h"

namespace app {

namespace {

const ImVec4 kAmber(1.0f, 0.72f, 0.2f, 1), kRed(1.0f, 0.3f, 0.25f, 1), kGreen(0.4f, 0.9f, 0.4f, 1);

int64_t WallNowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// what the window built on its worker: the session, then the live run on its World
struct Built {
  std::unique_ptr<ExerciseSession> session;
  std::unique_ptr<SessionRecorder> recorder;
  std::unique_ptr<rt::LiveSession> live;  // last: its loop stops before the recorder goes
  ~Built() {
    if (live) live->loop().Stop();
  }
  Built() = default;
  Built(Built&&) = default;
  Built& operator=(Built&&) = default;
};

// one limit as a bar: amber from 80 %, red at the limit
void LimitBar(const char* what, double value, double limit, const char* unit) {
  if (limit <= 0) {
    ImGui::Text("%s %.1f %s (no limit)", what, value, unit);
    return;
  }
  const double f = value / limit;
  const ImVec4 c = f >= 1 ? kRed : f >= 0.8 ? kAmber : ImVec4(0.3f, 0.6f, 0.9f, 1);
  char over[96];
  std::snprintf(over, sizeof over, "%s %.1f / %.0f %s", what, value, limit, unit);
  ImGui::PushStyleColor(ImGuiCol_PlotHistogram, c);
  ImGui::ProgressBar(static_cast<float>(std::min(1.0, f)), ImVec2(-1, 0), over);
  ImGui::PopStyleColor();
}

// an objective in plain words: "cath engaged in left main for 2 s"
std::string ObjectiveWords(const assess::Exercise& x, const assess::ObjectiveDesc& o) {
  std::string segs;
  for (size_t i = 0; i < o.segments.size(); ++i) segs += (i ? (o.kind == assess::ObjectiveKind::Image ? " and " : " or ") : "") + o.segments[i];
  const std::string who = o.instrument.empty() ? "a tip" : o.instrument;
  char b[256];
  switch (o.kind) {
    case assess::ObjectiveKind::Reach: std::snprintf(b, sizeof b, "%s to %s", who.c_str(), segs.c_str()); break;
    case assess::ObjectiveKind::Engage:
      std::snprintf(b, sizeof b, "%s engaged in %s for %.0f s", who.c_str(), segs.c_str(), o.hold_s);
      break;
    case assess::ObjectiveKind::Image: {
      std::string before;  // a roadmap: "... before wire to LAD proximal"
      for (const assess::ObjectiveDesc& other : x.objectives)
        if (!o.before.empty() && other.id == o.before && other.kind != assess::ObjectiveKind::Image)
          before = " before " + ObjectiveWords(x, other);
      std::snprintf(b, sizeof b, "%s opacified in %s%s%s", segs.c_str(), o.view.c_str(),
                    o.when == assess::ObjectiveDesc::When::BeforeTherapy ? " (baseline)"
                    : o.when == assess::ObjectiveDesc::When::AfterStent  ? " (final)"
                                                                          : "",
                    before.c_str());
      break;
    }
    case assess::ObjectiveKind::Cross: std::snprintf(b, sizeof b, "%s across %s", who.c_str(), o.lesion.c_str()); break;
    case assess::ObjectiveKind::Flap: std::snprintf(b, sizeof b, "dissection flap covered by a stent"); break;
    case assess::ObjectiveKind::Stent:
      std::snprintf(b, sizeof b, "stent on %s (%.0f %% covered)", o.lesion.c_str(), o.coverage_pct);
      break;
  }
  return b;
}

}  // namespace

assess::AttemptDriver StoredDriver(const ExerciseScreenOptions& o) {
  if (o.tracker_port >= 0 && o.driver != assess::AttemptDriver::UiDrive) return assess::AttemptDriver::Tracker;
  return o.driver;
}

struct ExerciseScreen::Impl {
  // what was opened
  ExerciseEntry entry;
  assess::Store* store = nullptr;
  assess::Actor actor;
  ExerciseScreenOptions options;
  std::vector<std::string> slot_names;
  // opening
  std::future<sim::Result<Built>> pending;
  int64_t open_ns = 0;
  // running
  Built built;
  std::unique_ptr<LiveScreen> screen;
  int64_t attempt = 0;
  int64_t start_ms = 0;
  int64_t run_ns = 0;
  SessionProgress progress;
  bool confirm_finish = false, confirm_abort = false;
  // the end
  ExerciseOutcome outcome;
  std::unique_ptr<ExerciseRunResult> result;
  std::string journal_error;
  std::mutex journal_mu;

  void Begin();
  void DrawOpening();
  void DrawPanel(const rt::LiveFrame& f);
  void DrawBanner(const rt::LiveFrame& f);
  void DrawHints();
  void End(bool complete, const std::string& why);
  void Fail(const std::string& why) {
    if (built.live) built.live->loop().Stop();
    outcome.state = ExerciseOutcome::State::Failed;
    outcome.message = why;
  }
};

ExerciseScreen::ExerciseScreen() : impl_(std::make_unique<Impl>()) {}

ExerciseScreen::~ExerciseScreen() {
  if (running()) Abort("screen closed");
}

bool ExerciseScreen::opening() const { return impl_->outcome.state == ExerciseOutcome::State::Opening; }

bool ExerciseScreen::running() const {
  const auto s = impl_->outcome.state;
  return s == ExerciseOutcome::State::Opening || s == ExerciseOutcome::State::Running;
}

/// The instrument name of each slot in the window: the order the exercise's expert script gives
/// them (cath before wire, as the objectives name them), else the objectives' order.
static std::vector<std::string> WindowSlotNames(const ExerciseEntry& e) {
  std::vector<std::string> names;
  const auto add = [&](const std::string& n) {
    if (!n.empty() && std::find(names.begin(), names.end(), n) == names.end() &&
        names.size() < static_cast<size_t>(sim::kMaxInstruments))
      names.push_back(n);
  };
  for (const assess::StartInstrument& si : e.exercise.start) add(si.name);  // the start's slots come first
  std::string expert = e.path;
  if (expert.size() > 5 && expert.ends_with(".json")) expert = expert.substr(0, expert.size() - 5) + ".expert.txt";
  std::vector<std::string> start;
  for (const assess::StartInstrument& si : e.exercise.start) start.push_back(si.name);
  if (auto script = sim::LoadScript(expert, start))
    for (const sim::ScriptAction& a : script.value().actions)
      if (a.verb == sim::ActionVerb::Insert) add(a.instrument);
  for (const assess::ObjectiveDesc& o : e.exercise.objectives) add(o.instrument);
  for (int k = static_cast<int>(names.size()); k < sim::kMaxInstruments; ++k) names.push_back("slot " + std::to_string(k + 1));
  return names;
}

void ExerciseScreen::Open(const ExerciseEntry& entry, assess::Store* store, const assess::Actor& actor,
                          const ExerciseScreenOptions& options) {
  if (running()) Abort("another exercise opened");
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  m.entry = entry;
  m.store = store;
  m.actor = actor;
  m.options = options;
  m.slot_names = WindowSlotNames(entry);
  m.open_ns = rt::NowNs();
  m.outcome.state = ExerciseOutcome::State::Opening;
  // the anatomy, its lumen, the catalog and the World are built on a worker behind a progress bar
  const assess::Exercise ex = entry.exercise;
  const std::vector<std::string> names = m.slot_names;
  const bool fifo = options.fifo && options.realtime;
  const std::string driver = assess::AttemptDriverName(StoredDriver(options));
  const int tracker_port = options.tracker_port;
  const std::string tracker_host = options.tracker_host;
  m.pending = std::async(std::launch::async, [ex, names, fifo, driver, tracker_port, tracker_host]() -> sim::Result<Built> {
    SessionDesc sd;
    sd.script = "window";
    sd.driver = driver;
    sd.slot_names = names;
    auto session = ExerciseSession::Create(ex, sd);
    if (!session) return session.error();
    Built b;
    b.session = std::move(session.value());
    b.recorder = std::make_unique<SessionRecorder>(*b.session);
    rt::LiveDesc ld;
    ld.source = tracker_port >= 0 ? rt::LiveDesc::Source::Haptic : rt::LiveDesc::Source::Hands;
    ld.haptic_port = std::max(tracker_port, 0);
    ld.host = tracker_host;
    ld.content = &b.session->content();
    ld.world = &b.session->world();
    ld.world_desc = &b.session->world_desc();
    ld.observer = b.recorder.get();
    ld.fifo = fifo;
    ld.ct.file = ex.ct.file;  // the exercise's CT behind the anatomy, if it names one
    ld.ct.frame = ex.ct.transform;
    ld.ct.iodine = ex.ct.remove_iodine ? CtIodine::Remove : CtIodine::Keep;
    ld.ct.iodine_hu = ex.ct.iodine_hu;
    auto live = rt::LiveSession::Build(ld);
    if (!live) return live.error();
    b.live = std::move(live.value());
    return b;
  });
}

// the World is built: the attempt begins (the exercise registered first by an admin or director,
// as `irsim run --as` does) and is journalled from the session's own thread
void ExerciseScreen::Impl::Begin() {
  auto r = pending.get();
  if (!r) return Fail(entry.path + ": " + r.error().message);
  built = std::move(r.value());
  const assess::Exercise& ex = entry.exercise;
  start_ms = WallNowMs();
  if (store) {
    if (actor.role == assess::Role::Admin || actor.role == assess::Role::Director)
      if (auto e = store->AddExercise(actor, StoreExerciseDesc(ex)); !e) return Fail(e.error().message);
    // stored only against the content the database registered (a forged file is refused)
    // the tracker, when the live run reads one (ui-drive's file stays ui-drive's); else the window's hands
    const assess::AttemptDriver driver = StoredDriver(options);
    auto id = store->BeginAttempt(actor, ex.id, ex.version, start_ms, ExerciseContentSha256(ex), driver);
    if (!id) return Fail(id.error().message);
    attempt = id.value();
    outcome.attempt = attempt;
    assess::Store* st = store;
    const assess::Actor who = actor;
    const int64_t n = attempt;
    built.session->StartJournalThread([this, st, who, n](const assess::RunSummary& s, const std::string& record) {
      assess::Journal j{WallNowMs(), record, {}};
      for (const auto& mv : s.metrics) j.metrics.push_back({mv.name, mv.value, mv.unit});
      if (auto e = st->JournalAttempt(who, n, j); !e) {
        std::lock_guard<std::mutex> lock(journal_mu);
        if (journal_error.empty()) journal_error = e.error().message;
      }
    });
  } else {
    built.session->StartJournalThread({});
  }
  screen = std::make_unique<LiveScreen>(*built.live);
  screen->SetTray(ex.devices, slot_names);
  // the C-arm offers the views the exercise's image objectives name, as a lab's presets are set up for a case
  std::vector<LiveScreen::View> views;
  for (const auto& o : ex.objectives)
    if (const assess::View* v = o.view.empty() ? nullptr : assess::FindView(o.view)) views.push_back({v->name, v->lao_deg, v->cra_deg});
  screen->SetViews(views);
  screen->SetExercisePanel([this](const rt::LiveFrame& f) { DrawPanel(f); }, [this](const rt::LiveFrame& f) { DrawBanner(f); });
  run_ns = rt::NowNs();
  if (options.realtime) built.live->loop().Start();
  outcome.state = ExerciseOutcome::State::Running;
}

void ExerciseScreen::Impl::DrawOpening() {
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(ImVec2(vp->Pos.x + vp->Size.x * 0.5f, vp->Pos.y + vp->Size.y * 0.5f), 0, ImVec2(0.5f, 0.5f));
  ImGui::Begin("opening", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize);
  const double t = 1e-9 * static_cast<double>(rt::NowNs() - open_ns);
  ImGui::Text("Opening %s: the patient's vessels, their lumen, the devices, the World ...", entry.exercise.title.c_str());
  ImGui::ProgressBar(static_cast<float>(1 - std::exp(-t / 0.6)), ImVec2(560, 0), "");
  ImGui::End();
}

// the exercise's panel beside the monitors: the objectives (ticked with the time), the limits, Finish and Abort
void ExerciseScreen::Impl::DrawPanel(const rt::LiveFrame& f) {
  const assess::Exercise& ex = entry.exercise;
  built.session->ReadProgress(progress);
  ImGui::TextWrapped("%s", ex.title.c_str());
  // the tracker's link: until it says Hello and sends, the simulation holds (and says so)
  if (haptic::HapticBridge* bridge = built.live->bridge()) {
    const bool waiting = f.held || f.step == 0;
    ImGui::PushStyleColor(ImGuiCol_Text, waiting ? kRed : kGreen);  // wrapped to the panel, never cut off
    if (waiting) ImGui::TextWrapped("Instrument tracker not connected: waiting on UDP port %u (the simulation holds)", bridge->port());
    else ImGui::TextWrapped("Instrument tracker connected (UDP port %u)", bridge->port());
    ImGui::PopStyleColor();
  }
  ImGui::Separator();
  ImGui::TextUnformatted("Objectives");
  for (int i = 0; i < progress.objective_count; ++i) {
    const SessionProgress::Objective& o = progress.objective[i];
    const std::string words = i < static_cast<int>(ex.objectives.size()) ? ObjectiveWords(ex, ex.objectives[i]) : o.id;
    // wrapped to the panel: an objective is never cut off
    if (o.met) ImGui::PushStyleColor(ImGuiCol_Text, kGreen);
    if (o.met) ImGui::TextWrapped("[x] %s  (met at %.1f s)", words.c_str(), o.t);
    else ImGui::TextWrapped("[ ] %s%s", words.c_str(), o.required ? "" : " (optional)");
    if (o.met) ImGui::PopStyleColor();
  }
  ImGui::Separator();
  const sim::ProcedureSummary& p = f.out.procedure;
  const double contrast_limit = p.contrast_limit_mL > 0 ? p.contrast_limit_mL : ex.limits.contrast_mL;
  LimitBar("contrast", p.contrast_mL, contrast_limit, "mL");
  LimitBar("fluoroscopy", p.fluoro_s, ex.limits.fluoro_s, "s");
  LimitBar("procedure time", f.out.time, ex.limits.procedure_s, "s");
  ImGui::Separator();
  if (ui::Button("Finish")) confirm_finish = true;
  ImGui::SameLine();
  if (ui::Button("Abort")) confirm_abort = true;
  DrawHints();
  std::lock_guard<std::mutex> lock(journal_mu);
  if (!journal_error.empty()) ImGui::TextColored(kAmber, "journal: %s", journal_error.c_str());
}

// beside Finish and Abort, the button for the next hint with its cost (asking is an input of the
// attempt: the session takes it after the next step, into the record and the score); under them
// the hints asked for, the newest first, so it is in view
void ExerciseScreen::Impl::DrawHints() {
  const std::vector<assess::Hint>& hints = entry.exercise.hints;
  if (hints.empty()) return;
  const int asked = std::min<int>(built.session->hints_requested(), static_cast<int>(hints.size()));
  ImGui::SameLine();
  if (asked < static_cast<int>(hints.size())) {
    char label[64];
    std::snprintf(label, sizeof label, "Hint (-%g points)", hints[static_cast<size_t>(asked)].cost_points);
    if (ui::Button(label)) (void)built.session->RequestHint();
    ImGui::SameLine();
    ImGui::TextDisabled("%d/%zu", asked, hints.size());
  } else {
    ImGui::TextDisabled("every hint taken (%zu)", hints.size());
  }
  for (int i = asked - 1; i >= 0; --i) {
    ImGui::PushStyleColor(ImGuiCol_Text, kAmber);
    ImGui::TextWrapped("Hint %d: %s", i + 1, hints[static_cast<size_t>(i)].text.c_str());
    ImGui::PopStyleColor();
  }
}

void ExerciseScreen::Impl::DrawBanner(const rt::LiveFrame& f) {
  (void)f;
  if (progress.critical_count > 0) {
    ImGui::PushStyleColor(ImGuiCol_Text, kRed);
    ImGui::TextWrapped("CRITICAL (%d): %s", progress.critical_count, progress.last_critical);
    ImGui::PopStyleColor();
  }
}

// the attempt ends: the loop stops, the session finishes (its journal thread joined) and scores,
// the store gets the result (Complete) or the record so far (Aborted)
void ExerciseScreen::Impl::End(bool complete, const std::string& why) {
  built.live->loop().Stop();
  auto r = built.session->Finish();
  if (!r) {
    if (store && attempt) {
      assess::AttemptResult ab;
      ab.end_ms = WallNowMs();
      ab.status = assess::AttemptStatus::Aborted;
      (void)store->FinishAttempt(actor, attempt, ab);
    }
    return Fail(r.error().message);
  }
  result = std::make_unique<ExerciseRunResult>(std::move(r.value()));
  result->wall_time_s = 1e-9 * static_cast<double>(rt::NowNs() - run_ns);
  // a gamepad that moved during the attempt drove it (the record says so too)
  const bool gamepad = StoredDriver(options) == assess::AttemptDriver::Keyboard && screen && screen->gamepad_used();
  if (gamepad) result->record.driver = assess::AttemptDriverName(assess::AttemptDriver::Gamepad);
  if (store && attempt) {
    assess::AttemptResult ar = StoreResult(*result);
    ar.end_ms = WallNowMs();
    if (gamepad) ar.driver = assess::AttemptDriver::Gamepad;
    if (!complete) {
      ar.status = assess::AttemptStatus::Aborted;
      ar.score = 0;
      ar.pass = false;
    }
    if (auto e = store->FinishAttempt(actor, attempt, ar); !e) return Fail(e.error().message);
  }
  outcome.state = complete ? ExerciseOutcome::State::Finished : ExerciseOutcome::State::Aborted;
  outcome.result = complete ? result.get() : nullptr;
  outcome.message = why;
}

void ExerciseScreen::Abort(const std::string& why) {
  Impl& m = *impl_;
  if (m.outcome.state == ExerciseOutcome::State::Opening && m.pending.valid()) {
    (void)m.pending.get();  // nothing begun yet: the built run is dropped
    m.outcome.state = ExerciseOutcome::State::Aborted;
    m.outcome.message = why;
    return;
  }
  if (m.outcome.state == ExerciseOutcome::State::Running) m.End(false, why);
}

ExerciseOutcome ExerciseScreen::Draw() {
  Impl& m = *impl_;
  if (m.outcome.state == ExerciseOutcome::State::Opening) {
    if (m.pending.valid() && m.pending.wait_for(std::chrono::seconds(0)) == std::future_status::ready) m.Begin();
    else m.DrawOpening();
  }
  if (m.outcome.state != ExerciseOutcome::State::Running) return m.outcome;
  rt::SimLoop& loop = m.built.live->loop();
  m.screen->Frame();
  // the stepped clock: the simulated time a frame is worth, on this thread, after the hands of this frame
  if (!m.options.realtime) loop.StepFor(m.options.frame_s);

  // the confirmations
  if (m.confirm_finish) ImGui::OpenPopup("Finish the attempt?");
  if (m.confirm_abort) ImGui::OpenPopup("Abort the attempt?");
  m.confirm_finish = m.confirm_abort = false;
  bool finish = false, abort = false;
  if (ImGui::BeginPopupModal("Finish the attempt?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::TextUnformatted("The attempt ends here and is scored.");
    if (ui::Button("Finish and score")) finish = true, ImGui::CloseCurrentPopup();
    ImGui::SameLine();
    if (ui::Button("Keep going")) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
  if (ImGui::BeginPopupModal("Abort the attempt?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::TextUnformatted("The attempt is stored as aborted, without a score.");
    if (ui::Button("Abort the attempt")) abort = true, ImGui::CloseCurrentPopup();
    ImGui::SameLine();
    if (ui::Button("Keep going")) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
  // a critical error that ends the procedure (or the time up) ends the attempt as complete
  const bool ended = m.screen->frame().ended || m.built.session->ended();
  if (finish || ended) m.End(true, ended ? "the procedure ended" : "finished");
  else if (abort) m.End(false, "aborted by the trainee");
  return m.outcome;
}

}  // namespace app
