// The views a Renderer draws, found by name: `panservo render --view NAME` and the GUI use the
// same list (docs/rendering.md, "Views").
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "panservo/render/renderer.hpp"

namespace panservo::render {

// The options of every view; each view reads its own member.
struct ViewOptions {
  TaskViewOptions task;
  ImageViewOptions image;
  PlotOptions plots;
};

class View {
 public:
  virtual ~View() = default;
  virtual std::string_view name() const = 0;         // "task", "image", "plots"
  virtual std::string_view description() const = 0;  // one line
  // Draws s into r of the frame rd has begun (Renderer::begin_frame).
  virtual void draw(Renderer& rd, const Rect& r, const Snapshot& s, const ViewOptions& o) const = 0;

 protected:
  // The renderer's canvas, font and level-set layer, for the views in render/.
  static Renderer::Impl& impl(Renderer& rd);
};

// The registered views, in the order of the "all" layout: task, image, plots.
const std::vector<const View*>& views();
// The view called `name`, or null.
const View* find_view(std::string_view name);
// The view called `name`; throws std::invalid_argument naming the known views.
const View& view_named(std::string_view name);
// The known names, e.g. "task, image, plots".
std::string view_names();

}  // namespace panservo::render
