// The base of a back-end decorator (a camera in front of a plant's sensor, plugins/vision):
// every virtual of RobotBackend forwards to the wrapped back-end, so a decorator overrides
// only what it changes. Backend.ForwardingBase* fail when a virtual is not forwarded.
#pragma once

#include <memory>
#include <utility>

#include "panservo/core/backend.hpp"

namespace panservo {

class ForwardingBackend : public RobotBackend {
 public:
  explicit ForwardingBackend(std::unique_ptr<RobotBackend> inner) : inner_(std::move(inner)) {}

  const char* name() const override { return inner_->name(); }
  Measurement measure() override { return inner_->measure(); }
  void advance(double dt, const Command& u, CommandSource* stages) override {
    inner_->advance(dt, u, stages);
  }
  BodyState state() const override { return inner_->state(); }
  double time() const override { return inner_->time(); }
  void reset(const BodyState& start) override { inner_->reset(start); }
  void finish() override { inner_->finish(); }

  int extra_count() const override { return inner_->extra_count(); }
  const char* extra_name(int i) const override { return inner_->extra_name(i); }
  void extras(double* out) const override { inner_->extras(out); }

  int movable_count() const override { return inner_->movable_count(); }
  Vec3 movable_pose(int i) const override { return inner_->movable_pose(i); }
  Vec3 movable_start(int i) const override { return inner_->movable_start(i); }
  bool seeded() const override { return inner_->seeded(); }

  bool drag_to(const Vec2* target) override { return inner_->drag_to(target); }
  const char* saturated() const override { return inner_->saturated(); }
  std::span<const char* const> saturation_kinds() const override {
    return inner_->saturation_kinds();
  }
  CommandLimits command_limits() const override { return inner_->command_limits(); }

  std::optional<double> param(std::string_view key) const override { return inner_->param(key); }
  bool set_param(std::string_view key, double value) override {
    return inner_->set_param(key, value);
  }

  Capabilities capabilities() override { return inner_->capabilities(); }

 protected:
  RobotBackend& inner() { return *inner_; }
  const RobotBackend& inner() const { return *inner_; }

 private:
  std::unique_ptr<RobotBackend> inner_;
};

}  // namespace panservo
