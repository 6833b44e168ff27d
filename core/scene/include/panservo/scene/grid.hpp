// A grid over scene keys, for sweeps: axes named by keys of the parameter table, their
// Cartesian product in one fixed order (the last axis varies fastest).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "panservo/core/params.hpp"
#include "panservo/scene/scene.hpp"

namespace panservo {

struct GridAxis {
  std::string spec;  // as given, "controller.k0=1:8:32"
  std::string key;
  const ParamInfo* info = nullptr;
  std::vector<double> values;  // a choice's values are its indices
};

// Parses "KEY=LO:HI:N" (N values, linear), "KEY=LO:HI:N:log" (geometric) or "KEY=V1,V2,..."
// (numbers, or a choice's names). Every value is checked against the key's table entry.
// Throws SceneError naming the spec and what is wrong: an unknown key, a key that is not a
// number where a range is given, N < 1, a log range through 0, a value out of range.
GridAxis parse_grid_axis(std::string_view spec);

// The fields of `s` between `sep`s ("a,,b" gives a, empty, b; "" gives one empty field).
std::vector<std::string> split_fields(std::string_view s, char sep);

// The number of cells; throws SceneError when it exceeds `limit`.
std::uint64_t grid_cell_count(const std::vector<GridAxis>& axes,
                              std::uint64_t limit = std::uint64_t{1} << 32);
// Cell i's values, one (key, value) per axis.
std::vector<std::pair<std::string, double>> grid_cell(const std::vector<GridAxis>& axes,
                                                      std::uint64_t i);
// The scene with cell i's values set (through set_param: the table's checks).
Scene apply_grid_cell(const Scene& base, const std::vector<GridAxis>& axes, std::uint64_t i);

}  // namespace panservo
