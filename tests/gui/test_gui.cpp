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

// Runs a shell command with its own settings folder (no state from other runs; one per test,
// as ctest runs the tests in parallel processes).
CmdRun sh(const std::string& cmd) {
  const std::string cfg = ::testing::TempDir() + "panservo-gui-config-" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name();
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
  // With no computation of a panel's running, no frame waits (GuiApp::frame_period).
  EXPECT_NE(r.out.find(" | paced 0 frames"), std::string::npos) << r.out;
}

// While a basin map is computed, the window's frames are given a 30 Hz period (the map gets
// the cores llvmpipe would draw with), and once it is drawn they are not.
TEST(GuiWindow, FramesWaitOnlyWhileABasinMapIsComputed) {
  ASSERT_EQ(std::system("command -v xvfb-run >/dev/null"), 0) << "xvfb-run is missing";
  const std::string script = tmp("gui_paced.txt");
  // Frame 3 starts the map (it runs past that frame's end); frame 4 waits for it to be drawn.
  write(script, "3 basin on\n4 wait basin\n");
  const CmdRun r = sh("xvfb-run -a -s '-screen 0 1280x800x24' " + kBin + " gui --scene " + kScene +
                      " --frames 20 --size 1280x800 --script " + script);
  ASSERT_EQ(r.status, 0) << r.out;
  ASSERT_NE(r.out.find("gui: basin 25x19"), std::string::npos) << r.out;
  const double paced = field(r.out, R"(\| paced ([0-9]+) frames)");
  EXPECT_GE(paced, 1) << r.out;  // frame 3
  EXPECT_LE(paced, 2) << r.out;  // none of frames 5 to 20
}

