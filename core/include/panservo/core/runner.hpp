// A runner owns the loop: it steps one back-end and one controller at the controller rate
// and hands samples to sinks (a trace ring buffer, a CSV writer, link telemetry).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "panservo/core/backend.hpp"
#include "panservo/core/controller.hpp"

namespace panservo {

// Most trace columns a back-end adds (RobotBackend::extra_count); make_backend refuses more,
// and a Runner keeps only this many.
inline constexpr int kMaxExtra = 32;

// One row of a trace: the state and the controller's outputs at one instant.
struct Sample {
  double t = 0;
  BodyState x;
  Vec3 y = Vec3::Zero();
  bool valid = false;
  ControllerOutput out;
  std::array<double, kMaxExtra> extra{};
};

class SampleSink {
 public:
  virtual void on_sample(const Sample& s) = 0;

 protected:
  ~SampleSink() = default;
};

// Fixed-capacity ring buffer of samples (allocates once, at construction).
class Trace final : public SampleSink {
 public:
  explicit Trace(std::size_t capacity) : buf_(capacity) {}
  void on_sample(const Sample& s) override;
  void clear() { size_ = head_ = 0; }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return buf_.size(); }
  // i = 0 is the oldest sample kept.
  const Sample& operator[](std::size_t i) const { return buf_[(head_ + i) % buf_.size()]; }
  const Sample& back() const { return (*this)[size_ - 1]; }

 private:
  std::vector<Sample> buf_;
  std::size_t size_ = 0, head_ = 0;
};

struct RunStats {
  std::int64_t ticks = 0;
  double max_phi = 0;
  double max_eta_increase = 0;  // largest eta(t + dt) - eta(t) over valid consecutive ticks
  std::int64_t invalid_ticks = 0;
  int landmark_lost = 0;  // valid -> invalid transitions
};

class Runner final : private CommandSource {
 public:
  // dt: controller period; a sample goes to the sinks every `sample_stride` ticks.
  Runner(RobotBackend& backend, Controller& controller, double dt, int sample_stride);

  void add_sink(SampleSink* s);
  void remove_sink(SampleSink* s);
  // One control tick: measure, evaluate, commit, sample when due, advance the back-end.
  void step();
  // Samples the current instant if it is due (the last row of a run).
  void finish();
  // Back to t = 0 from `start`, statistics cleared; last() is the new start's sample.
  void reset(const BodyState& start);

  const Sample& last() const { return last_; }
  const RunStats& stats() const { return stats_; }
  double time() const { return backend_.time(); }
  double dt() const { return dt_; }
  RobotBackend& backend() { return backend_; }
  Controller& controller() { return controller_; }

 private:
  Command command(const Measurement& m) override { return controller_.evaluate(m).cmd; }
  void evaluate_now();
  void emit();

  RobotBackend& backend_;
  Controller& controller_;
  double dt_;
  int stride_;
  std::vector<double> extra_buf_;  // the back-end's extras, then the first kMaxExtra kept
  std::array<SampleSink*, 4> sinks_{};
  int n_sinks_ = 0;
  Sample last_;
  RunStats stats_;
  bool have_prev_ = false;
  double eta_prev_ = 0;
  bool prev_valid_ = true;
};

}  // namespace panservo
