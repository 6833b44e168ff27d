// The panservo executable as a user runs it: exit statuses, summary, trace file.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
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

}  // namespace
