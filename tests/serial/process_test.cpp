// panservo emulate and panservo link as real processes on the two ends of a pseudo-terminal
// cable made here with openpty(): closed loop, link loss and reconnection, the robot's
// watchdog, onboard mode with PARAMS, a kill -9 during a trace, and the replay back-end.
#include <gtest/gtest.h>

#include <errno.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "common/children.hpp"
#include "common/process.hpp"
#include "common/small_fs.hpp"
#include "pty_cable.hpp"

extern char** environ;

namespace {

using panservo::test::Clock;
using panservo::test::count;
using panservo::test::Csv;
using panservo::test::kill9;
using panservo::test::last_row;
using panservo::test::Proc;
using panservo::test::read_csv;
using panservo::test::rows_written;
using panservo::test::slurp;
using panservo::test::spawn_program;
using panservo::test::stop;
using panservo::test::wait_exit;
using panservo::test::wait_for_output;
using panservo::test::wait_until;
const std::string kBin = std::string(PANSERVO_BINARY_DIR) + "/panservo";
const std::string kDefaultScene = std::string(PANSERVO_SOURCE_DIR) + "/assets/scenes/default.toml";

std::string tmp(const std::string& name) {
  return ::testing::TempDir() + "serial_" + std::to_string(::getpid()) + "_" + name;
}

// `panservo ARGS` of this build.
Proc spawn(std::vector<std::string> args, const std::string& out) {
  args.insert(args.begin(), kBin);
  return spawn_program(args, out);
}

// Waits until the emulator serves its port (it prints its settings line once the port is open).
bool wait_ready(const Proc& emu) {
  return wait_for_output(emu, " control\n");
}

void sleep_s(double s) {
  std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

// t of the last complete row of a trace being written, or -1.
double last_row_t(const std::string& path) {
  const std::string text = slurp(path);
  const auto end = text.rfind('\n');
  if (end == std::string::npos || end == 0) return -1;
  const auto begin = text.rfind('\n', end - 1);
  const std::string row = text.substr(begin == std::string::npos ? 0 : begin + 1, end);
  return row.empty() || !(std::isdigit(row[0]) || row[0] == '-') ? -1 : std::atof(row.c_str());
}

// emulate on one end of `cable`, then link (600 s, writing `trace`) on the other until it says
// "link up"; logs NAME_emu.log and NAME_link.log. False when either did not get there.
bool start_linked(panservo::test::PtyCable& cable, const std::string& name,
                  const std::string& trace, Proc& emu, Proc& link) {
  emu = spawn({"emulate", "--port", cable.a()}, tmp(name + "_emu.log"));
  if (!wait_ready(emu)) return false;
  link = spawn({"link", "--robot", "serial:" + cable.b(), "--duration", "600", "--trace", trace},
               tmp(name + "_link.log"));
  return wait_for_output(link, "link up");
}

double goal_distance(const Csv& c, std::size_t r) {
  return std::hypot(c.at(r, "p1") - 0.0, c.at(r, "p2") + 2.0);  // default scene goal (0, -2)
}

}  // namespace

// A test that stops half-way (a failed ASSERT returns) leaves no process running: Proc's
// destructor ends its child, with SIGKILL when SIGTERM is ignored, and reaps it.
TEST(Process, ChildrenAreEndedWhateverHappens) {
  pid_t emu_pid = -1, stubborn_pid = -1;
  Clock::time_point t0;
  {
    panservo::test::PtyCable cable;
    Proc emu = spawn({"emulate", "--port", cable.a()}, tmp("end_emu.log"));
    ASSERT_TRUE(wait_ready(emu)) << slurp(emu.out);
    emu_pid = emu.pid;
    Proc stubborn = spawn_program(
        {"/bin/sh", "-c", "trap '' TERM; echo ignoring; while :; do sleep 0.05; done"},
        tmp("end_sh.log"));
    stubborn_pid = stubborn.pid;
    ASSERT_GT(stubborn_pid, 0);
    ASSERT_TRUE(wait_for_output(stubborn, "ignoring"));
    ASSERT_EQ(kill(emu_pid, 0), 0);
    ASSERT_EQ(kill(stubborn_pid, 0), 0);
    t0 = Clock::now();
  }  // the test's scope ends here, as when an ASSERT fails
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  errno = 0;
  EXPECT_EQ(kill(emu_pid, 0), -1);  // gone and reaped: no such process, not even a zombie
  EXPECT_EQ(errno, ESRCH);
  errno = 0;
  EXPECT_EQ(kill(stubborn_pid, 0), -1);
  EXPECT_EQ(errno, ESRCH);
  EXPECT_LT(took, 30);
  std::printf("children ended in %.2f s (SIGTERM ignored: SIGKILL after 3 s)\n", took);
}

TEST(Process, ClosedLoopConvergesOverTheLink) {
  panservo::test::PtyCable cable;
  Proc emu =
      spawn({"emulate", "--port", cable.a(), "--trace", tmp("cl_emu.csv")}, tmp("cl_emu.log"));
  ASSERT_TRUE(wait_ready(emu)) << slurp(emu.out);
  Proc link = spawn({"link", "--robot", "serial:" + cable.b() + "@115200", "--duration", "6",
                     "--trace", tmp("cl_link.csv")},
                    tmp("cl_link.log"));
  ASSERT_EQ(wait_exit(link, 15), 0) << slurp(link.out);
  EXPECT_EQ(stop(emu), 0) << slurp(emu.out);
  const Csv l = read_csv(tmp("cl_link.csv")), e = read_csv(tmp("cl_emu.csv"));
  ASSERT_GT(l.rows.size(), 400u);
  const std::size_t last = l.rows.size() - 1;
  EXPECT_EQ(l.at(last, "link_up"), 1);
  EXPECT_LT(l.at(last, "phi"), 0.01);  // the ideal closed loop: 0.0007 at 6 s
  EXPECT_EQ(l.at(last, "crc_errors"), 0);
  EXPECT_GT(l.at(last, "meas_rate_hz"), 0);  // 200 Hz when the machine keeps up: printed
  EXPECT_GT(l.at(last, "rtt_ms"), 0);
  // The simulated robot's true position, not the host's estimate.
  EXPECT_LT(goal_distance(e, e.rows.size() - 1), 0.05);
  EXPECT_LT(goal_distance(l, last), 0.05);
  std::printf(
      "closed loop: true camera error %.4f m, phi %.5f, %.0f measurements/s, rtt %.2f ms, "
      "latency %.0f us\n",
      goal_distance(e, e.rows.size() - 1), l.at(last, "phi"), l.at(last, "meas_rate_hz"),
      l.at(last, "rtt_ms"), l.at(last, "cmd_latency_us"));
}

// The loop keeps up at 500 Hz (docs/performance.md, "Serial link"): 921600 baud, since 500
// MEASUREMENTs a second do not fit in 115200 (docs/protocol.md). What the link guarantees is
// asserted relative to what the emulator really did (on a loaded machine the emulator itself
// falls behind 500 Hz, and a stall of 100 ms is a link loss, as it should be): the pty loses
// nothing, so every COMMAND the host wrote reached the robot, and the host heard the robot at
// the rate the robot sent. The rates, losses and latency figures are printed: the machine is
// shared.
TEST(Process, KeepsUpAt500Hz) {
  panservo::test::PtyCable cable;
  Proc emu = spawn({"emulate", "--port", cable.a(), "--baud", "921600", "--rate", "500"},
                   tmp("fast_emu.log"));
  ASSERT_TRUE(wait_ready(emu)) << slurp(emu.out);
  Proc link = spawn({"link", "--robot", "serial:" + cable.b() + "@921600", "--set",
                     "link.period=0.002", "--duration", "4", "--trace", tmp("fast_link.csv")},
                    tmp("fast_link.log"));
  ASSERT_EQ(wait_exit(link, 60), 0) << slurp(link.out);
  EXPECT_EQ(stop(emu), 0) << slurp(emu.out);
  const std::string log = slurp(link.out), elog = slurp(emu.out);
  const Csv l = read_csv(tmp("fast_link.csv"));
  ASSERT_GT(l.rows.size(), 100u);
  const std::size_t last = l.rows.size() - 1;
  EXPECT_EQ(l.at(last, "crc_errors"), 0);
  // Mean rates over the run after the first second (the rates are per 0.5 s window).
  double meas = 0, cmd = 0;
  int n = 0;
  for (std::size_t r = 0; r < l.rows.size(); ++r) {
    if (l.at(r, "t") < 1.0) continue;
    meas += l.at(r, "meas_rate_hz");
    cmd += l.at(r, "cmd_rate_hz");
    ++n;
  }
  ASSERT_GT(n, 0);
  meas /= n;
  cmd /= n;
  const auto at = log.find("link latency:");
  ASSERT_NE(at, std::string::npos) << log;
  unsigned long long commands = 0, superseded = 0;
  double p50 = 0, p99 = 0, max = 0;
  ASSERT_EQ(std::sscanf(log.c_str() + at,
                        "link latency: %llu commands | measurement arrival -> command written: "
                        "p50 %lf us, p99 %lf us, max %lf us | measurements superseded %llu",
                        &commands, &p50, &p99, &max, &superseded),
            5)
      << log.substr(at);
  // What the emulator did: its run time, the commands it received, the measurements it sent.
  const auto done = elog.find("emulate: done at t=");
  ASSERT_NE(done, std::string::npos) << elog;
  double emu_time = 0;
  unsigned long long received = 0, stale = 0, sent = 0;
  ASSERT_EQ(std::sscanf(elog.c_str() + done,
                        "emulate: done at t=%lf | commands %llu (stale %llu) | measurements %llu",
                        &emu_time, &received, &stale, &sent),
            4)
      << elog.substr(done);
  ASSERT_GT(emu_time, 0);
  const double sent_rate = sent / emu_time;
  // The host heard the robot at the robot's own rate (not a fraction of it).
  EXPECT_GT(meas, 0.8 * sent_rate) << elog;
  // Every command the host wrote arrived (the one more is the safe command at the end).
  EXPECT_GE(received, commands) << elog;
  EXPECT_LE(received, commands + 2) << elog;
  EXPECT_GT(commands, 0u);
  EXPECT_LE(l.at(last, "dropped_seq"), 3 + sent / 100.0);
  std::printf(
      "500 Hz: the emulator sent %.0f measurements/s; the host heard %.0f/s, answered %.0f/s; "
      "latency p50 %.0f us, p99 %.0f us, max %.0f us over %llu commands; %llu superseded, %llu "
      "stale at the robot; link lost %.0f times; dropped seq %.0f\n",
      sent_rate, meas, cmd, p50, p99, max, commands, superseded, stale, l.at(last, "link_lost"),
      l.at(last, "dropped_seq"));
}

// The link's own duration would race the emulators' start-up on a loaded machine: the link runs
// until the test has seen what it waits for, then SIGTERM ends it (exit 0, trace complete).
TEST(Process, LinkLostAndReconnected) {
  panservo::test::PtyCable cable;
  const std::string trace = tmp("ll_link.csv");
  Proc emu, link;
  ASSERT_TRUE(start_linked(cable, "ll", trace, emu, link)) << slurp(emu.out) << slurp(link.out);
  const int rows_up = rows_written(trace);
  ASSERT_TRUE(wait_until([&] { return rows_written(trace) >= rows_up + 50; })) << slurp(link.out);
  kill9(emu);  // the robot's program dies mid-run
  ASSERT_TRUE(wait_for_output(link, "link lost at")) << slurp(link.out);
  // Down until the command meter (0.5 s windows) shows that no command goes out.
  ASSERT_TRUE(wait_until([&] {
    const auto r = last_row(trace);
    return r.count("link_up") && r.at("link_up") == 0 && r.at("cmd_rate_hz") == 0;
  })) << slurp(link.out);
  Proc emu2 = spawn({"emulate", "--port", cable.a()}, tmp("ll_emu2.log"));
  ASSERT_TRUE(wait_for_output(link, "link up", 2)) << slurp(link.out);
  const int rows_back = rows_written(trace);
  ASSERT_TRUE(wait_until([&] { return rows_written(trace) >= rows_back + 50; }));
  EXPECT_EQ(stop(link), 143) << slurp(link.out);  // SIGTERM, the trace whole
  EXPECT_EQ(stop(emu2), 0);
  const std::string log = slurp(link.out);
  EXPECT_EQ(count(log, "link lost at"), 1) << log;
  EXPECT_EQ(count(log, "link up"), 2) << log;
  EXPECT_NE(slurp(emu2.out).find("host session opened"), std::string::npos);

  const Csv c = read_csv(tmp("ll_link.csv"));
  double t_last_ok = -1, t_lost = -1, t_back = -1;
  bool commands_stopped = false;
  for (std::size_t r = 0; r < c.rows.size(); ++r) {
    const bool up = c.at(r, "link_up") == 1;
    if (t_lost < 0 && up && c.at(r, "valid") == 1) t_last_ok = c.at(r, "t");
    if (t_lost < 0 && !up && t_last_ok > 0) t_lost = c.at(r, "t");
    if (t_lost > 0 && t_back < 0 && !up) {
      commands_stopped |= c.at(r, "cmd_rate_hz") == 0;
      EXPECT_EQ(c.at(r, "estop"), 0);  // the host's own flag; the robot was told by ESTOP
      EXPECT_EQ(c.at(r, "v1"), 0);     // the safe command, and it is not sent
    }
    if (t_lost > 0 && t_back < 0 && up) t_back = c.at(r, "t");
  }
  ASSERT_GT(t_lost, 0);
  // The 100 ms timeout counts on the host's clock from the last measurement: never sooner.
  EXPECT_GT(t_lost - t_last_ok, 0.05);
  EXPECT_TRUE(commands_stopped);
  ASSERT_GT(t_back, t_lost);
  EXPECT_EQ(c.at(c.rows.size() - 1, "link_up"), 1);
  EXPECT_EQ(c.at(c.rows.size() - 1, "link_lost"), 1);
  std::printf("link loss: noticed %.0f ms after the last measurement; down %.2f s\n",
              (t_lost - t_last_ok) * 1e3, t_back - t_lost);
}

// link's exit statuses (README.md, as for sim and render): a link that never came up (a silent
// peer, or one that sends only garbage) or a port that failed mid-run and stayed closed is a
// runtime failure (1), not 0 with "0 measurements/s"; SIGINT and SIGTERM are 130 and 143.
TEST(Process, LinkStatusesSayWhatHappened) {
  {
    panservo::test::Pty silent = panservo::test::open_pty();
    Proc link = spawn({"link", "--robot", "serial:" + silent.path, "--duration", "1"},
                      tmp("st_silent.log"));
    EXPECT_EQ(wait_exit(link, 60), 1) << slurp(link.out);
    EXPECT_NE(slurp(link.out).find("the link never came up in"), std::string::npos)
        << slurp(link.out);
    panservo::test::close_pty(silent);
  }
  {
    panservo::test::Pty noisy = panservo::test::open_pty();
    std::atomic<bool> done{false};
    std::thread garbage([&] {
      std::uint32_t x = 12345;
      unsigned char b[64];
      while (!done) {
        for (unsigned char& c : b)
          c = static_cast<unsigned char>((x = x * 1664525u + 1013904223u) >> 24);
        (void)!::write(noisy.master, b, sizeof b);
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    });
    Proc link =
        spawn({"link", "--robot", "serial:" + noisy.path, "--duration", "1"}, tmp("st_noisy.log"));
    EXPECT_EQ(wait_exit(link, 60), 1) << slurp(link.out);
    done = true;
    garbage.join();
    EXPECT_NE(slurp(link.out).find("the link never came up in"), std::string::npos)
        << slurp(link.out);
    panservo::test::close_pty(noisy);
  }
  for (const int sig : {SIGINT, SIGTERM}) {
    panservo::test::PtyCable cable;
    Proc emu = spawn({"emulate", "--port", cable.a()}, tmp("st_sig_emu.log"));
    ASSERT_TRUE(wait_ready(emu)) << slurp(emu.out);
    Proc link = spawn({"link", "--robot", "serial:" + cable.b(), "--duration", "600"},
                      tmp("st_sig_link.log"));
    ASSERT_TRUE(wait_for_output(link, "link up")) << slurp(link.out);
    kill(link.pid, sig);
    EXPECT_EQ(wait_exit(link, 60), 128 + sig) << slurp(link.out);
    EXPECT_NE(slurp(link.out).find("interrupted at t ="), std::string::npos) << slurp(link.out);
  }
  {
    // The line cut: socat, the cable, ends; its pseudo-terminals and their names go, so the
    // port fails (end of file) and cannot reopen.
    const std::string robot = tmp("st_cut_robot"), host = tmp("st_cut_host");
    Proc cable = spawn_program(
        {"/usr/bin/socat", "pty,raw,echo=0,link=" + robot, "pty,raw,echo=0,link=" + host},
        tmp("st_cut_socat.log"));
    ASSERT_TRUE(wait_until([&] {
      return std::filesystem::exists(robot) && std::filesystem::exists(host);
    })) << slurp(cable.out);
    Proc emu = spawn({"emulate", "--port", robot}, tmp("st_cut_emu.log"));
    ASSERT_TRUE(wait_ready(emu)) << slurp(emu.out);
    Proc link =
        spawn({"link", "--robot", "serial:" + host, "--duration", "4"}, tmp("st_cut_link.log"));
    ASSERT_TRUE(wait_for_output(link, "link up")) << slurp(link.out);
    stop(cable);
    EXPECT_EQ(wait_exit(link, 60), 1) << slurp(link.out);
    EXPECT_NE(slurp(link.out).find("the port failed during the run and did not reopen"),
              std::string::npos)
        << slurp(link.out);
  }
}

// The link on a loaded machine (docs/link.md, "A loaded host"): beside a CPU hog of twice the
// cores, a host that is itself stopped for 300 ms (SIGSTOP, longer than the 100 ms timeout)
// finds the robot's measurements waiting and keeps the link; a robot that really goes silent
// (SIGSTOP of the emulator) is still dropped within the timeout of its last measurement.
TEST(Process, AStarvedHostKeepsTheLinkASilentRobotLosesIt) {
  std::vector<Proc> hogs;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  for (unsigned i = 0; i < 2 * cores; ++i)
    hogs.push_back(spawn_program({"/bin/sh", "-c", "while :; do :; done"}, "/dev/null"));
  panservo::test::PtyCable cable;
  const std::string trace = tmp("starve_link.csv");
  Proc emu, link;
  ASSERT_TRUE(start_linked(cable, "starve", trace, emu, link)) << slurp(emu.out) << slurp(link.out);
  ASSERT_TRUE(wait_until([&] { return rows_written(trace) >= 100; })) << slurp(link.out);
  for (int i = 0; i < 5; ++i) {
    kill(link.pid, SIGSTOP);
    sleep_s(0.3);
    kill(link.pid, SIGCONT);
    const int rows = rows_written(trace);
    ASSERT_TRUE(wait_until([&] { return rows_written(trace) >= rows + 50; })) << slurp(link.out);
  }
  EXPECT_EQ(count(slurp(link.out), "link lost at"), 0) << slurp(link.out);
  // Now the robot goes silent.
  kill(emu.pid, SIGSTOP);
  ASSERT_TRUE(wait_for_output(link, "link lost at")) << slurp(link.out);
  kill(emu.pid, SIGCONT);
  EXPECT_EQ(stop(link), 143);
  const std::string log = slurp(link.out);
  const auto at = log.find("no measurement for ");
  ASSERT_NE(at, std::string::npos) << log;
  const double silent_ms = std::atof(log.c_str() + at + 19);
  // The timeout (100 ms), judged at the first look after it: at most a poll or two later even
  // on this loaded machine, never before.
  EXPECT_GE(silent_ms, 100) << log;
  EXPECT_LT(silent_ms, 100 + 150) << log;
  std::printf("starved host: 5 stops of 300 ms, no link lost; silent robot dropped after %.0f ms\n",
              silent_ms);
}

// Commands that reach the robot too late to be applied are a link fault (docs/link.md, "Link
// faults"): with a watchdog of 1 ns every command arrives stale, the robot brakes and says so in
// its heartbeats, and link says LINK FAULT and exits 1 although the link itself stayed up.
TEST(Process, StaleCommandsAreALinkFault) {
  panservo::test::PtyCable cable;
  Proc emu = spawn({"emulate", "--port", cable.a(), "--watchdog", "1e-9"}, tmp("fault_emu.log"));
  ASSERT_TRUE(wait_ready(emu)) << slurp(emu.out);
  Proc link =
      spawn({"link", "--robot", "serial:" + cable.b(), "--duration", "3"}, tmp("fault_link.log"));
  EXPECT_EQ(wait_exit(link, 60), 1) << slurp(link.out);
  EXPECT_EQ(stop(emu), 0) << slurp(emu.out);
  const std::string out = slurp(link.out);
  EXPECT_NE(out.find("LINK FAULT at t="), std::string::npos) << out;
  EXPECT_NE(out.find("the robot applies none of the commands sent"), std::string::npos) << out;
  EXPECT_NE(out.find("link faults 1"), std::string::npos) << out;
}

// A full disk (the kernel's /dev/full: every write fails with ENOSPC) under emulate --trace:
// a clear message and exit 1, not a trace cut short with exit 0.
TEST(Process, EmulateTraceOnAFullDiskFailsClearly) {
  panservo::test::PtyCable cable;
  Proc emu = spawn({"emulate", "--port", cable.a(), "--trace", "/dev/full", "--duration", "30"},
                   tmp("full_emu.log"));
  EXPECT_EQ(wait_exit(emu, 60), 1) << slurp(emu.out);
  const std::string out = slurp(emu.out);
  EXPECT_NE(out.find("writing the trace /dev/full failed: No space left on device"),
            std::string::npos)
      << out;
}

// render --video into a folder too small for the video (a 256 KiB tmpfs, mounted by the test
// when it may): exit 1 naming the video, not "wrote ... video" with a cut file.
TEST(Process, RenderVideoOnAFullDiskFailsClearly) {
  const panservo::test::SmallFs fs(tmp("small_fs"), "256k");
  if (!fs.mounted()) GTEST_SKIP() << fs.kWhyNot;
  const std::string& dir = fs.dir();
  Proc r = spawn({"render", "--scene", kDefaultScene, "--duration", "3", "--fps", "30", "--size",
                  "640x360", "--out", tmp("small_fs_frames"), "--video", dir + "/run.avi"},
                 tmp("full_render.log"));
  EXPECT_EQ(wait_exit(r, 300), 1) << slurp(r.out);
  const std::string out = slurp(r.out);
  EXPECT_NE(out.find("the video " + dir + "/run.avi was not written whole"), std::string::npos)
      << out;
  EXPECT_EQ(out.find("panservo render: video "), std::string::npos) << out;
}

// The robot's watchdog, in the emulator's own clock and trace: it brakes when the last valid
// command is 200 ms old, never before. How soon after the kill that is depends on the
// machine, and is printed.
TEST(Process, WatchdogBrakesWhenTheHostGoesSilent) {
  panservo::test::PtyCable cable;
  const std::string trace = tmp("wd_emu.csv");
  Proc emu = spawn({"emulate", "--port", cable.a(), "--trace", trace}, tmp("wd_emu.log"));
  ASSERT_TRUE(wait_ready(emu)) << slurp(emu.out);
  Proc link =
      spawn({"link", "--robot", "serial:" + cable.b(), "--duration", "600"}, tmp("wd_link.log"));
  // Driven by the host and moving.
  ASSERT_TRUE(wait_until([&] {
    const auto r = last_row(trace);
    return r.count("u1") && r.at("session") == 1 && r.at("watchdog") == 0 && r.at("u1") > 0.1;
  })) << slurp(emu.out);
  kill9(link);  // no goodbye: the robot must notice by itself
  // Until it said so and braked to a stop (tau 0.25 s).
  ASSERT_TRUE(wait_for_output(emu, "watchdog:")) << slurp(emu.out);
  ASSERT_TRUE(wait_until([&] {
    const auto r = last_row(trace);
    return r.count("u1") && r.at("brake") == 1 && std::abs(r.at("u1")) < 0.02 &&
           std::abs(r.at("alphadot")) < 0.02;
  })) << slurp(emu.out);
  EXPECT_EQ(stop(emu), 0);
  const Csv c = read_csv(trace);
  ASSERT_GT(c.rows.size(), 20u);
  // The first row under the host's commands, then the first one braking for the watchdog.
  std::size_t driven = 0, wd = 0;
  while (driven < c.rows.size() && c.at(driven, "watchdog") != 0) ++driven;
  ASSERT_LT(driven, c.rows.size());
  for (wd = driven; wd < c.rows.size() && c.at(wd, "watchdog") == 0; ++wd) {
    // Each row follows a check of the watchdog at most one control step (<= 10 ms) earlier.
    EXPECT_LE(c.at(wd, "cmd_age"), 0.2 + 0.01) << "row " << wd;
  }
  ASSERT_LT(wd, c.rows.size());
  ASSERT_GT(wd, driven);
  const double age_at_wd = c.at(wd, "cmd_age"), gap = c.at(wd, "t") - c.at(wd - 1, "t");
  const double u1_then = c.at(wd - 1, "u1");
  EXPECT_GT(u1_then, 0.1);    // moving when the host died
  EXPECT_GE(age_at_wd, 0.2);  // not before the 200 ms (the COMMANDs' expiry is 200 ms too)
  // ... and at the first check after them: at most a row gap and a control step later.
  EXPECT_LE(age_at_wd, 0.2 + gap + 0.01);
  const std::size_t last = c.rows.size() - 1;
  EXPECT_LT(std::abs(c.at(last, "u1")), 0.02);
  EXPECT_LT(std::abs(c.at(last, "alphadot")), 0.02);
  EXPECT_EQ(c.at(last, "brake"), 1);
  std::printf(
      "watchdog: braking when the last command was %.0f ms old (rows %.0f ms apart); u1 %.3f "
      "-> %.4f m/s\n",
      age_at_wd * 1e3, gap * 1e3, u1_then, c.at(last, "u1"));
}

TEST(Process, OnboardModeWithParams) {
  panservo::test::PtyCable cable;
  Proc emu = spawn({"emulate", "--port", cable.a(), "--onboard", "--trace", tmp("ob_emu.csv")},
                   tmp("ob_emu.log"));
  ASSERT_TRUE(wait_ready(emu)) << slurp(emu.out);
  Proc link = spawn({"link", "--robot", "serial:" + cable.b(), "--duration", "6", "--param-at",
                     "3:k1=4", "--trace", tmp("ob_link.csv")},
                    tmp("ob_link.log"));
  ASSERT_EQ(wait_exit(link, 15), 0) << slurp(link.out);
  EXPECT_EQ(stop(emu), 0);
  const std::string log = slurp(link.out), elog = slurp(emu.out);
  EXPECT_NE(log.find("onboard mode"), std::string::npos) << log;
  EXPECT_NE(log.find("accepted by the robot"), std::string::npos) << log;
  EXPECT_NE(elog.find("PARAMS accepted: k0=3 k1=4"), std::string::npos) << elog;
  const Csv l = read_csv(tmp("ob_link.csv")), e = read_csv(tmp("ob_emu.csv"));
  const std::size_t last = l.rows.size() - 1;
  EXPECT_EQ(l.at(last, "robot_in_control"), 1);
  EXPECT_EQ(l.at(last, "params_acked"), 1);
  EXPECT_EQ(l.at(last, "cmd_rate_hz"), 0);         // the host only monitors
  EXPECT_NEAR(l.at(last, "meas_rate_hz"), 50, 8);  // TELEMETRY at 50 Hz
  EXPECT_LT(goal_distance(e, e.rows.size() - 1), 0.05);
  // After the change the robot's own commands agree with the host's evaluation at k1 = 4.
  int n = 0, agree = 0;
  for (std::size_t r = 0; r < l.rows.size(); ++r) {
    if (l.at(r, "t") < 3.3) continue;
    if (std::isnan(l.at(r, "robot_v1")) || std::isnan(l.at(r, "phi"))) continue;
    ++n;
    agree += std::abs(l.at(r, "robot_v1") - l.at(r, "v1")) < 2e-3 + 1e-2 * std::abs(l.at(r, "v1"));
  }
  EXPECT_GT(n, 50);
  EXPECT_GT(agree, 0.9 * n);
}

TEST(Process, KillNineLosesAtMostTheLast100ms) {
  panservo::test::PtyCable cable;
  Proc emu = spawn({"emulate", "--port", cable.a()}, tmp("k9_emu.log"));
  ASSERT_TRUE(wait_ready(emu)) << slurp(emu.out);
  const std::string trace = tmp("k9_link.csv");
  Proc link =
      spawn({"link", "--robot", "serial:" + cable.b(), "--duration", "600", "--trace", trace},
            tmp("k9_link.log"));
  ASSERT_TRUE(wait_until([&] { return last_row_t(trace) >= 1.0; })) << slurp(link.out);
  // Where the trace clock starts on our clock: watching the file for half a second, the
  // smallest (now - last t on disk) is the offset plus at most one poll period, so the
  // staleness measured at the kill is an upper bound of the true loss.
  double offset = 1e9;
  for (int i = 0; i < 100; ++i) {
    const double t = last_row_t(trace);
    const double now = std::chrono::duration<double>(Clock::now() - link.started).count();
    if (t >= 0) offset = std::min(offset, now - t);
    sleep_s(0.005);
  }
  ASSERT_LT(offset, 1e8) << "no rows in " << trace;
  const double killed_at = std::chrono::duration<double>(Clock::now() - link.started).count();
  kill9(link);
  stop(emu);
  const Csv c = read_csv(trace);
  ASSERT_GT(c.rows.size(), 50u);
  const double t_last = c.at(c.rows.size() - 1, "t");
  const double lost = killed_at - offset - t_last;
  EXPECT_LT(lost, 0.1 + 0.02) << "trace ends at " << t_last << " s, killed at trace time "
                              << killed_at - offset;
  std::printf("kill -9: the trace lost the last %.3f s\n", lost);
}

TEST(Process, ReplayBackEndReadsATrace) {
  const std::string rec = tmp("rp_rec.csv"), out = tmp("rp_out.csv");
  // The ideal plant: its trace's y is exactly what the controller saw (a camera's held frames
  // are not in a trace).
  const std::string scene = PANSERVO_SOURCE_DIR "/tests/scenes/model_example.toml";
  Proc sim = spawn({"sim", "--scene", scene, "--set", "sim.duration=2", "--trace", rec},
                   tmp("rp_sim.log"));
  ASSERT_EQ(wait_exit(sim, 20), 0) << slurp(sim.out);
  Proc rp = spawn({"sim", "--scene", scene, "--robot", "replay:" + rec, "--set", "sim.duration=2",
                   "--trace", out},
                  tmp("rp_replay.log"));
  ASSERT_EQ(wait_exit(rp, 20), 0) << slurp(rp.out);
  const Csv a = read_csv(rec), b = read_csv(out);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t r = 0; r < a.rows.size(); r += 10) {
    EXPECT_NEAR(a.at(r, "p1"), b.at(r, "p1"), 1e-9);
    EXPECT_NEAR(a.at(r, "y2"), b.at(r, "y2"), 1e-9);
    EXPECT_NEAR(a.at(r, "v1"), b.at(r, "rec_v1"), 1e-9);
    EXPECT_NEAR(a.at(r, "v1"), b.at(r, "v1"), 1e-6);  // the controller, run again, agrees
  }
  Proc bad = spawn({"sim", "--robot", "replay:" + tmp("none.csv")}, tmp("rp_bad.log"));
  EXPECT_EQ(wait_exit(bad, 10), 2);
  EXPECT_NE(slurp(bad.out).find("cannot open the trace"), std::string::npos) << slurp(bad.out);
}

// Exit statuses (README.md): a mistake in the command or its input is 2, refused before any
// work, with a message that says what.
TEST(Process, BadInputIsRefusedClearly) {
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::string bad_trace = tmp("bad_trace.csv");
  std::ofstream(bad_trace) << "t,p1\n0,1\n";
  const Case cases[] = {
      {{"link", "--robot", "serial:/nonexistent/ttyUSB7", "--duration", "1"},
       "/nonexistent/ttyUSB7"},
      {{"link", "--robot", "serial:/dev/null@1234", "--duration", "1"}, "baud"},
      {{"link", "--robot", "serial:/dev/null", "--duration", "1"}, "not a terminal"},
      {{"link", "--robot", "box2d", "--duration", "1"}, "serial:PATH"},
      {{"link", "--robot", "serial:/dev/null", "--duration", "nan"}, "not a finite number"},
      {{"link", "--robot", "serial:/dev/null", "--duration", "1", "--param-at", "x"}, "T:KEY"},
      {{"emulate", "--port", "/nonexistent/ttyACM3"}, "/nonexistent/ttyACM3"},
      {{"emulate", "--port", "/dev/null"}, "not a terminal"},
      {{"emulate", "--port", "/dev/null", "--baud", "12345"}, "--baud 12345"},
      {{"emulate", "--port", "/dev/null", "--rate", "nan"}, "not a finite number"},
      {{"emulate", "--port", "/dev/null", "--rate", "inf"}, "not a finite number"},
      {{"emulate", "--port", "/dev/null", "--watchdog", "nan"}, "not a finite number"},
      {{"emulate", "--port", "/dev/null", "--watchdog", "-1"}, "outside"},
      {{"emulate", "--port", "/dev/null", "--duration", "nan"}, "not a finite number"},
      {{"sim", "--robot", "serial:/dev/null"}, "not a terminal"},
      {{"sim", "--robot", "serial:/nonexistent/ttyUSB7"}, "/nonexistent/ttyUSB7"},
      {{"sim", "--robot", "replay:" + tmp("none.csv")}, "cannot open the trace"},
      {{"sim", "--robot", "replay:" + bad_trace}, "not a panservo trace"},
      {{"sim", "--robot", "replay:"}, "needs a trace"},
  };
  int n = 0;
  for (const Case& c : cases) {
    Proc p = spawn(c.args, tmp("bad" + std::to_string(n++) + ".log"));
    const auto t0 = Clock::now();
    std::string cmd;
    for (const std::string& a : c.args) cmd += " " + a;
    EXPECT_EQ(wait_exit(p, 20), 2) << cmd << "\n" << slurp(p.out);
    EXPECT_NE(slurp(p.out).find(c.says), std::string::npos) << cmd << "\n" << slurp(p.out);
    // Refused before any work: not after sim.duration of wall time.
    EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 10) << cmd;
  }
}

