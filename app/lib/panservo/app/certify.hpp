// Proposition 1, numerically (docs/certify.md): states sampled in V, the rate of eta along the
// ideal closed loop at each, where it is positive, and the largest constant disturbance
// acceleration for which it stays negative outside a sublevel set of eta. No rendering here:
// panservo certify draws the map.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "panservo/scene/scene.hpp"

namespace panservo {

struct CertifySpec {
  long long samples = 200000;
  std::uint64_t seed = 0;
  int cols = 60, rows = 50;   // map cells along p1 and along p2
  double eta_level = 0.05;    // c: the bound holds outside {eta <= c}
  double max_phi = 1.0;       // states with phi above this are drawn again (1: all of V)
  double max_speed = 1.0;     // |u1| [m/s]
  double max_pan_rate = 1.0;  // |alphadot| [rad/s]
  // Local search from the lowest-margin samples (docs/certify.md, "Refinement"): the share of
  // each doubling segment's samples refined, at most refine_cap per segment; refine = false
  // reports the samples alone.
  bool refine = true;
  double refine_share = 0.01;
  long long refine_cap = 2000;
  int refine_evals = 400;  // evaluations of etadot per local search
};

// The largest --samples certify accepts.
inline constexpr long long kCertifyMaxSamples = 100000000;

// "NxM" (N cells along p1, M along p2, each 1..1000); throws SceneError naming the text.
void parse_certify_grid(const std::string& text, int& cols, int& rows);

// eta and its rate along the ideal closed loop at one state (docs/certify.md, "etadot").
struct EtaRate {
  bool ok = false;  // false: the controller refused the state (outside V); nothing else is set
  double phi = 0, theta_r = 0, eta0 = 0, eta1 = 0, eta = 0;
  double eta0dot = 0, eta1dot = 0;
  double etadot = 0;  // Upsilon2 eta0dot + eta1dot
  // The rate's derivative in a disturbance acceleration added to the plant: `fore` for one
  // along the body axis (u1dot = v1 + d), B1^T e; `pan` for one on the pan (alphaddot = v3 + w),
  // e3. etadot with the disturbance is etadot + fore d + pan w.
  double fore = 0, pan = 0;
};
// Exact, from the controller's own evaluation at x and the ideal plant's rates (eqs. 1-4)
// under its command. `c` should hold no lifted angle (reset): eta is then on the branch of
// angle(Pf) in (-pi, pi].
EtaRate eta_rate(const Controller& c, const BodyState& x);

struct CertifySample {
  long long index = 0;
  BodyState x;
  bool aligned = false;  // theta drawn near phi_dir (docs/certify.md, "Sampling")
  bool refined = false;  // found by local search from sample `index`, not drawn
  EtaRate r;
};

// The sampled task box: p1, p2 and alpha ranges.
struct CertifyBox {
  double p1_lo = 0, p1_hi = 0, p2_lo = 0, p2_hi = 0, alpha_lo = 0, alpha_hi = 0;
};

struct CertifyCell {
  long long count = 0, positive = 0;
  double max_etadot = -std::numeric_limits<double>::infinity();
};

// The largest disturbance magnitude for which etadot < 0 at every sample of a set.
struct DisturbanceBound {
  long long samples = 0;      // in the set
  bool blocked = false;       // some sample of the set has etadot >= 0 already: the bounds are 0
  long long nonnegative = 0;  // samples of the set with etadot >= 0
  double fore = std::numeric_limits<double>::infinity();  // |d| [m/s^2], fore-aft
  double both = std::numeric_limits<double>::infinity();  // |(d, w)|, fore-aft and pan
  // The sample that sets `fore`; when blocked, the one of largest etadot.
  CertifySample at;
};

// The sampled figures after the first `samples` samples (and their refinement): the doubling
// sequence 1e4, 2e4, 4e4, ... that shows whether they have settled.
struct CertifyCheckpoint {
  long long samples = 0, refined = 0;
  double max_etadot = 0;
  bool band_blocked = false, outside_blocked = false;
  double band_fore = 0, outside_fore = 0;
};

struct CertifyResult {
  double upsilon2 = 0;
  long long samples = 0, draws = 0;  // draws: states drawn in the box (in V or not)
  double max_etadot = -std::numeric_limits<double>::infinity();
  CertifySample argmax;
  long long positive = 0;  // samples with etadot > 0
  double c0 = 0;           // largest eta among samples with etadot >= 0 (0 when none)
  CertifySample c0_at;
  // Smallest eta among samples with etadot >= 0 (infinity when none): etadot < 0 at every
  // sample with eta < c_low.
  double c_low = std::numeric_limits<double>::infinity();
  CertifySample c_low_at;
  double max_eta = 0;
  std::vector<CertifyCell> map;  // rows x cols, row 0 at p2_lo, column 0 at p1_lo
  DisturbanceBound outside;      // samples with eta > c
  // Samples with c < eta < band_top = min(1, max_phi): every state with eta < band_top has
  // phi < band_top, so lies in the sampled region (Proposition 2's set when max_phi = 1).
  DisturbanceBound band;
  double band_top = 1;
  long long refined = 0;           // states found by local search (docs/certify.md)
  long long refined_positive = 0;  // of which etadot > 0
  std::vector<CertifyCheckpoint> checkpoints;
};

class Certify {
 public:
  // Throws SceneError when the spec cannot be honoured (sample count, grid, ranges) or when
  // the box holds almost no state of V.
  Certify(const Scene& scene, const CertifySpec& spec);

  const CertifyBox& box() const { return box_; }
  const CertifySpec& spec() const { return spec_; }
  double upsilon2() const { return controller_.upsilon2(); }
  const Controller& controller() const { return controller_; }

  // Draws the samples in order (a pure function of the scene and the spec), refines the
  // lowest-margin ones at the end of each doubling segment, and hands each sample and each
  // refined state to `each`; returns the summary.
  CertifyResult run(const std::function<void(const CertifySample&)>& each = {}) const;

  // The largest etadot near s by compass search over (p1, p2, alpha, theta_r, u1, alphadot),
  // staying in the box, in V, with phi <= max_phi and eta in (eta_lo, eta_hi); ratio = true
  // maximises etadot / |fore| while etadot < 0 (the sample's disturbance figure), then etadot.
  CertifySample refine(const CertifySample& s, double eta_lo, double eta_hi, bool ratio) const;

  // samples.csv: the header and one row.
  static std::string csv_header();
  static std::string csv_row(const CertifySample& s);
  // map.csv from a result.
  std::string map_csv(const CertifyResult& r) const;

 private:
  Scene scene_;
  CertifySpec spec_;
  CertifyBox box_;
  Controller controller_;
};

}  // namespace panservo
