// A sweep's figures drawn headless from its cells.csv (docs/sweeps.md, "Figures"): a heatmap
// of a metric over two grid keys, curves of a metric against one key.
#pragma once

#include <string>
#include <vector>

namespace panservo {

// cells.csv read back: its header and its rows as text.
struct CellsTable {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const;  // -1 when absent
};
CellsTable read_cells_csv(const std::string& path);

struct HeatmapSpec {
  std::string metric = "success_rate", x, y;  // x, y empty: the first two grid keys
};
struct PlotSpec {
  std::string metric = "success_rate", x, curves;  // curves: a grid key, one curve per value
};
struct Series {
  std::string name;
  CellsTable cells;
};

// Writes the PNG (1000x720); throws std::invalid_argument for an unknown key or metric and
// std::runtime_error when there is no EGL display or the file cannot be written. `grid_keys`:
// the grid's keys in order; `runs_per_cell`: what a complete cell holds (fewer: hatched).
void write_heatmap(const std::string& png, const CellsTable& cells,
                   const std::vector<std::string>& grid_keys, HeatmapSpec spec, int runs_per_cell,
                   const std::string& title);
void write_curves(const std::string& png, const std::vector<Series>& series,
                  const std::vector<std::string>& grid_keys, PlotSpec spec,
                  const std::string& title);

// A basin map (panservo basin): starts over a grid of the task plane, nx x ny values of p1 and
// p2, coloured by outcome (0 converged, 1 landmark lost, 2 not settled, -1 not a start: outside
// V or above the phi limit) and by settling time (NaN when not converged); two panels.
void write_basin(const std::string& png, const std::vector<double>& p1s,
                 const std::vector<double>& p2s, const std::vector<double>& outcome,
                 const std::vector<double>& settling, const std::string& title);

// "METRIC[:X,Y]" and "METRIC:X[,CURVES]" as the options give them.
HeatmapSpec parse_heatmap_spec(const std::string& s);
PlotSpec parse_plot_spec(const std::string& s);

}  // namespace panservo
