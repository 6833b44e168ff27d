// The camera view: the camera's latest frame (the Camera capability, snapshot.camera) as a GL
// texture, with each detected marker's outline, centre, id and the y it gives drawn over it,
// and LOST when the frame is not valid (docs/rendering.md, "The camera view").
#include <algorithm>
#include <cmath>

#include "panservo/render/style.hpp"
#include "renderer_impl.hpp"

namespace panservo::render {

using namespace style;

namespace {

const char* kVs = R"(
layout(location = 0) in vec2 a_pos;
layout(location = 1) in vec2 a_uv;
out vec2 v_uv;
void main() {
  gl_Position = pixel_to_clip(a_pos);
  v_uv = a_uv;
}
)";

const char* kFs = R"(
in vec2 v_uv;
uniform sampler2D u_image;
void main() {
  float g = texture(u_image, v_uv).r;
  o_color = vec4(g, g, g, 1.0);
}
)";

}  // namespace

// A grey texture of the camera's image and the program that draws it as one quad.
struct CameraTexture {
  GLuint prog = 0, vao = 0, vbo = 0, tex = 0;
  GLint u_fb = -1, u_image = -1;

  CameraTexture() {
    prog = gl::make_program("camera image", kVs, kFs);
    u_fb = glGetUniformLocation(prog, "u_fb");
    u_image = glGetUniformLocation(prog, "u_image");
    gl::make_vertex_buffers(&vao, &vbo);
    glBufferData(GL_ARRAY_BUFFER, 16 * sizeof(float), nullptr, GL_STREAM_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
                          reinterpret_cast<const void*>(2 * sizeof(float)));
    glBindVertexArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    gl::set_texture_sampling();
    glBindTexture(GL_TEXTURE_2D, 0);
  }
  ~CameraTexture() {
    glDeleteTextures(1, &tex);
    glDeleteBuffers(1, &vbo);
    glDeleteVertexArrays(1, &vao);
    glDeleteProgram(prog);
  }
  CameraTexture(const CameraTexture&) = delete;
  CameraTexture& operator=(const CameraTexture&) = delete;

  // Uploads f's image and draws it into `to` (framebuffer pixels, top-left origin).
  void draw(const CameraFrame& f, const Rect& to, int fb_w, int fb_h) {
    glBindTexture(GL_TEXTURE_2D, tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, f.width, f.height, 0, GL_RED, GL_UNSIGNED_BYTE,
                 f.pixels.data());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    const auto x0 = static_cast<float>(to.x), y0 = static_cast<float>(to.y);
    const auto x1 = static_cast<float>(to.x + to.w), y1 = static_cast<float>(to.y + to.h);
    // Row 0 of the image is its top: v = 0 at the top of the quad.
    const float quad[16] = {x0, y0, 0, 0, x1, y0, 1, 0, x0, y1, 0, 1, x1, y1, 1, 1};
    glUseProgram(prog);
    glUniform2f(u_fb, static_cast<float>(fb_w), static_cast<float>(fb_h));
    glUniform1i(u_image, 0);
    glActiveTexture(GL_TEXTURE0);
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferSubData(GL_ARRAY_BUFFER, 0, sizeof quad, quad);
    glDisable(GL_BLEND);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glBindVertexArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindTexture(GL_TEXTURE_2D, 0);
    glUseProgram(0);
  }
};

Rect camera_image_rect(const Rect& r, int width, int height) {
  const double top = 34, bottom = 24, side = 8;  // the title above, the status line below
  const double sw = std::max(1.0, r.w - 2 * side), sh = std::max(1.0, r.h - top - bottom);
  const double scale = std::min(sw / std::max(width, 1), sh / std::max(height, 1));
  const double w = std::floor(width * scale), h = std::floor(height * scale);
  return {std::round(r.x + (r.w - w) / 2), std::round(r.y + top + (sh - h) / 2), w, h};
}

