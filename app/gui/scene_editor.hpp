// The scene editor, the only way the UI changes the scene: every parameter change (controls,
// scripts, drags in the task view) is checked here against the parameter table and the visible
// set V, applied to the UI's copy of each lane's scene and sent to the simulation thread as a
// named request (requests.hpp); a change that needs the lanes made again (the seed, a sweep's
// cell) is a restart, which the window does after the panel that asked.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lanes.hpp"
#include "panservo/core/params.hpp"

namespace panservo::gui {

class SceneEditor {
 public:
  struct Hooks {
    std::function<void()> controller;  // the controller changed (gains to a live robot)
    std::function<void()> changed;     // any change (the prediction is stale)
  };
  // `base` is the scene as opened, from which the lanes are made.
  SceneEditor(Scene& base, std::vector<LaneView>& lanes, SimThread& sim, double upsilon2,
              Hooks hooks);

  // Each returns why it refused, or empty when it applied the change.
  // A live table entry, every lane (a choice: lane 1's only, the others compare against it).
  // `settled` is false while a slider of the NF is dragged: Upsilon2 is estimated once it
  // settles.
  std::string set(std::string_view key, double value, bool settled = true);
  // Comparison lane i's own orientation or NF kind.
  std::string set_lane(int lane, std::string_view key, double value);
  std::string set_goal(const Vec3& z, bool settled);
  // Lane 1's start (all lanes start there, and so does the scene); the run restarts from it.
  std::string set_start(const BodyState& x);
  // A hand on lane 1's robot at a world point (nullopt: let go).
  void shove(const std::optional<Vec2>& target);
  // Every lane back to t = 0.
  void reset();
  // A drag of an NF slider or the goal ended: Upsilon2 is estimated again.
  void settle_nf() { nf_changed(true); }

  // The last estimate of Upsilon2 for lane 1's NF.
  double upsilon2() const { return upsilon2_; }

  // The scene as opened with lane 1's edits (its NF, controller and start).
  Scene edited_base() const;
  // The lanes made again from `base` (after the asking panel's draw); `reframe`: the views
  // frame what was loaded.
  void restart(Scene base, bool reframe);
  struct Restart {
    Scene base;
    bool reframe = false;
  };
  std::optional<Restart> take_restart() { return std::exchange(restart_, std::nullopt); }

 private:
  void controller_changed();
  void nf_changed(bool settled);

  Scene& base_;
  std::vector<LaneView>& lanes_;
  SimThread& sim_;
  double upsilon2_;
  Hooks hooks_;
  std::optional<Restart> restart_;
};

}  // namespace panservo::gui
