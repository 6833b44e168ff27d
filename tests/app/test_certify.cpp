// panservo certify (docs/certify.md): etadot against eta's change along the simulated ideal
// plant, the summary against its own samples, the disturbance bound's monotonicity, refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "common/process.hpp"
#include "panservo/app/certify.hpp"
#include "panservo/core/plant.hpp"

namespace panservo {
namespace {

namespace fs = std::filesystem;
using test::panservo;
using test::slurp;

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> out;
  std::istringstream is(slurp(path));
  for (std::string l; std::getline(is, l);) {
    std::vector<std::string> row;
    std::istringstream ls(l);
    for (std::string c; std::getline(ls, c, ',');) row.push_back(c);
    out.push_back(row);
  }
  return out;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  EXPECT_NE(it, header.end()) << name;
  return static_cast<std::size_t>(it - header.begin());
}

// The plant's RK4 stages with the controller's command plus a disturbance acceleration d on
// u1dot and w on alphaddot.
struct DisturbedStages final : CommandSource {
  const Controller& c;
  double d, w;
  DisturbedStages(const Controller& c, double d, double w) : c(c), d(d), w(w) {}
  Command command(const Measurement& m) override { return add(c.evaluate(m).cmd); }
  Command add(Command u) const {
    u.v1 += d;
    u.v3 += w;
    return u;
  }
};

std::vector<CertifySample> draw(const Scene& s, const CertifySpec& spec) {
  std::vector<CertifySample> all;
  Certify(s, spec).run([&](const CertifySample& x) { all.push_back(x); });
  return all;
}

// etadot (and its disturbance terms) against eta's change over one RK4 step of the ideal
// plant, dt = 1e-5 s, from sampled states: (eta(x1) - eta(x0)) / dt against the mean of the
// rates at both ends (the trapezoid rule, error O(dt^2)).
TEST(Certify, EtadotIsEtasRateAlongTheSimulatedIdealPlant) {
  const Scene s = load_scene_file(test::kModelScene);
  CertifySpec spec;
  spec.samples = 400;
  spec.seed = 7;
  const Certify cert(s, spec);
  const Controller& c = cert.controller();
  const double dt = 1e-5;
  int checked = 0;
  double worst = 0;
  for (const CertifySample& smp : draw(s, spec)) {
    // Away from the branch cut of angle(Pf), where the unlifted evaluation jumps.
    if (std::abs(c.evaluate_task(smp.x.z(), smp.x.zdot(), smp.x.theta).angle_Pf) > kPi - 0.05)
      continue;
    for (const auto& [d, w] : {std::pair{0.0, 0.0}, std::pair{0.7, -0.4}}) {
      IdealPlant plant(s.sensor, smp.x);
      DisturbedStages stages(c, d, w);
      plant.advance(dt, stages.add(c.evaluate(measure_state(s.sensor, smp.x, 0)).cmd), &stages);
      const BodyState x1 = plant.state();
      const EtaRate r0 = eta_rate(c, smp.x), r1 = eta_rate(c, x1);
      ASSERT_TRUE(r0.ok && r1.ok);
      const double fd = (r1.eta - r0.eta) / dt;
      const double rate =
          0.5 * (r0.etadot + d * r0.fore + w * r0.pan + r1.etadot + d * r1.fore + w * r1.pan);
      const double err = std::abs(fd - rate) / (1 + std::abs(rate));
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-4) << "sample " << smp.index << " d " << d << ": finite difference " << fd
                           << ", etadot " << rate << " (eta " << r0.eta << ")";
      ++checked;
    }
  }
  EXPECT_GT(checked, 700);
  RecordProperty("worst_relative_error", std::to_string(worst));

  // A short run from the scene's start: eta(T) - eta(0) against the trapezoid sum of etadot
  // over 200 steps of 1e-4 s, the lifted angle accepted once per step as the runner does.
  Controller run = c;
  run.reset();
  IdealPlant plant(s.sensor, s.initial);
  struct Stages final : CommandSource {
    const Controller& c;
    explicit Stages(const Controller& c) : c(c) {}
    Command command(const Measurement& m) override { return c.evaluate(m).cmd; }
  } stages(run);
  const double eta0 = eta_rate(c, s.initial).eta;
  double integral = 0, prev = eta_rate(c, s.initial).etadot;
  for (int k = 0; k < 200; ++k) {
    const ControllerOutput o = run.evaluate(plant.measure());
    run.commit(o);
    plant.advance(1e-4, o.cmd, &stages);
    const double now = eta_rate(c, plant.state()).etadot;
    integral += 0.5 * (prev + now) * 1e-4;
    prev = now;
  }
  const double change = eta_rate(c, plant.state()).eta - eta0;
  EXPECT_NEAR(change, integral, 1e-6 * (1 + std::abs(change))) << "eta(0) " << eta0;
  EXPECT_LT(change, 0);  // Proposition 1 from this start
}