// Issue 21, item 4: with no settings the first window is the screen's work area (not the
// 1600x900 that ran off a 1280x800 screen); a saved size larger than the screen is cut to it,
// a smaller one is restored.
TEST(GuiWindow, FirstWindowFitsTheScreenAndNoLargerSizeIsRestored) {
  ASSERT_EQ(std::system("command -v xvfb-run >/dev/null"), 0) << "xvfb-run is missing";
  const std::string cfg = tmp("panservo-gui-config-fit");
  fs::remove_all(cfg);
  fs::create_directories(cfg);
  const std::string shot = tmp("gui_fit.png");
  const auto run = [&](const std::string& saved) {
    if (!saved.empty()) write(cfg + "/gui.toml", saved);
    fs::remove(shot);
    const CmdRun r = panservo::test::run_command(
        "PANSERVO_CONFIG_DIR=" + cfg + " xvfb-run -a -s '-screen 0 1280x800x24' " + kBin +
        " gui --scene " + kScene + " --frames 3 --screenshot " + shot);
    EXPECT_EQ(r.status, 0) << r.out;
    const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
    EXPECT_FALSE(img.empty()) << r.out;
    return std::pair{r.out, img.empty() ? cv::Size() : img.size()};
  };
  const auto [fresh, fresh_size] = run("");
  EXPECT_NE(fresh.find("gui: window 1280x800, work area 1280x800"), std::string::npos) << fresh;
  EXPECT_EQ(fresh_size, cv::Size(1280, 800));
  // What it saved reads back as the same size.
  EXPECT_NE(slurp(cfg + "/gui.toml").find("window_w = 1280"), std::string::npos);
  const auto [big, big_size] = run("window_w = 3000\nwindow_h = 2000\n");
  EXPECT_NE(big.find("gui: window 1280x800"), std::string::npos) << big;
  EXPECT_EQ(big_size, cv::Size(1280, 800));
  const auto [small, small_size] = run("window_w = 1000\nwindow_h = 700\n");
  EXPECT_NE(small.find("gui: window 1000x700"), std::string::npos) << small;
  EXPECT_EQ(small_size, cv::Size(1000, 700));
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

// A registered view the views panel does not lay out itself (render/views.hpp: the camera
// view) reaches the GUI by its registration alone: an item of the View menu, a window.
TEST(GuiScript, ARegisteredViewOpensInAWindowOfItsOwn) {
  const std::string script = tmp("gui_view_script.txt");
  write(script, "2 where items\n5 view camera on\n6 view task on\n20 view camera off\n");
  const std::string vision = std::string(PANSERVO_SOURCE_DIR) + "/assets/scenes/vision.toml";
  const CmdRun r = sh(kBin + " gui --headless --deterministic --frames 30 --size 1280x720 " +
                      "--scene " + vision + " --script " + script);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("gui: item window:camera view at window pixel"), std::string::npos) << r.out;
  // The task view is laid out by the panel, not listed as another view.
  EXPECT_NE(r.out.find("No view task outside the task views"), std::string::npos) << r.out;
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
  const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
  EXPECT_GT(colours(img), 200);
  // Every lane has its prediction ...
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(lane ghosts ([0-9]+) ([0-9]+) ([0-9]+))")))
      << r.out;
  for (int i = 1; i <= 3; ++i) EXPECT_GT(std::stol(m[i]), 100) << "lane " << i << ": " << r.out;
  // ... and its run in the plots (the right-hand column) in its colour: orange and green
  // beside lane 1's blue.
  const cv::Mat plots =
      img(cv::Rect(img.cols * 2 / 3, img.rows / 3, img.cols / 3, img.rows * 2 / 3));
  const auto count = [&](auto pred) {
    int n = 0;
    for (int y = 0; y < plots.rows; ++y)
      for (int x = 0; x < plots.cols; ++x) n += pred(plots.at<cv::Vec3b>(y, x));
    return n;
  };
  EXPECT_GT(
      count([](const cv::Vec3b& p) { return p[2] > 190 && p[1] > 80 && p[1] < 130 && p[0] < 40; }),
      50)
      << "no orange (lane 2) in the plots";
  EXPECT_GT(
      count([](const cv::Vec3b& p) { return p[1] > 110 && p[1] < 160 && p[2] < 60 && p[0] < 90; }),
      50)
      << "no green (lane 3) in the plots";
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
  // The coarse grid's map (its points are the whole grid's) came first, drawn while refining.
  const std::size_t coarse = on.out.find("gui: basin 13x10 for k0 3 k1 2");
  ASSERT_NE(coarse, std::string::npos) << on.out;
  EXPECT_LT(coarse, on.out.find("gui: basin 25x19")) << on.out;
  EXPECT_NE(on.out.find("(refining)", coarse), std::string::npos) << on.out;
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

// ---- The GUI driven through a real X server with real input (xdotool) ----

bool have_xdotool() {
  return std::system("command -v xdotool >/dev/null && command -v xvfb-run >/dev/null") == 0;
}

// Runs `panservo gui ARGS` in a real 1280x800 window under Xvfb and drives it with xdotool:
// once the GUI has printed `ready` (a line of its output, e.g. "gui: first frame"), `actions`
// run as shell with $W the window's id and $LOG the GUI's output; then Ctrl+Q quits it through
// the keyboard. Returns the GUI's output, with the exit status of the whole. Taps of one key
// are sent 40 ms apart: GLFW takes a release and a press of the same key within 20 ms for the
// X server's autorepeat (no person taps that fast); each tap itself has zero length.
// A file of this test's own: ctest runs tests in parallel processes sharing the temporary
// folder.
std::string own_file(const std::string& prefix, const std::string& ext) {
  return tmp(prefix + ::testing::UnitTest::GetInstance()->current_test_info()->name() + ext);
}

CmdRun in_window(const std::string& args, const std::string& actions,
                 const std::string& ready = "gui: first frame",
                 const std::string& screen = "1280x800") {
  const std::string sh_path = own_file("gui_xdo_", ".sh");
  write(sh_path,
        "LOG=$(mktemp)\n"
        "timeout 120 " +
            kBin + " gui --size 1280x800 " + args +
            " >$LOG 2>&1 &\n"
            "pid=$!\n"
            "trap 'kill $pid 2>/dev/null; rm -f $LOG' EXIT\n"
            // Waits for readiness (the GUI's own line), never for a fixed time.
            "i=0; until grep -q '" +
            ready +
            "' $LOG; do\n"
            "  kill -0 $pid 2>/dev/null || { cat $LOG; exit 3; }\n"
            "  i=$((i+1)); [ $i -gt 1200 ] && { echo 'no ready line'; cat $LOG; exit 4; }\n"
            "  sleep 0.05; done\n"
            // w PATTERN N: waits until the GUI has printed N lines matching PATTERN.
            "w() { i=0; until [ $(grep -c \"$1\" $LOG) -ge $2 ]; do i=$((i+1));\n"
            "  [ $i -gt 400 ] && { echo \"no line $1\"; break; }; sleep 0.05; done; }\n"
            "W=$(xdotool search --name '^panservo' | head -1)\n"
            "xdotool windowfocus --sync $W\n"
            // pos WHAT: X and Y of the first "gui: WHAT at window pixel X Y" line.
            "pos() { set -- $(grep -m1 \"$1 at window pixel\" $LOG); X=$6; Y=$7; }\n"
            // press: the left button down at X, Y; by DX DY: the pointer to X+DX, Y+DY.
            // to [XDOTOOL...]: the pointer to X, Y, then the rest of an xdotool chain.
            "to() { xdotool mousemove --window $W $X $Y \"$@\"; }\n"
            "press() { to; sleep 0.3; xdotool mousedown 1; sleep 0.3; }\n"
            "by() { xdotool mousemove --window $W $((X+$1)) $((Y+$2)); sleep 0.1; }\n" +
            actions +
            // Ctrl+Q through the keyboard, again while the GUI is still up (it may still be
            // working through the taps queued before it).
            "\nn=0; while kill -0 $pid 2>/dev/null && [ $n -lt 40 ]; do\n"
            "  xdotool key ctrl+q; n=$((n+1)); sleep 0.5; done\n"
            "wait $pid; st=$?\n"
            "cat $LOG\n"
            "exit $st\n");
  return sh("xvfb-run -a -s '-screen 0 " + screen + "x24' sh " + sh_path);
}

// in_window on the model example with a script of this test's own (`script` text).
CmdRun with_script(const std::string& script_text, const std::string& actions,
                   const std::string& ready = "gui: first frame",
                   const std::string& screen = "1280x800") {
  const std::string script = own_file("gui_script_", ".txt");
  write(script, script_text);
  return in_window("--scene " + kScene + " --script " + script, actions, ready, screen);
}

// at NAME: $X and $Y of the widget's last "gui: item NAME at" line (script `where items`).
const std::string kAt =
    "at() { L=$(grep \"item $1 at\" $LOG | tail -1); X=$(echo $L | awk '{print $(NF-1)}');\n"
    "  Y=$(echo $L | awk '{print $NF}'); }\n"
    // go NAME: waits for the widget's line, then at NAME.
    "go() { w \"item $1 at\" 1; at \"$1\"; }\n";

// in_window on the model example with named widgets printing where they are (`where items`,
// and `extra` script lines) and `at NAME` defined for the actions.
CmdRun with_items(const std::string& actions, const std::string& ready = "gui: first frame",
                  const std::string& extra = "", const std::string& screen = "1280x800") {
  return with_script("3 where items\n" + extra, kAt + actions, ready, screen);
}

// Key taps of zero length (xdotool's press and release in one event batch) are each seen:
// paused from the first frame, R (back to tick 0: the simulation ran a few ticks before the
// pause) then four taps of S are four control ticks; what is drawn is the instant the
// simulation is at.
TEST(GuiInput, EveryKeyTapIsSeenAndThePausedViewIsTheSimulationsState) {
  if (!have_xdotool()) GTEST_SKIP() << "xdotool is missing (Debian package xdotool)";
  const CmdRun r = with_script("1 press space\n3 where goal\n",
                               "xdotool key --delay 40 r s s s s\n"
                               // Ctrl+S opens the Save dialog and does not also step.
                               "xdotool key ctrl+s\n",
                               "gui: goal at window pixel");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(field(r.out, R"(\| ticks ([0-9]+))"), 4) << r.out;
  // The view draws the last tick evaluated, one control period (2 ms) behind the plant's clock.
  EXPECT_NEAR(field(r.out, R"(drawn t ([0-9.]+))"), field(r.out, R"(sim t ([0-9.]+) s)"), 0.0021)
      << r.out;
}

// A chord whose modifier is let go first (Ctrl down, D down, Ctrl up, D up, as xdotool sends
// Ctrl+D), all four events at once: each is seen as Ctrl+D (the plots' CSV export).
TEST(GuiInput, AChordWhoseModifierIsReleasedFirstIsSeen) {
  if (!have_xdotool()) GTEST_SKIP() << "xdotool is missing (Debian package xdotool)";
  const CmdRun r =
      in_window("--scene " + kScene,
                "for n in 1 2 3 4 5; do\n"
                "  xdotool keydown --delay 0 ctrl d keyup --delay 0 ctrl d\n"
                "  i=0; until [ $(grep -c 'plots CSV' $LOG) -ge $n ]; do i=$((i+1));\n"
                "    [ $i -gt 200 ] && { echo \"chord $n not seen\"; break; }; sleep 0.05; done\n"
                "done\n");
  ASSERT_EQ(r.status, 0) << r.out;
  std::istringstream in(r.out);
  int seen = 0;
  std::smatch m;
  for (std::string line; std::getline(in, line);)
    if (std::regex_search(line, m, std::regex(R"(plots CSV (\S+):)"))) {
      ++seen;
      fs::remove(m[1].str());
    }
  EXPECT_EQ(seen, 5) << r.out;
}

// Reset (key R) while paused puts the clock and the robot back at the start at once, without a
// Step; so does dragging the start with the mouse while paused.
TEST(GuiInput, PausedResetAndStartDragAreDrawnAtOnce) {
  if (!have_xdotool()) GTEST_SKIP() << "xdotool is missing (Debian package xdotool)";
  const CmdRun r = with_script(
      "1 press space\n3 where robot\n",
      "xdotool key --delay 40 s s s s s r\n"
      // A drag of the robot by 40 px to the right, with the user's pauses between the steps.
      "pos robot; press; for d in 10 20 30 40; do by $d 0; done\n"
      "sleep 0.3; xdotool mouseup 1; sleep 0.3\n",
      "gui: robot at window pixel");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(field(r.out, R"(\| ticks ([0-9]+))"), 0) << r.out;  // R: back at the start
  EXPECT_NEAR(field(r.out, R"(drawn t ([0-9.]+))"), 0.0, 1e-9) << r.out;
  EXPECT_EQ(field(r.out, R"(drags: goal ([0-9]+))"), 0) << r.out;
  EXPECT_EQ(field(r.out, R"(start ([0-9]+) shove)"), 1) << r.out;
  // The robot is drawn where the new start is, though the simulation never stepped.
  const double start = field(r.out, R"(start \(([-0-9.]+),)");
  EXPECT_GT(start, 0.85) << r.out;  // moved right of 0.8
  EXPECT_NEAR(field(r.out, R"(drawn t [0-9.]+ robot \(([-0-9.]+),)"), start, 1e-4) << r.out;
}

// Running, a press on a robot that stands on the goal shoves the robot; the goal stays.
TEST(GuiInput, PressOnARobotOnTheGoalShovesTheRobot) {
  if (!have_xdotool()) GTEST_SKIP() << "xdotool is missing (Debian package xdotool)";
  std::string text = slurp(kScene);
  text.replace(text.find("p = [0.8, -3.5]"), 15, "p = [0.0, -2.0]");
  text.replace(text.find("theta = 1.5708"), 14, "theta = 1.5708");
  text.replace(text.find("alpha = 0.25"), 12, "alpha = 0.0");
  const std::string scene = tmp("gui_on_goal.toml"), script = tmp("gui_on_goal.txt");
  write(scene, text);
  write(script, "3 where goal\n");
  const CmdRun r = in_window("--scene " + scene + " --script " + script,
                             "pos goal; press; for d in 15 30 45 60; do by $d $d; done\n"
                             "sleep 0.5; xdotool mouseup 1\n",
                             "gui: goal at window pixel");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(field(r.out, R"(drags: goal ([0-9]+))"), 0) << r.out;
  EXPECT_EQ(field(r.out, R"(shove ([0-9]+))"), 1) << r.out;
  EXPECT_NEAR(field(r.out, R"(goal \(([-0-9.]+),)"), 0.0, 1e-9) << r.out;
  EXPECT_NEAR(field(r.out, R"(goal \([-0-9.]+, ([-0-9.]+),)"), -2.0, 1e-9) << r.out;
  EXPECT_GT(field(r.out, R"(robot moved ([0-9.]+) m)"), 0.01) << r.out;
}

// The plots through the mouse and keys: Z freezes the time window, hovering gives the values
// at the cursor (with a cursor line, seen in the Ctrl+P export), the wheel zooms about the
// pointer, a drag pans, Ctrl+D writes the window's samples, a double-click follows the run again.
TEST(GuiInput, PlotsHoverZoomPanFreezeAndExport) {
  if (!have_xdotool()) GTEST_SKIP() << "xdotool is missing (Debian package xdotool)";
  const CmdRun r = with_script(
      "400 where plots\n",
      "set -- $(grep -m1 'plots at window pixel' $LOG)\n"
      "X=$(($6 + $9 / 5)); Y=$7; PW=$9\n"  // t = 4 s of the window [0, 20]
      "echo \"pointer $X $Y width $PW\"\n"
      "xdotool key z; w 'plots window.*frozen' 1\n"
      "to; w 'plots cursor' 1\n"
      "xdotool key ctrl+p; w 'plots PNG' 1\n"
      "for n in 2 3 4; do xdotool click 4; w 'plots window.*frozen' $n; done\n"
      "xdotool key ctrl+d; w 'plots CSV' 1\n"
      "xdotool mousedown 1; sleep 0.1\n"
      "for d in 15 30 45 60; do xdotool mousemove --window $W $((X-d)) $Y; sleep 0.1; done\n"
      "xdotool mouseup 1; sleep 0.2\n"
      "to; sleep 0.2\n"
      // A double-click is two clicks within 0.3 s of the GUI's clock: on a loaded machine,
      // with slow frames, it may take the user another try.
      "for k in 1 2 3 4 5; do xdotool click --repeat 2 --delay 60 1; i=0\n"
      "  until grep -q following $LOG || [ $i -gt 40 ]; do i=$((i+1)); sleep 0.05; done\n"
      "  grep -q following $LOG && break; done\n",
      "plots at window pixel");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string& out = r.out;
  const double pw = field(out, R"(pointer [0-9]+ [0-9]+ width ([0-9]+))");
  const double px = field(out, R"(pointer ([0-9]+))");
  const double x0 = field(out, R"(plots at window pixel ([0-9]+))");
  ASSERT_GT(pw, 100) << out;
  // Z froze the window where it followed: 20 s wide (where it starts depends on how far the
  // run had got, which the machine's load decides).
  std::vector<std::pair<double, double>> windows;
  const std::regex win(R"(plots window ([-0-9.]+) ([-0-9.]+) s frozen)");
  for (auto it = std::sregex_iterator(out.begin(), out.end(), win); it != std::sregex_iterator();
       ++it)
    windows.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]));
  ASSERT_GE(windows.size(), 5u) << out;
  const double a0 = windows[0].first;
  EXPECT_NEAR(windows[0].second - a0, 20, 1e-9) << out;
  // The readout is the sample under the pointer (a fifth of the way along), to a pixel's
  // worth of time.
  const double tc = field(out, R"(plots cursor t ([0-9.]+))");
  const double t_pointer = a0 + (px - x0) / pw * 20;
  EXPECT_NEAR(tc, t_pointer, 20 / pw + 0.01) << out;
  EXPECT_GT(field(out, R"(plots cursor t [0-9.]+ phi ([0-9.e+-]+))"), 0) << out;
  // Three wheel notches zoom in about the pointer by 1.15 each: the time under it stays.
  const double f = std::pow(1.15, -3);
  EXPECT_NEAR(windows[3].second - windows[3].first, 20 * f, 1e-3) << out;
  EXPECT_NEAR(windows[3].first, t_pointer - (t_pointer - a0) * f, 0.05) << out;
  // The drag of 60 px to the left shows later times by 60 px worth, the width kept.
  const auto& last = windows.back();
  EXPECT_NEAR(last.second - last.first, 20 * f, 1e-3) << out;
  EXPECT_NEAR(last.first - windows[3].first, 60 / pw * 20 * f, 0.02) << out;
  // The CSV holds the samples of the window shown (the zoomed one).
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(plots CSV (\S+): ([0-9]+) samples)"))) << out;
  const std::string csv = m[1];
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,phi,eta,e_norm,theta_r,v1,v3,u2,status");
  long rows = 0;
  while (std::getline(in, line)) {
    const double t = std::stod(line);
    EXPECT_GE(t, windows[3].first - 1e-6);
    EXPECT_LE(t, windows[3].second + 1e-6);
    ++rows;
  }
  EXPECT_EQ(rows, std::stol(m[2]));
  EXPECT_GT(rows, 10);
  fs::remove(csv);
  // The PNG is the plots as drawn, the cursor line at the pointer (dark from top to bottom).
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(plots PNG (\S+):)"))) << out;
  const cv::Mat png = cv::imread(m[1].str(), cv::IMREAD_COLOR);
  fs::remove(m[1].str());
  ASSERT_FALSE(png.empty()) << out;
  EXPECT_NEAR(png.cols, pw + 70, 1) << out;
  const auto dark_in_column = [&](int x) {
    int n = 0;
    for (int y = 0; y < png.rows; ++y) {
      const cv::Vec3b c = png.at<cv::Vec3b>(y, x);
      n += c[0] < 60 && c[1] < 60 && c[2] < 60;
    }
    return n;
  };
  const int cx = static_cast<int>(px - x0) + 58;
  int at_cursor = 0;
  for (int x = cx - 2; x <= cx + 2; ++x) at_cursor = std::max(at_cursor, dark_in_column(x));
  EXPECT_GT(at_cursor, png.rows / 2) << "cursor column " << cx;
  EXPECT_LT(dark_in_column(cx - 30), png.rows / 10);
  // A double-click follows the run again.
  EXPECT_NE(out.find("s following"), std::string::npos) << out;
}

