// Figures of a sweep (docs/sweeps.md): a metric over two grid keys as a heatmap, and a metric
// against one key as curves with intervals. Drawn by Renderer::draw_heatmap / draw_curves.
#pragma once

#include <string>
#include <vector>

namespace panservo::render {

struct HeatmapChart {
  std::string title, x_key, y_key, metric;
  std::vector<std::string> x_values, y_values;  // the axes' values, as tick labels
  std::vector<double> value;                    // value[iy * nx + ix]; NaN: nothing to show
  std::vector<int> runs;                        // distinct runs of each cell, same layout
  int min_runs = 1;                             // cells with fewer runs are hatched
  double lo = 0, hi = 1;                        // the colour bar's range
  // Non-empty: each value is the index of a category, drawn in its colour with a legend
  // instead of the colour bar.
  struct Category {
    std::string name;
    float r, g, b;
  };
  std::vector<Category> categories;
};

struct CurveChart {
  std::string title, x_key, metric;
  struct Curve {
    std::string name;
    std::vector<double> x, y, lo, hi;  // lo/hi: an interval per point (empty: none)
    std::vector<char> few;             // per point: too few distinct runs, drawn hollow
  };
  std::vector<Curve> curves;
  int min_runs = 0;  // for the legend's note on hollow points
  double y_lo = 0, y_hi = 1;
};

// The colour of t in [0, 1] on a perceptually even map (dark blue, teal, green, yellow).
struct Rgb {
  float r, g, b;
};
Rgb chart_colour(double t);

}  // namespace panservo::render
