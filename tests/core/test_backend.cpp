// The base of back-end decorators forwards every virtual of RobotBackend: a decorator that
// overrides nothing behaves as the back-end it wraps, and a virtual added to RobotBackend
// without its forward fails ForwardingBase.ForwardsEveryVirtualOfTheInterface.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "panservo/core/capabilities.hpp"
#include "panservo/core/delay_queue.hpp"
#include "panservo/core/forwarding_backend.hpp"

namespace panservo {
namespace {

// A back-end that answers each call with a value of its own and counts the calls.
class Probe final : public RobotBackend, public Camera {
 public:
  std::set<std::string> called;

  const char* name() const override { return "probe"; }
  Measurement measure() override {
    called.insert("measure");
    Measurement m;
    m.t = 7;
    return m;
  }
  void advance(double dt, const Command&, CommandSource* stages) override {
    called.insert(stages ? "advance+stages" : "advance");
    t_ += dt;
  }
  BodyState state() const override {
    BodyState x;
    x.p1 = 3;
    return x;
  }
  double time() const override { return t_; }
  void reset(const BodyState& start) override {
    called.insert("reset");
    t_ = start.p2;
  }
  void finish() override { called.insert("finish"); }
  int extra_count() const override { return 2; }
  const char* extra_name(int i) const override { return i == 1 ? "second" : "first"; }
  void extras(double* out) const override { out[0] = 11, out[1] = 12; }
  int movable_count() const override { return 4; }
  Vec3 movable_pose(int i) const override { return Vec3(i, 1, 2); }
  Vec3 movable_start(int i) const override { return Vec3(i, 3, 4); }
  bool seeded() const override { return true; }
  bool drag_to(const Vec2* target) override {
    called.insert(target ? "drag" : "release");
    return true;
  }
  const char* saturated() const override { return "traction"; }
  std::span<const char* const> saturation_kinds() const override { return kKinds; }
  CommandLimits command_limits() const override { return {1, 2, 3}; }
  std::optional<double> param(std::string_view key) const override {
    return key == "k" ? std::optional<double>(5) : std::nullopt;
  }
  bool set_param(std::string_view key, double v) override {
    called.insert(std::string(key) + "=" + std::to_string(static_cast<int>(v)));
    return true;
  }
  Capabilities capabilities() override { return {.camera = this}; }
  bool latest_frame(CameraFrame&) const override { return false; }

 private:
  static constexpr const char* kKinds[] = {"traction", "pan torque"};
  double t_ = 0;
};

// A decorator that changes nothing.
class Plain final : public ForwardingBackend {
 public:
  using ForwardingBackend::ForwardingBackend;
};

struct Stages final : CommandSource {
  Command command(const Measurement&) override { return {}; }
};

TEST(ForwardingBase, ADecoratorThatChangesNothingIsTheBackendItWraps) {
  auto owned = std::make_unique<Probe>();
  Probe& p = *owned;
  Plain d(std::move(owned));
  RobotBackend& b = d;
  EXPECT_STREQ(b.name(), "probe");
  EXPECT_EQ(b.measure().t, 7);
  Stages stages;
  b.advance(0.5, {}, &stages);
  EXPECT_EQ(b.time(), 0.5);
  EXPECT_EQ(b.state().p1, 3);
  BodyState start;
  start.p2 = -2;
  b.reset(start);
  EXPECT_EQ(b.time(), -2);
  b.finish();
  EXPECT_EQ(b.extra_count(), 2);
  EXPECT_STREQ(b.extra_name(1), "second");
  double out[2] = {};
  b.extras(out);
  EXPECT_EQ(out[1], 12);
  EXPECT_EQ(b.movable_count(), 4);
  EXPECT_EQ(b.movable_pose(2), Vec3(2, 1, 2));
  EXPECT_EQ(b.movable_start(3), Vec3(3, 3, 4));
  EXPECT_TRUE(b.seeded());
  const Vec2 to(1, 1);
  EXPECT_TRUE(b.drag_to(&to));
  EXPECT_TRUE(b.drag_to(nullptr));
  EXPECT_STREQ(b.saturated(), "traction");
  ASSERT_EQ(b.saturation_kinds().size(), 2u);
  EXPECT_STREQ(b.saturation_kinds()[1], "pan torque");
  EXPECT_EQ(b.command_limits().u2_rate, 3);
  EXPECT_EQ(b.param("k"), 5);
  EXPECT_TRUE(b.set_param("k", 6));
  EXPECT_EQ(b.camera(), static_cast<Camera*>(&p));
  EXPECT_EQ(b.timeline(), nullptr);
  const std::set<std::string> expected = {"measure", "advance+stages", "reset", "finish",
                                          "drag",    "release",        "k=6"};
  EXPECT_EQ(p.called, expected);
}

std::string read(const std::string& path) {
  std::ifstream f(std::string(PANSERVO_SOURCE_DIR) + "/" + path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// The names of the virtual member functions declared in `text`'s class `cls`.
std::set<std::string> declared(const std::string& text, const std::string& cls,
                               const std::regex& decl) {
  const auto begin = text.find("class " + cls);
  EXPECT_NE(begin, std::string::npos) << cls;
  const auto end = text.find("\n};", begin);
  const std::string body = text.substr(begin, end - begin);
  std::set<std::string> names;
  for (auto it = std::sregex_iterator(body.begin(), body.end(), decl); it != std::sregex_iterator();
       ++it)
    names.insert((*it)[1]);
  return names;
}

TEST(ForwardingBase, ForwardsEveryVirtualOfTheInterface) {
  const std::set<std::string> virtuals =
      declared(read("core/include/panservo/core/backend.hpp"), "RobotBackend",
               std::regex(R"(virtual [^;{(]*?\b(\w+)\()"));
  std::set<std::string> overridden =
      declared(read("core/include/panservo/core/forwarding_backend.hpp"), "ForwardingBackend",
               std::regex(R"(\b(\w+)\([^;{]*\)\s*(?:const\s*)?override)"));
  ASSERT_GT(virtuals.size(), 15u) << "the declarations were not found";
  for (const std::string& v : virtuals) {
    if (v == "RobotBackend") continue;  // the destructor
    EXPECT_TRUE(overridden.count(v)) << "ForwardingBackend does not forward " << v;
  }
}

// Frame k at k / rate, delivered `latency` later; reset(1) counts frame 0 as taken.
TEST(DelayedFrames, CapturesAtTheRateAndDeliversAfterTheLatency) {
  struct F {
    double t = 0;
  };
  DelayedFrames<F> frames({10, 0.25});
  std::vector<double> captured, delivered;
  for (int step = 0; step <= 100; ++step) {
    const double now = step * 0.01;
    frames.capture_due(now, [&] {
      captured.push_back(now);
      return F{now};
    });
    frames.deliver_due(now, [&](const F& f) { delivered.push_back(f.t); });
  }
  ASSERT_EQ(captured.size(), 11u);  // 0, 0.1, ... 1.0
  EXPECT_NEAR(captured[3], 0.3, 1e-12);
  ASSERT_EQ(delivered.size(), 8u);  // those captured by 0.75
  EXPECT_NEAR(delivered.back(), 0.7, 1e-12);
  frames.reset(1);
  EXPECT_EQ(frames.captured(), 1);
  int n = 0;
  frames.capture_due(0.05, [&] {
    ++n;
    return F{};
  });
  EXPECT_EQ(n, 0) << "frame 1 is due at 0.1 s";
}

}  // namespace
}  // namespace panservo