// Through the mouse and keys: a slider's tooltip names its symbol and equation (the parameter
// table's), L and the status bar's button show and hide the Log window, and File > Bundled
// scenes opens one of the scenes that come with panservo.
TEST(GuiInput, TooltipLogWindowAndBundledScenesMenu) {
  if (!have_xdotool()) GTEST_SKIP() << "xdotool is missing (Debian package xdotool)";
  const CmdRun r = with_items(
      "go param:controller.k1; to; w 'tooltip controller.k1' 1\n"
      "xdotool key l; w 'item window:Log at' 1\n"
      "at button:log; to click 1\n"
      "sleep 0.3; xdotool key l; w 'item window:Log at' 2\n"
      "at menu:File; to click 1\n"
      "w 'item menu:Bundled scenes at' 1; at 'menu:Bundled scenes'; BY=$Y\n"
      "to; go scene:slippery\n"
      "xdotool mousemove --window $W $X $BY; sleep 0.2\n"
      "to; sleep 0.2; xdotool click 1\n"
      "w 'opened .*slippery.toml' 1\n",
      "gui: item param:controller.k1");
  ASSERT_EQ(r.status, 0) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(gui: tooltip controller.k1: ([^\n]*))")))
      << r.out;
  EXPECT_NE(m[1].str().find("k1"), std::string::npos) << m[1];
  EXPECT_NE(m[1].str().find("eq."), std::string::npos) << "names no equation: " << m[1];
  const auto count = [&](const std::string& what) {
    long n = 0;
    for (std::size_t at = r.out.find(what); at != std::string::npos; at = r.out.find(what, at + 1))
      ++n;
    return n;
  };
  // Shown by L, hidden by the button, shown again by L.
  EXPECT_EQ(count("item window:Log at"), 2) << r.out;
  EXPECT_NE(r.out.find("gui: info: opened "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("slippery.toml"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| backend box2d"), std::string::npos) << "slippery is a Box2D scene";
}

long count_of(const std::string& text, const std::string& what) {
  long n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// A value typed into a slider (Ctrl+click) with no delay between keys is applied once, on
// Enter, whole: a bad one is refused once, never applied in part ("2" of "2e6").
TEST(GuiTyping, ATypedSliderValueIsAppliedOnEnterWholeAndRefusedOnce) {
  if (!have_xdotool()) GTEST_SKIP() << "xdotool is missing (Debian package xdotool)";
  const CmdRun r = with_items(
      "go param:controller.k1; to keydown ctrl click 1 keyup ctrl\n"
      "xdotool type --delay 0 2e6; xdotool key Return\n"
      "w 'must be <= 1e+06' 1\n"
      "to keydown ctrl click 1 keyup ctrl\n"
      "xdotool type --delay 0 0.25; xdotool key Return\n"
      "w 'value controller.k1 = ' 1\n"
      "w 'predicted in the frame that committed controller.k1' 1\n",
      "gui: item param:controller.k1");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(count_of(r.out, "gui: error: controller.k1: must be <= 1e+06"), 1) << r.out;
  EXPECT_EQ(count_of(r.out, "gui: value controller.k1 = "), 1) << r.out;
  const std::size_t applied = r.out.find("gui: value controller.k1 = 0.25\n");
  ASSERT_NE(applied, std::string::npos) << r.out;
  // The prediction with the new value is computed in the frame Enter committed it, before
  // that frame's views are drawn: the next line of the trace.
  const std::size_t next = applied + std::string("gui: value controller.k1 = 0.25\n").size();
  EXPECT_EQ(r.out.compare(next, 49, "gui: predicted in the frame that committed contro"), 0)
      << r.out;
}

// Every character typed right after Ctrl+A arrives (no pause between the keys), and Tab
// commits the field.
TEST(GuiTyping, CharactersRightAfterSelectAllArrive) {
  if (!have_xdotool()) GTEST_SKIP() << "xdotool is missing (Debian package xdotool)";
  const CmdRun r = with_items(
      "go field:starts; to click 1\n"
      "xdotool key --delay 0 ctrl+a; xdotool type --delay 0 117; xdotool key --delay 0 Tab\n"
      "w 'value starts = ' 1\n"
      "to click 1\n"
      "xdotool key --delay 0 ctrl+a; xdotool type --delay 0 12; xdotool key --delay 0 Tab\n"
      "w 'value starts = ' 2\n",
      "gui: item field:starts", "3 sweep on\n");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("gui: value starts = 117\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gui: value starts = 12\n"), std::string::npos) << r.out;
}

// The real window resized to 800x600, 1920x1080 and back to 1280x800: the Controls, the task
// view and the right column side by side, none overlapping, the task view at least a third of
// the window; the screenshot is the window's size; the widths the window squeezed are not
// what it remembers.
TEST(GuiLayout, EverySizeFromSmallToLargeKeepsEveryPanelInSight) {
  if (!have_xdotool()) GTEST_SKIP() << "xdotool is missing (Debian package xdotool)";
  const CmdRun r = with_items(
      "for s in '800 600' '1920 1080' '1280 800'; do\n"
      "  xdotool windowsize --sync $W $s; w \"gui: layout ${s}\" 1\n"
      "  n=$(grep -c 'done: screenshot' $LOG); xdotool key F12; w 'done: screenshot' $((n+1))\n"
      "done\n",
      "gui: layout 1280 800", "", "1920x1080");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::regex line(
      R"(gui: layout (\d+) (\d+) controls 0 (\d+) task (\d+) (\d+) right (\d+) (\d+))");
  int seen = 0;
  for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), line);
       it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    const int w = std::stoi(m[1]), left = std::stoi(m[3]), t0 = std::stoi(m[4]),
              t1 = std::stoi(m[5]), right0 = std::stoi(m[6]), right1 = std::stoi(m[7]);
    EXPECT_GE(left, 150) << m[0];
    EXPECT_LE(left, t0) << m[0];
    EXPECT_GE(t1 - t0, w / 3 - 1) << "the task view " << m[0];
    EXPECT_LE(t1, right0) << m[0];
    EXPECT_EQ(right1, w) << m[0];
    EXPECT_GE(right1 - right0, 150) << m[0];
    ++seen;
  }
  EXPECT_GE(seen, 3) << r.out;  // 1280x800 (the first size, and the last), 800x600, 1920x1080
  // No named button (the transport's, the plots') is cut by its window's edge at any size.
  EXPECT_EQ(r.out.find("gui: clipped"), std::string::npos) << r.out;
  for (const char* item : {"button:reset", "button:PNG"})
    EXPECT_NE(r.out.find(std::string("gui: item ") + item), std::string::npos) << item;
  for (const char* size : {"800 600", "1920 1080"})
    EXPECT_NE(r.out.find(std::string("gui: layout ") + size), std::string::npos) << r.out;
  // Each screenshot is the whole window at its size then.
  std::vector<std::pair<int, int>> sizes;
  const std::regex shot(R"(gui: done: screenshot (\S+))");
  for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), shot);
       it != std::sregex_iterator(); ++it) {
    const std::string path = (*it)[1];
    const cv::Mat img = cv::imread(path);
    std::filesystem::remove(path);
    ASSERT_FALSE(img.empty()) << path;
    sizes.emplace_back(img.cols, img.rows);
  }
  std::sort(sizes.begin(), sizes.end());
  const std::vector<std::pair<int, int>> expected = {{800, 600}, {1280, 800}, {1920, 1080}};
  EXPECT_EQ(sizes, expected);
}

