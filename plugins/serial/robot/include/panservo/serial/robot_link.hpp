// The robot's side of the serial link (docs/protocol.md): what a robot's program runs between
// its sensors, its motors and the serial line. Links only panservo_core and the codec; no
// threads, no I/O, no allocation after construction. The program calls:
//
//   receive(bytes, now)      with whatever the UART delivered,
//   control(m, thetadot, x, now) once per control tick with the sensors: sends MEASUREMENT (or,
//                            onboard, runs the controller and sends TELEMETRY),
//   command(now)             before driving the motors: the command to apply right now,
//   poll(now)                often: HELLO and HEARTBEAT when due.
//
// Safety it enforces: a command is applied for at most min(its expiry, the watchdog) after it
// arrived; with no valid command for the watchdog period the robot brakes to a stop (the
// safe command); an ESTOP latches braking until released.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "panservo/core/controller.hpp"
#include "panservo/serial/messages.hpp"

namespace panservo::serial {

// Where the robot link writes its frames: a UART driver on firmware, a Transport here.
class ByteSink {
 public:
  virtual void write(const std::uint8_t* data, std::size_t n) = 0;

 protected:
  ~ByteSink() = default;
};

struct RobotLinkConfig {
  double watchdog = 0.2;          // no valid command this long: brake [s]
  double heartbeat_period = 0.1;  // [s]
  double hello_period = 0.5;      // HELLO repeated this often while no host session [s]
  double session_timeout = 1.0;   // no frame from the host this long: the session ends [s]
  double period = 0.005;          // control period announced in HELLO [s]
  int telemetry_every = 4;        // onboard: one TELEMETRY every this many control ticks
  bool onboard = false;           // run the controller here; the host only monitors
};

struct RobotLinkStats {
  std::uint64_t commands = 0;        // COMMANDs accepted
  std::uint64_t stale_commands = 0;  // answering no recent MEASUREMENT, or before HELLO
  std::uint64_t measurements = 0;    // MEASUREMENTs sent
  std::uint64_t telemetry = 0;       // TELEMETRYs sent
  std::uint64_t params_accepted = 0, params_rejected = 0;
  std::uint64_t estops = 0;          // ESTOP engage received
  std::uint64_t watchdog_trips = 0;  // times the robot started braking for want of commands
  std::uint64_t unknown = 0;         // intact frames of an unknown type or wrong length
  double command_latency = 0;        // last MEASUREMENT -> its COMMAND, robot clock [s]
  wire::ParserStats parser;
};

// The closing line of a robot program's run (panservo emulate, panservo-robotd), into `out`
// (snprintf's result): "<who>: done at t=... | commands ... | final p=(...) alpha ... u1 ...".
// `steps` >= 0 adds the count of control steps; `refusals` the PARAMS refused and the unknown
// frames.
struct DoneLine {
  const char* who;
  double t;
  long long steps = -1;
  bool refusals = false;
};
int format_done_line(char* out, std::size_t size, const DoneLine& d, const RobotLinkStats& st,
                     const BodyState& x);

// What happened on the last receive()/command() call, for a program that logs.
enum class RobotEvent : std::uint8_t {
  session_opened = 1,
  session_closed = 2,
  watchdog = 4,
  estop_engaged = 8,
  estop_released = 16,
  params = 32,
  schema_mismatch = 64,
};

// The events a robot program logs, in the order it prints them.
inline constexpr RobotEvent kLoggedEvents[] = {
    RobotEvent::session_opened, RobotEvent::session_closed, RobotEvent::watchdog,
    RobotEvent::estop_engaged,  RobotEvent::estop_released, RobotEvent::schema_mismatch,
    RobotEvent::params};

// What an event's line says besides its kind.
struct EventLine {
  const char* who;  // "robotd", "emulate"
  double t;
  double watchdog_s;        // the watchdog's time-out
  wire::EstopReason estop;  // the last ESTOP's reason
  const char* params = "";  // the accepted values, "k0=3 k1=4 ..."
};
// The line panservo emulate and panservo-robotd print for event e, with its newline (kept when
// the line is cut to `size`), into `out` (snprintf's result): "<who>: t=... host session opened",
// "... ESTOP engaged (host exit)", "... PARAMS accepted: k0=...".
int format_event_line(char* out, std::size_t size, RobotEvent e, const EventLine& l);

class RobotLink {
 public:
  // `controller` runs the control law in onboard mode (required then; may be null otherwise).
  RobotLink(const RobotLinkConfig& config, ByteSink& out, Controller* controller);

  void receive(const std::uint8_t* data, std::size_t n, double now);
  // One control tick. Returns the command to apply until the next one.
  Command control(const Measurement& m, double thetadot, const BodyState& estimate, double now);
  // The command to apply now.
  Command command(double now);
  void poll(double now);

  bool host_session() const { return session_; }
  bool estopped() const { return estop_; }
  bool braking_for_watchdog() const { return watchdog_; }
  bool onboard() const { return config_.onboard; }
  // When the last valid COMMAND arrived (robot clock), or a negative value before any.
  double last_command_at() const { return cmd_at_; }
  const ControllerConfig& params() const { return params_; }
  const RobotLinkStats& stats() const;
  // Events since the last call (RobotEvent bits), then cleared.
  unsigned take_events() {
    const unsigned e = events_;
    events_ = 0;
    return e;
  }
  wire::EstopReason last_estop_reason() const { return estop_reason_; }
  // The last onboard evaluation (onboard mode).
  const ControllerOutput& onboard_output() const { return onboard_out_; }

 private:
  template <class M>
  void send(const M& m);
  void handle(const wire::Frame& f, double now);
  void send_hello(double now, bool reply);

  RobotLinkConfig config_;
  ByteSink& out_;
  Controller* controller_;
  ControllerConfig params_;
  wire::Encoder enc_;
  wire::Parser parser_;
  mutable RobotLinkStats stats_;

  bool session_ = false;
  double last_rx_ = -1e9, last_hello_ = -1e9, last_heartbeat_ = -1e9;
  bool estop_ = false;
  wire::EstopReason estop_reason_ = wire::EstopReason::operator_request;
  bool watchdog_ = false;
  bool have_cmd_ = false;
  Command cmd_;
  double cmd_until_ = -1e9;
  double cmd_at_ = -1;
  unsigned events_ = 0;
  // Host heartbeat to echo.
  bool have_host_hb_ = false;
  std::uint32_t host_hb_us_ = 0;
  double host_hb_at_ = 0;
  // Recent MEASUREMENTs: sequence number and when sent, to accept only fresh COMMANDs.
  static constexpr int kRecent = 32;
  std::array<std::uint16_t, kRecent> sent_seq_{};
  std::array<double, kRecent> sent_at_{};
  int sent_n_ = 0, sent_head_ = 0;
  // Onboard.
  int tick_ = 0;
  Command onboard_cmd_ = Controller::safe_command();
  ControllerOutput onboard_out_;
};

}  // namespace panservo::serial
