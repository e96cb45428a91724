#include "ui/screens/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace app::ui {

namespace {
constexpr float kLeft = 46, kRight = 12, kTop = 36, kBottom = 34;  // margins around the plotting area (px)
const ImU32 kFrame = IM_COL32(110, 115, 125, 255), kGrid = IM_COL32(70, 74, 82, 255), kLabel = IM_COL32(160, 163, 170, 255);

std::string Tick(double v, double step) {
  char b[32];
  std::snprintf(b, sizeof b, step >= 1 ? "%.0f" : step >= 0.1 ? "%.1f" : "%.2f", v);
  return b;
}
}  // namespace

double NiceStep(double range, int target) {
  if (!(range > 0)) return 1;
  const double raw = range / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

ImU32 SeriesColour(int i) {
  static const ImU32 k[] = {IM_COL32(90, 160, 240, 255), IM_COL32(240, 150, 60, 255), IM_COL32(120, 200, 120, 255),
                            IM_COL32(210, 110, 200, 255), IM_COL32(230, 210, 90, 255), IM_COL32(100, 210, 210, 255)};
  return k[i % 6];
}

Plot::Plot(const std::string& title, const std::string& x_label, const std::string& y_label, double x0, double x1,
           double y0, double y1, ImVec2 size)
    : dl_(ImGui::GetWindowDrawList()), x0_(x0), x1_(x1 > x0 ? x1 : x0 + 1), y0_(y0), y1_(y1 > y0 ? y1 : y0 + 1) {
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImGui::Dummy(size);
  min_ = ImVec2(p.x + kLeft, p.y + kTop);
  max_ = ImVec2(p.x + size.x - kRight, p.y + size.y - kBottom);
  legend_x_ = min_.x + ImGui::CalcTextSize(title.c_str()).x + 16;
  dl_->AddText(ImVec2(p.x + 4, p.y), ImGui::GetColorU32(ImGuiCol_Text), title.c_str());
  dl_->AddText(ImVec2(p.x + 4, p.y + 17), kLabel, y_label.c_str());
  // ticks and grid
  const double ys = NiceStep(y1_ - y0_), xs = NiceStep(x1_ - x0_, 8);
  for (double v = std::ceil(y0_ / ys) * ys; v <= y1_ + 1e-9; v += ys) {
    const ImVec2 a = At(x0_, v);
    dl_->AddLine(ImVec2(min_.x, a.y), ImVec2(max_.x, a.y), kGrid);
    const std::string t = Tick(v, ys);
    dl_->AddText(ImVec2(min_.x - 6 - ImGui::CalcTextSize(t.c_str()).x, a.y - 7), kLabel, t.c_str());
  }
  for (double v = std::ceil(x0_ / xs) * xs; v <= x1_ + 1e-9; v += xs) {
    const ImVec2 a = At(v, y0_);
    dl_->AddLine(ImVec2(a.x, max_.y), ImVec2(a.x, max_.y + 4), kFrame);
    const std::string t = Tick(v, xs);
    dl_->AddText(ImVec2(a.x - ImGui::CalcTextSize(t.c_str()).x / 2, max_.y + 4), kLabel, t.c_str());
  }
  dl_->AddRect(min_, max_, kFrame);
  const float lw = ImGui::CalcTextSize(x_label.c_str()).x;
  dl_->AddText(ImVec2((min_.x + max_.x - lw) / 2, max_.y + 18), kLabel, x_label.c_str());
}

ImVec2 Plot::At(double x, double y) const {
  const double fx = (x - x0_) / (x1_ - x0_), fy = (std::clamp(y, y0_, y1_) - y0_) / (y1_ - y0_);
  return ImVec2(static_cast<float>(min_.x + fx * (max_.x - min_.x)), static_cast<float>(max_.y - fy * (max_.y - min_.y)));
}

void Plot::Line(const std::vector<double>& xs, const std::vector<double>& ys, ImU32 colour, float thickness) const {
  dl_->PushClipRect(min_, max_, true);
  bool pen = false;
  ImVec2 last;
  for (size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
    if (!std::isfinite(ys[i]) || ys[i] < 0) {
      pen = false;
      continue;
    }
    const ImVec2 p = At(xs[i], ys[i]);
    if (pen) dl_->AddLine(last, p, colour, thickness);
    last = p;
    pen = true;
  }
  dl_->PopClipRect();
}

void Plot::Dots(const std::vector<double>& xs, const std::vector<double>& ys, ImU32 colour, float radius) const {
  for (size_t i = 0; i < xs.size() && i < ys.size(); ++i)
    if (std::isfinite(ys[i]) && ys[i] >= 0) dl_->AddCircleFilled(At(xs[i], ys[i]), radius, colour, 10);
}

void Plot::HLine(double y, ImU32 colour, const std::string& label, bool dashed) const {
  const ImVec2 a = At(x0_, y), b = At(x1_, y);
  if (!dashed) dl_->AddLine(a, b, colour, 1.2f);
  else
    for (float x = a.x; x < b.x; x += 9) dl_->AddLine(ImVec2(x, a.y), ImVec2(std::min(x + 5, b.x), a.y), colour, 1.2f);
  const float w = ImGui::CalcTextSize(label.c_str()).x;
  dl_->AddText(ImVec2(b.x - w - 3, a.y - 15), colour, label.c_str());
}

void Plot::Legend(const std::string& label, ImU32 colour) {
  const float y = min_.y - 30;
  dl_->AddLine(ImVec2(legend_x_, y + 8), ImVec2(legend_x_ + 16, y + 8), colour, 2.5f);
  dl_->AddText(ImVec2(legend_x_ + 20, y), kLabel, label.c_str());
  legend_x_ += 20 + ImGui::CalcTextSize(label.c_str()).x + 14;
}

}  // namespace app::ui
