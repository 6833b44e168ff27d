// panservo sweep as a user runs it: the same bytes whatever the threads or shards, refusals
// before anything is written, complete rows when interrupted, metrics that mean what they say.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/process.hpp"
#include "common/small_fs.hpp"
#include "panservo/scene/grid.hpp"

namespace panservo {
namespace {

namespace fs = std::filesystem;
using test::panservo;
using test::slurp;

const std::string kScene = std::string(PANSERVO_SOURCE_DIR) + "/tests/scenes/model_example.toml";
const std::string kGrid = " --grid controller.k0=1:8:3 --grid nf.kind=new,kr --starts 3";

// These tests choose their shards themselves, even when they run inside a Slurm job.
const bool kNoSchedulerShard = [] {
  unsetenv("SLURM_ARRAY_TASK_ID");
  unsetenv("SLURM_ARRAY_TASK_COUNT");
  return true;
}();

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  for (std::string l; std::getline(is, l);) out.push_back(l);
  return out;
}

TEST(Sweep, SameBytesWhateverTheThreadsAndShards) {
  const std::string a = test::fresh_dir("sweep_j1"), b = test::fresh_dir("sweep_j2");
  ASSERT_EQ(panservo("sweep --scene " + kScene + kGrid + " --jobs 1 --out " + a).status, 0);
  const test::CmdRun r = panservo("sweep --scene " + kScene + kGrid + " --jobs 2 --out " + b);
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string runs = slurp(a + "/runs.csv");
  EXPECT_EQ(runs, slurp(b + "/runs.csv"));
  EXPECT_EQ(slurp(a + "/cells.csv"), slurp(b + "/cells.csv"));
  const std::vector<std::string> rows = lines(runs);
  ASSERT_EQ(rows.size(), 1u + 3 * 2 * 3);  // header, 3 x 2 cells x 3 starts

  // Three interleaved shards hold every run once, with the same bytes.
  std::vector<std::string> joined;
  for (int k = 0; k < 3; ++k) {
    const std::string d = test::fresh_dir("sweep_shard" + std::to_string(k));
    ASSERT_EQ(panservo("sweep --scene " + kScene + kGrid + " --shard " + std::to_string(k) +
                       "/3 --out " + d)
                  .status,
              0);
    const std::vector<std::string> s = lines(slurp(d + "/runs.csv"));
    EXPECT_EQ(s[0], rows[0]);
    joined.insert(joined.end(), s.begin() + 1, s.end());
  }
  std::sort(joined.begin(), joined.end(), [](const std::string& x, const std::string& y) {
    return std::stoull(x) < std::stoull(y);
  });
  EXPECT_EQ(joined, std::vector<std::string>(rows.begin() + 1, rows.end()));
}

TEST(Sweep, MergedShardsAreTheUnshardedSweepByteForByte) {
  const std::string all = test::fresh_dir("merge_all"), out = test::fresh_dir("merge_out");
  ASSERT_EQ(panservo("sweep --scene " + kScene + kGrid + " --out " + all).status, 0);
  std::vector<std::string> shards;
  for (int k = 0; k < 3; ++k) {
    shards.push_back(test::fresh_dir("merge_s" + std::to_string(k)));
    ASSERT_EQ(panservo("sweep --scene " + kScene + kGrid + " --shard " + std::to_string(k) +
                       "/3 --out " + shards.back())
                  .status,
              0);
  }
  const test::CmdRun m =
      panservo("sweep merge --out " + out + " " + shards[2] + " " + shards[0] + " " + shards[1]);
  ASSERT_EQ(m.status, 0) << m.out;
  for (const char* f : {"/sweep.txt", "/runs.csv", "/cells.csv"})
    EXPECT_EQ(slurp(out + f), slurp(all + f)) << f;

  // A missing shard, a shard twice, shards of another sweep: refused, nothing written.
  const std::string other = test::fresh_dir("merge_other"), bad = test::fresh_dir("merge_bad");
  ASSERT_EQ(
      panservo("sweep --scene " + kScene + kGrid + " --seed 7 --shard 0/3 --out " + other).status,
      0);
  for (const std::string& dirs :
       {shards[0] + " " + shards[1], shards[0] + " " + shards[0] + " " + shards[1],
        other + " " + shards[1] + " " + shards[2]}) {
    const test::CmdRun r = panservo("sweep merge --out " + bad + " " + dirs);
    EXPECT_EQ(r.status, 2) << dirs << "\n" << r.out;
    EXPECT_FALSE(fs::exists(bad + "/runs.csv")) << dirs;
  }
}

TEST(Sweep, ShardFromTheSchedulersEnvironment) {
  const std::string a = test::fresh_dir("env_flag"), b = test::fresh_dir("env_slurm"),
                    c = test::fresh_dir("env_other");
  ASSERT_EQ(panservo("sweep --scene " + kScene + kGrid + " --shard 1/3 --out " + a).status, 0);
  ASSERT_EQ(test::run_command("SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=3 " +
                              std::string(PANSERVO_BINARY_DIR) + "/panservo sweep --scene " +
                              kScene + kGrid + " --out " + b)
                .status,
            0);
  ASSERT_EQ(test::run_command("MY_K=1 MY_N=3 " + std::string(PANSERVO_BINARY_DIR) +
                              "/panservo sweep --scene " + kScene + kGrid +
                              " --shard-from-env MY_K,MY_N --out " + c)
                .status,
            0);
  EXPECT_EQ(slurp(b + "/runs.csv"), slurp(a + "/runs.csv"));
  EXPECT_EQ(slurp(c + "/runs.csv"), slurp(a + "/runs.csv"));
  EXPECT_EQ(slurp(b + "/sweep.txt"), slurp(a + "/sweep.txt"));
  const test::CmdRun bad = test::run_command(
      "SLURM_ARRAY_TASK_ID=5 SLURM_ARRAY_TASK_COUNT=3 " + std::string(PANSERVO_BINARY_DIR) +
      "/panservo sweep --scene " + kScene + " --out " + test::fresh_dir("env_bad"));
  EXPECT_EQ(bad.status, 2) << bad.out;
}

TEST(Sweep, MetricsMeanWhatTheySay) {
  const std::string d = test::fresh_dir("sweep_metrics");
  ASSERT_EQ(
      panservo("sweep --scene " + kScene + " --grid controller.k1=0.5,2 --starts 4 --out " + d)
          .status,
      0);
  const std::vector<std::string> rows = lines(slurp(d + "/runs.csv"));
  const std::vector<std::string> head = [&] {
    std::vector<std::string> h;
    std::istringstream is(rows[0]);
    for (std::string c; std::getline(is, c, ',');) h.push_back(c);
    return h;
  }();
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  int converged = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    std::vector<std::string> c;
    std::istringstream is(rows[i]);
    for (std::string v; std::getline(is, v, ',');) c.push_back(v);
    ASSERT_EQ(c.size(), head.size()) << rows[i];
    if (c[col("converged")] != "1") continue;
    ++converged;
    EXPECT_LE(std::stod(c[col("final_error")]), 0.05) << rows[i];
    EXPECT_LE(std::stod(c[col("settling_time")]), std::stod(c[col("t_end")])) << rows[i];
    EXPECT_EQ(c[col("landmark_lost")], "0");
    EXPECT_LT(std::stod(c[col("max_phi")]), 1.0);
    EXPECT_GT(std::stod(c[col("min_margin")]), 0.0);
    // A settled run stops early: t_end is 2 s past entering the tolerance, not 20 s.
    EXPECT_LT(std::stod(c[col("t_end")]), 20.0) << rows[i];
  }
  EXPECT_GT(converged, 0);
}

