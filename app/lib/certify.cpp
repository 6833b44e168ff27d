#include "panservo/app/certify.hpp"
#include "panservo/scene/keys.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "panservo/app/sweep.hpp"

namespace panservo {

namespace {

// Consecutive draws outside V (or above max_phi) after which the box counts as empty.
constexpr int kMaxTries = 100000;

// A state in the box, in V, with phi <= max_phi; false after kMaxTries misses.
bool draw_z(std::mt19937_64& rng, const Scene& s, const CertifyBox& b, double max_phi, Vec3& z,
            long long& draws) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int tries = 0; tries < kMaxTries; ++tries) {
    ++draws;
    z[0] = b.p1_lo + (b.p1_hi - b.p1_lo) * u(rng);
    z[1] = b.p2_lo + (b.p2_hi - b.p2_lo) * u(rng);
    z[2] = b.alpha_lo + (b.alpha_hi - b.alpha_lo) * u(rng);
    if (!in_visible_set(s.sensor, z)) continue;
    if (max_phi < 1 && phi_z_value(s.sensor, s.nf, z) > max_phi) continue;
    return true;
  }
  return false;
}

void add_to_bound(DisturbanceBound& b, const CertifySample& s) {
  ++b.samples;
  const EtaRate& r = s.r;
  if (r.etadot >= 0) {
    ++b.nonnegative;
    if (!b.blocked || r.etadot > b.at.r.etadot) b.at = s;
    b.blocked = true;
    b.fore = b.both = 0;
    return;
  }
  if (b.blocked) return;
  // etadot + fore d < 0 for every |d| < -etadot / |fore|, whatever the sign of d.
  if (r.fore != 0) {
    const double d = -r.etadot / std::abs(r.fore);
    if (d < b.fore) {
      b.fore = d;
      b.at = s;
    }
  }
  const double n = std::hypot(r.fore, r.pan);
  if (n > 0) b.both = std::min(b.both, -r.etadot / n);
}

// The spec, or SceneError naming what cannot be honoured.
const CertifySpec& checked(const CertifySpec& spec) {
  if (spec.samples < 1 || spec.samples > kCertifyMaxSamples)
    throw SceneError("--samples " + std::to_string(spec.samples) + ": must be in 1.." +
                     std::to_string(kCertifyMaxSamples));
  if (spec.cols < 1 || spec.cols > 1000 || spec.rows < 1 || spec.rows > 1000)
    throw SceneError("--grid " + std::to_string(spec.cols) + "x" + std::to_string(spec.rows) +
                     ": N and M must be in 1..1000");
  if (!(spec.eta_level >= 0) || !std::isfinite(spec.eta_level))
    throw SceneError("--eta-level " + format_number(spec.eta_level) +
                     ": must be a finite number >= 0");
  if (!(spec.max_phi > 0 && spec.max_phi <= 1))
    throw SceneError("--max-phi " + format_number(spec.max_phi) + ": must be in (0, 1]");
  if (!(spec.max_speed >= 0 && spec.max_speed <= 100))
    throw SceneError("--max-speed " + format_number(spec.max_speed) + ": must be in [0, 100]");
  if (!(spec.max_pan_rate >= 0 && spec.max_pan_rate <= 100))
    throw SceneError("--max-pan-rate " + format_number(spec.max_pan_rate) +
                     ": must be in [0, 100]");
  return spec;
}

}  // namespace

void parse_certify_grid(const std::string& text, int& cols, int& rows) {
  // Each count read whole into 64 bits and range checked before it is narrowed.
  const auto x = text.find('x');
  long long n = 0, m = 0;
  const auto whole = [](const std::string& t, long long& v) {
    const char* end = t.data() + t.size();
    const auto [at, ec] = std::from_chars(t.data(), end, v);
    return !t.empty() && at == end && (ec == std::errc() || ec == std::errc::result_out_of_range)
               ? (ec == std::errc() ? 1 : 2)
               : 0;
  };
  const int a = x == std::string::npos ? 0 : whole(text.substr(0, x), n);
  const int b = x == std::string::npos ? 0 : whole(text.substr(x + 1), m);
  if (a == 0 || b == 0 || text.find_first_of("+-") != std::string::npos)
    throw SceneError("--grid " + text + ": expected NxM, e.g. 60x50");
  if (a == 2 || b == 2 || n < 1 || n > 1000 || m < 1 || m > 1000)
    throw SceneError("--grid " + text + ": N and M must be in 1..1000");
  cols = static_cast<int>(n);
  rows = static_cast<int>(m);
}

