// panservo check end to end: a baseline made with --update passes, a gain change fails with a
// report, a one-pixel shift passes only with the edge mask, alternates, traces, and the
// refusals (exit 2) of bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/process.hpp"
#include "common/small_fs.hpp"
#include "panservo/render/image_compare.hpp"

namespace {

namespace fs = std::filesystem;
using panservo::test::CmdRun;
using panservo::test::panservo;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(PANSERVO_BINARY_DIR) / "tests" / "render" / "scratch" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The default scene's k1 (assets/scenes/default.toml) times `factor`, as a --set.
std::string k1_times(double factor) {
  return "--set controller.k1=" + std::to_string(3.0 * factor);
}

// A small baseline of the default scene: 4 frames, 0 .. 3 s, 480x270.
fs::path make_baseline(const std::string& name) {
  const fs::path d = scratch(name);
  const CmdRun r = panservo("check --update --baseline " + (d / "base").string() +
                            " --fps 1 --duration 3 --size 480x270");
  EXPECT_EQ(r.status, 0) << r.out;
  return d;
}

void shift_right_one_pixel(const fs::path& png) {
  const cv::Mat img = panservo::render::read_png_bgr(png.string());
  cv::Mat shifted;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 1, 0, 1, 0);
  cv::warpAffine(img, shifted, m, img.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  panservo::render::write_png_bgr(png.string(), shifted);
}

TEST(CheckCommand, ABaselineMadeWithUpdatePasses) {
  const fs::path d = make_baseline("pass");
  EXPECT_TRUE(fs::exists(d / "base" / "baseline.toml"));
  EXPECT_TRUE(fs::exists(d / "base" / "frame_00003.png"));
  EXPECT_FALSE(fs::exists(d / "base" / "frame_00004.png"));
  const CmdRun r = panservo("check --baseline " + (d / "base").string());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("4 frames match"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("4 exact"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "base-report" / "index.html"));
}

TEST(CheckCommand, AGainChangeFailsNamingTheFirstFrameAndWritesTheReport) {
  const fs::path d = make_baseline("gain");
  const std::string base = (d / "base").string(), report = (d / "report").string();
  // Another scene: refused unless allowed.
  CmdRun r = panservo("check --baseline " + base + " " + k1_times(1.1));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--allow-scene-change"), std::string::npos) << r.out;
  r = panservo("check --baseline " + base + " --report " + report + " --allow-scene-change " +
               k1_times(1.1));
  ASSERT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("warning"), std::string::npos) << r.out;
  // At t = 0 nothing has moved yet: the first frame to differ is frame 1.
  EXPECT_NE(r.out.find("the first: frame_00001.png (t = 1.000 s)"), std::string::npos) << r.out;
  for (const char* f :
       {"frame_00001_actual.png", "frame_00001_diff.png", "frame_00001_baseline.png", "index.html"})
    EXPECT_TRUE(fs::exists(fs::path(report) / f)) << f;
  EXPECT_FALSE(fs::exists(fs::path(report) / "frame_00000_actual.png"));
  const std::string html = panservo::test::slurp(report + "/index.html");
  EXPECT_NE(html.find("frame_00001_diff.png"), std::string::npos);
  EXPECT_NE(html.find("swap"), std::string::npos);
  // The worst frames first: the rows' shares of differing pixels do not grow down the table
  // (by time they would: the runs drift apart), and every differing frame has its row.
  std::vector<double> shares;
  static const std::regex row(
      R"(<tr><td class="fig">frame_\d+\.png\nt = [0-9.]+ s\n\d+ px over\n= ([0-9.]+) %)");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), row); it != std::sregex_iterator();
       ++it)
    shares.push_back(std::stod((*it)[1]));
  ASSERT_EQ(shares.size(), 3u) << html;
  EXPECT_TRUE(std::is_sorted(shares.rbegin(), shares.rend())) << html;
  EXPECT_GT(shares.front(), shares.back()) << html;
  // The four image columns fit the page's width (a fixed table layout of 100 %, images scaled
  // down to their column) instead of running off behind a horizontal scroll.
  for (const char* rule : {"width:100%;table-layout:fixed", "img{max-width:100%;height:auto"})
    EXPECT_NE(html.find(rule), std::string::npos) << rule;
  EXPECT_EQ(html.find("max-width:420px"), std::string::npos);
  // Back to the baseline's scene: passes, and the stale report goes.
  r = panservo("check --baseline " + base + " --report " + report);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_FALSE(fs::exists(fs::path(report) / "index.html"));
}