TEST(Sweep, BadInputIsRefusedBeforeAnythingIsWritten) {
  const std::string d = test::fresh_dir("sweep_bad");
  for (const std::string& bad :
       {std::string(" --grid controller.k9=1:2:3"), std::string(" --grid controller.k0=1:2:0"),
        std::string(" --grid nf.eps=-1:1:3:log"), std::string(" --grid sim.plant=a,b"),
        std::string(" --shard 3/3"), std::string(" --shard 1"), std::string(" --seeds 0")}) {
    const test::CmdRun r = panservo("sweep --scene " + kScene + bad + " --out " + d);
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.out;
    EXPECT_FALSE(fs::exists(d + "/runs.csv")) << bad;
  }
  // What would have run something else than asked: refused with what is wrong.
  struct Case {
    std::string args, says;
  };
  const Case cases[] = {
      {" --grid controller.k0=1:2:2 --grid controller.k0=3:4:2",
       "controller.k0 has an axis already (controller.k0=1:2:2)"},
      {" --grid sim.seed=1,2,3 --seeds 2", "a grid over sim.seed needs --seeds 1"},
      {" --grid initial.theta=1,2 --starts 2", "a grid over initial.theta needs --starts 0"},
      {" --grid goal.alpha=0,3", "the cell with goal.alpha = 3: the goal is outside the visible"},
      {" --grid vision.blur=0.5,1", "the scene's sensor.kind is ideal: the axis would change"},
      {" --grid link.timeout=0.1,0.2", "the serial link's, which a sweep's runs do not use"},
      {" --grid robot.mass=10,20", "the scene's sim.plant is ideal"},
      {" --grid sensor.latency=0,0.1", "the scene's plant and sensor are ideal"},
      {" --grid camera.half_fov_deg=45,5",
       "the cell with camera.half_fov_deg = 5: the goal is outside the visible"},
      {" --shard 0/4294967297", "--shard 0/4294967297: expected K/N with 0 <= K < N <= 1000000"},
      {" --shard 0/1000000000000", "--shard 0/1000000000000: expected K/N"},
      {" --shard 4294967296/2", "--shard 4294967296/2: expected K/N"},
      {" --shard -1/2", "--shard -1/2: expected K/N"},
      {" --tolerance nan", "tolerance nan: must be in [1e-6, 10] m"},
      {" --max-phi nan", "max_phi nan: must be in [0, 1]"},
      {" --starts 4294967297", "--starts"},
      {" --jobs 4294967297", "--jobs"},
      {" --seed 18446744073709551616", "is not a whole number in [0, 9223372036854775807]"},
      {" --seed -1", "is not a whole number"},
  };
  for (const Case& c : cases) {
    const test::CmdRun r = panservo("sweep --scene " + kScene + c.args + " --out " + d);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(d + "/runs.csv")) << c.args;
  }
  // An earlier sweep's rows are not written over.
  ASSERT_EQ(panservo("sweep --scene " + kScene + " --out " + d).status, 0);
  const std::string before = slurp(d + "/runs.csv");
  const test::CmdRun again = panservo("sweep --scene " + kScene + " --out " + d);
  EXPECT_EQ(again.status, 2) << again.out;
  EXPECT_NE(again.out.find("runs.csv exists"), std::string::npos) << again.out;
  EXPECT_EQ(slurp(d + "/runs.csv"), before);
}

