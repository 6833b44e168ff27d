#include "levelset.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "panservo/core/params.hpp"

namespace panservo::render {

namespace {

const char* kVs = R"(
uniform vec4 u_rect;  // x, y (top-left origin), w, h in pixels
void main() {
  vec2 c = vec2((gl_VertexID & 1) != 0 ? 1.0 : 0.0, (gl_VertexID & 2) != 0 ? 1.0 : 0.0);
  gl_Position = pixel_to_clip(u_rect.xy + c * u_rect.zw);
}
)";

// The fragment programs are put together from these pieces: kField (phi at a point of the
// rectangle) and kShade (bands, contours and boundary from sqrt(phi) and the margin).
const char* kHead = R"(
uniform vec2 u_fb;
uniform vec4 u_rect;
)";

// Mirrors core/nav.hpp: feature_frame, sensor_map, beta, gamma and phi_of; phi = 1 outside V.
// (pxx, pxy) is a point of the rectangle in pixels from its top-left corner (pixel centres at
// half-integers).
const char* kField = R"(
uniform vec2 u_half;         // half the rectangle's size in pixels
uniform float u_mpp;
uniform vec2 u_centre_goal;  // view centre minus goal position [m]
uniform vec2 u_goal;         // goal position [m]
uniform vec2 u_cs;           // cos and sin of the slice alpha
uniform float u_h;
uniform float u_tanfov;
uniform int u_kind;          // 0: eq. 18, 1: eq. 17
uniform float u_eps;
uniform float u_k;
uniform float u_walpha;
uniform float u_dalpha;      // slice alpha minus goal alpha

void field(float pxx, float pxy, out float phi, out float margin, out float dmin) {
  vec2 d = u_centre_goal + vec2(pxx - u_half.x, u_half.y - pxy) * u_mpp;
  vec2 q = (u_goal + d) / u_h;
  float ca = u_cs.x, sa = u_cs.y;
  float a = -q.x * ca - q.y * sa;
  float b = q.x * sa - q.y * ca;
  float y[3];
  dmin = 1e30;
  for (int i = 0; i < 3; ++i) {
    float s = float(i - 1);
    float X = a + s * ca;
    float D = b - s * sa;
    dmin = min(dmin, D);
    y[i] = X / (D * u_tanfov);
  }
  margin = min(min(1.0 + y[0], y[1] - y[0]), min(y[2] - y[1], 1.0 - y[2]));
  bool inside = dmin > 0.0 && margin > 0.0;
  phi = 1.0;
  if (inside) {
    float beta = (1.0 + y[0]) * (y[1] - y[0]) * (y[2] - y[1]) * (1.0 - y[2]);
    float g = 0.5 * (dot(d, d) + u_walpha * u_dalpha * u_dalpha);
    if (u_kind == 1) {
      phi = g / pow(pow(max(g, 0.0), u_k) + beta, 1.0 / u_k);
    } else {
      float be = beta / u_eps;
      float x = g / (be / (1.0 + be));
      phi = x / (1.0 + x);
    }
  }
}
)";

// u = sqrt(phi) in [0, 1]; margin: the smallest face of the image simplex; inside: in V;
// front: every feature in front of the camera (the margin means something).
const char* kShade = R"(
uniform int u_nlevels;
uniform ivec3 u_flags;       // bands, contours, boundary
uniform float u_lw;
uniform vec3 u_colors[33];
uniform sampler2D u_lut;

