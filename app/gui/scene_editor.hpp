// The scene editor: every parameter change from the UI (controls, scripts, drags in the task
// view) is checked here against the parameter table and the visible set V, applied to the UI's
// copy of each lane's scene and sent to the simulation thread as a named request (requests.hpp).
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "panservo/core/params.hpp"
#include "sim_thread.hpp"

namespace panservo::gui {

struct LaneView;

class SceneEditor {
 public:
  struct Hooks {
    std::function<void()> controller;  // the controller changed (gains to a live robot)
    std::function<void()> changed;     // any change (the prediction is stale)
  };
  SceneEditor(std::vector<LaneView>& lanes, SimThread& sim, double upsilon2, Hooks hooks);

  // Each returns why it refused, or empty when it applied the change.
  // A live table entry, every lane (a choice: lane 1's only, the others compare against it).
  // `settled` is false while a slider of the NF is dragged: Upsilon2 is estimated once it
  // settles.
  std::string set(std::string_view key, double value, bool settled = true);
  // Comparison lane i's own orientation or NF kind.
  std::string set_lane(int lane, std::string_view key, double value);
  std::string set_goal(const Vec3& z, bool settled);
  // Lane 1's start (all lanes start there); the run restarts from it.
  std::string set_start(const BodyState& x);
  // Every lane back to t = 0.
  void reset();
  // A drag of an NF slider or the goal ended: Upsilon2 is estimated again.
  void settle_nf() { nf_changed(true); }

  // The last estimate of Upsilon2 for lane 1's NF.
  double upsilon2() const { return upsilon2_; }

 private:
  void controller_changed();
  void nf_changed(bool settled);

  std::vector<LaneView>& lanes_;
  SimThread& sim_;
  double upsilon2_;
  Hooks hooks_;
};

}  // namespace panservo::gui
