#include "sweep_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <stdexcept>

#include "files.hpp"
#include "panservo/app/sweep.hpp"
#include "panservo/render/charts.hpp"
#include "panservo/render/frame_writer.hpp"
#include "panservo/render/headless.hpp"
#include "panservo/render/renderer.hpp"
#include "panservo/scene/grid.hpp"

namespace panservo {

namespace {

double number(const std::string& s) {
  if (s == "nan" || s.empty()) return NAN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return *end == '\0' ? v : NAN;
}

int need(const CellsTable& t, const std::string& name, const char* what) {
  const int c = t.column(name);
  if (c < 0) {
    std::string known;
    for (const std::string& h : t.header) known += (known.empty() ? "" : ", ") + h;
    throw std::invalid_argument(std::string(what) + " '" + name + "' is not a column of " + t.path +
                                " (its columns: " + known + ")");
  }
  return c;
}

// Distinct values of a column, in order of first appearance (the grid's order).
std::vector<std::string> distinct(const CellsTable& t, int c) {
  std::vector<std::string> out;
  for (const auto& r : t.rows)
    if (std::find(out.begin(), out.end(), r[static_cast<std::size_t>(c)]) == out.end())
      out.push_back(r[static_cast<std::size_t>(c)]);
  return out;
}

void draw_png(const std::string& png, int w, int h,
              const std::function<void(render::Renderer&, const render::Rect&)>& draw) {
  render::HeadlessContext ctx;
  render::Framebuffer fb(w, h, 4);
  render::Renderer renderer;
  fb.bind();
  renderer.begin_frame(w, h);
  draw(renderer, {0, 0, static_cast<double>(w), static_cast<double>(h)});
  renderer.end_frame();
  std::vector<std::uint8_t> rgba;
  fb.read_rgba(rgba);
  render::write_png_rgb(png, rgba.data(), w, h, 6);
}

}  // namespace

int CellsTable::column(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : static_cast<int>(it - header.begin());
}

CellsTable read_cells_csv(const std::string& path) {
  CellsTable t;
  t.path = path;
  std::istringstream is(read_text_file(path));
  std::string line;
  if (!std::getline(is, line)) throw std::invalid_argument(path + ": empty");
  t.header = split_fields(line, ',');
  for (int n = 2; std::getline(is, line); ++n) {
    if (line.empty()) continue;
    t.rows.push_back(split_fields(line, ','));
    if (t.rows.back().size() != t.header.size())
      throw std::invalid_argument(path + ":" + std::to_string(n) + ": " +
                                  std::to_string(t.rows.back().size()) +
                                  " columns, the header has " + std::to_string(t.header.size()));
  }
  return t;
}

HeatmapSpec parse_heatmap_spec(const std::string& s) {
  HeatmapSpec h;
  const auto colon = s.find(':');
  h.metric = s.substr(0, colon);
  if (colon != std::string::npos) {
    const auto keys = split_fields(s.substr(colon + 1), ',');
    if (keys.size() != 2 || keys[0].empty() || keys[1].empty())
      throw std::invalid_argument("--heatmap '" + s + "': give METRIC or METRIC:XKEY,YKEY");
    h.x = keys[0];
    h.y = keys[1];
  }
  if (h.metric.empty()) throw std::invalid_argument("--heatmap '" + s + "': no metric");
  return h;
}

PlotSpec parse_plot_spec(const std::string& s) {
  PlotSpec p;
  const auto colon = s.find(':');
  p.metric = s.substr(0, colon);
  if (colon != std::string::npos) {
    const auto keys = split_fields(s.substr(colon + 1), ',');
    if (keys.size() > 2 || keys[0].empty())
      throw std::invalid_argument("--plot '" + s + "': give METRIC:XKEY or METRIC:XKEY,CURVEKEY");
    p.x = keys[0];
    if (keys.size() == 2) p.curves = keys[1];
  }
  if (p.metric.empty()) throw std::invalid_argument("--plot '" + s + "': no metric");
  return p;
}

void write_heatmap(const std::string& png, const CellsTable& cells,
                   const std::vector<std::string>& grid_keys, HeatmapSpec spec, int runs_per_cell,
                   const std::string& title) {
  if (spec.x.empty() || spec.y.empty()) {
    if (grid_keys.size() < 2)
      throw std::invalid_argument("a heatmap needs two grid keys; this sweep has " +
                                  std::to_string(grid_keys.size()));
    spec.x = grid_keys[0];
    spec.y = grid_keys[1];
  }
  const int cx = need(cells, spec.x, "heatmap key"), cy = need(cells, spec.y, "heatmap key");
  const int cm = need(cells, spec.metric, "heatmap metric");
  // Hatched: cells with fewer distinct runs than kFewRuns, or than the sweep planned.
  const int cr = cells.column("distinct_runs") >= 0 ? cells.column("distinct_runs")
                                                    : need(cells, "runs", "column");
  // Every other grid key must have one value: the heatmap is a slice, not an average.
  for (const std::string& k : grid_keys)
    if (k != spec.x && k != spec.y && distinct(cells, need(cells, k, "grid key")).size() > 1)
      throw std::invalid_argument("the heatmap over " + spec.x + " and " + spec.y +
                                  " would mix the values of " + k + ": fix it with --set");
  render::HeatmapChart c;
  c.title = title;
  c.x_key = spec.x;
  c.y_key = spec.y;
  c.metric = spec.metric;
  c.x_values = distinct(cells, cx);
  c.y_values = distinct(cells, cy);
  const std::size_t nx = c.x_values.size();
  c.value.assign(nx * c.y_values.size(), NAN);
  c.runs.assign(c.value.size(), 0);
  double lo = 1e300, hi = -1e300;
  for (const auto& r : cells.rows) {
    const auto ix = static_cast<std::size_t>(
        std::find(c.x_values.begin(), c.x_values.end(), r[static_cast<std::size_t>(cx)]) -
        c.x_values.begin());
    const auto iy = static_cast<std::size_t>(
        std::find(c.y_values.begin(), c.y_values.end(), r[static_cast<std::size_t>(cy)]) -
        c.y_values.begin());
    const double v = number(r[static_cast<std::size_t>(cm)]);
    c.value[iy * nx + ix] = v;
    c.runs[iy * nx + ix] = static_cast<int>(number(r[static_cast<std::size_t>(cr)]));
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  // Labels of four significant digits (the CSV keeps ten).
  for (auto* labels : {&c.x_values, &c.y_values})
    for (std::string& l : *labels)
      if (const double v = number(l); std::isfinite(v)) {
        char b[32];
        std::snprintf(b, sizeof b, "%.4g", v);
        l = b;
      }
  const bool rate = spec.metric.find("rate") != std::string::npos;
  c.lo = rate ? 0 : (lo <= hi ? lo : 0);
  c.hi = rate ? 1 : (lo <= hi ? hi : 1);
  c.min_runs = std::max<int>(1, std::min<int>(runs_per_cell, static_cast<int>(kFewRuns)));
  draw_png(png, 1000, 720,
           [&](render::Renderer& rd, const render::Rect& r) { rd.draw_heatmap(r, c); });
}

void write_basin(const std::string& png, const std::vector<double>& p1s,
                 const std::vector<double>& p2s, const std::vector<double>& outcome,
                 const std::vector<double>& settling, const std::string& title) {
  const auto labels = [](const std::vector<double>& v) {
    std::vector<std::string> out;
    for (const double x : v) {
      char b[32];
      std::snprintf(b, sizeof b, "%.3g", x);
      out.emplace_back(b);
    }
    return out;
  };
  render::HeatmapChart a;
  a.title = title + ": outcome";
  a.x_key = "p1 [m]";
  a.y_key = "p2 [m]";
  a.metric = "outcome";
  a.x_values = labels(p1s);
  a.y_values = labels(p2s);
  a.value.resize(outcome.size());
  for (std::size_t i = 0; i < outcome.size(); ++i) a.value[i] = outcome[i] < 0 ? NAN : outcome[i];
  a.runs.assign(outcome.size(), 1);
  a.categories = {{"converged", 0.20f, 0.62f, 0.30f},
                  {"landmark lost", 0.80f, 0.15f, 0.12f},
                  {"not settled", 0.95f, 0.70f, 0.15f},
                  {"grey: not a start", 0.85f, 0.85f, 0.85f}};
  render::HeatmapChart b = a;
  b.title = title + ": settling time [s]";
  b.metric = "settling [s]";
  b.categories.clear();
  b.value = settling;
  double lo = 1e300, hi = -1e300;
  for (const double v : settling)
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  b.lo = lo <= hi ? lo : 0;
  b.hi = lo <= hi ? hi : 1;
  draw_png(png, 1600, 700, [&](render::Renderer& rd, const render::Rect& r) {
    rd.draw_heatmap({r.x, r.y, r.w / 2, r.h}, a);
    rd.draw_heatmap({r.x + r.w / 2, r.y, r.w / 2, r.h}, b);
  });
}

void write_curves(const std::string& png, const std::vector<Series>& series,
                  const std::vector<std::string>& grid_keys, PlotSpec spec,
                  const std::string& title) {
  if (series.empty()) throw std::invalid_argument("a plot needs a sweep");
  if (spec.x.empty()) {
    if (grid_keys.empty()) throw std::invalid_argument("a plot needs a grid key");
    spec.x = grid_keys[0];
  }
  render::CurveChart c;
  c.title = !title.empty() ? title
                           : spec.metric + " against " + spec.x +
                                 (spec.metric == "success_rate"      ? " (95 % Wilson intervals)"
                                  : spec.metric == "settling_median" ? " (95 % intervals)"
                                                                     : "");
  c.x_key = spec.x;
  c.metric = spec.metric;
  // Intervals: Wilson's for the success rate, the order statistics' for the median settling
  // time (cells.csv).
  const bool rate = spec.metric == "success_rate";
  const bool median = spec.metric == "settling_median";
  const std::string lo_col = rate ? "success_lo95" : "settling_lo95",
                    hi_col = rate ? "success_hi95" : "settling_hi95";
  double lo = 1e300, hi = -1e300;
  for (const Series& s : series) {
    const CellsTable& t = s.cells;
    const int cx = need(t, spec.x, "plot key"), cm = need(t, spec.metric, "plot metric");
    const int cl = rate || median ? t.column(lo_col) : -1;
    const int ch = rate || median ? t.column(hi_col) : -1;
    const int cc = spec.curves.empty() ? -1 : need(t, spec.curves, "curve key");
    const int cd = t.column("distinct_runs");
    const std::vector<std::string> groups = cc < 0 ? std::vector<std::string>{""} : distinct(t, cc);
    for (const std::string& g : groups) {
      render::CurveChart::Curve cu;
      cu.name = s.name.empty() ? (cc < 0 ? spec.metric : spec.curves + " = " + g)
                               : (cc < 0 ? s.name : s.name + ", " + spec.curves + " = " + g);
      for (const auto& r : t.rows) {
        if (cc >= 0 && r[static_cast<std::size_t>(cc)] != g) continue;
        cu.x.push_back(number(r[static_cast<std::size_t>(cx)]));
        cu.y.push_back(number(r[static_cast<std::size_t>(cm)]));
        cu.few.push_back(cd >= 0 &&
                         number(r[static_cast<std::size_t>(cd)]) < static_cast<double>(kFewRuns));
        if (cl >= 0 && ch >= 0) {
          cu.lo.push_back(number(r[static_cast<std::size_t>(cl)]));
          cu.hi.push_back(number(r[static_cast<std::size_t>(ch)]));
          for (const double v : {cu.lo.back(), cu.hi.back()})
            if (std::isfinite(v)) {
              lo = std::min(lo, v);
              hi = std::max(hi, v);
            }
        }
        if (std::isfinite(cu.y.back())) {
          lo = std::min(lo, cu.y.back());
          hi = std::max(hi, cu.y.back());
        }
      }
      c.curves.push_back(std::move(cu));
    }
  }
  if (rate || spec.metric.find("rate") != std::string::npos) {
    c.y_lo = 0;
    c.y_hi = 1;
  } else if (lo <= hi) {
    const double pad = hi > lo ? (hi - lo) * 0.08 : 0.5;
    c.y_lo = lo - pad;
    c.y_hi = hi + pad;
  }
  c.min_runs = static_cast<int>(kFewRuns);
  draw_png(png, 1000, 640,
           [&](render::Renderer& rd, const render::Rect& r) { rd.draw_curves(r, c); });
}

}  // namespace panservo