vec4 shade(float u, float margin, bool inside, bool front) {
  // Level coordinate: s = i + (phi - l[i-1]) / (l[i] - l[i-1]) between levels (l[-1] = 0,
  // l[n] = 1), so the contours are the integers 1..n and the bands are floor(s). Read from a
  // table over sqrt(phi), which resolves the small levels near the goal.
  float tc = (u * 4095.0 + 0.5) / 4096.0;
  float s = texture(u_lut, vec2(tc, 0.5)).r;
  float fs = max(fwidth(s), 1e-9);
  float fm = fwidth(margin);
  float nearest = clamp(floor(s + 0.5), 1.0, float(u_nlevels));
  float dist = (s - nearest) / fs;  // signed distance to the nearest contour [px]
  float line = u_nlevels > 0 ? clamp(0.5 * u_lw + 0.5 - abs(dist), 0.0, 1.0) : 0.0;
  // The band floor(s) (clamped to 0..n) is the one below or above the nearest contour, so
  // two reads of the colour array serve both the band and the blend across the contour.
  vec3 col;
  if (u_nlevels > 0) {
    int below = int(nearest) - 1;
    vec3 c0 = u_colors[below], c1 = u_colors[below + 1];
    col = abs(dist) < 1.0 ? mix(c0, c1, clamp(dist + 0.5, 0.0, 1.0)) : (s < nearest ? c0 : c1);
  } else {
    col = u_colors[0];
  }
  if (!inside) {
    col = vec3(0.83, 0.83, 0.85);
    line = 0.0;
  }
  vec4 result = vec4(col, u_flags.x != 0 ? 1.0 : 0.0);
  if (u_flags.y != 0 && line > 0.0) {
    vec3 lc = vec3(0.15, 0.17, 0.22);
    float la = 0.8 * line;
    result.rgb = mix(result.rgb, lc, la / max(result.a + la * (1.0 - result.a), 1e-6));
    result.a = result.a + la * (1.0 - result.a);
  }
  // Only near a face of I: where a depth passes through zero the margin jumps through
  // infinity, which is no boundary of V.
  if (u_flags.z != 0 && front && fm > 0.0 && abs(margin) < 0.25) {
    float bl = clamp(1.0 + 0.5 - abs(margin) / fm, 0.0, 1.0);
    vec3 bc = vec3(0.75, 0.12, 0.10);
    result.rgb = mix(result.rgb, bc, bl / max(result.a + bl * (1.0 - result.a), 1e-6));
    result.a = result.a + bl * (1.0 - result.a);
  }
  return result;
}
)";

// Full resolution: phi at every pixel centre, shaded at once.
const char* kFullMain = R"(
void main() {
  float pxx = gl_FragCoord.x - u_rect.x;
  float pxy = (u_fb.y - gl_FragCoord.y) - u_rect.y;
  float phi, margin, dmin;
  field(pxx, pxy, phi, margin, dmin);
  bool inside = dmin > 0.0 && margin > 0.0;
  o_color = shade(sqrt(clamp(phi, 0.0, 1.0)), margin, inside, dmin > 0.0);
}
)";

// Interactive, pass 1: the field on a coarse grid, one sample every u_step pixels of the
// rectangle, u_pad samples beyond each edge. Stores sqrt(phi) (close to linear near the goal,
// where phi is quadratic) and the margin clamped to [-1, 1], -1 where a feature is behind the
// camera, so that both interpolate without jumps (the margin tends to -infinity there).
const char* kCoarseMain = R"(
uniform float u_step;
uniform float u_pad;
void main() {
  vec2 k = gl_FragCoord.xy - 0.5;
  float phi, margin, dmin;
  field((k.x - u_pad) * u_step + 0.5, (k.y - u_pad) * u_step + 0.5, phi, margin, dmin);
  float m = dmin > 0.0 ? clamp(margin, -1.0, 1.0) : -1.0;
  o_color = vec4(sqrt(clamp(phi, 0.0, 1.0)), m, 0.0, 1.0);
}
)";

// Interactive, pass 2: at every pixel, the coarse field interpolated bilinearly, then shaded
// as at full resolution: the contours of the interpolated field are smooth curves, not the
// steps of an upscaled image; their direction bends slightly where they cross a sample line,
// which is gone once the drag ends. (A bicubic B-spline from four bilinear taps took about
// 10 ms more per 1280x720 frame on llvmpipe, where texture reads dominate the cost.)
const char* kCompositeMain = R"(
uniform sampler2D u_field;
uniform vec2 u_fsize;  // coarse texture size in samples
uniform float u_step;
uniform float u_pad;

