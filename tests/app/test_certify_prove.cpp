// certify's refinement, proof and observed tolerance (docs/certify.md): the falsifier finds the
// default scene's counter-example, the interval enclosure holds every state of its box, small
// boxes near the goal are decided, the prover never proves a band where the falsifier has a
// counter-example, and the observed tolerance is the edge between runs that reach eta <= c and
// runs that do not.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "common/process.hpp"
#include "panservo/app/certify.hpp"
#include "panservo/app/observe.hpp"
#include "panservo/app/prove.hpp"

namespace panservo {
namespace {

const std::string kModel = std::string(PANSERVO_SOURCE_DIR) + "/tests/scenes/model_example.toml";
const std::string kDefault = std::string(PANSERVO_SOURCE_DIR) + "/assets/scenes/default.toml";

// A band near the goal with the model example's gains with no counter-example found
// (docs/certify.md, "Proof").
constexpr double kBandLo = 0.02, kBandHi = 0.05;

// The default scene's counter-example in the band 0.05 < eta < 1 (a state with etadot > 0 at
// eta ~ 0.8) is found from 1e5 samples with the default settings, by the refinement: the
// samples alone miss it.
TEST(CertifyRefine, FindsTheDefaultScenesCounterExampleFrom1e5Samples) {
  const Scene s = load_scene_file(kDefault);
  CertifySpec spec;
  spec.samples = 100000;
  const auto t0 = std::chrono::steady_clock::now();
  const CertifyResult r = Certify(s, spec).run();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("seconds", std::to_string(secs));
  ASSERT_TRUE(r.band.blocked) << "band figure " << r.band.fore;
  const CertifySample& at = r.band.at;
  EXPECT_GT(at.r.etadot, 0);
  EXPECT_GT(at.r.eta, 0.05);
  EXPECT_LT(at.r.eta, 1.0);
  // It is what the controller says at that state.
  const EtaRate again = eta_rate(Certify(s, spec).controller(), at.x);
  EXPECT_EQ(again.etadot, at.r.etadot);
  EXPECT_GT(r.refined_positive, 0);
  // The doubling sequence: 1e4, 2e4, 4e4, 8e4, 1e5, each figure at most the one before.
  ASSERT_EQ(r.checkpoints.size(), 5u);
  const long long counts[] = {10000, 20000, 40000, 80000, 100000};
  double last = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(r.checkpoints[i].samples, counts[i]);
    const double f = r.checkpoints[i].band_blocked ? 0 : r.checkpoints[i].band_fore;
    EXPECT_LE(f, last);
    last = f;
  }
  EXPECT_TRUE(r.checkpoints.back().band_blocked);

