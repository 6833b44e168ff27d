// Scene loading: defaults, overrides, and every kind of refusal with file, line, key, value.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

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
  // The --set that moved the goal or the start out of V is blamed, not the file's goal.p line.
  const std::string alpha = refusal(kMinimal, {"goal.alpha=3"});
  EXPECT_EQ(alpha.rfind("--set goal.alpha=3: goal.alpha = 3: the goal is outside", 0), 0u) << alpha;
  const std::string fov = refusal(kMinimal, {"camera.half_fov_deg=5"});
  EXPECT_EQ(fov.rfind("--set camera.half_fov_deg=5: camera.half_fov_deg = 5: the goal", 0), 0u)
      << fov;
  const std::string theta = refusal(kMinimal, {"initial.alpha=3"});
  EXPECT_EQ(theta.rfind("--set initial.alpha=3: initial.alpha = 3: the start", 0), 0u) << theta;
}

// A scene read is bounded in size (16 MiB) and refuses devices and folders: /dev/zero was read
// for ever (913 MB in 5 s).
TEST(Scene, EndlessOrHugeScenesAreRefused) {
  const auto says = [](const std::string& path) {
    try {
      (void)load_scene_file(path);
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(says("/dev/zero"), "/dev/zero: not a scene file (a folder or a device)");
  EXPECT_EQ(says("/"), "/: not a scene file (a folder or a device)");
  const std::string big = ::testing::TempDir() + "scene_17mib.toml";
  {
    std::ofstream out(big, std::ios::binary);
    const std::string line(1000, '#');
    for (int i = 0; i < 17 * 1100; ++i) out << line << "\n";
  }
  EXPECT_EQ(says(big), big + ": more than 16 MiB: not a scene file");
  std::remove(big.c_str());
  // A pipe that never ends: refused once 16 MiB came, not read for ever.
  const std::string fifo = ::testing::TempDir() + "scene_fifo";
  std::remove(fifo.c_str());
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::thread feeder([&] {
    std::FILE* f = std::fopen(fifo.c_str(), "wb");
    if (!f) return;
    const std::string chunk(65536, '#');
    while (std::fwrite(chunk.data(), 1, chunk.size(), f) == chunk.size()) {
    }
    std::fclose(f);
  });
  signal(SIGPIPE, SIG_IGN);
  EXPECT_EQ(says(fifo), fifo + ": more than 16 MiB: not a scene file");
  feeder.join();
  std::remove(fifo.c_str());
}

// Key depth and line length are bounded before the TOML parser sees the text: a key of 50,000
// dotted parts overflowed its stack (SIGSEGV), a --set of 60,000 parts check_keys'. Each is
// refused naming the file and line (or the --set), with the key cut short.
TEST(Scene, DeepKeysAndLongLinesAreRefusedBeforeParsing) {
  const std::string base = kMinimal;
  auto dotted = [](std::size_t parts) {
    std::string k = "a";
    for (std::size_t i = 1; i < parts; ++i) k += ".a";
    return k;
  };
  // 50,000 parts: 100,000 characters, so the line bound says it first.
  std::string m = refusal(dotted(50000) + " = 1\n" + base);
  EXPECT_EQ(m.rfind("s.toml:1: a line of 100003 characters (at most 8192): a.a.a.a", 0), 0u) << m;
  EXPECT_LT(m.size(), 200u);
  // A key within the line bound but of 4,000 parts: the depth bound, on its line.
  m = refusal(base + dotted(4000) + " = 1\n");
  EXPECT_EQ(m.rfind("s.toml:9: key a.a.a.a", 0), 0u) << m;
  EXPECT_NE(m.find("..."), std::string::npos) << m;
  EXPECT_NE(m.find("has more than 32 dotted parts"), std::string::npos) << m;
  EXPECT_LT(m.size(), 200u);
  // In a table header, and spread over a header and its keys or nested inline tables.
  EXPECT_NE(refusal(base + "[" + dotted(40) + "]\nx = 1\n").find("s.toml:9: key a.a"),
            std::string::npos);
  std::string nested = "x = ";
  for (int i = 0; i < 20; ++i) nested += "{b.c = ";
  nested += "1" + std::string(20, '}') + "\n";
  m = refusal(base + nested);
  EXPECT_NE(m.find("is nested deeper than 32 tables"), std::string::npos) << m;
  // 32 parts is a key like any other: refused only as unknown.
  EXPECT_NE(refusal(dotted(32) + " = 1\n" + base).find("unknown key"), std::string::npos);
  // ... but not under a table: the depth counts from the document's root.
  EXPECT_NE(refusal(base + dotted(32) + " = 1\n").find("initial.a.a"), std::string::npos);
  // Dots in strings, numbers and comments are not key parts.
  EXPECT_EQ(
      refusal(base + "# " + dotted(100) + "\n[sim]\nplant = \"ideal\" # " + dotted(40) + "\n"),
      "(accepted)");
  EXPECT_NE(refusal(base + "[sim]\nplant = \"" + dotted(40) + "\"\n").find("unknown plant"),
            std::string::npos);
  // --set: the key's parts, the whole length, and a value of nested inline tables.
  m = refusal(base, {dotted(60000) + "=1"});
  EXPECT_EQ(m.rfind("--set a.a.a.a", 0), 0u) << m;
  EXPECT_NE(m.find("120001 characters (at most 8192)"), std::string::npos) << m;
  EXPECT_LT(m.size(), 200u);
  m = refusal(base, {dotted(1000) + "=1"});
  EXPECT_NE(m.find("the key has 1000 dotted parts (at most 32)"), std::string::npos) << m;
  m = refusal(base, {"x={" + dotted(100) + "=1}"});
  EXPECT_NE(m.find("has more than 32 dotted parts"), std::string::npos) << m;
  EXPECT_EQ(refusal(base, {"controller.k0=4"}), "(accepted)");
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
