// The plots: phi, eta, |e|, theta_r and the commands against time, one panel each.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

#include "panservo/render/style.hpp"
#include "renderer_impl.hpp"

namespace panservo::render {

using namespace style;

namespace {

// A short plot series.
struct Series {
  const char* name;
  Color color;
  double (*get)(const Sample&);
  double limit = std::numeric_limits<double>::quiet_NaN();  // |value| the robot can follow
};

// What one panel draws, besides its series.
struct PanelSpec {
  const char* unit;
  bool time_labels = false;        // the bottom panel's time axis labels
  bool commands = false;           // a command panel: saturation shading and the robot's limits
  bool limits_note = false;        // its series' limits by value, at the right of its title row
  bool saturation_legend = false;  // "saturated" in its legend (the first command panel)
  bool log_axis = false;           // eta
  bool lanes_legend = false;       // a comparison's legend (the lanes) in its title row
};

// One panel's frame of mind: its rectangle, time window, scale and what it draws.
struct PanelCtx {
  Renderer::Impl& im;
  const Rect& r;
  const Snapshot& s;
  double t0, t1;
  const std::vector<Series>& series;
  const PanelSpec& p;
  const PlotOptions& o;
  const std::vector<PlotRun>& runs;
  bool compare;
  Rect plot;
  double lo = 0, hi = 1;
  double clipped_max = std::numeric_limits<double>::quiet_NaN();  // the largest |value| cut off