TEST(Sweep, InterruptedSweepKeepsCompleteRows) {
  const std::string d = test::fresh_dir("sweep_sigint");
  const std::string log = d + ".log";
  const pid_t pid = test::spawn_process(
      {std::string(PANSERVO_BINARY_DIR) + "/panservo", "sweep", "--scene", kScene, "--grid",
       "controller.k0=1:8:20", "--starts", "20", "--jobs", "1", "--out", d},
      log);
  ASSERT_GT(pid, 0);
  // Wait (bounded) for some rows, then interrupt.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (lines(slurp(d + "/runs.csv")).size() < 4 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(pid, SIGINT);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st)) << slurp(log);
  EXPECT_EQ(WEXITSTATUS(st), 130) << slurp(log);
  const std::string runs = slurp(d + "/runs.csv");
  ASSERT_FALSE(runs.empty());
  EXPECT_EQ(runs.back(), '\n') << "a row cut in half";
  const std::vector<std::string> rows = lines(runs);
  const auto commas = [](const std::string& s) { return std::count(s.begin(), s.end(), ','); };
  for (const std::string& r : rows) EXPECT_EQ(commas(r), commas(rows[0])) << r;
  EXPECT_LT(rows.size(), 1u + 20 * 20) << "it was not interrupted";
  EXPECT_NE(slurp(log).find("interrupted after"), std::string::npos) << slurp(log);

  // --resume keeps those rows, runs the rest, and gives the bytes of an uninterrupted sweep,
  // also after a row cut in half.
  std::FILE* f = std::fopen((d + "/runs.csv").c_str(), "a");
  ASSERT_NE(f, nullptr);
  std::fputs("9999,0,1.5", f);
  ASSERT_EQ(std::fclose(f), 0);
  const std::string args =
      "sweep --scene " + kScene + " --grid controller.k0=1:8:20 --starts 20 --jobs 2 --out ";
  const test::CmdRun resumed = panservo(args + d + " --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("resuming after " + std::to_string(rows.size() - 1)),
            std::string::npos)
      << resumed.out;
  const std::string full = test::fresh_dir("sweep_sigint_full");
  ASSERT_EQ(panservo(args + full).status, 0);
  EXPECT_EQ(slurp(d + "/runs.csv"), slurp(full + "/runs.csv"));
  EXPECT_EQ(slurp(d + "/cells.csv"), slurp(full + "/cells.csv"));
  // Another sweep in the folder is not resumed.
  const test::CmdRun other =
      panservo("sweep --scene " + kScene + " --grid controller.k0=1:8:21 --starts 20 --out " + d +
               " --resume");
  EXPECT_EQ(other.status, 2) << other.out;
  EXPECT_NE(other.out.find("holds another sweep"), std::string::npos) << other.out;
}

