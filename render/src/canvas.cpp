#include "canvas.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <unordered_map>

#include "panservo/render/polyline.hpp"
#include "panservo/render/renderer.hpp"

#define STB_TRUETYPE_IMPLEMENTATION
#define STBTT_STATIC
#include <stb/stb_truetype.h>

namespace panservo::render {

namespace {

constexpr int kAtlasW = 1024, kAtlasH = 1024;
// A polyline's points within this of the drawn chords are left out [px]: a smooth curve
// sampled every pixel draws as a few segments (llvmpipe's cost is per triangle).
constexpr double kSimplifyTol = 0.2;
constexpr float kSizes[3] = {12.0f, 14.0f, 17.0f};
enum Mode { kSolid = 0, kText = 1, kLine = 2, kDisc = 3 };

const char* kVs = R"(
layout(location = 0) in vec2 a_pos;
layout(location = 1) in vec2 a_uv;
layout(location = 2) in vec2 a_mode;
layout(location = 3) in vec4 a_color;
out vec2 v_uv;
out vec2 v_mode;
out vec4 v_color;
void main() {
  gl_Position = pixel_to_clip(a_pos);
  v_uv = a_uv;
  v_mode = a_mode;
  v_color = a_color;
}
)";

const char* kFs = R"(
in vec2 v_uv;
in vec2 v_mode;
in vec4 v_color;
uniform sampler2D u_atlas;
void main() {
  float a = 1.0;
  int mode = int(v_mode.x + 0.5);
  if (mode == 1) {
    a = texture(u_atlas, v_uv).r;
  } else if (mode == 2) {
    a = clamp(v_uv.y + 0.5 - abs(v_uv.x), 0.0, 1.0);
  } else if (mode == 3) {
    a = clamp(v_mode.y + 0.5 - length(v_uv), 0.0, 1.0);
  }
  o_color = vec4(v_color.rgb, v_color.a * a);
}
)";

// Decodes one UTF-8 code point at s[i], advancing i; invalid bytes give '?'.
std::uint32_t next_codepoint(std::string_view s, std::size_t& i) {
  const auto b = static_cast<unsigned char>(s[i++]);
  if (b < 0x80) return b;
  int extra = 0;
  std::uint32_t cp = 0;
  if ((b & 0xE0) == 0xC0) {
    extra = 1;
    cp = b & 0x1F;
  } else if ((b & 0xF0) == 0xE0) {
    extra = 2;
    cp = b & 0x0F;
  } else if ((b & 0xF8) == 0xF0) {
    extra = 3;
    cp = b & 0x07;
  } else {
    return '?';
  }
  for (int k = 0; k < extra; ++k) {
    if (i >= s.size() || (static_cast<unsigned char>(s[i]) & 0xC0) != 0x80) return '?';
    cp = (cp << 6) | (static_cast<unsigned char>(s[i++]) & 0x3F);
  }
  return cp;
}

}  // namespace

struct Canvas::Font {
  std::vector<unsigned char> ttf;
  std::vector<int> codepoints;
  std::unordered_map<std::uint32_t, int> index;
  std::vector<stbtt_packedchar> glyphs[3];
  float ascent[3] = {}, descent[3] = {}, gap[3] = {};
  std::vector<unsigned char> atlas;

  int glyph_of(std::uint32_t cp) const {
    const auto it = index.find(cp);
    if (it != index.end()) return it->second;
    const auto q = index.find('?');
    return q == index.end() ? 0 : q->second;
  }
};