// The summary's largest etadot and share of positive rates are those of samples.csv, map.csv
// agrees with both, and the same seed gives the same bytes.
TEST(Certify, SummaryIsWhatTheSamplesGive) {
  const std::string a = test::fresh_dir("certify_a"), b = test::fresh_dir("certify_b");
  const std::string args =
      "certify --scene " + test::kModelScene + " --samples 20000 --grid 30x25 --seed 3";
  const test::CmdRun r = panservo(args + " --out " + a);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto rows = read_csv(a + "/samples.csv");
  // The samples, then after each doubling segment the states refined from it (refined = 1).
  const std::size_t ce = column(rows[0], "etadot"), cr = column(rows[0], "refined");
  double max_rate = -1e300;
  long long positive = 0, drawn = 0, refined = 0, refined_positive = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const double v = std::stod(rows[i][ce]);
    max_rate = std::max(max_rate, v);
    if (rows[i][cr] == "1") {
      ++refined;
      if (v > 0) ++refined_positive;
      continue;
    }
    ++drawn;
    if (v > 0) ++positive;
  }
  EXPECT_EQ(drawn, 20000);
  EXPECT_GT(refined, 0);
  EXPECT_NE(r.out.find(std::to_string(refined) + " states refined"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("and " + std::to_string(refined_positive) + " of the refined states"),
            std::string::npos)
      << r.out;
  const auto at = r.out.find("largest etadot: ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const double reported = std::stod(r.out.substr(at + 16));
  EXPECT_NEAR(reported, max_rate, 1e-8 * std::abs(max_rate)) << r.out;
  EXPECT_NE(r.out.find("etadot > 0: " + std::to_string(positive) + " samples"), std::string::npos)
      << r.out;

  const auto map = read_csv(a + "/map.csv");
  ASSERT_EQ(map.size(), 1u + 30 * 25);
  long long count = 0, pos = 0;
  double map_max = -1e300;
  for (std::size_t i = 1; i < map.size(); ++i) {
    count += std::stoll(map[i][column(map[0], "samples")]);
    pos += std::stoll(map[i][column(map[0], "positive")]);
    const std::string m = map[i][column(map[0], "max_etadot")];
    if (m != "nan") map_max = std::max(map_max, std::stod(m));
  }
  EXPECT_EQ(count, 20000);  // the map is of the samples drawn
  EXPECT_EQ(pos, positive);
  EXPECT_LE(map_max, max_rate);
  if (r.out.find("no map.png") == std::string::npos) {
    EXPECT_GT(fs::file_size(a + "/map.png"), 1000u);
  }

  ASSERT_EQ(panservo(args + " --out " + b).status, 0);
  EXPECT_EQ(slurp(a + "/samples.csv"), slurp(b + "/samples.csv"));
  const std::string c = test::fresh_dir("certify_c");
  ASSERT_EQ(
      panservo("certify --scene " + test::kModelScene + " --samples 20000 --seed 4 --out " + c)
          .status,
      0);
  EXPECT_NE(slurp(a + "/samples.csv"), slurp(c + "/samples.csv"));
}

// The bound over {eta > c} is a minimum over a set that shrinks as c grows: it can only grow.
// Below c0 (the largest eta with etadot >= 0) it is 0; at and above it, positive; and it is
// the largest |d| with etadot + |d| |fore| < 0 on every sample with eta > c.
TEST(Certify, DisturbanceBoundGrowsWithTheEtaLevel) {
  const Scene s = load_scene_file(test::kModelScene);
  CertifySpec spec;
  spec.samples = 20000;
  spec.seed = 11;
  spec.refine = false;  // the same states whatever c (the refinement searches within each set)
  const CertifyResult base = Certify(s, spec).run();
  ASSERT_GT(base.c0, 0) << "the saturation of eq. 5 gives etadot > 0 near the goal";
  std::vector<double> levels = {0.0,  0.5 * base.c0, base.c0, 2 * base.c0, 0.1, 1.0,
                                10.0, 100.0,         1000.0,  base.c_low,  1e5};
  std::sort(levels.begin(), levels.end());
  double last = -1;
  for (double c : levels) {
    spec.eta_level = c;
    const CertifyResult r = Certify(s, spec).run();
    EXPECT_GE(r.outside.fore, last) << "c = " << c;
    EXPECT_EQ(r.outside.blocked, c < base.c0) << "c = " << c;
    last = r.outside.fore;
    if (r.outside.blocked || !std::isfinite(r.outside.fore)) continue;
    EXPECT_GT(r.outside.fore, 0);
    const EtaRate& at = r.outside.at.r;
    EXPECT_NEAR(at.etadot + r.outside.fore * std::abs(at.fore), 0, 1e-9 * std::abs(at.etadot));
    EXPECT_LE(r.outside.both, r.outside.fore);
  }
  // The same samples whatever c: the level changes the bound only.
  EXPECT_EQ(Certify(s, spec).run().max_etadot, base.max_etadot);
}

TEST(Certify, BadInputExitsTwoNamingIt) {
  const std::string out = test::fresh_dir("certify_bad");
  for (const auto& [args, says] : std::vector<std::pair<std::string, std::string>>{
           {"--samples 0", "--samples"},
           {"--samples -3", "--samples"},
           {"--samples 100000001", "--samples 100000001"},
           {"--samples many", "--samples"},
           {"--grid 10", "--grid 10"},
           {"--grid 0x5", "--grid 0x5"},
           {"--grid 10x5x", "--grid 10x5x"},
           {"--grid 2000x5", "--grid 2000x5"},
           {"--set nope.key=1", "nope.key"},
           {"--eta-level -1", "--eta-level"},
           {"--max-phi 0", "--max-phi"},
           {"--max-speed -1", "--max-speed"},
           // 64-bit counts are range checked before they are narrowed.
           {"--grid 4294967297x2", "--grid 4294967297x2: N and M must be in 1..1000"},
           {"--grid 2x18446744073709551617", "--grid 2x18446744073709551617"},
           {"--seed 18446744073709551616", "--seed 18446744073709551616: must be a whole number"},
           {"--seed -1", "--seed -1"},
           {"--seed 1.5", "--seed 1.5"},
           {"--prove --band 0.5:0.5", "--band 0.5:0.5"},
           {"--prove --band 0.6:0.2", "--band 0.6:0.2"},
           {"--prove --band 0.2", "--band 0.2"},
           {"--prove --band 0.1:2", "--band 0.1:2"},
           {"--prove --band a:b", "--band a:b"},
           {"--prove --budget 0", "--budget 0"},
           {"--prove --budget nan", "--budget"},
           {"--prove --budget -5", "--budget -5"},
           {"--prove --set controller.orientation=nonsmooth", "--prove"},
           {"--observe --observe-starts 0", "--observe-starts 0"},
           {"--observe --observe-duration -1", "--observe-duration -1"},
           {"--band 0.1:0.2", "--band"},
           {"--budget 5", "--budget"},
           {"--observe-starts 5", "--observe-starts"}}) {
    const test::CmdRun r =
        panservo("certify --scene " + test::kModelScene + " " + args + " --out " + out);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(out)) << args << ": refused after work began";
  }
}

