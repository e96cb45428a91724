// Plots for the staff screens, drawn with ImGui's draw lists (ImGui 1.86 has no plot widget with
// axes): a frame with ticks, the axis labels with their units, lines, dots, reference lines and a
// legend. Every plot names both axes, so a picture of it can be read without the screen.
#pragma once

#include <imgui.h>

#include <string>
#include <vector>

namespace app::ui {

class Plot {
 public:
  /// Takes `size` at the cursor: `title` above, the y axis `y_label` (with its unit) at the top
  /// left, the x axis `x_label` under the ticks; data coordinates [x0, x1] x [y0, y1].
  Plot(const std::string& title, const std::string& x_label, const std::string& y_label, double x0, double x1, double y0,
       double y1, ImVec2 size);
  ImVec2 At(double x, double y) const;
  /// A polyline; a NaN or negative y breaks it (not measured).
  void Line(const std::vector<double>& xs, const std::vector<double>& ys, ImU32 colour, float thickness = 1.5f) const;
  void Dots(const std::vector<double>& xs, const std::vector<double>& ys, ImU32 colour, float radius = 2.5f) const;
  /// A horizontal reference line (pass mark, expert benchmark), dashed when asked, labelled at its right end.
  void HLine(double y, ImU32 colour, const std::string& label, bool dashed) const;
  /// One legend entry, laid out left to right under the title.
  void Legend(const std::string& label, ImU32 colour);

 private:
  ImDrawList* dl_;
  ImVec2 min_, max_;  // the plotting area in screen pixels
  double x0_, x1_, y0_, y1_;
  float legend_x_;
};

/// A round step for axis ticks: about `target` ticks over `range`.
double NiceStep(double range, int target = 5);

inline ImU32 Rgb(int r, int g, int b, int a = 255) { return IM_COL32(r, g, b, a); }
/// The colour of series `i` (cohorts on the dashboard, ...).
ImU32 SeriesColour(int i);

}  // namespace app::ui