Canvas::Canvas(const std::string& font_path) : font_(new Font) {
  std::ifstream in(font_path, std::ios::binary);
  if (!in) throw RenderError("cannot read the font file " + font_path);
  font_->ttf.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  stbtt_fontinfo info;
  if (font_->ttf.empty() || !stbtt_InitFont(&info, font_->ttf.data(), 0))
    throw RenderError("not a TrueType font: " + font_path);

  for (int cp = 32; cp < 127; ++cp) font_->codepoints.push_back(cp);
  for (int cp = 0x391; cp <= 0x3C9; ++cp) font_->codepoints.push_back(cp);
  for (int cp : {0xB0, 0xB2, 0xB7, 0xB1, 0x2212, 0x2013, 0x2264, 0x2265, 0x2248, 0x2022})
    font_->codepoints.push_back(cp);
  for (std::size_t i = 0; i < font_->codepoints.size(); ++i)
    font_->index[static_cast<std::uint32_t>(font_->codepoints[i])] = static_cast<int>(i);

  font_->atlas.assign(static_cast<std::size_t>(kAtlasW) * kAtlasH, 0);
  stbtt_pack_context pc;
  if (!stbtt_PackBegin(&pc, font_->atlas.data(), kAtlasW, kAtlasH, 0, 1, nullptr))
    throw RenderError("cannot pack the font atlas");
  stbtt_PackSetOversampling(&pc, 2, 2);
  stbtt_pack_range ranges[3];
  for (int k = 0; k < 3; ++k) {
    font_->glyphs[k].resize(font_->codepoints.size());
    ranges[k] = {};
    ranges[k].font_size = kSizes[k];
    ranges[k].array_of_unicode_codepoints = font_->codepoints.data();
    ranges[k].num_chars = static_cast<int>(font_->codepoints.size());
    ranges[k].chardata_for_range = font_->glyphs[k].data();
    stbtt_GetScaledFontVMetrics(font_->ttf.data(), 0, kSizes[k], &font_->ascent[k],
                                &font_->descent[k], &font_->gap[k]);
  }
  const int packed = stbtt_PackFontRanges(&pc, font_->ttf.data(), 0, ranges, 3);
  stbtt_PackEnd(&pc);
  if (!packed) throw RenderError("the font's glyphs do not fit the atlas: " + font_path);

  prog_ = gl::make_program("canvas", kVs, kFs);
  u_fb_ = glGetUniformLocation(prog_, "u_fb");
  u_atlas_ = glGetUniformLocation(prog_, "u_atlas");
  gl::make_vertex_buffers(&vao_, &vbo_);
  const auto stride = static_cast<GLsizei>(sizeof(Vertex));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(0));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(Vertex, u)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(Vertex, mode)));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride,
                        reinterpret_cast<void*>(offsetof(Vertex, rgba)));
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);

  glGenTextures(1, &atlas_);
  glBindTexture(GL_TEXTURE_2D, atlas_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, kAtlasW, kAtlasH, 0, GL_RED, GL_UNSIGNED_BYTE,
               font_->atlas.data());
  gl::set_texture_sampling();
  glBindTexture(GL_TEXTURE_2D, 0);
  verts_.reserve(1 << 16);
}

Canvas::~Canvas() {
  glDeleteTextures(1, &atlas_);
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(prog_);
  delete font_;
}

void Canvas::begin(int fb_w, int fb_h) {
  fb_w_ = fb_w > 0 ? fb_w : 1;
  fb_h_ = fb_h > 0 ? fb_h : 1;
  clip_ = {0, 0, static_cast<double>(fb_w_), static_cast<double>(fb_h_)};
  verts_.clear();
}

void Canvas::flush() {
  if (verts_.empty()) return;
  glUseProgram(prog_);
  glUniform2f(u_fb_, static_cast<float>(fb_w_), static_cast<float>(fb_h_));
  glUniform1i(u_atlas_, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, atlas_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts_.size() * sizeof(Vertex)),
               verts_.data(), GL_STREAM_DRAW);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(verts_.size()));
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glUseProgram(0);
  verts_.clear();
}

void Canvas::clip(const Rect& r) {
  flush();
  glEnable(GL_SCISSOR_TEST);
  const int x0 = static_cast<int>(std::floor(r.x)), y0 = static_cast<int>(std::floor(r.y));
  const int x1 = static_cast<int>(std::ceil(r.x + r.w)),
            y1 = static_cast<int>(std::ceil(r.y + r.h));
  glScissor(x0, fb_h_ - y1, x1 - x0, y1 - y0);
  clip_ = {static_cast<double>(x0), static_cast<double>(y0), static_cast<double>(x1 - x0),
           static_cast<double>(y1 - y0)};
}

void Canvas::clip_none() {
  flush();
  glDisable(GL_SCISSOR_TEST);
  clip_ = {0, 0, static_cast<double>(fb_w_), static_cast<double>(fb_h_)};
}

void Canvas::vertex(float x, float y, float u, float v, float mode, float param, const Color& c) {
  auto q = [](float f) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(f, 0.0f, 1.0f) * 255.0f));
  };
  verts_.push_back({x, y, u, v, mode, param, {q(c.r), q(c.g), q(c.b), q(c.a)}});
}

void Canvas::fill_triangle(const Vec2& a, const Vec2& b, const Vec2& c, const Color& col) {
  for (const Vec2* p : {&a, &b, &c})
    vertex(static_cast<float>(p->x()), static_cast<float>(p->y()), 0, 0, kSolid, 0, col);
}

void Canvas::fill_rect(const Rect& r, const Color& c) {
  const Vec2 a(r.x, r.y), b(r.x + r.w, r.y), d(r.x, r.y + r.h), e(r.x + r.w, r.y + r.h);
  fill_triangle(a, b, e, c);
  fill_triangle(a, e, d, c);
}