TEST(CheckCommand, AOnePixelShiftPassesOnlyWithTheEdgeMask) {
  const fs::path d = make_baseline("shift");
  const std::string base = (d / "base").string();
  shift_right_one_pixel(d / "base" / "frame_00002.png");
  CmdRun r = panservo("check --baseline " + base);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("1 of 4 frames differ"), std::string::npos) << r.out;
  r = panservo("check --edge-mask --baseline " + base);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("1 within the tolerance"), std::string::npos) << r.out;
}

TEST(CheckCommand, AnAlternateFrameIsAcceptedToo) {
  const fs::path d = make_baseline("alternate");
  const fs::path b = d / "base";
  fs::copy_file(b / "frame_00002.png", b / "frame_00002_1.png");
  shift_right_one_pixel(b / "frame_00002.png");
  const CmdRun r = panservo("check --baseline " + b.string());
  EXPECT_EQ(r.status, 0) << r.out;
}

TEST(CheckCommand, BadInputIsRefusedWithExit2) {
  const fs::path d = make_baseline("bad");
  const fs::path b = d / "base";
  CmdRun r = panservo("check --baseline " + (d / "nothing").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("no baseline folder"), std::string::npos) << r.out;
  r = panservo("check --baseline " + b.string() + " --fps 5");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--update"), std::string::npos) << r.out;
  r = panservo("check");
  EXPECT_EQ(r.status, 2) << r.out;
  r = panservo("check --baseline " + b.string() + " --threshold 300");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("threshold 300"), std::string::npos) << r.out;

  // A frame of another size, named.
  const cv::Mat img = panservo::render::read_png_bgr((b / "frame_00001.png").string());
  cv::Mat small;
  cv::resize(img, small, cv::Size(240, 135));
  panservo::render::write_png_bgr((b / "frame_00001.png").string(), small);
  r = panservo("check --baseline " + b.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("frame_00001.png: 240x135 but the baseline's frames are 480x270"),
            std::string::npos)
      << r.out;

  // A manifest with a bad value: file, line and key.
  std::string toml = panservo::test::slurp((b / "baseline.toml").string());
  toml.replace(toml.find("size = \"480x270\""), 16, "size = \"480by270\"");
  std::ofstream(b / "baseline.toml") << toml;
  r = panservo("check --baseline " + b.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("baseline.toml:10: baseline.size: '480by270'"), std::string::npos) << r.out;
}

