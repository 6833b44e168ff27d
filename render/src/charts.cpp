// A sweep's figures: the heatmap of a metric over two grid keys, and curves against one key.
#include "panservo/render/charts.hpp"

#include <algorithm>
#include <cmath>

#include "panservo/render/style.hpp"
#include "renderer_impl.hpp"

namespace panservo::render {

using namespace style;

Rgb chart_colour(double t) {
  // Samples of a viridis-like map, linearly interpolated.
  static constexpr Rgb kMap[] = {
      {0.267f, 0.005f, 0.329f}, {0.283f, 0.141f, 0.458f}, {0.254f, 0.265f, 0.530f},
      {0.207f, 0.372f, 0.553f}, {0.164f, 0.471f, 0.558f}, {0.128f, 0.567f, 0.551f},
      {0.135f, 0.659f, 0.518f}, {0.267f, 0.749f, 0.441f}, {0.478f, 0.821f, 0.318f},
      {0.741f, 0.873f, 0.150f}, {0.993f, 0.906f, 0.144f}};
  constexpr int kLast = sizeof kMap / sizeof kMap[0] - 1;
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0) * kLast;
  const int i = std::min(static_cast<int>(t), kLast - 1);
  const float f = static_cast<float>(t - i);
  const Rgb a = kMap[i], b = kMap[i + 1];
  return {a.r + (b.r - a.r) * f, a.g + (b.g - a.g) * f, a.b + (b.b - a.b) * f};
}

namespace {

Color colour_of(double t) {
  const Rgb c = chart_colour(t);
  return {c.r, c.g, c.b, 1};
}

// Every k-th label so that they do not overlap: the step for `n` labels of about `width`
// pixels in `span` pixels.
int label_step(int n, double width, double span) {
  const int fit = std::max(1, static_cast<int>(span / std::max(width, 1.0)));
  return std::max(1, (n + fit - 1) / fit);
}

}  // namespace

