// The cohort report as a PDF dashboard, drawn with cairo (assess/report.h).
// Page 1: the cohort at a glance (key figures, progress of each trainee through the stages with
// their proficiency status, the exercises where the cohort struggles most, the cohort's mean
// learning curve). Then four trainees a page: score against attempt number with the expert
// benchmark and the pass mark, and key metrics as multiples of the expert's value.
// A4 landscape, in points (1/72 in); the toy text API with DejaVu Sans (fonts-dejavu-core).
#include <cairo-pdf.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "assess/jigsaw_results.h"
#include "assess/report.h"

namespace assess {

namespace {

constexpr double kW = 842, kH = 595, kMargin = 28;

struct Rgb {
  double r, g, b;
};
constexpr Rgb kNavy{0.12, 0.23, 0.37}, kInk{0.13, 0.15, 0.18}, kMuted{0.42, 0.46, 0.52}, kRule{0.85, 0.87, 0.90},
    kPanel{0.965, 0.972, 0.98}, kGreen{0.18, 0.62, 0.36}, kAmber{0.91, 0.64, 0.23}, kRed{0.82, 0.29, 0.36},
    kGrey{0.78, 0.80, 0.83}, kBlue{0.16, 0.44, 0.75}, kPurple{0.55, 0.35, 0.70}, kWhite{1, 1, 1};
// one colour per stage (1..5, then repeating)
constexpr Rgb kStage[] = {{0.16, 0.44, 0.75}, {0.16, 0.62, 0.56}, {0.55, 0.35, 0.70}, {0.91, 0.50, 0.20},
                          {0.82, 0.29, 0.36}, {0.40, 0.40, 0.40}};

Rgb StageColor(int stage) { return kStage[std::clamp(stage - 1, 0, 5)]; }
Rgb StatusColor(const std::string& s) {
  if (s == "Proficient") return kGreen;
  if (s == "Plateau") return kRed;
  if (s == "Progressing") return kAmber;
  return kGrey;
}

class Painter {
 public:
  explicit Painter(cairo_t* cr) : cr_(cr) {}
  void Color(Rgb c, double a = 1) { cairo_set_source_rgba(cr_, c.r, c.g, c.b, a); }
  void Rect(double x, double y, double w, double h, Rgb c, double a = 1) {
    Color(c, a);
    cairo_rectangle(cr_, x, y, w, h);
    cairo_fill(cr_);
  }
  void Round(double x, double y, double w, double h, double r, Rgb c) {
    Color(c);
    cairo_new_sub_path(cr_);
    cairo_arc(cr_, x + w - r, y + r, r, -M_PI / 2, 0);
    cairo_arc(cr_, x + w - r, y + h - r, r, 0, M_PI / 2);
    cairo_arc(cr_, x + r, y + h - r, r, M_PI / 2, M_PI);
    cairo_arc(cr_, x + r, y + r, r, M_PI, 3 * M_PI / 2);
    cairo_close_path(cr_);
    cairo_fill(cr_);
  }
  void Line(double x0, double y0, double x1, double y1, Rgb c, double w = 1, double dash = 0) {
    Color(c);
    cairo_set_line_width(cr_, w);
    if (dash > 0) cairo_set_dash(cr_, &dash, 1, 0);
    cairo_move_to(cr_, x0, y0);
    cairo_line_to(cr_, x1, y1);
    cairo_stroke(cr_);
    cairo_set_dash(cr_, nullptr, 0, 0);
  }
  void Dot(double x, double y, double r, Rgb c) {
    Color(c);
    cairo_arc(cr_, x, y, r, 0, 2 * M_PI);
    cairo_fill(cr_);
  }
  // align: 0 left, 0.5 centre, 1 right; returns the width
  double Text(double x, double y, const std::string& s, double size, Rgb c, bool bold = false, double align = 0) {
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
    cairo_text_extents_t ext;
    cairo_text_extents(cr_, s.c_str(), &ext);
    Color(c);
    cairo_move_to(cr_, x - align * ext.x_advance, y);
    cairo_show_text(cr_, s.c_str());
    return ext.x_advance;
  }
  // text shortened with an ellipsis to fit `w`
  void Fit(double x, double y, std::string s, double size, Rgb c, double w, bool bold = false) {
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
    cairo_text_extents_t ext;
    cairo_text_extents(cr_, s.c_str(), &ext);
    while (ext.x_advance > w && s.size() > 2) {
      s.pop_back();
      while (!s.empty() && (static_cast<unsigned char>(s.back()) & 0xC0) == 0x80) s.pop_back();
      cairo_text_extents(cr_, (s + "…").c_str(), &ext);
      if (ext.x_advance <= w) s += "…";
    }
    Text(x, y, s, size, c, bold);
  }
  void Pill(double x, double y, const std::string& s, Rgb c, double size = 7.5) {
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr_, size);
    cairo_text_extents_t ext;
    cairo_text_extents(cr_, s.c_str(), &ext);
    Round(x, y - size - 1.5, ext.x_advance + 10, size + 5, (size + 5) / 2, c);
    Text(x + 5, y, s, size, kWhite, true);
  }
  cairo_t* cr() { return cr_; }

