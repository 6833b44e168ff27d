// panservo_robot.h over panservo::robot::Robot: the C callbacks behind the three interfaces,
// the robot placed in the caller's storage.
#include "panservo_robot.h"

#include <cstdint>
#include <new>

#include "panservo/robot/robot.hpp"

namespace {

using panservo::Command;
using namespace panservo::robot;

class CIo final : public Transport, public Clock, public Hardware {
 public:
  explicit CIo(const panservo_robot_io& io) : io_(io) {}
  long read(std::uint8_t* buf, std::size_t n) noexcept override {
    return io_.read(io_.user, buf, n);
  }
  bool write(const std::uint8_t* data, std::size_t n) noexcept override {
    return io_.write(io_.user, data, n) != 0;
  }
  double now() noexcept override { return io_.now(io_.user); }
  bool read(Sensors& s) noexcept override {
    panservo_sensors c{};
    if (!io_.measure(io_.user, &c)) return false;
    for (int i = 0; i < 3; ++i) {
      s.y[i] = c.y[i];
      s.ydot[i] = c.ydot[i];
    }
    s.landmark = c.landmark != 0;
    s.theta = c.theta;
    s.thetadot = c.thetadot;
    s.heading = c.heading != 0;
    s.u1 = c.u1;
    s.alphadot = c.alphadot;
    return true;
  }
  void apply(const Command& c) noexcept override {
    const panservo_command o = to_c(c);
    io_.apply(io_.user, &o);
  }
  void estop(bool engaged) noexcept override {
    if (io_.estop) io_.estop(io_.user, engaged ? 1 : 0);
  }
  static panservo_command to_c(const Command& c) { return {c.v1, c.v3, c.u2, c.brake ? 1 : 0}; }

 private:
  panservo_robot_io io_;
};

}  // namespace

struct panservo_robot {
  panservo_robot(const RobotConfig& c, const panservo_robot_io& io)
      : io_(io), robot(c, io_, io_, io_) {}
  CIo io_;
  Robot robot;
};

extern "C" {

void panservo_robot_default_config(panservo_robot_config* c) {
  const panservo::serial::RobotLinkConfig l;
  *c = {l.period,          l.watchdog,        l.heartbeat_period, l.hello_period,
        l.session_timeout, l.telemetry_every, l.onboard ? 1 : 0};
}

size_t panservo_robot_size(void) {
  return sizeof(panservo_robot);
}

size_t panservo_robot_align(void) {
  return alignof(panservo_robot);
}

panservo_robot* panservo_robot_init(void* storage, size_t size, const panservo_robot_config* c,
                                    const panservo_robot_io* io, const char** error) {
  const char* why = nullptr;
  if (!storage || size < sizeof(panservo_robot) ||
      reinterpret_cast<std::uintptr_t>(storage) % alignof(panservo_robot) != 0)
    why = "storage too small or misaligned (panservo_robot_size, panservo_robot_align)";
  else if (!c || !io || !io->read || !io->write || !io->now || !io->measure || !io->apply)
    why = "a config and every io callback but estop are needed";
  RobotConfig rc = RobotConfig::defaults();
  if (!why) {
    rc.link.period = c->period;
    rc.link.watchdog = c->watchdog;
    rc.link.heartbeat_period = c->heartbeat_period;
    rc.link.hello_period = c->hello_period;
    rc.link.session_timeout = c->session_timeout;
    rc.link.telemetry_every = c->telemetry_every;
    rc.link.onboard = c->onboard != 0;
    why = config_error(rc);
  }
  if (error) *error = why;
  if (why) return nullptr;
  return new (storage) panservo_robot(rc, *io);
}

void panservo_robot_step(panservo_robot* r, panservo_command* applied) {
  const Command c = r->robot.step();
  if (applied) *applied = CIo::to_c(c);
}

void panservo_robot_service(panservo_robot* r, panservo_command* applied) {
  const Command c = r->robot.service();
  if (applied) *applied = CIo::to_c(c);
}

void panservo_robot_state_get(panservo_robot* r, panservo_robot_state* s) {
  const Robot& b = r->robot;
  const panservo::serial::RobotLinkStats& st = b.link_stats();
  s->host_session = b.host_session();
  s->estopped = b.estopped();
  s->watchdog = b.braking_for_watchdog();
  s->onboard = b.onboard();
  s->events = r->robot.take_events();
  s->commands = st.commands;
  s->stale_commands = st.stale_commands;
  s->params_accepted = st.params_accepted;
  s->params_rejected = st.params_rejected;
  s->watchdog_trips = st.watchdog_trips;
  s->crc_errors = st.parser.crc_errors;
  s->k0 = b.params().gains.k0;
  s->k1 = b.params().gains.k1;
}

void panservo_robot_fini(panservo_robot* r) {
  if (r) r->~panservo_robot();
}

}  // extern "C"
