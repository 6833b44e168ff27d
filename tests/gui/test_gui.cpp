// The GUI as a user runs it: a real window under Xvfb, the whole frame through headless EGL,
// scripted input reaching the simulation, and the predicted trajectory.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <fcntl.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/golden.hpp"
#include "common/process.hpp"
#include "panservo/scene/section.hpp"
#include "serial/pty_cable.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kBin = std::string(PANSERVO_BINARY_DIR) + "/panservo";
const std::string kScene = std::string(PANSERVO_SOURCE_DIR) + "/tests/scenes/model_example.toml";

using panservo::test::CmdRun;
using panservo::test::slurp;

// Runs a shell command with its own settings folder (no state from other runs).
CmdRun sh(const std::string& cmd) {
  const std::string cfg = ::testing::TempDir() + "panservo-gui-config";
  fs::remove_all(cfg);
  return panservo::test::run_command("PANSERVO_CONFIG_DIR=" + cfg + " " + cmd);
}

std::string tmp(const std::string& name) {
  return ::testing::TempDir() + name;
}

double field(const std::string& out, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(pattern))) return -1e9;
  return std::stod(m[1]);
}

void write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// Distinct colours in an image (quantised to 5 bits per channel).
int colours(const cv::Mat& bgr) {
  std::vector<bool> seen(1 << 15);
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
      const int k = (c[0] >> 3) << 10 | (c[1] >> 3) << 5 | (c[2] >> 3);
      if (!seen[k]) ++n, seen[k] = true;
    }
  return n;
}

TEST(GuiWindow, RunsUnderXvfbShowsTheViewsAndTheRobotMoves) {
  ASSERT_EQ(std::system("command -v xvfb-run >/dev/null"), 0)
      << "xvfb-run is missing (Debian package xvfb; ./dev.sh test installs it)";
  const std::string shot = tmp("gui_window.png");
  fs::remove(shot);
  const CmdRun r = sh("xvfb-run -a -s '-screen 0 1280x800x24' " + kBin + " gui --scene " + kScene +
                      " --frames 90 --size 1280x800 --screenshot " + shot);
  ASSERT_EQ(r.status, 0) << r.out;
  const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << "no screenshot " << shot << "\n" << r.out;
  EXPECT_EQ(img.cols, 1280);
  EXPECT_EQ(img.rows, 800);
  // The views are there: many colours (level-set bands, plots, text), not a blank window.
  EXPECT_GT(colours(img), 200);
  cv::Scalar mean, dev;
  cv::meanStdDev(img, mean, dev);
  EXPECT_GT(dev[0] + dev[1] + dev[2], 60.0);
  // The simulation ran on its own thread against the wall clock and moved the robot.
  EXPECT_GT(field(r.out, R"(robot moved ([0-9.]+) m)"), 0.01) << r.out;
}

TEST(GuiHeadless, FullFrameWithPanelsMatchesTheGoldenImage) {
  const std::string shot = tmp("gui_headless.png");
  const CmdRun r =
      sh(kBin + " gui --headless --deterministic --frames 45 --size 1280x720 --scene " + kScene +
         " --screenshot " + shot);
  ASSERT_EQ(r.status, 0) << r.out;
  const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_NEAR(field(r.out, R"(sim t ([0-9.]+) s)"), 0.75, 1e-6) << r.out;  // 45 frames of 1/60 s
  panservo::test::expect_matches_baseline(
      "gui_full_ideal", img, fs::path(PANSERVO_BINARY_DIR) / "tests" / "gui" / "output");
}

