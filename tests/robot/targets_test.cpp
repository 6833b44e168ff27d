// panservo-robotd of every robot target against the unchanged x86 host (docs/robot.md,
// "Tested against the real host"): the x86 build, and each cross build of
// PANSERVO_CROSS_TARGETS under qemu-user, on one end of a pseudo-terminal cable, `panservo link`
// or `panservo gui --headless` on the other. Also each target's reference lines against x86's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "common/children.hpp"
#include "panservo/robot/robot.hpp"
#include "panservo/scene/scene.hpp"
#include "serial/pty_cable.hpp"

namespace {

using namespace panservo::test;
using panservo::Command;
using panservo::Controller;
using panservo::ControllerConfig;
using panservo::ControllerOutput;
using panservo::Measurement;

const std::string kBin = std::string(PANSERVO_BINARY_DIR) + "/panservo";

std::string tmp(const std::string& name) {
  return ::testing::TempDir() + "robot_" + std::to_string(::getpid()) + "_" + name;
}

// The robot targets: x86-64 (this build) and the cross builds, each with how to run its
// programs (qemu-user and the target's libraries).
struct Target {
  std::string name;
  std::vector<std::string> runner;  // empty: native
  std::string dir;                  // its build tree

  std::vector<std::string> command(const std::string& program) const {
    std::vector<std::string> c = runner;
    c.push_back(dir + "/" + program);
    return c;
  }
};

std::vector<Target> targets() {
  std::vector<Target> t{{"x86_64", {}, PANSERVO_BINARY_DIR}};
  std::istringstream in(PANSERVO_CROSS_LINUX);
  for (std::string name; std::getline(in, name, ',');) {
    if (name.empty()) continue;
    const std::string qemu =
        name.rfind("aarch64", 0) == 0 ? "/usr/bin/qemu-aarch64" : "/usr/bin/qemu-arm";
    t.push_back(
        {name, {qemu, "-L", "/usr/" + name}, std::string(PANSERVO_BINARY_DIR) + "/cross/" + name});
  }
  return t;
}

// gtest names a parameter by this.
void PrintTo(const Target& t, std::ostream* os) {
  *os << t.name;
}

std::string shell_words(const std::vector<std::string>& c) {
  std::string s;
  for (const std::string& w : c) s += (s.empty() ? "" : " ") + w;
  return s;
}

class RobotTarget : public ::testing::TestWithParam<Target> {
 protected:
  Proc robotd(const std::string& port, std::vector<std::string> args, const std::string& log) {
    std::vector<std::string> c = GetParam().command("panservo-robotd");
    c.insert(c.end(), {"--port", port, "--hardware", "sim"});
    c.insert(c.end(), args.begin(), args.end());
    return spawn_program(c, log);
  }
  std::string name(const std::string& what) const { return tmp(GetParam().name + "_" + what); }
};

bool wait_ready(const Proc& p) {
  return wait_for_output(p, " control\n", 1, 120);  // qemu's start on a loaded machine
}

double goal_distance(const Csv& c, std::size_t r) {
  return std::hypot(c.at(r, "p1") - 0.0, c.at(r, "p2") + 2.0);  // default scene goal (0, -2)
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The robot's compiled-in configuration is the shipped default scene's, the one the host loads.
TEST(RobotDefaults, AreTheDefaultScene) {
  const panservo::Scene s =
      panservo::load_scene_file(std::string(PANSERVO_SOURCE_DIR) + "/assets/scenes/default.toml");
  const panservo::robot::RobotConfig c = panservo::robot::RobotConfig::defaults();
  EXPECT_EQ(c.sensor.h, s.sensor.h);
  EXPECT_EQ(c.sensor.tan_half_fov, s.sensor.tan_half_fov);
  EXPECT_EQ(c.nf.kind, s.nf.kind);
  EXPECT_EQ(c.nf.eps, s.nf.eps);
  EXPECT_EQ(c.nf.k, s.nf.k);
  EXPECT_EQ(c.nf.alpha_weight, s.nf.alpha_weight);
  EXPECT_EQ(c.nf.z_goal, s.nf.z_goal);
  const panservo::Gains &a = c.controller.gains, &b = s.controller.gains;
  EXPECT_EQ(a.k0, b.k0);
  EXPECT_EQ(a.k1, b.k1);
  EXPECT_EQ(a.eps_angle, b.eps_angle);
  EXPECT_EQ(a.kp, b.kp);
  EXPECT_EQ(a.kd, b.kd);
  EXPECT_EQ(c.controller.orientation, s.controller.orientation);
  EXPECT_EQ(c.controller.graph_error, s.controller.graph_error);
  EXPECT_EQ(c.controller.angle, s.controller.angle);
  EXPECT_EQ(c.upsilon2, panservo::estimate_upsilon2(s.sensor, s.nf));
}

// Host mode: the link comes up, the host's commands drive the simulated robot to the goal.
// The round trip (the heartbeat's echo) and the latency are printed: the machine is shared.
TEST_P(RobotTarget, HostDrivesTheRobotToTheGoal) {
  PtyCable cable;
  const std::string trace = name("host_robot.csv"), ltrace = name("host_link.csv");
  Proc rd = robotd(cable.a(), {"--trace", trace}, name("host_robotd.log"));
  ASSERT_TRUE(wait_ready(rd)) << slurp(rd.out);
  Proc link = spawn_program(
      {kBin, "link", "--robot", "serial:" + cable.b(), "--duration", "7", "--trace", ltrace},
      name("host_link.log"));
  ASSERT_EQ(wait_exit(link, 60), 0) << slurp(link.out);
  EXPECT_EQ(stop(rd), 0) << slurp(rd.out);
  EXPECT_NE(slurp(link.out).find("link up"), std::string::npos) << slurp(link.out);
  EXPECT_NE(slurp(rd.out).find("host session opened"), std::string::npos) << slurp(rd.out);
  const Csv r = read_csv(trace), l = read_csv(ltrace);
  ASSERT_GT(r.rows.size(), 200u);
  ASSERT_GT(l.rows.size(), 200u);
  int driven = 0;
  for (std::size_t i = 0; i < r.rows.size(); ++i)
    driven += r.at(i, "session") == 1 && r.at(i, "brake") == 0;
  EXPECT_GT(driven, 200);  // commands applied
  // The true state of the simulated robot on the target.
  double closest = 1e9;
  for (std::size_t i = 0; i < r.rows.size(); ++i) closest = std::min(closest, goal_distance(r, i));
  EXPECT_LT(closest, 0.05);
  std::vector<double> rtt, lat;
  for (std::size_t i = 0; i < l.rows.size(); ++i) {
    if (l.at(i, "t") < 1.0) continue;
    if (std::isfinite(l.at(i, "rtt_ms"))) rtt.push_back(l.at(i, "rtt_ms"));
    if (l.at(i, "cmd_latency_us") > 0) lat.push_back(l.at(i, "cmd_latency_us"));
  }
  EXPECT_FALSE(rtt.empty());
  EXPECT_EQ(l.at(l.rows.size() - 1, "crc_errors"), 0);
  std::printf(
      "%s host mode: closest %.4f m to the goal; round trip (heartbeat echo) median %.2f ms, "
      "max %.2f ms; host latency median %.0f us; %.0f measurements/s\n",
      GetParam().name.c_str(), closest, median(rtt),
      rtt.empty() ? 0.0 : *std::max_element(rtt.begin(), rtt.end()), median(lat),
      l.at(l.rows.size() - 1, "meas_rate_hz"));
}

// Onboard: PARAMS reach the robot, and the robot's controller, on the target, gives for the same
// measurement and gains what the x86 controller gives (the trace's %.17g numbers are the doubles
// themselves): bit for bit under the floating-point policy, but for the C library's sin, cos and
// atan2, which the policy does not cover and which differ in the last bit on rare arguments
// between glibc's x86-64 and Arm builds (measured: armhf 1 tick in 1212 by 1.1e-16). Hence: 99 %
// of the ticks bit-identical, none off by more than 1e-12 relative. The host's own check of the
// robot's commands is within float32 rounding (the wire carries float32).
TEST_P(RobotTarget, OnboardControllerAgreesWithX86s) {
  PtyCable cable;
  const std::string trace = name("ob_robot.csv"), ltrace = name("ob_link.csv");
  Proc rd = robotd(cable.a(), {"--onboard", "--trace", trace}, name("ob_robotd.log"));
  ASSERT_TRUE(wait_ready(rd)) << slurp(rd.out);
  Proc link = spawn_program({kBin, "link", "--robot", "serial:" + cable.b(), "--duration", "6",
                             "--param-at", "3:k1=4", "--trace", ltrace},
                            name("ob_link.log"));
  ASSERT_EQ(wait_exit(link, 60), 0) << slurp(link.out);
  EXPECT_EQ(stop(rd), 0) << slurp(rd.out);
  const std::string log = slurp(link.out), rlog = slurp(rd.out);
  EXPECT_NE(log.find("onboard mode"), std::string::npos) << log;
  EXPECT_NE(log.find("accepted by the robot"), std::string::npos) << log;
  EXPECT_NE(rlog.find("PARAMS accepted: k0=3 k1=4"), std::string::npos) << rlog;

  const Csv r = read_csv(trace);
  ASSERT_GT(r.rows.size(), 300u);
  const panservo::robot::RobotConfig c = panservo::robot::RobotConfig::defaults();
  Controller x86(c.sensor, c.nf, c.controller, c.upsilon2);
  int ok = 0, with_k1_4 = 0;
  double worst = 0;
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    Measurement m;
    m.t = r.at(i, "t");
    for (int k = 0; k < 3; ++k) {
      m.y[k] = r.at(i, "y" + std::to_string(k));
      m.ydot[k] = r.at(i, "ydot" + std::to_string(k));
    }
    m.theta = r.at(i, "theta");
    m.valid = r.at(i, "valid") == 1;
    ControllerConfig k = x86.config();
    k.gains = {r.at(i, "k0"), r.at(i, "k1"), r.at(i, "eps_angle"), r.at(i, "kp"), r.at(i, "kd")};
    x86.set_config(k);
    with_k1_4 += k.gains.k1 == 4.0;
    const ControllerOutput o = x86.evaluate(m);
    x86.commit(o);
    double d = 0;
    for (const auto& [mine, theirs] :
         {std::pair{o.cmd.v1, r.at(i, "ctl_v1")}, std::pair{o.cmd.v3, r.at(i, "ctl_v3")},
          std::pair{o.cmd.u2, r.at(i, "ctl_u2")}})
      d = std::max(d, std::abs(mine - theirs) / std::max(1.0, std::abs(mine)));
    worst = std::max(worst, d);
    EXPECT_EQ(static_cast<int>(o.status), r.at(i, "status")) << "tick " << i;
    ok += d == 0;
  }
  EXPECT_GE(ok, 0.99 * static_cast<double>(r.rows.size())) << "largest difference " << worst;
  EXPECT_LE(worst, 1e-12);
  EXPECT_GT(with_k1_4, 100);
  // What the host sees: its evaluation of the TELEMETRY's float32 measurement against the
  // robot's float32 command, as tests/serial's onboard test asks of the emulator.
  const Csv l = read_csv(ltrace);
  int n = 0, agree = 0;
  for (std::size_t i = 0; i < l.rows.size(); ++i) {
    if (l.at(i, "t") < 3.3 || std::isnan(l.at(i, "robot_v1")) || std::isnan(l.at(i, "phi")))
      continue;
    ++n;
    agree += std::abs(l.at(i, "robot_v1") - l.at(i, "v1")) < 2e-3 + 1e-2 * std::abs(l.at(i, "v1"));
  }
  EXPECT_GT(n, 50);
  EXPECT_GT(agree, 0.9 * n);
  std::printf(
      "%s onboard: %d of %zu ticks bit-identical to x86 (largest difference %g); %d of "
      "%d host rows within float32 tolerance\n",
      GetParam().name.c_str(), ok, r.rows.size(), worst, agree, n);
}

// The watchdog, in the robot's own clock and trace: braking once the last valid command is
// 200 ms old, never before.
TEST_P(RobotTarget, WatchdogBrakesWhenTheHostGoesSilent) {
  PtyCable cable;
  const std::string trace = name("wd_robot.csv");
  Proc rd = robotd(cable.a(), {"--trace", trace}, name("wd_robotd.log"));
  ASSERT_TRUE(wait_ready(rd)) << slurp(rd.out);
  Proc link = spawn_program({kBin, "link", "--robot", "serial:" + cable.b(), "--duration", "600"},
                            name("wd_link.log"));
  ASSERT_TRUE(wait_until(
      [&] {
        const auto row = last_row(trace);
        return row.count("u1") && row.at("session") == 1 && row.at("watchdog") == 0 &&
               row.at("u1") > 0.1;
      },
      120))
      << slurp(rd.out);
  kill9(link);  // no goodbye
  ASSERT_TRUE(wait_for_output(rd, "watchdog:", 1, 60)) << slurp(rd.out);
  ASSERT_TRUE(wait_until([&] {
    const auto row = last_row(trace);
    return row.count("u1") && row.at("brake") == 1 && std::abs(row.at("u1")) < 0.02;
  })) << slurp(rd.out);
  EXPECT_EQ(stop(rd), 0);
  const Csv c = read_csv(trace);
  std::size_t driven = 0, wd = 0;
  while (driven < c.rows.size() && !(c.at(driven, "session") == 1 && c.at(driven, "brake") == 0))
    ++driven;
  ASSERT_LT(driven, c.rows.size());
  for (wd = driven; wd < c.rows.size() && c.at(wd, "watchdog") == 0; ++wd)
    EXPECT_LE(c.at(wd, "cmd_age"), 0.2 + 0.01) << "row " << wd;
  ASSERT_LT(wd, c.rows.size());
  const double age = c.at(wd, "cmd_age"), gap = c.at(wd, "t") - c.at(wd - 1, "t");
  EXPECT_GE(age, 0.2);
  EXPECT_LE(age, 0.2 + gap + 0.01);
  EXPECT_EQ(c.at(c.rows.size() - 1, "brake"), 1);
  std::printf("%s watchdog: braking when the last command was %.0f ms old (ticks %.0f ms apart)\n",
              GetParam().name.c_str(), age * 1e3, gap * 1e3);
}

#ifdef PANSERVO_TEST_GUI
// The GUI, headless, drives and monitors the robot over the line, and e-stops it.
TEST_P(RobotTarget, GuiHeadlessDrivesItAndEStops) {
  PtyCable cable;
  Proc rd = robotd(cable.a(), {}, name("gui_robotd.log"));
  ASSERT_TRUE(wait_ready(rd)) << slurp(rd.out);
  const std::string script = name("gui.txt");
  {
    std::FILE* f = std::fopen(script.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("150 press e\n", f);
    ASSERT_EQ(std::fclose(f), 0);
  }
  const CmdRun g = run_command(
      kBin + " gui --headless --frames 170 --size 1280x720 --robot serial:" + cable.b() +
      " --script " + script);
  ASSERT_EQ(g.status, 0) << g.out;
  EXPECT_NE(g.out.find("backend serial | host in control | link up"), std::string::npos) << g.out;
  EXPECT_NE(g.out.find("e-stop engaged"), std::string::npos) << g.out;
  ASSERT_TRUE(wait_for_output(rd, "ESTOP engaged", 1, 30)) << slurp(rd.out);
  EXPECT_EQ(stop(rd), 0);
  const std::string rlog = slurp(rd.out);
  unsigned long long commands = 0;
  const auto at = rlog.find("| commands ");
  ASSERT_NE(at, std::string::npos) << rlog;
  ASSERT_EQ(std::sscanf(rlog.c_str() + at, "| commands %llu", &commands), 1);
  EXPECT_GT(commands, 20u) << rlog;  // the GUI's commands were applied on the target
}
#endif

// A port that does not exist, a baud rate it cannot set, hardware it does not have: a clear
// message and exit 2, before any work.
TEST_P(RobotTarget, BadInputIsRefusedClearly) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--port", "/dev/does-not-exist", "--hardware", "sim"}, "/dev/does-not-exist"},
      {{"--port", "/dev/null", "--hardware", "sim", "--baud", "12345"}, "not a supported rate"},
      {{"--port", "/dev/null", "--hardware", "motors"}, "only \"sim\""},
      {{"--port", "/dev/null"}, "--hardware is required"},
      {{"--port", "/dev/null", "--hardware", "sim", "--watchdog", "nan"}, "--watchdog nan"},
      {{"--hardware", "sim", "--rate", "-5"}, "--rate -5"},
      {{"--port", "/dev/null", "--hardware", "sim", "--start", "1,2"}, "--start 1,2"},
      {{"--bogus"}, "unknown argument --bogus"},
  };
  for (const auto& [args, says] : cases) {
    std::vector<std::string> c = GetParam().command("panservo-robotd");
    c.insert(c.end(), args.begin(), args.end());
    const CmdRun r = run_command(shell_words(c));
    EXPECT_EQ(r.status, 2) << shell_words(args) << "\n" << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << shell_words(args) << "\n" << r.out;
  }
}

