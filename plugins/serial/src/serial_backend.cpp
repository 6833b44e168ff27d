#include "panservo/serial/serial_backend.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "panservo/serial/convert.hpp"
#include "panservo/serial/posix_serial.hpp"

namespace panservo::serial {

namespace {

constexpr std::size_t kLatencyWindow = 1000;
constexpr std::size_t kLatencyBins = 20000;  // 1 us each; the last holds 20 ms and more

// The value at quantile q of a histogram of `n` samples in 1 us bins: the bin's upper edge.
double hist_quantile(const std::vector<std::uint32_t>& h, std::uint64_t n, double q) {
  if (n == 0) return 0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    seen += h[i];
    if (seen >= std::max<std::uint64_t>(rank, 1)) return static_cast<double>(i + 1);
  }
  return static_cast<double>(h.size());
}
constexpr double kRateWindow = 0.5;  // rates are recomputed this often [s]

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

}  // namespace

const char* to_string(ControlSide s) {
  return s == ControlSide::robot ? "robot" : "host";
}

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
    : cfg_(config), sensor_(sensor), port_(std::move(transport)) {
  reopenable_ = false;
  t0_ = std::chrono::steady_clock::now();
  if (::pipe2(wake_, O_NONBLOCK | O_CLOEXEC) != 0) wake_[0] = wake_[1] = -1;
  if (auto* p = dynamic_cast<PosixSerial*>(port_.get())) p->set_wake_fd(wake_[0]);
  latencies_.reserve(kLatencyWindow);
  lat_scratch_.reserve(kLatencyWindow);
  lat_hist_.assign(kLatencyBins, 0);
  stats_.event = "starting";
}

SerialBackend::~SerialBackend() {
  for (int fd : wake_)
    if (fd >= 0) ::close(fd);
}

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

template <class M>
void SerialBackend::send(const M& m) {
  if (!port_->is_open()) return;
  std::uint8_t buf[wire::kMaxWire];
  const std::size_t n = enc_.encode(m, buf);
  if (port_->write(buf, n) < 0) {
    std::lock_guard<std::mutex> lk(mu_);
    stats_.error = port_->describe() + ": write failed";
  }
  std::lock_guard<std::mutex> lk(mu_);
  ++stats_.frames_tx;
}

void SerialBackend::hello(double t) {
  wire::Hello h;
  h.role = wire::Role::host;
  send(h);
  last_hello_ = t;
}

bool SerialBackend::ensure_open() {
  if (port_->is_open()) return true;
  const double t = now();
  if (!reopenable_ || t - last_reopen_ < cfg_.reopen_period) return false;
  last_reopen_ = t;
  auto* p = static_cast<PosixSerial*>(port_.get());
  if (!p->open()) {
    std::lock_guard<std::mutex> lk(mu_);
    if (stats_.error != p->error()) {
      stats_.error = p->error();
      log_.push_back("cannot open the port: " + p->error() + " (retrying every " +
                     fmt_ms(cfg_.reopen_period) + ")");
    }
    return false;
  }
  parser_.reset();
  parser_.reset_sequence();
  hello_ok_ = false;
  {
    std::lock_guard<std::mutex> lk(mu_);
    stats_.port_open = true;
    stats_.error.clear();
  }
  log("port " + p->describe() + " open");
  hello(t);
  return true;
}

void SerialBackend::lose_link(double t, const char* why) {
  if (!link_up_) return;
  link_up_ = false;
  hello_ok_ = false;
  fresh_ = false;
  cmd_due_ = false;
  parser_.reset_sequence();
  {
    std::lock_guard<std::mutex> lk(mu_);
    ++stats_.link_lost;
  }
  // Stop the robot first, then tell.
  wire::Estop e;
  e.action = wire::EstopAction::engage;
  e.reason = wire::EstopReason::link_lost;
  send(e);
  estop_active_on_robot_ = true;
  char b[160];
  std::snprintf(b, sizeof b, "link lost at t=%.3f s: %s; ESTOP sent, reconnecting", t - origin_,
                why);
  log(b);
}