// The seed takes the whole 64-bit range: 2^64 - 1 is a seed, and not the same one as 2^63 - 1.
TEST(Certify, SeedTakesTheWhole64BitRange) {
  const std::string args =
      "certify --scene " + test::kModelScene + " --samples 300 --no-refine --grid 2x2";
  const test::CmdRun top = panservo(args + " --seed 18446744073709551615");
  const test::CmdRun mid = panservo(args + " --seed 9223372036854775807");
  ASSERT_EQ(top.status, 0) << top.out;
  ASSERT_EQ(mid.status, 0) << mid.out;
  EXPECT_NE(top.out.find("seed 18446744073709551615"), std::string::npos) << top.out;
  const auto largest = [](const std::string& out) {
    return out.substr(out.find("largest etadot"), 40);
  };
  EXPECT_NE(largest(top.out), largest(mid.out));
}

// What sampling cannot see is said: gains stiffer than the control period follows, and a
// navigation function too flat to move the robot; the shipped scene has neither warning.
TEST(Certify, WarnsOfWhatTheSamplingCannotSee) {
  const std::string args = "certify --scene " + test::kModelScene + " --samples 2000 --grid 2x2";
  const test::CmdRun stiff = panservo(args + " --set controller.k1=1e6");
  ASSERT_EQ(stiff.status, 0) << stiff.out;
  EXPECT_NE(stiff.out.find("warning: the closed loop is stiffer than its control period"),
            std::string::npos)
      << stiff.out;
  const test::CmdRun flat = panservo(args + " --set nf.eps=1e6");
  ASSERT_EQ(flat.status, 0) << flat.out;
  EXPECT_NE(flat.out.find("warning: the navigation function is so flat"), std::string::npos)
      << flat.out;
  const test::CmdRun plain = panservo(args);
  ASSERT_EQ(plain.status, 0) << plain.out;
  EXPECT_EQ(plain.out.find("warning:"), std::string::npos) << plain.out;
  EXPECT_NE(plain.out.find("no discrete control period"), std::string::npos) << plain.out;
}

// A disk too full for samples.csv is refused with sizes that mean something (not "needs about
// 0 MB, 0 MB free"): a 64 kB tmpfs, filled, in a private mount namespace.
TEST(Certify, NearFullDiskSaysHowMuchIsNeededAndFree) {
  const std::string dir = test::fresh_dir("certify_full");
  fs::create_directories(dir);
  const std::string inner =
      "mount -t tmpfs -o size=64k tmpfs " + dir + " && (dd if=/dev/zero of=" + dir +
      "/fill bs=4096 2>/dev/null; true) && " + PANSERVO_BINARY_DIR + "/panservo certify --scene " +
      test::kModelScene + " --samples 1000 --out " + dir + "/out; echo status=$?; test -e " + dir +
      "/out && echo out-exists";
  const test::CmdRun r = test::run_command("unshare -rm sh -c '" + inner + "'");
  if (r.out.find("status=") == std::string::npos)
    GTEST_SKIP() << "no private mount namespace here: " << r.out;
  EXPECT_NE(r.out.find("status=2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("samples.csv needs about 320.0 kB, "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("0 MB, 0 MB"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("out-exists"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace panservo