 private:
  cairo_t* cr_;
};

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

void Header(Painter& p, const CohortData& d, const std::string& title, int page, int pages) {
  p.Rect(0, 0, kW, 52, kNavy);
  p.Text(kMargin, 24, d.cohort, 18, kWhite, true);
  p.Text(kMargin, 40, title, 9.5, {0.80, 0.86, 0.93});
  std::string period = d.from_ms || d.to_ms
                           ? "Period " + (d.from_ms ? FormatDate(d.from_ms) : std::string("start")) + " to " +
                                 (d.to_ms ? FormatDate(d.to_ms - 1) : std::string("today"))
                           : std::string("All attempts");
  p.Text(kW - kMargin, 24, "IR Trainer · cohort report", 9.5, kWhite, true, 1);
  p.Text(kW - kMargin, 40, period, 9, {0.80, 0.86, 0.93}, false, 1);
  p.Text(kW - kMargin, kH - 14, "page " + std::to_string(page) + " of " + std::to_string(pages), 7.5, kMuted, false, 1);
  std::string inst = "Instructors: ";
  for (size_t i = 0; i < d.instructors.size(); ++i) inst += (i ? ", " : "") + d.instructors[i];
  if (d.instructors.empty()) inst += "none assigned";
  p.Text(kMargin, kH - 14, inst, 7.5, kMuted);
}

void Tile(Painter& p, double x, double y, double w, double h, const std::string& label, const std::string& value,
          const std::string& sub, Rgb accent) {
  p.Rect(x, y, w, h, kPanel);
  p.Rect(x, y, 3, h, accent);
  p.Text(x + 12, y + 16, label, 8, kMuted);
  p.Text(x + 12, y + 40, value, 20, kInk, true);
  p.Text(x + 12, y + h - 8, sub, 7.5, kMuted);
}

// axes for a plot area; returns nothing, draws ticks for y in [y0, y1]
void Axes(Painter& p, double x, double y, double w, double h, double y0, double y1, double ystep, int n, const char* yfmt) {
  for (double v = y0; v <= y1 + 1e-9; v += ystep) {
    const double py = y + h - (v - y0) / (y1 - y0) * h;
    p.Line(x, py, x + w, py, kRule, 0.5);
    p.Text(x - 4, py + 2.5, Fmt(yfmt, v), 6.5, kMuted, false, 1);
  }
  const int step = n <= 10 ? 1 : n <= 25 ? 5 : n <= 60 ? 10 : n <= 150 ? 25 : 50;
  for (int i = step; i <= n; i += step) {
    const double px = x + (i - 0.5) / std::max(n, 1) * w;
    p.Text(px, y + h + 9, std::to_string(i), 6.5, kMuted, false, 0.5);
  }
}

struct TraineeAttempts {
  std::vector<const CohortData::Attempt*> list;
};

// score against attempt number: dots by stage, the expert benchmark and the pass mark as lines
void ScorePlot(Painter& p, const CohortData& d, const TraineeAttempts& t, double x, double y, double w, double h) {
  const int n = static_cast<int>(t.list.size());
  Axes(p, x, y, w, h, 0, 100, 25, n, "%.0f");
  if (n == 0) {
    p.Text(x + w / 2, y + h / 2, "no attempts in this period", 8, kMuted, false, 0.5);
    return;
  }
  auto px = [&](int i) { return x + (i + 0.5) / n * w; };
  auto py = [&](double v) { return y + h - std::clamp(v, 0.0, 100.0) / 100 * h; };
  // benchmark and pass mark of the exercise each attempt was at (steps when the stage changes)
  for (int pass = 0; pass < 2; ++pass) {
    cairo_t* cr = p.cr();
    p.Color(pass ? kMuted : kGreen, pass ? 0.9 : 0.9);
    cairo_set_line_width(cr, pass ? 0.8 : 1.2);
    const double dash[] = {pass ? 1.5 : 4.0, 2.0};
    cairo_set_dash(cr, dash, 2, 0);
    for (int i = 0; i < n; ++i) {
      const ExerciseDesc& e = d.exercises[t.list[i]->exercise];
      const double v = pass ? e.pass_score : e.expert_score;
      if (i == 0) cairo_move_to(cr, x, py(v));
      else cairo_line_to(cr, px(i) - 0.5 * w / n, py(v));
      cairo_line_to(cr, px(i) + 0.5 * w / n, py(v));
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }
  // a running mean of 5 complete attempts, then the attempts
  {
    cairo_t* cr = p.cr();
    p.Color(kInk, 0.55);
    cairo_set_line_width(cr, 1.3);
    std::vector<double> window;
    bool started = false;
    for (int i = 0; i < n; ++i) {
      if (t.list[i]->status != AttemptStatus::Complete) continue;
      window.push_back(t.list[i]->score);
      if (window.size() > 5) window.erase(window.begin());
      double m = 0;
      for (double v : window) m += v / window.size();
      if (!started) cairo_move_to(cr, px(i), py(m));
      else cairo_line_to(cr, px(i), py(m));
      started = true;
    }
    cairo_stroke(cr);
  }
  const double r = std::clamp(w / n * 0.32, 1.2, 2.6);
  for (int i = 0; i < n; ++i) {
    const auto* a = t.list[i];
    const Rgb c = StageColor(d.exercises[a->exercise].stage);
    if (a->status == AttemptStatus::Complete) p.Dot(px(i), py(a->score), r, c);
    else {
      // aborted / incomplete: a hollow mark at the score so far
      p.Color(c);
      cairo_set_line_width(p.cr(), 0.8);
      cairo_arc(p.cr(), px(i), py(a->score), r, 0, 2 * M_PI);
      cairo_stroke(p.cr());
    }
  }
}

// key metrics as multiples of the expert's value of the same exercise; 1 = expert
void MetricPlot(Painter& p, const CohortData& d, const TraineeAttempts& t, double x, double y, double w, double h) {
  const int n = static_cast<int>(t.list.size());
  const char* names[] = {"fluoro_time_s", "contrast_mL"};  // the metrics engine's names (assess/metrics.h)
  const Rgb colors[] = {kBlue, kPurple};
  Axes(p, x, y, w, h, 0, 3, 1, n, "%.0f×");
  if (n == 0) return;
  p.Line(x, y + h - h / 3, x + w, y + h - h / 3, kGreen, 1.2, 4);
  for (int k = 0; k < 2; ++k) {
    const auto it = std::find(d.metric_names.begin(), d.metric_names.end(), names[k]);
    if (it == d.metric_names.end()) continue;
    const size_t m = it - d.metric_names.begin();
    cairo_t* cr = p.cr();
    p.Color(colors[k], 0.85);
    cairo_set_line_width(cr, 1.0);
    bool pen = false;
    for (int i = 0; i < n; ++i) {
      const auto* a = t.list[i];
      double expert = 0;
      for (const auto& em : d.exercises[a->exercise].expert_metrics)
        if (em.name == names[k]) expert = em.value;
      const double v = a->metrics[m];
      if (a->status != AttemptStatus::Complete || expert <= 0 || !std::isfinite(v)) {
        pen = false;
        continue;
      }
      const double X = x + (i + 0.5) / n * w, Y = y + h - std::clamp(v / expert, 0.0, 3.0) / 3 * h;
      if (pen) cairo_line_to(cr, X, Y);
      else cairo_move_to(cr, X, Y);
      pen = true;
    }
    cairo_stroke(cr);
  }
}

void StagePips(Painter& p, const CohortData& d, const std::string& track, const TraineeProgress& tp, double x, double y,
               double w) {
  std::map<int, std::string> stages;
  for (const auto& e : d.exercises)
    if (e.curriculum == track) stages[e.stage] = e.stage_name;
  if (stages.empty()) return;
  const double gap = 3, pw = (w - gap * (stages.size() - 1)) / stages.size();
  int i = 0;
  for (const auto& [stage, name] : stages) {
    const Rgb c = i < tp.stages_done ? kGreen : i == tp.stages_done ? (tp.status == "Plateau" ? kRed : kAmber) : kRule;
    p.Rect(x + i * (pw + gap), y, pw, 5, c);
    p.Fit(x + i * (pw + gap), y + 13, std::to_string(stage) + " " + name, 6.2, i <= tp.stages_done ? kInk : kMuted, pw);
    ++i;
  }
}

// the summary page's right column starts here (unit: pt)
constexpr double kSideX = 524, kSideY = 146;

// key figures: six tiles across the top
void KeyFigures(Painter& p, const CohortData& d, const CohortSummary& s) {
  // key figures
  const double ty = 66, th = 58, gap = 10, tw = (kW - 2 * kMargin - 5 * gap) / 6;
  const double pass_rate = s.complete ? 100.0 * s.passes / s.complete : 0;
  double median_attempts = 0;
  {
    std::vector<int> a;
    for (const auto& t : s.trainees) a.push_back(t.attempts);
    std::sort(a.begin(), a.end());
    if (!a.empty()) median_attempts = a[a.size() / 2];
  }
  double mean_recent = 0;
  for (const auto& t : s.trainees) mean_recent += s.trainees.empty() ? 0 : t.recent_mean / s.trainees.size();
  Tile(p, kMargin, ty, tw, th, "Trainees", std::to_string(d.trainees.size()),
       std::to_string(d.instructors.size()) + " instructor" + (d.instructors.size() == 1 ? "" : "s"), kNavy);
  Tile(p, kMargin + (tw + gap), ty, tw, th, "Attempts", std::to_string(s.attempts),
       std::to_string(s.aborted) + " aborted · " + std::to_string(s.incomplete) + " incomplete · " +
           std::to_string(s.uncounted) + " not counted", kBlue);
  Tile(p, kMargin + 2 * (tw + gap), ty, tw, th, "Pass rate", Fmt("%.0f%%", pass_rate), "of complete attempts", kAmber);
  Tile(p, kMargin + 3 * (tw + gap), ty, tw, th, "Proficient",
       std::to_string(s.proficient) + " / " + std::to_string(d.trainees.size()), "every stage passed", kGreen);
  Tile(p, kMargin + 4 * (tw + gap), ty, tw, th, "On a plateau", std::to_string(s.plateau), "need an instructor's review",
       kRed);
  Tile(p, kMargin + 5 * (tw + gap), ty, tw, th, "Recent mean score", Fmt("%.0f", mean_recent),
       Fmt("median %.0f attempts each", median_attempts), kPurple);
}

// the progress matrix, where the trainees are now, and the legend (left column)
void ProgressPanel(Painter& p, const CohortData& d, const CohortSummary& s) {
  // progress matrix (first trainees; the rest continue on the trainee pages)
  const double mx = kMargin, my = 146, mw = 470;
  p.Text(mx, my, "Progress through the curriculum", 11, kInk, true);
  std::map<std::string, std::map<int, std::string>> stages;
  for (const auto& e : d.exercises) stages[e.curriculum][e.stage] = e.stage_name;
  int max_stages = 1;
  for (const auto& [k, v] : stages) max_stages = std::max(max_stages, static_cast<int>(v.size()));
  const double name_w = 150, status_w = 72, cw = (mw - name_w - status_w) / max_stages;
  const int rows = static_cast<int>(std::min<size_t>(s.trainees.size(), 22));
  const double rh = std::min(16.0, (kH - 60 - (my + 24)) / std::max(rows, 1));
  // stage headings of the first trainee's track
  const std::string track = s.trainees.empty() ? "" : s.trainees[0].track;
  {
    int i = 0;
    for (const auto& [stage, name] : stages[track]) {
      p.Fit(mx + name_w + i * cw + 2, my + 16, std::to_string(stage) + " " + name, 6.5, kMuted, cw - 4);
      ++i;
    }
    p.Text(mx + name_w + max_stages * cw + 6, my + 16, "status", 6.5, kMuted);
  }
  for (int r = 0; r < rows; ++r) {
    const auto& t = s.trainees[r];
    const double y = my + 22 + r * rh;
    if (r % 2 == 0) p.Rect(mx, y, mw, rh, kPanel);
    p.Fit(mx + 4, y + rh * 0.68, t.name, 7.5, kInk, name_w - 8);
    const int n = static_cast<int>(stages[t.track].size());
    for (int i = 0; i < n; ++i) {
      const Rgb c = i < t.stages_done ? kGreen : i == t.stages_done ? (t.status == "Plateau" ? kRed : kAmber) : kRule;
      p.Round(mx + name_w + i * cw + 2, y + 3, cw - 4, rh - 6, 2, c);
    }
    p.Pill(mx + name_w + max_stages * cw + 6, y + rh * 0.72, t.status, StatusColor(t.status), 6.5);
  }
  if (static_cast<int>(s.trainees.size()) > rows)
    p.Text(mx, my + 22 + rows * rh + 10, "… and " + std::to_string(s.trainees.size() - rows) +
                                             " more: every trainee has a panel on the following pages",
           7, kMuted);
  // where the trainees are now: a column per stage of the first track, when the matrix leaves room
  const double top = my + 22 + rows * rh + 24, bottom = kH - 52;
  if (bottom - top > 110 && !stages[track].empty()) {
    p.Text(mx, top + 8, "Where the trainees are now", 11, kInk, true);
    p.Text(mx, top + 20, track + " track: trainees by the stage they are working on", 7, kMuted);
    std::vector<int> at(stages[track].size() + 1, 0);
    for (const auto& t : s.trainees)
      if (t.track == track) ++at[std::min<size_t>(t.stages_done, at.size() - 1)];
    const int most = std::max(1, *std::max_element(at.begin(), at.end()));
    const double bx = mx + 10, bw = (mw - 20) / at.size(), by = top + 32, bh = bottom - by - 22;
    int i = 0;
    for (auto it = stages[track].begin(); i < static_cast<int>(at.size()); ++i) {
      const double h = bh * at[i] / most;
      const bool done = i == static_cast<int>(at.size()) - 1;
      p.Rect(bx + i * bw + 8, by + bh - h, bw - 16, h, done ? kGreen : kBlue, 0.8);
      p.Text(bx + i * bw + bw / 2, by + bh - h - 3, std::to_string(at[i]), 8, kInk, true, 0.5);
      std::string label = done ? "proficient" : std::to_string(it->first) + " " + it->second;
      if (!done) ++it;
      p.Fit(bx + i * bw + 4, by + bh + 10, label, 6.5, kMuted, bw - 8);
    }
  }
  // legend
  {
    const double ly = kH - 34;
    double lx = mx;
    for (auto [label, c] : {std::pair{"stage passed", kGreen}, {"current stage", kAmber}, {"plateau", kRed}, {"locked", kRule}}) {
      p.Round(lx, ly - 6, 14, 7, 2, c);
      lx += 18 + p.Text(lx + 18, ly, label, 7, kMuted) + 12;
    }
  }
}

// the exercises where the cohort struggles (right column)
void StrugglePanel(Painter& p, const CohortData& d, const CohortSummary& s) {
  // where the cohort struggles
  const double sx = kSideX, sy = kSideY, sw = kW - kMargin - sx;
  p.Text(sx, sy, "Where the cohort struggles", 11, kInk, true);
  p.Text(sx, sy + 12, "pass rate of complete attempts, lowest first", 7, kMuted);
  const int shown = static_cast<int>(std::min<size_t>(s.struggles.size(), 5));
  for (int i = 0; i < shown; ++i) {
    const auto& st = s.struggles[i];
    const ExerciseDesc& e = d.exercises[st.exercise];
    const double y = sy + 24 + i * 30;
    p.Fit(sx, y + 8, e.title, 7.8, kInk, sw - 40, true);
    p.Rect(sx, y + 12, sw - 40, 7, kRule);
    const Rgb c = st.pass_rate < 0.4 ? kRed : st.pass_rate < 0.6 ? kAmber : kGreen;
    p.Rect(sx, y + 12, (sw - 40) * st.pass_rate, 7, c);
    p.Text(sx + sw, y + 19, Fmt("%.0f%%", 100 * st.pass_rate), 8, kInk, true, 1);
    std::string sub = e.curriculum + " stage " + std::to_string(e.stage) + " · " + std::to_string(st.attempts) + " attempts";
    if (st.attempts_to_advance > 0) sub += Fmt(" · %.1f to advance", st.attempts_to_advance);
    if (st.stuck) sub += " · " + std::to_string(st.stuck) + " stuck";
    p.Text(sx, y + 28, sub, 6.5, kMuted);
  }
}

// the cohort's mean learning curve against the expert (right column, below the struggles)
void CohortCurve(Painter& p, const CohortData& d) {
  const double sx = kSideX, sy = kSideY, sw = kW - kMargin - sx;
  // the cohort's mean learning curve: mean score by attempt number at each trainee's exercise
  const double cy = sy + 24 + 5 * 30 + 18, ch = kH - 48 - cy - 22, cx = sx + 22, cwid = sw - 22;
  p.Text(sx, cy, "Cohort learning curve", 11, kInk, true);
  p.Text(sx, cy + 12, "mean score at the k-th attempt of an exercise", 7, kMuted);
  const std::vector<CurvePoint> curve = CohortLearningCurve(d, 30);
  const double py0 = cy + 20;
  Axes(p, cx, py0, cwid, ch, 0, 100, 25, 30, "%.0f");
  cairo_t* cr = p.cr();
  for (int pass = 0; pass < 2; ++pass) {
    p.Color(pass ? kGreen : kNavy);
    cairo_set_line_width(cr, pass ? 1.2 : 1.8);
    if (pass) {
      const double dash[] = {4, 2};
      cairo_set_dash(cr, dash, 2, 0);
    }
    bool pen = false;
    for (const CurvePoint& c : curve) {
      const double v = pass ? c.expert : c.mean;
      const double X = cx + (c.k - 0.5) / 30 * cwid, Y = py0 + ch - v / 100 * ch;
      if (pen) cairo_line_to(cr, X, Y);
      else cairo_move_to(cr, X, Y);
      pen = true;
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }
  p.Line(cx + cwid - 120, py0 + ch - 8, cx + cwid - 106, py0 + ch - 8, kNavy, 1.8);
  p.Text(cx + cwid - 102, py0 + ch - 5.5, "cohort mean", 6.5, kMuted);
  p.Line(cx + cwid - 50, py0 + ch - 8, cx + cwid - 36, py0 + ch - 8, kGreen, 1.2, 3);
  p.Text(cx + cwid - 32, py0 + ch - 5.5, "expert", 6.5, kMuted);
}

void SummaryPage(Painter& p, const CohortData& d, const CohortSummary& s, int pages) {
  Header(p, d, "Cohort summary: progress, proficiency and where the cohort struggles", 1, pages);
  KeyFigures(p, d, s);
  ProgressPanel(p, d, s);
  StrugglePanel(p, d, s);
  CohortCurve(p, d);
}

// how the trainee's attempts were driven: "driven by keyboard 12, gamepad 3; script 2 (not counted)"
std::string DriverLine(const TraineeProgress& tp) {
  std::string counted, not_counted;
  for (const auto& [name, n] : tp.drivers) {
    AttemptDriver d = AttemptDriver::Unrecorded;
    (void)ParseAttemptDriver(name, &d);
    std::string& to = DriverCounts(d) ? counted : not_counted;
    to += (to.empty() ? "" : ", ") + name + " " + std::to_string(n);
  }
  std::string line = "driven by " + (counted.empty() ? std::string("-") : counted);
  if (!not_counted.empty()) line += "; " + not_counted + " (not counted)";
  if (tp.uncounted > 0) line += " · " + std::to_string(tp.uncounted) + " not counted in all (scripted or practice)";
  return line;
}

void TraineePanel(Painter& p, const CohortData& d, const TraineeProgress& tp, const TraineeAttempts& t,
                  const std::string& jigsaw, double x, double y, double w, double h) {
  p.Rect(x, y, w, h, kPanel);
  p.Fit(x + 10, y + 17, tp.name, 10.5, kInk, w - 120, true);
  p.Pill(x + w - 10 - 70, y + 17, tp.status, StatusColor(tp.status), 7);
  std::string line = tp.track + " · stage " + std::to_string(std::min(tp.stages_done + 1, std::max(tp.stages_total, 1))) +
                     " of " + std::to_string(tp.stages_total) + " · " + std::to_string(tp.attempts) + " attempts, " +
                     std::to_string(tp.passes) + " passed · recent mean " + Fmt("%.0f", tp.recent_mean);
  if (tp.status == "Proficient") line = tp.track + " · all " + std::to_string(tp.stages_total) + " stages passed · " +
                                        std::to_string(tp.attempts) + " attempts · recent mean " + Fmt("%.0f", tp.recent_mean);
  p.Fit(x + 10, y + 30, line, 7.2, kMuted, w - 20);
  std::string now;
  if (!tp.current.empty())
    for (const auto& e : d.exercises)
      if (e.exercise_id == tp.current) {
        now = "now on: " + e.title;
        break;
      }
  if (!now.empty()) p.Fit(x + 10, y + 41, now, 7.2, tp.status == "Plateau" ? kRed : kInk, jigsaw.empty() ? w - 20 : (w - 20) * 0.55);
  if (!jigsaw.empty())
    p.Fit(now.empty() ? x + 10 : x + 10 + (w - 20) * 0.57, y + 41, jigsaw, 7.2, kMuted, now.empty() ? w - 20 : (w - 20) * 0.43);
  StagePips(p, d, tp.track, tp, x + 10, y + 48, w - 20);
  p.Fit(x + 10, y + 74, DriverLine(tp), 6.5, kMuted, w - 20);
  const double plot_x = x + 30, plot_w = w - 42;
  const double sy = y + 84, sh = (h - 84 - 46) * 0.62, my = sy + sh + 24, mh = (h - 84 - 46) * 0.38;
  p.Text(plot_x + plot_w, sy - 3, "score against attempt number", 6.5, kMuted, false, 1);
  ScorePlot(p, d, t, plot_x, sy + 2, plot_w, sh - 2);
  p.Text(plot_x + plot_w, my - 3, "fluoro time and contrast as multiples of the expert's", 6.5, kMuted, false, 1);
  MetricPlot(p, d, t, plot_x, my + 2, plot_w, mh - 2);
  // legend
  const double ly = y + h - 8;
  double lx = x + 10;
  p.Line(lx, ly - 3, lx + 12, ly - 3, kGreen, 1.2, 3);
  lx += 15 + p.Text(lx + 15, ly, "expert", 6.3, kMuted) + 8;
  p.Line(lx, ly - 3, lx + 12, ly - 3, kMuted, 0.8, 1.5);
  lx += 15 + p.Text(lx + 15, ly, "pass mark", 6.3, kMuted) + 8;
  p.Line(lx, ly - 3, lx + 12, ly - 3, kInk, 1.3);
  lx += 15 + p.Text(lx + 15, ly, "mean of 5", 6.3, kMuted) + 8;
  p.Line(lx, ly - 3, lx + 12, ly - 3, kBlue, 1);
  lx += 15 + p.Text(lx + 15, ly, "fluoro", 6.3, kMuted) + 8;
  p.Line(lx, ly - 3, lx + 12, ly - 3, kPurple, 1);
  lx += 15 + p.Text(lx + 15, ly, "contrast", 6.3, kMuted) + 8;
  p.Text(x + w - 10, ly, "attempt number →  dot colour = stage", 6.3, kMuted, false, 1);
}

}  // namespace

Error CancelledError(const std::string& path);  // report.cpp

Status WriteCohortPdf(const CohortData& d, const std::string& path, const ReportProgress& progress) {
  const CohortSummary s = Summarize(d);
  std::vector<TraineeAttempts> per(d.trainees.size());
  for (const auto& a : d.attempts) per[a.trainee].list.push_back(&a);

  if (auto st = CheckReportDestination(path); !st) return st;
  const std::string tmp = path + ".part";
  cairo_surface_t* surface = cairo_pdf_surface_create(tmp.c_str(), kW, kH);
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_surface_status(surface));
    cairo_surface_destroy(surface);
    return sim::MakeError(sim::ErrorCode::Io, "cannot write " + path + ": " + why);
  }
  cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_TITLE, ("Cohort report: " + d.cohort).c_str());
  cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_CREATOR, "IR Trainer");
  cairo_t* cr = cairo_create(surface);
  Painter p(cr);
  const int per_page = 4;
  const int pages = 1 + static_cast<int>((d.trainees.size() + per_page - 1) / per_page);
  // a cancelled report: the surface is finished and its temporary file removed
  auto cancelled = [&](int done) {
    if (!progress || progress(static_cast<double>(done) / (pages + 1))) return false;
    cairo_destroy(cr);
    cairo_surface_destroy(surface);
    std::remove(tmp.c_str());
    return true;
  };
  if (cancelled(0)) return CancelledError(path);
  SummaryPage(p, d, s, pages);
  cairo_show_page(cr);
  for (size_t i = 0; i < d.trainees.size(); i += per_page) {
    const int page = 2 + static_cast<int>(i / per_page);
    if (cancelled(page - 1)) return CancelledError(path);
    Header(p, d, "Trainees " + std::to_string(i + 1) + " to " + std::to_string(std::min(i + per_page, d.trainees.size())) +
                     " of " + std::to_string(d.trainees.size()) + ": learning curves against the expert benchmark",
           page, pages);
    const double gx = 12, gy = 12, pw = (kW - 2 * kMargin - gx) / 2, ph = (kH - 52 - 14 - 26 - gy) / 2;
    for (size_t k = 0; k < per_page && i + k < d.trainees.size(); ++k) {
      const double x = kMargin + (k % 2) * (pw + gx), y = 52 + 14 + (k / 2) * (ph + gy);
      TraineePanel(p, d, s.trainees[i + k], per[i + k], i + k < d.jigsaw.size() ? JigsawLine(d.jigsaw[i + k]) : "", x, y, pw,
                   ph);
    }
    cairo_show_page(cr);
  }
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  const cairo_status_t st = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (st != CAIRO_STATUS_SUCCESS) {
    std::remove(tmp.c_str());
    return sim::MakeError(sim::ErrorCode::Io, "cannot write " + path + ": " + cairo_status_to_string(st));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    return sim::MakeError(sim::ErrorCode::Io, "cannot write " + path + ": rename failed");
  if (progress) progress(1.0);
  return sim::Ok{};
}

}  // namespace assess