void Canvas::stroke_rect(const Rect& r, float width, const Color& c) {
  polyline({{r.x, r.y}, {r.x + r.w, r.y}, {r.x + r.w, r.y + r.h}, {r.x, r.y + r.h}}, width, c,
           true);
}

void Canvas::fill_convex(const std::vector<Vec2>& pts, const Color& c) {
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) fill_triangle(pts[0], pts[i], pts[i + 1], c);
}

void Canvas::line(const Vec2& a, const Vec2& b, float width, const Color& c) {
  Vec2 d = b - a;
  const double len = d.norm();
  if (!(len > 1e-9) || !std::isfinite(len)) return;
  d /= len;
  const Vec2 n(-d.y(), d.x());
  const float hw = width / 2;
  const double e = hw + 1.0;
  // Square caps of half the width so consecutive segments join without notches.
  const Vec2 a0 = a - d * hw, b0 = b + d * hw;
  const Vec2 p[4] = {a0 + n * e, a0 - n * e, b0 + n * e, b0 - n * e};
  const float u[4] = {static_cast<float>(e), static_cast<float>(-e), static_cast<float>(e),
                      static_cast<float>(-e)};
  for (int i : {0, 1, 2, 2, 1, 3})
    vertex(static_cast<float>(p[i].x()), static_cast<float>(p[i].y()), u[i], hw, kLine, 0, c);
}

std::vector<Vec2> simplified(const std::vector<Vec2>& pts, double tol) {
  // Each kept point is an anchor a; the chord from a may end at p when every point after a lies
  // within tol of the line a-p (inside the sleeve: p's direction within each one's
  // +-asin(tol / r)) and no nearer a than p (so also within tol of the segment). Angles are
  // relative to the first point beyond tol, so each sleeve lies within (-pi, pi).
  if (pts.size() < 3 || !(tol > 0)) return pts;
  std::vector<Vec2> out{pts.front()};
  Vec2 a = pts.front(), ref(1, 0);
  double lo = -kPi, hi = kPi, max_r = 0;
  bool have_ref = false;
  std::size_t last = 0;  // the last point the chord from a may end at
  const auto add = [&](const Vec2& p) {
    const Vec2 v = p - a;
    const double r = v.norm();
    if (r > tol) {
      if (!have_ref) ref = v / r, have_ref = true;
      const double ang = std::atan2(ref.x() * v.y() - ref.y() * v.x(), ref.dot(v));
      const double half = std::asin(tol / r);
      if (ang < lo || ang > hi || r < max_r) return false;
      lo = std::max(lo, ang - half);
      hi = std::min(hi, ang + half);
    } else if (r < max_r) {
      return false;
    }
    max_r = std::max(max_r, r);
    return true;
  };
  std::size_t anchor = 0;  // a's index
  const auto restart = [&](std::size_t k) {
    if (anchor != k) out.push_back(pts[k]);
    a = pts[k];
    anchor = k;
    lo = -kPi, hi = kPi, max_r = 0, have_ref = false;
  };
  for (std::size_t i = 1; i < pts.size(); ++i) {
    // A point that is not finite is kept with its neighbours: no chord spans it.
    if (!pts[i].allFinite() || !a.allFinite()) {
      restart(last);
      restart(i);
    } else if (!add(pts[i])) {
      restart(last);
      add(pts[i]);  // always accepted from the new anchor
    }
    last = i;
  }
  if (anchor != last) out.push_back(pts.back());
  return out;
}

void Canvas::polyline(const std::vector<Vec2>& pts, float width, const Color& c, bool closed) {
  const std::vector<Vec2> q = simplified(pts, kSimplifyTol);
  for (std::size_t i = 1; i < q.size(); ++i) line(q[i - 1], q[i], width, c);
  if (closed && q.size() > 2) line(q.back(), q.front(), width, c);
}

void Canvas::dashed_polyline(const std::vector<Vec2>& in, float width, const Color& c, float dash,
                             float gap) {
  const std::vector<Vec2> pts = simplified(in, kSimplifyTol);
  double phase = 0;  // distance along the current dash period
  const double period = dash + gap;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const Vec2 a = pts[i - 1], b = pts[i];
    const double len = (b - a).norm();
    if (!(len > 0) || !std::isfinite(len)) continue;
    double s = 0;
    while (s < len) {
      const bool on = phase < dash;
      const double left = on ? dash - phase : period - phase;
      const double step = std::min(left, len - s);
      if (on) line(a + (b - a) * (s / len), a + (b - a) * ((s + step) / len), width, c);
      s += step;
      phase += step;
      if (phase >= period) phase -= period;
    }
  }
}

