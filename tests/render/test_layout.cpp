// Labels that never collide or clip (issue 21, items 8 to 10): the views are drawn with the
// layout recorded (every text's box, the clip it was drawn in, the plot frames, the colour bar
// and the limit lines) and no two texts may overlap, none may be cut by its view, run across a
// plot's frame or lie on a colour bar or a limit line. The scenes are the golden images' and
// the cases the issue saw: a serial run's "no robot", a stalled prediction's reason beside its
// time ticks, a stale basin map's label in a comparison lane, the slippery scene's commands and
// a comparison's plots.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "panservo/render/views.hpp"
#include "render_test_util.hpp"

namespace panservo::render {
namespace {

std::string problems_of(const Renderer& rd) {
  std::string out;
  for (const std::string& p : layout_problems(rd.layout())) out += "  " + p + "\n";
  return out;
}

// Draws with `draw` into a w x h frame with the layout recorded; the layout's problems.
template <class F>
std::string layout_of(int w, int h, F draw) {
  Renderer& rd = testing::renderer();
  rd.record_layout(true);
  (void)testing::draw_frame(w, h, draw);
  rd.record_layout(false);
  EXPECT_FALSE(rd.layout().texts.empty()) << "nothing recorded";
  return problems_of(rd);
}

Rect full(int w, int h) {
  return {0, 0, static_cast<double>(w), static_cast<double>(h)};
}

std::string task_layout(const Snapshot& s, const Scene& scene, int w, int h,
                        TaskViewOptions o = {}) {
  o.view = default_view(full(w, h), snapshot_of(scene));
  return layout_of(w, h, [&](Renderer& rd) { draw(rd, full(w, h), s, o); });
}

TEST(Layout, GoldenFramesHaveNoCollidingOrClippedText) {
  const Scene scene = testing::reference_scene();
  {
    SCOPED_TRACE("task_default_t3");
    EXPECT_EQ(task_layout(testing::run_to(scene, 3.0), scene, 640, 480), "");
  }
  {
    SCOPED_TRACE("task_kr_camera_t1");
    const Scene kr = testing::reference_scene({"nf.kind=\"kr\""});
    TaskViewOptions o;
    o.slice = Slice::camera;
    EXPECT_EQ(task_layout(testing::run_to(kr, 1.0), kr, 640, 480, o), "");
  }
  const Snapshot s2 = testing::run_to(scene, 2.0);
  EXPECT_EQ(
      layout_of(560, 240, [&](Renderer& rd) { draw(rd, full(560, 240), s2, ImageViewOptions{}); }),
      "")
      << "image_default_t2";
  const Snapshot s8 = testing::run_to(scene, 8.0);
  EXPECT_EQ(layout_of(560, 520, [&](Renderer& rd) { draw(rd, full(560, 520), s8, PlotOptions{}); }),
            "")
      << "plots_default_t8";
  const Snapshot s5 = testing::run_to(scene, 5.0);
  TaskViewOptions o;
  o.view = default_view(tile_for<TaskViewOptions>(full(1280, 720), Snapshot{}), snapshot_of(scene));
  EXPECT_EQ(layout_of(1280, 720,
                      [&](Renderer& rd) { draw_all(rd, full(1280, 720), s5, ViewOptions(o)); }),
            "")
      << "all_default_t5";
}

// A serial run whose link is down: the pose is not a number, the title says "no robot" beside
// the time, at a comparison lane's width too.
TEST(Layout, NoRobotBesideTheTitle) {
  const Scene scene = testing::reference_scene();
  Snapshot s = testing::run_to(scene, 3.9);
  s.current.x.p1 = s.current.x.p2 = std::nan("");
  for (const int w : {640, 420, 330}) {
    SCOPED_TRACE(w);
    EXPECT_EQ(task_layout(s, scene, w, 380), "");
  }
}

// A prediction that stalls: its time ticks every second and the reason at its end, over the
// robot, in a lane of a comparison (the colour bar at its right edge).
TEST(Layout, AStallReasonBesideTimeTicksAndTheColourBar) {
  const Scene scene = testing::reference_scene();
  const Snapshot ahead = testing::run_to(scene, 12.0);
  const Snapshot s = testing::run_to(scene, 1.0);
  TaskViewOptions o;
  double next = 1;
  for (const Sample& q : ahead.trace) {
    if (q.t + 1e-9 < next) continue;
    Mark m;
    m.p = {q.x.p1, q.x.p2};
    m.shape = 2;
    m.tag = std::to_string(static_cast<int>(next)) + " s";
    o.marks.push_back(m);
    next += 1;
  }
  Mark why;  // where the robot is now: it covered the reason
  why.p = {s.current.x.p1, s.current.x.p2};
  why.shape = 1;
  why.tag = "stalls from t = 1.00 s (phi 0.987): eps_angle or a limit";
  o.marks.push_back(why);
  for (const int w : {640, 420}) {
    SCOPED_TRACE(w);
    EXPECT_EQ(task_layout(s, scene, w, 380, o), "");
  }
  // A comparison lane's note under the title: its readouts and why it stalls, wrapped.
  o.note =
      "phi 0.987  eta 0.312; prediction stalls from t = 1.00 s (phi 0.987): eps_angle or a "
      "limit";
  EXPECT_EQ(task_layout(s, scene, 420, 380, o), "") << "with a note";
}

// The basin label as the GUI writes it, stale, with the next map's progress, in a narrow lane.
TEST(Layout, AStaleBasinLabelFitsItsView) {
  const Scene scene = testing::reference_scene();
  const Snapshot s = testing::run_to(scene, 2.0);
  BasinOverlay b;
  for (int i = 0; i < 25; ++i) b.p1.push_back(-2 + 4.0 * i / 24);
  for (int j = 0; j < 19; ++j) b.p2.push_back(-5 + 3.0 * j / 18);
  b.outcome.assign(25 * 19, 0);
  b.label =
      "basin 25x19 for k0 1 k1 2 k2 1 k3 0.5 k4 0.3\nat theta 0.68, alpha 0.25 rad: 298 converged, "
      "1 lost, 62 not settled";
  b.stale = true;
  b.done = 120;
  b.total = 361;
  TaskViewOptions o;
  o.basin = &b;
  for (const int w : {640, 420, 330}) {
    SCOPED_TRACE(w);
    EXPECT_EQ(task_layout(s, scene, w, 380, o), "");
  }
}

// The slippery scene's commands (a u2 spike near 95 rad/s beside |v1| <= 0.981 m/s²), alone
// and in a comparison of three lanes.
TEST(Layout, SlipperyCommandsAndAComparison) {
  const Scene scene = load_scene_file(PANSERVO_SOURCE_DIR "/assets/scenes/slippery.toml");
  const Snapshot s = testing::run_to(scene, 18.0);
  for (const auto& [w, h] : {std::pair{560, 520}, std::pair{520, 400}}) {
    SCOPED_TRACE(w);
    EXPECT_EQ(layout_of(w, h, [&](Renderer& rd) { draw(rd, full(w, h), s, PlotOptions{}); }), "");
  }
  PlotOptions po;
  const Color c[3] = {{0.1f, 0.4f, 0.8f, 1}, {0.9f, 0.5f, 0.1f, 1}, {0.2f, 0.6f, 0.3f, 1}};
  const char* names[3] = {"eq. 18 NF", "KR NF", "eq. 18 NF, k1 x 2"};
  for (int k = 0; k < 3; ++k) {
    PlotRun run;
    run.trace = &s.trace;
    run.color = c[k];
    run.label = names[k];
    po.runs.push_back(run);
  }
  EXPECT_EQ(layout_of(520, 520, [&](Renderer& rd) { draw(rd, full(520, 520), s, po); }), "")
      << "comparison";
}

}  // namespace
}  // namespace panservo::render