TEST(GuiScript, SliderChangeAndGoalDragReachTheSimulation) {
  const std::string script = tmp("gui_script.txt");
  write(script,
        "# set k1 as its slider does, then drag the goal marker with the mouse\n"
        "5 set controller.k1 3.5\n"
        "10 drag goal 0 -2 0.3 -2.3 12\n");
  const CmdRun r =
      sh(kBin + " gui --headless --deterministic --frames 40 --size 1280x720 --scene " + kScene +
         " --script " + script);
  ASSERT_EQ(r.status, 0) << r.out;
  // The summary reads these back from the simulation thread's controller.
  EXPECT_DOUBLE_EQ(field(r.out, R"(k1 ([0-9.]+))"), 3.5) << r.out;
  EXPECT_NEAR(field(r.out, R"(goal \(([-0-9.]+),)"), 0.3, 0.02) << r.out;
  EXPECT_NEAR(field(r.out, R"(goal \([-0-9.]+, ([-0-9.]+),)"), -2.3, 0.02) << r.out;

  // A drag that starts away from the goal pans the view instead and leaves the goal alone.
  write(script, "10 drag goal 1.5 -1.0 1.8 -1.3 12\n");
  const CmdRun pan =
      sh(kBin + " gui --headless --deterministic --frames 30 --size 1280x720 --scene " + kScene +
         " --script " + script);
  ASSERT_EQ(pan.status, 0) << pan.out;
  EXPECT_NEAR(field(pan.out, R"(goal \(([-0-9.]+),)"), 0.0, 1e-9) << pan.out;
}

TEST(GuiScript, PausedDragsSetTheStartAndShiftTurnsIt) {
  const std::string script = tmp("gui_start_script.txt");
  write(script,
        "2 press space\n"
        "6 drag robot 0.8 -3.5 1.0 -3.3 8\n"
        "20 drag robot 1.0 -3.3 1.5 -3.3 8 shift\n"
        "50 drag robot 1.0 -3.3 0.0 -0.5 2\n");  // a jump outside V: refused
  // (Presses on one spot less than 0.3 s apart would make a double click: the view's reset.)
  const CmdRun r = sh(kBin + " gui --headless --frames 60 --size 1280x720 --scene " + kScene +
                      " --script " + script);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NEAR(field(r.out, R"(start \(([-0-9.]+),)"), 1.0, 0.02) << r.out;
  EXPECT_NEAR(field(r.out, R"(start \([-0-9.]+, ([-0-9.]+),)"), -3.3, 0.02) << r.out;
  EXPECT_NEAR(field(r.out, R"(start \([-0-9.]+, [-0-9.]+, ([-0-9.]+)\))"), 0.0, 0.05) << r.out;
  EXPECT_NE(r.out.find("outside the visible set"), std::string::npos) << r.out;
  EXPECT_NEAR(field(r.out, R"(sim t ([0-9.]+) s)"), 0.0, 1e-9) << r.out;  // paused at the start
}

TEST(GuiScript, BadScriptIsRefusedWithItsLine) {
  const std::string script = tmp("gui_bad_script.txt");
  write(script, "5 set controller.k1 3.5\n7 jump goal\n");
  const CmdRun r =
      sh(kBin + " gui --headless --frames 5 --scene " + kScene + " --script " + script);
  EXPECT_EQ(r.status, 2);  // bad input, like a bad scene
  EXPECT_NE(r.out.find("gui_bad_script.txt:2: cannot read '7 jump goal'"), std::string::npos)
      << r.out;
}

TEST(GuiGhost, ChangesWithK1AndMatchesPanservoSimOnTheIdealPlant) {
  const std::string a = tmp("ghost_a.csv"), b = tmp("ghost_b.csv"), sim = tmp("ghost_sim.csv");
  const std::string script = tmp("ghost_script.txt");
  write(script, "2 set controller.k1 3.5\n");
  const std::string gui = kBin + " gui --headless --frames 4 --size 800x600 --scene " + kScene;
  ASSERT_EQ(sh(gui + " --dump-ghost " + a).status, 0);
  ASSERT_EQ(sh(gui + " --script " + script + " --dump-ghost " + b).status, 0);
  const CmdRun s = sh(kBin + " sim --scene " + kScene +
                      " --set controller.k1=3.5 --set sim.duration=10 --trace " + sim);
  ASSERT_EQ(s.status, 0) << s.out;
  const std::string ga = slurp(a), gb = slurp(b), gs = slurp(sim);
  ASSERT_FALSE(ga.empty());
  EXPECT_NE(ga, gb) << "the prediction did not change with k1";
  EXPECT_EQ(gb, gs) << "the prediction differs from panservo sim: " << b << " vs " << sim;
}

