#include "panservo/render/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "panservo/render/style.hpp"
#include "panservo/scene/locate.hpp"
#include "renderer_impl.hpp"

namespace panservo::render {

using namespace style;

namespace {

// The bundled copy in the data folder (locate.hpp), else Debian's fonts-dejavu-core.
std::string find_font() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path data = panservo::data_dir();
  if (!data.empty() && fs::exists(data / "fonts" / "DejaVuSans.ttf", ec))
    return (data / "fonts" / "DejaVuSans.ttf").string();
  const fs::path system = PANSERVO_SYSTEM_FONT;
  if (fs::exists(system, ec)) return system.string();
  throw RenderError("cannot find the font DejaVuSans.ttf (looked in " +
                    (data.empty() ? std::string("no data folder") : (data / "fonts").string()) +
                    " and for " + system.string() +
                    "): install fonts-dejavu-core, or set PANSERVO_ASSETS_DIR to a folder with "
                    "fonts/DejaVuSans.ttf");
}

}  // namespace

Renderer::Impl::Impl() : canvas(find_font()) {}

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

long Renderer::level_set_updates() const {
  return impl_->levels.updates();
}
long Renderer::level_set_evaluations() const {
  return impl_->levels.evaluations();
}

void Renderer::begin_frame(int fb_w, int fb_h, bool clear) {
  impl_->fb_w = std::max(1, fb_w);
  impl_->fb_h = std::max(1, fb_h);
  glViewport(0, 0, impl_->fb_w, impl_->fb_h);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  if (clear) {
    glClearColor(kBackground.r, kBackground.g, kBackground.b, 1);
    glClear(GL_COLOR_BUFFER_BIT);
  }
  impl_->canvas.begin(impl_->fb_w, impl_->fb_h);
  impl_->layout = FrameLayout{};
}

void Renderer::record_layout(bool on) {
  impl_->recording = on;
  impl_->canvas.record(on ? &impl_->layout : nullptr);
}

const FrameLayout& Renderer::layout() const {
  return impl_->layout;
}

namespace {

// The overlap of a and b shrunk by `slack` on each side.
bool overlap(const Rect& a, const Rect& b, double slack) {
  return a.x + slack < b.x + b.w - slack && b.x + slack < a.x + a.w - slack &&
         a.y + slack < b.y + b.h - slack && b.y + slack < a.y + a.h - slack;
}

bool inside(const Rect& a, const Rect& outer, double slack) {
  return a.x >= outer.x - slack && a.y >= outer.y - slack &&
         a.x + a.w <= outer.x + outer.w + slack && a.y + a.h <= outer.y + outer.h + slack;
}

std::string describe(const LayoutBox& b) {
  return format("\"%s\" at (%.0f, %.0f) %.0fx%.0f", b.what.c_str(), b.box.x, b.box.y, b.box.w,
                b.box.h);
}

}  // namespace

std::vector<std::string> layout_problems(const FrameLayout& l, double slack) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < l.texts.size(); ++i) {
    const LayoutBox& a = l.texts[i];
    if (!inside(a.box, a.clip, slack))
      out.push_back(describe(a) + " is cut by its view " +
                    format("(%.0f, %.0f) %.0fx%.0f", a.clip.x, a.clip.y, a.clip.w, a.clip.h));
    for (std::size_t j = i + 1; j < l.texts.size(); ++j)
      if (overlap(a.box, l.texts[j].box, slack))
        out.push_back(describe(a) + " overlaps " + describe(l.texts[j]));
    for (const LayoutBox& k : l.keepout)
      if (overlap(a.box, k.box, slack)) out.push_back(describe(a) + " is over the " + k.what);
    for (const LayoutBox& f : l.frames)
      if (overlap(a.box, f.box, slack) && !inside(a.box, f.box, slack))
        out.push_back(describe(a) + " runs across the " + f.what);
  }
  return out;
}

void Renderer::end_frame() {
  impl_->canvas.clip_none();
  glViewport(0, 0, impl_->fb_w, impl_->fb_h);
}

void Renderer::Impl::panel(const Rect& r, const char* title) {
  canvas.clip(r);
  canvas.fill_rect(r, kPanel);
  if (title)
    canvas.text({r.x + 10, r.y + 8}, title, FontSize::large, kText, Align::left, VAlign::top);
}

Rect Renderer::Impl::legend(const Rect& r, const std::vector<std::pair<std::string, Color>>& items,
                            bool right) {
  if (items.empty()) return {r.x, r.y, 0, 0};
  float w = 0;
  for (const auto& it : items) w = std::max(w, canvas.text_width(it.first, FontSize::small));
  const double lh = canvas.line_height(FontSize::small) + 2;
  const double bw = w + 36, bh = lh * static_cast<double>(items.size()) + 8;
  const double x = right ? r.x + r.w - bw - 8 : r.x + 8;
  const Rect box{x, r.y + 8, bw, bh};
  canvas.fill_rect(box, Color{1, 1, 1, 0.85f});
  canvas.stroke_rect(box, 1, kBorder);
  double y = box.y + 4 + lh / 2;
  for (const auto& [name, c] : items) {
    canvas.line({box.x + 6, y}, {box.x + 24, y}, 2.5f, c);
    canvas.text({box.x + 30, y}, name, FontSize::small, kText, Align::left, VAlign::middle);
    y += lh;
  }
  return box;
}

void Renderer::Impl::border(const Rect& r) {
  canvas.stroke_rect({r.x + 0.5, r.y + 0.5, r.w - 1, r.h - 1}, 1, kBorder);
}

}  // namespace panservo::render
