// The host link's meters (LinkStats): frame rates, and the latency from a measurement's
// arrival to its command's write, over the last 1000 commands and over the whole run. No
// clock of its own: the caller gives the times. Allocates only in the constructor.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace panservo::serial {

// Running totals, never cleared, from which the rates are taken.
struct LinkCounts {
  std::uint64_t measurements = 0;  // MEASUREMENTs or TELEMETRYs used
  std::uint64_t commands = 0;      // COMMANDs sent
  std::uint64_t frames = 0;        // intact frames received
};

class LinkMeters {
 public:
  static constexpr double kRateWindow = 0.5;    // rates are recomputed this often [s]
  static constexpr std::size_t kWindow = 1000;  // the recent latencies kept
  static constexpr std::size_t kBins = 20000;   // 1 us each; the last holds 20 ms and more

  LinkMeters();

  // Recomputes the rates and the recent p99 when kRateWindow has passed since the last time;
  // returns whether it did.
  bool update(double now, const LinkCounts& totals);
  // One command written `latency_us` after its measurement arrived.
  void command(float latency_us);
  // Forgets every latency (a new run); the rates go on.
  void clear_latency();

  double meas_rate_hz() const { return meas_rate_; }
  double cmd_rate_hz() const { return cmd_rate_; }
  double rx_rate_hz() const { return rx_rate_; }
  // 99th percentile of the last kWindow latencies, as of the last update() that recomputed.
  double recent_p99_us() const { return recent_p99_; }
  // Over every command since clear_latency(): count, quantile q (the upper edge of its 1 us
  // bin) and largest.
  std::uint64_t timed() const { return count_; }
  double quantile_us(double q) const;
  double max_us() const { return max_; }

 private:
  double rate_t0_ = 0;
  LinkCounts at_rate_;
  double meas_rate_ = 0, cmd_rate_ = 0, rx_rate_ = 0;
  std::vector<float> ring_;  // the last kWindow latencies [us]
  std::size_t head_ = 0;
  std::vector<float> scratch_;       // for the percentile of the ring
  std::vector<std::uint32_t> hist_;  // whole run, 1 us bins, the last one open
  std::uint64_t count_ = 0;
  float max_ = 0;
  double recent_p99_ = 0;
};

}  // namespace panservo::serial
