// The registry of views (views.hpp): every view draws into its rectangle of a headless
// framebuffer without GL errors, the same from its options alone as from a ViewOptions, the
// "all" layout tiles the placed views, and `panservo render --view` takes exactly the
// registered names. A view registered here, in the test's own file (ProbeView), shows that a
// view needs no line anywhere else.
#include <GL/gl.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common/process.hpp"
#include "panservo/render/views.hpp"
#include "render_test_util.hpp"

namespace panservo::render {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 640, kH = 480;
// Offset inside the framebuffer, so that drawing outside it shows.
const Rect kRect{40, 30, 560, 420};

// A view of the test binary alone: fills its rectangle with one colour (real GL: a scissored
// clear). Not in the "all" layout unless a test places it (probe_place).
struct ProbeOptions {
  Color colour{0.1f, 0.6f, 0.2f, 1};
};

Place probe_place = Place::none;

class ProbeView final : public ViewOf<ProbeOptions> {
 public:
  std::string_view name() const override { return "probe"; }
  std::string_view description() const override { return "one colour (a test's view)"; }
  Placement placement() const override { return {probe_place}; }

 protected:
  void paint(Renderer&, const Rect& r, const Snapshot&, const ProbeOptions& o) const override {
    GLint vp[4];
    glGetIntegerv(GL_VIEWPORT, vp);  // the whole framebuffer (Renderer::begin_frame)
    glEnable(GL_SCISSOR_TEST);
    glScissor(static_cast<GLint>(r.x), static_cast<GLint>(vp[3] - r.y - r.h),
              static_cast<GLsizei>(r.w), static_cast<GLsizei>(r.h));
    glClearColor(o.colour.r, o.colour.g, o.colour.b, o.colour.a);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
  }
};

PANSERVO_REGISTER_VIEW(ProbeView, 1000);

// The views panservo itself has: all but the probe.
bool shipped(const View* v) {
  return v != &view_for<ProbeOptions>();
}

const Snapshot& snapshot() {
  static const Snapshot s = testing::run_to(testing::reference_scene(), 2.0);
  return s;
}

ViewOptions options() {
  ViewOptions o;
  o.get<TaskViewOptions>().view = default_view(kRect, snapshot());
  return o;
}

void clear_gl_errors() {
  while (glGetError() != GL_NO_ERROR) {
  }
}

template <class F>
cv::Mat frame(F draw) {
  return testing::draw_frame(kW, kH, draw);
}

bool inside(int i, int j) {
  return i >= kRect.x && i < kRect.x + kRect.w && j >= kRect.y && j < kRect.y + kRect.h;
}

TEST(Views, RegistryListsTheViewsInLayoutOrder) {
  std::vector<std::string> names;
  for (const View* v : views()) {
    ASSERT_NE(v, nullptr);
    names.emplace_back(v->name());
    EXPECT_FALSE(v->description().empty()) << v->name();
    EXPECT_EQ(v->description().find('\n'), std::string_view::npos) << v->name();
    EXPECT_EQ(find_view(v->name()), v);
    EXPECT_EQ(&view_named(v->name()), v);
  }
  ASSERT_GE(names.size(), 3u);
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 3),
            (std::vector<std::string>{"task", "image", "plots"}));
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  EXPECT_EQ(view_names().rfind("task, image, plots", 0), 0u) << view_names();
}

TEST(Views, UnknownNameIsRefusedNamingTheKnownOnes) {
  EXPECT_EQ(find_view("nosuch"), nullptr);
  EXPECT_EQ(find_view("all"), nullptr);  // the layout, not a view
  try {
    view_named("nosuch");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("nosuch"), std::string::npos) << m;
    EXPECT_NE(m.find(view_names()), std::string::npos) << m;
  }
}

