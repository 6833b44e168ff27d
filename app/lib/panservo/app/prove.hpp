// certify --prove (docs/certify.md, "Proof"): an upper bound of etadot over boxes of the state
// space by interval arithmetic, and branch and bound over the band c_low < eta < c_high, for a
// proof that etadot(x, d) < 0 there for every disturbance |d| < D.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "panservo/app/certify.hpp"

namespace panservo {

// The prover's coordinates q = (p1, p2, alpha, theta_r, e_par, e3): the state is
// theta = phi_dir(z) + theta_r, u1 = e_par + B1^T f, alphadot = e3 + f3, so that
// e = e_par B1 - (b^T f) b + e3 E3 (docs/certify.md, "Proof").
using ProveQ = std::array<double, 6>;

struct ProveBox {
  ProveQ lo{}, hi{};
  bool contains(const ProveQ& q) const;
};

struct ProveSpec {
  double band_lo = 0.05, band_hi = 0.5;  // c_low < eta < c_high, 0 <= c_low < c_high <= 1
  double budget = 60;                    // seconds of wall time
  // Boxes narrower than this share of the first box in every coordinate are not split: they
  // stay undecided.
  double min_share = 1e-9;
  std::size_t keep_undecided = 100000;  // undecided boxes kept in the result
  unsigned threads = 0;                 // workers (0: one per hardware thread)
};

// What interval arithmetic says of one box.
struct BoxEnclosure {
  enum class Kind {
    outside,    // no state of the box is in the band (outside V, or eta outside the band)
    negative,   // etadot < 0 at every state of the box
    undecided,  // neither shown
  } kind = Kind::undecided;
  double eta_lo = 0, eta_hi = 0, etadot_lo = 0, etadot_hi = 0;
  double fore_hi = 0, both_hi = 0;  // upper bounds of |e_par| and |(e_par, e3)|
  // For a negative box: a lower bound of -etadot / |e_par| (and / |(e_par, e3)|) over it.
  double ratio_fore = 0, ratio_both = 0;
  // How much each of (p1, p2, alpha, theta_r) spreads the bound over the box (the centred
  // form's |d_i| r_i), or -1 where the form does not hold.
  std::array<double, 4> weight{-1.0, -1.0, -1.0, -1.0};
};

struct ProveResult {
  bool proved = false;        // every box of the band decided negative within the budget
  double fore = 0, both = 0;  // D: |d| fore-aft, |(d, w)| with pan, when proved
  ProveBox domain;            // the first box
  bool band_in_box = false;   // the domain holds the whole band (else: the band within the box)
  long long boxes = 0, negative = 0, outside = 0;
  long long undecided = 0;                // boxes left undecided (at the least size, or unvisited)
  std::vector<ProveBox> undecided_boxes;  // the first keep_undecided of them
  bool timed_out = false;
  double seconds = 0;
  // The smallest box reached: its largest width as a share of the domain's, and the box.
  double smallest_share = 1;
  ProveBox smallest;
};

// Throws SceneError when the band or the budget cannot be honoured, or the scene's controller
// is not Proposition 1's (smooth orientation, feedforward graph error).
void check_prove_spec(const Certify& cert, const ProveSpec& spec);

BoxEnclosure enclose(const Certify& cert, const ProveSpec& spec, const ProveBox& box);
ProveResult prove(const Certify& cert, const ProveSpec& spec);

// The state at q (theta from the controller's phi_dir on the branch in (-pi, pi]); false
// outside V. And q of a state in V.
bool state_of(const Controller& c, const ProveQ& q, BodyState& x);
ProveQ q_of(const Controller& c, const BodyState& x);

}  // namespace panservo