TEST(GuiFiles, AnInvalidSceneShowsItsErrorAndKeepsTheCurrentOne) {
  const std::string bad = tmp("gui_bad_scene.toml"), good = tmp("gui_good_scene.toml");
  write(bad, "[goal]\np = [0.0, -2.0]\n[controller]\nk0 = -1\n");
  std::string text = slurp(kScene);
  text.replace(text.find("p = [0.0, -2.0]"), 15, "p = [0.2, -2.5]");
  write(good, text);
  const std::string script = tmp("gui_open_script.txt");
  write(script, "3 open " + bad + "\n");
  const CmdRun r = sh(kBin + " gui --headless --frames 8 --size 800x600 --scene " + kScene +
                      " --script " + script);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("gui_bad_scene.toml:4: controller.k0 = -1: must be positive"),
            std::string::npos)
      << r.out;
  EXPECT_NEAR(field(r.out, R"(goal \(([-0-9.]+),)"), 0.0, 1e-9);
  write(script, "3 drop " + good + "\n");  // dropped on the window
  const CmdRun ok = sh(kBin + " gui --headless --frames 8 --size 800x600 --scene " + kScene +
                       " --script " + script);
  ASSERT_EQ(ok.status, 0) << ok.out;
  EXPECT_NEAR(field(ok.out, R"(goal \(([-0-9.]+),)"), 0.2, 1e-9) << ok.out;
  EXPECT_EQ(ok.out.find("message:"), std::string::npos) << ok.out;
}

// The headless GUI run in a fresh folder `dir` (captures land in the working folder) with
// `script`, for `frames` frames.
CmdRun headless_in(const std::string& dir, int frames, const std::string& script) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  write(dir + "/script.txt", script);
  return sh("cd " + dir + " && " + kBin + " gui --headless --frames " + std::to_string(frames) +
            " --size 800x600 --scene " + kScene + " --script script.txt");
}

TEST(GuiCapture, F12WritesAScreenshot) {
  const std::string dir = tmp("gui_f12");
  const CmdRun r = headless_in(dir, 8, "4 press f12\n");
  ASSERT_EQ(r.status, 0) << r.out;
  int shots = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".png" && !cv::imread(e.path().string()).empty()) ++shots;
  EXPECT_EQ(shots, 1) << r.out;
}

TEST(GuiCapture, RecordWritesTheWindowsFrames) {
  const std::string dir = tmp("gui_video");
  const CmdRun r = headless_in(dir, 20, "4 video on\n14 video off\n");
  ASSERT_EQ(r.status, 0) << r.out;
  int folders = 0, frames = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory()) {
      ++folders;
      for (const auto& f : fs::directory_iterator(e.path()))
        if (!cv::imread(f.path().string()).empty()) ++frames;
    }
  EXPECT_EQ(folders, 1) << r.out;
  EXPECT_GE(frames, 9) << r.out;  // frames 4 .. 13 (or 14)
  EXPECT_LE(frames, 11) << r.out;
}

TEST(GuiCompare, ThreeConfigurationsSideBySide) {
  const std::string script = tmp("gui_compare.txt"), shot = tmp("gui_compare.png");
  write(script, "2 compare on\n");
  const CmdRun r = sh(kBin + " gui --headless --frames 30 --size 1280x720 --scene " + kScene +
                      " --script " + script + " --screenshot " + shot);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("lanes 3"), std::string::npos) << r.out;
  EXPECT_GT(colours(cv::imread(shot)), 200);
}

// A process of our own (the robot emulator), killed at the end of the test.
struct Child {
  pid_t pid = -1;
  ~Child() {
    if (pid > 0) {
      kill(pid, SIGTERM);
      waitpid(pid, nullptr, 0);
    }
  }
};

Child spawn(const std::vector<std::string>& args, const std::string& log) {
  return Child{panservo::test::spawn_process(args, log)};
}

