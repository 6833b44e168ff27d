// The host's side of the serial link (docs/protocol.md), as the mirror of RobotLink: the
// protocol's state machine with no I/O, no threads and no clock. The caller gives it every
// intact frame the parser delivers and the current time, and it writes its frames to a
// FrameSink and reports what happened as HostEvents:
//
//   opened(now)         the port (re)opened: HELLO,
//   receive(frame, now) a frame from the robot,
//   poll(now)           often: the operator e-stop, queued PARAMS, HELLO until answered,
//                       HEARTBEAT, link loss after the timeout,
//   take(), command(u)  the newest measurement, then the COMMAND that answers it.
//
// Times are seconds of one host clock, any origin; measurements and events carry them since
// the last reset().
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "panservo/core/capabilities.hpp"
#include "panservo/core/controller.hpp"
#include "panservo/core/sensor.hpp"
#include "panservo/serial/link_meters.hpp"
#include "panservo/serial/messages.hpp"

namespace panservo::serial {

struct HostLinkConfig {
  double timeout = 0.1;  // no measurement this long: link lost [s]
  // This many robot heartbeats in a row saying "braking for want of commands" while the host
  // kept sending them make a link fault (docs/link.md, "Link faults").
  int fault_heartbeats = 3;
  double heartbeat_period = 0.1;  // [s]
  double hello_period = 0.5;      // HELLO repeated this often until the robot answers [s]
  double command_expiry = 0.2;    // COMMAND expiry field [s]
};

using panservo::ControlSide;

// Plausibility limits of what a robot reports (docs/link.md, "Plausibility"): far beyond any
// real robot, but finite, so that a corrupt or hostile frame with valid flags and a value like
// 3.4e38 never reaches the controller, a command, the trace or the wire. A MEASUREMENT or
// TELEMETRY with a flagged value not finite or beyond its limit is used as an invalid
// measurement (HostLinkStats::meas_implausible); a command beyond kMaxCommand is sent as the
// safe one.
namespace limits {
inline constexpr double kY = 100;           // |y_i|, image units (the visible set is |y| < 1)
inline constexpr double kYdot = 1e4;        // |ydot_i| [1/s]
inline constexpr double kTheta = 1e6;       // |theta| [rad] (unwrapped heading)
inline constexpr double kThetadot = 1e3;    // |thetadot| [rad/s]
inline constexpr double kPosition = 1e6;    // |p1|, |p2| [m] (TELEMETRY)
inline constexpr double kAlpha = 1e6;       // |alpha| [rad] (TELEMETRY, unwrapped)
inline constexpr double kSpeed = 1e3;       // |u1| [m/s] (TELEMETRY)
inline constexpr double kAlphadot = 1e4;    // |alphadot| [rad/s] (TELEMETRY)
inline constexpr double kMaxCommand = 1e6;  // |v1|, |v3|, |u2| of a command, sent or reported
inline constexpr double kPhi = 1e12;        // |phi|, |eta| (TELEMETRY)
}  // namespace limits

// True when every value the frame's flags vouch for is finite and within `limits`.
bool plausible(const wire::MeasurementMsg& m);
bool plausible(const wire::Telemetry& m);

// Where the host link writes its frames: a Transport in SerialBackend.
class FrameSink {
 public:
  // False while nothing can be written (the port is closed): a frame is then not even
  // numbered.
  virtual bool ready() const = 0;
  virtual void write(const std::uint8_t* data, std::size_t n) = 0;

 protected:
  ~FrameSink() = default;
};

enum class HostEventType : std::uint8_t {
  session,    // the robot's HELLO accepted: a new session, or another side in control (side)
  refused,    // a robot HELLO of another protocol or schema (version, schema)
  link_up,    // the first measurement of a session (side)
  link_lost,  // ESTOP engage sent (why)
  estop,      // the operator e-stop sent (on: engage)
  params,     // the robot answered a PARAMS (seq, on: accepted)
  fault,      // a link fault began (on, why) or ended (!on): commands not applied
};

struct HostEvent {
  HostEventType type = HostEventType::session;
  double t = 0;  // since reset()
  ControlSide side = ControlSide::host;
  bool on = false;
  std::uint16_t seq = 0;
  std::uint8_t version = 0;
  std::uint32_t schema = 0;
  std::string why;
};
// The event as a log line ("link up at t=1.234 s (host in control)").
std::string describe(const HostEvent& e);

// Counters since reset(); the running totals are in counts().
struct HostLinkStats : LinkReport {
  std::uint64_t meas_superseded = 0;   // arrived while an earlier one still waited for take()
  std::uint64_t meas_implausible = 0;  // refused as invalid: a value beyond `limits`
  std::uint64_t hellos_refused = 0;    // robot HELLOs of another protocol or schema
};

class HostLink {
 public:
  HostLink(const HostLinkConfig& config, const SensorModel& sensor, FrameSink& out);