void main() {
  float pxx = gl_FragCoord.x - u_rect.x;
  float pxy = (u_fb.y - gl_FragCoord.y) - u_rect.y;
  vec2 t = (vec2(pxx, pxy) - 0.5) / u_step + u_pad;  // coarse sample coordinates
  vec2 v = texture(u_field, (t + 0.5) / u_fsize).rg;
  o_color = shade(clamp(v.x, 0.0, 1.0), v.y, v.y > 0.0, true);
}
)";

// A light sequential palette from deep blue (phi near 0, the goal) to pale yellow (phi near 1),
// mixed with white so markers drawn on top stay readable.
Color palette(double t) {
  static const float stops[5][3] = {{0.17f, 0.20f, 0.55f},
                                    {0.16f, 0.50f, 0.72f},
                                    {0.25f, 0.70f, 0.60f},
                                    {0.72f, 0.84f, 0.42f},
                                    {0.98f, 0.92f, 0.66f}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(t));
  const float f = static_cast<float>(t - i);
  Color c;
  float* out[3] = {&c.r, &c.g, &c.b};
  for (int k = 0; k < 3; ++k) {
    const float v = stops[i][k] * (1 - f) + stops[i + 1][k] * f;
    *out[k] = v * 0.7f + 0.3f;
  }
  return c;
}

}  // namespace

Color band_color(int i, int n) {
  return palette(n > 0 ? (i + 0.5) / (n + 1) : 0.5);
}

bool LevelSetParams::same_field(const LevelSetParams& o) const {
  // The NF by the values of the table's entries that affect it (a new one is compared by being
  // added), the sensor model whole.
  return sensor == o.sensor && nf_key == o.nf_key && alpha == o.alpha && levels == o.levels &&
         bands == o.bands && contours == o.contours && boundary == o.boundary &&
         contour_width_px == o.contour_width_px;
}

void LevelSetLayer::Program::make(const char* name, const char* fs) {
  prog = gl::make_program(name, kVs, fs);
  auto u = [&](const char* n) { return glGetUniformLocation(prog, n); };
  u_fb = u("u_fb");
  u_rect = u("u_rect");
  u_half = u("u_half");
  u_mpp = u("u_mpp");
  u_centre_goal = u("u_centre_goal");
  u_goal = u("u_goal");
  u_cs = u("u_cs");
  u_h = u("u_h");
  u_tanfov = u("u_tanfov");
  u_kind = u("u_kind");
  u_eps = u("u_eps");
  u_k = u("u_k");
  u_walpha = u("u_walpha");
  u_dalpha = u("u_dalpha");
  u_lut = u("u_lut");
  u_nlevels = u("u_nlevels");
  u_flags = u("u_flags");
  u_lw = u("u_lw");
  u_colors = u("u_colors");
  u_step = u("u_step");
  u_pad = u("u_pad");
  u_field = u("u_field");
  u_fsize = u("u_fsize");
}