TEST(CheckCommand, TracesPassOnARerunAndFailNamingColumnAndTime) {
  const fs::path d = scratch("trace");
  const std::string trace = (d / "run.csv").string();
  CmdRun r = panservo("check --update --baseline-trace " + trace + " --set sim.duration=3");
  ASSERT_EQ(r.status, 0) << r.out;
  r = panservo("check --baseline-trace " + trace + " --set sim.duration=3");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("the trace matches"), std::string::npos) << r.out;
  r = panservo("check --baseline-trace " + trace + " --set sim.duration=3 " + k1_times(1.01));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("first difference at t = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(", column "), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(d / "run-report" / "actual.csv"));
  // A loose enough tolerance on every column passes the same change.
  r = panservo("check --baseline-trace " + trace + " --set sim.duration=3 " + k1_times(1.01) +
               " --tolerance '*=1e3:1'");
  EXPECT_EQ(r.status, 0) << r.out;
  r = panservo("check --baseline-trace " + trace + " --tolerance nosuch=1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("no column 'nosuch'"), std::string::npos) << r.out;
  r = panservo("check --baseline-trace " + (d / "missing.csv").string());
  EXPECT_EQ(r.status, 2) << r.out;
  // A baseline of inf (or -inf) matches only inf, not every run (inf - x is no difference
  // within a tolerance).
  for (const char* value : {"inf", "-inf"}) {
    std::istringstream in(panservo::test::slurp(trace));
    std::string line, text;
    std::getline(in, line);
    text = line + "\n";
    while (std::getline(in, line)) {
      // Every finite number but t; words (the status) and nan as they are.
      std::istringstream cells(line);
      std::string cell, row;
      for (int c = 0; std::getline(cells, cell, ','); ++c) {
        char* end = nullptr;
        const double v = std::strtod(cell.c_str(), &end);
        const bool number = !cell.empty() && *end == '\0' && std::isfinite(v);
        if (c > 0) row += ',';
        row += c > 0 && number ? std::string(value) : cell;
      }
      text += row + "\n";
    }
    const std::string allinf = (d / "allinf.csv").string();
    ASSERT_TRUE(panservo::test::write_file(allinf, text));
    r = panservo("check --baseline-trace " + allinf + " --set sim.duration=3 --tolerance '*=1:1'");
    EXPECT_EQ(r.status, 1) << value << "\n" << r.out;
    EXPECT_NE(r.out.find("the trace differs"), std::string::npos) << r.out;
  }
}

// check --update makes the new baseline beside the old one and swaps it in only when whole: a
// full disk (a real small tmpfs) or Ctrl-C midway leave the old baseline, which still passes.
TEST(CheckCommand, AnUpdateThatFailsLeavesTheOldBaseline) {
  const fs::path d = scratch("update_fails");
  const panservo::test::SmallFs small((d / "fs").string(), "1m");
  if (!small.mounted()) GTEST_SKIP() << small.kWhyNot;
  const std::string b = small.dir() + "/base";
  CmdRun r = panservo("check --update --baseline " + b + " --fps 1 --duration 2 --size 320x180");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string manifest = panservo::test::slurp(b + "/baseline.toml");
  // Too large for what is left: the disk fills.
  r = panservo("check --update --baseline " + b + " --fps 10 --duration 10 --size 1280x720");
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_EQ(panservo::test::slurp(b + "/baseline.toml"), manifest);
  EXPECT_FALSE(fs::exists(b + ".updating")) << "the partial baseline stays behind";
  r = panservo("check --baseline " + b);
  EXPECT_EQ(r.status, 0) << r.out;
  // Ctrl-C while the frames are written.
  const std::string log = (d / "sigint.log").string();
  const pid_t pid = panservo::test::spawn_process(
      {std::string(PANSERVO_BINARY_DIR) + "/panservo", "check", "--update", "--baseline", b,
       "--fps", "30", "--duration", "20", "--size", "160x90"},
      log);
  ASSERT_GT(pid, 0);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(b + ".updating/frame_00003.png") && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const int st = panservo::test::signal_and_wait(pid, SIGINT, std::chrono::seconds(60));
  EXPECT_NE(st, 0) << panservo::test::slurp(log);
  EXPECT_EQ(panservo::test::slurp(b + "/baseline.toml"), manifest);
  r = panservo("check --baseline " + b);
  EXPECT_EQ(r.status, 0) << r.out;
}

// The comparison itself: an anti-aliased line moved by one pixel fails the default tolerance
// and passes with the edge mask; a border hides what is in it.
TEST(ImageCompare, ALineMovedByOnePixelPassesOnlyWithTheEdgeMask) {
  using namespace panservo::render;
  cv::Mat a(360, 640, CV_8UC3, cv::Scalar(245, 245, 245)), b = a.clone();
  cv::line(a, {40, 300}, {600, 60}, cv::Scalar(40, 90, 200), 2, cv::LINE_AA);
  cv::line(b, {41, 300}, {601, 60}, cv::Scalar(40, 90, 200), 2, cv::LINE_AA);
  EXPECT_TRUE(compare_images(a, a, {}).exact);
  const ImageComparison plain = compare_images(a, b, {});
  EXPECT_FALSE(plain.exact);
  EXPECT_FALSE(plain.passed) << plain.share;
  ImageTolerance masked;
  masked.edge_mask = true;
  const ImageComparison m = compare_images(a, b, masked);
  EXPECT_TRUE(m.passed) << m.share;
  // A blob of changed pixels is not an edge: it fails even with the mask.
  cv::Mat c = a.clone();
  cv::rectangle(c, {300, 150}, {330, 180}, cv::Scalar(0, 0, 0), cv::FILLED);
  EXPECT_FALSE(compare_images(a, c, masked).passed);
  cv::Mat corner = a.clone();
  cv::rectangle(corner, {2, 2}, {15, 15}, cv::Scalar(0, 0, 0), cv::FILLED);
  EXPECT_FALSE(compare_images(a, corner, {}).passed);
  ImageTolerance border;
  border.border = 20;
  const ImageComparison bc = compare_images(a, corner, border);
  EXPECT_TRUE(bc.passed) << bc.share;
  EXPECT_EQ(bc.compared, (640 - 40) * (360 - 40));
}

}  // namespace