  // A log axis plots log10 of the values (positive ones; others are gaps).
  double value(const Series& se, const Sample& q) const {
    const double v = se.get(q);
    if (!p.log_axis) return v;
    return v > 0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN();
  }
  double X(double t) const { return plot.x + (t - t0) / (t1 - t0) * plot.w; }
  double Y(double v) const { return plot.y + plot.h - (v - lo) / (hi - lo) * plot.h; }
  bool in_window(const Sample& q) const {
    return q.t >= t0 && q.t <= t1 && q.out.status == Status::ok;
  }
};

// The value range: the data's over [t0, t1] (predictions included), with the robot's limits
// when within reach. A command panel's scale is robust: when a few samples (a spike) reach far
// beyond the rest (the central 98 % of the samples and the limits), they are cut off at the
// frame and marked, so that a limit stays readable beside a spike of 100 times its size.
void value_range(PanelCtx& c) {
  std::vector<double> v;
  for (const PlotRun& run : c.runs)
    for (const std::vector<Sample>* tr : {run.trace, run.predicted})
      if (tr)
        for (const Sample& q : *tr)
          if (c.in_window(q))
            for (const Series& se : c.series)
              if (const double x = c.value(se, q); std::isfinite(x)) v.push_back(x);
  double lo = 0, hi = 1;
  if (!v.empty()) {
    const auto [mn, mx] = std::minmax_element(v.begin(), v.end());
    lo = *mn;
    hi = *mx;
  }
  // A limit within reach of the data is drawn in the range (when far off, the note says it).
  double limit = 0;
  const double reach = 1.5 * std::max(std::abs(lo), std::abs(hi));
  for (const Series& se : c.series)
    if (std::isfinite(se.limit) && se.limit <= reach) limit = std::max(limit, se.limit);
  if (c.p.commands && v.size() >= 50) {
    std::sort(v.begin(), v.end());
    const double qlo = v[v.size() / 100], qhi = v[v.size() - 1 - v.size() / 100];
    const double core_lo = std::min(qlo, -limit), core_hi = std::max(qhi, limit);
    const double span = std::max(core_hi - core_lo, 1e-9);
    if (hi - lo > 4 * span) {  // a spike: the scale of the rest, the spike cut off
      c.clipped_max = std::max(std::abs(lo), std::abs(hi));
      lo = std::max(lo, core_lo - 0.25 * span);
      hi = std::min(hi, core_hi + 0.25 * span);
    }
  }
  lo = std::min(lo, -limit);
  hi = std::max(hi, limit);
  if (hi - lo < 1e-9) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double pad = (hi - lo) * 0.08;
  c.lo = lo - pad;
  c.hi = hi + pad;
}

// The grid, the value ticks at the left and the time ticks (their labels on the bottom panel).
void draw_grid(PanelCtx& c) {
  Canvas& canvas = c.im.canvas;
  const Rect& plot = c.plot;
  double ys = 0, ts = 0;
  std::vector<double> yt = nice_ticks(c.lo, c.hi, std::max(2, static_cast<int>(plot.h / 28)), &ys);
  if (c.p.log_axis) {  // whole decades
    yt.clear();
    const double step = std::max(1.0, std::ceil((c.hi - c.lo) / std::max(2.0, plot.h / 28)));
    for (double d = std::ceil(c.lo / step) * step; d <= c.hi; d += step) yt.push_back(d);
  }
  const double lh = canvas.line_height(FontSize::small);
  double last = -1e9;  // the last label's y: labels closer than a line are left out
  for (auto it = yt.rbegin(); it != yt.rend(); ++it) {
    const double v = *it, py = c.Y(v);
    canvas.line({plot.x, py}, {plot.x + plot.w, py}, 1, kGrid);
    canvas.line({plot.x - 5, py}, {plot.x, py}, 1, kText);
    if (py - last < lh) continue;
    std::string label =
        c.p.log_axis ? format("1e%d", static_cast<int>(std::lround(v))) : tick_label(v, ys);
    // A label wider than the margin would be cut (".0004646"): fewer digits instead.
    if (canvas.text_width(label, FontSize::small) > 50) label = format("%.3g", v);
    const Rect box =
        canvas.text_box({plot.x - 7, py}, label, FontSize::small, Align::right, VAlign::middle);
    if (box.y < c.r.y || box.y + box.h > c.r.y + c.r.h) continue;  // in its panel
    canvas.text({plot.x - 7, py}, label, FontSize::small, kText, Align::right, VAlign::middle);
    last = py;
  }
  for (double t : nice_ticks(c.t0, c.t1, std::max(2, static_cast<int>(plot.w / 70)), &ts)) {
    const double px = c.X(t);
    canvas.line({px, plot.y}, {px, plot.y + plot.h}, 1, kGrid);
    canvas.line({px, plot.y + plot.h}, {px, plot.y + plot.h + 4}, 1, kText);
    if (c.p.time_labels)
      canvas.text({px, plot.y + plot.h + 6}, tick_label(t, ts), FontSize::small, kText,
                  Align::centre, VAlign::top);
  }
  if (c.lo < 0 && c.hi > 0) canvas.line({plot.x, c.Y(0)}, {plot.x + plot.w, c.Y(0)}, 1, kMuted);
}

constexpr Color kSaturated{1.0f, 0.55f, 0.0f, 1};
constexpr Color kEtaRose{0.55f, 0.10f, 0.75f, 1};

// Under the data: where a command hit a limit, where eta rose, the robot's limits (dashed in
// the series' colour).
void draw_underlay(PanelCtx& c) {
  Canvas& canvas = c.im.canvas;
  const Rect& plot = c.plot;
  if (c.p.commands && !c.compare)  // where a command hit a limit of the robot
    for (const auto& [a, b] : c.o.saturated) {
      if (b < c.t0 || a > c.t1) continue;
      const double xa = c.X(std::max(a, c.t0)), xb = std::max(c.X(std::min(b, c.t1)), xa + 2);
      canvas.fill_rect({xa, plot.y, xb - xa, plot.h}, kSaturated.with_alpha(0.22f));
    }
  if (c.p.commands && c.compare)  // each lane's saturated intervals, a strip in its colour
    for (std::size_t k = 0; k < c.runs.size(); ++k)
      for (const auto& [a, b] : c.runs[k].saturated) {
        if (b < c.t0 || a > c.t1) continue;
        const double xa = c.X(std::max(a, c.t0)), xb = std::max(c.X(std::min(b, c.t1)), xa + 2);
        canvas.fill_rect({xa, plot.y + plot.h - 4.0 * (k + 1), xb - xa, 3}, c.runs[k].color);
      }
  if (c.p.log_axis)  // the eta plot: where eta rose, a purple tick along the top edge
    for (double t : c.o.eta_rises)
      if (t >= c.t0 && t <= c.t1)
        canvas.line({c.X(t), plot.y}, {c.X(t), plot.y + 7}, 2.0f, kEtaRose);
  for (const Series& se : c.series)
    if (std::isfinite(se.limit))
      for (const double v : {-se.limit, se.limit})
        if (v > c.lo && v < c.hi) {
          canvas.keep_off({plot.x, c.Y(v) - 1, plot.w, 2}, "limit line");
          canvas.dashed_polyline({{plot.x, c.Y(v)}, {plot.x + plot.w, c.Y(v)}}, 1.2f,
                                 (c.compare ? kMuted : se.color).with_alpha(0.75f), 9, 5);
        }
}

// One series of one run; values cut off by the robust scale get a mark at the frame's edge.
void draw_series(PanelCtx& c, const std::vector<Sample>& v, const Series& se, const Color& col,
                 bool dashed) {
  Canvas& canvas = c.im.canvas;
  std::vector<Vec2> pts;
  auto flush = [&] {
    if (dashed)
      canvas.dashed_polyline(pts, 1.6f, col, 6, 4);
    else
      canvas.polyline(pts, 1.8f, col);
    pts.clear();
  };
  double last_mark = -1e9;
  for (const Sample& q : v) {
    const double x = c.value(se, q);
    if (q.out.status != Status::ok || !std::isfinite(x)) {
      flush();
      continue;
    }
    if (q.t < c.t0 - 1e-9 || q.t > c.t1 + 1e-9) continue;
    const Vec2 pt(c.X(q.t), c.Y(x));
    if ((x > c.hi || x < c.lo) && !dashed && pt.x() - last_mark >= 6) {
      // Cut off: a triangle at the edge pointing out.
      const double edge = x > c.hi ? c.plot.y : c.plot.y + c.plot.h, d = x > c.hi ? 7 : -7;
      canvas.fill_triangle({pt.x(), edge}, {pt.x() - 4, edge + d}, {pt.x() + 4, edge + d}, col);
      last_mark = pt.x();
    }
    // Points closer than a pixel to the last one kept add triangles but nothing visible.
    if (!pts.empty() && std::abs(pt.x() - pts.back().x()) < 1 &&
        std::abs(pt.y() - pts.back().y()) < 1)
      continue;
    pts.push_back(pt);
  }
  flush();
}

// The cursor: a line, the values at it (top right inside the plot) and its time on the axis.
void draw_cursor(PanelCtx& c, double cursor_t) {
  Canvas& canvas = c.im.canvas;
  const Rect& plot = c.plot;
  const Color kCursor{0.05f, 0.05f, 0.05f, 1};
  const Sample* cursor =
      std::isfinite(cursor_t) ? plot_sample_at(*c.runs[0].trace, c.t0, c.t1, cursor_t) : nullptr;
  if (!cursor) return;
  canvas.line({c.X(cursor->t), plot.y}, {c.X(cursor->t), plot.y + plot.h}, 2, kCursor);
  const double lh = canvas.line_height(FontSize::small);
  std::string text;
  for (const Series& se : c.series) {
    if (!c.compare) {
      text += (text.empty() ? "" : "   ") + std::string(se.name) + " " +
              format("%.4g", se.get(*cursor));
      continue;
    }
    for (std::size_t k = 0; k < c.runs.size(); ++k)  // each lane's, by number
      if (const Sample* q = plot_sample_at(*c.runs[k].trace, c.t0, c.t1, cursor->t))
        text += (text.empty() ? "" : "   ") + format("%zu: %.4g", k + 1, se.get(*q));
  }
  const double tw = canvas.text_width(text, FontSize::small);
  canvas.fill_rect({plot.x + plot.w - tw - 8, plot.y + 2, tw + 6, lh + 2}, Color{1, 1, 1, 0.85f});
  canvas.text({plot.x + plot.w - 5, plot.y + 3}, text, FontSize::small, kText, Align::right,
              VAlign::top);
  if (c.p.time_labels) {  // and its time on the time axis, over the tick labels
    const std::string tt = format("%.3f s", cursor->t);
    const double w = canvas.text_width(tt, FontSize::small) + 6;
    const double cx = std::clamp(c.X(cursor->t), plot.x + w / 2, plot.x + plot.w - w / 2);
    canvas.fill_rect({cx - w / 2, plot.y + plot.h + 5, w, lh + 2}, kCursor);
    canvas.text({cx, plot.y + plot.h + 6}, tt, FontSize::small, Color{1, 1, 1, 1}, Align::centre,
                VAlign::top);
  }
}

// The note at the right of the title row: the panel's limits by value (the lines are drawn
// only where they are in range) and the largest value a robust scale cut off.
std::string panel_note(const PanelCtx& c) {
  std::string text;
  const auto add = [&](const std::string& what) { text += (text.empty() ? "" : "   ") + what; };
  const CommandLimits& lim = c.s.limits;
  if (c.p.limits_note)
    for (const Series& se : c.series) {
      const std::string_view name = se.name;
      if (name.rfind("v1", 0) == 0 && std::isfinite(lim.v1)) add(format("|v1| ≤ %.3g", lim.v1));
      if (name.rfind("v3", 0) == 0 && std::isfinite(lim.v3)) add(format("|v3| ≤ %.3g", lim.v3));
      if (name.rfind("u2", 0) == 0 && std::isfinite(lim.u2_rate))
        add(format("|du2/dt| ≤ %.3g", lim.u2_rate));
    }
  if (std::isfinite(c.clipped_max)) add(format("cut off: %.3g", c.clipped_max));
  return text;
}

// The title row above the plot: the unit, the legend after it (items that do not fit are left
// out, the series' own first) and the note at its right.
void draw_title_row(PanelCtx& c) {
  Canvas& canvas = c.im.canvas;
  const Rect& plot = c.plot;
  const double lh = canvas.line_height(FontSize::small);
  canvas.text({plot.x, c.r.y + 2}, c.p.unit, FontSize::small, kMuted, Align::left, VAlign::top);
  double right = plot.x + plot.w;
  if (const std::string note = panel_note(c); !note.empty()) {
    const double w = canvas.text_width(note, FontSize::small);
    canvas.text({right, c.r.y + 2}, note, FontSize::small, kMuted, Align::right, VAlign::top);
    right -= w + 16;
  }
  if (!c.o.legend) return;
  std::vector<std::pair<std::string, Color>> items;
  if (!c.compare)  // (a series named as the panel's unit needs no legend)
    for (const Series& se : c.series)
      if (std::string_view(se.name) != c.p.unit) items.emplace_back(se.name, se.color);
  if (c.p.lanes_legend)
    for (std::size_t k = 0; k < c.runs.size(); ++k)
      items.emplace_back(format("%zu: ", k + 1) + c.runs[k].label, c.runs[k].color);
  const bool predicted = std::any_of(c.runs.begin(), c.runs.end(), [](const PlotRun& run) {
    return run.predicted && !run.predicted->empty();
  });
  if (predicted && (!c.compare || c.p.lanes_legend))
    items.emplace_back("- - predicted", Color{0.4f, 0.4f, 0.45f, 1});
  if (c.p.saturation_legend && !c.compare && !c.o.saturated.empty())
    items.emplace_back("saturated", kSaturated);
  if (c.p.log_axis && !c.o.eta_rises.empty())
    items.emplace_back(c.compare ? "η rose (1)" : "η rose", kEtaRose);
  double x = plot.x + canvas.text_width(c.p.unit, FontSize::small) + 16;
  const double ly = c.r.y + 2 + lh / 2;
  for (const auto& [name, col] : items) {
    const double w = canvas.text_width(name, FontSize::small);
    if (x + 18 + w > right) break;
    canvas.line({x, ly}, {x + 14, ly}, 2.5f, col);
    canvas.text({x + 18, c.r.y + 2}, name, FontSize::small, kText, Align::left, VAlign::top);
    x += w + 30;
  }
}

void plot_panel(Renderer::Impl& im, const Rect& r, const Snapshot& s, double t0, double t1,
                const std::vector<Series>& series, const PanelSpec& p, const PlotOptions& o,
                const std::vector<PlotRun>& runs, double cursor_t) {
  Canvas& canvas = im.canvas;
  PanelCtx c{im, r, s, t0, t1, series, p, o, runs, !o.runs.empty(), {}};
  value_range(c);
  double ax0 = 0, aw = 0;
  plot_time_axis(r, &ax0, &aw);
  c.plot = {ax0, r.y + 16, aw, r.h - (p.time_labels ? 50 : 22)};
  if (c.plot.w < 20 || c.plot.h < 20) return;
  canvas.fill_rect(c.plot, Color{1, 1, 1, 1});
  canvas.keep_off(c.plot, "plot frame", true);
  draw_grid(c);
  canvas.clip(c.plot);
  draw_underlay(c);
  // Lane 1 last, on top.
  for (std::size_t k = runs.size(); k-- > 0;)
    for (const Series& se : series) {
      const Color& col = c.compare ? runs[k].color : se.color;
      if (runs[k].predicted) draw_series(c, *runs[k].predicted, se, col, true);
      draw_series(c, *runs[k].trace, se, col, false);
    }
  if (s.current.t >= t0 && s.current.t <= t1)
    canvas.line({c.X(s.current.t), c.plot.y}, {c.X(s.current.t), c.plot.y + c.plot.h}, 1,
                Color{0.3f, 0.3f, 0.3f, 0.6f});
  canvas.clip_none();
  draw_cursor(c, cursor_t);
  canvas.stroke_rect(c.plot, 1, kBorder);
  if (p.time_labels)
    canvas.text({c.plot.x + c.plot.w, c.plot.y + c.plot.h + 20}, "t [s]", FontSize::small, kMuted,
                Align::right, VAlign::top);
  draw_title_row(c);
}

}  // namespace

void plot_time_axis(const Rect& r, double* x0, double* w) {
  *x0 = r.x + 58;
  *w = r.w - 70;
}

const Sample* plot_sample_at(const Snapshot& s, double t0, double t1, double t) {
  return plot_sample_at(s.trace, t0, t1, t);
}

const Sample* plot_sample_at(const std::vector<Sample>& trace, double t0, double t1, double t) {
  const Sample* best = nullptr;
  for (const Sample& q : trace) {
    if (q.t < t0 || q.t > t1 || q.out.status != Status::ok) continue;
    if (!best || std::abs(q.t - t) < std::abs(best->t - t)) best = &q;
  }
  return best;
}

namespace {

void draw_plots_view(Renderer::Impl& im, const Rect& r, const Snapshot& s, const PlotOptions& o) {
  im.panel(r, "Plots");
  if (!o.note.empty())
    im.canvas.text({r.x + r.w - 8, r.y + 16}, o.note, FontSize::small, kMuted, Align::right,
                   VAlign::middle);
  double t1 = o.t_max > 0 ? o.t_max : s.t_end;
  const double latest = s.trace.empty() ? s.current.t : std::max(s.current.t, s.trace.back().t);
  if (!(t1 > 0)) t1 = latest;
  double t0 = o.t_min;
  if (!(t1 > t0)) t1 = t0 + 1;
  const Color blue{0.13f, 0.36f, 0.80f, 1}, orange{0.92f, 0.48f, 0.05f, 1},
      green{0.10f, 0.58f, 0.25f, 1}, purple{0.55f, 0.20f, 0.70f, 1}, red{0.82f, 0.15f, 0.15f, 1};
  const std::vector<Series> s1 = {{"φ", blue, [](const Sample& q) { return q.out.phi; }}};
  const std::vector<Series> s2 = {{"η", orange, [](const Sample& q) { return q.out.eta; }}};
  const std::vector<Series> s3 = {
      {"|e| [m/s, rad/s]", green, [](const Sample& q) { return q.out.e.norm(); }}};
  const std::vector<Series> s4 = {
      {"θr [rad]", purple, [](const Sample& q) { return q.out.theta_r; }}};
  const Series v1{"v1 [m/s²]", blue, [](const Sample& q) { return q.out.cmd.v1; }, s.limits.v1};
  const Series v3{"v3 [rad/s²]", red, [](const Sample& q) { return q.out.cmd.v3; }, s.limits.v3};
  const Series u2{"u2 [rad/s]", green, [](const Sample& q) { return q.out.cmd.u2; }};
  // One run: the snapshot's. A comparison: every lane's, and a panel per command.
  const bool compare = !o.runs.empty();
  std::vector<PlotRun> one;  // without a comparison, the snapshot's run (runs are not copied)
  if (!compare) {
    one.emplace_back();
    one[0].trace = &s.trace;
    one[0].predicted = o.predicted;
  }
  const std::vector<PlotRun>& runs = compare ? o.runs : one;
  struct Panel {
    std::vector<Series> series;
    PanelSpec spec;
    double weight;
  };
  std::vector<Panel> panels = {{s1, {"φ [-]"}, 0.8},
                               // eta on a log axis: Upsilon2 grows without bound towards the
                               // edge of V (it reaches 1e8 and more there), so eta spans many
                               // decades along one run.
                               {s2, {"η [-], log"}, 0.8},
                               {s3, {"|e|"}, 0.8},
                               {s4, {"θr [rad]"}, 0.8}};
  panels[1].spec.log_axis = true;
  // Each command on its own axis (issue 21, item 10): a limit is read against its command, not
  // against another's scale.
  if (compare) panels[0].spec.lanes_legend = true;
  for (const Series& c : {v1, v3, u2}) panels.push_back({{c}, {c.name}, 0.7});
  for (std::size_t i = 4; i < panels.size(); ++i) {
    panels[i].spec.commands = true;
    panels[i].spec.limits_note = true;
  }
  panels[4].spec.saturation_legend = true;
  panels.back().spec.time_labels = true;
  const double top = r.y + 32, avail = r.h - 32 - 4;
  const double extra = 26;  // the bottom panel carries the time labels
  // Too little height for every panel (a plot under 36 px shows nothing): panels are left out,
  // theta_r, |e|, eta, u2, v3 and phi in turn, so that v1 and its limit stay.
  const auto sum_of = [&] {
    double sum = 0;
    for (const Panel& p : panels) sum += p.weight;
    return sum;
  };
  for (const std::string_view unit : {"θr [rad]", "|e|", "η [-], log", u2.name, v3.name, "φ [-]"}) {
    if ((avail - extra) / sum_of() * 0.7 - 22 >= 36) break;
    const auto it = std::find_if(panels.begin(), panels.end(),
                                 [&](const Panel& p) { return p.spec.unit == unit; });
    if (it == panels.end()) continue;
    const bool bottom = it->spec.time_labels;
    panels.erase(it);
    if (bottom) panels.back().spec.time_labels = true;
  }
  const double unit_h = (avail - extra) / sum_of();
  double y = top;
  for (const Panel& p : panels) {
    const double hgt = unit_h * p.weight + (p.spec.time_labels ? extra : 0);
    plot_panel(im, {r.x, y, r.w, hgt}, s, t0, t1, p.series, p.spec, o, runs, o.cursor_t);
    y += hgt;
  }
  im.canvas.clip(r);
  im.border(r);
  im.canvas.clip_none();
}

class PlotsView final : public ViewOf<PlotOptions> {
 public:
  std::string_view name() const override { return "plots"; }
  std::string_view description() const override {
    return "phi, eta, |e|, theta_r and the commands against time";
  }
  Placement placement() const override { return {Place::right_bottom}; }

 protected:
  void paint(Renderer& rd, const Rect& r, const Snapshot& s, const PlotOptions& o) const override {
    draw_plots_view(impl(rd), r, s, o);
  }
};

}  // namespace

PANSERVO_REGISTER_VIEW(PlotsView, 30);

}  // namespace panservo::render