TEST(GuiLink, MonitorsTheRobotOverASerialLineAndEStops) {
  panservo::test::PtyCable cable;
  const std::string emu_log = tmp("gui_emu.log");
  Child emu = spawn({kBin, "emulate", "--port", cable.a()}, emu_log);
  const std::string script = tmp("gui_link.txt"), shot = tmp("gui_link.png");
  write(script, "20 record on\n120 record off\n150 press e\n");
  const std::string dir = tmp("gui_link");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const CmdRun r =
      sh("cd " + dir + " && " + kBin + " gui --headless --frames 170 --size " +
         "1280x720 --robot serial:" + cable.b() + " --screenshot " + shot + " --script " + script);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("backend serial | host in control | link up"), std::string::npos) << r.out;
  EXPECT_GT(field(r.out, R"(robot moved ([0-9.]+) m)"), 0.05) << r.out;  // driven over the link
  EXPECT_NE(r.out.find("e-stop engaged"), std::string::npos) << r.out;
  // The recorded trace: the link's columns, rows over the 100 frames it was on.
  int traces = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".csv") {
      ++traces;
      const std::string text = slurp(e.path().string());
      EXPECT_NE(text.find("t,p1,p2,theta,alpha,"), std::string::npos);
      EXPECT_GT(std::count(text.begin(), text.end(), '\n'), 100) << e.path();
    }
  EXPECT_EQ(traces, 1);
  kill(emu.pid, SIGTERM);
  waitpid(emu.pid, nullptr, 0);
  emu.pid = -1;
  EXPECT_NE(slurp(emu_log).find("ESTOP"), std::string::npos) << slurp(emu_log);
}

TEST(GuiLink, OnboardRobotGetsGainChangesAsParams) {
  panservo::test::PtyCable cable;
  const std::string emu_log = tmp("gui_onboard_emu.log");
  Child emu = spawn({kBin, "emulate", "--port", cable.a(), "--onboard"}, emu_log);
  const std::string script = tmp("gui_onboard.txt");
  write(script, "25 set controller.k1 4\n");
  const CmdRun r =
      sh(kBin + " gui --headless --frames 50 --size 1280x720 --robot serial:" + cable.b() +
         " --script " + script);
  ASSERT_EQ(r.status, 0) << r.out;
  kill(emu.pid, SIGTERM);
  waitpid(emu.pid, nullptr, 0);
  emu.pid = -1;
  const std::string log = slurp(emu_log);
  EXPECT_NE(log.find("PARAMS accepted: k0=3 k1=4"), std::string::npos) << log << r.out;
  EXPECT_NE(r.out.find("robot in control | link up"), std::string::npos) << r.out;
}

TEST(GuiReplay, ScrubsARecordedRun) {
  const std::string trace = tmp("gui_replay.csv"), script = tmp("gui_replay.txt");
  ASSERT_EQ(sh(kBin + " sim --scene " + kScene + " --set sim.duration=5 --trace " + trace).status,
            0);
  write(script, "5 scrub 3.0\n");
  const CmdRun r = sh(kBin + " gui --headless --frames 12 --size 1280x720 --robot replay:" + trace +
                      " --script " + script);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("backend replay"), std::string::npos) << r.out;
  EXPECT_NEAR(field(r.out, R"(sim t ([0-9.]+) s)"), 3.0, 0.02) << r.out;  // paused at the scrub
}

