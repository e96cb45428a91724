// Cohorts I teach (a director and an admin: every cohort): a table per cohort, one row per trainee
// with the current stage, attempts, last and best score, pass rate, fluoroscopy and contrast as
// multiples of the expert benchmark, and the flags (struggling, plateau, a critical error this
// week), sortable by any column, filtered by exercise and date. The rows are assess::ReviewCohort's
// over what Store::ReadCohort lets the actor read (a cohort they do not teach is refused there);
// a trainee's name opens their page.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "assess/report.h"
#include "ui/screens/screens.h"
#include "ui/screens/staff.h"
#include "ui/screens/widgets.h"

namespace app {
namespace {

enum Column { kTrainee, kStage, kAttempts, kLast, kBest, kPassRate, kFluoro, kContrast, kFlags, kColumns };
const char* const kHeaders[kColumns] = {"Trainee", "Stage", "Attempts", "Last", "Best", "Pass rate",
                                        "Fluoro vs expert", "Contrast vs expert", "Flags"};

int FlagCount(const assess::TraineeReviewRow& r) { return int(r.struggling) + int(r.plateau) + int(r.critical); }

// the order of the rows for ImGui's sort specs (ties by name)
std::vector<size_t> Sorted(const assess::CohortReview& c, int column, bool ascending) {
  std::vector<size_t> order(c.rows.size());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](const assess::TraineeReviewRow& r) -> double {
    auto finite = [](double v) { return std::isfinite(v) ? v : 1e9; };
    switch (column) {
      case kStage: return r.stage;
      case kAttempts: return r.attempts;
      case kLast: return r.has_score ? r.last : -1;
      case kBest: return r.has_score ? r.best : -1;
      case kPassRate: return r.pass_rate;
      case kFluoro: return finite(r.fluoro_x);
      case kContrast: return finite(r.contrast_x);
      case kFlags: return FlagCount(r);
      default: return 0;
    }
  };
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const auto &x = c.rows[a], &y = c.rows[b];
    if (column != kTrainee && key(x) != key(y)) return ascending ? key(x) < key(y) : key(x) > key(y);
    return ascending || column != kTrainee ? x.name < y.name : x.name > y.name;
  });
  return order;
}

void Ratio(double v) {
  if (!std::isfinite(v)) return ui::ColoredText(ui::kMuted, "-");
  ui::ColoredText(v <= 1.25 ? ui::kGreen : v <= 2 ? ui::kAmber : ui::kRed, "%.2fx", v);
}

void DrawRow(AppState& app, Router& go, const assess::TraineeReviewRow& r) {
  ImGui::TableNextRow();
  ImGui::TableNextColumn();
  // a selectable, not a small button: its text is not clipped at the descenders
  ImGui::PushStyleColor(ImGuiCol_Text, ui::kBlue);  // a link
  if (ImGui::Selectable(r.name.c_str())) OpenTrainee(app, go, r.name);
  ImGui::PopStyleColor();
  ui::Registry::Get().Add({r.name, ImGui::GetItemRectMin(), ImGui::GetItemRectMax(), true, false});
  ImGui::TableNextColumn();
  if (r.stage == 0) ui::ColoredText(ui::kMuted, "not started");
  else if (r.stage_title == "proficient") ui::ColoredText(ui::kAmber, "proficient");
  else ImGui::Text("%d %s", r.stage, r.stage_title.c_str());
  ImGui::TableNextColumn();
  if (r.uncounted > 0) ImGui::Text("%d (%d not counted)", r.attempts, r.uncounted);  // scripted or practice
  else ImGui::Text("%d", r.attempts);
  ImGui::TableNextColumn();
  if (r.has_score) ImGui::Text("%.0f", r.last);
  else ui::ColoredText(ui::kMuted, "-");
  ImGui::TableNextColumn();
  if (r.has_score) ImGui::Text("%.0f", r.best);
  else ui::ColoredText(ui::kMuted, "-");
  ImGui::TableNextColumn();
  if (r.complete) ImGui::Text("%.0f%%", 100 * r.pass_rate);
  else ui::ColoredText(ui::kMuted, "-");
  ImGui::TableNextColumn();
  Ratio(r.fluoro_x);
  ImGui::TableNextColumn();
  Ratio(r.contrast_x);
  ImGui::TableNextColumn();
  bool any = false;
  auto flag = [&](bool on, ImVec4 colour, const char* text) {
    if (!on) return;
    if (any) ImGui::SameLine();
    ui::ColoredText(colour, "%s", text);
    any = true;
  };
  flag(r.struggling, ui::kRed, "struggling");
  flag(r.plateau, ui::kAmber, "plateau");
  flag(r.critical, ui::kRed, "critical this week");
}

