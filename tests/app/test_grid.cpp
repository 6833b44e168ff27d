// Grids over scene keys (scene/grid.hpp): every axis form, the order of the cells, and every
// refusal naming the spec.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "minimal_scene.hpp"
#include "panservo/app/sweep.hpp"
#include "panservo/scene/grid.hpp"
#include "panservo/scene/section.hpp"

namespace panservo {
namespace {

std::string refusal(const std::string& spec) {
  try {
    (void)parse_grid_axis(spec);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Grid, LinearLogAndListAxes) {
  const GridAxis lin = parse_grid_axis("controller.k0=1:8:8");
  ASSERT_EQ(lin.values.size(), 8u);
  EXPECT_DOUBLE_EQ(lin.values[0], 1);
  EXPECT_DOUBLE_EQ(lin.values[3], 4);
  EXPECT_EQ(lin.values[7], 8);
  const GridAxis log = parse_grid_axis("nf.eps=0.01:1:3:log");
  ASSERT_EQ(log.values.size(), 3u);
  EXPECT_NEAR(log.values[1], 0.1, 1e-15);
  EXPECT_EQ(log.values[2], 1);
  const GridAxis list = parse_grid_axis("disturbance.force_std=0,5,12.5");
  EXPECT_EQ(list.values, (std::vector<double>{0, 5, 12.5}));
  const GridAxis kind = parse_grid_axis("nf.kind=kr,new");
  EXPECT_EQ(kind.values, (std::vector<double>{1, 0}));
  EXPECT_EQ(parse_grid_axis("controller.k1=2:2:1").values, (std::vector<double>{2}));
}

TEST(Grid, CellsInOneOrderLastAxisFastest) {
  const std::vector<GridAxis> axes = {parse_grid_axis("controller.k0=1,2"),
                                      parse_grid_axis("nf.kind=new,kr"),
                                      parse_grid_axis("controller.k1=1:3:3")};
  ASSERT_EQ(grid_cell_count(axes), 12u);
  const auto c = grid_cell(axes, 7);  // k0 = 2, kind = new, k1 = 2
  EXPECT_EQ(c[0], (std::pair<std::string, double>{"controller.k0", 2}));
  EXPECT_EQ(c[1], (std::pair<std::string, double>{"nf.kind", 0}));
  EXPECT_EQ(c[2], (std::pair<std::string, double>{"controller.k1", 2}));
  const Scene base = parse_scene(test::kMinimalScene, "s.toml");
  const Scene s = apply_grid_cell(base, axes, 11);
  EXPECT_EQ(s.controller.gains.k0, 2);
  EXPECT_EQ(s.nf.kind, NfKind::kr);
  EXPECT_EQ(s.controller.gains.k1, 3);
  EXPECT_EQ(base.controller.gains.k0, 3) << "the base is not changed";
  EXPECT_THROW(grid_cell_count(axes, 10), SceneError);
}

TEST(Grid, RefusalsNameTheSpecAndWhy) {
  EXPECT_EQ(refusal("controller.k9=1:2:3"),
            "--grid controller.k9=1:2:3: unknown key controller.k9 (panservo params lists them)");
  EXPECT_EQ(refusal("nf.kind=0:1:2"),
            "--grid nf.kind=0:1:2: nf.kind is a choice: list its values, e.g. nf.kind=new,kr");
  EXPECT_EQ(refusal("sim.plant=a,b"),
            "--grid sim.plant=a,b: sim.plant is not a number or a choice; it cannot be a grid "
            "axis");
  EXPECT_EQ(refusal("controller.k0=1:2:0"),
            "--grid controller.k0=1:2:0: N must be a whole number in [1, 1e6]");
  EXPECT_EQ(refusal("sensor.gyro_drift=-1:1:3:log"),
            "--grid sensor.gyro_drift=-1:1:3:log: a log range cannot reach or cross 0");
  EXPECT_EQ(refusal("controller.k0=-1:2:2"),
            "--grid controller.k0=-1:2:2: controller.k0 = -1: must be positive");
  EXPECT_EQ(refusal("nf.kind=new,best"),
            "--grid nf.kind=new,best: 'best': must be one of \"new\", \"kr\"");
  EXPECT_EQ(refusal("controller.k0=1,x"), "--grid controller.k0=1,x: 'x' is not a number");
  EXPECT_NE(refusal("controller.k0"), "(accepted)");
}

// A grid axis takes effect or is refused: for every key a grid accepts, each run's scene has the
// grid's value (sim.seed and initial.* too, which the seeds and starts otherwise set).
TEST(Grid, EveryKeyAGridAcceptsTakesEffect) {
  const Scene base = parse_scene(default_scene_text(), "default.toml");
  int accepted = 0, refused = 0;
  for (const ParamRef& ref : all_params()) {
    const ParamInfo& info = ref.info();
    if (!info.scalar()) continue;
    const std::string key(info.key);
    // Two values the table accepts, other than each other.
    std::vector<double> values;
    const double def = get_param(base, key).value_or(info.def);
    for (const double v : {def, def + 1, def * 1.1 + 0.01, def * 0.9, def - 1, 0.5, 1.0, 0.0}) {
      const double x = info.type == ParamType::real ? v : std::round(v);
      if (info.check(x).empty() && std::find(values.begin(), values.end(), x) == values.end())
        values.push_back(x);
    }
    if (info.type == ParamType::choice) values = {0, static_cast<double>(info.choices.size() - 1)};
    if (values.size() < 2 || values[0] == values[1]) continue;
    std::string spec = key + "=";
    for (std::size_t i = 0; i < 2; ++i) {
      if (i) spec += ",";
      spec += info.type == ParamType::choice
                  ? std::string(info.choices[static_cast<std::size_t>(values[i])])
                  : format_number(values[i]);
    }
    SweepSpec sp;
    sp.axes.push_back(parse_grid_axis(spec));
    try {
      const Sweep sweep(base, sp);
      ++accepted;
      for (std::uint64_t r = 0; r < sweep.runs(); ++r) {
        const Scene s = sweep.scene_of(r);
        EXPECT_EQ(get_param(s, key), sp.axes[0].values[r]) << spec << " run " << r;
      }
    } catch (const SceneError& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find("--grid"), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(accepted, 40) << refused << " refused";
  // The seeds and starts would override these: with --seeds 1 and --starts 0 they take effect,
  // else they are refused.
  SweepSpec seeds;
  seeds.axes = {parse_grid_axis("sim.seed=7,8")};
  seeds.seeds = 2;
  EXPECT_THROW(Sweep(base, seeds), SceneError);
  SweepSpec starts;
  starts.axes = {parse_grid_axis("initial.theta=1,2")};
  starts.starts = 2;
  EXPECT_THROW(Sweep(base, starts), SceneError);
}

}  // namespace
}  // namespace panservo
