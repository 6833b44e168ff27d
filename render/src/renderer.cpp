#include "panservo/render/renderer.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "canvas.hpp"
#include "levelset.hpp"
#include "panservo/render/style.hpp"

namespace panservo::render {

using namespace style;

namespace {

std::string find_font() {
  namespace fs = std::filesystem;
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("PANSERVO_ASSETS_DIR")) dirs.emplace_back(env);
#ifdef PANSERVO_ASSETS_DIR
  dirs.emplace_back(PANSERVO_ASSETS_DIR);
#endif
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path() / "assets");
    dirs.push_back(exe.parent_path().parent_path() / "share" / "panservo" / "assets");
  }
  for (const fs::path& d : dirs) {
    const fs::path f = d / "fonts" / "DejaVuSans.ttf";
    if (fs::exists(f, ec)) return f.string();
  }
  // Debian's fonts-dejavu-core.
  const fs::path deb = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  if (fs::exists(deb, ec)) return deb.string();
  throw RenderError(
      "cannot find the font DejaVuSans.ttf: set PANSERVO_ASSETS_DIR to the assets folder or "
      "install fonts-dejavu-core");
}

bool finite2(const Vec2& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y());
}

// A short plot series.
struct Series {
  const char* name;
  Color color;
  double (*get)(const Sample&);
};

}  // namespace

struct Renderer::Impl {
  Canvas canvas{find_font()};
  LevelSetLayer levels;
  int fb_w = 1, fb_h = 1;

  void panel(const Rect& r, const char* title);
  void legend(const Rect& r, const std::vector<std::pair<std::string, Color>>& items, bool right);
  void colorbar(const Rect& r, const std::vector<double>& levels);
  void task_axes(const Rect& r, const ViewTransform& v);
  void plot_panel(const Rect& r, const Snapshot& s, double t0, double t1,
                  const std::vector<Series>& series, const char* unit, bool time_labels,
                  bool legend_on);
};

AllLayout layout_all(const Rect& r) {
  AllLayout l;
  const double tw = std::round(r.w * 0.58);
  l.task = {r.x, r.y, tw, r.h};
  const double ih = std::round(r.h * 0.30);
  l.image = {r.x + tw, r.y, r.w - tw, ih};
  l.plots = {r.x + tw, r.y + ih, r.w - tw, r.h - ih};
  return l;
}

double slice_alpha(const Snapshot& s, Slice slice) {
  return slice == Slice::camera ? s.current.x.alpha : s.nf.z_goal[2];
}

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

