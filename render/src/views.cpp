// The registry of views: a list, in the order of the "all" layout.
#include "panservo/render/views.hpp"

#include <stdexcept>

#include "renderer_impl.hpp"

namespace panservo::render {

Renderer::Impl& View::impl(Renderer& rd) {
  return *rd.impl_;
}

const std::vector<const View*>& views() {
  static const std::vector<const View*> list = {&task_view(), &image_view(), &plots_view(),
                                                &camera_view()};
  return list;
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

}  // namespace panservo::render
