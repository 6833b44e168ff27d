// Text placed by its measured extents (Canvas::text_box): a view keeps the rectangles its
// labels and marks already cover, and a label goes to the first of its candidate places that is
// inside the view and free, or is left out (issue 21: labels that never collide or clip).
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "canvas.hpp"

namespace panservo::render {

class Labels {
 public:
  // Labels stay `inset` pixels inside `bounds`.
  Labels(Canvas& cv, const Rect& bounds, double inset = 2)
      : cv_(cv),
        bounds_{bounds.x + inset, bounds.y + inset, bounds.w - 2 * inset, bounds.h - 2 * inset} {}

  // Marks r as covered (a colour bar, a legend, the robot).
  void take(const Rect& r) { taken_.push_back(r); }
  bool inside(const Rect& b) const {
    return b.x >= bounds_.x && b.y >= bounds_.y && b.x + b.w <= bounds_.x + bounds_.w &&
           b.y + b.h <= bounds_.y + bounds_.h;
  }
  // Inside the bounds and clear of everything taken by `gap` pixels.
  bool free(const Rect& b, double gap = 2) const {
    if (!inside(b)) return false;
    return std::none_of(taken_.begin(), taken_.end(), [&](const Rect& t) {
      return b.x < t.x + t.w + gap && t.x < b.x + b.w + gap && b.y < t.y + t.h + gap &&
             t.y < b.y + b.h + gap;
    });
  }

  struct Spot {
    Vec2 pos;
    Align align = Align::left;
    VAlign valign = VAlign::baseline;
  };
  // Draws `text` at the first free spot, moved sideways into the bounds when it sticks out
  // (when `slide`); false when no spot is free (nothing drawn).
  bool place(std::string_view text, FontSize size, const Color& c, const std::vector<Spot>& spots,
             bool slide = true) {
    for (Spot s : spots) {
      Rect b = cv_.text_box(s.pos, text, size, s.align, s.valign);
      if (slide) {
        const double dx =
            std::max(0.0, bounds_.x - b.x) - std::max(0.0, b.x + b.w - (bounds_.x + bounds_.w));
        s.pos.x() += dx;
        b.x += dx;
      }
      if (!free(b)) continue;
      cv_.text(s.pos, text, size, c, s.align, s.valign);
      take(b);
      return true;
    }
    return false;
  }
  // Draws `text` at pos and takes its box, whether free or not (a label placed by the layout
  // itself: the title, the axis names).
  Rect put(const Vec2& pos, std::string_view text, FontSize size, const Color& c,
           Align align = Align::left, VAlign valign = VAlign::baseline) {
    const Rect b = cv_.text_box(pos, text, size, align, valign);
    cv_.text(pos, text, size, c, align, valign);
    take(b);
    return b;
  }

  // Words of `text` in lines no wider than `width` pixels (a word wider than that alone).
  std::vector<std::string> wrap(const std::string& text, FontSize size, double width) const {
    std::vector<std::string> lines;
    std::string line;
    for (std::size_t a = 0; a <= text.size();) {
      std::size_t b = text.find(' ', a);
      if (b == std::string::npos) b = text.size();
      const std::string word = text.substr(a, b - a);
      a = b + 1;
      if (word.empty()) continue;
      const std::string longer = line.empty() ? word : line + " " + word;
      if (!line.empty() && cv_.text_width(longer, size) > width) {
        lines.push_back(line);
        line = word;
      } else {
        line = longer;
      }
    }
    if (!line.empty()) lines.push_back(line);
    return lines;
  }

  const Rect& bounds() const { return bounds_; }
  Canvas& canvas() { return cv_; }

 private:
  Canvas& cv_;
  Rect bounds_;
  std::vector<Rect> taken_;
};

// The box around a polygon's points [px].
inline Rect bounding_box(const std::vector<Vec2>& pts) {
  if (pts.empty()) return {};
  double x0 = pts[0].x(), y0 = pts[0].y(), x1 = x0, y1 = y0;
  for (const Vec2& p : pts) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace panservo::render