ViewTransform default_view(const Rect& r, const Snapshot& s) {
  const double h = s.sensor.h;
  Vec2 lo(-1.6 * h, -0.4 * h), hi(1.6 * h, 0.3 * h);
  auto add = [&](const Vec2& p) {
    if (!finite2(p)) return;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  add(s.nf.z_goal.head<2>() + Vec2(-0.3, -0.3));
  add(s.nf.z_goal.head<2>() + Vec2(0.3, 0.3));
  add(Vec2(s.current.x.p1, s.current.x.p2) + Vec2(-0.4, -0.4));
  add(Vec2(s.current.x.p1, s.current.x.p2) + Vec2(0.4, 0.4));
  for (const Sample& x : s.trace) add({x.x.p1, x.x.p2});
  if (!s.trace.empty()) {
    add(Vec2(s.trace.front().x.p1, s.trace.front().x.p2) + Vec2(-0.4, -0.4));
    add(Vec2(s.trace.front().x.p1, s.trace.front().x.p2) + Vec2(0.4, 0.4));
  }
  return ViewTransform::fit(r, lo, hi, 36);
}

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

void Renderer::Impl::legend(const Rect& r, const std::vector<std::pair<std::string, Color>>& items,
                            bool right) {
  if (items.empty()) return;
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
}

void Renderer::Impl::colorbar(const Rect& r, const std::vector<double>& levels) {
  const int n = static_cast<int>(levels.size());
  const double bx = r.x + r.w - 58, by = r.y + r.h * 0.28, bw = 14, bh = r.h * 0.44;
  if (bh < 60) return;
  canvas.fill_rect({bx - 4, by - 24, 56, bh + 34}, Color{1, 1, 1, 0.8f});
  canvas.text({bx + bw / 2, by - 8}, "φ", FontSize::normal, kText, Align::centre);
  // phi = 0 at the bottom, 1 at the top; band i spans [levels[i-1], levels[i]].
  auto yof = [&](double phi) { return by + bh * (1 - phi); };
  double lo = 0;
  for (int i = 0; i <= n; ++i) {
    const double hi = i < n ? levels[static_cast<std::size_t>(i)] : 1.0;
    canvas.fill_rect({bx, yof(hi), bw, yof(lo) - yof(hi)}, band_color(i, n));
    lo = hi;
  }
  canvas.stroke_rect({bx, by, bw, bh}, 1, kBorder);
  double last_y = 1e9;
  for (int i = n - 1; i >= -1; --i) {
    const double l = i >= 0 ? levels[static_cast<std::size_t>(i)] : 0.0;
    const double y = yof(l);
    canvas.line({bx + bw, y}, {bx + bw + 4, y}, 1, kText);
    if (std::abs(y - last_y) >= 11 || i == -1) {
      if (std::abs(y - last_y) < 11) continue;
      canvas.text({bx + bw + 6, y}, format("%g", l), FontSize::small, kText, Align::left,
                  VAlign::middle);
      last_y = y;
    }
  }
  canvas.text({bx + bw + 6, yof(1.0)}, "1", FontSize::small, kText, Align::left, VAlign::middle);
}

void Renderer::Impl::task_axes(const Rect& r, const ViewTransform& v) {
  const Vec2 w0 = v.pixel_to_world(r, {r.x, r.y + r.h}), w1 = v.pixel_to_world(r, {r.x + r.w, r.y});
  double sx = 0, sy = 0;
  const auto tx = nice_ticks(w0.x(), w1.x(), std::max(2, static_cast<int>(r.w / 110)), &sx);
  const auto ty = nice_ticks(w0.y(), w1.y(), std::max(2, static_cast<int>(r.h / 90)), &sy);
  const Color tick{0.2f, 0.2f, 0.25f, 0.9f};
  for (double x : tx) {
    const double px = v.world_to_pixel(r, {x, 0}).x();
    if (px < r.x + 30 || px > r.x + r.w - 10) continue;
    canvas.line({px, r.y + r.h}, {px, r.y + r.h - 6}, 1, tick);
    canvas.text({px, r.y + r.h - 8}, tick_label(x, sx), FontSize::small, kText, Align::centre,
                VAlign::bottom);
  }
  for (double y : ty) {
    const double py = v.world_to_pixel(r, {0, y}).y();
    if (py < r.y + 40 || py > r.y + r.h - 24) continue;
    canvas.line({r.x, py}, {r.x + 6, py}, 1, tick);
    canvas.text({r.x + 8, py}, tick_label(y, sy), FontSize::small, kText, Align::left,
                VAlign::middle);
  }
  canvas.text({r.x + r.w - 8, r.y + r.h - 8}, "x [m]", FontSize::small, kMuted, Align::right,
              VAlign::bottom);
  canvas.text({r.x + 8, r.y + 36}, "y [m]", FontSize::small, kMuted, Align::left, VAlign::top);
}

void Renderer::draw_task(const Rect& r, const Snapshot& s, const TaskViewOptions& o) {
  Impl& im = *impl_;
  Canvas& cv = im.canvas;
  const ViewTransform& v = o.view;
  auto P = [&](const Vec2& w) { return v.world_to_pixel(r, w); };
  const double alpha = slice_alpha(s, o.slice);
  cv.clip(r);
  // The bands cover the whole rectangle; without them, the background.
  if (!o.bands) cv.fill_rect(r, kBackground);
  cv.flush();

  if (o.bands || o.contours || o.visible_boundary) {
    LevelSetParams lp;
    lp.sensor = s.sensor;
    lp.nf = s.nf;
    lp.alpha = alpha;
    lp.levels = o.levels;
    lp.bands = o.bands;
    lp.contours = o.contours;
    lp.boundary = o.visible_boundary;
    lp.contour_width_px = o.contour_width_px;
    im.levels.draw(im.fb_w, im.fb_h, r, v, lp, o.interactive ? o.interactive_step_px : 1);
  }

  auto to_px = [&](const std::vector<Vec2>& poly) {
    std::vector<Vec2> out;
    out.reserve(poly.size());
    for (const Vec2& p : poly) out.push_back(P(p));
    return out;
  };
  if (o.terrain) {
    for (const TerrainPatch& t : s.terrain.patches) {
      const auto px = to_px(t.polygon);
      const float mu = static_cast<float>(std::clamp(t.friction, 0.0, 1.2) / 1.2);
      const Color fill{0.55f + 0.3f * (1 - mu), 0.70f, 0.85f - 0.45f * mu, 0.35f};
      cv.fill_convex(px, fill);
      cv.polyline(px, 1.2f, Color{0.25f, 0.35f, 0.45f, 0.9f}, true);
      if (o.labels && !px.empty())
        cv.text(P(polygon_centroid(t.polygon)), format("μ %.2f", t.friction), FontSize::small,
                kText, Align::centre, VAlign::middle);
    }
    for (std::size_t i = 0; i < s.terrain.slabs.size(); ++i) {
      const TerrainSlab& sl = s.terrain.slabs[i];
      std::vector<Vec2> poly = sl.polygon;
      if (i < s.slab_poses.size()) {  // RobotBackend::movable_pose's convention
        const Vec3& q = s.slab_poses[i];
        const double ca = std::cos(q[2]), sa = std::sin(q[2]);
        for (Vec2& p : poly) p = Vec2(q[0] + ca * p.x() - sa * p.y(), q[1] + sa * p.x() + ca * p.y());
      }
      const auto px = to_px(poly);
      cv.fill_convex(px, Color{0.62f, 0.46f, 0.30f, 0.55f});
      cv.polyline(px, 1.5f, Color{0.35f, 0.22f, 0.10f, 1}, true);
    }
    for (const Obstacle& ob : s.terrain.obstacles) {
      const auto px = to_px(ob.polygon);
      cv.fill_convex(px, Color{0.28f, 0.29f, 0.32f, 0.92f});
      cv.polyline(px, 1.2f, Color{0.1f, 0.1f, 0.12f, 1}, true);
    }
  }

  if (o.field_arrows && o.arrow_spacing_px >= 8) {
    const double sp = o.arrow_spacing_px;
    for (double py = r.y + sp / 2; py < r.y + r.h; py += sp) {
      for (double px = r.x + sp / 2; px < r.x + r.w; px += sp) {
        const Vec2 w = v.pixel_to_world(r, {px, py});
        const NfEval e = phi_z(s.sensor, s.nf, Vec3(w.x(), w.y(), alpha));
        if (!e.inside) continue;
        const Vec2 f(-e.grad[0], -e.grad[1]);
        const double n = f.norm();
        if (!(n > 1e-12) || !std::isfinite(n)) continue;
        const double len = sp * 0.85 * n / (n + 0.15);
        const Vec2 d(f.x() / n, -f.y() / n);
        cv.arrow({px, py}, Vec2(px, py) + d * len, 1.2f, 5, Color{0.10f, 0.12f, 0.30f, 0.75f});
      }
    }
  }

  const BodyState& x = s.current.x;
  const Vec2 p(x.p1, x.p2);
  if (o.fov && finite2(p)) {
    // Field-of-view wedge: optical axis (-sin alpha, cos alpha), image axis (cos alpha, sin
    // alpha); the edges are where y = -1 and y = +1.
    const Vec2 ax(-std::sin(x.alpha), std::cos(x.alpha)),
        im_ax(std::cos(x.alpha), std::sin(x.alpha));
    const double len = std::max(1.25 * p.norm(), 1.0) * 1.15;
    const Vec2 e0 = (ax - s.sensor.tan_half_fov * im_ax).normalized();
    const Vec2 e1 = (ax + s.sensor.tan_half_fov * im_ax).normalized();
    const Vec2 a = P(p), b = P(p + e0 * len), c = P(p + e1 * len);
    cv.fill_triangle(a, b, c, kFov);
    cv.line(a, b, 1.2f, kFovEdge);
    cv.line(a, c, 1.2f, kFovEdge);
    cv.dashed_polyline({a, P(p + ax * len)}, 1.0f, kFovEdge, 6, 5);
  }

  std::vector<std::pair<std::string, Color>> legend_items;
  if (o.trajectory && !s.trace.empty()) {
    std::vector<Vec2> pts;
    pts.reserve(s.trace.size() + 1);
    for (const Sample& q : s.trace) {
      const Vec2 pt = P({q.x.p1, q.x.p2});
      if (pts.empty() || (pt - pts.back()).norm() >= 1.0) pts.push_back(pt);
    }
    if (s.current.t > s.trace.back().t) pts.push_back(P(p));
    cv.polyline(pts, 2.0f, kTrajectory);
    const Vec2 st = pts.front();
    cv.stroke_rect({st.x() - 5, st.y() - 5, 10, 10}, 1.5f, kTrajectory);
    legend_items.emplace_back("trajectory", kTrajectory);
  }
  for (const Polyline& pl : o.extra) {
    std::vector<Vec2> pts = to_px(pl.points);
    cv.dashed_polyline(pts, pl.width_px, pl.color, 9, 5);
    if (!pl.label.empty()) legend_items.emplace_back(pl.label, pl.color);
  }
  if (o.visible_boundary) legend_items.emplace_back("boundary of V", kBoundary);

  // Beacon: the bar and its three features at (s h, 0).
  const double h = s.sensor.h;
  cv.line(P({-h, 0}), P({h, 0}), 2.0f, Color{0.3f, 0.3f, 0.3f, 1});
  for (int i = 0; i < 3; ++i) {
    const Vec2 fp = P({(i - 1) * h, 0});
    cv.fill_disc(fp, 6.5f, Color{1, 1, 1, 1});
    cv.fill_disc(fp, 5.0f, kFeature[i]);
    if (o.labels)
      cv.text(fp + Vec2(0, -10), format("%d", i + 1), FontSize::small, kFeature[i], Align::centre,
              VAlign::bottom);
  }

  // Goal: a ring with a dot, and the direction the camera looks there.
  const Vec2 g(s.nf.z_goal[0], s.nf.z_goal[1]);
  const Vec2 gp = P(g);
  const Vec2 gax(-std::sin(s.nf.z_goal[2]), std::cos(s.nf.z_goal[2]));
  cv.arrow(gp, gp + Vec2(gax.x(), -gax.y()) * 26, 1.5f, 7, kGoal);
  cv.ring(gp, 10, 2.0f, kGoal);
  cv.fill_disc(gp, 3.5f, kGoal);
  if (o.labels)
    cv.text(gp + Vec2(13, 12), "goal", FontSize::small, kGoal, Align::left, VAlign::middle);

  // Robot: body oriented by theta, at least 22 px long; the camera at its origin.
  if (finite2(p)) {
    const double L = std::max(0.34, 22 * v.m_per_px), W = L * 0.62;
    const Vec2 fw(std::cos(x.theta), std::sin(x.theta)), sd(-fw.y(), fw.x());
    const std::vector<Vec2> body = {
        P(p + fw * (0.62 * L) + sd * 0.0), P(p + fw * (0.30 * L) + sd * (W / 2)),
        P(p - fw * (0.45 * L) + sd * (W / 2)), P(p - fw * (0.45 * L) - sd * (W / 2)),
        P(p + fw * (0.30 * L) - sd * (W / 2))};
    cv.fill_convex(body, kRobot);
    cv.polyline(body, 1.5f, kRobotEdge, true);
    const Vec2 cp = P(p);
    const Vec2 cax(-std::sin(x.alpha), -std::cos(x.alpha));
    cv.line(cp, cp + cax * 12, 3.0f, kCamera);
    cv.fill_disc(cp, 3.5f, kCamera);
  }

  if (o.axes) im.task_axes(r, v);
  if (o.labels) {
    const char* which = o.slice == Slice::camera ? "camera" : "goal";
    cv.fill_rect({r.x, r.y, r.w, 30}, Color{1, 1, 1, 0.78f});
    cv.text({r.x + 10, r.y + 8},
            format("Task view   φ on α = %.3f rad (%s)   t = %.2f s", alpha, which, s.current.t),
            FontSize::large, kText, Align::left, VAlign::top);
    if (!s.current.valid)
      cv.text({r.x + r.w - 10, r.y + 8}, "landmark lost", FontSize::large, kWarn, Align::right,
              VAlign::top);
    if (o.bands || o.contours) im.colorbar(r, o.levels);
    Rect lr = r;
    lr.y += 30;
    im.legend(lr, legend_items, false);
  }
  cv.stroke_rect({r.x + 0.5, r.y + 0.5, r.w - 1, r.h - 1}, 1, kBorder);
  cv.clip_none();
}

void Renderer::draw_image(const Rect& r, const Snapshot& s, const ImageViewOptions& o) {
  Impl& im = *impl_;
  Canvas& cv = im.canvas;
  im.panel(r, o.labels ? "Image view (camera line)" : nullptr);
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
    if (o.labels)
      cv.text({px, row + 9}, tick_label(t, 0.5), FontSize::small, kText, Align::centre,
              VAlign::top);
  }
  for (double px : {xl, xr})
    cv.dashed_polyline({{px, row - 16}, {px, hist_bottom}}, 1.5f, kWarn, 5, 4);
  if (o.labels) {
    cv.text({xl - 4, row - 18}, "FOV edge", FontSize::small, kWarn, Align::right, VAlign::bottom);
    cv.text({xr + 4, row - 18}, "FOV edge", FontSize::small, kWarn, Align::left, VAlign::bottom);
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
        {r.x + r.w - 10, r.y + 8},
        seen ? format("y = (%.3f, %.3f, %.3f)", y[0], y[1], y[2]) : std::string("landmark lost"),
        FontSize::small, seen ? kMuted : kWarn, Align::right, VAlign::top);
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
        cv.text({r.x + 12, py}, k == 0 ? std::string("now") : format("−%.3g s", dt),
                FontSize::small, kMuted, Align::left, VAlign::middle);
      }
    }
  }
  cv.stroke_rect({r.x + 0.5, r.y + 0.5, r.w - 1, r.h - 1}, 1, kBorder);
  cv.clip_none();
}

