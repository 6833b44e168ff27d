// panservo render end to end: defaults, one image, and the refusals (bad size, unwritable
// folder, no EGL platform), each with a clear message and a non-zero exit.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <thread>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/process.hpp"
#include "panservo/render/image_compare.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int status;
  std::string output;
};

Result run(const std::string& args, const std::string& env = {}) {
  const std::string cmd =
      env + " " + std::string(PANSERVO_BINARY_DIR) + "/panservo " + args + " 2>&1";
  Result r{-1, {}};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.output += buf;
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(PANSERVO_BINARY_DIR) / "tests" / "render" / "scratch" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(RenderCommand, DefaultsRenderASequenceAndSayWhere) {
  const fs::path d = scratch("defaults");
  const Result r = run("render", "cd " + d.string() + " &&");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("panservo-frames"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frames/s"), std::string::npos) << r.output;
  // 5 s at 30 fps: frames 0 .. 150.
  EXPECT_TRUE(fs::exists(d / "panservo-frames" / "frame_00000.png"));
  EXPECT_TRUE(fs::exists(d / "panservo-frames" / "frame_00150.png"));
  EXPECT_FALSE(fs::exists(d / "panservo-frames" / "frame_00151.png"));
}

TEST(RenderCommand, OneImageAtATimeWithVerboseRenderer) {
  const fs::path d = scratch("at");
  const Result r =
      run("render --at 1.5 --view task --size 320x240 --verbose --out " + (d / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("GL renderer:"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(d / "out" / "frame_00045.png")) << r.output;
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d / "out")) ++n;
  EXPECT_EQ(n, 1);
}

TEST(RenderCommand, VideoIsWritten) {
  const fs::path d = scratch("video");
  const Result r = run("render --duration 0.5 --fps 10 --size 320x240 --view plots --out " +
                       (d / "f").string() + " --video " + (d / "v.avi").string());
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(fs::exists(d / "v.avi"));
  EXPECT_GT(fs::file_size(d / "v.avi"), 1000u);
  EXPECT_TRUE(fs::exists(d / "f" / "frame_00005.png"));
}

TEST(RenderCommand, BadSizeIsRefused) {
  for (const char* size : {"12x", "0x100", "abc", "100000x100", "32x32"}) {
    const Result r =
        run(std::string("render --size ") + size + " --out " + scratch("size").string());
    EXPECT_EQ(r.status, 2) << size << ": " << r.output;
    EXPECT_NE(r.output.find("bad --size"), std::string::npos) << r.output;
  }
}

// Numbers that asked for nothing or for everything (frames: -2147483647, bad_alloc, a hang)
// are refused with exit 2 before any work, naming the option and its range
// (docs/rendering.md).
TEST(RenderCommand, AbsurdTimesAndRatesAreRefused) {
  const std::string out = scratch("absurd").string();
  struct Case {
    const char* args;
    const char* says;
  };
  for (const Case& c : {Case{"--fps 1e9", "--fps: '1e9' is outside (0, 1000]"},
                        Case{"--fps nan", "--fps: 'nan' is not a finite number"},
                        Case{"--fps inf", "--fps: 'inf' is not a finite number"},
                        Case{"--fps 0", "--fps: '0' is outside (0, 1000]"},
                        Case{"--duration 1e300", "--duration: '1e300' is outside (0, 1e+06]"},
                        Case{"--duration 1e9", "--duration: '1e9' is outside (0, 1e+06]"},
                        Case{"--duration nan", "not a finite number"},
                        Case{"--at 1e9", "--at: '1e9' is outside [0, 1e+06]"},
                        Case{"--at 1e300", "--at: '1e300' is outside [0, 1e+06]"},
                        Case{"--at nan", "--at: 'nan' is not a finite number"},
                        Case{"--at -1", "--at: '-1' is outside [0, 1e+06]"},
                        Case{"--duration 10000", "is 300001 frames: at most 100000"},
                        Case{"--duration 200 --fps 1000", "is 200001 frames: at most 100000"},
                        Case{"--at 1e6", "keeps 1e+08 trace rows"},
                        Case{"--video x.webm",
                             "--video x.webm: the supported containers are "
                             ".mp4 (mp4v) and .avi (MJPG)"},
                        Case{"--video x", "--video x: the supported containers are"}}) {
    const Result r = run(std::string("render ") + c.args + " --out " + out);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << ": " << r.output;
    EXPECT_EQ(r.output.find("wrote"), std::string::npos) << c.args << ": " << r.output;
    EXPECT_EQ(r.output.find("OpenCV"), std::string::npos) << c.args << ": " << r.output;
  }
  EXPECT_TRUE(fs::is_empty(out));
}

TEST(RenderCommand, UnwritableFolderIsRefused) {
  const fs::path d = scratch("unwritable");
  std::ofstream(d / "a-file") << "x";
  const Result r = run("render --out " + (d / "a-file" / "frames").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("cannot create the folder"), std::string::npos) << r.output;
}

TEST(RenderCommand, MissingEglPlatformIsReported) {
  const Result r = run("render --out " + scratch("egl").string(), "PANSERVO_EGL_PLATFORM=none");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("PANSERVO_EGL_PLATFORM"), std::string::npos) << r.output;
  // An EGL vendor library that does not exist: no display at all.
  const Result r2 = run("render --out " + scratch("egl2").string(),
                        "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json");
  EXPECT_EQ(r2.status, 1) << r2.output;
  EXPECT_NE(r2.output.find("EGL"), std::string::npos) << r2.output;
}

// Ctrl-C in the middle of a render: every PNG written is whole, the video is closed, exit 130.
TEST(RenderCommand, InterruptLeavesWholeFilesAndExits130) {
  const fs::path d = scratch("sigint");
  const std::string log = (d / "log").string();
  const pid_t pid = panservo::test::spawn_process(
      {std::string(PANSERVO_BINARY_DIR) + "/panservo", "render", "--duration", "1000", "--fps",
       "30", "--size", "320x240", "--out", (d / "f").string(), "--video", (d / "v.avi").string()},
      log);
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(d / "f" / "frame_00010.png") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const int st = panservo::test::signal_and_wait(pid, SIGINT, std::chrono::seconds(30));
  ASSERT_NE(st, -1) << "render did not stop on SIGINT";
  ASSERT_TRUE(WIFEXITED(st)) << panservo::test::slurp(log);
  EXPECT_EQ(WEXITSTATUS(st), 130) << panservo::test::slurp(log);
  EXPECT_NE(panservo::test::slurp(log).find("interrupted after"), std::string::npos);
  int n = 0;
  for (const auto& e : fs::directory_iterator(d / "f")) {
    if (e.path().extension() != ".png") continue;
    ++n;
    EXPECT_NO_THROW(panservo::render::read_png_bgr(e.path().string())) << e.path();
  }
  EXPECT_GE(n, 11);
  EXPECT_LT(n, 30001) << "it was not interrupted";
  EXPECT_GT(fs::file_size(d / "v.avi"), 1000u);
}

}  // namespace
