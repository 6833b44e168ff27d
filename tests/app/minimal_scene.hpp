// The smallest valid scene: a goal and a start, every other key at its default.
#pragma once

namespace panservo::test {

inline constexpr const char* kMinimalScene = R"(
[goal]
p = [0.0, -2.0]

[initial]
p = [0.8, -3.5]
theta = 1.5708
alpha = 0.25
)";

}  // namespace panservo::test