void Canvas::fill_disc(const Vec2& centre, float radius, const Color& c) {
  const float e = radius + 1.0f;
  const float cx = static_cast<float>(centre.x()), cy = static_cast<float>(centre.y());
  const float xs[4] = {-e, e, -e, e}, ys[4] = {-e, -e, e, e};
  for (int i : {0, 1, 2, 2, 1, 3}) vertex(cx + xs[i], cy + ys[i], xs[i], ys[i], kDisc, radius, c);
}

void Canvas::ring(const Vec2& centre, float radius, float width, const Color& c) {
  const int n = std::clamp(static_cast<int>(radius * 1.5f), 16, 128);
  std::vector<Vec2> pts;
  pts.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double a = 2 * 3.14159265358979323846 * i / n;
    pts.emplace_back(centre.x() + radius * std::cos(a), centre.y() + radius * std::sin(a));
  }
  polyline(pts, width, c, true);
}

void Canvas::arrow(const Vec2& a, const Vec2& b, float width, float head, const Color& c) {
  Vec2 d = b - a;
  const double len = d.norm();
  if (!(len > 1e-6)) return;
  d /= len;
  const Vec2 n(-d.y(), d.x());
  const double h = std::min<double>(head, len * 0.6);
  const Vec2 base = b - d * h;
  line(a, base, width, c);
  fill_triangle(b, base + n * (h * 0.45), base - n * (h * 0.45), c);
}

float Canvas::text_width(std::string_view s, FontSize size) const {
  const int k = static_cast<int>(size);
  float w = 0;
  for (std::size_t i = 0; i < s.size();) {
    const int g = font_->glyph_of(next_codepoint(s, i));
    w += font_->glyphs[k][static_cast<std::size_t>(g)].xadvance;
  }
  return w;
}

float Canvas::line_height(FontSize size) const {
  const int k = static_cast<int>(size);
  return font_->ascent[k] - font_->descent[k] + font_->gap[k];
}

float Canvas::ascent(FontSize size) const {
  return font_->ascent[static_cast<int>(size)];
}

template <class F>
void Canvas::glyphs(const Vec2& pos, std::string_view s, FontSize size, Align align, VAlign valign,
                    F&& quad) const {
  const int k = static_cast<int>(size);
  const float w = text_width(s, size);
  float x = static_cast<float>(pos.x()), y = static_cast<float>(pos.y());
  if (align == Align::centre) x -= w / 2;
  if (align == Align::right) x -= w;
  if (valign == VAlign::top) y += font_->ascent[k];
  if (valign == VAlign::middle) y += (font_->ascent[k] + font_->descent[k]) / 2;
  if (valign == VAlign::bottom) y += font_->descent[k];
  x = std::round(x);
  y = std::round(y);
  for (std::size_t i = 0; i < s.size();) {
    const int g = font_->glyph_of(next_codepoint(s, i));
    stbtt_aligned_quad q;
    stbtt_GetPackedQuad(font_->glyphs[k].data(), kAtlasW, kAtlasH, g, &x, &y, &q, 0);
    quad(q);
  }
}

Rect Canvas::text_box(const Vec2& pos, std::string_view s, FontSize size, Align align,
                      VAlign valign) const {
  float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
  glyphs(pos, s, size, align, valign, [&](const stbtt_aligned_quad& q) {
    if (!(q.x1 > q.x0) || !(q.y1 > q.y0)) return;  // a space
    x0 = std::min(x0, q.x0);
    y0 = std::min(y0, q.y0);
    x1 = std::max(x1, q.x1);
    y1 = std::max(y1, q.y1);
  });
  if (x1 < x0) return {pos.x(), pos.y(), 0, 0};
  return {x0, y0, x1 - x0, y1 - y0};
}

float Canvas::text(const Vec2& pos, std::string_view s, FontSize size, const Color& c, Align align,
                   VAlign valign) {
  glyphs(pos, s, size, align, valign, [&](const stbtt_aligned_quad& q) {
    const float px[4] = {q.x0, q.x1, q.x0, q.x1}, py[4] = {q.y0, q.y0, q.y1, q.y1};
    const float u[4] = {q.s0, q.s1, q.s0, q.s1}, v[4] = {q.t0, q.t0, q.t1, q.t1};
    for (int j : {0, 1, 2, 2, 1, 3}) vertex(px[j], py[j], u[j], v[j], kText, 0, c);
  });
  if (layout_) {
    const Rect b = text_box(pos, s, size, align, valign);
    if (b.w > 0) layout_->texts.push_back({b, clip_, std::string(s)});
  }
  return text_width(s, size);
}

void Canvas::keep_off(const Rect& r, const char* what, bool frame) {
  if (layout_) (frame ? layout_->frames : layout_->keepout).push_back({r, clip_, what});
}

}  // namespace panservo::render