EtaRate eta_rate(const Controller& c, const BodyState& x) {
  const Vec3 zdot = x.zdot();
  const ControllerOutput o = c.evaluate_task(x.z(), zdot, x.theta);
  if (o.status != Status::ok) return {};
  EtaRate r{
      .ok = true, .phi = o.phi, .theta_r = o.theta_r, .eta0 = o.eta0, .eta1 = o.eta1, .eta = o.eta};
  const Command& u = o.cmd;
  const double ct = std::cos(x.theta), st = std::sin(x.theta);
  // The ideal plant under the command (eqs. 1-4): thetadot = u2, u1dot = v1, alphaddot = v3,
  // so zddot = B (v1, v3) + u1 u2 b (eq. 12 with eq. 10's command).
  const Vec3 zddot(u.v1 * ct - x.u1 * st * u.u2, u.v1 * st + x.u1 * ct * u.u2, u.v3);
  // eta0 = 1 - cos(theta - phi_dir): eta0dot = sin(theta_r) (thetadot - phidot).
  r.eta0dot = std::sin(o.theta_r) * (u.u2 - o.phidot);
  // eta1 = phi + |e|^2 / 2: eta1dot = grad phi . zdot + e . (zddot - fdot), grad phi = -f.
  r.eta1dot = -o.f.dot(zdot) + o.e.dot(zddot - o.fdot);
  r.etadot = c.upsilon2() * r.eta0dot + r.eta1dot;
  // A disturbance d on u1dot adds d B1 to zddot, w on alphaddot adds (0, 0, w); neither moves
  // theta or fdot, so only e . zddot changes.
  r.fore = o.e[0] * ct + o.e[1] * st;
  r.pan = o.e[2];
  return r;
}

Certify::Certify(const Scene& scene, const CertifySpec& spec)
    : scene_(scene), spec_(checked(spec)), controller_(make_controller(scene)) {
  const Vec3 g = scene_.nf.z_goal;
  if (!(g[1] < 0))
    throw SceneError(keys::kGoalP.str() + ": p2 = " + format_number(g[1]) +
                     " is not in front of the beacon (V needs p2 < 0)");
  box_ = {g[0] - 3, g[0] + 3, g[1] - 3, 0.0, -kPi / 2, kPi / 2};
  // Refuse a box (or a max_phi) that holds no state of V before any work: one try.
  std::mt19937_64 probe(mix(spec_.seed) ^ 0x5DEECE66Dull);
  Vec3 z;
  long long draws = 0;
  if (!draw_z(probe, scene_, box_, spec_.max_phi, z, draws))
    throw SceneError("no state of V with phi <= " + format_number(spec_.max_phi) + " in " +
                     std::to_string(kMaxTries) + " draws of the box");
  controller_.reset();
}

namespace {

// A sample's margin for the refinement's ordering: the disturbance it tolerates, -etadot /
// |fore|, negative (the rate itself, minus one) once etadot >= 0.
double ratio_margin(const EtaRate& r) {
  if (r.etadot >= 0) return -1 - r.etadot;
  return r.fore != 0 ? -r.etadot / std::abs(r.fore) : std::numeric_limits<double>::max();
}

// The k samples of least key, kept as a max-heap.
struct Lowest {
  explicit Lowest(std::size_t k) : k(k) {}
  std::size_t k;
  std::vector<std::pair<double, CertifySample>> heap;
  void offer(double key, const CertifySample& s) {
    if (k == 0) return;
    const auto less = [](const auto& a, const auto& b) { return a.first < b.first; };
    if (heap.size() < k) {
      heap.emplace_back(key, s);
      std::push_heap(heap.begin(), heap.end(), less);
    } else if (key < heap.front().first) {
      std::pop_heap(heap.begin(), heap.end(), less);
      heap.back() = {key, s};
      std::push_heap(heap.begin(), heap.end(), less);
    }
  }
  std::vector<CertifySample> take() {
    std::sort(heap.begin(), heap.end(),
              [](const auto& a, const auto& b) { return a.second.index < b.second.index; });
    std::vector<CertifySample> out;
    for (auto& [key, s] : heap) out.push_back(s);
    heap.clear();
    return out;
  }
};

}  // namespace