void Renderer::draw_heatmap(const Rect& r, const HeatmapChart& c) {
  Impl& im = *impl_;
  Canvas& cv = im.canvas;
  im.panel(r, c.title.c_str());
  const int nx = static_cast<int>(c.x_values.size()), ny = static_cast<int>(c.y_values.size());
  if (nx < 1 || ny < 1) return;
  float ylab = 0;
  for (const std::string& v : c.y_values) ylab = std::max(ylab, cv.text_width(v, FontSize::small));
  const Rect plot{r.x + ylab + 22, r.y + 46, r.w - ylab - 22 - 110, r.h - 46 - 58};
  if (plot.w < 20 || plot.h < 20) return;
  const double cw = plot.w / nx, ch = plot.h / ny;
  const double span = c.hi > c.lo ? c.hi - c.lo : 1;
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const std::size_t k = static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx) +
                            static_cast<std::size_t>(ix);
      // y grows upwards: row 0 at the bottom.
      const Rect cell{plot.x + ix * cw, plot.y + plot.h - (iy + 1) * ch, cw, ch};
      const double v = k < c.value.size() ? c.value[k] : NAN;
      const int runs = k < c.runs.size() ? c.runs[k] : 0;
      const bool category = !c.categories.empty() && std::isfinite(v) && v >= 0 &&
                            v < static_cast<double>(c.categories.size());
      if (category) {
        const auto& cat = c.categories[static_cast<std::size_t>(v)];
        cv.fill_rect(cell, Color{cat.r, cat.g, cat.b, 1});
      } else if (!std::isfinite(v) || !c.categories.empty()) {
        cv.fill_rect(cell, Color{0.85f, 0.85f, 0.85f, 1});
      } else {
        cv.fill_rect(cell, colour_of((v - c.lo) / span));
      }
      if (runs < c.min_runs) {
        // Too few runs: hatched.
        cv.clip(cell);
        for (double d = -cell.h; d < cell.w; d += 7)
          cv.line({cell.x + d, cell.y + cell.h}, {cell.x + d + cell.h, cell.y}, 1.2f,
                  Color{1, 1, 1, 0.8f});
        cv.clip_none();
      }
      if (cw >= 34 && ch >= 16 && std::isfinite(v) && c.categories.empty()) {
        const double t = (v - c.lo) / span;
        cv.text(cell.centre(), format("%.2g", v), FontSize::small,
                t > 0.6 ? kText : Color{1, 1, 1, 1}, Align::centre, VAlign::middle);
      }
    }
  cv.stroke_rect(plot, 1, kBorder);
  // Axes: the values at the cells' centres, thinned to fit, and the keys' names.
  float xw = 0;
  for (const std::string& v : c.x_values) xw = std::max(xw, cv.text_width(v, FontSize::small));
  const int xs = label_step(nx, xw + 8, plot.w), ys = label_step(ny, 16, plot.h);
  for (int ix = 0; ix < nx; ix += xs)
    cv.text({plot.x + (ix + 0.5) * cw, plot.y + plot.h + 5},
            c.x_values[static_cast<std::size_t>(ix)], FontSize::small, kText, Align::centre,
            VAlign::top);
  for (int iy = 0; iy < ny; iy += ys)
    cv.text({plot.x - 6, plot.y + plot.h - (iy + 0.5) * ch},
            c.y_values[static_cast<std::size_t>(iy)], FontSize::small, kText, Align::right,
            VAlign::middle);
  cv.text({plot.x + plot.w / 2, plot.y + plot.h + 26}, c.x_key, FontSize::normal, kText,
          Align::centre, VAlign::top);
  cv.text({plot.x, plot.y - 6}, c.y_key + " (up)", FontSize::normal, kText, Align::left,
          VAlign::bottom);
  if (!c.categories.empty()) {
    // A legend of the categories instead of the colour bar.
    double y = plot.y;
    for (const auto& cat : c.categories) {
      cv.fill_rect({plot.x + plot.w + 14, y, 14, 14}, Color{cat.r, cat.g, cat.b, 1});
      cv.stroke_rect({plot.x + plot.w + 14, y, 14, 14}, 1, kBorder);
      cv.text({plot.x + plot.w + 14, y + 18}, cat.name, FontSize::small, kText, Align::left,
              VAlign::top);
      y += 40;
    }
    im.border(r);
    return;
  }
  // The colour bar, with the metric's name and ticks.
  const Rect bar{plot.x + plot.w + 18, plot.y, 16, plot.h};
  constexpr int kSteps = 64;
  for (int i = 0; i < kSteps; ++i)
    cv.fill_rect({bar.x, bar.y + bar.h * (kSteps - 1 - i) / kSteps, bar.w, bar.h / kSteps + 0.5},
                 colour_of((i + 0.5) / kSteps));
  cv.stroke_rect(bar, 1, kBorder);
  double step = 0;
  for (double v : nice_ticks(c.lo, c.lo + span, 5, &step)) {
    const double py = bar.y + bar.h - (v - c.lo) / span * bar.h;
    cv.line({bar.x + bar.w, py}, {bar.x + bar.w + 4, py}, 1, kText);
    cv.text({bar.x + bar.w + 6, py}, tick_label(v, step), FontSize::small, kText, Align::left,
            VAlign::middle);
  }
  cv.text({bar.x + bar.w, bar.y - 6}, c.metric, FontSize::small, kText, Align::right,
          VAlign::bottom);
  bool any_few = false;
  for (const int n : c.runs) any_few = any_few || n < c.min_runs;
  if (any_few)
    cv.text({r.x + r.w - 8, r.y + r.h - 8},
            format("hatched: fewer than %d distinct runs; grey: no value", c.min_runs),
            FontSize::small, kMuted, Align::right, VAlign::bottom);
  im.border(r);
}