// A sweep that cannot write (a full 48 KiB file system) on two threads: every worker stops, the
// message says why, exit 1; runs.csv keeps whole rows only. Not std::terminate (exit 134).
TEST(Sweep, AFullDiskStopsEveryWorkerAndKeepsWholeRows) {
  const test::SmallFs small(test::fresh_dir("sweep_small_fs"), "48k");
  if (!small.mounted()) GTEST_SKIP() << small.kWhyNot;
  for (const char* jobs : {"2", "1"}) {
    const std::string d = small.dir() + "/j" + jobs;
    const test::CmdRun r = panservo("sweep --scene " + kScene +
                                    " --set sim.duration=1 --grid controller.k0=1:8:2000 --jobs " +
                                    jobs + " --out " + d);
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find(": cannot write: No space left on device"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("runs.csv keeps "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("complete rows (--resume continues)"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("terminate"), std::string::npos) << r.out;
    const std::string runs = slurp(d + "/runs.csv");
    ASSERT_FALSE(runs.empty());
    EXPECT_EQ(runs.back(), '\n') << "a row cut in half";
    const std::vector<std::string> rows = lines(runs);
    EXPECT_GT(rows.size(), 10u);
    EXPECT_LT(rows.size(), 2001u);
    const auto commas = [](const std::string& x) { return std::count(x.begin(), x.end(), ','); };
    for (std::size_t i = 1; i < rows.size(); ++i) {
      EXPECT_EQ(commas(rows[i]), commas(rows[0])) << rows[i];
      EXPECT_EQ(rows[i].rfind(std::to_string(i - 1) + ",", 0), 0u) << rows[i];
    }
    EXPECT_FALSE(fs::exists(d + "/cells.csv"));
    EXPECT_FALSE(fs::exists(d + "/cells.csv.part"));
    // As many rows as it says it keeps.
    EXPECT_NE(r.out.find("keeps " + std::to_string(rows.size() - 1) + " complete rows"),
              std::string::npos)
        << r.out;
  }
}

// Threads that cannot be made (1024 asked under a 400 MB address-space limit: their stacks do
// not fit) are a clear runtime failure, exit 1, not std::terminate.
TEST(Sweep, AThreadThatCannotStartIsAnError) {
  const std::string d = test::fresh_dir("sweep_ulimit");
  const test::CmdRun r = test::run_command(
      "ulimit -v 400000; exec " + std::string(PANSERVO_BINARY_DIR) + "/panservo sweep --scene " +
      kScene + " --set sim.duration=1 --grid controller.k0=1:8:4000 --jobs 1024 --out " + d);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("cannot start thread"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ask for fewer jobs"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("terminate"), std::string::npos) << r.out;
}

// A sweep of 10^7 runs starts at once, in bounded memory (rows streamed, cells written as they
// end): its peak resident size after the first rows is far below the 2 GB that holding every
// run took; then Ctrl-C.
TEST(Sweep, MemoryDoesNotGrowWithTheRunCount) {
  const std::string d = test::fresh_dir("sweep_1e7"), log = d + ".log";
  const pid_t pid = test::spawn_process(
      {std::string(PANSERVO_BINARY_DIR) + "/panservo", "sweep", "--scene", kScene, "--set",
       "sim.duration=0.5", "--grid", "controller.k0=1:8:1000000", "--grid", "controller.k1=1:4:10",
       "--jobs", "2", "--out", d},
      log);
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (lines(slurp(d + "/runs.csv")).size() < 50 && std::chrono::steady_clock::now() < deadline &&
         waitpid(pid, nullptr, WNOHANG) == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  long peak_kb = -1;
  {
    std::istringstream status(slurp("/proc/" + std::to_string(pid) + "/status"));
    for (std::string l; std::getline(status, l);)
      if (l.rfind("VmHWM:", 0) == 0) peak_kb = std::stol(l.substr(6));
  }
  const int st = test::signal_and_wait(pid, SIGINT, std::chrono::seconds(60));
  ASSERT_TRUE(WIFEXITED(st)) << slurp(log);
  EXPECT_EQ(WEXITSTATUS(st), 130) << slurp(log);
  EXPECT_GE(lines(slurp(d + "/runs.csv")).size(), 50u) << slurp(log);
  ASSERT_GT(peak_kb, 0);
  EXPECT_LT(peak_kb, 200 * 1024) << "peak resident " << peak_kb << " kB";
  std::printf("1e7-run sweep: peak resident %ld kB after its first 50 rows\n", peak_kb);
}

// --resume and merge check every field that says which run a row is: an edited grid value, seed
// or start pose, or another sweep's rows under a copied sweep.txt, are refused (exit 2); a CRLF
// runs.csv (edited on Windows) is resumed.
TEST(Sweep, KeptRowsMustBeTheirRuns) {
  const std::string grid = " --grid controller.k0=1:8:3 --starts 3 --set sim.duration=2";
  const std::string full = test::fresh_dir("ident_full");
  ASSERT_EQ(panservo("sweep --scene " + kScene + grid + " --out " + full).status, 0);
  const std::vector<std::string> rows = lines(slurp(full + "/runs.csv"));
  ASSERT_EQ(rows.size(), 10u);
  // Run 3: cell 1 (k0 = 4.5), start 0 (in shard 1 of 2; start 0 is in both shards).
  const auto edited = [&](std::size_t field, const std::string& value) {
    std::vector<std::string> f = split_fields(rows[4], ',');
    f[field] = value;
    std::string r;
    for (const std::string& x : f) r += (r.empty() ? "" : ",") + x;
    return r;
  };
  struct Case {
    std::string row, says;
  };
  const Case cases[] = {
      {edited(2, "4"), "not run 3 of this sweep"},      // the grid value
      {edited(1, "2"), "not run 3 of this sweep"},      // the cell
      {edited(4, "0.1"), "not run 3 of this sweep"},    // the start pose
      {edited(8, "12345"), "not run 3 of this sweep"},  // the seed
  };
  for (const Case& c : cases) {
    const std::string d = test::fresh_dir("ident_resume");
    fs::create_directories(d);
    fs::copy_file(full + "/sweep.txt", d + "/sweep.txt");
    std::string kept;
    for (std::size_t i = 0; i < 4; ++i) kept += rows[i] + "\n";
    test::write_file(d + "/runs.csv", kept + c.row + "\n");
    const test::CmdRun r = panservo("sweep --scene " + kScene + grid + " --out " + d + " --resume");
    EXPECT_EQ(r.status, 2) << c.row << "\n" << r.out;
    EXPECT_NE(r.out.find("runs.csv:5: " + c.says), std::string::npos) << r.out;
  }
  // CRLF: resumed, and the result is the uninterrupted sweep's bytes.
  {
    const std::string d = test::fresh_dir("ident_crlf");
    fs::create_directories(d);
    std::string crlf;
    for (std::size_t i = 0; i < 4; ++i) crlf += rows[i] + "\r\n";
    std::string manifest = slurp(full + "/sweep.txt"), m;
    for (const char ch : manifest) m += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
    test::write_file(d + "/sweep.txt", m);
    test::write_file(d + "/runs.csv", crlf);
    const test::CmdRun r = panservo("sweep --scene " + kScene + grid + " --out " + d + " --resume");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(slurp(d + "/runs.csv"), slurp(full + "/runs.csv"));
    EXPECT_EQ(slurp(d + "/cells.csv"), slurp(full + "/cells.csv"));
  }
  // merge: two shards, one edited, or another scene's rows under the first's sweep.txt.
  std::vector<std::string> shard;
  for (int k = 0; k < 2; ++k) {
    shard.push_back(test::fresh_dir("ident_shard" + std::to_string(k)));
    ASSERT_EQ(panservo("sweep --scene " + kScene + grid + " --shard " + std::to_string(k) +
                       "/2 --out " + shard.back())
                  .status,
              0);
  }
  const std::string other = test::fresh_dir("ident_other");
  ASSERT_EQ(panservo("sweep --scene " + kScene + grid +
                     " --set 'goal.p=[0.2,-2.2]' --shard 1/2 --out " + other)
                .status,
            0);
  const std::string good1 = slurp(shard[1] + "/runs.csv");
  const std::vector<std::string> s1 = lines(good1);  // runs 1, 3, 5, 7
  const auto shard1_with = [&](const std::string& row3) {
    std::string text;
    for (std::size_t i = 0; i < s1.size(); ++i) text += (i == 2 ? row3 : s1[i]) + "\n";
    test::write_file(shard[1] + "/runs.csv", text);
  };
  const Case merges[] = {
      {edited(2, "4"), "run 3: the row begins"},
      {edited(4, "0.1"), "run 3: start 0 at"},
      {edited(8, "12345"), "run 3: seed 12345 where the sweep's seed is"},
  };
  for (const Case& c : merges) {
    shard1_with(c.row);
    const std::string out = test::fresh_dir("ident_merged");
    const test::CmdRun r = panservo("sweep merge --out " + out + " " + shard[0] + " " + shard[1]);
    EXPECT_EQ(r.status, 2) << c.row << "\n" << r.out;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out + "/runs.csv"));
  }
  test::write_file(shard[1] + "/runs.csv", slurp(other + "/runs.csv"));
  const test::CmdRun r = panservo("sweep merge --out " + test::fresh_dir("ident_merged") + " " +
                                  shard[0] + " " + shard[1]);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("rows of two sweeps"), std::string::npos) << r.out;
  test::write_file(shard[1] + "/runs.csv", good1);
  const test::CmdRun ok = panservo("sweep merge --out " + test::fresh_dir("ident_merged") + " " +
                                   shard[0] + " " + shard[1]);
  EXPECT_EQ(ok.status, 0) << ok.out;
}

// On Box2D every tick's saturation is counted by kind; the kinds add up to the total.
TEST(Sweep, SaturationIsCountedPerKind) {
  const std::string d = test::fresh_dir("sweep_saturation");
  const test::CmdRun r = panservo("sweep --scene " + std::string(PANSERVO_SOURCE_DIR) +
                                  "/assets/scenes/pushed.toml --set sim.duration=6 --seeds 4 "
                                  "--out " +
                                  d);
  ASSERT_EQ(r.status, 0) << r.out;
  const std::vector<std::string> rows = lines(slurp(d + "/runs.csv"));
  std::vector<std::string> head;
  {
    std::istringstream is(rows[0]);
    for (std::string c; std::getline(is, c, ',');) head.push_back(c);
  }
  const auto at = [&](const std::string& name) {
    const auto it = std::find(head.begin(), head.end(), name);
    EXPECT_NE(it, head.end()) << name;
    return static_cast<std::size_t>(it - head.begin());
  };
  const std::size_t total = at("saturated_share");
  std::vector<std::size_t> kinds;
  for (const char* k :
       {"sat_drive_force", "sat_traction", "sat_pan_torque", "sat_yaw_traction", "sat_yaw_torque"})
    kinds.push_back(at(k));
  double any = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    std::vector<std::string> c;
    std::istringstream is(rows[i]);
    for (std::string v; std::getline(is, v, ',');) c.push_back(v);
    double sum = 0;
    for (const std::size_t k : kinds) sum += std::stod(c[k]);
    EXPECT_NEAR(sum, std::stod(c[total]), 1e-9) << rows[i];
    any += std::stod(c[total]);
  }
  EXPECT_GT(any, 0) << "the shove saturates something";
}

