// The Sweep panel's and the basin overlay's state (app/gui/panels/sweep_panel.cpp): the
// panel's fields, the background sweeps, and what they gave, reduced per cell.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "panservo/app/basin.hpp"
#include "panservo/render/renderer.hpp"
#include "sweep_job.hpp"

namespace panservo::gui {

// One grid axis as the panel edits it.
struct SweepAxisUi {
  int key = -1;  // index into SweepUi::keys; -1: none (the second axis only)
  double lo = 1, hi = 2;
  int n = 3;
  bool log = false;
};

// One cell of a finished sweep, reduced from its runs (docs/sweeps.md, "Cells").
struct SweepCell {
  std::vector<std::pair<std::string, double>> values;  // the cell's keys
  int runs = 0, converged = 0, lost = 0;
  int distinct = 0;  // distinct runs (distinct_runs): fewer than kFewRuns are marked
  double settling_median = 0, worst_error = 0, mean_effort = 0;  // NaN: none
  int worst = -1;  // index in the result's runs of the run with the largest final_error
};

struct SweepUi {
  bool open = false;
  std::vector<std::string> keys;  // every number or choice a sweep accepts (parse_grid_axis)
  SweepAxisUi axis[2];
  int starts = 4, seeds = 1, seed = 0;
  int metric = 0;  // kMetrics in sweep_panel.cpp
  SweepJob job;
  std::optional<SweepJob::Result> result;
  std::vector<SweepCell> cells;
  int nx = 0, ny = 0;  // cells along axis 1 and axis 2 (1 without a second axis)
  std::string error;
  long selected = -1;  // the cell whose values were loaded
  std::string loaded;  // what loading it did
  // The heatmap as drawn in the last frame (ImGui's coordinates), for scripted clicks.
  bool heat_drawn = false;
  float heat_x = 0, heat_y = 0, cell_w = 0, cell_h = 0;

  // The basin overlay.
  bool basin_on = false;
  int basin_grid = 1;  // kBasinGrids in sweep_panel.cpp
  // The maps' runs, reused while their parameters do not change; before the job, whose thread
  // (joined when the job goes) uses them.
  RunCache basin_runs;
  BasinJob basin_job;      // its coarse grid's map first, then the whole one
  std::string wanted_sig;  // the current parameters (what a fresh overlay is computed for)
  double wanted_since = 0;
  bool recompute = false;  // the user asked for it (the robot's heading now)
  struct Pending {
    std::string sig;
    std::string what;  // the label's " for <gains>\nat theta ..., alpha ... rad"
  } pending;
  bool have_overlay = false;
  bool refining = false;  // the overlay is the coarse grid's map; the whole one follows
  std::string overlay_sig;
  render::BasinOverlay overlay;
  std::string basin_status;  // computing ..., or the last error
};

}  // namespace panservo::gui