void Renderer::draw_curves(const Rect& r, const CurveChart& c) {
  Impl& im = *impl_;
  Canvas& cv = im.canvas;
  im.panel(r, c.title.c_str());
  double x0 = 1e300, x1 = -1e300;
  for (const auto& cu : c.curves)
    for (double x : cu.x) {
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
    }
  if (!(x1 > x0)) {
    x0 -= 0.5;
    x1 += 0.5;
  }
  // Positive values over more than a factor of 20: a log axis, ticks at the values themselves.
  const bool log_x = x0 > 0 && x1 / x0 >= 20;
  const auto fx = [&](double x) { return log_x ? std::log10(x) : x; };
  double l0 = fx(x0), l1 = fx(x1);
  const double pad = (l1 - l0) * 0.04;
  l0 -= pad;
  l1 += pad;
  const double y0 = c.y_lo, y1 = c.y_hi > c.y_lo ? c.y_hi : c.y_lo + 1;
  const Rect plot{r.x + 64, r.y + 46, r.w - 64 - 24, r.h - 46 - 60};
  if (plot.w < 20 || plot.h < 20) return;
  auto X = [&](double x) { return plot.x + (fx(x) - l0) / (l1 - l0) * plot.w; };
  auto Y = [&](double y) { return plot.y + plot.h - (y - y0) / (y1 - y0) * plot.h; };
  cv.fill_rect(plot, Color{1, 1, 1, 1});
  double ys = 0, xs = 0;
  for (double v : nice_ticks(y0, y1, std::max(2, static_cast<int>(plot.h / 40)), &ys)) {
    cv.line({plot.x, Y(v)}, {plot.x + plot.w, Y(v)}, 1, kGrid);
    cv.text({plot.x - 7, Y(v)}, tick_label(v, ys), FontSize::small, kText, Align::right,
            VAlign::middle);
  }
  std::vector<double> xticks;
  if (log_x) {
    for (const auto& cu : c.curves) xticks.insert(xticks.end(), cu.x.begin(), cu.x.end());
    std::sort(xticks.begin(), xticks.end());
    xticks.erase(std::unique(xticks.begin(), xticks.end()), xticks.end());
  } else {
    xticks = nice_ticks(l0, l1, std::max(2, static_cast<int>(plot.w / 80)), &xs);
  }
  for (double v : xticks) {
    cv.line({X(v), plot.y}, {X(v), plot.y + plot.h}, 1, kGrid);
    cv.text({X(v), plot.y + plot.h + 6}, log_x ? format("%.3g", v) : tick_label(v, xs),
            FontSize::small, kText, Align::centre, VAlign::top);
  }
  cv.text({plot.x + plot.w / 2, plot.y + plot.h + 26}, log_x ? c.x_key + " (log scale)" : c.x_key,
          FontSize::normal, kText, Align::centre, VAlign::top);
  cv.text({plot.x, plot.y - 6}, c.metric, FontSize::normal, kText, Align::left, VAlign::bottom);
  static constexpr Color kCurve[] = {{0.13f, 0.40f, 0.75f, 1},
                                     {0.85f, 0.37f, 0.05f, 1},
                                     {0.20f, 0.60f, 0.25f, 1},
                                     {0.60f, 0.20f, 0.60f, 1},
                                     {0.40f, 0.40f, 0.40f, 1}};
  std::vector<std::pair<std::string, Color>> legend;
  bool any_few = false;
  cv.clip(plot);
  for (std::size_t i = 0; i < c.curves.size(); ++i) {
    const auto& cu = c.curves[i];
    const Color col = kCurve[i % (sizeof kCurve / sizeof kCurve[0])];
    // Intervals as bars with caps, a little apart per curve so that they do not hide each other.
    const double dx = (static_cast<double>(i) - (c.curves.size() - 1) / 2.0) * 4;
    std::vector<Vec2> pts;
    for (std::size_t k = 0; k < cu.x.size() && k < cu.y.size(); ++k) {
      const double px = X(cu.x[k]) + dx;
      if (k < cu.lo.size() && k < cu.hi.size() && std::isfinite(cu.lo[k]) &&
          std::isfinite(cu.hi[k])) {
        cv.line({px, Y(cu.lo[k])}, {px, Y(cu.hi[k])}, 1.4f, col);
        cv.line({px - 4, Y(cu.lo[k])}, {px + 4, Y(cu.lo[k])}, 1.4f, col);
        cv.line({px - 4, Y(cu.hi[k])}, {px + 4, Y(cu.hi[k])}, 1.4f, col);
      }
      if (std::isfinite(cu.y[k])) {
        pts.emplace_back(px, Y(cu.y[k]));
        cv.fill_disc({px, Y(cu.y[k])}, 3.5f, col);
        if (k < cu.few.size() && cu.few[k]) {
          cv.fill_disc({px, Y(cu.y[k])}, 2.0f, Color{1, 1, 1, 1});
          any_few = true;
        }
      }
    }
    cv.polyline(pts, 2.0f, col);
    legend.emplace_back(cu.name, col);
  }
  cv.clip_none();
  cv.stroke_rect(plot, 1, kBorder);
  im.legend(plot, legend, true);
  if (any_few)
    cv.text({r.x + r.w - 8, r.y + r.h - 8},
            format("hollow: fewer than %d distinct runs", c.min_runs), FontSize::small, kMuted,
            Align::right, VAlign::bottom);
  im.border(r);
}

}  // namespace panservo::render