// A sweep file says what the command line says; options given on the command line win; its
// mistakes are named by file, line and key, before anything is written.
TEST(Sweep, ASweepFileIsTheCommandLineAsToml) {
  const std::string d = test::fresh_dir("sweep_file");
  fs::create_directories(d);
  std::FILE* f = std::fopen((d + "/s.toml").c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs(("scene = \"" + kScene +
              "\"\ngrid = [\"controller.k0=1:8:3\", \"nf.kind=new,kr\"]\nstarts = 3\n")
                 .c_str(),
             f);
  ASSERT_EQ(std::fclose(f), 0);
  ASSERT_EQ(panservo("sweep --file " + d + "/s.toml --out " + d + "/a").status, 0);
  ASSERT_EQ(panservo("sweep --scene " + kScene + kGrid + " --out " + d + "/b").status, 0);
  EXPECT_EQ(slurp(d + "/a/runs.csv"), slurp(d + "/b/runs.csv"));
  // --starts on the command line wins over the file's.
  ASSERT_EQ(panservo("sweep --file " + d + "/s.toml --starts 1 --out " + d + "/c").status, 0);
  EXPECT_EQ(lines(slurp(d + "/c/runs.csv")).size(), 1u + 3 * 2 * 1);

  const auto refused = [&](const std::string& body, const std::string& says) {
    std::FILE* g = std::fopen((d + "/bad.toml").c_str(), "w");
    ASSERT_NE(g, nullptr);
    std::fputs(body.c_str(), g);
    ASSERT_EQ(std::fclose(g), 0);
    const test::CmdRun r = panservo("sweep --file " + d + "/bad.toml --out " + d + "/bad");
    EXPECT_EQ(r.status, 2) << body << "\n" << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << body << "\n" << r.out;
    EXPECT_FALSE(fs::exists(d + "/bad")) << body;
  };
  refused("starts = 2\ncolour = 1\n", "bad.toml:2: colour: unknown key");
  refused("grid = [\"controller.k0=1:8:3\"]\nstarts = -1\n", "bad.toml:2: starts:");
  refused("grid = [\"controller.k9=1:8:3\"]\n", "bad.toml:1: grid:");
  refused("[[series]]\nscene = \"x.toml\"\n", "needs a name");
  refused("grid = [\"controller.k0=1:8:3\"\n", "bad.toml:");
}

// Figures: a heatmap over two keys and curves against one, as PNGs; a figure of a key that is
// not in the sweep is refused before any run.
TEST(Sweep, HeatmapAndCurvesAreDrawn) {
  const std::string d = test::fresh_dir("sweep_figures");
  test::CmdRun r = panservo("sweep --scene " + kScene + kGrid +
                            " --heatmap success_rate --plot settling_median:controller.k0,nf.kind "
                            "--out " +
                            d);
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* png : {"/heatmap_success_rate.png", "/plot_settling_median.png"}) {
    ASSERT_TRUE(fs::exists(d + png)) << r.out;
    EXPECT_GT(fs::file_size(d + png), 5000u) << png;
  }
  r = panservo("sweep plot " + d + " --heatmap max_eta_rise:nf.kind,controller.k0");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(d + "/heatmap_max_eta_rise.png"));
  const std::string e = test::fresh_dir("sweep_figures_bad");
  r = panservo("sweep --scene " + kScene + kGrid + " --heatmap nosuch --out " + e);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("'nosuch' is not a column"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(e));
  r = panservo("sweep plot " + d + " --heatmap success_rate:controller.k1,nf.kind");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("'controller.k1' is not a column"), std::string::npos) << r.out;
}