// The Sweep panel as a user drives it: a 3 x 3 sweep of k0 and k1 with 2 starts runs in the
// background, a click on a heatmap cell puts its gains into the sliders (the saved scene) and
// its worst run (largest final_error, as panservo sweep's runs.csv says) into the views.
TEST(GuiSweep, PanelRunsASweepAndAClickLoadsACellAndItsWorstRun) {
  const std::string dir = tmp("gui_sweep");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string saved = dir + "/saved.toml", shot = dir + "/sweep.png";
  write(dir + "/script.txt",
        "2 sweep on\n"
        "3 sweep run controller.k0=1:8:3 controller.k1=0.5:4:3 starts=2\n"
        "4 wait sweep\n"
        "8 click cell 2 1\n"  // k0 = 8, k1 = 2.25: cell 2 * 3 + 1 = 7
        "14 save " +
            saved + "\n");
  const CmdRun r =
      sh(kBin + " gui --headless --deterministic --frames 18 --size 1280x720 --scene " + kScene +
         " --script " + dir + "/script.txt --screenshot " + shot);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("gui: sweep done: 18 runs over 9 cells"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gui: loaded sweep cell 7: controller.k0 = 8, controller.k1 = 2.25"),
            std::string::npos)
      << r.out;
  // The sliders' scene, and the simulation's controller, have the cell's gains; the saved
  // scene, with the run's seed, loads again.
  const panservo::Scene s = panservo::load_scene_file(saved);
  const std::string saved_seed =
      std::to_string(static_cast<std::uint64_t>(*panservo::get_param(s, "sim.seed")));
  EXPECT_DOUBLE_EQ(*panservo::get_param(s, "controller.k0"), 8.0);
  EXPECT_DOUBLE_EQ(*panservo::get_param(s, "controller.k1"), 2.25);
  EXPECT_DOUBLE_EQ(field(r.out, R"(k0 ([0-9.]+))"), 8.0) << r.out;
  EXPECT_DOUBLE_EQ(field(r.out, R"(k1 ([0-9.]+))"), 2.25) << r.out;

  // The same sweep from the command line: the cell's run with the largest final error is the
  // start and seed the GUI restarted from.
  const CmdRun cli = sh(kBin + " sweep --scene " + kScene +
                        " --grid controller.k0=1:8:3 --grid controller.k1=0.5:4:3 --starts 2 "
                        "--out " +
                        dir + "/cli");
  ASSERT_EQ(cli.status, 0) << cli.out;
  std::istringstream runs(slurp(dir + "/cli/runs.csv"));
  std::string line;
  std::getline(runs, line);
  std::vector<std::string> head;
  for (std::stringstream hs(line); std::getline(hs, line, ',');) head.push_back(line);
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  double worst = -1, p1 = 0, p2 = 0, theta = 0;
  std::string seed;
  while (std::getline(runs, line)) {
    std::vector<std::string> c;
    for (std::stringstream ls(line); std::getline(ls, line, ',');) c.push_back(line);
    if (c.size() != head.size() || c[col("cell")] != "7") continue;
    if (const double e = std::stod(c[col("final_error")]); e > worst) {
      worst = e;
      p1 = std::stod(c[col("p1_0")]);
      p2 = std::stod(c[col("p2_0")]);
      theta = std::stod(c[col("theta_0")]);
      seed = c[col("seed")];
    }
  }
  ASSERT_GE(worst, 0) << "no runs of cell 7 in " << dir << "/cli/runs.csv";
  EXPECT_NEAR(s.initial.p1, p1, 1e-6);
  EXPECT_NEAR(s.initial.p2, p2, 1e-6);
  EXPECT_NEAR(s.initial.theta, theta, 1e-6);
  EXPECT_EQ(saved_seed, seed);
  // The panel is drawn: its heatmap's colours are on screen.
  EXPECT_GT(colours(cv::imread(shot)), 200);
}

// Pixels of the task view (1280 x 720 with the default panel sizes) that differ between a and b
// by more than 24 in some channel, and the mean change of (G - R) over them.
int changed_pixels(const cv::Mat& a, const cv::Mat& b, double* green_shift) {
  int n = 0;
  double shift = 0;
  for (int y = 50; y < 690; ++y)
    for (int x = 345; x < 750; ++x) {
      const cv::Vec3b p = a.at<cv::Vec3b>(y, x), q = b.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - q[0]) <= 24 && std::abs(p[1] - q[1]) <= 24 && std::abs(p[2] - q[2]) <= 24)
        continue;
      ++n;
      shift += (p[1] - p[2]) - (q[1] - q[2]);
    }
  *green_shift = n ? shift / n : 0;
  return n;
}