TEST(Views, EveryViewDrawsIntoItsRectangleWithoutGlErrors) {
  const ViewOptions o = options();
  const cv::Mat blank = frame([](Renderer&) {});
  for (const View* v : views()) {
    SCOPED_TRACE(std::string(v->name()));
    clear_gl_errors();
    const cv::Mat img = frame([&](Renderer& rd) { v->draw(rd, kRect, snapshot(), o); });
    EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
    long changed_in = 0, changed_out = 0;
    for (int j = 0; j < kH; ++j)
      for (int i = 0; i < kW; ++i)
        if (img.at<cv::Vec3b>(j, i) != blank.at<cv::Vec3b>(j, i))
          ++(inside(i, j) ? changed_in : changed_out);
    // Most of the rectangle is the view's panel or level sets; nothing leaks out of it.
    EXPECT_GT(changed_in, static_cast<long>(kRect.w * kRect.h / 2));
    EXPECT_EQ(changed_out, 0);
  }
}

// Drawn from its options alone (render::draw, as the GUI does) or from a ViewOptions (as
// panservo render does), each view gives the same pixels.
TEST(Views, TypedDrawIsTheRegistryDraw) {
  const ViewOptions o = options();
  const Snapshot& s = snapshot();
  const std::pair<const char*, cv::Mat> typed[] = {
      {"task", frame([&](Renderer& rd) { draw(rd, kRect, s, o.get<TaskViewOptions>()); })},
      {"image", frame([&](Renderer& rd) { draw(rd, kRect, s, ImageViewOptions{}); })},
      {"plots", frame([&](Renderer& rd) { draw(rd, kRect, s, PlotOptions{}); })},
      {"probe", frame([&](Renderer& rd) { draw(rd, kRect, s, ProbeOptions{}); })}};
  for (const auto& [name, want] : typed) {
    const cv::Mat got = frame([&](Renderer& rd) { view_named(name).draw(rd, kRect, s, o); });
    EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0) << name;
  }
  EXPECT_EQ(&view_for<TaskViewOptions>(), &view_named("task"));
  EXPECT_EQ(&view_for<CameraViewOptions>(), &view_named("camera"));
}

TEST(Views, ViewOptionsHoldOneValueOfEachType) {
  ViewOptions o;
  EXPECT_EQ(std::as_const(o).get<ProbeOptions>().colour.g, 0.6f);  // the defaults
  o.get<ProbeOptions>().colour.g = 0.25f;
  o.set(PlotOptions{}).get<PlotOptions>().note = "n";
  EXPECT_EQ(std::as_const(o).get<ProbeOptions>().colour.g, 0.25f);
  EXPECT_EQ(std::as_const(o).get<PlotOptions>().note, "n");
  const ViewOptions two(ProbeOptions{{0, 0, 1, 1}}, ImageViewOptions{false, 1, false});
  EXPECT_EQ(two.get<ProbeOptions>().colour.b, 1.0f);
  EXPECT_FALSE(two.get<ImageViewOptions>().history);
  EXPECT_TRUE(two.get<CameraViewOptions>().labels);
}

// The probe, registered in this file alone, is a view like the others: listed, found by name
// and by its options, drawn with its options from a ViewOptions.
TEST(Views, AViewRegisteredInItsOwnFileIsFound) {
  EXPECT_NE(view_names().find(", probe"), std::string::npos) << view_names();
  EXPECT_EQ(views().back(), find_view("probe"));
  ViewOptions o;
  o.get<ProbeOptions>().colour = {1, 0, 0, 1};
  const cv::Mat img =
      frame([&](Renderer& rd) { view_named("probe").draw(rd, kRect, snapshot(), o); });
  EXPECT_EQ(img.at<cv::Vec3b>(kRect.y + 1, kRect.x + 1), cv::Vec3b(0, 0, 255));  // BGR
  EXPECT_EQ(img.at<cv::Vec3b>(kRect.y + kRect.h - 1, kRect.x + kRect.w - 1), cv::Vec3b(0, 0, 255));
  EXPECT_NE(img.at<cv::Vec3b>(kRect.y - 1, kRect.x - 1), cv::Vec3b(0, 0, 255));
}

TEST(Views, ASecondViewOfANameOrOptionsTypeIsRefused) {
  class Again final : public ViewOf<ProbeOptions> {
   public:
    std::string_view name() const override { return "task"; }
    std::string_view description() const override { return "a second task view"; }

   protected:
    void paint(Renderer&, const Rect&, const Snapshot&, const ProbeOptions&) const override {}
  };
  static const Again again;
  const std::size_t n = views().size();
  EXPECT_THROW(register_view(again, 5), std::logic_error);
  EXPECT_EQ(views().size(), n);
}

