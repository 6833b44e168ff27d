// Grids over scene keys (scene/grid.hpp): every axis form, the order of the cells, and every
// refusal naming the spec.
#include <gtest/gtest.h>

#include <string>

#include "minimal_scene.hpp"
#include "panservo/scene/grid.hpp"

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

}  // namespace
}  // namespace panservo