// Each target prints the x86 build's reference lines: bit-identical.
TEST_P(RobotTarget, ReferenceLinesAreX86s) {
  const CmdRun x86 = run_command(std::string(PANSERVO_BINARY_DIR) + "/tests/robot/robot_reference");
  ASSERT_EQ(x86.status, 0) << x86.out;
  Target t = GetParam();
  t.dir += "/tests/robot";
  const CmdRun here = run_command(shell_words(t.command("robot_reference")));
  ASSERT_EQ(here.status, 0) << here.out;
  EXPECT_EQ(here.out, x86.out);
  EXPECT_GT(count(x86.out, "\n"), 20);
}

// Text, data and bss of a program, by the target's binutils (`size`, Berkeley format).
struct Size {
  unsigned long text = 0, data = 0, bss = 0;
};
Size program_size(const std::string& size_tool, const std::string& file) {
  const CmdRun r = run_command(size_tool + " " + file);
  Size z;
  const auto nl = r.out.find('\n');
  EXPECT_EQ(r.status, 0) << r.out;
  if (r.status != 0 || nl == std::string::npos) return z;
  EXPECT_EQ(std::sscanf(r.out.c_str() + nl + 1, "%lu %lu %lu", &z.text, &z.data, &z.bss), 3)
      << r.out;
  return z;
}

