// panservo_robot: the robot's side of panservo as one library (docs/robot.md): the core's
// controller, the wire codec and the robot link behind three small interfaces the robot's
// program implements (a byte transport, a clock, the hardware), driven by one step() per
// control tick.
//
// Host mode: step() sends the measurement, the host's controller answers with a COMMAND, the
// robot applies it for at most min(its expiry, the watchdog). Onboard mode: step() runs the
// controller here and sends TELEMETRY; the host monitors and may change gains by PARAMS.
//
// Firmware rules it keeps: no heap allocation after construction, no exception out of any
// call (every member is noexcept), no threads, no I/O except through the interfaces.
#pragma once

#include <cstddef>
#include <cstdint>

#include "panservo/core/controller.hpp"
#include "panservo/serial/robot_link.hpp"

namespace panservo::robot {

// The serial line: a UART driver on firmware, a termios port on Linux.
class Transport {
 public:
  // Copies up to n bytes that have arrived into buf without waiting: their count, 0 when none,
  // or a negative value when the line failed (the robot then hears nothing until it works).
  virtual long read(std::uint8_t* buf, std::size_t n) noexcept = 0;
  // Queues n bytes for sending; false when not all of them could be (counted in stats()).
  virtual bool write(const std::uint8_t* data, std::size_t n) noexcept = 0;

 protected:
  ~Transport() = default;
};

// The robot's own monotonic clock in seconds (any origin).
class Clock {
 public:
  virtual double now() noexcept = 0;

 protected:
  ~Clock() = default;
};

// What the robot's sensors give at one control tick (docs/model.md's symbols).
struct Sensors {
  double y[3] = {0, 0, 0};     // camera pipeline: image coordinates of the three features
  double ydot[3] = {0, 0, 0};  // and their rates [1/s]
  bool landmark = false;       // y and ydot usable (all three features seen)
  double theta = 0;            // gyro: heading [rad], unwrapped
  double thetadot = 0;         // and its rate [rad/s]
  bool heading = false;        // theta usable
  double u1 = 0;               // encoders: forward speed [m/s]
  double alphadot = 0;         // and camera pan rate [rad/s]
};

// The robot's actuators and sensors.
class Hardware {
 public:
  // The latest measurement; false when none could be read (the controller then brakes).
  virtual bool read(Sensors& s) noexcept = 0;
  // Drive the motors with c until the next call: u1dot = v1, alphaddot = v3, thetadot = u2, or,
  // when c.brake, bring u1 and alphadot to zero with the robot's own velocity loop. Never
  // called with a non-finite value.
  virtual void apply(const Command& c) noexcept = 0;
  // The e-stop output: true while an ESTOP from the host holds (apply() then brakes too).
  virtual void estop(bool engaged) noexcept = 0;

 protected:
  ~Hardware() = default;
};

// What the robot runs with. defaults() is the shipped default scene (assets/scenes/default.toml):
// the host's PARAMS then change the gains and modes at run time.
struct RobotConfig {
  serial::RobotLinkConfig link;  // watchdog, periods, onboard
  SensorModel sensor;
  NfParams nf;
  ControllerConfig controller;
  // sup over V of |Pf|^2 for sensor and nf (Proposition 1). Computed by the host
  // (estimate_upsilon2, which allocates: not for firmware); defaults() carries the default
  // scene's value.
  double upsilon2 = 0;

  static RobotConfig defaults() noexcept;
};

// Why a configuration cannot run, or null when it can.
const char* config_error(const RobotConfig& c) noexcept;

struct RobotStats {
  std::uint64_t steps = 0;          // step() calls
  std::uint64_t read_failures = 0;  // Hardware::read() returned false
  std::uint64_t write_failures = 0;
  std::uint64_t transport_failures = 0;  // Transport::read() < 0
};

class Robot {
 public:
  // Keeps references to the three interfaces. An invalid config (config_error) makes a robot
  // that only ever applies the safe command; error() says why.
  Robot(const RobotConfig& config, Transport& transport, Clock& clock, Hardware& hw) noexcept;
  Robot(const Robot&) = delete;
  Robot& operator=(const Robot&) = delete;

  // One control tick: the bytes that arrived, the sensors, the command (the host's or, onboard,
  // this controller's) applied, HELLO and HEARTBEAT when due. Returns the command applied.
  Command step() noexcept;
  // Between ticks, as often as the loop likes: the bytes that arrived and the command to apply
  // now (a new COMMAND, the watchdog's brake), applied. Returns it.
  Command service() noexcept;

  const char* error() const noexcept { return error_; }
  bool onboard() const noexcept { return link_.onboard(); }
  bool host_session() const noexcept { return link_.host_session(); }
  bool estopped() const noexcept { return link_.estopped(); }
  bool braking_for_watchdog() const noexcept { return link_.braking_for_watchdog(); }
  // The gains and modes in use (the last PARAMS accepted, or the configuration's).
  const ControllerConfig& params() const noexcept { return link_.params(); }
  const serial::RobotLinkStats& link_stats() const noexcept { return link_.stats(); }
  const RobotStats& stats() const noexcept { return stats_; }
  // serial::RobotEvent bits since the last call, then cleared.
  unsigned take_events() noexcept;
  wire::EstopReason last_estop_reason() const noexcept { return link_.last_estop_reason(); }
  // When the last valid COMMAND arrived (robot clock), or negative before any.
  double last_command_at() const noexcept { return link_.last_command_at(); }
  // The last tick's measurement, its evaluation (onboard) and the command applied.
  const Measurement& last_measurement() const noexcept { return meas_; }
  const ControllerOutput& last_output() const noexcept { return link_.onboard_output(); }
  const Command& last_command() const noexcept { return applied_; }

 private:
  class Sink final : public serial::ByteSink {
   public:
    Sink(Transport& t, RobotStats& s) : t_(t), s_(s) {}
    void write(const std::uint8_t* data, std::size_t n) override;

   private:
    Transport& t_;
    RobotStats& s_;
  };

  void receive(double now) noexcept;
  Command apply(const Command& c) noexcept;

  Transport& transport_;
  Clock& clock_;
  Hardware& hw_;
  const char* error_;
  RobotStats stats_;
  Sink sink_;
  Controller controller_;
  serial::RobotLink link_;
  Measurement meas_;
  BodyState estimate_;
  Command applied_ = Controller::safe_command();
  bool estop_out_ = false;
  unsigned events_ = 0;
};

}  // namespace panservo::robot