// Uniforms a program lacks have location -1, which glUniform ignores.
void LevelSetLayer::Program::upload(const LevelSetParams& p) {
  if (have_last && p.same_field(last)) return;
  const int n = std::min<int>(kMaxLevels, static_cast<int>(p.levels.size()));
  float cols[(kMaxLevels + 1) * 3] = {};
  for (int i = 0; i <= n; ++i) {
    const Color c = band_color(i, n);
    cols[3 * i] = c.r;
    cols[3 * i + 1] = c.g;
    cols[3 * i + 2] = c.b;
  }
  glUniform2f(u_goal, static_cast<float>(p.nf.z_goal[0]), static_cast<float>(p.nf.z_goal[1]));
  glUniform2f(u_cs, static_cast<float>(std::cos(p.alpha)), static_cast<float>(std::sin(p.alpha)));
  glUniform1f(u_h, static_cast<float>(p.sensor.h));
  glUniform1f(u_tanfov, static_cast<float>(p.sensor.tan_half_fov));
  glUniform1i(u_kind, p.nf.kind == NfKind::kr ? 1 : 0);
  glUniform1f(u_eps, static_cast<float>(p.nf.eps));
  glUniform1f(u_k, static_cast<float>(p.nf.k));
  glUniform1f(u_walpha, static_cast<float>(p.nf.alpha_weight));
  glUniform1f(u_dalpha, static_cast<float>(p.alpha - p.nf.z_goal[2]));
  glUniform1i(u_nlevels, n);
  glUniform3i(u_flags, p.bands ? 1 : 0, p.contours ? 1 : 0, p.boundary ? 1 : 0);
  glUniform1f(u_lw, p.contour_width_px);
  glUniform3fv(u_colors, kMaxLevels + 1, cols);
  glUniform1i(u_lut, 0);
  glUniform1i(u_field, 1);
  last = p;
  have_last = true;
}

// The quad covers `quad` in a framebuffer fb_w x fb_h; the field is that of a view rectangle
// of size `size` (the same as the quad's but for the coarse pass).
void LevelSetLayer::Program::place(int fb_w, int fb_h, const Rect& quad, double size_w,
                                   double size_h, const ViewTransform& v,
                                   const LevelSetParams& p) const {
  glUniform2f(u_fb, static_cast<float>(fb_w), static_cast<float>(fb_h));
  glUniform4f(u_rect, static_cast<float>(quad.x), static_cast<float>(quad.y),
              static_cast<float>(quad.w), static_cast<float>(quad.h));
  glUniform2f(u_half, static_cast<float>(0.5 * size_w), static_cast<float>(0.5 * size_h));
  glUniform1f(u_mpp, static_cast<float>(v.m_per_px));
  // The offset from the goal is formed in double so that deep zooms near the goal keep their
  // precision in the shader's single-precision arithmetic.
  glUniform2f(u_centre_goal, static_cast<float>(v.centre.x() - p.nf.z_goal[0]),
              static_cast<float>(v.centre.y() - p.nf.z_goal[1]));
}

LevelSetLayer::LevelSetLayer() {
  const std::string head = std::string(kHead) + kField + kShade;
  full_.make("level sets", (head + kFullMain).c_str());
  coarse_.make("level sets (coarse field)", (std::string(kHead) + kField + kCoarseMain).c_str());
  composite_.make("level sets (interpolated)",
                  (std::string(kHead) + kShade + kCompositeMain).c_str());
  glGenVertexArrays(1, &vao_);
  glGenTextures(1, &lut_);
  glBindTexture(GL_TEXTURE_2D, lut_);
  gl::set_texture_sampling();
  glBindTexture(GL_TEXTURE_2D, 0);
}

