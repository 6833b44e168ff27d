#include "panservo/replay/replay_backend.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <stdexcept>
#include <string_view>

#include "panservo/core/plant.hpp"
#include "panservo/scene/trace.hpp"

namespace panservo {

namespace {

const char* const kRecorded[] = {"v1", "v3", "u2", "phi", "eta"};
constexpr Status kStatuses[] = {Status::ok, Status::invalid_measurement, Status::non_finite,
                                Status::outside_visible};

// Lines read one at a time through a fixed buffer, never longer than
// ReplayBackend::kMaxLine: a file without newlines costs kMaxLine of memory, not its size.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : f_(std::fopen(path.c_str(), "rb")), buf_(kChunk) {}
  ~LineReader() {
    if (f_) std::fclose(f_);
  }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;
  bool is_open() const { return f_ != nullptr; }
  // The next line without its LF (and CR); false at the end. `ended` tells whether the line
  // had its newline (a trace cut by a crash ends without one). Throws when a line is longer
  // than kMaxLine.
  bool next(std::string_view& line, bool& ended, const std::string& path, int lineno) {
    for (std::size_t scanned = 0;;) {
      const char* nl = static_cast<const char*>(
          std::memchr(buf_.data() + begin_ + scanned, '\n', end_ - begin_ - scanned));
      if (nl) {
        line = std::string_view(buf_.data() + begin_,
                                static_cast<std::size_t>(nl - buf_.data()) - begin_);
        begin_ = static_cast<std::size_t>(nl - buf_.data()) + 1;
        ended = true;
        break;
      }
      scanned = end_ - begin_;
      if (scanned > ReplayBackend::kMaxLine)
        throw TraceError(path + ":" + std::to_string(lineno) + ": a line longer than " +
                         std::to_string(ReplayBackend::kMaxLine) + " characters: not a trace row");
      if (begin_ > 0) {  // keep the partial line at the front, then read more after it
        std::memmove(buf_.data(), buf_.data() + begin_, scanned);
        begin_ = 0;
        end_ = scanned;
      }
      const std::size_t got = f_ ? std::fread(buf_.data() + end_, 1, buf_.size() - end_, f_) : 0;
      if (got == 0) {
        if (end_ == begin_) return false;
        line = std::string_view(buf_.data() + begin_, end_ - begin_);
        begin_ = end_;
        ended = false;
        break;
      }
      end_ += got;
    }
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);  // CRLF reads as LF
    return true;
  }

 private:
  static constexpr std::size_t kChunk = ReplayBackend::kMaxLine + 65536;
  std::FILE* f_;
  std::vector<char> buf_;
  std::size_t begin_ = 0, end_ = 0;
};

void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  for (std::size_t at = 0;;) {
    const std::size_t comma = line.find(',', at);
    out.push_back(line.substr(at, comma == std::string_view::npos ? comma : comma - at));
    if (comma == std::string_view::npos) return;
    at = comma + 1;
  }
}

