// Screen geometry shared by every view: rectangles of the framebuffer, colours, and the task
// view's transform between world metres and pixels.
#pragma once

#include <cstdint>

#include "panservo/core/types.hpp"

namespace panservo::render {

// RGBA, each channel in [0, 1].
struct Color {
  float r = 0, g = 0, b = 0, a = 1;
  Color with_alpha(float alpha) const { return {r, g, b, alpha}; }
};

// A rectangle of the framebuffer in pixels, origin at the framebuffer's top-left corner, y down
// (the convention of window systems and Dear ImGui). Pixel (i, j) covers [i, i+1) x [j, j+1).
struct Rect {
  double x = 0, y = 0, w = 0, h = 0;
  bool contains(const Vec2& px) const {
    return px.x() >= x && px.x() < x + w && px.y() >= y && px.y() < y + h;
  }
  Vec2 centre() const { return {x + w / 2, y + h / 2}; }
};

// The task view's camera: the world point at the centre of the view rectangle and the size of
// one pixel in metres. World x goes right and world y up, with equal scales (equal axes).
struct ViewTransform {
  Vec2 centre{0.0, -1.5};  // world point at the rectangle's centre [m]
  double m_per_px = 0.01;  // metres per pixel

  // Pixel coordinates (framebuffer, top-left origin, as Rect) of world point w drawn into r.
  Vec2 world_to_pixel(const Rect& r, const Vec2& w) const {
    return {r.x + r.w / 2 + (w.x() - centre.x()) / m_per_px,
            r.y + r.h / 2 - (w.y() - centre.y()) / m_per_px};
  }
  // The world point under pixel coordinates px of a view drawn into r.
  Vec2 pixel_to_world(const Rect& r, const Vec2& px) const {
    return {centre.x() + (px.x() - r.x - r.w / 2) * m_per_px,
            centre.y() - (px.y() - r.y - r.h / 2) * m_per_px};
  }
  // Moves the view by a drag of d pixels (the world follows the pointer).
  void pan_pixels(const Vec2& d) {
    centre.x() -= d.x() * m_per_px;
    centre.y() += d.y() * m_per_px;
  }
  // Zooms by `factor` (> 1 magnifies) keeping the world point under pixel px fixed.
  void zoom_about(const Rect& r, const Vec2& px, double factor);
  // The smallest view that shows the box [lo, hi] with `margin_px` pixels around it.
  static ViewTransform fit(const Rect& r, const Vec2& lo, const Vec2& hi, double margin_px = 24);
};

}  // namespace panservo::render
