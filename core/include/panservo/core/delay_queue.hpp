// Frames in flight from capture to delivery (a sensor's latency): a FIFO of fixed capacity that
// allocates once, at reset. A push into a full queue drops the oldest frame.
#pragma once

#include <cstddef>
#include <vector>

namespace panservo {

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

}  // namespace panservo
