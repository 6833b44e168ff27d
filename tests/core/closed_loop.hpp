// Runs the ideal closed loop and records what the closed-loop tests assert on.
#pragma once

#include <vector>

#include "panservo/core/plant.hpp"
#include "panservo/core/runner.hpp"
#include "util.hpp"

namespace panservo::test {

struct LoopResult {
  std::vector<Sample> samples;  // every tick
  double max_eta_increase = 0;  // over consecutive ticks
  double max_phi = 0;
  double final_error = 0;  // |p - p*|
  bool always_ok = true;
};

class Recorder final : public SampleSink {
 public:
  std::vector<Sample> samples;
  void on_sample(const Sample& s) override { samples.push_back(s); }
};

inline LoopResult run_loop(const SensorModel& m, const NfParams& nf, const ControllerConfig& cfg,
                           const BodyState& start, double dt, double duration,
                           int sample_stride = 1) {
  Controller ctl(m, nf, cfg, estimate_upsilon2(m, nf));
  IdealPlant plant(m, start);
  Recorder rec;
  rec.samples.reserve(static_cast<std::size_t>(duration / dt / sample_stride) + 2);
  Runner runner(plant, ctl, dt, sample_stride);
  runner.add_sink(&rec);
  const long n = std::lround(duration / dt);
  for (long i = 0; i < n; ++i) runner.step();
  runner.finish();
  LoopResult r;
  r.max_eta_increase = runner.stats().max_eta_increase;
  r.max_phi = runner.stats().max_phi;
  r.always_ok = runner.stats().invalid_ticks == 0;
  r.final_error = (plant.state().z() - nf.z_goal).head<2>().norm();
  r.samples = std::move(rec.samples);
  return r;
}

// The sample at time t (samples every `dt * stride`).
inline const Sample& at(const LoopResult& r, double t) {
  const double step = r.samples[1].t - r.samples[0].t;
  return r.samples[static_cast<std::size_t>(std::lround(t / step))];
}

}  // namespace panservo::test
