// Colours and number formatting shared by the views.
#pragma once

#include <string>
#include <vector>

#include "panservo/render/view.hpp"

namespace panservo::render::style {

inline constexpr Color kBackground{0.975f, 0.975f, 0.965f, 1};
inline constexpr Color kPanel{1, 1, 1, 1};
inline constexpr Color kBorder{0.62f, 0.63f, 0.66f, 1};
inline constexpr Color kText{0.10f, 0.11f, 0.13f, 1};
inline constexpr Color kMuted{0.40f, 0.42f, 0.46f, 1};
inline constexpr Color kGrid{0.88f, 0.89f, 0.90f, 1};
// Features s = -1, 0, +1 (y1, y2, y3), in every view.
inline constexpr Color kFeature[3] = {
    {0.86f, 0.18f, 0.16f, 1}, {0.12f, 0.58f, 0.20f, 1}, {0.13f, 0.33f, 0.86f, 1}};
inline constexpr Color kGoal{0.55f, 0.05f, 0.55f, 1};
inline constexpr Color kRobot{0.96f, 0.56f, 0.12f, 1};
inline constexpr Color kRobotEdge{0.35f, 0.18f, 0.02f, 1};
inline constexpr Color kCamera{0.08f, 0.08f, 0.10f, 1};
inline constexpr Color kTrajectory{0.10f, 0.10f, 0.12f, 1};
inline constexpr Color kFov{1.0f, 0.85f, 0.2f, 0.2f};
inline constexpr Color kFovEdge{0.70f, 0.52f, 0.0f, 0.9f};
inline constexpr Color kBoundary{0.75f, 0.12f, 0.10f, 1};
inline constexpr Color kWarn{0.80f, 0.10f, 0.08f, 1};

// Ticks at multiples of 1, 2 or 5 x 10^k covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target, double* step = nullptr);
// A tick label with as many decimals as the step needs ("-0.5", "2", "0.05").
std::string tick_label(double v, double step);
// printf into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace panservo::render::style
