#include "panservo/replay/replay_backend.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "panservo/core/plant.hpp"
#include "panservo/scene/trace.hpp"

namespace panservo {

namespace {

const char* const kRecorded[] = {"v1", "v3", "u2", "phi", "eta"};

}  // namespace

ReplayBackend::ReplayBackend(const std::string& path, const SensorModel& sensor)
    : path_(path), sensor_(sensor) {
  const TraceFile tf = read_trace_csv(path);
  const int ct = tf.column("t"), cp1 = tf.column("p1"), cp2 = tf.column("p2"),
            cth = tf.column("theta"), cal = tf.column("alpha"), cu1 = tf.column("u1"),
            cad = tf.column("alphadot"), cy1 = tf.column("y1"), cy2 = tf.column("y2"),
            cy3 = tf.column("y3"), cv = tf.column("valid");
  int crec[5];
  for (int i = 0; i < 5; ++i) crec[i] = tf.column(kRecorded[i]);
  // Extra columns are those after the last fixed column ("status").
  const int cstatus = tf.column(trace_columns().back().name);
  std::vector<int> cextra;
  for (int i = 0; i < 5; ++i) extra_names_.push_back(std::string("rec_") + kRecorded[i]);
  for (int i = cstatus + 1; i < static_cast<int>(tf.header.size()); ++i) {
    if (static_cast<int>(extra_names_.size()) >= kMaxExtra) break;
    if (tf.header[i].rfind("rec_", 0) == 0) continue;  // a replay of a replay: keep the first
    cextra.push_back(i);
    extra_names_.push_back(tf.header[i]);
  }
  for (std::size_t k = 0; k < tf.rows.size(); ++k) {
    const std::vector<double>& row = tf.rows[k];
    ReplayRow r;
    r.t = row[ct];
    r.x = {row[cp1], row[cp2], row[cth], row[cal], row[cu1], row[cad]};
    r.y = {row[cy1], row[cy2], row[cy3]};
    r.valid = row[cv] != 0;
    r.v1 = row[crec[0]];
    r.v3 = row[crec[1]];
    r.u2 = row[crec[2]];
    r.phi = row[crec[3]];
    r.eta = row[crec[4]];
    for (int c : cextra) r.extra.push_back(row[c]);
    if (!std::isfinite(r.t) || (!rows_.empty() && r.t < rows_.back().t))
      throw TraceError(path + ":" + std::to_string(tf.lines[k]) +
                       ": time goes backwards or is not a number");
    rows_.push_back(std::move(r));
  }
  if (rows_.size() < 2)
    throw TraceError(path + ": a replay needs at least two rows, the trace has " +
                     std::to_string(rows_.size()));
  std::vector<double> gaps;
  for (std::size_t i = 1; i < rows_.size(); ++i) gaps.push_back(rows_[i].t - rows_[i - 1].t);
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<long>(gaps.size() / 2), gaps.end());
  period_ = gaps[gaps.size() / 2];
  if (!(period_ > 0)) throw TraceError(path + ": rows are not spaced in time (median spacing 0)");
  t_ = start_time();
}

std::size_t ReplayBackend::index_at(double t) const {
  const auto it = std::upper_bound(rows_.begin(), rows_.end(), t,
                                   [](double v, const ReplayRow& r) { return v < r.t; });
  return it == rows_.begin() ? 0 : static_cast<std::size_t>(it - rows_.begin()) - 1;
}

BodyState ReplayBackend::state() const {
  const std::size_t i = index_at(t_);
  if (i + 1 >= rows_.size()) return rows_[i].x;
  const ReplayRow &a = rows_[i], &b = rows_[i + 1];
  const double s = std::clamp((t_ - a.t) / (b.t - a.t), 0.0, 1.0);
  auto mix = [s](double u, double v) { return u + s * (v - u); };
  return {mix(a.x.p1, b.x.p1),       mix(a.x.p2, b.x.p2), mix(a.x.theta, b.x.theta),
          mix(a.x.alpha, b.x.alpha), mix(a.x.u1, b.x.u1), mix(a.x.alphadot, b.x.alphadot)};
}

Sample ReplayBackend::recorded(std::size_t i) const {
  const ReplayRow& r = rows_[i];
  Sample s;
  s.t = r.t;
  s.x = r.x;
  s.y = r.y;
  s.valid = r.valid;
  s.out.cmd = {r.v1, r.v3, r.u2, false};
  s.out.phi = r.phi;
  s.out.eta = r.eta;
  s.out.status = r.valid && std::isfinite(r.phi) ? Status::ok : Status::invalid_measurement;
  return s;
}

Measurement ReplayBackend::measure() {
  const ReplayRow& r = rows_[index_at(t_)];
  const BodyState x = state();
  // y as recorded (what the robot saw); ydot from the recorded state through Dc (eq. 15).
  Measurement m;
  m.t = t_;
  m.y = r.y;
  m.ydot = Dc(sensor_, x.z()) * x.zdot();
  m.theta = x.theta;
  m.valid = r.valid && m.y.allFinite() && m.ydot.allFinite();
  return m;
}

void ReplayBackend::advance(double dt, const Command& /*u*/, CommandSource* /*stages*/) {
  t_ = std::min(t_ + dt, end_time());
}

void ReplayBackend::reset(const BodyState& /*start*/) {
  t_ = start_time();
}

void ReplayBackend::seek(double t) {
  t_ = std::clamp(t, start_time(), end_time());
}

const char* ReplayBackend::extra_name(int i) const {
  return i >= 0 && i < extra_count() ? extra_names_[i].c_str() : "";
}

void ReplayBackend::extras(double* out) const {
  const ReplayRow& r = rows_[index_at(t_)];
  const double rec[5] = {r.v1, r.v3, r.u2, r.phi, r.eta};
  int k = 0;
  for (double v : rec) out[k++] = v;
  for (double v : r.extra) {
    if (k >= kMaxExtra) break;
    out[k++] = v;
  }
}

}  // namespace panservo
