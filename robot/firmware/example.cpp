// The smallest firmware around panservo_robot, the starting point of a port (docs/robot.md,
// "Porting checklist"), and the size report's measure of what the library costs in flash and
// RAM: a UART, a microsecond timer and the motor and sensor drivers go where the stubs are.
#include <cstdint>

#include "panservo/robot/robot.hpp"

namespace {

using namespace panservo;

volatile std::uint32_t g_ticks_us = 0;  // a hardware timer's count on a real board

class Uart final : public robot::Transport {
 public:
  long read(std::uint8_t*, std::size_t) noexcept override { return 0; }            // the RX FIFO
  bool write(const std::uint8_t*, std::size_t) noexcept override { return true; }  // TX FIFO
};

class Timer final : public robot::Clock {
 public:
  double now() noexcept override { return g_ticks_us * 1e-6; }
};

class Drivers final : public robot::Hardware {
 public:
  bool read(robot::Sensors& s) noexcept override {
    s.landmark = s.heading = false;  // the camera pipeline, gyro and encoders
    return true;
  }
  void apply(const Command& c) noexcept override { last = c; }  // the motor drivers
  void estop(bool on) noexcept override { estop_pin = on; }     // the e-stop relay
  Command last;
  bool estop_pin = false;
};

Uart g_uart;
Timer g_timer;
Drivers g_drivers;

}  // namespace

extern "C" int firmware_main() {
  robot::RobotConfig c = robot::RobotConfig::defaults();
  robot::Robot r(c, g_uart, g_timer, g_drivers);
  // The control loop: one step() per period (here 200 ticks of 5 ms, then stop).
  for (int i = 0; i < 200; ++i) {
    g_ticks_us = g_ticks_us + 5000;
    r.step();
  }
  return r.error() || !g_drivers.last.brake ? 1 : 0;  // no host, no sensors: braking
}
