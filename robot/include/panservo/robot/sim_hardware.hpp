// Simulated hardware for panservo_robot: the core's ideal plant (eqs. 1-4, RK4) in the robot's
// own clock, behind the Hardware interface, so that a robot program runs and is tested with no
// robot (panservo-robotd --hardware sim, the firmware test).
#pragma once

#include "panservo/core/plant.hpp"
#include "panservo/robot/robot.hpp"

namespace panservo::robot {

class SimHardware final : public Hardware {
 public:
  // The plant starts at `start` when the clock reads its first value; it is integrated in
  // steps of dt up to the clock's time at every read() and apply().
  SimHardware(Clock& clock, const SensorModel& sensor, const BodyState& start,
              double dt = 0.002) noexcept;

  bool read(Sensors& s) noexcept override;
  void apply(const Command& c) noexcept override;
  void estop(bool engaged) noexcept override { estop_ = engaged; }

  // Integrates up to the clock's time with the command in force.
  void advance() noexcept;
  BodyState state() const noexcept { return plant_.state(); }
  double time() const noexcept { return t0_ + plant_.time(); }
  const Command& command() const noexcept { return cmd_; }
  bool estop_output() const noexcept { return estop_; }

 private:
  Clock& clock_;
  IdealPlant plant_;
  double dt_;
  double t0_ = 0;
  bool started_ = false;
  Command cmd_ = Controller::safe_command();
  bool estop_ = false;
};

}  // namespace panservo::robot
