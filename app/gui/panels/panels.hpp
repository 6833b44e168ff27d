// Panels that appear when lane 1's back-end has a capability (core/capabilities.hpp): each is
// registered here with the test for its capability, and the GUI shows those that apply.
#pragma once

#include <span>

#include "panservo/core/backend.hpp"

namespace panservo::gui {

class GuiApp;

struct CapabilityPanel {
  const char* name;
  bool (*applies)(RobotBackend& b);
  void (GuiApp::*draw)();
};

// In drawing order: the trace (every back-end), the timeline, the live link, the camera (its
// own window).
std::span<const CapabilityPanel> capability_panels();

}  // namespace panservo::gui
