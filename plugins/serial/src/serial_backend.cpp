#include "panservo/serial/serial_backend.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "panservo/serial/convert.hpp"
#include "panservo/serial/params_wire.hpp"
#include "panservo/serial/posix_serial.hpp"

namespace panservo::serial {

namespace {

const char* const kExtraNames[] = {
    "link_up",          "robot_in_control", "estop",          "robot_watchdog", "meas_rate_hz",
    "cmd_rate_hz",      "rtt_ms",           "cmd_latency_us", "crc_errors",     "dropped_seq",
    "heartbeat_age_ms", "link_lost",        "params_acked",   "robot_v1",       "robot_u2",
    "robot_phi"};
constexpr int kExtras = sizeof(kExtraNames) / sizeof(kExtraNames[0]);
static_assert(kExtras <= kMaxExtra);

std::string fmt_ms(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f ms", s * 1e3);
  return b;
}

HostLinkConfig host_config(const SerialLinkConfig& c) {
  HostLinkConfig h;
  h.timeout = c.timeout;
  h.heartbeat_period = c.heartbeat_period;
  h.hello_period = c.hello_period;
  h.command_expiry = c.command_expiry;
  return h;
}

}  // namespace

SerialLinkConfig parse_serial_spec(std::string_view arg) {
  SerialLinkConfig c;
  if (arg.empty())
    throw std::invalid_argument(
        "the serial back-end needs a device: serial:PATH[@BAUD], e.g. serial:/dev/ttyUSB0@115200");
  const auto at = arg.rfind('@');
  c.path = std::string(arg.substr(0, at));
  if (at != std::string_view::npos) {
    const std::string_view b = arg.substr(at + 1);
    long baud = 0;
    const auto r = std::from_chars(b.data(), b.data() + b.size(), baud);
    if (r.ec != std::errc() || r.ptr != b.data() + b.size() || !baud_supported(baud))
      throw std::invalid_argument("serial:" + std::string(arg) + ": '" + std::string(b) +
                                  "' is not a supported baud rate (9600, 19200, 38400, 57600, "
                                  "115200, 230400, 460800, 921600, ... 4000000)");
    c.baud = baud;
  }
  if (c.path.empty())
    throw std::invalid_argument("serial:" + std::string(arg) + ": the device path is empty");
  return c;
}

SerialBackend::SerialBackend(const SerialLinkConfig& config, const SensorModel& sensor)
    : SerialBackend(config, sensor, std::make_unique<PosixSerial>(config.path, config.baud)) {
  reopenable_ = true;
  ensure_open();
}

SerialBackend::SerialBackend(const SerialLinkConfig& config, const SensorModel& sensor,
                             std::unique_ptr<Transport> transport)
    : cfg_(config), port_(std::move(transport)), link_(host_config(config), sensor, out_) {
  reopenable_ = false;
  t0_ = std::chrono::steady_clock::now();
  stats_.event = "starting";
}

SerialBackend::~SerialBackend() = default;

double SerialBackend::now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

void SerialBackend::log(std::string line) {
  std::lock_guard<std::mutex> lk(mu_);
  stats_.event = line;
  log_.push_back(std::move(line));
}

std::vector<std::string> SerialBackend::take_log() {
  std::lock_guard<std::mutex> lk(mu_);
  std::vector<std::string> out;
  out.swap(log_);
  return out;
}

void SerialBackend::Out::write(const std::uint8_t* data, std::size_t n) {
  if (b_.port_->write(data, n) < 0) {
    std::lock_guard<std::mutex> lk(b_.mu_);
    b_.stats_.error = b_.port_->describe() + ": write failed";
  }
  std::lock_guard<std::mutex> lk(b_.mu_);
  ++b_.stats_.frames_tx;
}

void SerialBackend::sync() {
  if (link_.take_sequence_reset()) parser_.reset_sequence();
  side_ = link_.side();
  {
    const HostLinkStats& h = link_.stats();
    std::lock_guard<std::mutex> lk(mu_);
    static_cast<LinkReport&>(stats_) = h;
  }
  if (!link_.has_events()) return;
  for (const HostEvent& e : link_.take_events()) {
    std::string line = describe(e);
    if (e.type == HostEventType::refused) {
      std::lock_guard<std::mutex> lk(mu_);
      stats_.error = line;
    }
    log(std::move(line));
    if (e.type == HostEventType::params) --params_outstanding_;
  }
}

bool SerialBackend::ensure_open() {
  if (port_->is_open()) return true;
  const double t = now();
  if (!reopenable_ || t - last_reopen_ < cfg_.reopen_period) return false;
  last_reopen_ = t;
  if (!port_->open()) {
    std::lock_guard<std::mutex> lk(mu_);
    if (stats_.error != port_->error()) {
      stats_.error = port_->error();
      log_.push_back("cannot open the port: " + port_->error() + " (retrying every " +
                     fmt_ms(cfg_.reopen_period) + ")");
    }
    return false;
  }
  parser_.reset();
  parser_.reset_sequence();
  {
    std::lock_guard<std::mutex> lk(mu_);
    stats_.port_open = true;
    stats_.error.clear();
  }
  log("port " + port_->describe() + " open");
  link_.opened(t);
  sync();
  return true;
}

void SerialBackend::service(double t) {
  woken_ = false;
  if (!port_->is_open()) {
    if (link_.link_up()) {
      link_.lose(t, "the port failed: " + port_->describe());
      sync();
    }
    return;
  }
  link_.set_estop(estop_req_.load());
  // PARAMS to send: swapped into a deque of the runner thread's, so that nothing is
  // allocated here when there are none (this runs for every measurement).
  if (params_outstanding_.load() > 0) {
    {
      std::lock_guard<std::mutex> lk(mu_);
      params_out_.swap(params_queue_);
    }
    for (const wire::Params& p : params_out_) link_.queue_params(p);
    params_out_.clear();
  }
  link_.poll(t);
  sync();
  if (meters_.update(t, link_.counts())) {
    std::lock_guard<std::mutex> lk(mu_);
    stats_.meas_rate_hz = meters_.meas_rate_hz();
    stats_.cmd_rate_hz = meters_.cmd_rate_hz();
    stats_.rx_rate_hz = meters_.rx_rate_hz();
    stats_.cmd_latency_p99_us = meters_.recent_p99_us();
    update_latency_locked();
  }
  // Refused measurements are counted, and said at most once a meter window (0.5 s).
  if (const std::uint64_t n = link_.stats().meas_implausible;
      n > implausible_said_ && t - implausible_said_at_ >= 0.5) {
    implausible_said_ = n;
    implausible_said_at_ = t;
    log(std::to_string(n) +
        " measurement(s) refused as invalid so far: a value not finite or beyond the "
        "plausibility limits (docs/link.md)");
  }
}

void SerialBackend::update_latency_locked() {
  stats_.cmd_timed = meters_.timed();
  stats_.cmd_latency_p50_all_us = meters_.quantile_us(0.50);
  stats_.cmd_latency_p99_all_us = meters_.quantile_us(0.99);
  stats_.cmd_latency_max_us = meters_.max_us();
  stats_.meas_superseded = link_.stats().meas_superseded;
}

void SerialBackend::settle_stats() {
  std::lock_guard<std::mutex> lk(mu_);
  update_latency_locked();
}

void SerialBackend::publish(double t) {
  const wire::ParserStats& ps = parser_.stats();
  std::lock_guard<std::mutex> lk(mu_);
  stats_.port_open = port_->is_open();
  stats_.link_up = link_.link_up();
  stats_.side = link_.side();
  stats_.estop_requested = estop_req_.load();
  stats_.heartbeat_age_s = link_.heartbeat_age(t);
  stats_.measurement_age_s = link_.measurement_age(t);
  stats_.frames_rx = ps.frames;
  stats_.bytes_rx = ps.bytes;
  stats_.crc_errors = ps.crc_errors;
  stats_.oversize = ps.oversize;
  stats_.malformed = ps.malformed;
  stats_.dropped_seq = ps.dropped_seq;
  stats_.reordered = ps.reordered;
  stats_.duplicates = ps.duplicates;
}

void SerialBackend::receive(const std::uint8_t* data, long n, double t) {
  link_.set_estop(estop_req_.load());  // a link coming up releases only an unwanted e-stop
  for (long i = 0; i < n; ++i) {
    if (!parser_.push(data[i])) continue;
    link_.receive(parser_.frame(), t);
    if (link_.take_sequence_reset()) parser_.reset_sequence();  // before the next frame
  }
  sync();
}

void SerialBackend::wait_closed(int ms) {
  std::unique_lock<std::mutex> lk(wake_mu_);
  wake_cv_.wait_for(lk, std::chrono::milliseconds(ms), [this] { return woken_.load(); });
}

void SerialBackend::wake() {
  woken_ = true;
  { std::lock_guard<std::mutex> lk(wake_mu_); }  // a waiter is either before its check or waits
  wake_cv_.notify_all();
  port_->wake();
}

bool SerialBackend::read_into_link(std::uint8_t* buf, std::size_t size, int ms) {
  const long n = port_->read(buf, size, ms);
  if (n < 0) {
    const std::string why =
        port_->error().empty() ? port_->describe() + ": read failed" : port_->error();
    log("port failed: " + why);
    link_.lose(now(), "the port failed");
    sync();
    return false;
  }
  if (n > 0) receive(buf, n, now());
  return n > 0;
}

Measurement SerialBackend::measure() {
  const double start = now();
  std::uint8_t buf[512];
  for (;;) {
    const bool open = ensure_open();
    // What came while this thread did not run (a loaded host) is read before the loss is
    // judged: the timeout measures the robot's silence, not the host's (docs/link.md).
    for (int i = 0; i < 64 && open && port_->is_open() && read_into_link(buf, sizeof buf, 0); ++i) {
    }
    const double t = now();
    service(t);
    if (link_.fresh()) {
      const Measurement m = link_.take();
      publish(t);
      return m;
    }
    // Linked: wait for the next measurement until the loss timeout. Not linked: give the
    // runner an invalid measurement every period so it keeps ticking (and tracing).
    const bool up = link_.link_up();
    const double until = up ? link_.last_measurement() + cfg_.timeout + 1e-3 : start + cfg_.period;
    if (t >= until && !up) {
      const Measurement m = link_.invalid(t);
      publish(t);
      return m;
    }
    const double wake_at = std::max(t, std::min(until, link_.next_heartbeat()));
    const int ms = static_cast<int>(std::ceil((wake_at - t) * 1e3));
    if (!open || !port_->is_open()) {
      wait_closed(std::max(ms, 1));
      continue;
    }
    read_into_link(buf, sizeof buf, ms);
  }
}

void SerialBackend::advance(double /*dt*/, const Command& u, CommandSource* /*stages*/) {
  link_.set_estop(estop_req_.load());
  if (!link_.command(u)) return;
  const float lat = static_cast<float>((now() - link_.measurement_arrival()) * 1e6);
  meters_.command(lat);
  std::lock_guard<std::mutex> lk(mu_);
  stats_.cmd_latency_us = lat;
}

void SerialBackend::send_brake() {
  link_.brake();
}

void SerialBackend::reset(const BodyState& start) {
  link_.reset(now(), start);
  implausible_said_ = 0;
  meters_.clear_latency();
  parser_.clear_stats();
  std::lock_guard<std::mutex> lk(mu_);
  const std::string ev = stats_.event;
  stats_ = {};
  stats_.event = ev;
}

LinkStats SerialBackend::stats() const {
  std::lock_guard<std::mutex> lk(mu_);
  return stats_;
}

void SerialBackend::request_estop(bool engage) {
  estop_req_ = engage;
  wake();
}

bool SerialBackend::push_params(const ControllerConfig& c) {
  const wire::Params p = to_wire(c);
  if (!params_valid(p)) return false;
  {
    std::lock_guard<std::mutex> lk(mu_);
    params_queue_.push_back(p);
  }
  ++params_outstanding_;
  wake();
  return true;
}

int SerialBackend::extra_count() const {
  return kExtras;
}
const char* SerialBackend::extra_name(int i) const {
  return i >= 0 && i < kExtras ? kExtraNames[i] : "";
}
void SerialBackend::extras(double* out) const {
  std::lock_guard<std::mutex> lk(mu_);
  const LinkStats& s = stats_;
  const double na = std::nan("");
  const bool robot = s.side == ControlSide::robot;
  const double v[kExtras] = {s.link_up ? 1.0 : 0.0,
                             robot ? 1.0 : 0.0,
                             (s.estop_requested || s.robot_estopped) ? 1.0 : 0.0,
                             s.robot_watchdog ? 1.0 : 0.0,
                             s.meas_rate_hz,
                             s.cmd_rate_hz,
                             s.rtt_ms >= 0 ? s.rtt_ms : na,
                             s.cmd_latency_us,
                             static_cast<double>(s.crc_errors),
                             static_cast<double>(s.dropped_seq),
                             s.heartbeat_age_s >= 0 ? s.heartbeat_age_s * 1e3 : na,
                             static_cast<double>(s.link_lost),
                             static_cast<double>(s.params_acked),
                             robot ? s.robot_cmd.v1 : na,
                             robot ? s.robot_cmd.u2 : na,
                             robot ? s.robot_phi : na};
  std::copy(v, v + kExtras, out);
}

}  // namespace panservo::serial