void Renderer::Impl::plot_panel(const Rect& r, const Snapshot& s, double t0, double t1,
                                const std::vector<Series>& series, const char* unit,
                                bool time_labels, bool legend_on) {
  // Data range over the samples in [t0, t1].
  double lo = 1e300, hi = -1e300;
  for (const Sample& q : s.trace) {
    if (q.t < t0 || q.t > t1 || q.out.status != Status::ok) continue;
    for (const Series& se : series) {
      const double v = se.get(q);
      if (!std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (lo > hi) {
    lo = 0;
    hi = 1;
  }
  if (hi - lo < 1e-9) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double pad = (hi - lo) * 0.08;
  lo -= pad;
  hi += pad;
  const Rect plot{r.x + 58, r.y + 16, r.w - 70, r.h - (time_labels ? 50 : 22)};
  if (plot.w < 20 || plot.h < 20) return;
  auto X = [&](double t) { return plot.x + (t - t0) / (t1 - t0) * plot.w; };
  auto Y = [&](double v) { return plot.y + plot.h - (v - lo) / (hi - lo) * plot.h; };
  canvas.fill_rect(plot, Color{1, 1, 1, 1});
  double ys = 0, ts = 0;
  for (double v : nice_ticks(lo, hi, std::max(2, static_cast<int>(plot.h / 28)), &ys)) {
    const double py = Y(v);
    canvas.line({plot.x, py}, {plot.x + plot.w, py}, 1, kGrid);
    canvas.line({plot.x - 5, py}, {plot.x, py}, 1, kText);
    canvas.text({plot.x - 7, py}, tick_label(v, ys), FontSize::small, kText, Align::right,
                VAlign::middle);
  }
  for (double t : nice_ticks(t0, t1, std::max(2, static_cast<int>(plot.w / 70)), &ts)) {
    const double px = X(t);
    canvas.line({px, plot.y}, {px, plot.y + plot.h}, 1, kGrid);
    canvas.line({px, plot.y + plot.h}, {px, plot.y + plot.h + 4}, 1, kText);
    if (time_labels)
      canvas.text({px, plot.y + plot.h + 6}, tick_label(t, ts), FontSize::small, kText,
                  Align::centre, VAlign::top);
  }
  if (lo < 0 && hi > 0) canvas.line({plot.x, Y(0)}, {plot.x + plot.w, Y(0)}, 1, kMuted);
  canvas.clip(plot);
  for (const Series& se : series) {
    std::vector<Vec2> pts;
    for (const Sample& q : s.trace) {
      const double v = se.get(q);
      if (q.out.status != Status::ok || !std::isfinite(v)) {
        canvas.polyline(pts, 1.8f, se.color);
        pts.clear();
        continue;
      }
      if (q.t < t0 - 1e-9 || q.t > t1 + 1e-9) continue;
      const Vec2 pt(X(q.t), Y(v));
      // Points closer than a pixel to the last one kept add triangles but nothing visible.
      if (!pts.empty() && std::abs(pt.x() - pts.back().x()) < 1 &&
          std::abs(pt.y() - pts.back().y()) < 1)
        continue;
      pts.push_back(pt);
    }
    canvas.polyline(pts, 1.8f, se.color);
  }
  if (s.current.t >= t0 && s.current.t <= t1)
    canvas.line({X(s.current.t), plot.y}, {X(s.current.t), plot.y + plot.h}, 1,
                Color{0.3f, 0.3f, 0.3f, 0.6f});
  canvas.clip_none();
  canvas.stroke_rect(plot, 1, kBorder);
  // The unit sits above the plot (the font is not rotated).
  canvas.text({plot.x, r.y + 2}, unit, FontSize::small, kMuted, Align::left, VAlign::top);
  if (time_labels)
    canvas.text({plot.x + plot.w, plot.y + plot.h + 20}, "t [s]", FontSize::small, kMuted,
                Align::right, VAlign::top);
  if (legend_on) {
    std::vector<std::pair<std::string, Color>> items;
    for (const Series& se : series) items.emplace_back(se.name, se.color);
    legend(plot, items, true);
  }
}

void Renderer::draw_plots(const Rect& r, const Snapshot& s, const PlotOptions& o) {
  Impl& im = *impl_;
  im.panel(r, "Plots");
  double t1 = o.t_max > 0 ? o.t_max : s.t_end;
  const double latest = s.trace.empty() ? s.current.t : std::max(s.current.t, s.trace.back().t);
  if (!(t1 > 0)) t1 = latest;
  double t0 = o.t_min;
  if (!(t1 > t0)) t1 = t0 + 1;
  const Color blue{0.13f, 0.36f, 0.80f, 1}, orange{0.92f, 0.48f, 0.05f, 1},
      green{0.10f, 0.58f, 0.25f, 1}, purple{0.55f, 0.20f, 0.70f, 1}, red{0.82f, 0.15f, 0.15f, 1};
  const std::vector<Series> s1 = {{"φ", blue, [](const Sample& q) { return q.out.phi; }}};
  const std::vector<Series> s2 = {{"η", orange, [](const Sample& q) { return q.out.eta; }}};
  const std::vector<Series> s3 = {
      {"|e| [m/s, rad/s]", green, [](const Sample& q) { return q.out.e.norm(); }}};
  const std::vector<Series> s4 = {
      {"θr [rad]", purple, [](const Sample& q) { return q.out.theta_r; }}};
  const std::vector<Series> s5 = {
      {"v1 [m/s²]", blue, [](const Sample& q) { return q.out.cmd.v1; }},
      {"v3 [rad/s²]", red, [](const Sample& q) { return q.out.cmd.v3; }},
      {"u2 [rad/s]", green, [](const Sample& q) { return q.out.cmd.u2; }}};
  constexpr int kPanels = 5;
  const double top = r.y + 32, avail = r.h - 32 - 4;
  const double weights[kPanels] = {0.8, 0.8, 0.8, 0.8, 1.2};
  const double sum = 4.4, extra = 26;  // the bottom panel carries the time labels
  const double unit_h = (avail - extra) / sum;
  double y = top;
  const std::vector<Series>* all[kPanels] = {&s1, &s2, &s3, &s4, &s5};
  const char* units[kPanels] = {"φ [-]", "η [-]", "|e|", "θr [rad]", "cmd"};
  for (int i = 0; i < kPanels; ++i) {
    const double hgt = unit_h * weights[i] + (i == kPanels - 1 ? extra : 0);
    im.plot_panel({r.x, y, r.w, hgt}, s, t0, t1, *all[i], units[i], i == kPanels - 1, o.legend);
    y += hgt;
  }
  im.canvas.clip(r);
  im.canvas.stroke_rect({r.x + 0.5, r.y + 0.5, r.w - 1, r.h - 1}, 1, kBorder);
  im.canvas.clip_none();
}

void Renderer::draw_all(const Rect& r, const Snapshot& s, const TaskViewOptions& task,
                        const ImageViewOptions& image, const PlotOptions& plots) {
  const AllLayout l = layout_all(r);
  draw_task(l.task, s, task);
  draw_image(l.image, s, image);
  draw_plots(l.plots, s, plots);
}

}  // namespace panservo::render
