// The plots: phi, eta, |e|, theta_r and the commands against time, one panel each.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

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
  bool time_labels = false;   // the bottom panel's time axis labels
  bool commands = false;      // a command panel: saturation shading and the robot's limits
  bool limits_note = false;   // the limits by value in its corner
  bool log_axis = false;      // eta
  bool lanes_legend = false;  // a comparison's legend (the lanes) in its title row
};

void plot_panel(Renderer::Impl& im, const Rect& r, const Snapshot& s, double t0, double t1,
                const std::vector<Series>& series, const PanelSpec& p, const PlotOptions& o,
                const std::vector<PlotRun>& runs, double cursor_t) {
  Canvas& canvas = im.canvas;
  const bool compare = !o.runs.empty();
  const bool log_axis = p.log_axis;
  // A log axis plots log10 of the values (positive ones; others are gaps).
  const auto value = [log_axis](const Series& se, const Sample& q) {
    const double v = se.get(q);
    if (!log_axis) return v;
    return v > 0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN();
  };
  // Data range over the samples (and the predictions') in [t0, t1].
  double lo = 1e300, hi = -1e300;
  auto range_of = [&](const std::vector<Sample>& v) {
    for (const Sample& q : v) {
      if (q.t < t0 || q.t > t1 || q.out.status != Status::ok) continue;
      for (const Series& se : series) {
        const double x = value(se, q);
        if (!std::isfinite(x)) continue;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
  };
  for (const PlotRun& run : runs) {
    range_of(*run.trace);
    if (run.predicted) range_of(*run.predicted);
  }
  if (lo > hi) {
    lo = 0;
    hi = 1;
  }
  // A limit within reach of the data is drawn in the range (when far off, the note says it).
  const double reach = 1.5 * std::max(std::abs(lo), std::abs(hi));
  for (const Series& se : series)
    if (std::isfinite(se.limit) && se.limit <= reach) {
      lo = std::min(lo, -se.limit);
      hi = std::max(hi, se.limit);
    }
  if (hi - lo < 1e-9) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double pad = (hi - lo) * 0.08;
  lo -= pad;
  hi += pad;
  double ax0 = 0, aw = 0;
  plot_time_axis(r, &ax0, &aw);
  const Rect plot{ax0, r.y + 16, aw, r.h - (p.time_labels ? 50 : 22)};
  if (plot.w < 20 || plot.h < 20) return;
  auto X = [&](double t) { return plot.x + (t - t0) / (t1 - t0) * plot.w; };
  auto Y = [&](double v) { return plot.y + plot.h - (v - lo) / (hi - lo) * plot.h; };
  canvas.fill_rect(plot, Color{1, 1, 1, 1});
  double ys = 0, ts = 0;
  std::vector<double> yt = nice_ticks(lo, hi, std::max(2, static_cast<int>(plot.h / 28)), &ys);
  if (log_axis) {  // whole decades
    yt.clear();
    const double step = std::max(1.0, std::ceil((hi - lo) / std::max(2.0, plot.h / 28)));
    for (double d = std::ceil(lo / step) * step; d <= hi; d += step) yt.push_back(d);
  }
  for (double v : yt) {
    const double py = Y(v);
    canvas.line({plot.x, py}, {plot.x + plot.w, py}, 1, kGrid);
    canvas.line({plot.x - 5, py}, {plot.x, py}, 1, kText);
    std::string label =
        log_axis ? format("1e%d", static_cast<int>(std::lround(v))) : tick_label(v, ys);
    // A label wider than the margin would be cut (".0004646"): fewer digits instead.
    if (canvas.text_width(label, FontSize::small) > 50) label = format("%.3g", v);
    canvas.text({plot.x - 7, py}, label, FontSize::small, kText, Align::right, VAlign::middle);
  }
  for (double t : nice_ticks(t0, t1, std::max(2, static_cast<int>(plot.w / 70)), &ts)) {
    const double px = X(t);
    canvas.line({px, plot.y}, {px, plot.y + plot.h}, 1, kGrid);
    canvas.line({px, plot.y + plot.h}, {px, plot.y + plot.h + 4}, 1, kText);
    if (p.time_labels)
      canvas.text({px, plot.y + plot.h + 6}, tick_label(t, ts), FontSize::small, kText,
                  Align::centre, VAlign::top);
  }
  if (lo < 0 && hi > 0) canvas.line({plot.x, Y(0)}, {plot.x + plot.w, Y(0)}, 1, kMuted);
  canvas.clip(plot);
  const Color kSaturated{1.0f, 0.55f, 0.0f, 1};
  if (p.commands && !compare)  // where a command hit a limit of the robot
    for (const auto& [a, b] : o.saturated) {
      if (b < t0 || a > t1) continue;
      const double xa = X(std::max(a, t0)), xb = std::max(X(std::min(b, t1)), xa + 2);
      canvas.fill_rect({xa, plot.y, xb - xa, plot.h}, kSaturated.with_alpha(0.22f));
    }
  if (p.commands && compare)  // each lane's saturated intervals, a strip in its colour
    for (std::size_t k = 0; k < runs.size(); ++k)
      for (const auto& [a, b] : runs[k].saturated) {
        if (b < t0 || a > t1) continue;
        const double xa = X(std::max(a, t0)), xb = std::max(X(std::min(b, t1)), xa + 2);
        canvas.fill_rect({xa, plot.y + plot.h - 4.0 * (k + 1), xb - xa, 3}, runs[k].color);
      }
  if (log_axis)  // the eta plot: where eta rose, a purple tick along the top edge
    for (double t : o.eta_rises)
      if (t >= t0 && t <= t1)
        canvas.line({X(t), plot.y}, {X(t), plot.y + 7}, 2.0f, Color{0.55f, 0.10f, 0.75f, 1});
  for (const Series& se : series)  // the robot's limits, dashed in the series' colour
    if (std::isfinite(se.limit))
      for (const double v : {-se.limit, se.limit})
        if (v > lo && v < hi)
          canvas.dashed_polyline({{plot.x, Y(v)}, {plot.x + plot.w, Y(v)}}, 1.2f,
                                 (compare ? kMuted : se.color).with_alpha(0.75f), 9, 5);
  auto draw = [&](const std::vector<Sample>& v, const Series& se, const Color& c, bool dashed) {
    std::vector<Vec2> pts;
    auto flush = [&] {
      if (dashed)
        canvas.dashed_polyline(pts, 1.6f, c, 6, 4);
      else
        canvas.polyline(pts, 1.8f, c);
      pts.clear();
    };
    for (const Sample& q : v) {
      const double x = value(se, q);
      if (q.out.status != Status::ok || !std::isfinite(x)) {
        flush();
        continue;
      }
      if (q.t < t0 - 1e-9 || q.t > t1 + 1e-9) continue;
      const Vec2 pt(X(q.t), Y(x));
      // Points closer than a pixel to the last one kept add triangles but nothing visible.
      if (!pts.empty() && std::abs(pt.x() - pts.back().x()) < 1 &&
          std::abs(pt.y() - pts.back().y()) < 1)
        continue;
      pts.push_back(pt);
    }
    flush();
  };
  // Lane 1 last, on top.
  for (std::size_t k = runs.size(); k-- > 0;)
    for (const Series& se : series) {
      const Color& c = compare ? runs[k].color : se.color;
      if (runs[k].predicted) draw(*runs[k].predicted, se, c, true);
      draw(*runs[k].trace, se, c, false);
    }
  if (s.current.t >= t0 && s.current.t <= t1)
    canvas.line({X(s.current.t), plot.y}, {X(s.current.t), plot.y + plot.h}, 1,
                Color{0.3f, 0.3f, 0.3f, 0.6f});
  const Color kCursor{0.05f, 0.05f, 0.05f, 1};
  const Sample* cursor =
      std::isfinite(cursor_t) ? plot_sample_at(*runs[0].trace, t0, t1, cursor_t) : nullptr;
  if (cursor) canvas.line({X(cursor->t), plot.y}, {X(cursor->t), plot.y + plot.h}, 2, kCursor);
  canvas.clip_none();
  const double lh = canvas.line_height(FontSize::small);
  if (cursor) {  // the values at the cursor, at the top right inside the plot
    std::string text;
    for (const Series& se : series) {
      if (!compare) {
        text += (text.empty() ? "" : "   ") + std::string(se.name) + " " +
                format("%.4g", se.get(*cursor));
        continue;
      }
      for (std::size_t k = 0; k < runs.size(); ++k)  // each lane's, by number
        if (const Sample* q = plot_sample_at(*runs[k].trace, t0, t1, cursor->t))
          text += (text.empty() ? "" : "   ") + format("%zu: %.4g", k + 1, se.get(*q));
    }
    const double tw = canvas.text_width(text, FontSize::small);
    canvas.fill_rect({plot.x + plot.w - tw - 8, plot.y + 2, tw + 6, lh + 2}, Color{1, 1, 1, 0.85f});
    canvas.text({plot.x + plot.w - 5, plot.y + 3}, text, FontSize::small, kText, Align::right,
                VAlign::top);
    if (p.time_labels) {  // and its time on the time axis, over the tick labels
      const std::string tt = format("%.3f s", cursor->t);
      const double w = canvas.text_width(tt, FontSize::small) + 6;
      const double cx = std::clamp(X(cursor->t), plot.x + w / 2, plot.x + plot.w - w / 2);
      canvas.fill_rect({cx - w / 2, plot.y + plot.h + 5, w, lh + 2}, kCursor);
      canvas.text({cx, plot.y + plot.h + 6}, tt, FontSize::small, Color{1, 1, 1, 1}, Align::centre,
                  VAlign::top);
    }
  }
  const CommandLimits& lim = s.limits;
  if (p.limits_note && plot.h >= 60 &&  // a small plot keeps its data in sight
      (std::isfinite(lim.v1) || std::isfinite(lim.v3) || std::isfinite(lim.u2_rate))) {
    // The limits by value, at the bottom left: the lines are drawn only where they are in range.
    std::string text = "limits";
    const auto add = [&](const char* what, double v, const char* unit) {
      if (std::isfinite(v)) text += format("   |%s| %.3g %s", what, v, unit);
    };
    add("v1", lim.v1, "m/s²");
    add("v3", lim.v3, "rad/s²");
    add("du2/dt", lim.u2_rate, "rad/s²");
    const double tw = canvas.text_width(text, FontSize::small);
    canvas.fill_rect({plot.x + 2, plot.y + plot.h - lh - 4, tw + 6, lh + 2}, Color{1, 1, 1, 0.85f});
    canvas.text({plot.x + 5, plot.y + plot.h - 3}, text, FontSize::small, kMuted, Align::left,
                VAlign::bottom);
  }
  canvas.stroke_rect(plot, 1, kBorder);
  // The unit sits above the plot (the font is not rotated).
  canvas.text({plot.x, r.y + 2}, p.unit, FontSize::small, kMuted, Align::left, VAlign::top);
  if (p.time_labels)
    canvas.text({plot.x + plot.w, plot.y + plot.h + 20}, "t [s]", FontSize::small, kMuted,
                Align::right, VAlign::top);
  if (o.legend) {
    std::vector<std::pair<std::string, Color>> items;
    if (!compare)
      for (const Series& se : series) items.emplace_back(se.name, se.color);
    if (p.lanes_legend)
      for (std::size_t k = 0; k < runs.size(); ++k)
        items.emplace_back(format("%zu: ", k + 1) + runs[k].label, runs[k].color);
    const bool predicted = std::any_of(runs.begin(), runs.end(), [](const PlotRun& run) {
      return run.predicted && !run.predicted->empty();
    });
    if (predicted && (!compare || p.lanes_legend))
      items.emplace_back("- - predicted", Color{0.4f, 0.4f, 0.45f, 1});
    if (p.commands && !compare && !o.saturated.empty()) items.emplace_back("saturated", kSaturated);
    if (log_axis && !o.eta_rises.empty())
      items.emplace_back(compare ? "η rose (1)" : "η rose", Color{0.55f, 0.10f, 0.75f, 1});
    // In one row above the plot, after the unit: a legend inside it would cover the data.
    // Items that do not fit are left out, the series' own first.
    double x = plot.x + canvas.text_width(p.unit, FontSize::small) + 16;
    const double ly = r.y + 2 + lh / 2;
    for (const auto& [name, c] : items) {
      const double w = canvas.text_width(name, FontSize::small);
      if (x + 18 + w > plot.x + plot.w) break;
      canvas.line({x, ly}, {x + 14, ly}, 2.5f, c);
      canvas.text({x + 18, r.y + 2}, name, FontSize::small, kText, Align::left, VAlign::top);
      x += w + 30;
    }
  }
}

class PlotsView final : public View {
 public:
  std::string_view name() const override { return "plots"; }
  std::string_view description() const override {
    return "phi, eta, |e|, theta_r and the commands against time";
  }
  void draw(Renderer& rd, const Rect& r, const Snapshot& s, const ViewOptions& o) const override {
    draw_plots_view(impl(rd), r, s, o.plots);
  }
};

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

const View& plots_view() {
  static const PlotsView v;
  return v;
}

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
  if (compare) {
    panels[0].spec.lanes_legend = true;
    for (const Series& c : {v1, v3, u2}) panels.push_back({{c}, {c.name}, 0.8});
  } else {
    panels.push_back({{v1, v3, u2}, {"cmd"}, 1.2});
  }
  for (std::size_t i = 4; i < panels.size(); ++i) panels[i].spec.commands = true;
  panels.back().spec.time_labels = true;
  panels.back().spec.limits_note = true;
  const double top = r.y + 32, avail = r.h - 32 - 4;
  double sum = 0;
  for (const Panel& p : panels) sum += p.weight;
  const double extra = 26;  // the bottom panel carries the time labels
  const double unit_h = (avail - extra) / sum;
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

}  // namespace panservo::render
