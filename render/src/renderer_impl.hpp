// What the views share through the Renderer: the canvas with its font, the level-set layer and
// a few panel helpers. One source file per view (task_view.cpp, image_view.cpp, ...), each
// registering itself (views.hpp).
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "canvas.hpp"
#include "levelset.hpp"
#include "panservo/render/renderer.hpp"
#include "panservo/render/views.hpp"

namespace panservo::render {

struct Renderer::Impl {
  Impl();
  Canvas canvas;
  LevelSetLayer levels;
  std::shared_ptr<struct CameraTexture> camera;  // camera_view.cpp, made on first use
  int fb_w = 1, fb_h = 1;
  bool recording = false;
  FrameLayout layout;  // the frame's, while recording (Renderer::record_layout)

  // Clips to r and fills it white, with a title at the top left when not null.
  void panel(const Rect& r, const char* title);
  // Line swatches with names in a box at the top left (or right) of r; returns the box.
  Rect legend(const Rect& r, const std::vector<std::pair<std::string, Color>>& items, bool right);
  // The one-pixel border every view ends with.
  void border(const Rect& r);
};

inline bool finite2(const Vec2& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y());
}

}  // namespace panservo::render