void DrawCohortTable(AppState& app, Router& go, const assess::CohortReview& c) {
  ImGui::Spacing();
  ImGui::SetWindowFontScale(1.2f);
  ImGui::TextUnformatted(c.cohort.c_str());
  ImGui::SetWindowFontScale(1.0f);
  ImGui::SameLine();
  std::string inst;
  for (const std::string& i : c.instructors) inst += (inst.empty() ? "" : ", ") + i;
  ui::ColoredText(ui::kMuted, "  %zu trainees; instructors: %s", c.rows.size(), inst.empty() ? "none" : inst.c_str());
  if (c.rows.empty()) {
    ui::ColoredText(ui::kMuted, "  no trainees in this cohort yet");
    return;
  }
  const ImGuiTableFlags flags = ImGuiTableFlags_Sortable | ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerH |
                                ImGuiTableFlags_SizingFixedFit;
  if (!ImGui::BeginTable(("cohort##" + c.cohort).c_str(), kColumns, flags)) return;
  for (int i = 0; i < kColumns; ++i) {
    ImGuiTableColumnFlags f = i == kTrainee ? ImGuiTableColumnFlags_DefaultSort : 0;
    if (i == kBest || i == kLast || i == kPassRate || i == kFlags || i == kAttempts || i == kStage)
      f |= ImGuiTableColumnFlags_PreferSortDescending;
    ImGui::TableSetupColumn(kHeaders[i], f, i == kTrainee ? 190.0f : 0.0f);
  }
  // the header row by hand, so ui-drive can click a column to sort by it
  ImGui::TableNextRow(ImGuiTableRowFlags_Headers);
  for (int i = 0; i < kColumns; ++i) {
    ImGui::TableSetColumnIndex(i);
    ImGui::TableHeader(kHeaders[i]);
    ui::Registry::Get().Add({kHeaders[i], ImGui::GetItemRectMin(), ImGui::GetItemRectMax(), true, false});
  }
  int column = kTrainee;
  bool ascending = true;
  if (const ImGuiTableSortSpecs* s = ImGui::TableGetSortSpecs(); s && s->SpecsCount > 0) {
    column = s->Specs[0].ColumnIndex;
    ascending = s->Specs[0].SortDirection == ImGuiSortDirection_Ascending;
  }
  for (size_t i : Sorted(c, column, ascending)) {
    ImGui::PushID(static_cast<int>(i));
    DrawRow(app, go, c.rows[i]);
    ImGui::PopID();
  }
  ImGui::EndTable();
}

// the rows again for the chosen exercise (no store access: the data is the date range's)
void Review(AppState& app, CohortsView& v) {
  v.reviews.clear();
  for (const assess::CohortData& d : v.data) v.reviews.push_back(assess::ReviewCohort(d, v.exercise, app.NowMs()));
}

// reads every cohort the actor may review in the date range, on a worker
void Load(AppState& app, const assess::Actor& actor) {
  CohortsView& v = Staff(app).cohorts;
  v.loaded = false;
  v.filter_problem.clear();
  auto range = assess::ParseDateRange(v.from, v.to, "first day", "last day");
  if (!range) {
    v.filter_problem = range.error().message;
    v.loaded = true;
    return;
  }
  assess::Store* store = &*app.store;
  app.Start("Reading the cohorts", [store, actor, range = *range]() -> std::function<void(AppState&, Router&)> {
    std::string problem;
    std::vector<assess::CohortData> data;
    if (auto d = assess::ReadReviewCohorts(*store, actor, range.from_ms, range.to_ms, "cohorts screen")) data = std::move(*d);
    else problem = d.error().message;
    return [problem, data = std::move(data)](AppState& app, Router&) mutable {
      CohortsView& v = Staff(app).cohorts;
      v.problem = problem;
      v.data = std::move(data);
      v.loaded = true;
      Review(app, v);
    };
  });
}

void DrawFilters(AppState& app, Router& go, CohortsView& v) {
  ImGui::AlignTextToFramePadding();
  ImGui::TextUnformatted("Exercise");
  ImGui::SameLine();
  std::vector<std::string> ids;
  for (const auto& r : v.reviews)
    for (const std::string& e : r.exercises)
      if (std::find(ids.begin(), ids.end(), e) == ids.end()) ids.push_back(e);
  ImGui::SetNextItemWidth(260);
  if (ImGui::BeginCombo("##exercise", v.exercise.empty() ? "every exercise" : v.exercise.c_str())) {
    if (ImGui::Selectable("every exercise", v.exercise.empty())) {
      v.exercise.clear();
      Review(app, v);
    }
    for (const std::string& e : ids)
      if (ImGui::Selectable(e.c_str(), e == v.exercise)) {
        v.exercise = e;
        Review(app, v);
      }
    ImGui::EndCombo();
  }
  ImGui::SameLine(0, 24);
  ImGui::TextUnformatted("Dates");
  ImGui::SameLine();
  ui::InputText("first day##cohorts", v.from, false, 110);
  ImGui::SameLine();
  ui::InputText("last day##cohorts", v.to, false, 110);
  ImGui::SameLine();
  if (ui::Button("Apply dates")) Load(app, *go.actor);
  ImGui::SameLine();
  ui::ColoredText(ui::kMuted, "YYYY-MM-DD, both days included; empty: no bound");
  if (!v.filter_problem.empty()) ui::ColoredText(ui::kRed, "%s", v.filter_problem.c_str());
}

}  // namespace

void OpenCohorts(AppState& app, Router& go) {
  Staff(app).cohorts = CohortsView{};
  go.Push({Screen::Cohorts});
  Load(app, *go.actor);
}

void DrawCohorts(AppState& app, Router& go) {
  const bool instructor = go.actor && go.actor->role == assess::Role::Instructor;
  if (!StaffHeader(app, go, instructor ? "Cohorts you teach" : "Cohorts")) return;
  CohortsView& v = Staff(app).cohorts;
  if (!StaffShowing(v.loaded, v.problem, "Reading the cohorts ...")) return;
  DrawFilters(app, go, v);
  ui::ColoredText(ui::kMuted,
                  "Flags: struggling = the last %d complete attempts failed; plateau = less than 2 points gained over the "
                  "last ten at one exercise, below its pass mark; critical = a critical error in the last 7 days.",
                  assess::kStrugglingFails);
  ImGui::Separator();
  ImGui::BeginChild("tables");
  for (const assess::CohortReview& c : v.reviews) DrawCohortTable(app, go, c);
  ImGui::EndChild();
  EndScreen();
}

}  // namespace app