// The basin overlay: toggled on, it is computed in the background for the current gains and
// drawn in the task view (mostly green on the example: most starts converge); a gain changed
// afterwards makes it stale until it is computed again.
TEST(GuiBasin, OverlayIsDrawnForTheCurrentGainsAndGoesStale) {
  const std::string dir = tmp("gui_basin");
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto run = [&](const std::string& name, const std::string& script) {
    write(dir + "/" + name + ".txt", script);
    return sh(kBin + " gui --headless --deterministic --frames 10 --size 1280x720 --scene " +
              kScene + " --script " + dir + "/" + name + ".txt --screenshot " + dir + "/" + name +
              ".png");
  };
  const CmdRun off = run("off", "2 press space\n");
  const CmdRun on = run("on", "2 press space\n3 press b\n4 wait basin\n");
  ASSERT_EQ(off.status, 0) << off.out;
  ASSERT_EQ(on.status, 0) << on.out;
  const std::regex label(
      R"(basin 25x19 for k0 3 k1 2 [^|]*: ([0-9]+) converged, ([0-9]+) lost, ([0-9]+) not settled)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(on.out, m, label)) << on.out;
  const int converged = std::stoi(m[1]), total = converged + std::stoi(m[2]) + std::stoi(m[3]);
  EXPECT_GT(total, 300) << on.out;  // of the 475 grid points, those in V
  EXPECT_GT(converged, total / 2) << on.out;
  EXPECT_EQ(on.out.find("(stale)"), std::string::npos) << on.out;
  EXPECT_EQ(off.out.find("basin"), std::string::npos) << off.out;
  double green = 0;
  const int n = changed_pixels(cv::imread(dir + "/on.png"), cv::imread(dir + "/off.png"), &green);
  EXPECT_GT(n, 405 * 640 / 10) << "the overlay changed too little of the task view";
  EXPECT_GT(green, 10) << "the overlay's cells are not mostly green";

  // k1 changed after the map: it says so, and is not recomputed before the change settles.
  const CmdRun stale =
      run("stale", "2 press space\n3 basin on\n4 wait basin\n6 set controller.k1 3.5\n");
  ASSERT_EQ(stale.status, 0) << stale.out;
  EXPECT_NE(stale.out.find("basin 25x19 for k0 3 k1 2 "), std::string::npos) << stale.out;
  EXPECT_NE(stale.out.find("(stale)"), std::string::npos) << stale.out;
  // Waited for: a fresh map for the new k1.
  const CmdRun fresh = run(
      "fresh", "2 press space\n3 basin on\n4 wait basin\n6 set controller.k1 3.5\n7 wait basin\n");
  ASSERT_EQ(fresh.status, 0) << fresh.out;
  EXPECT_NE(fresh.out.find("| basin 25x19 for k0 3 k1 3.5 "), std::string::npos) << fresh.out;
  EXPECT_EQ(fresh.out.find("(stale)"), std::string::npos) << fresh.out;
}

}  // namespace

namespace panservo {
namespace {

// Every live entry of the parameter table reaches the GUI: set through the path its slider or
// combo uses, it is in the scene the GUI saves. A new live entry is tested by being added.
TEST(GuiParams, EveryLiveTableEntryIsSetAndSaved) {
  const Scene base =
      load_scene_file(std::string(PANSERVO_SOURCE_DIR) + "/assets/scenes/default.toml");
  std::string script;
  std::vector<std::pair<std::string, double>> want;
  for (const ParamRef& p : all_params()) {
    const ParamInfo& i = p.info();
    if (!i.live() || !i.scalar()) continue;
    const double now = *get_param(base, i.key);
    const double v = i.type == ParamType::choice ? (now == 0 ? 1 : 0)
                     : i.slider.hi > i.slider.lo ? (i.slider.lo + i.slider.hi) / 2
                                                 : now + 1;
    ASSERT_TRUE(i.check(v).empty()) << i.key;
    want.emplace_back(std::string(i.key), v);
    script += "3 set " + std::string(i.key) + " " + std::to_string(v) + "\n";
  }
  ASSERT_GE(want.size(), 10u);
  const std::string saved = tmp("gui_params_saved.toml");
  std::remove(saved.c_str());
  script += "6 save " + saved + "\n";
  const std::string path = tmp("gui_params.txt");
  write(path, script);
  const CmdRun r =
      sh(kBin + " gui --headless --deterministic --frames 8 --size 1280x720 --script " + path);
  ASSERT_EQ(r.status, 0) << r.out;
  const Scene s = load_scene_file(saved);
  for (const auto& [key, v] : want)
    EXPECT_NEAR(*get_param(s, key), v, 1e-6) << key << "\n" << r.out;
}

}  // namespace
}  // namespace panservo