// The size of panservo-robotd on each target (printed for docs/robot.md; the firmware's is
// guarded below).
TEST_P(RobotTarget, SizeOfTheReferenceProgram) {
  const std::string tool = GetParam().runner.empty() ? "size" : GetParam().name + "-size";
  const Size z = program_size(tool, GetParam().dir + "/panservo-robotd");
  EXPECT_GT(z.text, 10000u);
  std::printf("%s panservo-robotd: text %lu, data %lu, bss %lu bytes\n", GetParam().name.c_str(),
              z.text, z.data, z.bss);
}

INSTANTIATE_TEST_SUITE_P(Targets, RobotTarget, ::testing::ValuesIn(targets()),
                         [](const ::testing::TestParamInfo<Target>& i) {
                           std::string n = i.param.name;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

#ifdef PANSERVO_CROSS_FIRMWARE
const std::string kFirmware = std::string(PANSERVO_BINARY_DIR) + "/cross/cortex-m7/robot/firmware/";

CmdRun run_firmware(const std::string& elf) {
  // qemu's own bound on a firmware that hangs (a fault handler ends the run with status 3).
  return run_command(
      "timeout 300 qemu-system-arm -M mps2-an500 -cpu cortex-m7 -nographic "
      "-semihosting -icount shift=0 -kernel " +
      kFirmware + elf);
}

std::vector<std::vector<std::string>> reference_lines(const std::string& out) {
  std::vector<std::vector<std::string>> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("state ", 0) != 0 && line.rfind("loop ", 0) != 0) continue;
    std::istringstream ws(line);
    std::vector<std::string> w;
    for (std::string t; ws >> t;) w.push_back(t);
    lines.push_back(w);
  }
  return lines;
}

