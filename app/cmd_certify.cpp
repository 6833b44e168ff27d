// panservo certify: Proposition 1 checked numerically over sampled states of V; a summary,
// and with --out the samples, the map over the task plane as CSV and PNG (docs/certify.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "files.hpp"
#include "panservo/app/certify.hpp"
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
  long long samples = CertifySpec{}.samples, seed = 0;
  std::string grid = "60x50", out;
  double eta_level = CertifySpec{}.eta_level, max_phi = 1.0;
  double max_speed = 1.0, max_pan_rate = 1.0;
};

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

int run_certify(const CertifyOptions& o) {
  const Scene scene = o.scene.load();
  CertifySpec spec;
  if (o.samples < 1 || o.samples > kCertifyMaxSamples)
    throw SceneError("--samples " + std::to_string(o.samples) + ": must be in 1.." +
                     std::to_string(kCertifyMaxSamples));
  spec.samples = o.samples;
  spec.seed = static_cast<std::uint64_t>(o.seed);
  parse_certify_grid(o.grid, spec.cols, spec.rows);
  spec.eta_level = o.eta_level;
  spec.max_phi = o.max_phi;
  spec.max_speed = o.max_speed;
  spec.max_pan_rate = o.max_pan_rate;

  namespace fs = std::filesystem;
  // Room for samples.csv, checked before any work.
  if (!o.out.empty()) {
    fs::path existing = fs::absolute(o.out);
    while (!existing.empty() && !fs::exists(existing)) existing = existing.parent_path();
    std::error_code ec;
    const fs::space_info room = fs::space(existing, ec);
    const double need = kRowBytes * static_cast<double>(o.samples);
    if (!ec && need > static_cast<double>(room.available))
      throw SceneError("--samples " + std::to_string(o.samples) + " with --out " + o.out +
                       ": samples.csv needs about " + std::to_string(std::llround(need / 1e6)) +
                       " MB, " + std::to_string(room.available / 1000000) +
                       " MB free; fewer samples, or no --out");
  }
  const Certify cert(scene, spec);  // refuses what it cannot honour before any work

  std::unique_ptr<std::FILE, int (*)(std::FILE*)> csv(nullptr, &std::fclose);
  std::string csv_path;
  if (!o.out.empty()) {
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (ec) throw std::runtime_error(o.out + ": cannot make the folder: " + ec.message());
    csv_path = (fs::path(o.out) / "samples.csv").string();
    csv.reset(std::fopen(csv_path.c_str(), "w"));
    if (!csv) throw std::runtime_error(csv_path + ": cannot write");
  }
  auto put = [&](const std::string& line) {
    if (std::fputs(line.c_str(), csv.get()) < 0 || std::fputc('\n', csv.get()) == EOF)
      throw std::runtime_error(csv_path + ": cannot write");
  };
  if (csv) put(Certify::csv_header());
  Progress progress(static_cast<std::uint64_t>(spec.samples), "samples");
  const CertifyResult r = cert.run([&](const CertifySample& s) {
    if (csv) put(Certify::csv_row(s));
    if ((s.index & 4095) == 4095 || s.index + 1 == spec.samples)
      progress.update(static_cast<std::uint64_t>(s.index + 1));
  });
  if (csv && std::fclose(csv.release()) != 0) throw std::runtime_error(csv_path + ": cannot close");

  std::printf(
      "certify %s: %lld samples in V (%lld draws in the box, %.1f%% in V), seed %lld, "
      "Upsilon2 %.6g, %s/%s\n",
      scene.source.c_str(), r.samples, r.draws,
      100.0 * static_cast<double>(r.samples) / static_cast<double>(r.draws), o.seed, r.upsilon2,
      scene.controller.orientation == Orientation::smooth ? "smooth" : "nonsmooth",
      scene.controller.graph_error == GraphError::feedforward ? "feedforward" : "pd");
  std::printf("largest etadot: %.9e at %s\n", r.max_etadot, state_text(r.argmax).c_str());
  std::printf("etadot > 0: %lld samples (%.4f%%)\n", r.positive,
              100.0 * static_cast<double>(r.positive) / static_cast<double>(r.samples));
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

  if (!o.out.empty()) {
    write_text_file((fs::path(o.out) / "map.csv").string(), cert.map_csv(r));
#ifdef PANSERVO_CERTIFY_PNG
    write_map_png((fs::path(o.out) / "map.png").string(), cert, r, scene);
    std::printf("wrote %s, map.csv, map.png\n", csv_path.c_str());
#else
    std::printf("wrote %s, map.csv (no map.png: built without render)\n", csv_path.c_str());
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
      sub.add_option("--seed", o->seed, "Seed of the samples")->check(CLI::NonNegativeNumber);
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
      return [o] { return run_certify(*o); };
    });

}  // namespace

}  // namespace panservo
