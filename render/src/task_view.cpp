// The task view: level sets of phi on a slice, terrain, reference-field arrows, the FOV wedge,
// the trajectory and extra polylines, the beacon, the goal, the robot, axes and legend.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "labels.hpp"
#include "panservo/render/style.hpp"
#include "renderer_impl.hpp"

namespace panservo::render {

using namespace style;

namespace {

// The colour bar at the right edge; returns its box (none: w = 0).
Rect colorbar(Canvas& canvas, const Rect& r, const std::vector<double>& levels) {
  const int n = static_cast<int>(levels.size());
  const double bx = r.x + r.w - 58, by = r.y + r.h * 0.28, bw = 14, bh = r.h * 0.44;
  if (bh < 60) return {};
  canvas.fill_rect({bx - 4, by - 24, 56, bh + 34}, Color{1, 1, 1, 0.8f});
  canvas.keep_off({bx - 4, by - 24, 56, bh + 34}, "colour bar", true);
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
  return {bx - 4, by - 24, 56, bh + 34};
}

// The metre ticks along the bottom and left edges and the axes' names; a tick label that would
// touch a label placed before (the names first) is left out.
void task_axes(Labels& lb, const Rect& r, const ViewTransform& v) {
  Canvas& canvas = lb.canvas();
  const Vec2 w0 = v.pixel_to_world(r, {r.x, r.y + r.h}), w1 = v.pixel_to_world(r, {r.x + r.w, r.y});
  double sx = 0, sy = 0;
  const auto tx = nice_ticks(w0.x(), w1.x(), std::max(2, static_cast<int>(r.w / 110)), &sx);
  const auto ty = nice_ticks(w0.y(), w1.y(), std::max(2, static_cast<int>(r.h / 90)), &sy);
  const Color tick{0.2f, 0.2f, 0.25f, 0.9f};
  lb.put({r.x + r.w - 8, r.y + r.h - 8}, "x [m]", FontSize::small, kMuted, Align::right,
         VAlign::bottom);
  std::vector<Labels::Spot> y_name;  // below the title bar, or below what is there (the legend)
  for (int k = 0; k < 16; ++k)
    y_name.push_back({{r.x + 8, r.y + 36 + 14.0 * k}, Align::left, VAlign::top});
  lb.place("y [m]", FontSize::small, kMuted, y_name, false);
  for (double x : tx) {
    const double px = v.world_to_pixel(r, {x, 0}).x();
    if (px < r.x + 30 || px > r.x + r.w - 10) continue;
    canvas.line({px, r.y + r.h}, {px, r.y + r.h - 6}, 1, tick);
    lb.place(tick_label(x, sx), FontSize::small, kText,
             {{{px, r.y + r.h - 8}, Align::centre, VAlign::bottom}}, false);
  }
  for (double y : ty) {
    const double py = v.world_to_pixel(r, {0, y}).y();
    if (py < r.y + 40 || py > r.y + r.h - 24) continue;
    canvas.line({r.x, py}, {r.x + 6, py}, 1, tick);
    lb.place(tick_label(y, sy), FontSize::small, kText,
             {{{r.x + 8, py}, Align::left, VAlign::middle}}, false);
  }
}

constexpr Color kBasinColour[3] = {
    {0.10f, 0.72f, 0.22f, 1}, {0.88f, 0.16f, 0.12f, 1}, {1.00f, 0.68f, 0.05f, 1}};
constexpr const char* kBasinName[3] = {"basin: converged", "basin: landmark lost",
                                       "basin: not settled"};

// The basin map's cells, translucent, each a rectangle about its grid point.
void basin_cells(Canvas& cv, const Rect& r, const ViewTransform& v, const BasinOverlay& b) {
  const std::size_t nx = b.p1.size(), ny = b.p2.size();
  if (nx < 2 || ny < 2 || b.outcome.size() != nx * ny) return;
  const double hx = (b.p1.back() - b.p1.front()) / static_cast<double>(nx - 1) / 2;
  const double hy = (b.p2.back() - b.p2.front()) / static_cast<double>(ny - 1) / 2;
  const float a = b.stale ? 0.18f : 0.42f;
  for (std::size_t j = 0; j < ny; ++j)
    for (std::size_t i = 0; i < nx; ++i) {
      const int oc = b.outcome[j * nx + i];
      if (oc < 0 || oc > 2) continue;
      const Vec2 lo = v.world_to_pixel(r, {b.p1[i] - hx, b.p2[j] - hy});
      const Vec2 hi = v.world_to_pixel(r, {b.p1[i] + hx, b.p2[j] + hy});
      Color c = kBasinColour[oc];
      c.a = a;
      cv.fill_rect({std::min(lo.x(), hi.x()), std::min(lo.y(), hi.y()), std::abs(hi.x() - lo.x()),
                    std::abs(hi.y() - lo.y())},
                   c);
    }
}

}  // namespace

double slice_alpha(const Snapshot& s, Slice slice) {
  return slice == Slice::camera ? s.current.x.alpha : s.nf.z_goal[2];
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

namespace {

// The level sets of phi on the slice (bands, contours, the boundary of V).
void draw_levels(Renderer::Impl& im, const Rect& r, const Snapshot& s, const TaskViewOptions& o,
                 double alpha) {
  if (!o.bands && !o.contours && !o.visible_boundary) return;
  LevelSetParams lp;
  lp.sensor = s.sensor;
  lp.nf = s.nf;
  lp.alpha = alpha;
  lp.levels = o.levels;
  lp.bands = o.bands;
  lp.contours = o.contours;
  lp.boundary = o.visible_boundary;
  lp.contour_width_px = o.contour_width_px;
  im.levels.draw(im.fb_w, im.fb_h, r, o.view, lp, o.interactive ? o.interactive_step_px : 1);
}

// World to pixels for one view.
struct Pixels {
  const Rect& r;
  const ViewTransform& v;
  Vec2 operator()(const Vec2& w) const { return v.world_to_pixel(r, w); }
  std::vector<Vec2> operator()(const std::vector<Vec2>& poly) const {
    std::vector<Vec2> out;
    out.reserve(poly.size());
    for (const Vec2& p : poly) out.push_back(v.world_to_pixel(r, p));
    return out;
  }
};

// A text to place once the view's geometry is drawn: at `at`, or near it.
struct PendingLabel {
  Vec2 at;
  std::string text;
  Color color;
  Align align = Align::centre;
  VAlign valign = VAlign::middle;
};

// Friction patches, loose sheets (their "moved" labels are returned) and obstacles.
void draw_terrain(Canvas& cv, const Pixels& P, const Snapshot& s, const TaskViewOptions& o,
                  std::vector<PendingLabel>& labels) {
  for (const TerrainPatch& t : s.terrain.patches) {
    const auto px = P(t.polygon);
    const float mu = static_cast<float>(std::clamp(t.friction, 0.0, 1.2) / 1.2);
    const Color fill{0.55f + 0.3f * (1 - mu), 0.70f, 0.85f - 0.45f * mu, 0.35f};
    cv.fill_convex(px, fill);
    cv.polyline(px, 1.2f, Color{0.25f, 0.35f, 0.45f, 0.9f}, true);
    if (o.labels && !px.empty())
      labels.push_back({P(polygon_centroid(t.polygon)), format("μ %.2f", t.friction), kText});
  }
  for (std::size_t i = 0; i < s.terrain.slabs.size(); ++i) {
    const TerrainSlab& sl = s.terrain.slabs[i];
    std::vector<Vec2> poly = sl.polygon;
    if (i < s.slab_poses.size())
      for (Vec2& p : poly) p = body_to_world(s.slab_poses[i], p);
    const auto px = P(poly);
    cv.fill_convex(px, Color{0.62f, 0.46f, 0.30f, 0.55f});
    cv.polyline(px, 1.5f, Color{0.35f, 0.22f, 0.10f, 1}, true);
    // How far the sheet has moved since t = 0 (its centroid).
    if (o.labels && i < s.slab_poses.size() && i < s.slab_starts.size()) {
      const double moved = slab_moved(sl, s.slab_starts[i], s.slab_poses[i]);
      labels.push_back({P(body_to_world(s.slab_poses[i], polygon_centroid(sl.polygon))),
                        format("moved %.2f m", moved), kText});
    }
  }
  for (const Obstacle& ob : s.terrain.obstacles) {
    const auto px = P(ob.polygon);
    cv.fill_convex(px, Color{0.28f, 0.29f, 0.32f, 0.92f});
    cv.polyline(px, 1.2f, Color{0.1f, 0.1f, 0.12f, 1}, true);
  }
}

// The reference field -grad phi as arrows on a grid of the view.
void draw_field_arrows(Canvas& cv, const Rect& r, const Snapshot& s, const TaskViewOptions& o,
                       double alpha) {
  if (!o.field_arrows || o.arrow_spacing_px < 8) return;
  const double sp = o.arrow_spacing_px;
  for (double py = r.y + sp / 2; py < r.y + r.h; py += sp) {
    for (double px = r.x + sp / 2; px < r.x + r.w; px += sp) {
      const Vec2 w = o.view.pixel_to_world(r, {px, py});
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

// Field-of-view wedge: optical axis (-sin alpha, cos alpha), image axis (cos alpha, sin alpha);
// the edges are where y = -1 and y = +1.
void draw_fov(Canvas& cv, const Pixels& P, const Snapshot& s) {
  const BodyState& x = s.current.x;
  const Vec2 p(x.p1, x.p2);
  if (!finite2(p)) return;
  const Vec2 ax(-std::sin(x.alpha), std::cos(x.alpha)), im_ax(std::cos(x.alpha), std::sin(x.alpha));
  const double len = std::max(1.25 * p.norm(), 1.0) * 1.15;
  const Vec2 e0 = (ax - s.sensor.tan_half_fov * im_ax).normalized();
  const Vec2 e1 = (ax + s.sensor.tan_half_fov * im_ax).normalized();
  const Vec2 a = P(p), b = P(p + e0 * len), c = P(p + e1 * len);
  cv.fill_triangle(a, b, c, kFov);
  cv.line(a, b, 1.2f, kFovEdge);
  cv.line(a, c, 1.2f, kFovEdge);
  cv.dashed_polyline({a, P(p + ax * len)}, 1.0f, kFovEdge, 6, 5);
}

using Legend = std::vector<std::pair<std::string, Color>>;

// The trajectory, where the landmark was lost along it (valid = 0: out of view, or a camera
// frame that failed) and its start.
void draw_trajectory(Canvas& cv, const Pixels& P, const Snapshot& s, Legend& legend) {
  if (s.trace.empty()) return;
  std::vector<Vec2> pts;
  pts.reserve(s.trace.size() + 1);
  for (const Sample& q : s.trace) {
    const Vec2 pt = P({q.x.p1, q.x.p2});
    if (pts.empty() || (pt - pts.back()).norm() >= 1.0) pts.push_back(pt);
  }
  if (s.current.t > s.trace.back().t) pts.push_back(P({s.current.x.p1, s.current.x.p2}));
  cv.polyline(pts, 2.0f, kTrajectory);
  constexpr Color kLost{0.85f, 0.10f, 0.75f, 1};
  bool lost_any = false;
  std::vector<Vec2> lost;
  const Sample* prev = nullptr;
  for (const Sample& q : s.trace) {
    if (!q.valid) {
      if (lost.empty() && prev) lost.push_back(P({prev->x.p1, prev->x.p2}));
      lost.push_back(P({q.x.p1, q.x.p2}));
      lost_any = true;
    } else if (!lost.empty()) {
      lost.push_back(P({q.x.p1, q.x.p2}));
      cv.polyline(lost, 4.0f, kLost);
      lost.clear();
    }
    prev = &q;
  }
  if (!lost.empty()) cv.polyline(lost, 4.0f, kLost);
  const Vec2 st = pts.front();
  cv.stroke_rect({st.x() - 5, st.y() - 5, 10, 10}, 1.5f, kTrajectory);
  legend.emplace_back("trajectory", kTrajectory);
  if (lost_any) legend.emplace_back("landmark lost", kLost);
}

// The extra polylines (dashed) and the marks' shapes; their tags are placed last.
void draw_extras_and_marks(Canvas& cv, const Pixels& P, const TaskViewOptions& o, Legend& legend) {
  for (const Polyline& pl : o.extra) {
    cv.dashed_polyline(P(pl.points), pl.width_px, pl.color, 9, 5);
    if (!pl.label.empty()) legend.emplace_back(pl.label, pl.color);
  }
  for (const Mark& m : o.marks) {
    const Vec2 q = P(m.p);
    if (m.shape == 1) {
      cv.line(q + Vec2(-5, -5), q + Vec2(5, 5), 2.0f, m.color);
      cv.line(q + Vec2(-5, 5), q + Vec2(5, -5), 2.0f, m.color);
    } else if (m.shape == 2) {
      cv.fill_disc(q, 4.0f, m.color);
    } else {
      cv.ring(q, 5.5f, 2.0f, m.color);
    }
    if (!m.label.empty() && std::none_of(legend.begin(), legend.end(),
                                         [&](const auto& it) { return it.first == m.label; }))
      legend.emplace_back(m.label, m.color);
  }
}

// The beacon's bar and its three features at (s h, 0), and the goal: a ring with a dot and the
// direction the camera looks there. Their labels are placed last.
void draw_beacon_and_goal(Canvas& cv, const Pixels& P, const Snapshot& s, const TaskViewOptions& o,
                          std::vector<PendingLabel>& labels) {
  const double h = s.sensor.h;
  cv.line(P({-h, 0}), P({h, 0}), 2.0f, Color{0.3f, 0.3f, 0.3f, 1});
  for (int i = 0; i < 3; ++i) {
    const Vec2 fp = P({(i - 1) * h, 0});
    cv.fill_disc(fp, 6.5f, Color{1, 1, 1, 1});
    cv.fill_disc(fp, 5.0f, kFeature[i]);
    if (o.labels)
      labels.push_back(
          {fp + Vec2(0, -10), format("%d", i + 1), kFeature[i], Align::centre, VAlign::bottom});
  }
  const Vec2 gp = P({s.nf.z_goal[0], s.nf.z_goal[1]});
  const Vec2 gax(-std::sin(s.nf.z_goal[2]), std::cos(s.nf.z_goal[2]));
  cv.arrow(gp, gp + Vec2(gax.x(), -gax.y()) * 26, 1.5f, 7, kGoal);
  cv.ring(gp, 10, 2.0f, kGoal);
  cv.fill_disc(gp, 3.5f, kGoal);
  if (o.labels) labels.push_back({gp + Vec2(13, 12), "goal", kGoal, Align::left, VAlign::middle});
}

// The robot: its body oriented by theta, at least 22 px long, the camera at its origin.
// Returns the body's box (none: w = 0, a pose that is not a number).
Rect draw_robot(Canvas& cv, const Pixels& P, const Snapshot& s) {
  const BodyState& x = s.current.x;
  const Vec2 p(x.p1, x.p2);
  if (!finite2(p)) return {};
  const double L = std::max(0.34, 22 * P.v.m_per_px), W = L * 0.62;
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
  const Rect box = bounding_box(body);
  cv.keep_off(box, "robot");
  return box;
}

// The title bar: what the view shows and the time, and at its right why there is no robot
// (a live link that is down) or that the landmark is lost. The title is shortened until both
// fit the width.
void draw_title(Labels& lb, const Rect& r, const Snapshot& s, const TaskViewOptions& o,
                double alpha) {
  Canvas& cv = lb.canvas();
  cv.fill_rect({r.x, r.y, r.w, 30}, Color{1, 1, 1, 0.78f});
  const char* status = !finite2({s.current.x.p1, s.current.x.p2}) ? "no robot"
                       : !s.current.valid                         ? "landmark lost"
                                                                  : nullptr;
  double right = r.x + r.w - 10;
  if (status)
    right =
        lb.put({right, r.y + 8}, status, FontSize::large, kWarn, Align::right, VAlign::top).x - 16;
  const char* which = o.slice == Slice::camera ? "camera" : "goal";
  const std::string titles[] = {
      format("Task view   φ on α = %.3f rad (%s)   t = %.2f s", alpha, which, s.current.t),
      format("φ on α = %.3f rad (%s)   t = %.2f s", alpha, which, s.current.t),
      format("α = %.3f   t = %.2f s", alpha, s.current.t), format("t = %.2f s", s.current.t)};
  for (const std::string& t : titles)
    if (r.x + 10 + cv.text_width(t, FontSize::large) <= right || &t == &titles[3]) {
      lb.put({r.x + 10, r.y + 8}, t, FontSize::large, kText, Align::left, VAlign::top);
      break;
    }
}

// The note under the title bar, wrapped to the width; returns its bottom [px].
double draw_note(Labels& lb, const Rect& r, const std::string& note) {
  if (note.empty()) return r.y + 30;
  Canvas& cv = lb.canvas();
  const std::vector<std::string> lines = lb.wrap(note, FontSize::small, r.w - 20);
  const double lh = 15, h = lh * static_cast<double>(lines.size()) + 4;
  cv.fill_rect({r.x, r.y + 30, r.w, h}, Color{1, 1, 1, 0.78f});
  for (std::size_t k = 0; k < lines.size(); ++k)
    lb.put({r.x + 10, r.y + 32 + lh * (static_cast<double>(k) + 0.5)}, lines[k], FontSize::small,
           kText, Align::left, VAlign::middle);
  return r.y + 30 + h;
}

// What the basin map was computed for, wrapped to the view's width (left of the colour bar),
// "(stale)" when the parameters moved on and the next map's progress: above the metre ticks,
// or below `top` (the legend) when the robot is there.
void draw_basin_label(Labels& lb, const Rect& r, const BasinOverlay& b, double right, double top) {
  Canvas& cv = lb.canvas();
  const double x0 = r.x + 30, width = std::max(60.0, right - x0 - 12);
  std::vector<std::string> lines;
  std::string text = b.label;
  if (b.stale) text += " (stale)";
  if (b.total > 0)
    text +=
        format("\ncomputing a new map: %llu / %llu runs", static_cast<unsigned long long>(b.done),
               static_cast<unsigned long long>(b.total));
  for (std::size_t a = 0, e; a <= text.size(); a = e + 1) {
    e = std::min(text.find('\n', a), text.size());
    for (std::string& l : lb.wrap(text.substr(a, e - a), FontSize::small, width))
      lines.push_back(std::move(l));
  }
  if (lines.empty()) return;
  double tw = 0;
  for (const std::string& l : lines) tw = std::max<double>(tw, cv.text_width(l, FontSize::small));
  const double lh = 16, n = static_cast<double>(lines.size());
  Rect box{x0, r.y + r.h - 30 - lh * n, tw + 12, lh * n + 4};
  if (!lb.free(box, 0)) {
    const Rect high{x0, top + 4, box.w, box.h};
    if (lb.free(high, 0)) box = high;
  }
  const double y = box.y;
  cv.fill_rect(box, Color{1, 1, 1, 0.82f});
  lb.take(box);
  for (std::size_t k = 0; k < lines.size(); ++k)
    cv.text({x0 + 6, y + 2 + lh * (static_cast<double>(k) + 0.5)}, lines[k], FontSize::small,
            b.stale ? kWarn : kText, Align::left, VAlign::middle);
}

// The spots around a point [px] a tag may take, nearest first: beside it on either side, above
// and below, then further away, up to `far` pixels.
std::vector<Labels::Spot> spots_around(const Vec2& q, double far) {
  std::vector<Labels::Spot> out;
  for (double d = 7; d <= far; d += d < 20 ? 13 : 14) {
    out.push_back({q + Vec2(d, -d), Align::left, VAlign::bottom});
    out.push_back({q + Vec2(d, d), Align::left, VAlign::top});
    out.push_back({q + Vec2(-d, -d), Align::right, VAlign::bottom});
    out.push_back({q + Vec2(-d, d), Align::right, VAlign::top});
    out.push_back({q + Vec2(0, -d - 4), Align::centre, VAlign::bottom});
    out.push_back({q + Vec2(0, d + 4), Align::centre, VAlign::top});
  }
  return out;
}

// The labels of the beacon, goal and terrain at their places (or near), then the marks' tags,
// the longest (the most said) first, each near its mark where it touches nothing placed
// before: time ticks that find no room are left out.
void place_labels(Labels& lb, const Pixels& P, const TaskViewOptions& o,
                  const std::vector<PendingLabel>& fixed) {
  for (const PendingLabel& l : fixed)
    lb.place(l.text, FontSize::small, l.color,
             {{l.at, l.align, l.valign},
              {l.at + Vec2(0, 14), l.align, l.valign},
              {l.at + Vec2(0, -14), l.align, l.valign},
              {l.at + Vec2(0, 28), l.align, l.valign}});
  std::vector<const Mark*> tagged;
  for (const Mark& m : o.marks)
    if (!m.tag.empty()) tagged.push_back(&m);
  std::stable_sort(tagged.begin(), tagged.end(),
                   [](const Mark* a, const Mark* b) { return a->tag.size() > b->tag.size(); });
  for (const Mark* m : tagged) {
    const Vec2 q = P(m->p);
    lb.take({q.x() - 5, q.y() - 5, 10, 10});  // the mark itself
  }
  for (const Mark* m : tagged)
    lb.place(m->tag, FontSize::small, m->color, spots_around(P(m->p), m->shape == 1 ? 200 : 40));
}

void draw_task_view(Renderer::Impl& im, const Rect& r, const Snapshot& s,
                    const TaskViewOptions& o) {
  Canvas& cv = im.canvas;
  const Pixels P{r, o.view};
  const double alpha = slice_alpha(s, o.slice);
  cv.clip(r);
  // The bands cover the whole rectangle; without them, the background.
  if (!o.bands) cv.fill_rect(r, kBackground);
  cv.flush();
  draw_levels(im, r, s, o, alpha);
  std::vector<PendingLabel> labels;
  if (o.terrain) draw_terrain(cv, P, s, o, labels);
  if (o.basin) basin_cells(cv, r, o.view, *o.basin);
  draw_field_arrows(cv, r, s, o, alpha);
  if (o.fov) draw_fov(cv, P, s);
  Legend legend;
  if (o.trajectory) draw_trajectory(cv, P, s, legend);
  draw_extras_and_marks(cv, P, o, legend);
  if (o.visible_boundary) legend.emplace_back("boundary of V", kBoundary);
  if (o.basin && !o.basin->outcome.empty())
    for (int k = 0; k < 3; ++k) legend.emplace_back(kBasinName[k], kBasinColour[k]);
  draw_beacon_and_goal(cv, P, s, o, labels);
  const Rect robot = draw_robot(cv, P, s);

  // The text last, each label where it touches none placed before it.
  Labels lb(cv, r);
  if (robot.w > 0) lb.take(robot);
  double right = r.x + r.w;  // the basin label's right end: left of the colour bar
  double top = r.y + 30;     // and its top when not at the bottom: below the legend
  if (o.labels) {
    draw_title(lb, r, s, o, alpha);
    const double below = draw_note(lb, r, o.note);
    if (o.colorbar && (o.bands || o.contours))
      if (const Rect bar = colorbar(cv, r, o.levels); bar.w > 0) {
        lb.take(bar);
        right = bar.x;
      }
    Rect lr = r;
    lr.y = below;
    top = lr.y;
    if (const Rect box = im.legend(lr, legend, false); box.w > 0) {
      lb.take(box);
      top = box.y + box.h;
    }
  }
  if (o.basin && !o.basin->label.empty()) draw_basin_label(lb, r, *o.basin, right, top);
  if (o.axes) task_axes(lb, r, o.view);
  place_labels(lb, P, o, o.labels ? labels : std::vector<PendingLabel>{});
  im.border(r);
  cv.clip_none();
}

class TaskView final : public ViewOf<TaskViewOptions> {
 public:
  std::string_view name() const override { return "task"; }
  std::string_view description() const override {
    return "world plane: level sets of phi, trajectory, robot, goal, beacon";
  }
  Placement placement() const override { return {Place::left}; }

 protected:
  void paint(Renderer& rd, const Rect& r, const Snapshot& s,
             const TaskViewOptions& o) const override {
    draw_task_view(impl(rd), r, s, o);
  }
};

}  // namespace

PANSERVO_REGISTER_VIEW(TaskView, 10);

}  // namespace panservo::render