void SerialBackend::on_frame(const wire::Frame& f, double t) {
  ++rx_count_;
  last_rx_any_ = t;
  switch (f.type) {
    case wire::MsgType::hello: {
      wire::Hello h;
      if (!decode(f, h) || h.role != wire::Role::robot) break;
      if (h.version != wire::kProtocolVersion || h.schema != wire::kSchemaHash) {
        char b[200];
        std::snprintf(b, sizeof b,
                      "the robot speaks protocol %u schema 0x%08x; this host speaks %u schema "
                      "0x%08x: refused",
                      h.version, h.schema, wire::kProtocolVersion, wire::kSchemaHash);
        hello_ok_ = false;
        log(b);
        std::lock_guard<std::mutex> lk(mu_);
        stats_.error = b;
        return;
      }
      const ControlSide side =
          (h.flags & wire::kHelloOnboard) ? ControlSide::robot : ControlSide::host;
      if (!hello_ok_ || side != side_.load())
        log(std::string("robot HELLO: protocol 1, ") +
            (side == ControlSide::robot ? "onboard mode (the robot's controller drives)"
                                        : "host control"));
      hello_ok_ = true;
      side_ = side;
      parser_.reset_sequence();
      {
        std::lock_guard<std::mutex> lk(mu_);
        stats_.robot_period_us = h.period_us;
      }
      if (!(h.flags & wire::kHelloReply)) hello(t);  // the robot (re)started: open its session
      return;
    }
    case wire::MsgType::measurement:
    case wire::MsgType::telemetry: {
      if (!hello_ok_) return;  // not before the handshake: it may be a stranger's layout
      if (f.type == wire::MsgType::measurement) {
        wire::MeasurementMsg m;
        if (!decode(f, m)) break;
        meas_ = from_wire(m, t - origin_);
        if (meas_.valid) {
          const Vec3 z = c_inv(sensor_, meas_.y), zd = J(sensor_, meas_.y) * meas_.ydot;
          if (z.allFinite() && zd.allFinite()) {
            state_ = {z[0],
                      z[1],
                      meas_.theta,
                      z[2],
                      zd[0] * std::cos(meas_.theta) + zd[1] * std::sin(meas_.theta),
                      zd[2]};
          }
        }
      } else {
        wire::Telemetry m;
        if (!decode(f, m)) break;
        wire::MeasurementMsg mm;
        mm.t_us = m.t_us;
        mm.flags = m.flags & (wire::kMeasLandmark | wire::kMeasHeading);
        mm.y = m.y;
        mm.ydot = m.ydot;
        mm.theta = m.theta;
        mm.thetadot = m.thetadot;
        meas_ = from_wire(mm, t - origin_);
        state_ = {m.p1, m.p2, m.theta, m.alpha, m.u1, m.alphadot};
        std::lock_guard<std::mutex> lk(mu_);
        stats_.robot_cmd = {m.v1, m.v3, m.u2, (m.flags & wire::kTelBrake) != 0};
        stats_.robot_phi = (m.flags & wire::kTelPhi) ? m.phi : std::nan("");
        stats_.robot_eta = (m.flags & wire::kTelPhi) ? m.eta : std::nan("");
        stats_.robot_estopped = (m.flags & wire::kTelEstop) != 0;
      }
      if (fresh_) ++meas_superseded_;
      meas_seq_ = f.seq;
      meas_arrival_ = t;
      last_meas_ = t;
      fresh_ = true;
      ++meas_count_;
      if (!link_up_) {
        link_up_ = true;
        char b[120];
        std::snprintf(b, sizeof b, "link up at t=%.3f s (%s in control)", t - origin_,
                      to_string(side_.load()));
        log(b);
        if (estop_active_on_robot_ && !estop_req_.load()) {
          wire::Estop e;
          e.action = wire::EstopAction::release;
          e.reason = wire::EstopReason::link_lost;
          send(e);
          estop_active_on_robot_ = false;
        }
      }
      return;
    }
    case wire::MsgType::heartbeat: {
      wire::Heartbeat h;
      if (!decode(f, h)) break;
      last_hb_rx_ = t;
      have_robot_hb_ = true;
      robot_hb_us_ = h.time_us;
      robot_hb_at_ = t;
      std::lock_guard<std::mutex> lk(mu_);
      stats_.robot_estopped = (h.state & wire::kStateEstop) != 0;
      stats_.robot_watchdog = (h.state & wire::kStateWatchdog) != 0;
      if (h.echo_us != 0) {
        // NTP-style: our clock now, minus when we sent the echoed heartbeat, minus how long
        // the robot held it.
        const std::uint32_t rtt = to_us(t) - h.echo_us - h.echo_age_us;
        if (rtt < 10'000'000u) stats_.rtt_ms = rtt * 1e-3;
      }
      return;
    }
    case wire::MsgType::ack: {
      wire::Ack a;
      if (!decode(f, a)) break;
      if (a.acked_type == wire::MsgType::params) {
        const auto it = std::find(params_unacked_.begin(), params_unacked_.end(), a.acked_seq);
        if (it == params_unacked_.end()) return;
        params_unacked_.erase(it);
        --params_outstanding_;
        const bool ok = a.result == wire::AckResult::accepted;
        {
          std::lock_guard<std::mutex> lk(mu_);
          ++(ok ? stats_.params_acked : stats_.params_rejected);
        }
        char b[96];
        std::snprintf(b, sizeof b, "PARAMS seq %u %s by the robot at t=%.3f s", a.acked_seq,
                      ok ? "accepted" : "rejected", t - origin_);
        log(b);
      }
      return;
    }
    default:
      break;
  }
  std::lock_guard<std::mutex> lk(mu_);
  ++stats_.unknown;
}

