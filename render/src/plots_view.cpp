// The plots: phi, eta, |e|, theta_r and the commands against time, one panel each.
#include <algorithm>
#include <cmath>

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
};

void plot_panel(Renderer::Impl& im, const Rect& r, const Snapshot& s, double t0, double t1,
                const std::vector<Series>& series, const char* unit, bool time_labels,
                bool legend_on) {
  Canvas& canvas = im.canvas;
  // Data range over the samples in [t0, t1].
  double lo = 1e300, hi = -1e300;
  for (const Sample& q : s.trace) {
    if (q.t < t0 || q.t > t1 || q.out.status != Status::ok) continue;
    for (const Series& se : series) {
      const double v = se.get(q);
      if (!std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (lo > hi) {
    lo = 0;
    hi = 1;
  }
  if (hi - lo < 1e-9) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double pad = (hi - lo) * 0.08;
  lo -= pad;
  hi += pad;
  const Rect plot{r.x + 58, r.y + 16, r.w - 70, r.h - (time_labels ? 50 : 22)};
  if (plot.w < 20 || plot.h < 20) return;
  auto X = [&](double t) { return plot.x + (t - t0) / (t1 - t0) * plot.w; };
  auto Y = [&](double v) { return plot.y + plot.h - (v - lo) / (hi - lo) * plot.h; };
  canvas.fill_rect(plot, Color{1, 1, 1, 1});
  double ys = 0, ts = 0;
  for (double v : nice_ticks(lo, hi, std::max(2, static_cast<int>(plot.h / 28)), &ys)) {
    const double py = Y(v);
    canvas.line({plot.x, py}, {plot.x + plot.w, py}, 1, kGrid);
    canvas.line({plot.x - 5, py}, {plot.x, py}, 1, kText);
    canvas.text({plot.x - 7, py}, tick_label(v, ys), FontSize::small, kText, Align::right,
                VAlign::middle);
  }
  for (double t : nice_ticks(t0, t1, std::max(2, static_cast<int>(plot.w / 70)), &ts)) {
    const double px = X(t);
    canvas.line({px, plot.y}, {px, plot.y + plot.h}, 1, kGrid);
    canvas.line({px, plot.y + plot.h}, {px, plot.y + plot.h + 4}, 1, kText);
    if (time_labels)
      canvas.text({px, plot.y + plot.h + 6}, tick_label(t, ts), FontSize::small, kText,
                  Align::centre, VAlign::top);
  }
  if (lo < 0 && hi > 0) canvas.line({plot.x, Y(0)}, {plot.x + plot.w, Y(0)}, 1, kMuted);
  canvas.clip(plot);
  for (const Series& se : series) {
    std::vector<Vec2> pts;
    for (const Sample& q : s.trace) {
      const double v = se.get(q);
      if (q.out.status != Status::ok || !std::isfinite(v)) {
        canvas.polyline(pts, 1.8f, se.color);
        pts.clear();
        continue;
      }
      if (q.t < t0 - 1e-9 || q.t > t1 + 1e-9) continue;
      const Vec2 pt(X(q.t), Y(v));
      // Points closer than a pixel to the last one kept add triangles but nothing visible.
      if (!pts.empty() && std::abs(pt.x() - pts.back().x()) < 1 &&
          std::abs(pt.y() - pts.back().y()) < 1)
        continue;
      pts.push_back(pt);
    }
    canvas.polyline(pts, 1.8f, se.color);
  }
  if (s.current.t >= t0 && s.current.t <= t1)
    canvas.line({X(s.current.t), plot.y}, {X(s.current.t), plot.y + plot.h}, 1,
                Color{0.3f, 0.3f, 0.3f, 0.6f});
  canvas.clip_none();
  canvas.stroke_rect(plot, 1, kBorder);
  // The unit sits above the plot (the font is not rotated).
  canvas.text({plot.x, r.y + 2}, unit, FontSize::small, kMuted, Align::left, VAlign::top);
  if (time_labels)
    canvas.text({plot.x + plot.w, plot.y + plot.h + 20}, "t [s]", FontSize::small, kMuted,
                Align::right, VAlign::top);
  if (legend_on) {
    std::vector<std::pair<std::string, Color>> items;
    for (const Series& se : series) items.emplace_back(se.name, se.color);
    im.legend(plot, items, true);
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

const View& plots_view() {
  static const PlotsView v;
  return v;
}

void draw_plots_view(Renderer::Impl& im, const Rect& r, const Snapshot& s, const PlotOptions& o) {
  im.panel(r, "Plots");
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
  const std::vector<Series> s5 = {
      {"v1 [m/s²]", blue, [](const Sample& q) { return q.out.cmd.v1; }},
      {"v3 [rad/s²]", red, [](const Sample& q) { return q.out.cmd.v3; }},
      {"u2 [rad/s]", green, [](const Sample& q) { return q.out.cmd.u2; }}};
  constexpr int kPanels = 5;
  const double top = r.y + 32, avail = r.h - 32 - 4;
  const double weights[kPanels] = {0.8, 0.8, 0.8, 0.8, 1.2};
  const double sum = 4.4, extra = 26;  // the bottom panel carries the time labels
  const double unit_h = (avail - extra) / sum;
  double y = top;
  const std::vector<Series>* all[kPanels] = {&s1, &s2, &s3, &s4, &s5};
  const char* units[kPanels] = {"φ [-]", "η [-]", "|e|", "θr [rad]", "cmd"};
  for (int i = 0; i < kPanels; ++i) {
    const double hgt = unit_h * weights[i] + (i == kPanels - 1 ? extra : 0);
    plot_panel(im, {r.x, y, r.w, hgt}, s, t0, t1, *all[i], units[i], i == kPanels - 1, o.legend);
    y += hgt;
  }
  im.canvas.clip(r);
  im.border(r);
  im.canvas.clip_none();
}

}  // namespace panservo::render
