#include "panservo/core/runner.hpp"

#include <algorithm>

namespace panservo {

void Trace::on_sample(const Sample& s) {
  if (buf_.empty()) return;
  if (size_ < buf_.size()) {
    buf_[(head_ + size_++) % buf_.size()] = s;
  } else {
    buf_[head_] = s;
    head_ = (head_ + 1) % buf_.size();
  }
}

Runner::Runner(RobotBackend& backend, Controller& controller, double dt, int sample_stride)
    : backend_(backend),
      controller_(controller),
      dt_(dt),
      stride_(std::max(1, sample_stride)),
      extra_buf_(static_cast<std::size_t>(std::max(kMaxExtra, backend.extra_count()))) {}

void Runner::add_sink(SampleSink* s) {
  if (n_sinks_ < static_cast<int>(sinks_.size())) sinks_[n_sinks_++] = s;
}

void Runner::remove_sink(SampleSink* s) {
  const auto end = sinks_.begin() + n_sinks_;
  const auto it = std::find(sinks_.begin(), end, s);
  if (it == end) return;
  std::copy(it + 1, end, it);
  sinks_[--n_sinks_] = nullptr;
}

void Runner::evaluate_now() {
  const Measurement m = backend_.measure();
  last_.t = backend_.time();
  last_.x = backend_.state();
  last_.y = m.y;
  last_.valid = m.valid;
  last_.out = controller_.evaluate(m);
  // Through a buffer as wide as the back-end's columns: never past the sample's array.
  backend_.extras(extra_buf_.data());
  std::copy_n(extra_buf_.begin(), kMaxExtra, last_.extra.begin());

  const bool ok = last_.out.status == Status::ok;
  if (ok) {
    stats_.max_phi = std::max(stats_.max_phi, last_.out.phi);
    if (have_prev_)
      stats_.max_eta_increase = std::max(stats_.max_eta_increase, last_.out.eta - eta_prev_);
    eta_prev_ = last_.out.eta;
  } else {
    ++stats_.invalid_ticks;
  }
  if (prev_valid_ && !ok) ++stats_.landmark_lost;
  have_prev_ = ok;
  prev_valid_ = ok;
}

void Runner::emit() {
  if (stats_.ticks % stride_ != 0) return;
  for (int i = 0; i < n_sinks_; ++i) sinks_[i]->on_sample(last_);
}

void Runner::step() {
  evaluate_now();
  controller_.commit(last_.out);
  emit();
  backend_.advance(dt_, last_.out.cmd, this);
  ++stats_.ticks;
}

void Runner::finish() {
  evaluate_now();
  emit();
}

void Runner::reset(const BodyState& start) {
  backend_.reset(start);
  controller_.reset();
  evaluate_now();  // last() shows the new start at once (a paused view draws it)
  stats_ = {};
  have_prev_ = false;
  prev_valid_ = true;
}

}  // namespace panservo