  // The samples alone, the same 1e5 draws, do not find one.
  spec.refine = false;
  const CertifyResult raw = Certify(s, spec).run();
  EXPECT_EQ(raw.samples, r.samples);
  EXPECT_FALSE(raw.band.blocked) << "the refinement is not what found it";
  EXPECT_EQ(raw.refined, 0);
}

// The first line says what the figure is; the doubling sequence and the summary line follow.
TEST(CertifyRefine, OutputSaysItIsAnUpperEstimate) {
  const test::CmdRun r =
      test::panservo("certify --scene " + kDefault + " --samples 100000 --grid 10x10");
  ASSERT_EQ(r.status, 0) << r.out;
  // The first line of the report (the progress bar, on stderr, is joined in here).
  std::string first;
  std::istringstream lines(r.out);
  for (std::string l; std::getline(lines, l);)
    if (!l.empty() && l[0] != '[' && l[0] != '\r') {
      first = l;
      break;
    }
  EXPECT_NE(first.find("not a proof"), std::string::npos) << first;
  EXPECT_NE(first.find("upper estimates"), std::string::npos) << first;
  EXPECT_NE(r.out.find("by sample count"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" 10000: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" 100000: none (etadot >= 0);"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sampled: none: a state with etadot >= 0 was found"), std::string::npos)
      << r.out;
}

// Every state of the band in a box lies within the box's enclosure: eta from the controller's
// own double evaluation (eta_rate) within the eta bounds, and etadot below the upper bound,
// over random boxes near the goal and across the sampled region.
TEST(CertifyProve, EnclosureHoldsEveryPointOfItsBox) {
  for (const std::string& scene : {kModel, kDefault}) {
    const Scene s = load_scene_file(scene);
    const Certify cert(s, CertifySpec{});
    const Controller& c = cert.controller();
    ProveSpec spec;
    spec.band_lo = 0.01;
    spec.band_hi = 1;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    int checked = 0, boxes = 0, near_cut = 0;
    for (int n = 0; n < 6000 && boxes < 450; ++n) {
      // A box of random size round a random centre; a third within 0.5 m of the goal, a third
      // on the goal's +p1 side, where Pf points along -p1: angle(Pf)'s branch cut.
      const double reach = n % 3 == 1 ? 0.5 : 2.5;
      ProveQ mid{reach * (2 * u(rng) - 1), -2 + reach * (2 * u(rng) - 1), 0.6 * (2 * u(rng) - 1),
                 0.02 * (2 * u(rng) - 1),  0.5 * (2 * u(rng) - 1),        0.5 * (2 * u(rng) - 1)};
      if (n % 3 == 2) {
        mid[0] = 0.3 * u(rng);
        mid[1] = -2 + 0.01 * (2 * u(rng) - 1);
        mid[2] = 0.01 * (2 * u(rng) - 1);
      }
      const double size = std::pow(10.0, -4 * u(rng));
      const ProveQ half{0.2 * size, 0.2 * size, 0.1 * size, 0.01 * size, 0.3, 0.3};
      ProveBox b;
      for (std::size_t i = 0; i < 6; ++i) {
        b.lo[i] = mid[i] - half[i];
        b.hi[i] = mid[i] + half[i];
      }
      const BoxEnclosure e = enclose(cert, spec, b);
      if (e.kind == BoxEnclosure::Kind::undecided && e.eta_lo == 0 && e.eta_hi == 0) continue;
      ++boxes;
      for (int k = 0; k < 20; ++k) {
        ProveQ q;
        for (std::size_t i = 0; i < 6; ++i) q[i] = b.lo[i] + (b.hi[i] - b.lo[i]) * u(rng);
        BodyState x;
        if (!state_of(c, q, x)) continue;
        const EtaRate r = eta_rate(c, x);
        if (!r.ok || !(r.eta > spec.band_lo && r.eta < spec.band_hi)) continue;
        ++checked;
        const ControllerOutput o = c.evaluate_task(x.z(), Vec3::Zero(), 0);
        if (std::abs(std::atan2(o.f[1], o.f[0])) > 3) ++near_cut;
        EXPECT_NE(e.kind, BoxEnclosure::Kind::outside) << scene << " box " << n;
        // Rounding of the double path (theta from phi_dir, u1 from f): a relative 1e-9.
        const double tol_eta = 1e-9 * (1 + std::abs(r.eta));
        EXPECT_GE(r.eta, e.eta_lo - tol_eta) << scene << " box " << n;
        EXPECT_LE(r.eta, e.eta_hi + tol_eta) << scene << " box " << n;
        EXPECT_LE(r.etadot, e.etadot_hi + 1e-9 * (1 + std::abs(r.etadot))) << scene << " box " << n;
        if (e.kind == BoxEnclosure::Kind::negative) {
          EXPECT_LT(r.etadot + e.ratio_fore * std::abs(r.fore), 0) << scene << " box " << n;
          EXPECT_LT(r.etadot + e.ratio_both * std::hypot(r.fore, r.pan), 0)
              << scene << " box " << n;
        }
      }
    }
    EXPECT_GT(boxes, 100) << scene;
    EXPECT_GT(checked, 500) << scene;
    EXPECT_GT(near_cut, 20) << scene << ": states with angle(Pf) within 0.14 rad of the cut";
  }
}

// Boxes small enough round band states near the goal are decided: etadot < 0 on the box's
// whole disc of velocities, with a positive tolerated disturbance that holds at its states.
TEST(CertifyProve, SmallBoxesNearTheGoalAreDecidedNegative) {
  const Scene s = load_scene_file(kModel);
  CertifySpec cs;
  cs.samples = 20000;
  cs.eta_level = kBandLo;
  cs.max_phi = kBandHi;
  const Certify cert(s, cs);
  const Controller& c = cert.controller();
  ProveSpec spec;
  spec.band_lo = kBandLo;
  spec.band_hi = kBandHi;
  const double E = std::sqrt(2 * kBandHi);
  int negative = 0, tried = 0;
  cert.run([&](const CertifySample& x) {
    if (x.refined || !(x.r.eta > kBandLo && x.r.eta < kBandHi) || tried >= 40) return;
    ++tried;
    const ProveQ q = q_of(c, x.x);
    const ProveQ half{3e-4, 3e-4, 3e-4, 3e-6, 0, 0};
    ProveBox b;
    for (std::size_t i = 0; i < 4; ++i) {
      b.lo[i] = q[i] - half[i];
      b.hi[i] = q[i] + half[i];
    }
    b.lo[4] = b.lo[5] = -E;
    b.hi[4] = b.hi[5] = E;
    const BoxEnclosure e = enclose(cert, spec, b);
    EXPECT_NE(e.kind, BoxEnclosure::Kind::outside) << "a band state's box";
    EXPECT_LE(x.r.etadot, e.etadot_hi);
    if (e.kind != BoxEnclosure::Kind::negative) return;
    ++negative;
    EXPECT_GT(e.ratio_fore, 0);
    EXPECT_LT(x.r.etadot + e.ratio_fore * std::abs(x.r.fore), 0);
  });
  EXPECT_EQ(tried, 40);
  EXPECT_GT(negative, 20);
}

// A true proof: on the model example's band 0.005 < eta < 0.01 near the goal, every box is
// decided (etadot < 0 with a margin), and the proved tolerance is positive and never above the
// falsifier's upper estimate on the same band (a proved bound holds at every sampled state, so
// it is at most the least sampled ratio). The budget is generous so that a loaded machine
// holds; the idle time is reported in docs/certify.md, not asserted here.
TEST(CertifyProve, ProvesABandNearTheGoal) {
  constexpr double lo = 0.005, hi = 0.01;
  const Scene s = load_scene_file(kModel);
  CertifySpec cs;
  cs.samples = 20000;
  cs.eta_level = lo;
  cs.max_phi = 0.03;
  const Certify cert(s, cs);
  // The falsifier's figures on the band: the least -etadot / |fore| and -etadot / |(fore, pan)|
  // over its samples and refined states there.
  double fore = std::numeric_limits<double>::infinity(), both = fore;
  long long in_band = 0, nonnegative = 0;
  cert.run([&](const CertifySample& x) {
    if (!(x.r.eta > lo && x.r.eta < hi)) return;
    ++in_band;
    if (x.r.etadot >= 0) ++nonnegative;
    if (x.r.fore != 0) fore = std::min(fore, -x.r.etadot / std::abs(x.r.fore));
    const double n = std::hypot(x.r.fore, x.r.pan);
    if (n != 0) both = std::min(both, -x.r.etadot / n);
  });
  ASSERT_GT(in_band, 50);
  ASSERT_EQ(nonnegative, 0) << "the falsifier has a counter-example on the band";

  ProveSpec spec;
  spec.band_lo = lo;
  spec.band_hi = hi;
  spec.budget = 900;
  const ProveResult p = prove(cert, spec);
  RecordProperty("seconds", std::to_string(p.seconds));
  RecordProperty("boxes", std::to_string(p.boxes));
  ASSERT_TRUE(p.proved) << p.undecided << " undecided of " << p.boxes << " boxes, timed out "
                        << p.timed_out;
  EXPECT_TRUE(p.band_in_box);
  EXPECT_EQ(p.undecided, 0);
  EXPECT_GT(p.negative, 0);
  EXPECT_GT(p.fore, 0);
  EXPECT_GT(p.both, 0);
  EXPECT_LE(p.both, p.fore);  // |(d, w)| >= |d|: the pan channel can only lower it
  EXPECT_LE(p.fore, fore) << "a proved bound above the sampled upper estimate";
  EXPECT_LE(p.both, both) << "a proved bound above the sampled upper estimate";
}

// On the default scene's band 0.05 < eta < 1, where the falsifier has a counter-example, the
// prover does not say proved, and the counter-example lies in a box it left undecided.
TEST(CertifyProve, NeverProvedWhereTheFalsifierHasACounterExample) {
  const Scene s = load_scene_file(kDefault);
  CertifySpec cs;
  cs.samples = 100000;
  const Certify cert(s, cs);
  const CertifyResult r = cert.run();
  ASSERT_TRUE(r.band.blocked);
  const ProveQ q = q_of(cert.controller(), r.band.at.x);
  ProveSpec spec;
  spec.band_lo = 0.05;
  spec.band_hi = 1;
  spec.budget = 8;
  const ProveResult p = prove(cert, spec);
  EXPECT_FALSE(p.proved);
  EXPECT_GT(p.undecided, 0);
  ASSERT_EQ(p.undecided_boxes.size(), static_cast<std::size_t>(p.undecided));
  ASSERT_TRUE(p.domain.contains(q));
  bool held = false;
  for (const ProveBox& b : p.undecided_boxes) held = held || b.contains(q);
  EXPECT_TRUE(held) << "the counter-example is in a box the prover called decided";

  // The command says so.
  const test::CmdRun run = test::panservo("certify --scene " + kDefault +
                                          " --samples 20000 --prove --band 0.05:1 --budget 3");
  ASSERT_EQ(run.status, 0) << run.out;
  EXPECT_EQ(run.out.find("\nproved:"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("not proved: "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("smallest box reached"), std::string::npos) << run.out;
}

// The observed tolerance is the edge of what the runs do: every start reaches eta <= c under
// the reported disturbance, and some start misses under the failing end of the bracket.
TEST(CertifyObserve, ReportsTheEdgeBetweenReachingAndMissing) {
  Scene s = load_scene_file(kModel);
  CertifySpec cs;
  cs.samples = 2000;
  const Certify cert(s, cs);
  std::vector<BodyState> starts;
  cert.run([&](const CertifySample& x) {
    if (!x.refined && x.r.eta > cs.eta_level && x.r.eta < 1 && starts.size() < 4)
      starts.push_back(x.x);
  });
  ASSERT_EQ(starts.size(), 4u);
  ObserveSpec spec;
  spec.duration = 20;
  spec.dt = s.sim.dt;
  const ObservedTolerance t = observe(cert, starts, spec);
  ASSERT_FALSE(t.undisturbed_fails);
  EXPECT_GT(t.fore_pos.pass, 0);
  EXPECT_GT(t.fore_neg.pass, 0);
  EXPECT_GT(t.pan_pos.pass, 0);
  for (const ObservedEdge& e : {t.fore_pos, t.fore_neg, t.pan_pos, t.pan_neg}) {
    if (e.capped) continue;
    EXPECT_LE(e.fail - e.pass, spec.tolerance * e.fail * (1 + 1e-12));
  }
  std::vector<std::size_t> order{0, 1, 2, 3};
  long long runs = 0;
  EXPECT_TRUE(all_reach(cert, starts, t.fore_pos.pass, 0, cs.eta_level, spec, order, runs));
  EXPECT_FALSE(all_reach(cert, starts, t.fore_pos.fail, 0, cs.eta_level, spec, order, runs));
  EXPECT_TRUE(all_reach(cert, starts, -t.fore_neg.pass, 0, cs.eta_level, spec, order, runs));
  EXPECT_FALSE(all_reach(cert, starts, -t.fore_neg.fail, 0, cs.eta_level, spec, order, runs));

  // disturbance.fore reaches panservo sim's ideal plant: the trace changes, and 0 is the
  // undisturbed trace to the byte.
  const std::string dir = ::testing::TempDir();
  const auto trace = [&](const std::string& name, const std::string& set) {
    const std::string path = dir + "/certify_observe_" + name + ".csv";
    const test::CmdRun r = test::panservo("sim --scene " + kModel + " --set sim.duration=2" + set +
                                          " --trace " + path);
    EXPECT_EQ(r.status, 0) << r.out;
    return test::slurp(path);
  };
  const std::string plain = trace("plain", "");
  EXPECT_EQ(trace("zero", " --set disturbance.fore=0 --set disturbance.pan=0"), plain);
  EXPECT_NE(trace("fore", " --set disturbance.fore=0.5"), plain);
  EXPECT_NE(trace("pan_std", " --set disturbance.pan_std=0.5"), plain);

  const test::CmdRun o =
      test::panservo("certify --scene " + kModel + " --samples 2000 --observe --observe-starts 4");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("observed: "), std::string::npos) << o.out;
  EXPECT_NE(o.out.find(" m/s^2 fore-aft (+"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("sampled: "), std::string::npos) << o.out;
}

}  // namespace
}  // namespace panservo
