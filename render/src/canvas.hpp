// Immediate-mode 2D drawing in framebuffer pixels (top-left origin): anti-aliased lines,
// filled convex polygons, discs and text with a TrueType font, batched into one vertex buffer.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "gl.hpp"
#include "panservo/render/renderer.hpp"
#include "panservo/render/view.hpp"

namespace panservo::render {

enum class FontSize { small = 0, normal = 1, large = 2 };
enum class Align { left, centre, right };
enum class VAlign { top, middle, baseline, bottom };

class Canvas {
 public:
  // Loads the font from `font_path` and makes the GL objects.
  explicit Canvas(const std::string& font_path);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  void begin(int fb_w, int fb_h);
  void flush();
  // Restricts drawing to r (flushes first); clip_none() lifts it.
  void clip(const Rect& r);
  void clip_none();
  int fb_height() const { return fb_h_; }
  int fb_width() const { return fb_w_; }

  void fill_rect(const Rect& r, const Color& c);
  void stroke_rect(const Rect& r, float width, const Color& c);
  void fill_triangle(const Vec2& a, const Vec2& b, const Vec2& c, const Color& col);
  // A convex polygon, any winding.
  void fill_convex(const std::vector<Vec2>& pts, const Color& c);
  void line(const Vec2& a, const Vec2& b, float width, const Color& c);
  void polyline(const std::vector<Vec2>& pts, float width, const Color& c, bool closed = false);
  void dashed_polyline(const std::vector<Vec2>& pts, float width, const Color& c, float dash,
                       float gap);
  void fill_disc(const Vec2& centre, float radius, const Color& c);
  void ring(const Vec2& centre, float radius, float width, const Color& c);
  // An arrow from a to b with a head of `head` pixels.
  void arrow(const Vec2& a, const Vec2& b, float width, float head, const Color& c);

  // UTF-8 text; returns its advance width in pixels.
  float text(const Vec2& pos, std::string_view s, FontSize size, const Color& c,
             Align align = Align::left, VAlign valign = VAlign::baseline);
  // The pixels text(pos, s, ...) would cover: the union of its glyphs' boxes (empty: w = 0).
  Rect text_box(const Vec2& pos, std::string_view s, FontSize size, Align align = Align::left,
                VAlign valign = VAlign::baseline) const;

  // While `out` is set, every text drawn adds its box and the clip it was drawn in, and views
  // add the rectangles text must stay off (FrameLayout, renderer.hpp).
  void record(FrameLayout* out) { layout_ = out; }
  FrameLayout* recording() const { return layout_; }
  // A rectangle no text may overlap (a colour bar, a limit line); `frame`: a plot's frame,
  // which a text may lie inside or outside but not across.
  void keep_off(const Rect& r, const char* what, bool frame = false);
  float text_width(std::string_view s, FontSize size) const;
  float line_height(FontSize size) const;
  float ascent(FontSize size) const;

 private:
  struct Vertex {
    float x, y, u, v, mode, param;
    std::uint8_t rgba[4];
  };
  void vertex(float x, float y, float u, float v, float mode, float param, const Color& c);
  struct Font;
  // Calls quad(x0, y0, x1, y1, s0, t0, s1, t1) for each glyph of text() at pos.
  template <class F>
  void glyphs(const Vec2& pos, std::string_view s, FontSize size, Align align, VAlign valign,
              F&& quad) const;

  Font* font_ = nullptr;
  GLuint prog_ = 0, vao_ = 0, vbo_ = 0, atlas_ = 0;
  GLint u_fb_ = -1, u_atlas_ = -1;
  std::vector<Vertex> verts_;
  int fb_w_ = 1, fb_h_ = 1;
  Rect clip_{0, 0, 1, 1};  // the scissor rectangle now (the framebuffer when none)
  FrameLayout* layout_ = nullptr;
};

}  // namespace panservo::render
