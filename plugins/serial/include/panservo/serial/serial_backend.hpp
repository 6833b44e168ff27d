// The robot back-end "serial": a real robot (or `panservo emulate`) over a serial line,
// selected as serial:PATH[@BAUD]. Runs in wall-clock time: measure() waits for the robot's
// next MEASUREMENT, advance() sends the controller's COMMAND for it at once.
//
// The protocol is HostLink's (host_link.hpp); this is its I/O shell: the port, the clock,
// waiting and waking, and the requests of other threads.
//
// Threads: measure(), advance(), reset() and the RobotBackend queries belong to the thread that
// runs the Runner. stats(), request_estop(), push_params() may be called from any thread (a
// GUI); requests wake a waiting measure() and go out within a millisecond.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "panservo/core/backend.hpp"
#include "panservo/core/capabilities.hpp"
#include "panservo/core/controller.hpp"
#include "panservo/core/runner.hpp"
#include "panservo/core/sensor.hpp"
#include "panservo/serial/host_link.hpp"
#include "panservo/serial/link_meters.hpp"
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

class SerialBackend final : public RobotBackend, public LiveLink {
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
  BodyState state() const override { return link_.state(); }
  double time() const override { return now(); }
  // Restarts the wall clock and the statistics; the robot is not moved.
  void reset(const BodyState& start) override;

  int extra_count() const override;
  const char* extra_name(int i) const override;
  void extras(double* out) const override;

  Capabilities capabilities() override { return {.live_link = this}; }

  // --- LiveLink (capabilities.hpp): any thread, except settle_stats and send_brake ---
  LinkStats stats() const override;
  void request_estop(bool engage) override;
  bool push_params(const ControllerConfig& c) override;
  ControlSide side() const { return side_.load(); }
  bool params_settled() const override { return params_outstanding_.load() == 0; }
  void settle_stats() override;
  void send_brake() override;
  std::vector<std::string> take_log() override;

 private:
  // HostLink's frames to the port.
  struct Out final : FrameSink {
    explicit Out(SerialBackend& b) : b_(b) {}
    bool ready() const override { return b_.port_->is_open(); }
    void write(const std::uint8_t* data, std::size_t n) override;
    SerialBackend& b_;
  };

  double now() const;
  bool ensure_open();
  void service(double t);
  void receive(const std::uint8_t* data, long n, double t);
  // Reads what the port has, waiting at most `ms`, into the link; false when nothing came. A
  // failed port is said and the link lost.
  bool read_into_link(std::uint8_t* buf, std::size_t size, int ms);
  // HostLink's counters and events into stats_ and the log; after every call into link_.
  void sync();
  void log(std::string line);
  void update_latency_locked();  // mu_ held
  void publish(double t);
  void wake();
  void wait_closed(int ms);

  SerialLinkConfig cfg_;
  std::unique_ptr<Transport> port_;
  bool reopenable_ = true;
  std::chrono::steady_clock::time_point t0_;

  // Runner-thread state.
  Out out_{*this};
  wire::Parser parser_;
  HostLink link_;
  LinkMeters meters_;
  double last_reopen_ = -1e9;
  std::uint64_t implausible_said_ = 0;  // HostLinkStats::meas_implausible last logged
  double implausible_said_at_ = -1e9;

  std::atomic<ControlSide> side_{ControlSide::host};  // link_.side(), for any thread
  std::atomic<bool> estop_req_{false};
  // Wakes a measure() that waits while the port is closed (an open one is woken by its
  // transport).
  std::atomic<bool> woken_{false};
  std::mutex wake_mu_;
  std::condition_variable wake_cv_;

  mutable std::mutex mu_;
  LinkStats stats_;                        // guarded by mu_
  std::deque<wire::Params> params_queue_;  // guarded by mu_
  std::vector<std::string> log_;           // guarded by mu_
  std::deque<wire::Params> params_out_;    // runner thread: being handed to link_
  std::atomic<int> params_outstanding_{0};
};

}  // namespace panservo::serial
