#include "reference_states.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>

#include "panservo/core/plant.hpp"
#include "panservo/robot/robot.hpp"

namespace panservo::test {

namespace {

constexpr int kCandidates = 64;

// Candidate states spread over the default scene's visible set, from plain arithmetic (no libm
// in making them); those outside V are skipped.
BodyState candidate(int i) {
  BodyState x;
  x.p1 = -1.5 + 0.047 * i;
  x.p2 = -4.2 + 0.05 * ((i * 7) % kCandidates);
  x.theta = -3.0 + 0.1 * ((i * 13) % kCandidates);
  x.alpha = -0.5 + 0.016 * ((i * 29) % kCandidates);
  x.u1 = -0.5 + 0.02 * ((i * 11) % kCandidates);
  x.alphadot = -0.3 + 0.01 * ((i * 5) % kCandidates);
  return x;
}

// Prints the doubles as their bit patterns (newlib-nano's printf has no %a or %llx).
void print_line(const char* what, int i, int status, const double* v, int n) {
  std::printf("%s %d %d", what, i, status);
  for (int k = 0; k < n; ++k) {
    std::uint64_t b;
    std::memcpy(&b, &v[k], sizeof b);
    std::printf(" %08lx%08lx", static_cast<unsigned long>(b >> 32),
                static_cast<unsigned long>(b & 0xffffffffu));
  }
  std::printf("\n");
}

}  // namespace

int print_reference() {
  const robot::RobotConfig c = robot::RobotConfig::defaults();
  int lines = 0;
  for (int i = 0; i < kCandidates; ++i) {
    const BodyState x = candidate(i);
    if (!in_visible_set(c.sensor, x.z())) continue;
    Controller ctl(c.sensor, c.nf, c.controller, c.upsilon2);
    Measurement m = measure_state(c.sensor, x, 0);
    m.theta = x.theta;
    const ControllerOutput o = ctl.evaluate(m);
    const double v[] = {o.cmd.v1, o.cmd.v3, o.cmd.u2, o.phi, o.eta};
    print_line("state", i, static_cast<int>(o.status), v, 5);
    ++lines;
  }
  // The closed loop from the default start: 2000 ticks of 2 ms, the controller each tick.
  IdealPlant plant(c.sensor, BodyState{0.8, -3.5, 1.5708, 0.25, 0, 0});
  Controller ctl(c.sensor, c.nf, c.controller, c.upsilon2);
  for (int k = 1; k <= 2000; ++k) {
    const ControllerOutput o = ctl.evaluate(plant.measure());
    ctl.commit(o);
    plant.advance(0.002, o.cmd, nullptr);
    if (k % 500 == 0) {
      const BodyState x = plant.state();
      const double v[] = {x.p1, x.p2, x.theta, x.alpha, x.u1, x.alphadot};
      print_line("loop", k, 0, v, 6);
      ++lines;
    }
  }
  return lines;
}

double run_evaluations(int n) {
  const robot::RobotConfig c = robot::RobotConfig::defaults();
  Controller ctl(c.sensor, c.nf, c.controller, c.upsilon2);
  Measurement ms[kCandidates];
  int count = 0;
  for (int i = 0; i < kCandidates; ++i) {
    const BodyState x = candidate(i);
    if (!in_visible_set(c.sensor, x.z())) continue;
    ms[count] = measure_state(c.sensor, x, 0);
    ms[count++].theta = x.theta;
  }
  double sum = 0;
  for (int k = 0; k < n; ++k) {
    const ControllerOutput o = ctl.evaluate(ms[k % count]);
    sum += o.cmd.v1 + o.cmd.u2;
  }
  return sum;
}

}  // namespace panservo::test