bool parse_number(std::string_view s, double& v) {
  if (s == "nan") {
    v = std::nan("");
    return true;
  }
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

ReplayBackend::ReplayBackend(const std::string& path, const SensorModel& sensor, double span)
    : path_(path), sensor_(sensor) {
  LineReader in(path);
  if (!in.is_open()) throw TraceError(path + ": cannot open the trace");
  std::string_view line;
  bool ended = false;
  int lineno = 1;
  std::vector<std::string_view> cells;
  if (in.next(line, ended, path, lineno)) split(line, cells);
  if (line.rfind("t,", 0) != 0 || cells.empty())
    throw TraceError(path + ":1: not a panservo trace (the header must start with 't,')");
  std::vector<std::string> header(cells.begin(), cells.end());
  const auto column = [&](std::string_view name, bool required = true) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it != header.end()) return static_cast<int>(it - header.begin());
    if (required)
      throw TraceError(path + ":1: not a panservo trace: no column '" + std::string(name) + "'");
    return -1;
  };
  const int ct = column("t"), cp1 = column("p1"), cp2 = column("p2"), cth = column("theta"),
            cal = column("alpha"), cu1 = column("u1"), cad = column("alphadot"), cy1 = column("y1"),
            cy2 = column("y2"), cy3 = column("y3"), cv = column("valid");
  int crec[5];
  for (int i = 0; i < 5; ++i) crec[i] = column(kRecorded[i]);
  // Extra columns are those after the last fixed column ("status").
  const int cstatus = column(trace_columns().back().name);
  std::vector<int> cextra;
  for (int i = 0; i < 5; ++i) extra_names_.push_back(std::string("rec_") + kRecorded[i]);
  for (int i = cstatus + 1; i < static_cast<int>(header.size()); ++i) {
    if (static_cast<int>(extra_names_.size()) >= kMaxExtra) break;
    if (header[i].rfind("rec_", 0) == 0) continue;  // a replay of a replay: keep the first
    cextra.push_back(i);
    extra_names_.push_back(header[i]);
  }
  stride_ = cextra.size();
  std::vector<double> row(header.size());
  while (in.next(line, ended, path, ++lineno)) {
    if (line.empty()) continue;
    // A trace cut by a crash or kill -9 ends in a row without its newline: keep what came
    // before it.
    if (!ended) break;
    const std::string at = path + ":" + std::to_string(lineno) + ": ";
    split(line, cells);
    if (cells.size() != header.size())
      throw TraceError(at + std::to_string(cells.size()) + " columns, the header has " +
                       std::to_string(header.size()));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (static_cast<int>(c) == cstatus) {
        if (std::none_of(std::begin(kStatuses), std::end(kStatuses),
                         [&](Status k) { return cells[c] == to_string(k); }))
          throw TraceError(at + "column 'status': '" + std::string(cells[c].substr(0, 60)) +
                           "' is not a status");
        continue;
      }
      if (!parse_number(cells[c], row[c]))
        throw TraceError(at + "column '" + header[c] + "': '" +
                         std::string(cells[c].substr(0, 60)) + "' is not a number");
    }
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
    if (!std::isfinite(r.t) || (!rows_.empty() && r.t < rows_.back().t))
      throw TraceError(at + "time goes backwards or is not a number");
    if (rows_.size() >= kMaxRows)
      throw TraceError(path + ": more than " + std::to_string(kMaxRows) +
                       " rows to replay (a replay holds at most that many, about " +
                       std::to_string((sizeof(ReplayRow) + 8 * stride_) * kMaxRows >> 20) +
                       " MB): replay a shorter part with sim.duration");
    rows_.push_back(r);
    for (int c : cextra) extra_.push_back(row[c]);
    // Read what the replay needs: its span from the first row, and the row after for the
    // interpolation.
    if (r.t - rows_.front().t > span) break;
  }
  if (rows_.size() < 2)
    throw TraceError(path + ": a replay needs at least two rows, the trace has " +
                     std::to_string(rows_.size()));
  std::vector<double> gaps;
  gaps.reserve(rows_.size() - 1);
  for (std::size_t i = 1; i < rows_.size(); ++i) gaps.push_back(rows_[i].t - rows_[i - 1].t);
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<long>(gaps.size() / 2), gaps.end());
  period_ = gaps[gaps.size() / 2];
  if (!(period_ > 0)) throw TraceError(path + ": rows are not spaced in time (median spacing 0)");
  t_ = start_time();
}

double ReplayBackend::control_period(double sample_every) const {
  // The tick nearest the rows' spacing of which sample_every is a whole multiple, at most
  // 1 / kMinPeriod ticks a second (rows closer than that are passed over).
  const double n = std::clamp(std::round(sample_every / period_), 1.0,
                              std::max(1.0, std::floor(sample_every / kMinPeriod)));
  return sample_every / n;
}

std::size_t ReplayBackend::index_at(double t) const {
  // A row at t up to rounding counts as at or before it (ticks add up their period).
  t += 1e-9 * period_;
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
  const std::size_t i = index_at(t_);
  for (std::size_t c = 0; c < stride_ && k < kMaxExtra; ++c) out[k++] = extra_[i * stride_ + c];
}

}  // namespace panservo
