// What a back-end offers beyond stepping, reached from RobotBackend (timeline(), live_link(),
// camera()),
// so that front ends never cast to a back-end's class. Each GUI panel is registered per
// capability (app/gui/panels/).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "panservo/core/camera_frame.hpp"
#include "panservo/core/controller.hpp"
#include "panservo/core/runner.hpp"

namespace panservo {

// A recorded run that can be scrubbed (the replay back-end).
class Timeline {
 public:
  virtual double start_time() const = 0;
  virtual double end_time() const = 0;
  virtual bool at_end() const = 0;
  virtual void seek(double t) = 0;
  virtual std::size_t rows() const = 0;
  // The last row at or before t.
  virtual std::size_t index_at(double t) const = 0;
  // Row i as a trace sample, with the recorded commands, phi and eta as the controller output.
  virtual Sample recorded(std::size_t i) const = 0;
  // Where the recording came from (a file name).
  virtual const std::string& source() const = 0;

 protected:
  ~Timeline() = default;
};

// Which side computes the commands.
enum class ControlSide : std::uint8_t {
  host = 0,   // panservo's controller; the robot sends measurements
  robot = 1,  // onboard mode: the robot's controller; the host monitors
};
inline const char* to_string(ControlSide s) {
  return s == ControlSide::robot ? "robot" : "host";
}

// A snapshot of a live link, for a link panel and the trace.
// What the protocol itself counts and hears from the robot (the serial link's state machine
// keeps these; the back-end adds the port, rates and latency of LinkStats).
struct LinkReport {
  bool robot_estopped = false;  // the robot says its e-stop is latched
  bool robot_watchdog = false;  // the robot says it brakes for want of commands
  int link_lost = 0;            // times the link was lost
  // Link faults (docs/link.md, "Link faults"): the host sends commands but the robot applies
  // none (its heartbeats say it brakes for want of a valid command, e.g. every command arrives
  // stale, older than its watchdog).
  int link_faults = 0;              // times a fault began
  bool commands_unapplied = false;  // a fault now
  double rtt_ms = -1;               // HEARTBEAT round trip, last (-1: none yet)
  std::uint64_t unknown = 0;        // intact frames of an unknown type or wrong length
  int params_sent = 0, params_acked = 0, params_rejected = 0;
  std::uint32_t robot_period_us = 0;  // from the robot's HELLO
  // Onboard mode: the robot's own last command and phi, eta.
  Command robot_cmd;
  double robot_phi = 0, robot_eta = 0;
};

struct LinkStats : LinkReport {
  bool port_open = false;  // the device is open
  bool link_up = false;    // HELLO accepted and measurements arriving within the timeout
  ControlSide side = ControlSide::host;
  bool estop_requested = false;   // an operator e-stop is held (request_estop(true))
  double meas_rate_hz = 0;        // MEASUREMENTs (onboard: TELEMETRYs) per second, last second
  double cmd_rate_hz = 0;         // COMMANDs sent per second
  double rx_rate_hz = 0;          // intact frames received per second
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
  std::uint64_t reordered = 0, duplicates = 0;  // frames late or twice: not dropped
  std::string event;  // the last thing that happened ("link lost", "reconnected", ...)
  std::string error;  // the last port error, if any
};

// A real robot behind a live link (the serial back-end): statistics, e-stop, parameters, log.
// stats, request_estop, push_params, params_settled and take_log may be called from any thread;
// settle_stats and send_brake from the thread that runs the back-end.
class LiveLink {
 public:
  virtual LinkStats stats() const = 0;
  // Engages (true) or releases (false) the operator e-stop. While engaged every command sent is
  // the safe one and the robot's e-stop is latched; releasing lets the robot move again.
  virtual void request_estop(bool engage) = 0;
  // Sends the controller's PARAMS entries (gains and modes; onboard mode uses them at once).
  // Returns false, sending nothing, when one is outside the parameter table's range.
  virtual bool push_params(const ControllerConfig& c) = 0;
  // True when every PARAMS pushed so far was answered (accepted or rejected).
  virtual bool params_settled() const = 0;
  // Every event line since the last call ("link lost after 100 ms without a measurement"...).
  virtual std::vector<std::string> take_log() = 0;
  // Brings the whole-run figures of stats() up to date now.
  virtual void settle_stats() = 0;
  // Sends one safe command (brake) now, e.g. before the program exits.
  virtual void send_brake() = 0;

 protected:
  ~LiveLink() = default;
};

// A camera in the loop (the vision plugin, docs/vision.md): its latest captured frame with the
// detections, for the camera views. latest_frame may be called from any thread.
class Camera {
 public:
  // Copies the newest captured frame (its image too) into `out`; false, leaving `out` as it
  // was, when no frame was captured yet.
  virtual bool latest_frame(CameraFrame& out) const = 0;

 protected:
  ~Camera() = default;
};

}  // namespace panservo