namespace {

void draw_camera_view(Renderer::Impl& im, const Rect& r, const Snapshot& s,
                      const CameraViewOptions& o) {
  Canvas& cv = im.canvas;
  im.panel(r, o.labels ? "Camera" : nullptr);
  const CameraFrame* f = s.camera.get();
  const bool image =
      f && f->width > 0 && f->height > 0 &&
      f->pixels.size() == static_cast<std::size_t>(f->width) * static_cast<std::size_t>(f->height);
  if (!image) {
    cv.text(r.centre(), f ? "no image (the video ended)" : "no camera (sensor.kind = \"ideal\")",
            FontSize::normal, kMuted, Align::centre, VAlign::middle);
    im.border(r);
    cv.clip_none();
    return;
  }
  const Rect ir = camera_image_rect(r, f->width, f->height);
  cv.flush();  // the panel under the image
  if (!im.camera) im.camera = std::make_shared<CameraTexture>();
  im.camera->draw(*f, ir, im.fb_w, im.fb_h);
  cv.stroke_rect({ir.x - 0.5, ir.y - 0.5, ir.w + 1, ir.h + 1}, 1, kBorder);

  // Image pixel (u, v), centres at integers as OpenCV gives them, to framebuffer pixels.
  const double sx = ir.w / f->width, sy = ir.h / f->height;
  auto P = [&](const std::array<double, 2>& p) {
    return Vec2(ir.x + (p[0] + 0.5) * sx, ir.y + (p[1] + 0.5) * sy);
  };
  cv.clip(ir);
  for (int i = 0; i < 3; ++i) {
    const CameraMarker& m = f->markers[i];
    if (!m.found) continue;
    std::vector<Vec2> outline;
    for (const auto& c : m.corners) outline.push_back(P(c));
    cv.polyline(outline, 2.5f, kFeature[i], true);
    const Vec2 c = P(m.centre);
    cv.line(c - Vec2(6, 0), c + Vec2(6, 0), 1.5f, kFeature[i]);
    cv.line(c - Vec2(0, 6), c + Vec2(0, 6), 1.5f, kFeature[i]);
    if (o.labels) {
      // Above the outline for features 1 and 3, below for 2, so that neighbours do not overlap.
      double top = outline[0].y(), bottom = outline[0].y();
      for (const Vec2& q : outline) {
        top = std::min(top, q.y());
        bottom = std::max(bottom, q.y());
      }
      const bool below = i == 1;
      const Vec2 at(c.x(), below ? bottom + 4 : top - 4);
      const std::string label = format("id %d  y%d %+.3f", m.id, i + 1, m.y);
      const float w = cv.text_width(label, FontSize::small);
      const double lh = cv.line_height(FontSize::small);
      const Rect box{at.x() - w / 2 - 3, below ? at.y() : at.y() - lh, w + 6.0, lh};
      cv.fill_rect(box, Color{1, 1, 1, 0.8f});
      cv.text({at.x(), box.y + lh / 2}, label, FontSize::small, kFeature[i], Align::centre,
              VAlign::middle);
    }
  }
  if (!f->valid) {
    // LOST: a red frame round the image and the flag at its top left.
    cv.stroke_rect({ir.x + 2, ir.y + 2, ir.w - 4, ir.h - 4}, 4, kWarn);
    const std::string flag = "LOST";
    const float w = cv.text_width(flag, FontSize::large);
    const double lh = cv.line_height(FontSize::large);
    cv.fill_rect({ir.x + 8, ir.y + 8, w + 12.0, lh + 6}, kWarn);
    cv.text({ir.x + 14, ir.y + 11}, flag, FontSize::large, kPanel, Align::left, VAlign::top);
  }
  cv.clip(r);
  if (o.labels) {
    cv.text({r.x + r.w - 10, r.y + 8},
            format("t = %.2f s  frame %llu", f->t, static_cast<unsigned long long>(f->index)),
            FontSize::small, kMuted, Align::right, VAlign::top);
    const std::string status =
        f->valid ? format("%d/3 markers  %.2f ms  y = (%.3f, %.3f, %.3f)", f->found, f->detect_ms,
                          f->markers[0].y, f->markers[1].y, f->markers[2].y)
                 : format("%d/3 markers  %.2f ms  LOST: safe command", f->found, f->detect_ms);
    cv.text({r.x + 10, r.y + r.h - 6}, status, FontSize::small, f->valid ? kText : kWarn,
            Align::left, VAlign::bottom);
  }
  im.border(r);
  cv.clip_none();
}

class CameraView final : public ViewOf<CameraViewOptions> {
 public:
  std::string_view name() const override { return "camera"; }
  std::string_view description() const override {
    return "camera image: detected markers, their ids and y, LOST frames";
  }
  Placement placement() const override { return {Place::right_top, 0.46}; }
  bool shown(const Snapshot& s) const override { return s.camera != nullptr; }

 protected:
  void paint(Renderer& rd, const Rect& r, const Snapshot& s,
             const CameraViewOptions& o) const override {
    draw_camera_view(impl(rd), r, s, o);
  }
};

}  // namespace

PANSERVO_REGISTER_VIEW(CameraView, 40);

}  // namespace panservo::render
