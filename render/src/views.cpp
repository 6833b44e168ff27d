// The registry of views, filled at static initialisation by PANSERVO_REGISTER_VIEW in each
// view's source file, and the "all" layout that tiles the placed views.
#include "panservo/render/views.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "renderer_impl.hpp"

namespace panservo::render {

namespace {

struct Entry {
  const View* view;
  int order;
};

// Both built on first use, so that registration from any translation unit's static
// initialisation finds them.
std::vector<Entry>& entries() {
  static std::vector<Entry> list;
  return list;
}
std::vector<const View*>& sorted() {
  static std::vector<const View*> list;
  return list;
}

}  // namespace

Renderer::Impl& View::impl(Renderer& rd) {
  return *rd.impl_;
}

void register_view(const View& v, int order) {
  std::vector<Entry>& list = entries();
  for (const Entry& e : list) {
    if (e.view->name() == v.name())
      throw std::logic_error("two views are called '" + std::string(v.name()) + "'");
    if (e.view->options_type() == v.options_type())
      throw std::logic_error("the views '" + std::string(e.view->name()) + "' and '" +
                             std::string(v.name()) + "' have the same options type");
  }
  const auto at =
      std::find_if(list.begin(), list.end(), [&](const Entry& e) { return e.order > order; });
  list.insert(at, Entry{&v, order});
  sorted().clear();
  for (const Entry& e : list) sorted().push_back(e.view);
}

const std::vector<const View*>& views() {
  return sorted();
}

const View* find_view(std::string_view name) {
  for (const View* v : views())
    if (v->name() == name) return v;
  return nullptr;
}

const View& view_named(std::string_view name) {
  if (const View* v = find_view(name)) return *v;
  throw std::invalid_argument("unknown view '" + std::string(name) + "': the known views are " +
                              view_names());
}

std::string view_names() {
  std::string out;
  for (const View* v : views()) {
    if (!out.empty()) out += ", ";
    out += v->name();
  }
  return out;
}

const View& view_with_options(const void* options_type) {
  for (const View* v : views())
    if (v->options_type() == options_type) return *v;
  throw std::invalid_argument("no registered view takes these options (the known views are " +
                              view_names() + ")");
}

std::vector<Tile> layout_all(const Rect& r, const Snapshot& s) {
  std::vector<const View*> left, top, bottom;
  for (const View* v : views()) {
    if (!v->shown(s)) continue;
    switch (v->placement().place) {
      case Place::left:
        left.push_back(v);
        break;
      case Place::right_top:
        top.push_back(v);
        break;
      case Place::right_bottom:
        bottom.push_back(v);
        break;
      case Place::none:
        break;
    }
  }
  // With two views in the top row (the image line and a camera) the right column is wider
  // and its top row taller.
  const bool wide = top.size() > 1;
  const double tw = left.empty() ? 0 : std::round(r.w * (wide ? 0.48 : 0.58));
  const double ih = top.empty() ? 0 : bottom.empty() ? r.h : std::round(r.h * (wide ? 0.40 : 0.30));
  std::vector<Tile> tiles;
  // A column of views, stacked top to bottom in equal parts (the last takes the rest).
  const auto stack = [&](const std::vector<const View*>& col, const Rect& c) {
    double y = c.y;
    for (std::size_t i = 0; i < col.size(); ++i) {
      const double h = i + 1 == col.size() ? c.y + c.h - y : std::round(c.h / col.size());
      tiles.push_back({col[i], {c.x, y, c.w, h}});
      y += h;
    }
  };
  stack(left, {r.x, r.y, tw, r.h});
  if (!top.empty()) {
    // Each view after the first takes its share of the row; the first the rest.
    const double row = r.w - tw;
    std::vector<double> w(top.size());
    double rest = row;
    for (std::size_t i = 1; i < top.size(); ++i)
      rest -= w[i] = std::round(row * top[i]->placement().share);
    w[0] = rest;
    double x = r.x + tw;
    for (std::size_t i = 0; i < top.size(); ++i) {
      tiles.push_back({top[i], {x, r.y, w[i], ih}});
      x += w[i];
    }
  }
  stack(bottom, {r.x + tw, r.y + ih, r.w - tw, r.h - ih});
  return tiles;
}

Rect tile_of(const std::vector<Tile>& tiles, const View& v) {
  for (const Tile& t : tiles)
    if (t.view == &v) return t.rect;
  return {};
}

void draw_tiles(Renderer& rd, const std::vector<Tile>& tiles, const Snapshot& s,
                const ViewOptions& o) {
  for (const Tile& t : tiles) t.view->draw(rd, t.rect, s, o);
}

void draw_all(Renderer& rd, const Rect& r, const Snapshot& s, const ViewOptions& o) {
  draw_tiles(rd, layout_all(r, s), s, o);
}

}  // namespace panservo::render
