// The Box2D back-end through the panservo binary and the scene reader: byte-identical traces
// for one seed, and terrain refused with file, line and key.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "box2d_util.hpp"
#include "common/process.hpp"
#include "panservo/scene/scene.hpp"
#include "panservo/scene/terrain.hpp"

namespace panservo {
namespace {

using test::panservo;
using test::slurp;

const std::string kScenes = std::string(PANSERVO_SOURCE_DIR) + "/assets/scenes/";

// Shifting ground, random disturbance and image noise all on: every random source in play.
TEST(Box2dCli, SameSeedGivesIdenticalTraceBytes) {
  const std::string dir = ::testing::TempDir();
  const std::string args = "sim --scene " + kScenes +
                           "shifting.toml --set sim.duration=6 --set disturbance.force_std=10 "
                           "--set sensor.noise=0.002 --trace ";
  const test::CmdRun a = panservo(args + dir + "b2_a.csv --seed 7");
  const test::CmdRun b = panservo(args + dir + "b2_b.csv --seed 7");
  const test::CmdRun c = panservo(args + dir + "b2_c.csv --seed 8");
  ASSERT_EQ(a.status, 0) << a.out;
  ASSERT_EQ(b.status, 0) << b.out;
  ASSERT_EQ(c.status, 0) << c.out;
  const std::string ta = slurp(dir + "b2_a.csv"), tb = slurp(dir + "b2_b.csv"),
                    tc = slurp(dir + "b2_c.csv");
  ASSERT_GT(ta.size(), 10000u);
  EXPECT_TRUE(ta == tb) << "same scene and seed gave different trace bytes";
  EXPECT_FALSE(ta == tc) << "the seed does not reach the disturbance";
  // The back-end's columns are in the header.
  EXPECT_NE(ta.find(",valid,status,v_lat,slip,mu,slab,slab_x,slab_y,"), std::string::npos);
  EXPECT_NE(a.out.find("sim box2d:"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("landmark lost 0"), std::string::npos) << a.out;
}

TEST(Box2dCli, IssueCommandRuns) {
  const std::string out = ::testing::TempDir() + "b2_issue.csv";
  const test::CmdRun r =
      panservo("sim --scene " + kScenes + "shifting.toml --seed 7 --trace " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_GT(slurp(out).size(), 100000u);
}

// The trace keeps, per limit, the share of the run's ticks on which the command hit it: with a
// row every tick, each share is the count of rows naming that limit so far over the ticks.
TEST(Box2dCli, TraceCountsSaturatedTicksPerLimit) {
  const std::string out = ::testing::TempDir() + "b2_sat.csv";
  const test::CmdRun r = panservo("sim --scene " + kScenes +
                                  "pushed.toml --set sim.duration=6 --set sim.sample_every=0.01 "
                                  "--trace " +
                                  out);
  ASSERT_EQ(r.status, 0) << r.out;
  std::istringstream in(slurp(out));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  {
    std::istringstream h(line);
    for (std::string c; std::getline(h, c, ',');) head.push_back(c);
  }
  const auto col = [&](const std::string& name) {
    const auto it = std::find(head.begin(), head.end(), name);
    return it == head.end() ? -1 : static_cast<int>(it - head.begin());
  };
  const int sat = col("sat");
  ASSERT_GE(sat, 0) << line;
  const char* kinds[] = {"sat_drive_force", "sat_traction", "sat_pan_torque", "sat_yaw_traction",
                         "sat_yaw_torque"};
  std::vector<int> share;
  for (const char* k : kinds) {
    share.push_back(col(k));
    ASSERT_GE(share.back(), 0) << k << " not in " << line;
  }
  std::vector<long> count(5, 0);
  long rows = 0, saturated = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::istringstream is(line);
    for (std::string v; std::getline(is, v, ',');) c.push_back(v);
    const int k = std::stoi(c[sat]);
    ASSERT_GE(k, 0);
    ASSERT_LE(k, 5);
    // Row 0 is the start: no tick yet. Row n comes after n ticks, the last of them naming k.
    if (rows > 0 && k > 0) ++count[k - 1], ++saturated;
    for (int j = 0; j < 5; ++j)
      ASSERT_NEAR(std::stod(c[share[j]]), rows > 0 ? double(count[j]) / rows : 0, 1e-9)
          << "row " << rows << " " << kinds[j];
    ++rows;
  }
  EXPECT_GT(rows, 500);
  EXPECT_GT(saturated, 0) << "the push saturates something";
}

// A scene file with the given terrain text after a minimal valid scene.
std::string write_scene(const std::string& name, const std::string& terrain) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream f(path);
  f << "[goal]\np = [0.0, -2.0]\n[initial]\np = [0.8, -3.5]\ntheta = 1.5708\nalpha = 0.25\n"
       "[sim]\nplant = \"box2d\"\nduration = 1.0\n"
    << terrain;
  return path;
}

std::string refusal(const std::string& path) {
  try {
    (void)load_scene_file(path);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

// Lines: 1-9 the scene above, then the terrain text from line 10.
TEST(Box2dTerrain, RefusesBadPolygonsWithFileLineAndKey) {
  struct Case {
    const char* name;
    const char* text;
    const char* expect;  // file name is prepended
  };
  const Case cases[] = {
      {"concave.toml", "[[terrain.patch]]\npolygon = [[0, 0], [2, 0], [1, 0.5], [2, 2], [0, 2]]\n",
       ":11: terrain.patch[0].polygon = [[0, 0], [2, 0], [1, 0.5], [2, 2], [0, 2]]: "
       "not convex"},
      {
          "star.toml",
          "[[obstacle]]\npolygon = [[0, 3], [1.76, -2.43], [-2.85, 0.93], [2.85, 0.93], "
          "[-1.76, -2.43]]\n",
          ":11: obstacle[0].polygon = [[0, 3], [1.76, -2.43], [-2.85, 0.93], [2.85, 0.93], "
          "[-1.76, -2.43]]: not convex: the polygon crosses itself",
      },
      {"collinear.toml", "[[terrain.slab]]\npolygon = [[0, 0], [1, 1], [2, 2]]\n",
       ":11: terrain.slab[0].polygon = [[0, 0], [1, 1], [2, 2]]: degenerate polygon"},
      {"two.toml", "[[terrain.patch]]\npolygon = [[0, 0], [1, 1]]\nfriction = 0.5\n",
       ":11: terrain.patch[0].polygon = [[0, 0], [1, 1]]: degenerate polygon"},
      {"repeat.toml", "[[terrain.patch]]\npolygon = [[0, 0], [1, 0], [1, 0], [0, 1]]\n",
       ":11: terrain.patch[0].polygon"},
      {"friction.toml",
       "[[terrain.patch]]\npolygon = [[0, 0], [1, 0], [0, 1]]\n\n[[terrain.patch]]\npolygon = "
       "[[0, 0], [1, 0], [0, 1]]\nfriction = -0.2\n",
       ":15: terrain.patch[1].friction = -0.2: friction must be >= 0"},
      {"mass.toml", "[[terrain.slab]]\npolygon = [[0, 0], [1, 0], [0, 1]]\nmass = 0.0\n",
       ":12: terrain.slab[0].mass = 0: mass must be positive"},
      {"ground.toml",
       "[[terrain.slab]]\npolygon = [[0, 0], [1, 0], [0, 1]]\nground_friction = -1.0\n",
       ":12: terrain.slab[0].ground_friction = -1: friction must be >= 0"},
      {"vertex.toml", "[[obstacle]]\npolygon = [[0, 0], [1, 0, 3], [0, 1]]\n",
       ":11: obstacle[0].polygon = [1, 0, 3]: each vertex must be"},
      {"default.toml", "[terrain]\ndefault_friction = -0.5\n",
       ":11: terrain.default_friction = -0.5: must be >= 0"},
  };
  for (const Case& c : cases) {
    const std::string path = write_scene(std::string("b2_") + c.name, c.text);
    const std::string msg = refusal(path);
    EXPECT_NE(msg.find(path + c.expect), std::string::npos) << c.name << ": " << msg;
  }
}

TEST(Box2dTerrain, AcceptsEitherWindingAndStoresCounterClockwise) {
  const std::string path =
      write_scene("b2_winding.toml",
                  "[[terrain.patch]]\npolygon = [[0, 0], [0, 1], [1, 1], [1, 0]]\nfriction = 0.3\n"
                  "[[obstacle]]\npolygon = [[3, 0], [4, 0], [4, 1], [3, 1], [2.5, 0.5]]\n");
  const Terrain t = load_scene_file(path).terrain;
  ASSERT_EQ(t.patches.size(), 1u);
  ASSERT_EQ(t.obstacles.size(), 1u);
  EXPECT_DOUBLE_EQ(t.patches[0].friction, 0.3);
  for (const auto* poly : {&t.patches[0].polygon, &t.obstacles[0].polygon}) {
    double area2 = 0;
    for (std::size_t i = 0; i < poly->size(); ++i) {
      const Vec2 &a = (*poly)[i], &b = (*poly)[(i + 1) % poly->size()];
      area2 += a[0] * b[1] - a[1] * b[0];
    }
    EXPECT_GT(area2, 0);
  }
  EXPECT_DOUBLE_EQ(t.default_friction, 0.8);
}

TEST(Box2dTerrain, BinaryRefusesBadTerrainWithExitTwo) {
  const std::string path = write_scene("b2_cli_bad.toml",
                                       "[[terrain.slab]]\npolygon = [[0, 0], [1, 0], [0, 1]]\n"
                                       "mass = -2.0\n");
  const test::CmdRun r = panservo("sim --scene " + path);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(path + ":12: terrain.slab[0].mass = -2: mass must be positive"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("nan"), std::string::npos);
}

// Stacked sheets: `on` names an earlier slab that the sheet overlaps, else exit 2 naming the
// key, nothing run.
TEST(Box2dTerrain, StackedSheetsMustLieOnAnEarlierOverlappingSlab) {
  const std::string two =
      "[[terrain.slab]]\npolygon = [[0, -4], [1, -4], [1, -3], [0, -3]]\n"
      "[[terrain.slab]]\npolygon = [[%s, -4], [%s, -4], [%s, -3], [%s, -3]]\non = %s\n";
  const auto scene_with = [&](const char* name, const char* x0, const char* x1, const char* on) {
    char text[512];
    std::snprintf(text, sizeof text, two.c_str(), x0, x1, x1, x0, on);
    return write_scene(name, text);
  };
  struct Case {
    const char *x0, *x1, *on, *want;
  };
  for (const Case& c :
       {Case{"2", "3", "0", "terrain.slab[1].on = 0: slab 1 does not overlap slab 0"},
        Case{"0.2", "0.8", "1", "terrain.slab[1].on = 1: must be -1 (the ground) or"},
        Case{"0.2", "0.8", "0.5", "terrain.slab[1].on = 0.5: expected an integer"},
        Case{"0.2", "0.8", "-2", "terrain.slab[1].on = -2: must be >= -1"}}) {
    const std::string path = scene_with("b2_stack_bad.toml", c.x0, c.x1, c.on);
    const test::CmdRun r =
        panservo("sim --scene " + path + " --trace " + ::testing::TempDir() + "b2_stack_never.csv");
    EXPECT_EQ(r.status, 2) << c.on << "\n" << r.out;
    EXPECT_NE(r.out.find(c.want), std::string::npos) << r.out;
  }
  const std::string ok = scene_with("b2_stack_ok.toml", "0.2", "0.8", "0");
  const test::CmdRun r = panservo("sim --scene " + ok + " --set sim.duration=1");
  EXPECT_EQ(r.status, 0) << r.out;
}

// The gait's keys are checked like every other (exit 2, the key and why).
TEST(Box2dCli, GaitKeysAreChecked) {
  for (const char* set : {"robot.gait=walk", "robot.gait_amplitude=3", "robot.gait_amplitude=-0.1",
                          "robot.gait_load=1.5", "robot.stride_length=0", "robot.gait_full_hz=nan",
                          "terrain.slab_friction_scale=-1", "terrain.slab_jitter=20"}) {
    const test::CmdRun r =
        test::panservo("sim --scene " + test::scene_path("shifting.toml") + " --set " + set);
    EXPECT_EQ(r.status, 2) << set << "\n" << r.out;
    EXPECT_NE(r.out.find(std::string("--set ") + set + ": "), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace panservo

namespace panservo {
namespace {

// Values the physics cannot take are refused before any work, naming the key (they used to
// reach Box2D's assertions and abort).
TEST(Box2dCli, ValuesBeyondTheirRangeAreRefusedNotAsserted) {
  for (const char* set : {"initial.theta=1e300", "initial.u1=1e300", "initial.alphadot=-1e300",
                          "disturbance.force_std=1e300", "sim.duration=1e300", "sim.dt=1e-300",
                          "sensor.camera_hz=1e12", "robot.mass=1e300"}) {
    const test::CmdRun r =
        test::panservo("sim --scene " + test::scene_path("good-traction.toml") + " --set " + set);
    EXPECT_EQ(r.status, 2) << set << "\n" << r.out;
    EXPECT_NE(r.out.find(std::string("--set ") + set + ": "), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace panservo
