#include "panels.hpp"

#include "../gui_app.hpp"
#include "panservo/core/capabilities.hpp"

namespace panservo::gui {

std::span<const CapabilityPanel> capability_panels() {
  static const CapabilityPanel kPanels[] = {
      {"trace", [](RobotBackend&) { return true; }, &GuiApp::trace_panel},
      {"timeline", [](RobotBackend& b) { return b.timeline() != nullptr; },
       &GuiApp::timeline_panel},
      {"camera", [](RobotBackend& b) { return b.camera() != nullptr; }, &GuiApp::camera_panel},
      {"live link", [](RobotBackend& b) { return b.live_link() != nullptr; }, &GuiApp::link_panel},
  };
  return kPanels;
}

}  // namespace panservo::gui