// The Fig. 4 preset runs as shipped (here with two levels and few starts) and draws its
// curves, one folder per series, and the paired comparison of the two grounds.
TEST(Sweep, TheFig4PresetRuns) {
  const std::string d = test::fresh_dir("sweep_fig4");
  const test::CmdRun r = panservo("sweep --file " + std::string(PANSERVO_SOURCE_DIR) +
                                  "/assets/sweeps/fig4.toml --grid "
                                  "terrain.slab_friction_scale=0.01,1 --starts 4 --out " +
                                  d);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(d + "/plot_success_rate.png")) << r.out;
  EXPECT_TRUE(fs::exists(d + "/plot_settling_median.png")) << r.out;
  for (const char* s : {"/good-traction/cells.csv", "/shifting-sheets/cells.csv"}) {
    const std::vector<std::string> rows = lines(slurp(d + s));
    ASSERT_EQ(rows.size(), 3u) << s;
    // 4 runs, 4 distinct (different starts), too few to quote.
    EXPECT_EQ(rows[1].rfind("0,0.01,4,4,few,", 0), 0u) << rows[1];
  }
  const std::vector<std::string> paired = lines(slurp(d + "/paired.csv"));
  ASSERT_EQ(paired.size(), 3u) << r.out;
  EXPECT_EQ(paired[0].rfind("cell,terrain.slab_friction_scale,pairs,a_success_rate,", 0), 0u);
  EXPECT_EQ(paired[1].rfind("0,0.01,4,", 0), 0u) << paired[1];
  EXPECT_NE(r.out.find("sweep: paired good-traction (A) against shifting-sheets (B)"),
            std::string::npos)
      << r.out;
  // The loose sheets (cell 0, runs 0-3) moved in every run, the firm ones (cell 1) did not;
  // firm ground has no sheets.
  const std::vector<std::string> shifting = lines(slurp(d + "/shifting-sheets/runs.csv"));
  EXPECT_NE(shifting[0].find(",seeded,sheet_moved"), std::string::npos);
  ASSERT_EQ(shifting.size(), 9u);
  for (std::size_t i = 1; i < shifting.size(); ++i) {
    const double moved = std::stod(shifting[i].substr(shifting[i].rfind(',') + 1));
    if (i <= 4) {
      EXPECT_GT(moved, 0.05) << shifting[i];
    } else {
      EXPECT_LT(moved, 0.01) << shifting[i];
    }
  }
  EXPECT_NE(lines(slurp(d + "/good-traction/runs.csv"))[1].find(",1,nan"), std::string::npos);
}

// Seeds that change nothing are one run: cells.csv counts distinct runs and marks the cell,
// the interval stands on the distinct runs, and the sweep warns before it runs.
TEST(Sweep, RepeatedRunsAreCountedOnce) {
  const std::string d = test::fresh_dir("sweep_distinct");
  const test::CmdRun r = panservo("sweep --scene " + kScene +
                                  " --grid controller.k1=2 --starts 2 --seeds 3 --out " + d);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("sweep: warning: the scene has nothing random"), std::string::npos) << r.out;
  const std::vector<std::string> cells = lines(slurp(d + "/cells.csv"));
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(cells[1].rfind("0,2,6,2,repeats;few,", 0), 0u) << cells[1];
  // Both starts converge: Wilson's interval for 2 of 2, not 6 of 6.
  EXPECT_NE(cells[1].find(",1,0.3423802275,1,"), std::string::npos) << cells[1];
  // A seeded scene: every run distinct, no warning.
  const std::string e = test::fresh_dir("sweep_distinct_seeded");
  const test::CmdRun s = panservo("sweep --scene " + std::string(PANSERVO_SOURCE_DIR) +
                                  "/assets/scenes/good-traction.toml --set sim.duration=2 "
                                  "--set robot.gait=tripod --grid controller.k1=2 --starts 2 "
                                  "--seeds 6 --out " +
                                  e);
  ASSERT_EQ(s.status, 0) << s.out;
  EXPECT_EQ(s.out.find("warning"), std::string::npos) << s.out;
  EXPECT_EQ(lines(slurp(e + "/cells.csv"))[1].rfind("0,2,12,12,ok,", 0), 0u);
}

// A basin map: every grid point is a start or says why not, the outcomes are the runs', and
// the map is drawn; a bad grid is refused.
TEST(Sweep, BasinMapCoversTheGrid) {
  const std::string d = test::fresh_dir("sweep_basin");
  test::CmdRun r = panservo("basin --scene " + kScene + " --grid 8x6 --out " + d);
  ASSERT_EQ(r.status, 0) << r.out;
  const std::vector<std::string> rows = lines(slurp(d + "/basin.csv"));
  ASSERT_EQ(rows.size(), 1u + 8 * 6);
  int starts = 0, converged = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const bool start = rows[i].find(",not_a_start,") == std::string::npos;
    starts += start;
    converged += rows[i].find(",converged,") != std::string::npos;
    if (!start) {
      EXPECT_NE(rows[i].find(",nan,nan,0"), std::string::npos) << rows[i];
    }
  }
  EXPECT_GT(converged, 0);
  EXPECT_LT(starts, 8 * 6) << "the grid's corners lie outside V";
  EXPECT_NE(r.out.find(std::to_string(starts) + " starts of 48"), std::string::npos) << r.out;
  EXPECT_GT(fs::file_size(d + "/basin.png"), 5000u);
  for (const char* bad : {" --grid 1x5", " --grid 10", " --x 2:1", " --max-phi 2",
                          " --grid 4294967298x2", " --grid 2x4294967298", " --grid 2x-4294967294",
                          " --theta nan", " --alpha nan", " --theta inf", " --jobs 100000"}) {
    r = panservo("basin --scene " + kScene + bad + " --out " + d + "_bad");
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.out;
    EXPECT_FALSE(fs::exists(d + "_bad")) << bad;
  }
}

}  // namespace
}  // namespace panservo

#include "panservo/app/sweep.hpp"

