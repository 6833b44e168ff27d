// Scene loading: defaults, overrides, and every kind of refusal with file, line, key, value.
#include <gtest/gtest.h>

#include <string>

#include "minimal_scene.hpp"
#include "panservo/scene/scene.hpp"

namespace panservo {
namespace {

const char* const kMinimal = test::kMinimalScene;

// The message of the SceneError that parsing `text` throws.
std::string refusal(const std::string& text, const std::vector<std::string>& ov = {}) {
  try {
    parse_scene(text, "s.toml", ov);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Scene, DefaultsFollowModel) {
  const Scene s = parse_scene(kMinimal, "s.toml");
  EXPECT_EQ(s.sensor.h, 1.0);
  EXPECT_NEAR(s.sensor.tan_half_fov, 1.0, 1e-15);
  EXPECT_EQ(s.nf.kind, NfKind::eq18);
  EXPECT_EQ(s.nf.eps, 0.1);
  EXPECT_EQ(s.nf.k, 2.0);
  EXPECT_EQ(s.controller.gains.k0, 3.0);
  EXPECT_EQ(s.controller.gains.k1, 2.0);
  EXPECT_EQ(s.controller.gains.eps_angle, 0.05);
  EXPECT_EQ(s.controller.angle, AngleMode::lifted);
  EXPECT_EQ(s.sim.plant, "ideal");
  EXPECT_EQ(s.sim.dt, 0.002);
  EXPECT_EQ(s.initial.p1, 0.8);
  EXPECT_EQ(s.nf.z_goal[1], -2.0);
}

TEST(Scene, DefaultSceneParses) {
  const Scene s = parse_scene(default_scene_text(), "<default scene>");
  EXPECT_GT(s.sim.duration, 0);
}

TEST(Scene, OverridesApplyWithTheSameValidation) {
  const Scene s = parse_scene(kMinimal, "s.toml",
                              {"controller.k0=4", "nf.kind=kr", "controller.angle=\"atan2\"",
                               "goal.p=[0.1, -2.5]", "sim.seed=7"});
  EXPECT_EQ(s.controller.gains.k0, 4.0);
  EXPECT_EQ(s.nf.kind, NfKind::kr);
  EXPECT_EQ(s.controller.angle, AngleMode::atan2);
  EXPECT_EQ(s.nf.z_goal[0], 0.1);
  EXPECT_EQ(s.sim.seed, 7u);
  EXPECT_EQ(refusal(kMinimal, {"controller.k0=-4"}),
            "--set controller.k0=-4: controller.k0 = -4: must be positive");
  EXPECT_NE(refusal(kMinimal, {"k0"}).find("expected key=value"), std::string::npos);
}

TEST(Scene, RefusalsNameFileLineKeyAndValue) {
  const std::string base = kMinimal;
  EXPECT_EQ(refusal(base + "[controller]\nk0 = -3\n"),
            "s.toml:10: controller.k0 = -3: must be positive");
  EXPECT_EQ(refusal(base + "[controller]\nk9 = 3\n"),
            "s.toml:10: controller.k9 = 3: unknown key (see docs/scenes.md)");
  EXPECT_EQ(refusal(base + "[nf]\neps = \"small\"\n"),
            "s.toml:10: nf.eps = 'small': expected a number");
  EXPECT_EQ(refusal(base + "[nf]\neps = 0\n"), "s.toml:10: nf.eps = 0: must be positive");
  EXPECT_EQ(refusal(base + "[nf]\nkind = \"best\"\n"),
            "s.toml:10: nf.kind = 'best': must be one of \"new\", \"kr\"");
  EXPECT_EQ(refusal(base + "[sim]\ndt = nan\n"), "s.toml:10: sim.dt = nan: must be finite");
  EXPECT_EQ(refusal(base + "[sim]\nplant = \"warp\"\n")
                .rfind("s.toml:10: sim.plant = 'warp': "
                       "unknown plant; known: ",
                       0),
            0u);
  EXPECT_EQ(refusal("[goal]\np = [0.0, -2.0]\n[initial]\np = [0.8, -3.5]\nalpha = 0.2\n"),
            "s.toml: initial.theta: missing required key");
  EXPECT_EQ(refusal("[goal]\np = [0.0, -2.0, 1.0]\n"),
            "s.toml:2: goal.p = [0, -2, 1]: expected an array of 2 numbers [x, y]");
  EXPECT_NE(refusal("[goal\n").find("s.toml:1:"), std::string::npos);
}

TEST(Scene, StartOutsideTheVisibleSetIsRefusedWithItsImage) {
  const std::string m = refusal(kMinimal, {"initial.p=[0.8, 0.5]"});
  EXPECT_EQ(m.rfind("--set initial.p=[0.8, 0.5]: initial.p = [0.8, 0.5]: the start", 0), 0u) << m;
  EXPECT_NE(m.find("outside the visible set: image y = ("), std::string::npos) << m;
  const std::string side = refusal(kMinimal, {"initial.alpha=1.2"});
  EXPECT_NE(side.find("outside the field of view"), std::string::npos) << side;
  EXPECT_NE(refusal(kMinimal, {"goal.p=[0, 3]"}).find("the goal is outside"), std::string::npos);
}

TEST(Scene, MissingFileIsNamed) {
  try {
    load_scene_file("no/such/scene.toml");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_STREQ(e.what(), "no/such/scene.toml: cannot open the scene file");
  }
}

}  // namespace
}  // namespace panservo
