#include <algorithm>
#include <cmath>

#include "panservo/render/view.hpp"

namespace panservo::render {

void ViewTransform::zoom_about(const Rect& r, const Vec2& px, double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) return;
  const Vec2 w = pixel_to_world(r, px);
  m_per_px = std::clamp(m_per_px / factor, 1e-7, 1e3);
  // Keep w under px: centre = w - (px - rect centre) * m_per_px, with y flipped.
  centre.x() = w.x() - (px.x() - r.x - r.w / 2) * m_per_px;
  centre.y() = w.y() + (px.y() - r.y - r.h / 2) * m_per_px;
}

ViewTransform ViewTransform::fit(const Rect& r, const Vec2& lo, const Vec2& hi, double margin_px) {
  ViewTransform v;
  v.centre = (lo + hi) / 2;
  const double w = std::max(1.0, r.w - 2 * margin_px), h = std::max(1.0, r.h - 2 * margin_px);
  const double sx = std::max(hi.x() - lo.x(), 1e-6) / w, sy = std::max(hi.y() - lo.y(), 1e-6) / h;
  v.m_per_px = std::max(sx, sy);
  return v;
}

}  // namespace panservo::render