namespace panservo {
namespace {

// The paired tests against values worked by hand.
TEST(PairedTests, McNemarAndWilcoxonExact) {
  // 10 discordant pairs one way, 2 the other: 2 P(X <= 2), X ~ B(12, 1/2) = 2 * 79 / 4096.
  EXPECT_NEAR(mcnemar_exact_p(10, 2), 2 * 79.0 / 4096, 1e-12);
  EXPECT_NEAR(mcnemar_exact_p(2, 10), 2 * 79.0 / 4096, 1e-12);
  EXPECT_EQ(mcnemar_exact_p(0, 0), 1);
  EXPECT_EQ(mcnemar_exact_p(3, 3), 1);
  // Five positive differences: W+ = 15 of 15, 2 / 32.
  EXPECT_NEAR(wilcoxon_exact_p({1, 2, 3, 4, 5}), 2.0 / 32, 1e-12);
  // Ranks 1..6 with rank 2 negative: P(W- <= 2) = 3 / 64 ({}, {1}, {2}).
  EXPECT_NEAR(wilcoxon_exact_p({1, -2, 3, 4, 5, 6}), 6.0 / 64, 1e-12);
  // Zeros dropped; ties share mid-ranks (|d| = 1, 1: ranks 1.5, 1.5; W+ = 3 of 3).
  EXPECT_NEAR(wilcoxon_exact_p({0, 1, 1}), 2.0 / 4, 1e-12);
  EXPECT_EQ(wilcoxon_exact_p({}), 1);
  // Symmetric differences: no evidence.
  EXPECT_NEAR(wilcoxon_exact_p({-1, 1, -2, 2}), 1.0, 1e-12);
}

}  // namespace
}  // namespace panservo

#include "panservo/app/basin.hpp"

namespace panservo {
namespace {

// Issue 21: a basin map's runs stop once their outcome is decided (the first landmark loss),
// and a map for the same parameters reuses the runs of the one before; neither changes an
// outcome of the full runs.
TEST(Basin, EarlyStoppedOutcomesAreTheFullRuns) {
  // Two rows of the closed-loop example's default 25x19 map: the goal's (where a start at
  // p1 = -1/6 loses the landmark) and the one half a metre behind it.
  const Scene scene =
      load_scene_file(std::string(PANSERVO_SOURCE_DIR) + "/tests/scenes/model_example.toml");
  BasinSpec spec;
  spec.nx = 25;
  spec.ny = 2;
  spec.y0 = -2.5;
  spec.y1 = -2;
  spec.jobs = 2;
  spec.stop_when_decided = false;
  const BasinMap full = compute_basin(scene, spec);
  spec.stop_when_decided = true;
  RunCache cache;
  spec.cache = &cache;
  const BasinMap early = compute_basin(scene, spec);
  ASSERT_EQ(early.outcome.size(), full.outcome.size());
  EXPECT_EQ(early.outcome, full.outcome);
  EXPECT_GT(full.counts[0], 0) << "some start converges";
  EXPECT_GT(full.counts[1], 0) << "some start loses the landmark";
  for (std::size_t k = 0; k < full.outcome.size(); ++k)
    if (full.outcome[k] == BasinOutcome::landmark_lost) {
      EXPECT_EQ(early.landmark_lost[k], 1) << k;  // stopped at its first loss
      EXPECT_GE(full.landmark_lost[k], 1) << k;
    } else if (full.outcome[k] != BasinOutcome::not_a_start) {
      EXPECT_EQ(early.final_error[k], full.final_error[k]) << k;  // the same run
    }
  EXPECT_EQ(cache.size(), static_cast<std::size_t>(early.starts));
  // The same map again: every run from the cache, the same outcomes.
  const BasinMap again = compute_basin(scene, spec);
  EXPECT_EQ(cache.hits(), static_cast<std::uint64_t>(early.starts));
  EXPECT_EQ(again.outcome, early.outcome);
  EXPECT_EQ(again.settling_time.size(), early.settling_time.size());
  // Other gains: no run is reused.
  const Scene other = load_scene_file(
      std::string(PANSERVO_SOURCE_DIR) + "/tests/scenes/model_example.toml", {"controller.k1=2.5"});
  (void)compute_basin(other, spec);
  EXPECT_EQ(cache.hits(), static_cast<std::uint64_t>(early.starts));
}

// Runs in an order of one's own: the rows come in that order and are run_all's rows.
TEST(Sweep, RunListGivesRunAllsRowsInItsOrder) {
  const Scene scene =
      load_scene_file(std::string(PANSERVO_SOURCE_DIR) + "/tests/scenes/model_example.toml",
                      {"sim.duration=2", "disturbance.fore_std=0.2"});
  SweepSpec spec;
  spec.starts = 3;
  spec.seeds = 2;
  spec.jobs = 2;
  const Sweep sweep(scene, spec);
  std::vector<std::string> all;
  sweep.run_all([&](const RunMetrics& m) { all.push_back(sweep.runs_row(m)); });
  ASSERT_EQ(all.size(), 6u);
  const std::vector<std::uint64_t> list = {5, 0, 3, 3, 1};
  std::vector<std::string> listed;
  sweep.run_list(list, [&](const RunMetrics& m) { listed.push_back(sweep.runs_row(m)); });
  ASSERT_EQ(listed.size(), list.size());
  for (std::size_t i = 0; i < list.size(); ++i) EXPECT_EQ(listed[i], all[list[i]]) << i;
  EXPECT_NE(all[0], all[1]) << "the seed changes a run";
  EXPECT_THROW(sweep.run_list({6}, [](const RunMetrics&) {}), std::out_of_range);
}

// The coarse grids inside a grid, coarsest first, with at least 5 points along each axis.
TEST(Basin, CoarseLevelsAreSubgrids) {
  EXPECT_EQ(basin_levels(25, 19), std::vector<int>{2});  // 13x10
  EXPECT_EQ(basin_levels(41, 31), std::vector<int>{2});  // 21x16
  EXPECT_EQ(basin_levels(81, 61), (std::vector<int>{4, 2}));
  EXPECT_EQ(basin_levels(33, 33), (std::vector<int>{8, 4, 2}));
  EXPECT_TRUE(basin_levels(13, 10).empty());
  EXPECT_TRUE(basin_levels(7, 9).empty());  // 4x5: too coarse
  EXPECT_TRUE(basin_levels(2, 2).empty());
}

bool same_map(const BasinMap& a, const BasinMap& b) {
  const auto same = [](const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() &&
           std::equal(x.begin(), x.end(), y.begin(), [](double u, double v) {
             return u == v || (std::isnan(u) && std::isnan(v));
           });
  };
  return a.p1s == b.p1s && a.p2s == b.p2s && a.outcome == b.outcome &&
         same(a.settling_time, b.settling_time) && same(a.final_error, b.final_error) &&
         a.landmark_lost == b.landmark_lost && a.starts == b.starts &&
         std::equal(a.counts, a.counts + 3, b.counts);
}

// The closed-loop example for 8 s, and a 9x9 map of it on two threads (5x5 the coarse level).
Scene short_example() {
  return load_scene_file(std::string(PANSERVO_SOURCE_DIR) + "/tests/scenes/model_example.toml",
                         {"sim.duration=8"});
}
BasinSpec nine_by_nine() {
  BasinSpec spec;
  spec.nx = spec.ny = 9;
  spec.jobs = 2;
  return spec;
}

// The coarse grid's points run first: its map comes before the whole one, and is the coarse
// grid's own map (the ideal plant: the seed changes nothing); the whole map is the one run in
// row order. No cache: every map from its own runs.
TEST(Basin, CoarseLevelFirstIsTheCoarseGridsMap) {
  const Scene scene = short_example();
  BasinSpec spec = nine_by_nine();
  std::vector<BasinMap> levels;
  std::vector<std::uint64_t> done_at_level;
  std::uint64_t done = 0;
  const BasinMap fine = compute_basin(
      scene, spec, [&](std::uint64_t d, std::uint64_t) { done = d; }, nullptr,
      [&](const BasinMap& m) {
        levels.push_back(m);
        done_at_level.push_back(done);
      });
  ASSERT_EQ(levels.size(), 1u);
  spec.coarse_first = false;
  const BasinMap in_rows = compute_basin(scene, spec);
  EXPECT_TRUE(same_map(fine, in_rows));
  spec.nx = spec.ny = 5;
  const BasinMap coarse = compute_basin(scene, spec);
  EXPECT_TRUE(same_map(levels[0], coarse));
  EXPECT_EQ(done_at_level[0], static_cast<std::uint64_t>(coarse.starts))
      << "the coarse map came once its own runs were done, before the others";
  EXPECT_LT(coarse.starts, fine.starts);
  EXPECT_GT(coarse.counts[0], 0) << "some start converges";
  EXPECT_GT(coarse.counts[1] + coarse.counts[2], 0) << "some start does not";
  for (std::size_t j = 0; j < 5; ++j)
    for (std::size_t i = 0; i < 5; ++i)
      EXPECT_EQ(coarse.outcome[j * 5 + i], fine.outcome[2 * j * 9 + 2 * i]) << i << "," << j;
}

// A work that throws, or returns without its final result, still ends its job: with a final
// result that says why, and the job no longer busy (the GUI's frames are paced while it is).
struct ProbeJob : BackgroundJob<BasinJobResult> {
  void start_throwing() {
    run([](Context&) { throw std::runtime_error("the probe threw"); });
  }
  void start_silent() {
    run([](Context&) {});
  }
};

TEST(BackgroundJob, AWorkThatThrowsOrPostsNothingEndsWithAFinalResult) {
  ProbeJob job;
  job.start_throwing();
  ASSERT_TRUE(job.wait(60));
  std::optional<BasinJobResult> r = job.take();
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->final);
  EXPECT_EQ(r->error, "the probe threw");
  EXPECT_FALSE(job.busy());
  job.start_silent();
  ASSERT_TRUE(job.wait(60));
  r = job.take();
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->final);
  EXPECT_EQ(r->error, "no result");
  EXPECT_FALSE(job.busy());
  EXPECT_FALSE(job.take().has_value());
}

