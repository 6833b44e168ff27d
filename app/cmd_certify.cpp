// panservo certify: Proposition 1 checked numerically over sampled states of V; a summary,
// and with --out the samples, the map over the task plane as CSV and PNG (docs/certify.md).
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "files.hpp"
#include "panservo/app/certify.hpp"
#include "panservo/app/observe.hpp"
#include "panservo/app/prove.hpp"
#include "panservo/app/sweep.hpp"
#include "panservo/scene/keys.hpp"
#include "progress.hpp"
#include "scene_options.hpp"

// The map's picture needs the render library; without it certify writes the CSV files only.
#if __has_include("panservo/render/image_compare.hpp")
#include <opencv2/imgproc.hpp>

#include "panservo/render/image_compare.hpp"
#define PANSERVO_CERTIFY_PNG 1
#endif

namespace panservo {

namespace {

struct CertifyOptions {
  SceneOptions scene;
  long long samples = CertifySpec{}.samples;
  std::string seed = "0";  // parsed as a 64-bit unsigned number, range checked
  std::string grid = "60x50", out;
  double eta_level = CertifySpec{}.eta_level, max_phi = 1.0;
  double max_speed = 1.0, max_pan_rate = 1.0;
  bool no_refine = false;
  bool prove = false;
  std::string band;  // LO:HI, default the band of the sampled figure
  double budget = ProveSpec{}.budget;
  bool observe = false;
  int observe_starts = ObserveSpec{}.starts;
  double observe_duration = 0;  // 0: the scene's sim.duration
};

// --seed: every value of 0..2^64-1, nothing else (no sign, no wrap-around).
std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [at, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec == std::errc::result_out_of_range)
    throw SceneError("--seed " + truncated(text) + ": must be a whole number in 0..2^64-1");
  if (ec != std::errc() || at != end)
    throw SceneError("--seed " + truncated(text) + ": expected a whole number >= 0");
  return v;
}

// --band LO:HI with 0 <= LO < HI <= 1.
void parse_band(const std::string& text, double& lo, double& hi) {
  const auto colon = text.find(':');
  char* e1 = nullptr;
  char* e2 = nullptr;
  const std::string a = text.substr(0, colon),
                    b = colon == std::string::npos ? "" : text.substr(colon + 1);
  lo = std::strtod(a.c_str(), &e1);
  hi = std::strtod(b.c_str(), &e2);
  if (colon == std::string::npos || a.empty() || b.empty() || *e1 != 0 || *e2 != 0)
    throw SceneError("--band " + truncated(text) + ": expected LO:HI, e.g. 0.05:0.5");
  if (!(lo >= 0 && hi <= 1 && lo < hi))
    throw SceneError("--band " + truncated(text) + ": needs 0 <= LO < HI <= 1 (LO < HI)");
}

// A byte count for a message: "320 bytes", "12.5 kB", "3.2 MB", "1.4 GB".
std::string bytes_text(double b) {
  char t[64];
  if (b < 1e3)
    std::snprintf(t, sizeof t, "%.0f bytes", b);
  else if (b < 1e6)
    std::snprintf(t, sizeof t, "%.1f kB", b / 1e3);
  else if (b < 1e9)
    std::snprintf(t, sizeof t, "%.1f MB", b / 1e6);
  else
    std::snprintf(t, sizeof t, "%.1f GB", b / 1e9);
  return t;
}

// What the rate cannot see, said before the numbers (issue: gains the sampled rate certifies
// while the loop diverges, or a navigation function too flat to move the robot).
void warn_unseen(const Scene& scene, const Certify& cert) {
  const Controller& c = cert.controller();
  const Gains& k = c.config().gains;
  // The control period: the Box2D back-end's controller.rate_hz, else the ideal plant's sim.dt.
  const std::optional<double> hz = get_param(scene, keys::kControlRate);
  const bool ideal = scene.sim.plant == "ideal";
  const double period = !ideal && hz && *hz > 0 ? 1 / *hz : scene.sim.dt;
  // The closed loop's fastest rate near the goal: k0 (eq. 7), k1 (eq. 9), and the largest
  // curvature of phi_z there (f = -grad phi_z, so zdot = f relaxes at the Hessian's rates).
  const NfEval g = phi_z(c.sensor(), c.nf(), c.nf().z_goal);
  const double curv = g.inside ? g.hess.cwiseAbs().rowwise().sum().maxCoeff() : 0.0;
  const double rate = std::max({k.k0, k.k1, curv});
  if (rate * period > 0.5)
    std::printf(
        "warning: the closed loop is stiffer than its control period can follow: fastest rate "
        "%.4g 1/s (k0 %.4g, k1 %.4g, phi's curvature at the goal %.4g) times the period %.4g s "
        "= %.3g > 0.5; etadot is the continuous-time rate and cannot see this (a sampled or "
        "RK4-integrated loop diverges from about 2.8)\n",
        rate, k.k0, k.k1, curv, period, rate * period);
  // Flatness: the field at the start moves the robot too little to reach the goal in a run.
  const Vec3 z0 = scene.initial.z();
  const NfEval s = phi_z(c.sensor(), c.nf(), z0);
  const double dist = (z0 - c.nf().z_goal).norm();
  if (s.inside && dist > 0 && s.grad.norm() * scene.sim.duration < 0.1 * dist)
    std::printf(
        "warning: the navigation function is so flat that the loop cannot move: |f| = %.3g at "
        "the start, which covers %.3g of the %.3g to the goal in sim.duration = %.4g s; "
        "etadot < 0 says nothing of how fast\n",
        s.grad.norm(), s.grad.norm() * scene.sim.duration, dist, scene.sim.duration);
}

// Bytes per samples.csv row, generously (18 columns of up to 17 characters).
constexpr double kRowBytes = 320;

std::string state_text(const CertifySample& s) {
  char b[256];
  std::snprintf(b, sizeof b,
                "p = (%.4f, %.4f), theta = %.6f (theta_r = %+.2e), alpha = %.4f, u1 = %+.4f, "
                "alphadot = %+.4f; eta = %.4g, phi = %.4f",
                s.x.p1, s.x.p2, s.x.theta, s.r.theta_r, s.x.alpha, s.x.u1, s.x.alphadot, s.r.eta,
                s.r.phi);
  return b;
}

std::string bound_text(const DisturbanceBound& b) {
  char t[640];
  if (b.samples == 0) return "no sample in the set";
  if (b.blocked) {
    std::snprintf(t, sizeof t, "none: etadot >= 0 already at %lld of them, largest %.4g at %s",
                  b.nonnegative, b.at.r.etadot, state_text(b.at).c_str());
    return t;
  }
  std::snprintf(t, sizeof t, "|d| < %.6g m/s^2 fore-aft (|(d, w)| < %.6g with pan), set at %s",
                b.fore, b.both, std::isfinite(b.fore) ? state_text(b.at).c_str() : "-");
  return t;
}

#ifdef PANSERVO_CERTIFY_PNG
// The map: each cell's largest etadot over the samples in it (over theta, alpha, u1,
// alphadot), blue shades by log10(-etadot) where all are negative, red where one is positive,
// grey where none fell; the beacon's features in white, the goal as a green cross.
void write_map_png(const std::string& path, const Certify& cert, const CertifyResult& r,
                   const Scene& scene) {
  const CertifyBox& b = cert.box();
  const int cols = cert.spec().cols, rows = cert.spec().rows;
  const double scale = 600.0 / (b.p1_hi - b.p1_lo);  // pixels per metre
  const int w = 600, h = static_cast<int>(std::lround((b.p2_hi - b.p2_lo) * scale));
  const int legend = 44;
  cv::Mat img(h + legend, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](double p1, double p2) {
    return cv::Point(static_cast<int>(std::lround((p1 - b.p1_lo) * scale)),
                     static_cast<int>(std::lround((b.p2_hi - p2) * scale)));
  };
  // The shade's range: log10(-etadot) over the cells with only negative rates.
  double lo = 1e300, hi = -1e300;
  for (const CertifyCell& c : r.map)
    if (c.count > 0 && c.max_etadot < 0) {
      lo = std::min(lo, std::log10(-c.max_etadot));
      hi = std::max(hi, std::log10(-c.max_etadot));
    }
  const double cw = (b.p1_hi - b.p1_lo) / cols, ch = (b.p2_hi - b.p2_lo) / rows;
  for (int row = 0; row < rows; ++row)
    for (int col = 0; col < cols; ++col) {
      const CertifyCell& c = r.map[static_cast<std::size_t>(row) * cols + col];
      cv::Scalar colour(128, 128, 128);
      if (c.count > 0 && c.max_etadot > 0) {
        colour = cv::Scalar(0, 0, 230);
      } else if (c.count > 0) {
        // Light blue for rates near zero, dark blue for the most negative.
        const double t = hi > lo ? (std::log10(-c.max_etadot) - lo) / (hi - lo) : 0.5;
        colour = cv::Scalar(255 - 90 * t, 230 - 200 * t, 200 - 190 * t);
      }
      const cv::Point a = px(b.p1_lo + col * cw, b.p2_lo + (row + 1) * ch);
      const cv::Point z = px(b.p1_lo + (col + 1) * cw, b.p2_lo + row * ch);
      cv::rectangle(img, a, z - cv::Point(1, 1), colour, cv::FILLED);
      if (c.count > 0 && c.max_etadot > 0)
        cv::rectangle(img, a, z - cv::Point(1, 1), cv::Scalar(0, 0, 0), 1);
    }
  const double hh = scene.sensor.h;
  for (int s = -1; s <= 1; ++s)
    cv::circle(img, px(s * hh, 0), 5, cv::Scalar(0, 0, 0), cv::FILLED, cv::LINE_AA);
  const cv::Point g = px(scene.nf.z_goal[0], scene.nf.z_goal[1]);
  cv::drawMarker(img, g, cv::Scalar(0, 160, 0), cv::MARKER_CROSS, 16, 2, cv::LINE_AA);
  char l1[160], l2[160];
  std::snprintf(l1, sizeof l1, "max etadot per cell: red > 0 (%lld of %lld samples), grey empty",
                r.positive, r.samples);
  std::snprintf(l2, sizeof l2, "blue: log10(-max etadot) %.2f (light) .. %.2f (dark); +: goal",
                lo < 1e300 ? lo : 0.0, hi > -1e300 ? hi : 0.0);
  cv::putText(img, l1, cv::Point(6, h + 18), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::putText(img, l2, cv::Point(6, h + 36), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  render::write_png_bgr(path, img);
}
#endif

// The specs the options give, every option checked before any work.
struct CertifySpecs {
  CertifySpec spec;
  ProveSpec prove;
};

CertifySpecs checked_specs(const CertifyOptions& o) {
  if (o.samples < 1 || o.samples > kCertifyMaxSamples)
    throw SceneError("--samples " + std::to_string(o.samples) + ": must be in 1.." +
                     std::to_string(kCertifyMaxSamples));
  CertifySpecs s;
  CertifySpec& spec = s.spec;
  spec.samples = o.samples;
  spec.seed = parse_seed(o.seed);
  parse_certify_grid(o.grid, spec.cols, spec.rows);
  spec.eta_level = o.eta_level;
  spec.max_phi = o.max_phi;
  spec.max_speed = o.max_speed;
  spec.max_pan_rate = o.max_pan_rate;
  spec.refine = !o.no_refine;
  ProveSpec& pspec = s.prove;
  pspec.band_lo = o.eta_level;
  pspec.band_hi = std::min(1.0, o.max_phi);
  if (!o.band.empty()) parse_band(o.band, pspec.band_lo, pspec.band_hi);
  if (!(o.budget > 0 && o.budget <= 1e6))
    throw SceneError("--budget " + format_number(o.budget) +
                     ": must be a number of seconds in (0, 1e6]");
  pspec.budget = o.budget;
  if (o.observe_starts < 1 || o.observe_starts > 10000)
    throw SceneError("--observe-starts " + std::to_string(o.observe_starts) +
                     ": must be in 1..10000");
  if (!(o.observe_duration >= 0 && o.observe_duration <= 1e5))
    throw SceneError("--observe-duration " + format_number(o.observe_duration) +
                     ": must be in [0, 1e5] seconds (0: sim.duration)");
  return s;
}

// Room for samples.csv under --out, checked before any work.
void check_room(const CertifyOptions& o) {
  namespace fs = std::filesystem;
  if (o.out.empty()) return;
  fs::path existing = fs::absolute(o.out);
  while (!existing.empty() && !fs::exists(existing)) existing = existing.parent_path();
  std::error_code ec;
  const fs::space_info room = fs::space(existing, ec);
  const double need = kRowBytes * static_cast<double>(o.samples);
  if (!ec && need > static_cast<double>(room.available))
    throw SceneError("--samples " + std::to_string(o.samples) + " with --out " + o.out +
                     ": samples.csv needs about " + bytes_text(need) + ", " +
                     bytes_text(static_cast<double>(room.available)) +
                     " free; fewer samples, or no --out");
}

// What the sampling gave: the result, the observed tolerance's starts, where the samples went.
struct SampledRun {
  CertifyResult r;
  std::vector<BodyState> starts;
  std::string csv_path;  // empty without --out
  double seconds = 0;
};

// The sampling, each sample written to samples.csv under --out; the observed tolerance's
// starts are the first samples with c < eta < band_top.
SampledRun sample(const Certify& cert, const CertifyOptions& o, double band_top) {
  namespace fs = std::filesystem;
  const CertifySpec& spec = cert.spec();
  SampledRun run;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> csv(nullptr, &std::fclose);
  if (!o.out.empty()) {
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (ec) throw std::runtime_error(o.out + ": cannot make the folder: " + ec.message());
    run.csv_path = (fs::path(o.out) / "samples.csv").string();
    csv.reset(std::fopen(run.csv_path.c_str(), "w"));
    if (!csv) throw std::runtime_error(run.csv_path + ": cannot write");
  }
  auto put = [&](const std::string& line) {
    if (std::fputs(line.c_str(), csv.get()) < 0 || std::fputc('\n', csv.get()) == EOF)
      throw std::runtime_error(run.csv_path + ": cannot write");
  };
  if (csv) put(Certify::csv_header());
  Progress progress(static_cast<std::uint64_t>(spec.samples), "samples");
  const auto t0 = std::chrono::steady_clock::now();
  run.r = cert.run([&](const CertifySample& s) {
    if (csv) put(Certify::csv_row(s));
    if (s.refined) return;
    if (o.observe && static_cast<int>(run.starts.size()) < o.observe_starts &&
        s.r.eta > spec.eta_level && s.r.eta < band_top)
      run.starts.push_back(s.x);
    if ((s.index & 4095) == 4095 || s.index + 1 == spec.samples)
      progress.update(static_cast<std::uint64_t>(s.index + 1));
  });
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (csv && std::fclose(csv.release()) != 0)
    throw std::runtime_error(run.csv_path + ": cannot close");
  return run;
}

// The sampled figures: where etadot is positive and the disturbance each set tolerates.
void print_sampled(const Scene& scene, const CertifySpec& spec, const CertifyResult& r,
                   double seconds) {
  std::printf(
      "%lld samples in V (%lld draws in the box, %.1f%% in V), %lld states refined by local "
      "search, seed %llu, Upsilon2 %.6g, %s/%s, %.2f s\n",
      r.samples, r.draws, 100.0 * static_cast<double>(r.samples) / static_cast<double>(r.draws),
      r.refined, static_cast<unsigned long long>(spec.seed), r.upsilon2,
      scene.controller.orientation == Orientation::smooth ? "smooth" : "nonsmooth",
      scene.controller.graph_error == GraphError::feedforward ? "feedforward" : "pd", seconds);
  std::printf("largest etadot: %.9e at %s%s\n", r.max_etadot, state_text(r.argmax).c_str(),
              r.argmax.refined ? " (refined)" : "");
  std::printf("etadot > 0: %lld samples (%.4f%%), and %lld of the refined states\n", r.positive,
              100.0 * static_cast<double>(r.positive) / static_cast<double>(r.samples),
              r.refined_positive);
  if (std::isfinite(r.c_low)) {
    std::printf("etadot >= 0 at samples with eta from c_low = %.6g (%s)\n", r.c_low,
                state_text(r.c_low_at).c_str());
    std::printf("  to c0 = %.6g (%s)\n", r.c0, state_text(r.c0_at).c_str());
  } else {
    std::printf("etadot < 0 at every sample (largest eta %.6g)\n", r.max_eta);
  }
  std::printf("disturbance, eta > %.6g (%lld samples): %s\n", spec.eta_level, r.outside.samples,
              bound_text(r.outside).c_str());
  std::printf("disturbance, %.6g < eta < %.6g (%lld samples): %s\n", spec.eta_level, r.band_top,
              r.band.samples, bound_text(r.band).c_str());
  // Whether the figure has settled: it after 1e4, 2e4, 4e4, ... samples.
  std::printf("sampled band figure by sample count (upper estimates; refined states included):");
  for (const CertifyCheckpoint& cp : r.checkpoints) {
    if (cp.band_blocked)
      std::printf(" %lld: none (etadot >= 0);", cp.samples);
    else
      std::printf(" %lld: %.4g;", cp.samples, cp.band_fore);
  }
  std::printf("\n");
  const auto figure = [](const DisturbanceBound& b) {
    if (b.samples == 0) return std::string("no sample in the band");
    if (b.blocked) return std::string("none: a state with etadot >= 0 was found");
    char t[96];
    std::snprintf(t, sizeof t, "%.4g m/s^2 fore-aft", b.fore);
    return std::string(t);
  };
  std::printf("sampled: %s on %.6g < eta < %.6g (an upper estimate)\n", figure(r.band).c_str(),
              spec.eta_level, r.band_top);
}

// --prove: the proved bound on the band, or the boxes left undecided.
void print_proof(const Certify& cert, const ProveSpec& pspec) {
  const ProveResult p = prove(cert, pspec);
  const std::string on = "the band " + format_number(pspec.band_lo) + " < eta < " +
                         format_number(pspec.band_hi) +
                         (p.band_in_box ? "" : " within the sampled box");
  if (p.proved) {
    std::printf(
        "proved: etadot(x, d) < 0 for |d| < %.6g m/s^2 fore-aft (|(d, w)| < %.6g with pan) on "
        "%s (%lld boxes, %.1f s)\n",
        p.fore, p.both, on.c_str(), p.boxes, p.seconds);
    return;
  }
  std::printf(
      "not proved: %lld boxes of %s undecided after %lld boxes in %.1f s (budget %.4g s%s); "
      "smallest box reached: %.3g of the first box's widths\n",
      p.undecided, on.c_str(), p.boxes, p.seconds, pspec.budget, p.timed_out ? ", used up" : "",
      p.smallest_share);
  const std::size_t show = std::min<std::size_t>(5, p.undecided_boxes.size());
  for (std::size_t i = 0; i < show; ++i) {
    const ProveBox& b = p.undecided_boxes[i];
    std::printf(
        "  undecided: p1 [%.6g, %.6g], p2 [%.6g, %.6g], alpha [%.6g, %.6g], theta_r [%.3g, "
        "%.3g], e_par [%.4g, %.4g], e3 [%.4g, %.4g]\n",
        b.lo[0], b.hi[0], b.lo[1], b.hi[1], b.lo[2], b.hi[2], b.lo[3], b.hi[3], b.lo[4], b.hi[4],
        b.lo[5], b.hi[5]);
  }
}

// --observe: the constant disturbance every start of the band rides through.
void print_observed(const Scene& scene, const Certify& cert, const CertifyOptions& o,
                    const std::vector<BodyState>& starts, double band_top) {
  const CertifySpec& spec = cert.spec();
  ObserveSpec ospec;
  ospec.starts = o.observe_starts;
  ospec.duration = o.observe_duration > 0 ? o.observe_duration : scene.sim.duration;
  ospec.dt = scene.sim.dt;
  const ObservedTolerance t = observe(cert, starts, ospec);
  if (starts.empty()) {
    std::printf("observed: no sample with %.6g < eta < %.6g to start from\n", spec.eta_level,
                band_top);
  } else if (t.undisturbed_fails) {
    const BodyState& x = starts[t.undisturbed.start];
    std::printf(
        "observed: 0 m/s^2 fore-aft: with no disturbance, start %zu of %zu (p = (%.4f, %.4f), "
        "theta = %.4f, alpha = %.4f, u1 = %+.4f, alphadot = %+.4f) %s\n",
        t.undisturbed.start, t.starts, x.p1, x.p2, x.theta, x.alpha, x.u1, x.alphadot,
        t.undisturbed.left_v ? "leaves V before reaching eta <= c"
                             : "does not reach eta <= c in time (--observe-duration)");
  } else {
    const auto side = [](const ObservedEdge& e) {
      char t[64];
      std::snprintf(t, sizeof t, "%.4g%s", e.pass, e.capped ? " or more" : "");
      return std::string(t);
    };
    std::printf(
        "observed: %.4g m/s^2 fore-aft (+%s / -%s), %.4g rad/s^2 pan (+%s / -%s): every one of "
        "%zu starts with %.6g < eta < %.6g reaches eta <= %.6g within %.4g s on the ideal plant "
        "under that constant disturbance (bisection to %.0f%%, %lld runs)\n",
        std::min(t.fore_pos.pass, t.fore_neg.pass), side(t.fore_pos).c_str(),
        side(t.fore_neg).c_str(), std::min(t.pan_pos.pass, t.pan_neg.pass), side(t.pan_pos).c_str(),
        side(t.pan_neg).c_str(), t.starts, spec.eta_level, band_top, spec.eta_level, ospec.duration,
        100 * ospec.tolerance, t.runs);
  }
}

int run_certify(const CertifyOptions& o) {
  const CertifySpecs specs = checked_specs(o);
  const Scene scene = o.scene.load();
  check_room(o);
  const Certify cert(scene, specs.spec);  // refuses what it cannot honour before any work
  if (o.prove) check_prove_spec(cert, specs.prove);

  std::printf(
      "certify %s: a sampled search for counter-examples, not a proof: its disturbance figures "
      "are upper estimates (a certificate can only be smaller)%s\n",
      scene.source.c_str(), o.prove ? "; --prove gives a proved bound" : "");
  std::printf(
      "  it sees the ideal plant of eqs. 1-4 only: no actuator or traction limits, no sensor "
      "rate or latency, no discrete control period\n");
  warn_unseen(scene, cert);

  const double band_top = std::min(1.0, specs.spec.max_phi);
  const SampledRun run = sample(cert, o, band_top);
  print_sampled(scene, specs.spec, run.r, run.seconds);
  if (o.prove) print_proof(cert, specs.prove);
  if (o.observe) print_observed(scene, cert, o, run.starts, band_top);

  if (!o.out.empty()) {
    namespace fs = std::filesystem;
    write_text_file((fs::path(o.out) / "map.csv").string(), cert.map_csv(run.r));
#ifdef PANSERVO_CERTIFY_PNG
    write_map_png((fs::path(o.out) / "map.png").string(), cert, run.r, scene);
    std::printf("wrote %s, map.csv, map.png\n", run.csv_path.c_str());
#else
    std::printf("wrote %s, map.csv (no map.png: built without render)\n", run.csv_path.c_str());
#endif
  }
  return kExitOk;
}

const Subcommand certify_command(
    "certify",
    "Proposition 1 numerically: etadot along the ideal closed loop at sampled states of V, where "
    "it is positive, and the largest disturbance it tolerates (docs/certify.md)",
    [](CLI::App& sub) {
      auto o = std::make_shared<CertifyOptions>();
      o->scene.add_to(sub, false);
      sub.add_option("--samples", o->samples,
                     "States to sample in V (1.." + std::to_string(kCertifyMaxSamples) + ")");
      sub.add_option("--seed", o->seed, "Seed of the samples (0..2^64-1)")->type_name("N");
      sub.add_option("--grid", o->grid, "Map cells: N along p1 by M along p2 (each 1..1000)")
          ->type_name("NxM");
      sub.add_option("--eta-level", o->eta_level,
                     "c: the disturbance bound is for etadot < 0 outside {eta <= c}");
      sub.add_option("--max-phi", o->max_phi, "Draw again states with phi above this (0..1]");
      sub.add_option("--max-speed", o->max_speed, "Forward speeds drawn in [-U, U] [m/s]")
          ->type_name("U");
      sub.add_option("--max-pan-rate", o->max_pan_rate, "Pan rates drawn in [-W, W] [rad/s]")
          ->type_name("W");
      sub.add_option("--out", o->out, "Folder for samples.csv, map.csv and map.png");
      sub.add_flag("--no-refine", o->no_refine,
                   "Report the samples alone, without the local search from the lowest margins");
      CLI::Option* prove =
          sub.add_flag("--prove", o->prove,
                       "Bound etadot on the band by interval arithmetic and branch and bound");
      sub.add_option("--band", o->band,
                     "The band c_low < eta < c_high of --prove (default: --eta-level to "
                     "min(1, --max-phi))")
          ->type_name("LO:HI")
          ->needs(prove);
      sub.add_option("--budget", o->budget, "Wall time of --prove [s] (default 60)")
          ->type_name("SECONDS")
          ->needs(prove);
      CLI::Option* observe = sub.add_flag(
          "--observe", o->observe,
          "Bisect the largest constant disturbance every start with eta < 1 tolerates");
      sub.add_option("--observe-starts", o->observe_starts,
                     "Starts of --observe: the first samples in the band (default 20)")
          ->needs(observe);
      sub.add_option("--observe-duration", o->observe_duration,
                     "Time a start of --observe has to reach eta <= c [s] (default sim.duration)")
          ->type_name("SECONDS")
          ->needs(observe);
      return [o] { return run_certify(*o); };
    });

}  // namespace

}  // namespace panservo
