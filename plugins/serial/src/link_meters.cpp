#include "panservo/serial/link_meters.hpp"

#include <algorithm>
#include <cmath>

namespace panservo::serial {

LinkMeters::LinkMeters() {
  ring_.reserve(kWindow);
  scratch_.reserve(kWindow);
  hist_.assign(kBins, 0);
}

bool LinkMeters::update(double now, const LinkCounts& totals) {
  const double dt = now - rate_t0_;
  if (dt < kRateWindow) return false;
  scratch_.assign(ring_.begin(), ring_.end());
  recent_p99_ = 0;
  if (!scratch_.empty()) {
    const std::size_t k =
        std::min(scratch_.size() - 1, static_cast<std::size_t>(0.99 * scratch_.size()));
    std::nth_element(scratch_.begin(), scratch_.begin() + static_cast<long>(k), scratch_.end());
    recent_p99_ = scratch_[k];
  }
  meas_rate_ = (totals.measurements - at_rate_.measurements) / dt;
  cmd_rate_ = (totals.commands - at_rate_.commands) / dt;
  rx_rate_ = (totals.frames - at_rate_.frames) / dt;
  at_rate_ = totals;
  rate_t0_ = now;
  return true;
}

void LinkMeters::command(float latency_us) {
  if (ring_.size() < kWindow)
    ring_.push_back(latency_us);
  else
    ring_[head_] = latency_us;
  head_ = (head_ + 1) % kWindow;
  const float bin = std::min(std::max(0.0f, latency_us), static_cast<float>(kBins - 1));
  ++hist_[static_cast<std::size_t>(bin)];
  ++count_;
  max_ = std::max(max_, latency_us);
}

void LinkMeters::clear_latency() {
  ring_.clear();
  head_ = 0;
  std::fill(hist_.begin(), hist_.end(), 0u);
  count_ = 0;
  max_ = 0;
}

double LinkMeters::quantile_us(double q) const {
  if (count_ == 0) return 0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < hist_.size(); ++i) {
    seen += hist_[i];
    if (seen >= std::max<std::uint64_t>(rank, 1)) return static_cast<double>(i + 1);
  }
  return static_cast<double>(hist_.size());
}

}  // namespace panservo::serial