  // The port (re)opened: a new session starts with HELLO.
  void opened(double now);
  // Declares the link lost, if it is up (e.g. the port failed): ESTOP engage, commands stop,
  // HELLO until the robot answers again.
  void lose(double now, std::string_view why);
  void receive(const wire::Frame& f, double now);
  void poll(double now);
  // True once after the robot's numbering restarted (HELLO accepted, link lost): the parser
  // is to forget its last sequence number.
  bool take_sequence_reset();

  // A measurement arrived that take() has not returned yet.
  bool fresh() const { return fresh_; }
  // The newest measurement; its COMMAND is due when the link is up and the host in control.
  Measurement take();
  // For a tick without a measurement (the link is down): invalid, no command due.
  Measurement invalid(double now);
  // Sends the COMMAND for the last take(), the safe one while the operator e-stop is wanted or
  // when u is not finite. False when none was due.
  bool command(const Command& u);
  // Sends one safe COMMAND now (host in control, link up).
  void brake();

  // The operator e-stop wanted: sent by the next poll(); commands are safe from now on.
  void set_estop(bool engage) { estop_wanted_ = engage; }
  // Sent by the next poll(); the robot's ACK is matched by its sequence number.
  void queue_params(const wire::Params& p) { params_queue_.push_back(p); }

  bool session() const { return hello_ok_; }  // the robot's HELLO was accepted
  bool link_up() const { return link_up_; }
  ControlSide side() const { return side_; }
  bool estop_sent() const { return estop_applied_; }  // the operator e-stop last sent
  double last_measurement() const { return last_meas_; }
  double measurement_arrival() const { return meas_arrival_; }
  double next_heartbeat() const { return last_hb_tx_ + config_.heartbeat_period; }
  double heartbeat_age(double now) const { return have_robot_hb_ ? now - last_hb_rx_ : -1; }
  double measurement_age(double now) const { return last_meas_ > -1e8 ? now - last_meas_ : -1; }
  std::size_t params_unanswered() const { return params_unacked_.size(); }
  const BodyState& state() const { return state_; }
  const HostLinkStats& stats() const { return stats_; }
  const LinkCounts& counts() const { return counts_; }

  // A new run at `now`: the link time restarts, the state is `start`, stats() are cleared; the
  // session goes on.
  void reset(double now, const BodyState& start);

  bool has_events() const { return !events_.empty(); }
  // Events since the last call, oldest first.
  std::vector<HostEvent> take_events();

 private:
  template <class M>
  void send(const M& m);
  void hello(double now);
  // A new event of `type` at `now`, for its fields to be filled.
  HostEvent& event(HostEventType type, double now);
  void on_measurement(const wire::Frame& f, double now);
  // A plausible measurement becomes meas_ (only the values its flags vouch for).
  void accept(const wire::MeasurementMsg& m, double now);
  // The frame's values are not used: the measurement is invalid, at the last heading.
  void refuse_implausible(double now);
  // Decodes a MEASUREMENT or TELEMETRY into m: nullopt when it does not decode (counted
  // unknown), false when a value is implausible (refused), true when m is to be used.
  template <class Msg>
  std::optional<bool> decode_checked(const wire::Frame& f, Msg& m, double now);

  HostLinkConfig config_;
  SensorModel sensor_;
  FrameSink& out_;
  wire::Encoder enc_;
  HostLinkStats stats_;
  LinkCounts counts_;
  std::vector<HostEvent> events_;

  bool hello_ok_ = false;
  // The last refused HELLO's protocol and schema: a robot repeating it is said once, counted.
  std::uint64_t refused_said_ = 0;  // (version << 32 | schema) + 1, 0: none yet
  bool link_up_ = false;
  bool seq_reset_ = false;
  ControlSide side_ = ControlSide::host;
  double origin_ = 0;
  bool fresh_ = false;
  bool cmd_due_ = false;  // the last measurement taken still waits for its command
  Measurement meas_;
  BodyState state_;
  std::uint16_t meas_seq_ = 0;
  double meas_arrival_ = 0;
  double last_meas_ = -1e9, last_hello_ = -1e9, last_hb_tx_ = -1e9, last_hb_rx_ = -1e9;
  // Robot heartbeat to echo.
  bool have_robot_hb_ = false;
  std::uint32_t robot_hb_us_ = 0;
  double robot_hb_at_ = 0;
  bool estop_wanted_ = false;
  bool estop_applied_ = false;
  bool estop_on_robot_ = false;  // we engaged the robot's e-stop and have not released it
  std::deque<wire::Params> params_queue_;
  std::vector<std::uint16_t> params_unacked_;
  // Commands sent (counts_.commands) when the last two robot heartbeats arrived, and the run
  // of heartbeats since that said the robot brakes while commands went out.
  std::uint64_t cmds_at_hb_ = 0, cmds_at_hb_before_ = 0;
  int unapplied_run_ = 0;
  void on_robot_state(bool braking, double now);
};

}  // namespace panservo::serial
