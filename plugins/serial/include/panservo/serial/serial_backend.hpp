// The robot back-end "serial": a real robot (or `panservo emulate`) over a serial line,
// selected as serial:PATH[@BAUD]. Runs in wall-clock time: measure() waits for the robot's
// next MEASUREMENT, advance() sends the controller's COMMAND for it at once.
//
// Threads: measure(), advance(), reset() and the RobotBackend queries belong to the thread that
// runs the Runner. stats(), request_estop(), push_params() may be called from any thread (a
// GUI); requests wake a waiting measure() and go out within a millisecond.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "panservo/core/backend.hpp"
#include "panservo/core/controller.hpp"
#include "panservo/core/runner.hpp"
#include "panservo/core/sensor.hpp"
#include "panservo/serial/messages.hpp"
#include "panservo/serial/transport.hpp"

namespace panservo::serial {

struct SerialLinkConfig {
  std::string path;
  long baud = 115200;
  double timeout = 0.1;           // no measurement this long: link lost [s]
  double heartbeat_period = 0.1;  // [s]
  double hello_period = 0.5;      // HELLO repeated this often until the robot answers [s]
  double reopen_period = 0.2;     // a vanished port is retried this often [s]
  double command_expiry = 0.2;    // COMMAND expiry field [s]: the robot watchdog of 200 ms
  double period = 0.005;          // nominal measurement period: the controller period [s]
};

// Parses "PATH[@BAUD]" into path and baud; throws std::invalid_argument with a message.
SerialLinkConfig parse_serial_spec(std::string_view arg);

// Which side computes the commands.
enum class ControlSide : std::uint8_t {
  host = 0,   // panservo's controller; the robot sends MEASUREMENT
  robot = 1,  // onboard mode: the robot's controller; it sends TELEMETRY, the host monitors
};
const char* to_string(ControlSide s);

// A snapshot of the link, for a link panel and the trace.
struct LinkStats {
  bool port_open = false;  // the device is open
  bool link_up = false;    // HELLO accepted and measurements arriving within the timeout
  ControlSide side = ControlSide::host;
  bool estop_requested = false;   // an operator e-stop is held (request_estop(true))
  bool robot_estopped = false;    // the robot says its e-stop is latched
  bool robot_watchdog = false;    // the robot says it brakes for want of commands
  int link_lost = 0;              // times the link was lost
  double meas_rate_hz = 0;        // MEASUREMENTs (onboard: TELEMETRYs) per second, last second
  double cmd_rate_hz = 0;         // COMMANDs sent per second
  double rx_rate_hz = 0;          // intact frames received per second
  double rtt_ms = -1;             // HEARTBEAT round trip, last (-1: none yet)
  double cmd_latency_us = 0;      // measurement arrival -> its command written, last
  double cmd_latency_p99_us = 0;  // 99th percentile over the last 1000 commands
  // Over every command since reset(), from a histogram of 1 us bins (docs/performance.md):
  std::uint64_t cmd_timed = 0;        // commands timed
  double cmd_latency_p50_all_us = 0;  // median
  double cmd_latency_p99_all_us = 0;  // 99th percentile
  double cmd_latency_max_us = 0;      // largest
  // Measurements that arrived while an earlier one still waited for measure(): the earlier one
  // is superseded and gets no command (the host was late by a robot period or more).
  std::uint64_t meas_superseded = 0;
  double heartbeat_age_s = -1;    // since the last HEARTBEAT from the robot (-1: none)
  double measurement_age_s = -1;  // since the last measurement
  std::uint64_t frames_rx = 0, frames_tx = 0, bytes_rx = 0;
  std::uint64_t crc_errors = 0, oversize = 0, malformed = 0, dropped_seq = 0;
  std::uint64_t unknown = 0;  // intact frames of an unknown type or wrong length
  int params_sent = 0, params_acked = 0, params_rejected = 0;
  std::uint32_t robot_period_us = 0;  // from the robot's HELLO
  // Onboard mode: the robot's own last command and phi, eta.
  Command robot_cmd;
  double robot_phi = 0, robot_eta = 0;
  std::string event;  // the last thing that happened ("link lost", "reconnected", ...)
  std::string error;  // the last port error, if any
};

class SerialBackend final : public RobotBackend {
 public:
  // Opens the port when it can; when it cannot, keeps trying (the port may come later).
  SerialBackend(const SerialLinkConfig& config, const SensorModel& sensor);
  // Uses a given transport (tests); it is never reopened.
  SerialBackend(const SerialLinkConfig& config, const SensorModel& sensor,
                std::unique_ptr<Transport> transport);
  ~SerialBackend() override;