double from_bits(const std::string& hex) {
  const std::uint64_t b = std::stoull(hex, nullptr, 16);
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

// The firmware image under qemu-system-arm: its own checks (no allocation after construction in
// either mode, PARAMS, the watchdog, the goal reached, onboard bit-identical to a second
// controller), then its reference lines against x86's. newlib's sin, cos, tan and atan2 are
// 1 ulp off glibc's on some arguments, so the M7's numbers are x86's within 1e-12 relative
// (measured: 1.2e-14 absolute on the commands, 3.5e-16 relative on eta), not bit for bit.
TEST(Firmware, CortexM7RunsTheRobotAndMatchesX86) {
  const CmdRun fw = run_firmware("firmware_test.elf");
  ASSERT_EQ(fw.status, 0) << fw.out;
  EXPECT_NE(fw.out.find("firmware test: passed"), std::string::npos) << fw.out;
  EXPECT_EQ(count(fw.out, "FAILED"), 0) << fw.out;
  const CmdRun x86 = run_command(std::string(PANSERVO_BINARY_DIR) + "/tests/robot/robot_reference");
  ASSERT_EQ(x86.status, 0);
  const auto a = reference_lines(x86.out), b = reference_lines(fw.out);
  ASSERT_EQ(a.size(), b.size()) << fw.out;
  ASSERT_GT(a.size(), 20u);
  double worst_cmd = 0, worst_rel = 0;
  int differ = 0, numbers = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].size(), b[i].size());
    ASSERT_EQ(a[i][1], b[i][1]);
    EXPECT_EQ(a[i][2], b[i][2]) << "status of line " << i;  // the same status
    for (std::size_t k = 3; k < a[i].size(); ++k) {
      const double x = from_bits(a[i][k]), y = from_bits(b[i][k]);
      ++numbers;
      differ += a[i][k] != b[i][k];
      const double rel = std::abs(x - y) / std::max(1.0, std::abs(x));
      EXPECT_LE(rel, 1e-12) << "line " << i << " value " << k << ": " << x << " vs " << y;
      worst_rel = std::max(worst_rel, rel);
      if (a[i][0] == "state" && k < 6) worst_cmd = std::max(worst_cmd, std::abs(x - y));
    }
  }
  std::printf(
      "cortex-m7: %d of %d reference numbers differ from x86; largest command difference "
      "%.3g, largest relative difference %.3g\n%s",
      differ, numbers, worst_cmd, worst_rel, fw.out.substr(fw.out.find("host mode:")).c_str());
}

