// certify --observe (docs/certify.md, "Observed tolerance"): the largest constant disturbance
// acceleration, each sign, under which every one of a set of starts with c < eta < 1 still
// reaches eta <= c on the ideal plant, found by bisection.
#pragma once

#include <vector>

#include "panservo/app/certify.hpp"

namespace panservo {

struct ObserveSpec {
  int starts = 20;          // the first samples with c < eta < band_top, in sample order
  double tolerance = 0.02;  // bisection stops when the bracket is this share of its top
  double limit = 1000;      // [m/s^2, rad/s^2]: larger disturbances are not tried
  double duration = 20;     // [s] of simulated time a start has to reach eta <= c
  double dt = 0.002;        // the plant's step and the control period
};

// Which start failed, and how.
struct ObservedFailure {
  std::size_t start = 0;
  bool left_v = false;  // left V (else: eta > c for the whole duration)
};

// Whether every start reaches eta <= c with the constant disturbance (d, w) (u1dot = v1 + d,
// alphaddot = v3 + w) before `duration`, leaving V counting as a failure. `order` is tried
// first-failing-first and updated; `runs` counts the runs simulated.
bool all_reach(const Certify& cert, const std::vector<BodyState>& starts, double d, double w,
               double c, const ObserveSpec& spec, std::vector<std::size_t>& order, long long& runs,
               ObservedFailure* failed = nullptr);

// One direction's bracket: every start reaches eta <= c at `pass`, some start misses at `fail`
// (fail - pass <= tolerance fail), unless `capped`: passed at the limit.
struct ObservedEdge {
  double pass = 0, fail = 0;
  bool capped = false;
};

struct ObservedTolerance {
  std::size_t starts = 0;
  bool undisturbed_fails = false;                     // a start misses eta <= c with no disturbance
  ObservedFailure undisturbed;                        // which, when it does
  ObservedEdge fore_pos, fore_neg, pan_pos, pan_neg;  // magnitudes, each sign
  long long runs = 0;                                 // closed-loop runs simulated
};

ObservedTolerance observe(const Certify& cert, const std::vector<BodyState>& starts,
                          const ObserveSpec& spec);

}  // namespace panservo
