// panservo emulate and panservo link as real processes on the two ends of a pseudo-terminal
// cable made here with openpty(): closed loop, link loss and reconnection, the robot's
// watchdog, onboard mode with PARAMS, a kill -9 during a trace, and the replay back-end.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/process.hpp"
#include "pty_cable.hpp"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;
const std::string kBin = std::string(PANSERVO_BINARY_DIR) + "/panservo";

std::string tmp(const std::string& name) {
  return ::testing::TempDir() + "serial_" + std::to_string(::getpid()) + "_" + name;
}

struct Proc {
  pid_t pid = -1;
  std::string out;  // stdout and stderr
  Clock::time_point started;
};

Proc spawn(std::vector<std::string> args, const std::string& out) {
  args.insert(args.begin(), kBin);
  Proc p;
  p.out = out;
  p.started = Clock::now();
  p.pid = panservo::test::spawn_process(args, out);
  return p;
}

// Exit status, or -1 when it had to be killed after `timeout` seconds.
int wait_exit(Proc& p, double timeout) {
  const auto until = Clock::now() + std::chrono::duration<double>(timeout);
  int st = 0;
  while (Clock::now() < until) {
    if (waitpid(p.pid, &st, WNOHANG) == p.pid) {
      p.pid = -1;
      return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(p.pid, SIGKILL);
  waitpid(p.pid, &st, 0);
  p.pid = -1;
  return -1;
}

void kill9(Proc& p) {
  kill(p.pid, SIGKILL);
  int st;
  waitpid(p.pid, &st, 0);
  p.pid = -1;
}

int stop(Proc& p) {
  kill(p.pid, SIGTERM);
  return wait_exit(p, 3);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int count(const std::string& hay, const std::string& needle) {
  int n = 0;
  for (auto at = hay.find(needle); at != std::string::npos; at = hay.find(needle, at + 1)) ++n;
  return n;
}

struct Csv {
  std::vector<std::string> head;
  std::vector<std::vector<double>> rows;
  bool cut = false;  // the last line had no newline
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double at(std::size_t r, const std::string& name) const { return rows[r][col(name)]; }
};

Csv read_csv(const std::string& path) {
  Csv c;
  const std::string all = slurp(path);
  std::istringstream in(all);
  std::string line;
  std::getline(in, line);
  std::istringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) c.head.push_back(h);
  c.cut = !all.empty() && all.back() != '\n';
  while (std::getline(in, line)) {
    if (in.eof() && c.cut) break;
    std::vector<double> row;
    std::istringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      row.push_back(end == cell.c_str() ? std::nan("") : v);
    }
    EXPECT_EQ(row.size(), c.head.size()) << path << ": " << line;
    c.rows.push_back(row);
  }
  return c;
}

void sleep_s(double s) {
  std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

double goal_distance(const Csv& c, std::size_t r) {
  return std::hypot(c.at(r, "p1") - 0.0, c.at(r, "p2") + 2.0);  // default scene goal (0, -2)
}

}  // namespace

TEST(Process, ClosedLoopConvergesOverTheLink) {
  panservo::test::PtyCable cable;
  Proc emu =
      spawn({"emulate", "--port", cable.a(), "--trace", tmp("cl_emu.csv")}, tmp("cl_emu.log"));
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
  EXPECT_NEAR(l.at(last, "meas_rate_hz"), 200, 20);
  EXPECT_GT(l.at(last, "rtt_ms"), 0);
  // The simulated robot's true position, not the host's estimate.
  EXPECT_LT(goal_distance(e, e.rows.size() - 1), 0.05);
  EXPECT_LT(goal_distance(l, last), 0.05);
  std::printf("closed loop: true camera error %.4f m, phi %.5f, rtt %.2f ms, latency %.0f us\n",
              goal_distance(e, e.rows.size() - 1), l.at(last, "phi"), l.at(last, "rtt_ms"),
              l.at(last, "cmd_latency_us"));
}

// The loop keeps up at 500 Hz (docs/performance.md, "Serial link"): 921600 baud, since 500
// MEASUREMENTs a second do not fit in 115200 (docs/protocol.md). What the host guarantees is
// asserted relative to what the emulator really sent (on a loaded machine the emulator itself
// falls behind 500 Hz); the rates and latency figures are printed: the machine is shared.
TEST(Process, KeepsUpAt500Hz) {
  panservo::test::PtyCable cable;
  Proc emu = spawn({"emulate", "--port", cable.a(), "--baud", "921600", "--rate", "500"},
                   tmp("fast_emu.log"));
  Proc link = spawn({"link", "--robot", "serial:" + cable.b() + "@921600", "--set",
                     "link.period=0.002", "--duration", "4", "--trace", tmp("fast_link.csv")},
                    tmp("fast_link.log"));
  ASSERT_EQ(wait_exit(link, 15), 0) << slurp(link.out);
  EXPECT_EQ(stop(emu), 0) << slurp(emu.out);
  const std::string log = slurp(link.out);
  const Csv l = read_csv(tmp("fast_link.csv"));
  ASSERT_GT(l.rows.size(), 100u);
  const std::size_t last = l.rows.size() - 1;
  EXPECT_EQ(l.at(last, "link_up"), 1);
  EXPECT_EQ(l.at(last, "link_lost"), 0);
  EXPECT_EQ(l.at(last, "crc_errors"), 0);
  EXPECT_LE(l.at(last, "dropped_seq"), 3);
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
  EXPECT_GT(meas, 250);        // the link runs at the robot's rate, not a fraction of it
  EXPECT_GT(cmd, 0.9 * meas);  // nearly every measurement answered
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
  // Relative to the measurements the emulator sent: nearly each got its command.
  const std::string elog = slurp(emu.out);
  const auto ms = elog.find("| measurements ");
  ASSERT_NE(ms, std::string::npos) << elog;
  const unsigned long long sent = std::stoull(elog.substr(ms + 15));
  EXPECT_GT(sent, 1000u) << elog;
  EXPECT_GE(commands + superseded + 5, sent * 9 / 10) << elog;
  EXPECT_LT(superseded, commands / 10 + 5);
  std::printf(
      "500 Hz: %.0f measurements/s, %.0f commands/s; latency p50 %.0f us, p99 %.0f us, "
      "max %.0f us over %llu commands; %llu superseded\n",
      meas, cmd, p50, p99, max, commands, superseded);
}

TEST(Process, LinkLostAndReconnected) {
  panservo::test::PtyCable cable;
  Proc emu = spawn({"emulate", "--port", cable.a()}, tmp("ll_emu1.log"));
  Proc link = spawn(
      {"link", "--robot", "serial:" + cable.b(), "--duration", "5", "--trace", tmp("ll_link.csv")},
      tmp("ll_link.log"));
  sleep_s(1.5);
  kill9(emu);  // the robot's program dies mid-run
  sleep_s(1.5);
  Proc emu2 = spawn({"emulate", "--port", cable.a()}, tmp("ll_emu2.log"));
  ASSERT_EQ(wait_exit(link, 12), 0) << slurp(link.out);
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
  EXPECT_LT(t_lost - t_last_ok, 0.2) << "link loss noticed " << t_lost - t_last_ok << " s late";
  EXPECT_TRUE(commands_stopped);
  ASSERT_GT(t_back, t_lost);
  EXPECT_EQ(c.at(c.rows.size() - 1, "link_up"), 1);
  EXPECT_EQ(c.at(c.rows.size() - 1, "link_lost"), 1);
  std::printf("link loss: noticed %.0f ms after the last measurement; down %.2f s\n",
              (t_lost - t_last_ok) * 1e3, t_back - t_lost);
}

TEST(Process, WatchdogBrakesWhenTheHostGoesSilent) {
  panservo::test::PtyCable cable;
  Proc emu =
      spawn({"emulate", "--port", cable.a(), "--trace", tmp("wd_emu.csv")}, tmp("wd_emu.log"));
  Proc link =
      spawn({"link", "--robot", "serial:" + cable.b(), "--duration", "20"}, tmp("wd_link.log"));
  sleep_s(2.2);
  // When the host died, in the emulator's clock (which starts a little after its process).
  const double killed_at = std::chrono::duration<double>(Clock::now() - emu.started).count();
  kill9(link);  // no goodbye: the robot must notice by itself
  sleep_s(1.6);
  EXPECT_EQ(stop(emu), 0);
  EXPECT_NE(slurp(emu.out).find("watchdog"), std::string::npos) << slurp(emu.out);
  const Csv c = read_csv(tmp("wd_emu.csv"));
  ASSERT_GT(c.rows.size(), 200u);
  double t_wd = -1, u1_then = 0;
  for (std::size_t r = 0; r < c.rows.size(); ++r) {
    if (c.at(r, "t") < killed_at - 0.05) u1_then = c.at(r, "u1");
    if (t_wd < 0 && c.at(r, "t") > 1.0 && c.at(r, "watchdog") == 1) t_wd = c.at(r, "t");
  }
  ASSERT_GT(t_wd, 0);
  EXPECT_GT(u1_then, 0.1);  // moving when the host died
  // 200 ms watchdog (the host's commands carry a 200 ms expiry too), 10 ms rows, and the
  // emulator's clock starting up to some tens of ms after its process.
  // Braking starts when the last valid command is 200 ms old (10 ms rows), not before.
  double age_at_wd = -1;
  for (std::size_t r = 0; r < c.rows.size(); ++r) {
    if (c.at(r, "t") < 1.0) continue;
    if (c.at(r, "watchdog") == 1) {
      age_at_wd = c.at(r, "cmd_age");
      break;
    }
    EXPECT_LT(c.at(r, "cmd_age"), 0.2);
  }
  EXPECT_GE(age_at_wd, 0.2);
  EXPECT_LT(age_at_wd, 0.215);
  EXPECT_LT(t_wd - killed_at, 0.3);
  const std::size_t last = c.rows.size() - 1;
  EXPECT_LT(std::abs(c.at(last, "u1")), 0.02);  // braked to a stop (tau 0.25 s)
  EXPECT_LT(std::abs(c.at(last, "alphadot")), 0.02);
  EXPECT_EQ(c.at(last, "brake"), 1);
  std::printf("watchdog: braking when the last command was %.0f ms old; u1 %.3f -> %.4f m/s\n",
              age_at_wd * 1e3, u1_then, c.at(last, "u1"));
}

TEST(Process, OnboardModeWithParams) {
  panservo::test::PtyCable cable;
  Proc emu = spawn({"emulate", "--port", cable.a(), "--onboard", "--trace", tmp("ob_emu.csv")},
                   tmp("ob_emu.log"));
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

// t of the last complete row of a trace being written, or -1.
double last_row_t(const std::string& path) {
  const std::string text = slurp(path);
  const auto end = text.rfind('\n');
  if (end == std::string::npos || end == 0) return -1;
  const auto begin = text.rfind('\n', end - 1);
  const std::string row = text.substr(begin == std::string::npos ? 0 : begin + 1, end);
  return row.empty() || !(std::isdigit(row[0]) || row[0] == '-') ? -1 : std::atof(row.c_str());
}

TEST(Process, KillNineLosesAtMostTheLast100ms) {
  panservo::test::PtyCable cable;
  Proc emu = spawn({"emulate", "--port", cable.a()}, tmp("k9_emu.log"));
  const std::string trace = tmp("k9_link.csv");
  Proc link =
      spawn({"link", "--robot", "serial:" + cable.b(), "--duration", "20", "--trace", trace},
            tmp("k9_link.log"));
  sleep_s(1.2);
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
  EXPECT_NE(wait_exit(bad, 10), 0);
  EXPECT_NE(slurp(bad.out).find("cannot open the trace"), std::string::npos) << slurp(bad.out);
}

TEST(Process, BadInputIsRefusedClearly) {
  Proc a =
      spawn({"link", "--robot", "serial:/nonexistent/ttyUSB7", "--duration", "1"}, tmp("bad1.log"));
  EXPECT_NE(wait_exit(a, 10), 0);
  EXPECT_NE(slurp(a.out).find("/nonexistent/ttyUSB7"), std::string::npos) << slurp(a.out);
  Proc b = spawn({"link", "--robot", "serial:/dev/null@1234", "--duration", "1"}, tmp("bad2.log"));
  EXPECT_NE(wait_exit(b, 10), 0);
  EXPECT_NE(slurp(b.out).find("baud"), std::string::npos) << slurp(b.out);
  Proc c = spawn({"emulate", "--port", "/nonexistent/ttyACM3"}, tmp("bad3.log"));
  EXPECT_NE(wait_exit(c, 10), 0);
  EXPECT_NE(slurp(c.out).find("/nonexistent/ttyACM3"), std::string::npos) << slurp(c.out);
  Proc d = spawn({"link", "--robot", "serial:/dev/null", "--duration", "1", "--param-at", "x"},
                 tmp("bad4.log"));
  EXPECT_EQ(wait_exit(d, 10), 2);
  Proc e = spawn({"emulate", "--port", "/dev/null"}, tmp("bad5.log"));
  EXPECT_NE(wait_exit(e, 10), 0);  // not a terminal
  EXPECT_NE(slurp(e.out).find("not a terminal"), std::string::npos) << slurp(e.out);
}
