// The views a Renderer draws, as registered parts: each view is one source file with its own
// options type and one draw entry, registered there with PANSERVO_REGISTER_VIEW. `panservo
// render --view NAME`, the "all" layout and the GUI find views in the same registry
// (docs/rendering.md, "Views").
#pragma once

#include <any>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "panservo/render/renderer.hpp"

namespace panservo::render {

// Options for any set of views: at most one value of each options type (TaskViewOptions,
// PlotOptions, ...); a view reads the value of its own type, or that type's defaults when the
// set holds none.
class ViewOptions {
 public:
  ViewOptions() = default;
  template <class... O>
  explicit ViewOptions(O... o) {
    (set(std::move(o)), ...);
  }
  // The value of type O, added with O's defaults when missing.
  template <class O>
  O& get() {
    if (O* p = find<O>()) return *p;
    values_.emplace_back(O{});
    return *std::any_cast<O>(&values_.back());
  }
  // The value of type O, or O's defaults.
  template <class O>
  const O& get() const {
    if (const O* p = find<O>()) return *p;
    static const O defaults{};
    return defaults;
  }
  template <class O>
  ViewOptions& set(O o) {
    get<O>() = std::move(o);
    return *this;
  }

 private:
  template <class O>
  const O* find() const {
    for (const std::any& a : values_)
      if (const O* p = std::any_cast<O>(&a)) return p;
    return nullptr;
  }
  template <class O>
  O* find() {
    return const_cast<O*>(std::as_const(*this).find<O>());
  }
  std::vector<std::any> values_;
};

// Where a view goes in the "all" layout (layout_all): the left column, the top row of the
// right column (side by side, in registry order; each view after the first takes `share` of
// the row's width, the first the rest), the rest of the right column, or not in it.
enum class Place { none, left, right_top, right_bottom };
struct Placement {
  Place place = Place::none;
  double share = 0;  // right_top views after the first: their fraction of the row's width
};

class View {
 public:
  virtual ~View() = default;
  virtual std::string_view name() const = 0;         // "task", "image", "plots", "camera"
  virtual std::string_view description() const = 0;  // one line
  virtual Placement placement() const { return {}; }
  // Whether the "all" layout gives s a tile of this view (the camera view: only with a camera).
  virtual bool shown(const Snapshot& /*s*/) const { return true; }
  // Draws s into r of the frame rd has begun (Renderer::begin_frame), with o's value of the
  // view's options type: the one draw path of every view.
  virtual void draw(Renderer& rd, const Rect& r, const Snapshot& s, const ViewOptions& o) const = 0;
  // The address that names the view's options type (options_key<O>()).
  virtual const void* options_type() const = 0;

 protected:
  // The renderer's canvas, font and level-set layer, for the views in render/.
  static Renderer::Impl& impl(Renderer& rd);
};

// A name for options type O, the same in every translation unit.
template <class O>
const void* options_key() {
  static const char key = 0;
  return &key;
}

// A view whose options are of type Options: it implements paint, and is drawn from a
// ViewOptions (View::draw) or from its options alone (draw(renderer, rect, snapshot, options)).
template <class Options>
class ViewOf : public View {
 public:
  void draw(Renderer& rd, const Rect& r, const Snapshot& s, const ViewOptions& o) const final {
    paint(rd, r, s, o.get<Options>());
  }
  void draw(Renderer& rd, const Rect& r, const Snapshot& s, const Options& o) const {
    paint(rd, r, s, o);
  }
  const void* options_type() const final { return options_key<Options>(); }

 protected:
  virtual void paint(Renderer& rd, const Rect& r, const Snapshot& s, const Options& o) const = 0;
};

// Adds v to the registry, in the place `order` gives it among the others (lower first; the
// order of `views()`, the names' list and the "all" layout's top row). v must outlive every
// use of the registry (a static). Throws std::logic_error for a second view of a name or of an
// options type.
void register_view(const View& v, int order);

// Registers one instance of the view class V (default-constructible) at static initialisation,
// from V's own source file: PANSERVO_REGISTER_VIEW(TaskView, 10);
template <class V>
struct ViewRegistrar {
  explicit ViewRegistrar(int order) {
    static const V v;
    register_view(v, order);
  }
};
#define PANSERVO_REGISTER_VIEW(V, order) \
  static const ::panservo::render::ViewRegistrar<V> panservo_view_registrar_##V(order)

// The registered views, by order: task, image, plots, camera.
const std::vector<const View*>& views();
// The view called `name`, or null.
const View* find_view(std::string_view name);
// The view called `name`; throws std::invalid_argument naming the known views.
const View& view_named(std::string_view name);
// The known names, e.g. "task, image, plots, camera".
std::string view_names();

// The view whose options are of type O; throws std::invalid_argument when none is registered.
const View& view_with_options(const void* options_type);
template <class O>
const ViewOf<O>& view_for() {
  return static_cast<const ViewOf<O>&>(view_with_options(options_key<O>()));
}
// Draws s into r with the view whose options type is O (as the GUI places its views).
template <class O>
void draw(Renderer& rd, const Rect& r, const Snapshot& s, const O& o) {
  static_assert(!std::is_same_v<O, ViewOptions>, "a ViewOptions: View::draw or draw_all");
  view_for<O>().draw(rd, r, s, o);
}

// A view placed in a rectangle.
struct Tile {
  const View* view = nullptr;
  Rect rect;
};
// The "all" layout of r for s: every registered view that is placed and shown(s), in
// registry order.
std::vector<Tile> layout_all(const Rect& r, const Snapshot& s);
// The rectangle of view v in `tiles`; empty (all zero) when v has none.
Rect tile_of(const std::vector<Tile>& tiles, const View& v);
// The tile of the view whose options are of type O in layout_all(r, s) (empty when none).
template <class O>
Rect tile_for(const Rect& r, const Snapshot& s) {
  return tile_of(layout_all(r, s), view_for<O>());
}
// Draws every tile of s with o, in order.
void draw_tiles(Renderer& rd, const std::vector<Tile>& tiles, const Snapshot& s,
                const ViewOptions& o);
// draw_tiles of layout_all(r, s): `panservo render --view all`.
void draw_all(Renderer& rd, const Rect& r, const Snapshot& s, const ViewOptions& o);

}  // namespace panservo::render