void SerialBackend::service(double t) {
  if (wake_[0] >= 0) {
    char b[64];
    while (::read(wake_[0], b, sizeof b) > 0) {
    }
  }
  if (!port_->is_open()) {
    if (link_up_) lose_link(t, ("the port failed: " + port_->describe()).c_str());
    return;
  }
  const bool want = estop_req_.load();
  if (want != estop_applied_) {
    wire::Estop e;
    e.action = want ? wire::EstopAction::engage : wire::EstopAction::release;
    e.reason = wire::EstopReason::operator_request;
    send(e);
    estop_applied_ = want;
    estop_active_on_robot_ = want;
    log(want ? "operator e-stop engaged" : "operator e-stop released");
  }
  // PARAMS to send: swapped into a deque of the runner thread's, so that nothing is
  // allocated here when there are none (this runs for every measurement).
  if (params_outstanding_.load() > 0) {
    {
      std::lock_guard<std::mutex> lk(mu_);
      params_out_.swap(params_queue_);
    }
    for (const wire::Params& p : params_out_) {
      params_unacked_.push_back(enc_.next_seq());
      send(p);
      std::lock_guard<std::mutex> lk(mu_);
      ++stats_.params_sent;
    }
    params_out_.clear();
  }
  if (!hello_ok_ && t - last_hello_ >= cfg_.hello_period) hello(t);
  if (t - last_hb_tx_ >= cfg_.heartbeat_period) {
    wire::Heartbeat h;
    h.time_us = to_us(t);
    if (h.time_us == 0) h.time_us = 1;  // 0 means "no echo" to the peer
    if (have_robot_hb_) {
      h.echo_us = robot_hb_us_;
      h.echo_age_us = to_us(t - robot_hb_at_);
    }
    h.state = static_cast<std::uint8_t>((estop_applied_ ? wire::kStateEstop : 0) |
                                        (hello_ok_ ? wire::kStateSession : 0));
    send(h);
    last_hb_tx_ = t;
  }
  if (link_up_ && t - last_meas_ > cfg_.timeout) {
    char b[96];
    std::snprintf(b, sizeof b, "no measurement for %s", fmt_ms(t - last_meas_).c_str());
    lose_link(t, b);
  }
  update_rates(t);
}

void SerialBackend::update_rates(double t) {
  const double dt = t - rate_t0_;
  if (dt < kRateWindow) return;
  std::vector<float>& lat = lat_scratch_;
  lat.assign(latencies_.begin(), latencies_.end());
  double p99 = 0;
  if (!lat.empty()) {
    const std::size_t k = std::min(lat.size() - 1, static_cast<std::size_t>(0.99 * lat.size()));
    std::nth_element(lat.begin(), lat.begin() + static_cast<long>(k), lat.end());
    p99 = lat[k];
  }
  std::lock_guard<std::mutex> lk(mu_);
  stats_.meas_rate_hz = (meas_count_ - meas_at_rate_) / dt;
  stats_.cmd_rate_hz = (cmd_count_ - cmd_at_rate_) / dt;
  stats_.rx_rate_hz = (rx_count_ - rx_at_rate_) / dt;
  stats_.cmd_latency_p99_us = p99;
  update_latency_locked();
  meas_at_rate_ = meas_count_;
  cmd_at_rate_ = cmd_count_;
  rx_at_rate_ = rx_count_;
  rate_t0_ = t;
}

void SerialBackend::update_latency_locked() {
  stats_.cmd_timed = lat_count_;
  stats_.cmd_latency_p50_all_us = hist_quantile(lat_hist_, lat_count_, 0.50);
  stats_.cmd_latency_p99_all_us = hist_quantile(lat_hist_, lat_count_, 0.99);
  stats_.cmd_latency_max_us = lat_max_;
  stats_.meas_superseded = meas_superseded_;
}

void SerialBackend::settle_stats() {
  std::lock_guard<std::mutex> lk(mu_);
  update_latency_locked();
}