// The size report: the smallest firmware around panservo_robot fits a small MCU, and none of
// what firmware cannot afford is linked (iostreams, the locale, exceptions' unwinder tables
// for throwing).
TEST(Firmware, SizeReportAndWhatIsNotLinked) {
  const Size z = program_size("arm-none-eabi-size", kFirmware + "robot_example.elf");
  EXPECT_LT(z.text, 64u * 1024) << "flash";  // measured 48 KB
  EXPECT_LT(z.data + z.bss, 4u * 1024) << "static RAM";
  const CmdRun nm = run_command("arm-none-eabi-nm -C " + kFirmware + "robot_example.elf");
  ASSERT_EQ(nm.status, 0) << nm.out;
  for (const char* banned : {"std::ios_base", "std::locale", "basic_ostringstream", "__cxa_throw",
                             "estimate_upsilon2", "operator new"})
    EXPECT_EQ(nm.out.find(banned), std::string::npos) << banned << " is linked";
  const CmdRun ex = run_firmware("robot_example.elf");
  EXPECT_EQ(ex.status, 0) << ex.out;  // no host, no sensors: it brakes, as it must
  std::printf("cortex-m7 robot_example.elf: text %lu (flash), data %lu, bss %lu bytes\n", z.text,
              z.data, z.bss);
}
#endif

}  // namespace
