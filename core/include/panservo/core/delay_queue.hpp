// A camera's frames (docs/scenes.md, sensor.camera_hz): frame k is captured at k / rate_hz and
// reaches the controller `latency` later, held until the next one arrives (zero-order hold). One
// type for every camera: the Box2D plant's and the vision plugin's.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "panservo/core/types.hpp"

namespace panservo {

// The keys sensor.camera_hz and sensor.latency.
struct FrameTiming {
  double rate_hz = 30;  // [Hz]
  double latency = 0;   // from capture to the controller [s]

  // Frames in flight at once: latency * rate_hz, one more for the frame being captured.
  std::size_t capacity() const {
    return static_cast<std::size_t>(std::ceil(latency * rate_hz)) + 2;
  }
};

// A camera's frame as the controller sees it once delivered: its capture time and the
// features' y and ydot (eq. 15), or not valid. Box2D's and the vision plugin's frames are these.
struct SensorFrame {
  double t = 0;  // capture time [s]
  Vec3 y = Vec3::Zero(), ydot = Vec3::Zero();
  bool valid = false;

  // The measurement it gives with the heading read now; a frame that is not valid never hands
  // on non-finite numbers.
  Measurement measurement(double theta) const {
    Measurement m{t, y, ydot, theta, valid};
    if (!valid) {
      if (!m.y.allFinite()) m.y.setZero();
      if (!m.ydot.allFinite()) m.ydot.setZero();
    }
    return m;
  }
};

// Frames in flight from capture to delivery: a FIFO of fixed capacity that allocates once, at
// reset. A push into a full queue drops the oldest frame.
template <class T>
class DelayQueue {
 public:
  void reset(std::size_t capacity) {
    buf_.assign(capacity, T{});
    head_ = size_ = 0;
  }
  void clear() { head_ = size_ = 0; }
  void push(const T& v) {
    if (size_ == buf_.size()) pop();  // cannot happen with a capacity chosen for the latency
    buf_[(head_ + size_++) % buf_.size()] = v;
  }
  bool empty() const { return size_ == 0; }
  const T& front() const { return buf_[head_]; }
  void pop() {
    head_ = (head_ + 1) % buf_.size();
    --size_;
  }

 private:
  std::vector<T> buf_;
  std::size_t head_ = 0, size_ = 0;
};

// The frame clock and delay line of a camera. F has `double t`, its capture time. Times are
// sums of steps, so "at or before" allows kTimeTol.
template <class F>
class DelayedFrames {
 public:
  static constexpr double kTimeTol = 1e-9;  // [s]

  explicit DelayedFrames(const FrameTiming& timing = {}) : timing_(timing) {
    queue_.reset(timing.capacity());
  }
  const FrameTiming& timing() const { return timing_; }

  // No frame captured or in flight; frame `first` is the next due (1: frame 0 was taken
  // outside the clock, e.g. by a camera that was looking before t = 0).
  void reset(std::int64_t first = 0) {
    queue_.clear();
    captured_ = first;
  }
  // Frames captured so far (the next one's index).
  std::int64_t captured() const { return captured_; }

  // Captures (capture() returns the frame at `now`) every frame due by `now`.
  template <class Capture>
  void capture_due(double now, Capture&& capture) {
    while (static_cast<double>(captured_) / timing_.rate_hz <= now + kTimeTol) {
      queue_.push(capture());
      ++captured_;
    }
  }
  // Hands every frame whose delivery time has come by `now` to deliver(frame), oldest first.
  template <class Deliver>
  void deliver_due(double now, Deliver&& deliver) {
    while (!queue_.empty() && queue_.front().t + timing_.latency <= now + kTimeTol) {
      deliver(queue_.front());
      queue_.pop();
    }
  }

 private:
  FrameTiming timing_;
  DelayQueue<F> queue_;
  std::int64_t captured_ = 0;
};

}  // namespace panservo