void SerialBackend::publish(double t) {
  const wire::ParserStats& ps = parser_.stats();
  std::lock_guard<std::mutex> lk(mu_);
  stats_.port_open = port_->is_open();
  stats_.link_up = link_up_;
  stats_.side = side_.load();
  stats_.estop_requested = estop_req_.load();
  stats_.heartbeat_age_s = have_robot_hb_ ? t - last_hb_rx_ : -1;
  stats_.measurement_age_s = last_meas_ > -1e8 ? t - last_meas_ : -1;
  stats_.frames_rx = ps.frames;
  stats_.bytes_rx = ps.bytes;
  stats_.crc_errors = ps.crc_errors;
  stats_.oversize = ps.oversize;
  stats_.malformed = ps.malformed;
  stats_.dropped_seq = ps.dropped_seq;
}

Measurement SerialBackend::measure() {
  const double start = now();
  std::uint8_t buf[512];
  for (;;) {
    const double t = now();
    const bool open = ensure_open();
    service(t);
    if (fresh_) {
      fresh_ = false;
      cmd_due_ = link_up_ && side_.load() == ControlSide::host;
      publish(t);
      return meas_;
    }
    // Linked: wait for the next measurement until the loss timeout. Not linked: give the
    // runner an invalid measurement every period so it keeps ticking (and tracing).
    const double until = link_up_ ? last_meas_ + cfg_.timeout + 1e-3 : start + cfg_.period;
    if (t >= until && !link_up_) {
      Measurement m;
      m.t = t - origin_;
      m.theta = state_.theta;
      m.valid = false;
      cmd_due_ = false;
      publish(t);
      return m;
    }
    const double next_hb = last_hb_tx_ + cfg_.heartbeat_period;
    const double wake_at = std::max(t, std::min(until, next_hb));
    const int ms = static_cast<int>(std::ceil((wake_at - t) * 1e3));
    if (!open || !port_->is_open()) {
      pollfd p{wake_[0], POLLIN, 0};
      ::poll(&p, wake_[0] >= 0 ? 1 : 0, std::max(ms, 1));
      continue;
    }
    const long n = port_->read(buf, sizeof buf, ms);
    if (n < 0) {
      auto* p = dynamic_cast<PosixSerial*>(port_.get());
      const std::string why = p ? p->error() : port_->describe() + ": read failed";
      log("port failed: " + why);
      lose_link(now(), "the port failed");
      continue;
    }
    const double ta = now();
    for (long i = 0; i < n; ++i)
      if (parser_.push(buf[i])) on_frame(parser_.frame(), ta);
  }
}

void SerialBackend::advance(double /*dt*/, const Command& u, CommandSource* /*stages*/) {
  if (!cmd_due_) return;
  cmd_due_ = false;
  if (!link_up_ || side_.load() != ControlSide::host) return;
  Command c = u;
  if (estop_req_.load() || !std::isfinite(c.v1) || !std::isfinite(c.v3) || !std::isfinite(c.u2))
    c = Controller::safe_command();
  send(to_wire(c, meas_seq_, cfg_.command_expiry));
  const double t = now();
  const float lat = static_cast<float>((t - meas_arrival_) * 1e6);
  if (latencies_.size() < kLatencyWindow)
    latencies_.push_back(lat);
  else
    latencies_[lat_head_] = lat;
  lat_head_ = (lat_head_ + 1) % kLatencyWindow;
  ++lat_hist_[std::min(kLatencyBins - 1, static_cast<std::size_t>(std::max(0.0f, lat)))];
  ++lat_count_;
  lat_max_ = std::max(lat_max_, lat);
  ++cmd_count_;
  std::lock_guard<std::mutex> lk(mu_);
  stats_.cmd_latency_us = lat;
}

void SerialBackend::send_brake() {
  if (!link_up_ || side_.load() != ControlSide::host) return;
  send(to_wire(Controller::safe_command(), meas_seq_, cfg_.command_expiry));
}

void SerialBackend::reset(const BodyState& start) {
  origin_ = now();
  state_ = start;
  latencies_.clear();
  lat_head_ = 0;
  std::fill(lat_hist_.begin(), lat_hist_.end(), 0u);
  lat_count_ = 0;
  lat_max_ = 0;
  meas_superseded_ = 0;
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
  if (wake_[1] >= 0) (void)!::write(wake_[1], "e", 1);
}

bool SerialBackend::push_params(const ControllerConfig& c) {
  const wire::Params p = to_wire(c);
  if (!p.valid()) return false;
  {
    std::lock_guard<std::mutex> lk(mu_);
    params_queue_.push_back(p);
  }
  ++params_outstanding_;
  if (wake_[1] >= 0) (void)!::write(wake_[1], "p", 1);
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