  const char* name() const override { return "serial"; }
  Measurement measure() override;
  void advance(double dt, const Command& u, CommandSource* stages) override;
  BodyState state() const override { return state_; }
  double time() const override { return now(); }
  // Restarts the wall clock and the statistics; the robot is not moved.
  void reset(const BodyState& start) override;

  int extra_count() const override;
  const char* extra_name(int i) const override;
  void extras(double* out) const override;

  // --- any thread ---
  LinkStats stats() const;
  // Engages (true) or releases (false) the operator e-stop. While engaged every command sent is
  // the safe one and the robot's e-stop is latched; releasing lets the robot move again.
  void request_estop(bool engage);
  // Sends PARAMS (gains and controller modes the robot holds; onboard mode uses them at once).
  // Returns false, sending nothing, when a gain is not finite and positive.
  bool push_params(const ControllerConfig& c);
  ControlSide side() const { return side_.load(); }
  // True when every PARAMS pushed so far was answered (ACK accepted or rejected).
  bool params_settled() const { return params_outstanding_.load() == 0; }

  // Brings the whole-run latency figures of stats() up to date now (they are otherwise
  // refreshed every 0.5 s); for the runner thread, e.g. at the end of a run.
  void settle_stats();
  // Sends one safe command (brake) now, e.g. before the program exits.
  void send_brake();
  // Every event line since the last call ("link lost after 100 ms without a measurement"...).
  std::vector<std::string> take_log();

 private:
  double now() const;
  bool ensure_open();
  void service(double t);
  void on_frame(const wire::Frame& f, double t);
  template <class M>
  void send(const M& m);
  void log(std::string line);
  void lose_link(double t, const char* why);
  void update_rates(double t);
  void update_latency_locked();  // mu_ held
  void publish(double t);
  void hello(double t);

  SerialLinkConfig cfg_;
  SensorModel sensor_;
  std::unique_ptr<Transport> port_;
  bool reopenable_ = true;
  int wake_[2] = {-1, -1};
  std::chrono::steady_clock::time_point t0_;

  wire::Encoder enc_;
  wire::Parser parser_;

  // Runner-thread state.
  bool hello_ok_ = false;  // the robot's HELLO was accepted
  bool link_up_ = false;
  bool fresh_ = false;  // a measurement arrived that measure() has not returned yet
  Measurement meas_;
  BodyState state_;
  std::uint16_t meas_seq_ = 0;
  double meas_arrival_ = 0;
  bool cmd_due_ = false;  // the last returned measurement still waits for its command
  double origin_ = 0;     // now() at the last reset(): time() = now() - origin_
  double last_meas_ = -1e9, last_hello_ = -1e9, last_hb_tx_ = -1e9, last_hb_rx_ = -1e9;
  double last_reopen_ = -1e9;
  double last_rx_any_ = -1e9;
  bool have_robot_hb_ = false;
  std::uint32_t robot_hb_us_ = 0;
  double robot_hb_at_ = 0;
  bool estop_sent_for_loss_ = false;
  bool estop_active_on_robot_ = false;  // we engaged the robot's e-stop and have not released
  double rate_t0_ = 0;
  std::uint64_t meas_count_ = 0, cmd_count_ = 0, rx_count_ = 0;
  std::uint64_t meas_at_rate_ = 0, cmd_at_rate_ = 0, rx_at_rate_ = 0;
  std::vector<float> latencies_;  // ring of the last 1000 command latencies [us]
  std::size_t lat_head_ = 0;
  std::vector<float> lat_scratch_;       // for the percentile of the ring, allocated once
  std::vector<std::uint32_t> lat_hist_;  // whole-run histogram, 1 us bins, last one open
  std::uint64_t lat_count_ = 0;
  float lat_max_ = 0;
  std::uint64_t meas_superseded_ = 0;

  std::atomic<ControlSide> side_{ControlSide::host};
  std::atomic<bool> estop_req_{false};
  bool estop_applied_ = false;  // runner thread's view of estop_req_

  mutable std::mutex mu_;
  LinkStats stats_;                            // guarded by mu_
  std::deque<wire::Params> params_queue_;      // guarded by mu_
  std::vector<std::string> log_;               // guarded by mu_
  std::deque<wire::Params> params_out_;        // runner thread: being sent
  std::vector<std::uint16_t> params_unacked_;  // runner thread
  std::atomic<int> params_outstanding_{0};
};

}  // namespace panservo::serial
