// panservo_robot on its own (docs/robot.md): a scripted host over in-memory queues, the
// simulated hardware, a clock the test moves. Runs on the host and, cross-built, under qemu on
// each robot target. The allocation counter below counts every operator new of the process.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include "loopback.hpp"
#include "panservo/core/nav.hpp"
#include "panservo/serial/convert.hpp"
#include "panservo_robot.h"

namespace {
int g_news = 0;
bool g_counting = false;
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting) ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

extern "C" int c_api_run(const panservo_sensors* s, int onboard, int steps, panservo_command* out,
                         const char** error, int* storage_refused);

namespace {

using namespace panservo;
using panservo::test::Loopback;

using test::HostSide;
using test::kPeriod;
using test::kTick;
using test::run;

double goal_distance(const BodyState& x) {
  return std::hypot(x.p1 - 0.0, x.p2 + 2.0);
}

TEST(RobotLibrary, DefaultUpsilon2IsTheEstimate) {
  const robot::RobotConfig c = robot::RobotConfig::defaults();
  const double est = estimate_upsilon2(c.sensor, c.nf);
  EXPECT_EQ(est, c.upsilon2) << std::hexfloat << est << " vs " << c.upsilon2;
  EXPECT_EQ(robot::config_error(c), nullptr);
}

TEST(RobotLibrary, SchemaHashIsTheHashOfTheSchemaText) {
  EXPECT_EQ(serial::link_schema_hash(), wire::fnv1a32(serial::link_schema().c_str()));
}

TEST(RobotLibrary, HostModeClosedLoopConverges) {
  const robot::RobotConfig c = robot::RobotConfig::defaults();
  Loopback lb(c);
  HostSide host(c);
  host.answer = false;  // a host answers only once it has said HELLO
  run(lb, host, 0.6);
  EXPECT_GE(host.hellos, 1);  // the robot announces itself
  EXPECT_FALSE(lb.robot.host_session());
  EXPECT_TRUE(lb.hw.command().brake);  // no host yet: the safe command
  lb.host.hello();
  host.answer = true;
  run(lb, host, 8.0);
  EXPECT_TRUE(lb.robot.host_session());
  EXPECT_GT(lb.robot.link_stats().commands, 1500u);
  EXPECT_EQ(lb.robot.link_stats().stale_commands, 0u);
  EXPECT_FALSE(lb.hw.command().brake);
  EXPECT_LT(goal_distance(lb.hw.state()), 0.05);
  std::printf("host mode: camera %.4f m from the goal after 8 s, %llu commands\n",
              goal_distance(lb.hw.state()),
              static_cast<unsigned long long>(lb.robot.link_stats().commands));
}

TEST(RobotLibrary, WatchdogBrakesWhenTheHostGoesSilent) {
  const robot::RobotConfig c = robot::RobotConfig::defaults();
  Loopback lb(c);
  HostSide host(c);
  lb.host.hello();
  run(lb, host, 1.0);
  ASSERT_FALSE(lb.hw.command().brake);
  ASSERT_GT(lb.hw.state().u1, 0.05);
  host.answer = false;
  const double last = lb.robot.last_command_at();
  (void)lb.robot.take_events();
  // Driven until the watchdog, braking from the first check after it.
  while (!lb.hw.command().brake) {
    lb.clock.t += kTick;
    host.serve(lb);
    lb.robot.service();
    ASSERT_LT(lb.clock.t - last, c.link.watchdog + 0.01);
  }
  EXPECT_GE(lb.clock.t - last, c.link.watchdog);
  EXPECT_TRUE(lb.robot.braking_for_watchdog());
  EXPECT_TRUE(lb.robot.take_events() & static_cast<unsigned>(serial::RobotEvent::watchdog));
  run(lb, host, 2.0);
  EXPECT_LT(std::abs(lb.hw.state().u1), 0.01);
  EXPECT_EQ(lb.robot.link_stats().watchdog_trips, 1u);
}

TEST(RobotLibrary, OnboardAgreesWithTheControllerBitForBitAndTakesParams) {
  robot::RobotConfig c = robot::RobotConfig::defaults();
  c.link.onboard = true;
  Loopback lb(c);
  HostSide host(c);
  test::Twin twin(c);
  lb.host.hello();
  auto tick = [&] {
    for (int k = 0; k < 5; ++k) {
      lb.clock.t += kTick;
      host.serve(lb);
    }
    lb.robot.step();
    twin.check(lb.robot);
  };
  for (int i = 0; i < 400; ++i) tick();
  EXPECT_GT(host.telemetry, 90);  // one every 4 ticks
  ControllerConfig k = lb.robot.params();
  EXPECT_EQ(k.gains.k1, 3.0);
  k.gains.k1 = 4.0;
  lb.host.send(serial::to_wire(k));
  ControllerConfig bad = k;
  bad.gains.k1 = -1;  // outside its range: refused, the gains stay
  lb.host.send(serial::to_wire(bad));
  wire::Params other = serial::to_wire(k);
  ++other.layout.reals;  // a schema this robot does not know: its length does not match
  lb.host.send(other);
  for (int i = 0; i < 400; ++i) tick();
  EXPECT_EQ(lb.robot.params().gains.k1, 4.0);
  EXPECT_EQ(host.acks, 2);  // the unknown layout is not a PARAMS of this schema
  EXPECT_EQ(host.acks_rejected, 1);
  EXPECT_EQ(lb.robot.link_stats().params_accepted, 1u);
  EXPECT_EQ(lb.robot.link_stats().params_rejected, 1u);
  EXPECT_EQ(lb.robot.link_stats().unknown, 1u);
  EXPECT_EQ(twin.same, twin.ticks);
  EXPECT_LT(goal_distance(lb.hw.state()), 0.2);
}

TEST(RobotLibrary, EstopLatchesTheOutputAndBrakes) {
  robot::RobotConfig c = robot::RobotConfig::defaults();
  c.link.onboard = true;
  Loopback lb(c);
  HostSide host(c);
  lb.host.hello();
  run(lb, host, 0.5);
  ASSERT_FALSE(lb.hw.command().brake);
  wire::Estop e;
  lb.host.send(e);
  run(lb, host, 0.05);
  EXPECT_TRUE(lb.hw.estop_output());
  EXPECT_TRUE(lb.hw.command().brake);
  e.action = wire::EstopAction::release;
  lb.host.send(e);
  run(lb, host, 0.05);
  EXPECT_FALSE(lb.hw.estop_output());
  EXPECT_FALSE(lb.hw.command().brake);
}

// robot_link.hpp's promise, kept by the whole library: after construction, nothing allocates,
// in either mode, through HELLO, COMMANDs, PARAMS accepted, refused and unknown, ESTOP,
// garbage, a session timeout and the watchdog.
TEST(RobotLibrary, NoHeapAfterConstruction) {
  for (const bool onboard : {false, true}) {
    robot::RobotConfig c = robot::RobotConfig::defaults();
    c.link.onboard = onboard;
    g_news = 0;
    g_counting = true;
    Loopback lb(c);
    const int at_construction = g_news;
    HostSide host(c);
    g_news = 0;
    run(lb, host, 0.6);
    lb.host.hello();
    run(lb, host, 1.0);
    ControllerConfig k = lb.robot.params();
    k.gains.k0 = 4.0;
    lb.host.send(serial::to_wire(k));
    k.gains.k0 = std::nan("");
    lb.host.send(serial::to_wire(k));
    wire::Params other = serial::to_wire(k);
    other.layout.choices = 0;
    lb.host.send(other);
    const std::uint8_t garbage[] = {1, 2, 3, 0, 9, 0, 0, 0xff, 0x42, 0, 7, 7, 7};
    lb.host.send_raw(garbage, sizeof garbage);
    wire::Estop e;
    lb.host.send(e);
    run(lb, host, 0.3);
    e.action = wire::EstopAction::release;
    lb.host.send(e);
    run(lb, host, 0.3);
    host.answer = false;
    run(lb, host, 2.0);  // the watchdog, then the session's end
    lb.host.hello();
    host.answer = true;
    run(lb, host, 0.5);
    g_counting = false;
    EXPECT_EQ(g_news, 0) << (onboard ? "onboard" : "host mode");
    EXPECT_EQ(lb.robot.link_stats().params_accepted, 1u);
    EXPECT_GE(lb.robot.link_stats().params_rejected, 1u);
    std::printf("%s: %d allocations constructing, %d after, over %llu steps\n",
                onboard ? "onboard" : "host mode", at_construction, g_news,
                static_cast<unsigned long long>(lb.robot.stats().steps));
  }
}

TEST(RobotLibrary, AnInvalidConfigOnlyBrakes) {
  robot::RobotConfig c = robot::RobotConfig::defaults();
  c.link.period = 0;
  Loopback lb(c);
  ASSERT_NE(lb.robot.error(), nullptr);
  EXPECT_NE(std::strstr(lb.robot.error(), "period"), nullptr) << lb.robot.error();
  for (int i = 0; i < 100; ++i) {
    lb.clock.t += kPeriod;
    EXPECT_TRUE(lb.robot.step().brake);
  }
  EXPECT_EQ(lb.from_robot.size(), 0u);  // says nothing on the line
  c = robot::RobotConfig::defaults();
  c.controller.gains.k0 = -3;
  EXPECT_NE(robot::config_error(c), nullptr);
  c = robot::RobotConfig::defaults();
  c.nf.z_goal = Vec3(0, 2, 0);  // behind the beacons: outside V
  EXPECT_NE(robot::config_error(c), nullptr);
}

// Hardware that reads NaN: the motors get the safe command, never a non-finite value.
class BrokenHardware final : public robot::Hardware {
 public:
  bool read(robot::Sensors& s) noexcept override {
    s.y[0] = std::nan("");
    s.landmark = s.heading = true;
    return true;
  }
  void apply(const Command& c) noexcept override {
    finite = finite && std::isfinite(c.v1) && std::isfinite(c.v3) && std::isfinite(c.u2);
    last = c;
  }
  void estop(bool) noexcept override {}
  bool finite = true;
  Command last;
};

TEST(RobotLibrary, NonFiniteSensorsNeverReachTheMotors) {
  robot::RobotConfig c = robot::RobotConfig::defaults();
  c.link.onboard = true;
  test::ByteQueue in, out;
  test::ManualClock clock;
  test::QueueTransport t(in, out);
  BrokenHardware hw;
  robot::Robot r(c, t, clock, hw);
  for (int i = 0; i < 50; ++i) {
    clock.t += kPeriod;
    r.step();
  }
  EXPECT_TRUE(hw.finite);
  EXPECT_TRUE(hw.last.brake);
  EXPECT_EQ(r.last_output().status, Status::non_finite);
}

// The C API (c_api_test.c, compiled as C): onboard at one measurement, its command is the
// controller's; storage too small is refused with a reason.
TEST(RobotCApi, RunsInCallerStorage) {
  const robot::RobotConfig c = robot::RobotConfig::defaults();
  const BodyState x{0.8, -3.5, 1.5708, 0.25, 0.3, -0.1};
  const Measurement m = measure_state(c.sensor, x, 0);
  panservo_sensors s{};
  for (int i = 0; i < 3; ++i) {
    s.y[i] = m.y[i];
    s.ydot[i] = m.ydot[i];
  }
  s.landmark = s.heading = 1;
  s.theta = x.theta;
  s.u1 = x.u1;
  s.alphadot = x.alphadot;
  panservo_command out{};
  const char* error = nullptr;
  int refused = 0;
  ASSERT_EQ(c_api_run(&s, 1, 10, &out, &error, &refused), 0) << (error ? error : "");
  EXPECT_EQ(refused, 1);
  Controller ctl(c.sensor, c.nf, c.controller, c.upsilon2);
  ControllerOutput o;
  Measurement mm = m;
  mm.valid = true;
  for (int i = 0; i < 10; ++i) {
    o = ctl.evaluate(mm);
    ctl.commit(o);
  }
  EXPECT_EQ(out.brake, 0);
  EXPECT_EQ(out.v1, o.cmd.v1);
  EXPECT_EQ(out.v3, o.cmd.v3);
  EXPECT_EQ(out.u2, o.cmd.u2);
  // Host mode with no host: the safe command.
  ASSERT_EQ(c_api_run(&s, 0, 10, &out, &error, &refused), 0) << (error ? error : "");
  EXPECT_EQ(out.brake, 1);
}

}  // namespace
