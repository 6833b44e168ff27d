// The registry of views (views.hpp): every view draws into its rectangle of a headless
// framebuffer without GL errors, as the Renderer's typed calls do, and `panservo render
// --view` takes exactly the registered names.
#include <GL/gl.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <set>
#include <stdexcept>
#include <string>

#include "common/process.hpp"
#include "panservo/render/views.hpp"
#include "render_test_util.hpp"

namespace panservo::render {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 640, kH = 480;
// Offset inside the framebuffer, so that drawing outside it shows.
const Rect kRect{40, 30, 560, 420};

const Snapshot& snapshot() {
  static const Snapshot s = testing::run_to(testing::reference_scene(), 2.0);
  return s;
}

ViewOptions options() {
  ViewOptions o;
  o.task.view = default_view(kRect, snapshot());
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

TEST(Views, RegistryDrawsWhatTheRendererCallsDraw) {
  const ViewOptions o = options();
  const Snapshot& s = snapshot();
  const cv::Mat task = frame([&](Renderer& rd) { rd.draw_task(kRect, s, o.task); });
  const cv::Mat image = frame([&](Renderer& rd) { rd.draw_image(kRect, s, o.image); });
  const cv::Mat plots = frame([&](Renderer& rd) { rd.draw_plots(kRect, s, o.plots); });
  const std::pair<const char*, const cv::Mat*> typed[] = {
      {"task", &task}, {"image", &image}, {"plots", &plots}};
  for (const auto& [name, want] : typed) {
    const cv::Mat got = frame([&](Renderer& rd) { view_named(name).draw(rd, kRect, s, o); });
    EXPECT_EQ(cv::norm(got, *want, cv::NORM_INF), 0) << name;
  }
}

TEST(Views, RenderCommandRefusesAnUnknownViewNamingTheKnownOnes) {
  const fs::path d = fs::path(PANSERVO_BINARY_DIR) / "tests" / "render" / "scratch" / "nosuch";
  fs::remove_all(d);
  const panservo::test::CmdRun r =
      panservo::test::panservo("render --view nosuch --out " + d.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("nosuch"), std::string::npos) << r.out;
  for (const View* v : views())
    EXPECT_NE(r.out.find(std::string(v->name())), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("all"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d)) << "nothing is written for a usage error";
}

TEST(Views, RenderCommandTakesEveryRegisteredView) {
  const panservo::test::CmdRun help = panservo::test::panservo("render --help");
  ASSERT_EQ(help.status, 0) << help.out;
  for (const View* v : views()) {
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
