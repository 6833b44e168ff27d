// What the UI keeps of each compared configuration (a lane): its scene as the UI edits it, the
// newest samples from the simulation thread, and its prediction. GuiApp owns them; panels read
// them (panels/panel.hpp) and change a scene only through the SceneEditor.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "panservo/render/snapshot.hpp"
#include "panservo/scene/scene.hpp"
#include "sim_thread.hpp"

namespace panservo::gui {

// A lane's predicted run (the "ghost"): the closed loop run ahead with its parameters.
struct Prediction {
  std::vector<Sample> samples;
  bool coarse = false;  // the drag preview (the ideal plant at a coarser step)
  std::string why;      // why it stops short of the horizon (empty: it does not)
  std::string plant;    // the plant that predicted
  int saturated = 0;    // predicted ticks on which a command hits a limit
  long steps = 0;       // predicted ticks
};

// One compared configuration as the UI sees it.
struct LaneView {
  std::string label;
  Scene scene;  // the UI's copy of its parameters
  LaneState state;
  render::Snapshot snap;
  std::vector<RunEvent> events;  // this run's saturations, landmark losses, eta rises
  std::vector<std::pair<double, double>> saturated;  // this run's saturated intervals [s]
  Prediction ghost;
};

}  // namespace panservo::gui
