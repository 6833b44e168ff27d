// The firmware test image (docs/robot.md, "On a microcontroller"), run by qemu-system-arm on
// the MPS2 AN500 with semihosting for its output: the reference lines (compared with x86's by
// tests/robot), then panservo_robot in host mode and onboard against a scripted host in the
// same image, every heap allocation after construction counted (zero), the onboard commands
// checked bit for bit against a second controller, and the instructions of one controller
// evaluation counted (with qemu -icount shift=0: an indication, not M7 cycles). Exit status 0
// when every check holds.
#include <reent.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "loopback.hpp"
#include "panservo_robot.h"
#include "reference_states.hpp"

namespace {
int g_mallocs = 0;
bool g_counting = false;
}  // namespace

// Every way into newlib's allocator (-Wl,--wrap=...): operator new, malloc, printf's buffers.
extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __real__malloc_r(_reent*, std::size_t);
void* __real__calloc_r(_reent*, std::size_t, std::size_t);
void* __real__realloc_r(_reent*, void*, std::size_t);
void* __wrap_malloc(std::size_t n) {
  g_mallocs += g_counting;
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t s) {
  g_mallocs += g_counting;
  return __real_calloc(n, s);
}
void* __wrap_realloc(void* p, std::size_t n) {
  g_mallocs += g_counting;
  return __real_realloc(p, n);
}
void* __wrap__malloc_r(_reent* r, std::size_t n) {
  g_mallocs += g_counting;
  return __real__malloc_r(r, n);
}
void* __wrap__calloc_r(_reent* r, std::size_t n, std::size_t s) {
  g_mallocs += g_counting;
  return __real__calloc_r(r, n, s);
}
void* __wrap__realloc_r(_reent* r, void* p, std::size_t n) {
  g_mallocs += g_counting;
  return __real__realloc_r(r, p, n);
}
}

namespace {

using namespace panservo;
using test::HostSide;
using test::Loopback;

int g_failed = 0;

void check(bool ok, const char* what) {
  std::printf("%s %s\n", ok ? "ok" : "FAILED", what);
  g_failed += !ok;
}

// SysTick on the processor clock, counting down from 2^24 - 1.
volatile std::uint32_t& reg(std::uint32_t a) {
  return *reinterpret_cast<volatile std::uint32_t*>(a);
}
void systick_start() {
  reg(0xE000E010) = 0;
  reg(0xE000E014) = 0xFFFFFF;
  reg(0xE000E018) = 0;
  reg(0xE000E010) = 5;  // enable, processor clock
}
std::uint32_t systick_elapsed(std::uint32_t from) {
  return (from - reg(0xE000E018)) & 0xFFFFFF;
}

// Host mode then onboard, as tests/robot/robot_test.cpp's NoHeapAfterConstruction.
void links() {
  for (const bool onboard : {false, true}) {
    robot::RobotConfig c = robot::RobotConfig::defaults();
    c.link.onboard = onboard;
    Loopback lb(c);
    HostSide host(c);
    test::Twin twin(c);
    g_mallocs = 0;
    g_counting = true;
    test::run(lb, host, 0.6);
    lb.host.hello();
    for (int i = 0; i < 1600; ++i) {
      if (i == 800) {
        ControllerConfig k = lb.robot.params();
        k.gains.k1 = 4.0;
        lb.host.send(serial::to_wire(k));
        k.gains.k1 = -1;
        lb.host.send(serial::to_wire(k));
        const std::uint8_t garbage[] = {1, 2, 3, 0, 9, 0, 0, 0xff, 0x42, 0};
        lb.host.send_raw(garbage, sizeof garbage);
      }
      test::run(lb, host, test::kPeriod);
      if (onboard) twin.check(lb.robot);
    }
    host.answer = false;
    test::run(lb, host, 2.0);  // the watchdog, then the session's end
    g_counting = false;
    const BodyState x = lb.hw.state();
    const double d = std::hypot(x.p1, x.p2 + 2.0);
    std::printf(
        "%s: %d allocations after construction, %lu steps, %lu commands, %lu telemetry, "
        "k1 %g, camera %.4f m from the goal at t = %.1f s, %d of %d ticks bit-identical\n",
        onboard ? "onboard" : "host mode", g_mallocs,
        static_cast<unsigned long>(lb.robot.stats().steps),
        static_cast<unsigned long>(lb.robot.link_stats().commands),
        static_cast<unsigned long>(lb.robot.link_stats().telemetry), lb.robot.params().gains.k1, d,
        lb.clock.t, twin.same, twin.ticks);
    check(g_mallocs == 0, "no allocation after construction");
    check(host.bad == 0, "every frame decoded");
    check(lb.robot.params().gains.k1 == 4.0, "PARAMS accepted");
    check(lb.robot.link_stats().params_rejected == 1, "PARAMS out of range refused");
    check(lb.robot.braking_for_watchdog() || onboard, "the watchdog brakes");
    check(d < 0.05, "at the goal");
    if (onboard) check(twin.same == twin.ticks && twin.ticks > 0, "onboard commands bit-identical");
  }
}

void instructions() {
  // Calibration: a loop of two instructions (subs, bne) a turn.
  std::uint32_t n = 1000000;
  systick_start();
  std::uint32_t t0 = reg(0xE000E018);
  __asm volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n));
  const std::uint32_t cal = systick_elapsed(t0);
  const int evals = 2000;
  systick_start();
  t0 = reg(0xE000E018);
  const double sum = test::run_evaluations(evals);
  const std::uint32_t ticks = systick_elapsed(t0);
  if (cal == 0) {
    std::printf("instructions: SysTick did not count (run qemu with -icount shift=0)\n");
    return;
  }
  std::printf(
      "instructions: %.0f per controller evaluation (%u ticks for %d, %u for 2000000 "
      "calibration instructions; checksum %g)\n",
      2e6 * ticks / cal / evals, static_cast<unsigned>(ticks), evals, static_cast<unsigned>(cal),
      sum);
}

}  // namespace

extern "C" int firmware_main() {
  const int lines = test::print_reference();
  std::printf("lines %d\n", lines);
  std::printf("RAM: a Robot is %u bytes (the C API's storage %u bytes, aligned to %u)\n",
              static_cast<unsigned>(sizeof(robot::Robot)),
              static_cast<unsigned>(panservo_robot_size()),
              static_cast<unsigned>(panservo_robot_align()));
  links();
  instructions();
  std::printf("firmware test: %s\n", g_failed ? "FAILED" : "passed");
  return g_failed ? 1 : 0;
}