// A map on its own thread: the coarse level, then the whole map (the same as compute_basin's);
// a refused spec ends with its message; a cancelled one ends.
TEST(Basin, JobHandsOutTheCoarseMapThenTheWholeOne) {
  const Scene scene = short_example();
  BasinSpec spec = nine_by_nine();
  RunCache cache;
  spec.cache = &cache;
  BasinJob job;
  EXPECT_FALSE(job.busy());
  job.start(scene, spec);
  EXPECT_TRUE(job.busy());
  ASSERT_TRUE(job.wait(600));
  auto coarse = job.take();
  ASSERT_TRUE(coarse.has_value());
  EXPECT_FALSE(coarse->final);
  EXPECT_EQ(coarse->map.p1s.size(), 5u);
  auto whole = job.take();
  ASSERT_TRUE(whole.has_value());
  EXPECT_TRUE(whole->final);
  EXPECT_FALSE(whole->cancelled);
  EXPECT_TRUE(whole->error.empty()) << whole->error;
  EXPECT_GE(whole->seconds, coarse->seconds);
  EXPECT_FALSE(job.take().has_value());
  EXPECT_FALSE(job.busy());
  EXPECT_EQ(job.done(), static_cast<std::uint64_t>(whole->map.starts));
  EXPECT_EQ(job.total(), job.done());
  spec.cache = nullptr;
  EXPECT_TRUE(same_map(whole->map, compute_basin(scene, spec)));

  spec.max_phi = 2;
  job.start(scene, spec);
  ASSERT_TRUE(job.wait(600));
  auto refused = job.take();
  ASSERT_TRUE(refused.has_value());
  EXPECT_TRUE(refused->final);
  EXPECT_NE(refused->error.find("max_phi"), std::string::npos) << refused->error;

  spec.max_phi = 1;
  spec.nx = spec.ny = 41;
  job.start(scene, spec);
  job.cancel();
  ASSERT_TRUE(job.wait(600));
  std::optional<BasinJob::Result> last;
  while (auto r = job.take()) last = std::move(r);
  ASSERT_TRUE(last.has_value());
  EXPECT_TRUE(last->final);
  EXPECT_TRUE(last->cancelled || last->map.starts == static_cast<int>(job.done()));
  EXPECT_FALSE(job.busy());
}

}  // namespace
}  // namespace panservo