// The "all" layout: the rectangles it had before views were placed by the registry (task
// left; image above plots on the right; with a camera, the camera beside the image view).
TEST(Views, AllLayoutTilesThePlacedViews) {
  Snapshot with;
  with.camera = std::make_shared<CameraFrame>();
  for (const Rect& r : {Rect{0, 0, 1280, 720}, Rect{0, 0, 640, 360}, Rect{10, 20, 1001, 555}})
    for (const bool camera : {false, true}) {
      SCOPED_TRACE(::testing::PrintToString(r.w) + (camera ? " camera" : ""));
      const std::vector<Tile> l = layout_all(r, camera ? with : Snapshot{});
      const double tw = std::round(r.w * (camera ? 0.48 : 0.58));
      const double ih = std::round(r.h * (camera ? 0.40 : 0.30));
      const double cw = camera ? std::round((r.w - tw) * 0.46) : 0;
      const auto expect = [&](const char* name, Rect want) {
        const Rect got = tile_of(l, view_named(name));
        EXPECT_EQ(got.x, want.x) << name;
        EXPECT_EQ(got.y, want.y) << name;
        EXPECT_EQ(got.w, want.w) << name;
        EXPECT_EQ(got.h, want.h) << name;
      };
      expect("task", {r.x, r.y, tw, r.h});
      expect("image", {r.x + tw, r.y, r.w - tw - cw, ih});
      expect("plots", {r.x + tw, r.y + ih, r.w - tw, r.h - ih});
      expect("camera", camera ? Rect{r.x + tw + (r.w - tw - cw), r.y, cw, ih} : Rect{});
      ASSERT_EQ(l.size(), camera ? 4u : 3u);  // the probe is not placed
      EXPECT_EQ(l[0].view, &view_named("task"));
      EXPECT_EQ(l.back().view, &view_named("plots"));
    }
  // Placed, the probe joins the layout by its registration alone: stacked under the plots.
  probe_place = Place::right_bottom;
  const Rect r{0, 0, 1280, 720};
  const std::vector<Tile> l = layout_all(r, Snapshot{});
  probe_place = Place::none;
  const Rect plots = tile_of(l, view_named("plots")), probe = tile_of(l, view_named("probe"));
  EXPECT_EQ(plots.y + plots.h, probe.y);
  EXPECT_EQ(probe.y + probe.h, r.h);
  EXPECT_EQ(plots.h, std::round((r.h - std::round(r.h * 0.30)) / 2));
  EXPECT_EQ(probe.x, plots.x);
  EXPECT_EQ(probe.w, plots.w);
}

TEST(Views, RenderCommandRefusesAnUnknownViewNamingTheKnownOnes) {
  const fs::path d = fs::path(PANSERVO_BINARY_DIR) / "tests" / "render" / "scratch" / "nosuch";
  fs::remove_all(d);
  const panservo::test::CmdRun r =
      panservo::test::panservo("render --view nosuch --out " + d.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("nosuch"), std::string::npos) << r.out;
  for (const View* v : views())
    if (shipped(v)) {
      EXPECT_NE(r.out.find(std::string(v->name())), std::string::npos) << r.out;
    }
  EXPECT_NE(r.out.find("all"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d)) << "nothing is written for a usage error";
}

TEST(Views, RenderCommandTakesEveryRegisteredView) {
  const panservo::test::CmdRun help = panservo::test::panservo("render --help");
  ASSERT_EQ(help.status, 0) << help.out;
  for (const View* v : views()) {
    if (!shipped(v)) continue;
    SCOPED_TRACE(std::string(v->name()));
    EXPECT_NE(help.out.find(std::string(v->description())), std::string::npos) << help.out;
    const fs::path d =
        fs::path(PANSERVO_BINARY_DIR) / "tests" / "render" / "scratch" / "view" / v->name();
    fs::remove_all(d);
    const panservo::test::CmdRun r = panservo::test::panservo(
        "render --at 0.5 --size 160x120 --view " + std::string(v->name()) + " --out " + d.string());
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_TRUE(fs::exists(d / "frame_00015.png")) << r.out;
  }
}

}  // namespace
}  // namespace panservo::render