CertifySample Certify::refine(const CertifySample& s, double eta_lo, double eta_hi,
                              bool ratio) const {
  const CertifyBox& b = box_;
  // q = (p1, p2, alpha, theta_r, u1, alphadot); theta = phi_dir(z) + theta_r.
  using Q = std::array<double, 6>;
  const auto state = [&](const Q& q, BodyState& x) {
    const Vec3 z(q[0], q[1], q[2]);
    if (!(q[0] >= b.p1_lo && q[0] <= b.p1_hi && q[1] >= b.p2_lo && q[1] <= b.p2_hi &&
          q[2] >= b.alpha_lo && q[2] <= b.alpha_hi && std::abs(q[4]) <= spec_.max_speed &&
          std::abs(q[5]) <= spec_.max_pan_rate))
      return false;
    const ControllerOutput o = controller_.evaluate_task(z, Vec3::Zero(), 0);
    if (o.status != Status::ok || o.phi > spec_.max_phi) return false;
    x = {q[0], q[1], wrap_angle(o.phi_dir + q[3]), q[2], q[4], q[5]};
    return true;
  };
  // Larger is better: etadot / |fore| while negative (ratio), then etadot.
  const auto score = [&](const EtaRate& r) {
    if (!ratio || r.etadot >= 0) return r.etadot;
    return r.fore != 0 ? r.etadot / std::abs(r.fore) : -std::numeric_limits<double>::max();
  };
  CertifySample best = s;
  best.refined = true;
  Q q{s.x.p1, s.x.p2, s.x.alpha, s.r.theta_r, s.x.u1, s.x.alphadot};
  double top = score(s.r);
  Q h{0.02,
      0.02,
      0.02,
      0.5 * std::abs(s.r.theta_r) + 1e-6,
      0.02 * spec_.max_speed + 1e-9,
      0.02 * spec_.max_pan_rate + 1e-9};
  for (int evals = 0; evals < spec_.refine_evals;) {
    bool moved = false;
    for (int d = 0; d < 6 && evals < spec_.refine_evals; ++d)
      for (double sign : {1.0, -1.0}) {
        Q t = q;
        t[d] += sign * h[d];
        ++evals;
        BodyState x;
        if (!state(t, x)) continue;
        const EtaRate r = eta_rate(controller_, x);
        if (!r.ok || !(r.eta > eta_lo && r.eta < eta_hi)) continue;
        const double v = score(r);
        if (v > top) {
          top = v;
          q = t;
          best.x = x;
          best.r = r;
          moved = true;
          break;
        }
      }
    if (!moved) {
      for (double& v : h) v *= 0.5;
      if (h[0] < 1e-9) break;
    }
  }
  return best;
}

