// Export: a cohort report (PDF or CSV) to a file, as `irsim report` writes it: the same store read
// (Store::ReadCohort, audited as an export) and the same writers (assess::WriteCohortPdf/Csv), so a
// CSV from here and one from the command line are the same bytes. The dialog chooses the cohort,
// the date range, the format and where to save; the work runs on a thread of its own with a
// progress bar and Cancel (the writers' ReportProgress), then the dialog says where the file is.
#include <imgui.h>

#include <chrono>
#include <filesystem>

#include "assess/report.h"
#include "ui/screens/screens.h"
#include "ui/screens/staff.h"
#include "ui/screens/widgets.h"

namespace app {

ExportJob::ExportJob(assess::Store& store, const assess::Actor& actor, std::string cohort, assess::DateRange range,
                     std::string format, std::string path)
    : path_(std::move(path)) {
  done_ = std::async(std::launch::async, [this, &store, actor, cohort = std::move(cohort), range, format = std::move(format)] {
    // the store's read is the first 30 %, the writing the rest
    auto d = store.ReadCohort(actor, cohort, range.from_ms, range.to_ms, format + " report to " + path_);
    if (!d) return d.error().message;
    attempts_ = d->attempts.size();
    fraction_ = 0.3;
    const assess::ReportProgress progress = [this](double f) {
      fraction_ = 0.3 + 0.7 * f;
      return !cancel_.load();
    };
    auto st = format == "csv" ? assess::WriteCohortCsv(*d, path_, progress) : assess::WriteCohortPdf(*d, path_, progress);
    return st ? std::string() : st.error().message;
  });
}

ExportJob::~ExportJob() {
  cancel_ = true;
  if (done_.valid()) done_.wait();
}

bool ExportJob::running() {
  if (finished_) return false;
  if (done_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return true;
  problem_ = done_.get();
  finished_ = true;
  return false;
}

const std::string& ExportJob::problem() {
  running();
  return problem_;
}

namespace {

std::string DefaultPath(const ExportForm& f) {
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::current_path(ec);
  const std::string stem = f.cohorts.empty() ? "report" : FileStem(f.cohorts[f.cohort].name);
  return (dir / (stem + "." + f.format)).string();
}

void Start(AppState& app, Router& go, ExportForm& f) {
  f.message.clear();
  auto range = assess::ParseDateRange(f.from, f.to, "first day", "last day");
  if (!range) {
    f.message = range.error().message;
    f.message_ok = false;
    return;
  }
  if (f.path.empty()) {
    f.message = "choose where to save the report (Save to)";
    f.message_ok = false;
    return;
  }
  // refused before the store is read: a refused export is not in the audit log as one
  if (auto st = assess::CheckReportDestination(f.path); !st) {
    f.message = st.error().message;
    f.message_ok = false;
    return;
  }
  f.job = std::make_unique<ExportJob>(*app.store, *go.actor, f.cohorts[f.cohort].name, *range, f.format, f.path);
}

void DrawRunning(ExportForm& f) {
  ImGui::Text("Writing the %s report of %s to %s ...", f.format == "pdf" ? "PDF" : "CSV", f.cohorts[f.cohort].name.c_str(),
              f.job->path().c_str());
  ImGui::ProgressBar(static_cast<float>(f.job->fraction()), ImVec2(520, 0));
  ImGui::SameLine();
  if (ui::Button("Cancel")) f.job->Cancel();
}

void Finish(ExportForm& f) {
  const std::string problem = f.job->problem();
  if (problem.empty()) {
    f.message = "Wrote " + f.job->path() + " (" + std::to_string(f.job->attempts()) + " attempts)";
    f.message_ok = true;
  } else {
    f.message = assess::IsCancelled(sim::Error{sim::ErrorCode::Io, problem}) ? "Cancelled: nothing was written to " + f.job->path()
                                                                           : problem;
    f.message_ok = false;
  }
  f.job.reset();
}

void DrawForm(AppState& app, Router& go, ExportForm& f) {
  ImGui::TextUnformatted("Cohort");
  for (size_t i = 0; i < f.cohorts.size(); ++i) {
    if (i % 6) ImGui::SameLine();
    const bool chosen = static_cast<int>(i) == f.cohort;
    if (chosen) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
    if (ui::Button(f.cohorts[i].name.c_str())) {
      f.cohort = static_cast<int>(i);
      if (!f.path_edited) f.path = DefaultPath(f);
    }
    if (chosen) ImGui::PopStyleColor();
  }
  ImGui::Spacing();
  ImGui::TextUnformatted("Format");
  for (const char* fmt : {"pdf", "csv"}) {
    ImGui::SameLine();
    const bool chosen = f.format == fmt;
    if (chosen) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
    if (ui::Button(std::string(fmt) == "pdf" ? "PDF" : "CSV")) {
      f.format = fmt;
      if (!f.path_edited) f.path = DefaultPath(f);
      else if (const size_t dot = f.path.rfind('.'); dot != std::string::npos && f.path.size() - dot == 4)
        f.path = f.path.substr(0, dot + 1) + fmt;  // a typed name keeps its folder and stem
    }
    if (chosen) ImGui::PopStyleColor();
  }
  ImGui::SameLine();
  ui::ColoredText(ui::kMuted, f.format == "pdf" ? "the dashboard with plots, four trainees a page"
                                                : "one row per attempt, every metric a column");
  ImGui::Spacing();
  ImGui::AlignTextToFramePadding();
  ImGui::TextUnformatted("Dates");
  ImGui::SameLine();
  ui::InputText("first day", f.from, false, 120);
  ImGui::SameLine();
  ui::InputText("last day", f.to, false, 120);
  ImGui::SameLine();
  ui::ColoredText(ui::kMuted, "YYYY-MM-DD, both days included; empty: every attempt");
  const std::string before = f.path;
  ui::InputText("Save to", f.path, false, 720);
  if (f.path != before) f.path_edited = true;
  ImGui::Spacing();
  if (ui::Button("Export", !f.cohorts.empty(), ImVec2(140, 30))) Start(app, go, f);
}

}  // namespace

void OpenExport(AppState& app, Router& go) {
  ExportForm& f = Staff(app).export_form;
  f = ExportForm{};
  go.Push({Screen::Export});
  if (auto st = app.store->MayReview(*go.actor); !st) {
    f.problem = st.error().message;
    return;
  }
  auto cohorts = app.store->ListCohorts(*go.actor);
  if (!cohorts) f.problem = cohorts.error().message;
  else if (cohorts->empty()) f.problem = "there is no cohort to report on yet";
  else f.cohorts = std::move(*cohorts);
  f.path = DefaultPath(f);
}

void DrawExport(AppState& app, Router& go) {
  ExportForm& f = Staff(app).export_form;
  if (f.job && !f.job->running()) Finish(f);
  if (f.job) {
    // no Back while the report is being written: the worker uses the store
    BeginScreen("export");
    ImGui::SetWindowFontScale(1.4f);
    ImGui::TextUnformatted("Export a cohort report");
    ImGui::SetWindowFontScale(1.0f);
    ImGui::Separator();
    DrawRunning(f);
    EndScreen();
    return;
  }
  if (!StaffHeader(app, go, "Export a cohort report")) return;
  if (!StaffShowing(true, f.problem, "")) return;
  DrawForm(app, go, f);
  if (!f.message.empty()) {
    ImGui::Spacing();
    ui::ColoredText(f.message_ok ? ui::kGreen : ui::kRed, "%s", f.message.c_str());
  }
  EndScreen();
}

}  // namespace app
