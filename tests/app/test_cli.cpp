// The panservo executable as a user runs it: exit statuses, summary, trace file.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/process.hpp"

namespace {

using panservo::test::CmdRun;
using panservo::test::panservo;

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> v;
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

const std::string kScenes = std::string(PANSERVO_SOURCE_DIR) + "/tests/app/scenes/";
const std::string kExample = std::string(PANSERVO_SOURCE_DIR) + "/tests/scenes/model_example.toml";

TEST(Cli, SimWritesTraceAndSummary) {
  const std::string trace = ::testing::TempDir() + "cli_trace.csv";
  const CmdRun r = panservo("sim --scene " + kExample + " --set sim.duration=2 --trace " + trace);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("camera error"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("max phi"), std::string::npos);
  EXPECT_NE(r.out.find("eta non-increasing: yes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("real time"), std::string::npos);
  const auto rows = lines(trace);
  ASSERT_EQ(rows.size(), 1u + 201u);  // header + t = 0, 0.01, ..., 2.00
  EXPECT_EQ(
      rows[0].rfind("t,p1,p2,theta,alpha,u1,alphadot,y1,y2,y3,phi,eta0,eta1,eta,v1,v3,u2,", 0), 0u);
  EXPECT_EQ(rows[1].rfind("0,0.8,-3.5,1.5708,0.25,0,0,", 0), 0u) << rows[1];
  EXPECT_EQ(rows.back().rfind("2,", 0), 0u) << rows.back();
}

TEST(Cli, BadSceneExitsTwoWithTheKey) {
  const CmdRun r = panservo("sim --scene " + kScenes + "bad_gain.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("bad_gain.toml:9: controller.k1 = -2: must be positive"), std::string::npos)
      << r.out;
  const CmdRun s = panservo("sim --scene " + kExample + " --set nf.eps=0");
  EXPECT_EQ(s.status, 2);
  EXPECT_NE(s.out.find("--set nf.eps=0: nf.eps = 0: must be positive"), std::string::npos) << s.out;
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(panservo("sim --no-such-option").status, 2);
  EXPECT_EQ(panservo("sim --scene does/not/exist.toml").status, 2);
  EXPECT_EQ(panservo("frobnicate").status, 2);
}

// A scene file whose first line is a key of 50,000 dotted parts crashed the TOML parser.
TEST(Cli, DeepKeyFileExitsTwo) {
  const std::string path = ::testing::TempDir() + "cli_deep.toml";
  {
    std::ofstream out(path);
    out << "a";
    for (int i = 1; i < 50000; ++i) out << ".a";
    out << " = 1\n";
  }
  const CmdRun r = panservo("sim --scene " + path);
  EXPECT_EQ(r.status, 2) << r.out.substr(0, 300);
  EXPECT_NE(r.out.find(path + ":1: a line of 100003 characters"), std::string::npos)
      << r.out.substr(0, 300);
  EXPECT_LT(r.out.size(), 400u);
  std::string key = "a";
  for (int i = 1; i < 4000; ++i) key += ".a";
  const CmdRun s = panservo("sim --set " + key + "=1");
  EXPECT_EQ(s.status, 2) << s.out.substr(0, 300);
  EXPECT_NE(s.out.find("the key has 4000 dotted parts (at most 32)"), std::string::npos)
      << s.out.substr(0, 300);
}

// Values within each key's range that together ask for an absurd run: refused with exit 2
// before any work, not run for hours or reported as a success.
TEST(Cli, SimRunBoundsExitTwo) {
  const CmdRun ticks =
      panservo("sim --scene " + kExample + " --set sim.duration=1e6 --set sim.dt=1e-6");
  EXPECT_EQ(ticks.status, 2) << ticks.out;
  EXPECT_NE(ticks.out.find("--set sim.duration=1e6: sim.duration = 1000000: is 1e+12 control "
                           "ticks of 1e-06 s: at most 1e+09"),
            std::string::npos)
      << ticks.out;
  const std::string trace = ::testing::TempDir() + "cli_rows.csv";
  const CmdRun rows = panservo("sim --scene " + kExample +
                               " --set sim.duration=1e6 --set sim.dt=0.01 --trace " + trace);
  EXPECT_EQ(rows.status, 2) << rows.out;
  EXPECT_NE(rows.out.find("the trace would have 1e+08 rows: at most 1e+07"), std::string::npos)
      << rows.out;
  // Out of a key's own range: each refused, none run.
  for (const char* set :
       {"sim.duration=1e300", "sim.dt=1e-300", "sim.sample_every=4.4e6", "sensor.camera_hz=1e12",
        "disturbance.force_std=1e300", "sim.duration=nan", "initial.theta=1e300"}) {
    const CmdRun r = panservo(std::string("sim --set ") + set);
    EXPECT_EQ(r.status, 2) << set << ": " << r.out;
    EXPECT_EQ(r.out.find("simulated"), std::string::npos) << set << ": " << r.out;
  }
  const CmdRun lat = panservo("sim --set sensor.camera_hz=1e5 --set sensor.latency=10.5");
  EXPECT_EQ(lat.status, 2) << lat.out;
}

TEST(Cli, UnwritableTraceIsARuntimeFailure) {
  const CmdRun r = panservo("sim --scene " + kExample + " --trace /nonexistent/dir/t.csv");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("/nonexistent/dir/t.csv: cannot write the trace"), std::string::npos)
      << r.out;
}

TEST(Cli, HelpExplainsEveryOption) {
  const CmdRun top = panservo("--help");
  EXPECT_EQ(top.status, 0);
  EXPECT_NE(top.out.find("sim"), std::string::npos);
  const CmdRun sim = panservo("sim --help");
  EXPECT_EQ(sim.status, 0);
  for (const char* opt : {"--scene", "--trace", "--set", "--seed", "--robot"})
    EXPECT_NE(sim.out.find(opt), std::string::npos) << opt;
}

// SIGTERM in the middle of a long sim: the trace ends with a whole row, exit 143.
TEST(Cli, SimEndsTheTraceWithAWholeRowOnSigterm) {
  const std::string trace = std::string(PANSERVO_BINARY_DIR) + "/tests/app/sigterm_trace.csv";
  const std::string log = trace + ".log";
  std::remove(trace.c_str());
  const pid_t pid = panservo::test::spawn_process(
      {std::string(PANSERVO_BINARY_DIR) + "/panservo", "sim", "--scene", kExample, "--set",
       "sim.duration=20000", "--set", "sim.sample_every=0.002", "--trace", trace},
      log);
  ASSERT_GT(pid, 0);
  // Bounded wait for rows, then the signal; the child is ended whatever happens.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (panservo::test::slurp(trace).size() < 20000 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const int st = panservo::test::signal_and_wait(pid, SIGTERM, std::chrono::seconds(30));
  ASSERT_NE(st, -1) << "sim did not stop on SIGTERM";
  ASSERT_TRUE(WIFEXITED(st)) << panservo::test::slurp(log);
  EXPECT_EQ(WEXITSTATUS(st), 143) << panservo::test::slurp(log);
  EXPECT_NE(panservo::test::slurp(log).find("interrupted at t = "), std::string::npos);
  const std::string text = panservo::test::slurp(trace);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "a row cut in half";
  const std::vector<std::string> rows = lines(trace);
  ASSERT_GT(rows.size(), 2u);
  const auto commas = [](const std::string& r) { return std::count(r.begin(), r.end(), ','); };
  for (const std::string& r : rows) ASSERT_EQ(commas(r), commas(rows[0])) << r;
}

// A replay ends with its recording (not at sim.duration, repeating its last row), and a trace
// with CRLF line ends replays the same.
TEST(Cli, ReplayEndsWithTheRecordingAndReadsCrlf) {
  const std::string dir = std::string(PANSERVO_BINARY_DIR) + "/tests/app/";
  const std::string rec = dir + "replay_rec.csv", crlf = dir + "replay_crlf.csv";
  ASSERT_EQ(panservo("sim --set sim.duration=3 --trace " + rec).status, 0);
  std::string text = panservo::test::slurp(rec), dos;
  for (const char c : text) dos += c == '\n' ? std::string("\r\n") : std::string(1, c);
  std::ofstream(crlf, std::ios::binary) << dos;
  for (const std::string& in : {rec, crlf}) {
    const std::string out = dir + "replay_out.csv";
    const CmdRun r = panservo("sim --robot replay:" + in + " --trace " + out);
    ASSERT_EQ(r.status, 0) << in << "\n" << r.out;
    const std::vector<std::string> rows = lines(out);
    // The recording's rows t = 0 .. 3 s, every 0.01 s: 301 rows and the header.
    EXPECT_EQ(rows.size(), lines(rec).size()) << in;
    ASSERT_FALSE(rows.empty());
    EXPECT_EQ(rows.back().rfind("3,", 0), 0u) << rows.back();
  }
}

// A refusal names what it refused, cut short: never megabytes of it on stderr.
TEST(Cli, RefusalsCutWhatTheyEcho) {
  const std::string k(5000, 'y'), v(100000, '1');
  for (const std::string& args :
       {"sim --set controller." + k + "=1", "sweep --grid controller.k0=" + v + ",2 --out x",
        "sweep --grid controller." + k + "=1,2 --out x", "sim --set controller.k0=" + v}) {
    const CmdRun r = panservo(args);
    EXPECT_EQ(r.status, 2) << r.out.substr(0, 300);
    EXPECT_LT(r.out.size(), 1000u) << r.out.substr(0, 300);
    EXPECT_NE(r.out.find("..."), std::string::npos) << r.out.substr(0, 300);
  }
}

}  // namespace
