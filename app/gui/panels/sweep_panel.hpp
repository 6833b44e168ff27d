// The Sweep panel (a sweep of lane 1's scene over up to two keys on a thread of its own, its
// heatmap, a click loading a cell into the sliders and its worst run into the views) and the
// task view's basin overlay (docs/gui.md, "Sweeps and basin maps").
#pragma once

#include <string>
#include <vector>

#include "../sweep_ui.hpp"
#include "panel.hpp"

namespace panservo::gui {

class SweepPanel : public Panel {
 public:
  bool open() const { return u_.open; }
  void show(bool on) { u_.open = on; }
  // A sweep of lane 1's scene over grid specs ("controller.k0=1:8:3", at most two) with
  // `starts` starts and `seeds` seeds, as the Run button starts it (false and a message when
  // refused).
  bool run(PanelContext& c, const std::vector<std::string>& axes, int starts, int seeds, int seed);
  void cancel() { u_.job.cancel(); }
  // The heatmap's metric by name (success_rate, lost_rate, settling_median, final_error,
  // effort); false when there is none of that name.
  bool set_metric(const std::string& name, MessageLog& log);
  // The centre of the heatmap's cell (ix along axis 1, iy along axis 2) as drawn in the last
  // frame, in ImGui's coordinates; false when there is no such cell on screen.
  bool cell_centre(int ix, int iy, float* x, float* y) const;
  // Loads a cell of the finished sweep: its values into the sliders, its worst run into the
  // views (as clicking the cell does).
  void load_cell(PanelContext& c, long cell);

  // The basin overlay on or off (key B).
  bool basin_on() const { return u_.basin_on; }
  void set_basin(PanelContext& c, bool on);
  // Once per frame, after the panels: a fresh map when the parameters have not moved for half
  // a second (or at once when forced), the running one cancelled when they move again.
  void basin_update(PanelContext& c, bool force);
  // What the task view draws: the last map, or while the first is computed a note saying so;
  // null when the overlay is off.
  const render::BasinOverlay* overlay_shown();
  // Blocks until the sweep ("sweep") or a fresh basin map ("basin") is done (scripts' wait);
  // false on time-out.
  bool wait_for(PanelContext& c, const std::string& what, double timeout_s);

  // As a panel (registered as kName): key B, the Sweep window, the basin label for the exit line.
  static constexpr const char* kName = "sweep";
  void keys(PanelContext& c) override;
  void draw(PanelContext& c) override;
  std::string summary() const override;
  bool working() const override { return u_.job.busy() || u_.basin_job.busy(); }

 private:
  void poll_sweep(MessageLog& log);
  void heatmap(PanelContext& c);
  void basin_controls(PanelContext& c);
  void start_basin(const LaneView& l);
  void finish_basin(BasinJob::Result r);

  SweepUi u_;
  render::BasinOverlay shown_;  // overlay_shown()'s while there is no map yet (a note)
};

}  // namespace panservo::gui
