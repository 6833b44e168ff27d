// The camera's latest frame as a texture, with each detected marker's outline, id and the y it
// gives, and LOST when the frame is not valid: drawn beside the image line (views_panel.cpp)
// and in the camera section's large window (camera_panel.cpp).
#pragma once

#include <memory>

#include "panservo/core/camera_frame.hpp"

namespace panservo::gui {

class CameraImage {
 public:
  CameraImage();
  ~CameraImage();
  // Into the current ImGui window, as large as its region allows (needs a GL context); null:
  // no frame yet. Lane 1's snapshot holds the camera's latest frame (GuiApp::pull).
  void draw(const CameraFrame* frame);

 private:
  struct State;
  std::unique_ptr<State> st_;
};

}  // namespace panservo::gui