CertifyResult Certify::run(const std::function<void(const CertifySample&)>& each) const {
  CertifyResult res;
  res.upsilon2 = controller_.upsilon2();
  res.map.assign(static_cast<std::size_t>(spec_.cols) * static_cast<std::size_t>(spec_.rows), {});
  std::mt19937_64 rng(mix(spec_.seed));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double c = spec_.eta_level;
  res.band_top = std::min(1.0, spec_.max_phi);
  const double inf = std::numeric_limits<double>::infinity();

  // A sample or a refined state into the summary.
  const auto account = [&](const CertifySample& s) {
    const EtaRate& r = s.r;
    if (r.etadot > res.max_etadot) {
      res.max_etadot = r.etadot;
      res.argmax = s;
    }
    if (r.etadot >= 0 && r.eta > res.c0) {
      res.c0 = r.eta;
      res.c0_at = s;
    }
    if (r.etadot >= 0 && r.eta < res.c_low) {
      res.c_low = r.eta;
      res.c_low_at = s;
    }
    if (r.eta > c) {
      add_to_bound(res.outside, s);
      if (r.eta < res.band_top) add_to_bound(res.band, s);
    }
  };

  // Doubling segments: [0, 1e4), [1e4, 2e4), [2e4, 4e4), ... cut at the sample count.
  long long begin = 0;
  for (long long end = std::min<long long>(10000, spec_.samples); begin < spec_.samples;
       begin = end, end = std::min(2 * end, spec_.samples)) {
    const auto k = static_cast<std::size_t>(
        spec_.refine
            ? std::min<long long>(spec_.refine_cap,
                                  static_cast<long long>(std::ceil(
                                      spec_.refine_share * static_cast<double>(end - begin))))
            : 0);
    Lowest band(k), outside(k), rate(k);
    for (long long i = begin; i < end; ++i) {
      CertifySample s;
      s.index = i;
      Vec3 z;
      if (!draw_z(rng, scene_, box_, spec_.max_phi, z, res.draws))
        throw SceneError("no state of V with phi <= " + format_number(spec_.max_phi) + " in " +
                         std::to_string(kMaxTries) + " draws of the box");
      s.x.p1 = z[0];
      s.x.p2 = z[1];
      s.x.alpha = z[2];
      s.x.u1 = spec_.max_speed * (2 * u(rng) - 1);
      s.x.alphadot = spec_.max_pan_rate * (2 * u(rng) - 1);
      // Half the headings uniform, half within 1e-6..1 rad of phi_dir (log-uniform, either
      // side): Upsilon2 eta0 makes etadot very negative unless theta_r is small.
      const double pick = u(rng), uniform = u(rng), mag = u(rng), side = u(rng);
      s.aligned = pick < 0.5;
      if (s.aligned) {
        const double phi_dir = controller_.evaluate_task(z, Vec3::Zero(), 0).phi_dir;
        const double r = std::pow(10.0, -6 * mag);
        s.x.theta = phi_dir + (side < 0.5 ? -r : r);
      } else {
        s.x.theta = -kPi + 2 * kPi * uniform;
      }
      s.r = eta_rate(controller_, s.x);
      if (!s.r.ok) continue;  // not reached: every state drawn is in V
      ++res.samples;
      const EtaRate& r = s.r;
      account(s);
      if (r.etadot > 0) ++res.positive;
      res.max_eta = std::max(res.max_eta, r.eta);
      const int col =
          std::clamp(static_cast<int>((z[0] - box_.p1_lo) / (box_.p1_hi - box_.p1_lo) * spec_.cols),
                     0, spec_.cols - 1);
      const int row =
          std::clamp(static_cast<int>((z[1] - box_.p2_lo) / (box_.p2_hi - box_.p2_lo) * spec_.rows),
                     0, spec_.rows - 1);
      CertifyCell& cell = res.map[static_cast<std::size_t>(row) * spec_.cols + col];
      ++cell.count;
      if (r.etadot > 0) ++cell.positive;
      cell.max_etadot = std::max(cell.max_etadot, r.etadot);
      if (r.eta > c) (r.eta < res.band_top ? band : outside).offer(ratio_margin(r), s);
      rate.offer(-r.etadot, s);
      if (each) each(s);
    }
    // The segment's lowest margins, each climbed to a local maximum of etadot (or of the
    // disturbance ratio) in its own set.
    const auto climb = [&](Lowest& l, double lo, double hi, bool ratio) {
      for (const CertifySample& s : l.take()) {
        const CertifySample t = refine(s, lo, hi, ratio);
        ++res.refined;
        if (t.r.etadot > 0) ++res.refined_positive;
        account(t);
        if (each) each(t);
      }
    };
    climb(band, c, res.band_top, true);
    climb(outside, c, inf, true);
    climb(rate, -inf, inf, false);
    CertifyCheckpoint cp;
    cp.samples = end;
    cp.refined = res.refined;
    cp.max_etadot = res.max_etadot;
    cp.band_blocked = res.band.blocked;
    cp.band_fore = res.band.fore;
    cp.outside_blocked = res.outside.blocked;
    cp.outside_fore = res.outside.fore;
    res.checkpoints.push_back(cp);
  }
  return res;
}

std::string Certify::csv_header() {
  return "sample,p1,p2,theta,alpha,u1,alphadot,aligned,theta_r,phi,eta0,eta1,eta,eta0dot,eta1dot,"
         "etadot,fore,pan,refined";
}

std::string Certify::csv_row(const CertifySample& s) {
  std::string row = std::to_string(s.index);
  const EtaRate& r = s.r;
  for (double v : {s.x.p1, s.x.p2, s.x.theta, s.x.alpha, s.x.u1, s.x.alphadot}) {
    row += ',';
    row += format_number(v);
  }
  row += s.aligned ? ",1" : ",0";
  for (double v :
       {r.theta_r, r.phi, r.eta0, r.eta1, r.eta, r.eta0dot, r.eta1dot, r.etadot, r.fore, r.pan}) {
    row += ',';
    row += format_number(v);
  }
  row += s.refined ? ",1" : ",0";
  return row;
}

std::string Certify::map_csv(const CertifyResult& r) const {
  std::string out = "col,row,p1_lo,p1_hi,p2_lo,p2_hi,samples,positive,max_etadot\n";
  const double w = (box_.p1_hi - box_.p1_lo) / spec_.cols;
  const double h = (box_.p2_hi - box_.p2_lo) / spec_.rows;
  for (int row = 0; row < spec_.rows; ++row)
    for (int col = 0; col < spec_.cols; ++col) {
      const CertifyCell& cell = r.map[static_cast<std::size_t>(row) * spec_.cols + col];
      out += std::to_string(col) + "," + std::to_string(row) + "," +
             format_number(box_.p1_lo + col * w) + "," + format_number(box_.p1_lo + (col + 1) * w) +
             "," + format_number(box_.p2_lo + row * h) + "," +
             format_number(box_.p2_lo + (row + 1) * h) + "," + std::to_string(cell.count) + "," +
             std::to_string(cell.positive) + "," +
             (cell.count > 0 ? format_number(cell.max_etadot) : std::string("nan")) + "\n";
    }
  return out;
}

}  // namespace panservo