LevelSetLayer::~LevelSetLayer() {
  for (Entry& e : cache_) {
    glDeleteFramebuffers(1, &e.fbo);
    glDeleteTextures(1, &e.tex);
  }
  if (field_fbo_) {
    glDeleteFramebuffers(1, &field_fbo_);
    glDeleteTextures(1, &field_tex_);
  }
  glDeleteTextures(1, &lut_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(full_.prog);
  glDeleteProgram(coarse_.prog);
  glDeleteProgram(composite_.prog);
}

void LevelSetLayer::update_lut(const std::vector<double>& levels) {
  // Rebuilt only when the levels change (not on every eps or goal change).
  if (have_lut_ && levels == lut_levels_) return;
  const int n = std::min<int>(kMaxLevels, static_cast<int>(levels.size()));
  // s(phi) at phi = (k / (N - 1))^2: piecewise linear in phi between the levels.
  std::vector<float> table(kLutSize);
  for (int k = 0; k < kLutSize; ++k) {
    const double u = k / static_cast<double>(kLutSize - 1), phi = u * u;
    int i = 0;
    while (i < n && phi >= levels[static_cast<std::size_t>(i)]) ++i;
    const double lo = i > 0 ? levels[static_cast<std::size_t>(i - 1)] : 0.0;
    const double hi = i < n ? levels[static_cast<std::size_t>(i)] : 1.0;
    table[static_cast<std::size_t>(k)] =
        static_cast<float>(i + (hi > lo ? (phi - lo) / (hi - lo) : 0.0));
  }
  glBindTexture(GL_TEXTURE_2D, lut_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, kLutSize, 1, 0, GL_RED, GL_FLOAT, table.data());
  glBindTexture(GL_TEXTURE_2D, 0);
  lut_levels_ = levels;
  have_lut_ = true;
}

void LevelSetLayer::draw(int fb_w, int fb_h, const Rect& r, const ViewTransform& v,
                         const LevelSetParams& given, int step) {
  LevelSetParams p = given;
  p.nf_key = nf_cache_key(p.nf);  // once a draw: every cache comparison below uses it
  step = std::clamp(step, 1, 8);
  // Only opaque layers (with bands) are cached; a layer over other content is drawn directly.
  const int w = static_cast<int>(std::lround(r.w)), h = static_cast<int>(std::lround(r.h));
  if (!p.bands || w < 1 || h < 1 || r.x != std::floor(r.x) || r.y != std::floor(r.y)) {
    evaluate(fb_w, fb_h, r, v, p, step);
    return;
  }
  ++clock_;
  // A full-resolution entry also serves an interactive request (a drag that has not moved yet).
  Entry* hit = nullptr;
  for (Entry& e : cache_)
    if (e.w == w && e.h == h && e.view.centre == v.centre && e.view.m_per_px == v.m_per_px &&
        e.params.same_field(p))
      hit = &e;
  GLint target = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
  // An interactive miss is drawn straight into the target: it will not be asked for again
  // (the next drag frame has other parameters), and it evicts no full-resolution entry.
  if (!hit && step > 1) {
    evaluate(fb_w, fb_h, r, v, p, step);
    return;
  }
  if (!hit) {
    constexpr std::size_t kEntries = 4;  // e.g. the GUI's three comparison views and one more
    if (cache_.size() < kEntries) {
      cache_.emplace_back();
      hit = &cache_.back();
    } else {
      hit = &*std::min_element(cache_.begin(), cache_.end(),
                               [](const Entry& a, const Entry& b) { return a.used < b.used; });
    }
    if (hit->w != w || hit->h != h || !hit->fbo) {
      if (!hit->fbo) {
        glGenFramebuffers(1, &hit->fbo);
        glGenTextures(1, &hit->tex);
      }
      glBindTexture(GL_TEXTURE_2D, hit->tex);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glBindTexture(GL_TEXTURE_2D, 0);
      glBindFramebuffer(GL_FRAMEBUFFER, hit->fbo);
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, hit->tex, 0);
    }
    hit->w = w;
    hit->h = h;
    hit->view = v;
    hit->params = p;
    glBindFramebuffer(GL_FRAMEBUFFER, hit->fbo);
    GLboolean scissor = glIsEnabled(GL_SCISSOR_TEST);
    glDisable(GL_SCISSOR_TEST);
    glViewport(0, 0, w, h);
    evaluate(w, h, Rect{0, 0, r.w, r.h}, v, p, 1);
    if (scissor) glEnable(GL_SCISSOR_TEST);
    glViewport(0, 0, fb_w, fb_h);
  }
  hit->used = clock_;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, hit->fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(target));
  const int x0 = static_cast<int>(r.x), y0 = fb_h - static_cast<int>(r.y) - h;
  glBlitFramebuffer(0, 0, w, h, x0, y0, x0 + w, y0 + h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(target));
}

