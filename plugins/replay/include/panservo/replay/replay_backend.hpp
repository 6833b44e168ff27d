// The robot back-end "replay": plays back a trace CSV (docs/trace.md; panservo sim --trace,
// panservo link --trace) as if it were a robot, selected as replay:FILE.csv. The
// controller runs again on the recorded measurements (so changed gains can be compared with
// the recorded run); the recorded commands and phi, eta come out as extra columns.
//
// It is a Timeline: the GUI scrubs it.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "panservo/core/backend.hpp"
#include "panservo/core/capabilities.hpp"
#include "panservo/core/runner.hpp"
#include "panservo/core/sensor.hpp"

namespace panservo {

struct ReplayRow {
  double t = 0;
  BodyState x;
  Vec3 y = Vec3::Zero();
  bool valid = false;
  double v1 = 0, v3 = 0, u2 = 0, phi = 0, eta = 0;  // as recorded (phi, eta NaN when unknown)
};

class ReplayBackend final : public RobotBackend, public Timeline {
 public:
  // A replay holds at most kMaxRows rows (about 220 MB with a link trace's extras); lines are
  // at most kMaxLine characters; it ticks at most every kMinPeriod seconds.
  static constexpr std::size_t kMaxRows = 1'000'000;
  static constexpr std::size_t kMaxLine = 65536;
  static constexpr double kMinPeriod = 1e-4;

  // Reads the rows from the first one up to `span` seconds after it (and the one after, for the
  // interpolation): what a replay of that long needs, never the whole of a huge file. Throws
  // TraceError naming file, line and column when it is not a trace, a line is longer than
  // kMaxLine, or more than kMaxRows rows are needed.
  ReplayBackend(const std::string& path, const SensorModel& sensor,
                double span = std::numeric_limits<double>::infinity());

  const char* name() const override { return "replay"; }
  Measurement measure() override;
  // Moves the replay clock on by dt (held at the last row at the end).
  void advance(double dt, const Command& u, CommandSource* stages) override;
  BodyState state() const override;
  double time() const override { return t_; }
  // Back to the first row; `start` is ignored (a recording has its own).
  void reset(const BodyState& start) override;

  int extra_count() const override { return static_cast<int>(extra_names_.size()); }
  const char* extra_name(int i) const override;
  void extras(double* out) const override;

  Capabilities capabilities() override { return {.timeline = this}; }

  // --- Timeline ---
  void seek(double t) override;
  double start_time() const override { return rows_.front().t; }
  double end_time() const override { return rows_.back().t; }
  bool at_end() const override { return t_ >= end_time(); }
  std::size_t rows() const override { return rows_.size(); }
  std::size_t index_at(double t) const override;
  // Status ok where the row was valid and had phi.
  Sample recorded(std::size_t i) const override;
  const std::string& source() const override { return path_; }
  const ReplayRow& row(std::size_t i) const { return rows_[i]; }
  // Median spacing of the rows [s].
  double row_period() const { return period_; }
  // The replay's controller period: the one nearest row_period() of which sample_every is a
  // whole multiple (a trace recorded by link has rows every 0.0100081 s, say, on no grid), and
  // at least kMinPeriod.
  double control_period(double sample_every) const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  SensorModel sensor_;
  std::vector<ReplayRow> rows_;
  std::vector<double> extra_;  // the recording's own extra columns, stride_ a row
  std::size_t stride_ = 0;
  std::vector<std::string> extra_names_;  // rec_* then the recording's extras (kMaxExtra)
  double period_ = 0.01;
  double t_ = 0;
};

}  // namespace panservo