// Malformed traces given to the replay back-end: each refused with exit 2 and its line.
TEST(Process, MalformedReplayFilesExitTwo) {
  const std::string scene = PANSERVO_SOURCE_DIR "/tests/scenes/model_example.toml";
  const std::string rec = tmp("mr_rec.csv");
  Proc sim = spawn({"sim", "--scene", scene, "--set", "sim.duration=0.1", "--trace", rec},
                   tmp("mr_sim.log"));
  ASSERT_EQ(wait_exit(sim, 20), 0) << slurp(sim.out);
  const std::string good = slurp(rec);
  const auto first_row = good.find('\n') + 1, second_row = good.find('\n', first_row) + 1;
  const std::string header = good.substr(0, first_row);
  struct Case {
    std::string text, says;
  };
  const Case cases[] = {
      {"", "not a panservo trace"},
      {"x,y\n1,2\n", "not a panservo trace"},
      {header, "at least two rows"},
      {header + good.substr(first_row, second_row - first_row), "at least two rows"},
      {header + "1,2,3\n" + good.substr(first_row), ":2: 3 columns"},
      {good + good.substr(first_row, second_row - first_row), "time goes backwards"},
      {header + std::string("abc") + good.substr(first_row + 1), "is not a number"},
  };
  int n = 0;
  for (const Case& c : cases) {
    const std::string path = tmp("mr_bad" + std::to_string(n) + ".csv");
    std::ofstream(path, std::ios::binary) << c.text;
    Proc p = spawn({"sim", "--scene", scene, "--robot", "replay:" + path},
                   tmp("mr_bad" + std::to_string(n++) + ".log"));
    EXPECT_EQ(wait_exit(p, 20), 2) << path << "\n" << slurp(p.out);
    EXPECT_NE(slurp(p.out).find(c.says), std::string::npos) << path << "\n" << slurp(p.out);
  }
}
