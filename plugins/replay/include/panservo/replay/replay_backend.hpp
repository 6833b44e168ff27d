// The robot back-end "replay": plays back a trace CSV (docs/trace.md; panservo sim --trace,
// panservo link --trace) as if it were a robot, selected as replay:FILE.csv. The
// controller runs again on the recorded measurements (so changed gains can be compared with
// the recorded run); the recorded commands and phi, eta come out as extra columns.
//
// It is a Timeline: the GUI scrubs it.
#pragma once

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
  std::vector<double> extra;                        // the recording's own extra columns
};

class ReplayBackend final : public RobotBackend, public Timeline {
 public:
  // Reads the whole file; throws std::runtime_error naming file, line and column when it is not
  // a trace.
  ReplayBackend(const std::string& path, const SensorModel& sensor);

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

  Timeline* timeline() override { return this; }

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
  // Median spacing of the rows: the natural controller period of a replay [s].
  double row_period() const { return period_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  SensorModel sensor_;
  std::vector<ReplayRow> rows_;
  std::vector<std::string> extra_names_;  // rec_* then the recording's extras (kMaxExtra)
  double period_ = 0.01;
  double t_ = 0;
};

}  // namespace panservo
