// Benchmarks of the core (docs/performance.md): one controller evaluation, and the ideal
// closed loop's speed against real time.
#include <benchmark/benchmark.h>

#include "panservo/core/plant.hpp"
#include "panservo/core/runner.hpp"

namespace panservo {
namespace {

NfParams nf() {
  NfParams p;
  p.z_goal = {0, -2, 0};
  return p;
}

// Smooth orientation, feedforward graph error, with Df: from a measurement, as on the robot.
void BM_ControllerEvaluate(benchmark::State& state) {
  const SensorModel m = SensorModel::from_degrees(1, 45);
  const Controller ctl(m, nf(), ControllerConfig{}, 1.0);
  const Measurement meas = measure_state(m, {0.5, -3, 1.2, 0.2, 0.3, -0.05}, 0);
  for (auto _ : state) benchmark::DoNotOptimize(ctl.evaluate(meas));
}
BENCHMARK(BM_ControllerEvaluate);

// One second of simulated time of docs/model.md's closed-loop example (RK4, dt = 2 ms, the
// controller at every stage). Real-time factor = 1 s / time per iteration.
void BM_IdealClosedLoopOneSecond(benchmark::State& state) {
  const SensorModel m = SensorModel::from_degrees(1, 45);
  Controller ctl(m, nf(), ControllerConfig{}, estimate_upsilon2(m, nf()));
  IdealPlant plant(m);
  Runner runner(plant, ctl, 0.002, 5);
  for (auto _ : state) {
    runner.reset({0.8, -3.5, 1.5708, 0.25, 0, 0});
    for (int i = 0; i < 500; ++i) runner.step();
    benchmark::DoNotOptimize(plant.state());
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_IdealClosedLoopOneSecond)->Unit(benchmark::kMillisecond);

// The set-up of a run (docs/performance.md, "Upsilon2"): Upsilon2 for the default scene's NF,
// eq. 18 with eps from 0.1 to 1 in 64 steps (as a sweep over nf.eps), one estimate an iteration.
void BM_EstimateUpsilon2(benchmark::State& state) {
  const SensorModel m = SensorModel::from_degrees(1, 45);
  NfParams p = nf();
  int i = 0;
  for (auto _ : state) {
    p.eps = 0.1 + 0.9 * (i++ % 64) / 63.0;
    benchmark::DoNotOptimize(estimate_upsilon2(m, p));
  }
}
BENCHMARK(BM_EstimateUpsilon2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace panservo

BENCHMARK_MAIN();