// Tab moves from field to field, so a shortcut typed then goes to the field; Escape leaves
// the field and the shortcut acts again.
TEST(GuiTyping, EscapeLeavesATextFieldAndShortcutsActAgain) {
  if (!have_xdotool()) GTEST_SKIP() << "xdotool is missing (Debian package xdotool)";
  const CmdRun r = with_items(
      "go field:starts; to click 1\n"
      "xdotool key --delay 40 Tab b Escape b\n"
      "w 'value basin = ' 1\n",
      "gui: item field:starts", "3 sweep on\n");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(count_of(r.out, "gui: value basin = "), 1) << r.out;
  EXPECT_NE(r.out.find("gui: value basin = 1\n"), std::string::npos) << r.out;
}

// A serial port that does not exist: no robot is drawn, the status bar and the link panel say
// so, and the GUI keeps running (the port is tried again in the background).
TEST(GuiLink, AMissingPortDrawsNoRobotAndSaysSo) {
  const std::string shot = tmp("gui_noport.png");
  const CmdRun r = sh(kBin +
                      " gui --headless --frames 20 --size 1280x720 --robot "
                      "serial:/dev/does-not-exist@115200 --screenshot " +
                      shot);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("link lost | no robot drawn"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("drawn t"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("robot (nan, nan)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cannot open the port"), std::string::npos) << r.out;  // in the log
}

// Scrubbing a replay, forwards then backwards: the instant drawn (robot, readouts, |e| and
// theta_r from the controller run again) is the scrubbed one, and the trace ends there.
TEST(GuiReplay, ScrubbingForwardAndBackShowsTheScrubbedInstant) {
  const std::string trace = tmp("gui_scrub.csv"), script = tmp("gui_scrub.txt");
  ASSERT_EQ(sh(kBin + " sim --scene " + kScene + " --set sim.duration=14 --trace " + trace).status,
            0);
  for (const double to : {12.0, 2.2}) {
    write(script, "5 scrub 12\n" + std::string(to < 12 ? "8 scrub 2.2\n" : ""));
    const CmdRun r =
        sh(kBin + " gui --headless --frames 14 --size 1280x720 --robot replay:" + trace +
           " --script " + script);
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NEAR(field(r.out, R"(drawn t ([0-9.]+))"), to, 0.011) << r.out;
    EXPECT_NEAR(field(r.out, R"(sim t ([0-9.]+) s)"), to, 0.021) << r.out;
    EXPECT_GT(field(r.out, R"(\|e\| ([0-9.]+))"), 1e-4) << r.out;
  }
}

// An invalid scene's error is in the status bar along the bottom edge, in sight at 1280x720
// whatever the Controls panel holds, and in the log.
TEST(GuiMessages, AnErrorIsInTheStatusBarAndTheLog) {
  const std::string bad = tmp("gui_bad_status.toml"), script = tmp("gui_status.txt");
  write(bad, "[controller]\nk0 = -1\n");
  const std::string ok_shot = tmp("gui_status_ok.png"), bad_shot = tmp("gui_status_bad.png");
  write(script, "3 open " + bad + "\n");
  const std::string gui = kBin + " gui --headless --deterministic --frames 8 --size 1280x720 " +
                          "--scene " + kScene + " --screenshot ";
  const CmdRun bad_run = sh(gui + bad_shot + " --script " + script);
  write(script, "3 press s\n");
  const CmdRun ok_run = sh(gui + ok_shot + " --script " + script);
  ASSERT_EQ(bad_run.status, 0) << bad_run.out;
  ASSERT_EQ(ok_run.status, 0) << ok_run.out;
  EXPECT_NE(bad_run.out.find("gui: error: Could not open the scene"), std::string::npos)
      << bad_run.out;
  // The bottom rows: red text of the error in one, none in the other.
  auto reddish = [](const cv::Mat& img) {
    int n = 0;
    for (int y = img.rows - 22; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
        n += p[2] > 200 && p[1] < 140 && p[0] < 140;
      }
    return n;
  };
  EXPECT_GT(reddish(cv::imread(bad_shot)), 40 + reddish(cv::imread(ok_shot)));
}

// The back-end's limits per run: on the slippery scene the Box2D robot's commands hit them.
TEST(GuiLimits, SaturatedTicksAreCountedPerLimit) {
  const CmdRun r =
      sh(kBin + " gui --headless --deterministic --frames 240 --size 1280x720 --scene " +
         std::string(PANSERVO_SOURCE_DIR) + "/assets/scenes/slippery.toml");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("| saturated "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gui: warning: command saturates: "), std::string::npos) << r.out;
  // One warning per burst, however the limits alternate in it: a burst's end is summed up in
  // the log before the next warning.
  std::istringstream in(r.out);
  int open = 0, bursts = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.find("gui: warning: command saturates: ") != std::string::npos) {
      EXPECT_EQ(open, 0) << "a second warning in one burst:\n" << r.out;
      open = 1;
      ++bursts;
    }
    if (line.find("gui: info: saturated from t = ") != std::string::npos) {
      EXPECT_EQ(open, 1) << line;
      open = 0;
    }
  }
  EXPECT_GE(bursts, 1);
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
