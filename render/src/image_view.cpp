// The image view: the camera's image line, the features now and at the goal, the FOV edges and
// the features' history below the line.
#include <algorithm>
#include <cmath>

#include "panservo/render/style.hpp"
#include "renderer_impl.hpp"

namespace panservo::render {

using namespace style;

namespace {

constexpr double kImageRange = 1.25;  // the image view shows y in [-1.25, 1.25]
constexpr double kImageMargin = 16;   // pixels left and right

}  // namespace

double image_x_to_pixel(const Rect& r, double y) {
  const double w = r.w - 2 * kImageMargin;
  return r.x + kImageMargin + (y + kImageRange) / (2 * kImageRange) * w;
}

double image_line_row(const Rect& r) {
  return std::round(r.y + 58) + 0.5;
}

namespace {

void draw_image_view(Renderer::Impl& im, const Rect& r, const Snapshot& s,
                     const ImageViewOptions& o) {
  Canvas& cv = im.canvas;
  // Narrow (beside a camera view): a shorter title, the readout at the bottom, shorter labels.
  const bool narrow = r.w < 420;
  im.panel(r, o.labels ? (narrow ? "Image view" : "Image view (camera line)") : nullptr);
  const double row = image_line_row(r);
  const double xl = image_x_to_pixel(r, -1), xr = image_x_to_pixel(r, 1);
  // Outside the field of view.
  const double hist_bottom = r.y + r.h - 22;
  cv.fill_rect({r.x, row - 16, xl - r.x, hist_bottom - row + 16}, Color{0.85f, 0.85f, 0.87f, 1});
  cv.fill_rect({xr, row - 16, r.x + r.w - xr, hist_bottom - row + 16},
               Color{0.85f, 0.85f, 0.87f, 1});
  cv.line({image_x_to_pixel(r, -kImageRange), row}, {image_x_to_pixel(r, kImageRange), row}, 1,
          kMuted);
  cv.line({xl, row}, {xr, row}, 2.5f, kText);
  for (double t : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
    const double px = image_x_to_pixel(r, t);
    cv.line({px, row + 2}, {px, row + 7}, 1, kText);
    // -1 and 1 sit on the FOV edges' dashed lines: their labels go outside the edges.
    const Align a = t <= -1.0 ? Align::right : t >= 1.0 ? Align::left : Align::centre;
    const double dx = t <= -1.0 ? -4 : t >= 1.0 ? 4 : 0;
    if (o.labels)
      cv.text({px + dx, row + 9}, tick_label(t, 0.5), FontSize::small, kText, a, VAlign::top);
  }
  for (double px : {xl, xr})
    cv.dashed_polyline({{px, row - 16}, {px, hist_bottom}}, 1.5f, kWarn, 5, 4);
  if (o.labels) {
    const char* fov = narrow ? "FOV" : "FOV edge";
    cv.text({xl - 4, row - 18}, fov, FontSize::small, kWarn, Align::right, VAlign::bottom);
    cv.text({xr + 4, row - 18}, fov, FontSize::small, kWarn, Align::left, VAlign::bottom);
  }

  // The features at the goal (rings) and now (discs).
  const Vec3 yg = c(s.sensor, s.nf.z_goal);
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(yg[i])) continue;
    const Vec2 gp(image_x_to_pixel(r, std::clamp(yg[i], -kImageRange, kImageRange)), row);
    cv.ring(gp, 8, 2, kFeature[i]);
    if (o.labels)
      cv.text(gp + Vec2(0, -11), format("y%d*", i + 1), FontSize::small, kFeature[i], Align::centre,
              VAlign::bottom);
  }
  const Vec3 y = c(s.sensor, s.current.x.z());
  const bool seen = s.current.valid;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(y[i])) continue;
    const double yc = std::clamp(y[i], -kImageRange, kImageRange);
    const Vec2 fp(image_x_to_pixel(r, yc), row);
    cv.fill_disc(fp, 5, seen ? kFeature[i] : kFeature[i].with_alpha(0.35f));
    if (o.labels)
      cv.text(fp + Vec2(0, 22), format("y%d", i + 1), FontSize::small, kFeature[i], Align::centre,
              VAlign::top);
  }
  if (o.labels) {
    cv.text(
        narrow ? Vec2(r.x + r.w - 10, r.y + r.h - 4) : Vec2(r.x + r.w - 10, r.y + 8),
        seen ? format("y = (%.3f, %.3f, %.3f)", y[0], y[1], y[2]) : std::string("landmark lost"),
        FontSize::small, seen ? kMuted : kWarn, Align::right,
        narrow ? VAlign::bottom : VAlign::top);
  }

  // History: y_i over the last seconds, time going down from now.
  const double top = row + 40;
  if (o.history && hist_bottom - top > 30 && !s.trace.empty()) {
    const double t_now = s.current.t, span = std::max(o.history_s, 0.1);
    auto ty = [&](double t) { return top + (t_now - t) / span * (hist_bottom - top); };
    cv.clip({r.x, top, r.w, hist_bottom - top});
    for (int i = 0; i < 3; ++i) {
      std::vector<Vec2> pts;
      auto flush_pts = [&] {
        cv.polyline(pts, 1.6f, kFeature[i]);
        pts.clear();
      };
      for (const Sample& q : s.trace) {
        if (q.t < t_now - span - 0.05 || q.t > t_now + 1e-9) continue;
        if (!q.valid || !std::isfinite(q.y[i])) {
          flush_pts();
          continue;
        }
        pts.emplace_back(image_x_to_pixel(r, std::clamp(q.y[i], -kImageRange, kImageRange)),
                         ty(q.t));
      }
      flush_pts();
    }
    cv.clip(r);
    if (o.labels) {
      for (int k = 0; k <= 4; ++k) {
        const double dt = span * k / 4.0;
        const double py = ty(t_now - dt);
        cv.line({r.x + 4, py}, {r.x + 10, py}, 1, kMuted);
        const std::string label = k == 0            ? std::string("now")
                                  : narrow && k < 4 ? format("−%.3g", dt)
                                                    : format("−%.3g s", dt);
        cv.text({r.x + 12, py}, label, FontSize::small, kMuted, Align::left, VAlign::middle);
      }
    }
  }
  im.border(r);
  cv.clip_none();
}

class ImageView final : public ViewOf<ImageViewOptions> {
 public:
  std::string_view name() const override { return "image"; }
  std::string_view description() const override {
    return "camera image line: features now, at the goal, their history";
  }
  Placement placement() const override { return {Place::right_top}; }

 protected:
  void paint(Renderer& rd, const Rect& r, const Snapshot& s,
             const ImageViewOptions& o) const override {
    draw_image_view(impl(rd), r, s, o);
  }
};

}  // namespace

PANSERVO_REGISTER_VIEW(ImageView, 20);

}  // namespace panservo::render