void LevelSetLayer::draw_quad(bool opaque) {
  // Opaque when the bands are drawn (every fragment has alpha 1): no read of the target.
  if (opaque) {
    glDisable(GL_BLEND);
  } else {
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  }
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  glBindVertexArray(0);
}

void LevelSetLayer::evaluate_coarse(const Rect& r, const ViewTransform& v, const LevelSetParams& p,
                                    int step, int pad) {
  const int w = std::max(1, static_cast<int>(std::lround(r.w)));
  const int h = std::max(1, static_cast<int>(std::lround(r.h)));
  const int cw = (w + step - 1) / step + 2 * pad + 1, ch = (h + step - 1) / step + 2 * pad + 1;
  GLint draw_fb = 0, read_fb = 0, vp[4] = {};
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw_fb);
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read_fb);
  glGetIntegerv(GL_VIEWPORT, vp);
  const GLboolean scissor = glIsEnabled(GL_SCISSOR_TEST);
  if (!field_fbo_) {
    glGenFramebuffers(1, &field_fbo_);
    glGenTextures(1, &field_tex_);
  }
  // The texture only grows; the pass draws its lower-left cw x ch samples.
  if (cw > field_w_ || ch > field_h_) {
    field_w_ = std::max(cw, field_w_);
    field_h_ = std::max(ch, field_h_);
    glBindTexture(GL_TEXTURE_2D, field_tex_);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RG32F, field_w_, field_h_, 0, GL_RG, GL_FLOAT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glBindTexture(GL_TEXTURE_2D, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, field_fbo_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, field_tex_, 0);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, field_fbo_);
  glDisable(GL_SCISSOR_TEST);
  glViewport(0, 0, cw, ch);
  glUseProgram(coarse_.prog);
  coarse_.upload(p);
  coarse_.place(cw, ch, Rect{0, 0, static_cast<double>(cw), static_cast<double>(ch)}, r.w, r.h, v,
                p);
  glUniform1f(coarse_.u_step, static_cast<float>(step));
  glUniform1f(coarse_.u_pad, static_cast<float>(pad));
  draw_quad(true);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(draw_fb));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(read_fb));
  glViewport(vp[0], vp[1], vp[2], vp[3]);
  if (scissor) glEnable(GL_SCISSOR_TEST);
}

void LevelSetLayer::evaluate(int fb_w, int fb_h, const Rect& r, const ViewTransform& v,
                             const LevelSetParams& p, int step) {
  ++evaluations_;
  if (!have_last_ || !p.same_field(last_)) {
    last_ = p;
    have_last_ = true;
    ++updates_;
  }
  update_lut(p.levels);
  constexpr int kPad = 1;  // coarse samples beyond each edge
  if (step > 1) evaluate_coarse(r, v, p, step, kPad);
  Program& pr = step > 1 ? composite_ : full_;
  glUseProgram(pr.prog);
  // The field's parameters are uploaded only when one of them moved (a slider drag changes
  // eps or the goal, a pan or zoom changes only the view uniforms).
  pr.upload(p);
  pr.place(fb_w, fb_h, r, r.w, r.h, v, p);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, lut_);
  if (step > 1) {
    glUniform1f(pr.u_step, static_cast<float>(step));
    glUniform1f(pr.u_pad, static_cast<float>(kPad));
    glUniform2f(pr.u_fsize, static_cast<float>(field_w_), static_cast<float>(field_h_));
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, field_tex_);
  }
  draw_quad(p.bands);
  if (step > 1) {
    glBindTexture(GL_TEXTURE_2D, 0);
    glActiveTexture(GL_TEXTURE0);
  }
  glBindTexture(GL_TEXTURE_2D, 0);
  glUseProgram(0);
  glEnable(GL_BLEND);
}

}  // namespace panservo::render
