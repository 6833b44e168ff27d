#include "panservo/app/observe.hpp"

#include <algorithm>
#include <cmath>

#include "panservo/core/plant.hpp"

namespace panservo {

namespace {

// The controller evaluated at every RK4 stage, as a run does.
struct Stages final : CommandSource {
  const Controller& c;
  explicit Stages(const Controller& c) : c(c) {}
  Command command(const Measurement& m) override { return c.evaluate(m).cmd; }
};

// 1: reached eta <= c; 0: not within the duration; -1: left V first.
int reaches(const Certify& cert, const BodyState& start, double d, double w, double c,
            const ObserveSpec& spec) {
  Controller ctl = cert.controller();
  ctl.reset();
  IdealPlant plant(ctl.sensor(), start);
  PlantDisturbance dist;
  dist.fore = d;
  dist.pan = w;
  plant.set_disturbance(dist, 0);
  Stages stages(ctl);
  const long long steps = static_cast<long long>(std::ceil(spec.duration / spec.dt));
  for (long long k = 0; k <= steps; ++k) {
    const ControllerOutput o = ctl.evaluate(plant.measure());
    if (o.status != Status::ok) return -1;  // left V
    if (o.eta <= c) return 1;
    ctl.commit(o);
    plant.advance(spec.dt, o.cmd, &stages);
  }
  return 0;
}

// The largest magnitude m in [0, limit] (to the tolerance) with every start reaching eta <= c
// under m times `dir`, given that 0 passes.
ObservedEdge bisect(const Certify& cert, const std::vector<BodyState>& starts, double dir_d,
                    double dir_w, double c, const ObserveSpec& spec, long long& runs) {
  std::vector<std::size_t> order(starts.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto pass = [&](double m) {
    return all_reach(cert, starts, m * dir_d, m * dir_w, c, spec, order, runs);
  };
  ObservedEdge e;
  e.fail = 0.125;
  while (pass(e.fail)) {
    e.pass = e.fail;
    if (e.fail >= spec.limit) {
      e.capped = true;
      return e;
    }
    e.fail = std::min(spec.limit, 2 * e.fail);
  }
  while (e.fail - e.pass > spec.tolerance * e.fail) {
    const double mid = 0.5 * (e.pass + e.fail);
    (pass(mid) ? e.pass : e.fail) = mid;
  }
  return e;
}

}  // namespace

bool all_reach(const Certify& cert, const std::vector<BodyState>& starts, double d, double w,
               double c, const ObserveSpec& spec, std::vector<std::size_t>& order, long long& runs,
               ObservedFailure* failed) {
  for (std::size_t k = 0; k < order.size(); ++k, ++runs)
    if (const int how = reaches(cert, starts[order[k]], d, w, c, spec); how != 1) {
      if (failed) *failed = {order[k], how < 0};
      std::rotate(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k),
                  order.begin() + static_cast<std::ptrdiff_t>(k) + 1);
      ++runs;
      return false;
    }
  return true;
}

ObservedTolerance observe(const Certify& cert, const std::vector<BodyState>& starts,
                          const ObserveSpec& spec) {
  ObservedTolerance r;
  r.starts = starts.size();
  const double c = cert.spec().eta_level;
  std::vector<std::size_t> order(starts.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  if (!all_reach(cert, starts, 0, 0, c, spec, order, r.runs, &r.undisturbed)) {
    r.undisturbed_fails = true;
    return r;
  }
  r.fore_pos = bisect(cert, starts, 1, 0, c, spec, r.runs);
  r.fore_neg = bisect(cert, starts, -1, 0, c, spec, r.runs);
  r.pan_pos = bisect(cert, starts, 0, 1, c, spec, r.runs);
  r.pan_neg = bisect(cert, starts, 0, -1, c, spec, r.runs);
  return r;
}

}  // namespace panservo
