// panservo check: a scene's run against a baseline of rendered frames (exact first, then a
// tolerance) or of a trace (per column), with a report of what differs (docs/regression.md).
// Exit 0: all match; 1: something differs; 2: bad usage or input; 3: the check could not run.
#include <fcntl.h>
#include <stdio.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "check_baseline.hpp"
#include "command.hpp"
#include "files.hpp"
#include "panservo/render/frame_writer.hpp"
#include "panservo/scene/trace.hpp"
#include "progress.hpp"
#include "run_frames.hpp"
#include "scene_options.hpp"

#ifndef PANSERVO_VERSION
#define PANSERVO_VERSION "unknown"
#endif

namespace panservo {

namespace {

namespace fs = std::filesystem;

constexpr int kExitDiffers = 1, kExitCannotCheck = 3;

struct CheckOptions {
  SceneOptions scene;
  std::string baseline, baseline_trace, report;
  bool update = false, allow_scene_change = false;
  // Only with --update: what the new baseline holds.
  std::optional<double> fps, duration;
  std::optional<std::string> size, view;
  ToleranceSpec tolerance;
  int edge_mask = -1;                         // --edge-mask 1, --no-edge-mask 0
  std::vector<std::string> trace_tolerances;  // COL=ABS[:REL]
};

// A refusal: exit 2 with the message.
struct Usage : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

std::string fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

// The folder beside `p` named after it: base/default -> base/default-report.
std::string beside(const std::string& p, const std::string& suffix) {
  fs::path q = fs::path(p).lexically_normal();
  if (q.filename().empty()) q = q.parent_path();
  return (q.parent_path() / (q.stem().string() + suffix)).string();
}

// Where an update makes the new baseline: beside the old one, on its file system.
std::string updating_path(const std::string& p) {
  fs::path q = fs::path(p).lexically_normal();
  if (q.filename().empty()) q = q.parent_path();
  return (q.parent_path() / (q.filename().string() + ".updating")).string();
}

// Removes a new baseline that was not made whole (a failed write, an exception).
struct RemovedUnlessKept {
  std::string path;
  bool kept = false;
  ~RemovedUnlessKept() {
    std::error_code ec;
    if (!kept) fs::remove_all(path, ec);
  }
};

// Puts the folder `fresh`, made whole, in the place of the folder `target` in one step (the
// two are exchanged); the files of the old one that are not a baseline's move across, the rest
// goes.
void swap_in(const std::string& fresh, const std::string& target) {
  std::error_code ec;
  if (!fs::is_directory(target, ec)) {
    fs::remove(target, ec);  // an empty leftover
    fs::rename(fresh, target);
    return;
  }
  if (renameat2(AT_FDCWD, fresh.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) != 0) {
    // A file system without the exchange: the old one aside, the new one in.
    const std::string aside = fresh + ".old";
    fs::remove_all(aside, ec);
    fs::rename(target, aside);
    fs::rename(fresh, target);
    fs::rename(aside, fresh);
  }
  static const std::regex frame(R"(frame_\d+(_\d+)?\.png)");
  for (const auto& e : fs::directory_iterator(fresh)) {
    const std::string name = e.path().filename().string();
    if (!std::regex_match(name, frame) && name != kManifestName)
      fs::rename(e.path(), fs::path(target) / name);
  }
  fs::remove_all(fresh);
}

// Removes what an earlier check wrote into the report folder (only its own files).
void clear_report(const std::string& dir) {
  static const std::regex ours(R"(frame_\d+(_\d+)?_(actual|diff|baseline)\.png|index\.html)");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (std::regex_match(e.path().filename().string(), ours)) fs::remove(e.path(), ec);
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (const char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

// ---- frames ---------------------------------------------------------------------------------

struct FrameResult {
  const BaselineFrame* frame;
  render::ImageComparison cmp;
  std::string matched;  // the file that matched (the frame's or an alternate), empty: none
  std::string actual, diff, base;  // report images (file names in the report folder)
};

// The frame's alternates beside it: frame_00030_1.png, frame_00030_2.png, ...
std::vector<std::string> alternates(const std::string& dir, const std::string& file) {
  std::vector<std::string> out;
  const std::string stem = fs::path(file).stem().string();
  for (int i = 1;; ++i) {
    const std::string alt = stem + "_" + std::to_string(i) + ".png";
    if (!fs::exists(fs::path(dir) / alt)) break;
    out.push_back(alt);
  }
  return out;
}

// The frames that differ, the largest share of differing pixels first (then the largest
// difference, then in time).
std::vector<const FrameResult*> worst_first(const std::vector<FrameResult>& bad) {
  std::vector<const FrameResult*> out;
  for (const FrameResult& r : bad) out.push_back(&r);
  std::stable_sort(out.begin(), out.end(), [](const FrameResult* a, const FrameResult* b) {
    if (a->cmp.share != b->cmp.share) return a->cmp.share > b->cmp.share;
    return a->cmp.max_diff > b->cmp.max_diff;
  });
  return out;
}

void write_html(const std::string& path, const BaselineManifest& m,
                const std::vector<FrameResult>& bad, std::size_t total,
                const render::ImageTolerance& tol, const std::string& renderer) {
  std::string h =
      "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>panservo check</title>\n"
      // The table fits the window's width: a fixed layout, the figures' column as wide as its
      // text, the four images sharing the rest (never wider than they are); below 700 px each
      // frame's cells stack.
      "<style>body{font-family:sans-serif;margin:1.5em}"
      "table{border-collapse:collapse;width:100%;table-layout:fixed}"
      "col.fig{width:13em}td,th{padding:6px;vertical-align:top;border-bottom:1px solid #ccc;"
      "text-align:left}img{max-width:100%;height:auto;display:block}"
      ".swap .actual{display:none}.swap:hover .actual{display:block}"
      ".swap:hover .base{display:none}.fig{font-family:monospace;white-space:pre}"
      "@media (max-width:700px){table,tbody,tr,td,th{display:block;width:auto}"
      "tr:first-child{display:none}}</style>\n"
      "</head><body>\n<h1>panservo check: " +
      std::to_string(bad.size()) + " of " + std::to_string(total) + " frames differ</h1>\n<p>" +
      html_escape(m.scene) + ", " + std::to_string(m.width) + "x" + std::to_string(m.height) +
      ", view " + html_escape(m.view) + ". Baseline made by panservo " + html_escape(m.panservo) +
      " on " + html_escape(m.renderer) + "; checked on " + html_escape(renderer) +
      ".</p>\n<p>Tolerance: a pixel differs when a channel differs by more than " +
      std::to_string(tol.threshold) + " levels; a frame when more than " +
      fixed(tol.max_share * 100, 4) + " % of its pixels do" +
      (tol.border > 0 ? "; border of " + std::to_string(tol.border) + " px ignored" : "") +
      (tol.edge_mask ? "; edges ignored" : "") +
      ". Hover over the last column to swap baseline and actual. In the diff, red: over the "
      "threshold, dark red: under it, blue: ignored. The frames that differ most come "
      "first.</p>\n<table>\n<colgroup><col class=\"fig\"><col><col><col><col></colgroup>\n"
      "<tr><th>frame</th><th>"
      "baseline</th><th>actual</th><th>diff</th><th>swap</th></tr>\n";
  for (const FrameResult* rp : worst_first(bad)) {
    const FrameResult& r = *rp;
    const auto& c = r.cmp;
    h += "<tr><td class=\"fig\">" + html_escape(r.frame->file) + "\nt = " + fixed(r.frame->t, 3) +
         " s\n" + std::to_string(c.over) + " px over\n= " + fixed(c.share * 100, 4) +
         " %\nlargest " + std::to_string(c.max_diff) + " levels</td><td><img src=\"" + r.base +
         "\"></td><td><img src=\"" + r.actual + "\"></td><td><img src=\"" + r.diff +
         "\"></td><td class=\"swap\"><img class=\"base\" src=\"" + r.base +
         "\"><img class=\"actual\" src=\"" + r.actual + "\"></td></tr>\n";
  }
  h += "</table>\n</body></html>\n";
  write_text_file(path, h);
}

render::ImageTolerance tolerance_of(const CheckOptions& o, const ToleranceSpec& manifest) {
  ToleranceSpec cli = o.tolerance;
  if (o.edge_mask >= 0) cli.edge_mask = o.edge_mask == 1;
  return manifest.merged(cli).over(render::ImageTolerance{});
}

int update_frames(const CheckOptions& o, const Scene& scene) {
  const double fps = o.fps.value_or(2);
  const double duration = o.duration.value_or(scene.sim.duration);
  if (!(fps > 0 && fps <= 1000))
    throw Usage("--fps " + std::to_string(fps) + ": must be in (0, 1000]");
  if (!(duration >= 0 && duration <= 86400))
    throw Usage("--duration " + std::to_string(duration) + ": must be in [0, 86400] s");
  const double n_frames = std::floor(duration * fps + 1e-9) + 1;
  if (n_frames > 100000)
    throw Usage("--fps x --duration gives " + fixed(n_frames, 0) +
                " frames, more than a baseline holds (100000)");
  BaselineManifest m;
  m.panservo = PANSERVO_VERSION;
  m.scene = o.scene.path.empty() ? "<default scene>" : o.scene.path;
  m.scene_hash = scene_hash(scene);
  m.view = o.view.value_or("all");
  if (!parse_frame_size(o.size.value_or("1280x720"), m.width, m.height))
    throw Usage("bad --size '" + *o.size + "': give WIDTHxHEIGHT, each side from 64 to 8192");
  m.fps = fps;
  // The tolerance written before survives a rewrite unless given again.
  try {
    m.tolerance = read_manifest(o.baseline).tolerance;
  } catch (const std::invalid_argument&) {
  }
  ToleranceSpec cli = o.tolerance;
  if (o.edge_mask >= 0) cli.edge_mask = o.edge_mask == 1;
  m.tolerance = m.tolerance.merged(cli);
  if (const std::string why = m.tolerance.check(); !why.empty()) throw Usage("--" + why);

  // The new baseline is made beside the old one and swapped in only when whole: a full disk
  // or Ctrl-C leaves the old one as it was.
  const std::string fresh = updating_path(o.baseline);
  std::error_code ec;
  fs::remove_all(fresh, ec);
  RemovedUnlessKept partial{fresh};
  render::ensure_writable_dir(fresh);
  const int last = static_cast<int>(n_frames) - 1;
  // The plots' time axis ends at the last frame, as when it is checked.
  RunFrames frames(scene, {m.width, m.height, m.view, std::max(last / fps, 1.0)});
  m.renderer = frames.context().renderer();

  // Committed to users' repositories, so compressed harder than panservo render's frames.
  render::FrameWriter::Options wo;
  wo.dir = fresh;
  wo.width = m.width;
  wo.height = m.height;
  wo.compression_level = 6;
  render::FrameWriter writer(wo);
  Progress progress(static_cast<std::uint64_t>(last + 1), "frames");
  std::vector<std::uint8_t> rgba;
  for (int k = 0; k <= last; ++k) {
    const double t = k / fps;
    frames.draw(t, rgba);
    BaselineFrame f;
    f.file = fs::path(writer.png_path(k)).filename().string();
    f.t = t;
    f.hash = render::pixel_hash(render::rgba_to_bgr(rgba, m.width, m.height));
    m.frames.push_back(f);
    writer.submit(k, std::move(rgba));
    rgba = {};
    progress.update(static_cast<std::uint64_t>(k + 1));
  }
  writer.finish();
  for (BaselineFrame& f : m.frames)
    f.file_hash = render::file_hash((fs::path(fresh) / f.file).string());
  write_text_file((fs::path(fresh) / kManifestName).string(), manifest_toml(m));
  swap_in(fresh, o.baseline);
  partial.kept = true;
  std::printf(
      "check: wrote the baseline %s: %d frames (%dx%d, view %s, t = 0 .. %s s at %g fps) "
      "and %s\n",
      o.baseline.c_str(), last + 1, m.width, m.height, m.view.c_str(), fixed(last / fps, 3).c_str(),
      fps, kManifestName);
  return kExitOk;
}

// The baseline's manifest, checked against the options and the scene before any work: no
// option of --update, the same scene (or --allow-scene-change), a valid tolerance (set in
// `tol`), every frame there and of the manifest's size. Throws Usage naming what is wrong.
BaselineManifest checked_manifest(const CheckOptions& o, const Scene& scene,
                                  render::ImageTolerance* tol_out) {
  if (o.fps || o.duration || o.size || o.view)
    throw Usage(
        "--fps, --duration, --size and --view make a baseline (with --update); a check "
        "takes them from " +
        (fs::path(o.baseline) / kManifestName).string());
  BaselineManifest m;
  try {
    m = read_manifest(o.baseline);
  } catch (const std::invalid_argument& e) {
    throw Usage(e.what());
  }
  const std::uint64_t hash = scene_hash(scene);
  if (hash != m.scene_hash) {
    const std::string what = "the scene (" + hex64(hash) + ") is not the one the baseline " +
                             o.baseline + " was made from (" + m.scene + ", " +
                             hex64(m.scene_hash) + ")";
    if (!o.allow_scene_change)
      throw Usage(what + "; --allow-scene-change compares anyway, --update remakes the baseline");
    std::fprintf(stderr, "check: warning: %s; comparing anyway (--allow-scene-change)\n",
                 what.c_str());
  }
  const render::ImageTolerance tol = tolerance_of(o, m.tolerance);
  *tol_out = tol;
  if (const std::string why = ToleranceSpec{tol.threshold, tol.border, tol.max_share, {}}.check();
      !why.empty())
    throw Usage("--" + why);
  // Every frame there and of the manifest's size before any work.
  for (const BaselineFrame& f : m.frames) {
    const std::string p = (fs::path(o.baseline) / f.file).string();
    int w = 0, h = 0;
    if (!render::png_size(p, w, h))
      throw Usage(p + ": missing or not a PNG (listed in " + kManifestName + ")");
    if (w != m.width || h != m.height)
      throw Usage(p + ": " + std::to_string(w) + "x" + std::to_string(h) +
                  " but the baseline's frames are " + std::to_string(m.width) + "x" +
                  std::to_string(m.height));
  }

  return m;
}

int check_frames(const CheckOptions& o, const Scene& scene) {
  render::ImageTolerance tol;
  const BaselineManifest m = checked_manifest(o, scene, &tol);
  const std::string report = o.report.empty() ? beside(o.baseline, "-report") : o.report;
  RunFrames frames(scene, {m.width, m.height, m.view, std::max(m.frames.back().t, 1.0)});
  const std::string renderer = frames.context().renderer();
  if (renderer != m.renderer)
    std::fprintf(stderr, "check: note: the baseline was made on '%s', this is '%s'\n",
                 m.renderer.c_str(), renderer.c_str());

  // Frames are compared on other threads while the next is drawn.
  clear_report(report);
  const auto compare = [&](const BaselineFrame& f, const cv::Mat& actual) {
    FrameResult r{&f, {}, {}, {}, {}, {}};
    // Exact first: the frame hashes to the manifest's hash and its file is the one written then.
    if (render::pixel_hash(actual) == f.hash &&
        render::file_hash((fs::path(o.baseline) / f.file).string()) == f.file_hash) {
      r.cmp.exact = r.cmp.passed = true;
      r.matched = f.file;
      return r;
    }
    std::vector<std::string> files{f.file};
    for (std::size_t k = 0; k < files.size(); ++k) {
      const std::string p = (fs::path(o.baseline) / files[k]).string();
      const cv::Mat expected = render::read_png_bgr(p);
      if (expected.size() != actual.size())
        throw Usage(p + ": " + std::to_string(expected.cols) + "x" + std::to_string(expected.rows) +
                    " but the frames are " + std::to_string(actual.cols) + "x" +
                    std::to_string(actual.rows));
      const render::ImageComparison c = render::compare_images(expected, actual, tol);
      if (k == 0) r.cmp = c;
      if (c.passed) {
        r.cmp.exact = c.exact;
        r.cmp.passed = true;
        r.matched = files[k];
        return r;
      }
      if (k == 0)
        for (const std::string& alt : alternates(o.baseline, f.file)) files.push_back(alt);
    }
    std::error_code ec;
    fs::create_directories(report, ec);
    const std::string stem = fs::path(f.file).stem().string();
    r.actual = stem + "_actual.png";
    r.diff = stem + "_diff.png";
    r.base = stem + "_baseline.png";
    const cv::Mat expected = render::read_png_bgr((fs::path(o.baseline) / f.file).string());
    render::write_png_bgr((fs::path(report) / r.actual).string(), actual);
    render::write_png_bgr((fs::path(report) / r.diff).string(),
                          render::diff_image(expected, r.cmp, tol.threshold));
    fs::copy_file(fs::path(o.baseline) / f.file, fs::path(report) / r.base,
                  fs::copy_options::overwrite_existing);
    return r;
  };

  Progress progress(m.frames.size(), "frames");
  std::vector<FrameResult> bad;
  int exact = 0, within = 0;
  std::deque<std::future<FrameResult>> pending;
  const auto collect = [&] {
    FrameResult r = pending.front().get();
    pending.pop_front();
    if (r.matched.empty())
      bad.push_back(std::move(r));
    else
      (r.cmp.exact ? exact : within) += 1;
    progress.update(static_cast<std::uint64_t>(exact + within) + bad.size());
  };
  const std::size_t in_flight = std::max(2u, std::thread::hardware_concurrency());
  std::vector<std::uint8_t> rgba;
  for (const BaselineFrame& f : m.frames) {
    frames.draw(f.t, rgba);
    pending.push_back(std::async(std::launch::async, compare, std::cref(f),
                                 render::rgba_to_bgr(rgba, m.width, m.height)));
    while (pending.size() >= in_flight) collect();
  }
  while (!pending.empty()) collect();

  const std::size_t n = m.frames.size();
  if (bad.empty()) {
    clear_report(report);
    std::printf("check: %zu frames match the baseline %s (%d exact, %d within the tolerance)\n", n,
                o.baseline.c_str(), exact, within);
    return kExitOk;
  }
  const std::string index = (fs::path(report) / "index.html").string();
  write_html(index, m, bad, n, tol, renderer);
  const FrameResult& first = bad.front();
  std::printf(
      "check: %zu of %zu frames differ from the baseline %s; the first: %s (t = %s s), "
      "%s %% of its pixels over %d levels (allowed %s %%), largest difference %d\n",
      bad.size(), n, o.baseline.c_str(), first.frame->file.c_str(),
      fixed(first.frame->t, 3).c_str(), fixed(first.cmp.share * 100, 4).c_str(), tol.threshold,
      fixed(tol.max_share * 100, 4).c_str(), first.cmp.max_diff);
  for (const FrameResult& r : bad)
    std::printf("  %s  t = %8s s  %7lld px over = %8s %%  largest %3d\n", r.frame->file.c_str(),
                fixed(r.frame->t, 3).c_str(), static_cast<long long>(r.cmp.over),
                fixed(r.cmp.share * 100, 4).c_str(), r.cmp.max_diff);
  std::printf("check: report %s\n", index.c_str());
  return kExitDiffers;
}

// ---- traces ---------------------------------------------------------------------------------

struct ColumnTolerance {
  double abs = 1e-6, rel = 1e-6;  // a value differs when |a - b| > abs + rel |b|
};

std::map<std::string, ColumnTolerance> trace_tolerances(const CheckOptions& o,
                                                        const TraceFile& base) {
  std::map<std::string, ColumnTolerance> out;
  static const std::regex re(R"(^([A-Za-z0-9_.*]+)=([^:]+)(?::(.+))?$)");
  for (const std::string& spec : o.trace_tolerances) {
    std::smatch mt;
    if (!std::regex_match(spec, mt, re))
      throw Usage("--tolerance '" + spec +
                  "': give COLUMN=ABS or COLUMN=ABS:REL (COLUMN * for all)");
    const std::string col = mt[1];
    if (col != "*" && base.column(col, false) < 0)
      throw Usage("--tolerance '" + spec + "': the baseline trace " + base.path +
                  " has no column '" + col + "'");
    ColumnTolerance t;
    try {
      const auto number = [](const std::string& s) {
        std::size_t used = 0;
        const double v = std::stod(s, &used);
        if (used != s.size()) throw std::invalid_argument(s);
        return v;
      };
      t.abs = number(mt[2]);
      if (mt[3].matched) t.rel = number(mt[3]);
    } catch (const std::exception&) {
      throw Usage("--tolerance '" + spec + "': ABS and REL must be numbers");
    }
    if (!(t.abs >= 0 && std::isfinite(t.abs) && t.rel >= 0 && std::isfinite(t.rel)))
      throw Usage("--tolerance '" + spec + "': ABS and REL must be finite and >= 0");
    out[col] = t;
  }
  return out;
}

int check_trace(const CheckOptions& o, const Scene& scene) {
  if (o.update) {
    // Written beside the old baseline and renamed over it only when whole.
    const std::string fresh = updating_path(o.baseline_trace);
    RemovedUnlessKept partial{fresh};
    Session session(scene);
    {
      CsvTraceWriter csv(fresh, session.backend());
      session.runner().add_sink(&csv);
      session.run_to_end();
      csv.flush();
    }
    fs::rename(fresh, o.baseline_trace);
    partial.kept = true;
    std::printf("check: wrote the baseline trace %s (%.3f s)\n", o.baseline_trace.c_str(),
                session.runner().time());
    return kExitOk;
  }
  TraceFile base;
  try {
    base = read_trace_csv(o.baseline_trace);
  } catch (const std::exception& e) {
    throw Usage(e.what());
  }
  if (base.rows.empty()) throw Usage(o.baseline_trace + ": no rows");
  const auto tols = trace_tolerances(o, base);
  const std::string report = o.report.empty() ? beside(o.baseline_trace, "-report") : o.report;
  fs::create_directories(report);
  const std::string actual_path = (fs::path(report) / "actual.csv").string();
  {
    Session session(scene);
    CsvTraceWriter csv(actual_path, session.backend());
    session.runner().add_sink(&csv);
    session.run_to_end();
    csv.flush();
  }
  const TraceFile run = read_trace_csv(actual_path);
  const int t_col = base.column("t");

  struct ColumnDiff {
    std::string name;
    std::size_t first_row = 0;
    double base = 0, actual = 0, largest = 0;
    std::size_t rows = 0;
  };
  std::vector<ColumnDiff> diffs;
  std::vector<std::string> missing, extra;
  for (const std::string& h : run.header)
    if (base.column(h, false) < 0) extra.push_back(h);
  const std::size_t n_rows = std::min(base.rows.size(), run.rows.size());
  for (std::size_t c = 0; c < base.header.size(); ++c) {
    const std::string& name = base.header[c];
    const int rc = run.column(name, false);
    if (rc < 0) {
      missing.push_back(name);
      continue;
    }
    ColumnTolerance tol;
    if (auto it = tols.find("*"); it != tols.end()) tol = it->second;
    if (auto it = tols.find(name); it != tols.end()) tol = it->second;
    ColumnDiff d{name, 0, 0, 0, 0, 0};
    for (std::size_t i = 0; i < n_rows; ++i) {
      const double b = base.rows[i][c], a = run.rows[i][static_cast<std::size_t>(rc)];
      // A non-finite value matches only the same one (inf - inf is no difference to bound).
      const bool same = (std::isnan(a) && std::isnan(b)) || a == b ||
                        (std::isfinite(a) && std::isfinite(b) &&
                         std::fabs(a - b) <= tol.abs + tol.rel * std::fabs(b));
      if (same) continue;
      if (d.rows++ == 0) {
        d.first_row = i;
        d.base = b;
        d.actual = a;
      }
      const double gap = std::isnan(a - b) ? INFINITY : std::fabs(a - b);
      d.largest = std::max(d.largest, gap);
    }
    if (d.rows > 0) diffs.push_back(d);
  }
  for (const std::string& e : extra)
    std::printf("check: note: column '%s' is new (not in the baseline), not compared\n", e.c_str());
  const bool rows_differ = base.rows.size() != run.rows.size();
  if (diffs.empty() && missing.empty() && !rows_differ) {
    fs::remove(actual_path);
    std::error_code ec;
    fs::remove(report, ec);  // only when empty
    std::printf("check: the trace matches %s (%zu rows, %zu columns)\n", o.baseline_trace.c_str(),
                base.rows.size(), base.header.size());
    return kExitOk;
  }
  std::printf("check: the trace differs from %s (this run: %s)\n", o.baseline_trace.c_str(),
              actual_path.c_str());
  if (!diffs.empty()) {
    const ColumnDiff* first = &diffs.front();
    for (const ColumnDiff& d : diffs)
      if (d.first_row < first->first_row) first = &d;
    std::printf(
        "check: first difference at t = %.6g s (line %d), column %s: baseline %.10g, "
        "this run %.10g\n",
        base.rows[first->first_row][static_cast<std::size_t>(t_col)], base.lines[first->first_row],
        first->name.c_str(), first->base, first->actual);
    for (const ColumnDiff& d : diffs)
      std::printf("  %-16s first at t = %-10.6g %zu rows differ, largest |difference| %.3g\n",
                  d.name.c_str(), base.rows[d.first_row][static_cast<std::size_t>(t_col)], d.rows,
                  d.largest);
  }
  for (const std::string& mcol : missing)
    std::printf("check: column '%s' of the baseline is missing from this run\n", mcol.c_str());
  if (rows_differ)
    std::printf("check: the baseline has %zu rows, this run %zu (differs from t = %.6g s)\n",
                base.rows.size(), run.rows.size(),
                n_rows > 0 ? base.rows[n_rows - 1][static_cast<std::size_t>(t_col)] : 0.0);
  return kExitDiffers;
}

int run_check(const CheckOptions& o) {
  try {
    if (o.baseline.empty() == o.baseline_trace.empty())
      throw Usage("give one of --baseline DIR (frames) or --baseline-trace FILE (a trace)");
    if (!o.baseline_trace.empty() &&
        (o.fps || o.duration || o.size || o.view || o.tolerance.threshold ||
         o.tolerance.max_share || o.tolerance.border || o.edge_mask >= 0))
      throw Usage(
          "--fps, --duration, --size, --view and the image tolerances are for frames "
          "(--baseline); a trace check runs the scene's sim.duration");
    if (!o.baseline.empty() && !o.trace_tolerances.empty())
      throw Usage("--tolerance COLUMN=ABS:REL is for traces (--baseline-trace)");
    const Scene scene = o.scene.load();
    if (!o.baseline_trace.empty()) return check_trace(o, scene);
    return o.update ? update_frames(o, scene) : check_frames(o, scene);
  } catch (const Usage& e) {
    std::fprintf(stderr, "panservo check: %s\n", e.what());
    return kExitUsage;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "panservo check: %s\n", e.what());
    return kExitUsage;
  } catch (const render::HeadlessError& e) {
    std::fprintf(stderr, "panservo check: %s\n", e.what());
    return kExitCannotCheck;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "panservo check: cannot check: %s\n", e.what());
    return kExitCannotCheck;
  }
}

const Subcommand check_command(
    "check",
    "Check a scene's run against a baseline: rendered frames (--baseline DIR) or a trace "
    "(--baseline-trace FILE); --update makes the baseline. Exit 0 match, 1 differs, 2 bad "
    "usage, 3 cannot check",
    [](CLI::App& sub) {
      auto o = std::make_shared<CheckOptions>();
      o->scene.add_to(sub);
      sub.add_option("--baseline", o->baseline,
                     "Baseline folder: PNG frames and baseline.toml (docs/regression.md)")
          ->type_name("DIR");
      sub.add_option("--baseline-trace", o->baseline_trace,
                     "Baseline trace (CSV, as panservo sim --trace writes)")
          ->type_name("FILE");
      sub.add_option("--report", o->report,
                     "Folder for the report of what differs (default: beside the baseline, "
                     "DIR-report)")
          ->type_name("DIR");
      sub.add_flag("--update", o->update, "Write or rewrite the baseline instead of checking");
      sub.add_flag("--allow-scene-change", o->allow_scene_change,
                   "Compare even when the scene is not the one the baseline was made from "
                   "(a warning, not exit 2)");
      sub.add_option("--fps", o->fps,
                     "With --update: frames per second of simulated time "
                     "(default 2)");
      sub.add_option("--duration", o->duration,
                     "With --update: simulated time the frames span [s] (default sim.duration)")
          ->type_name("T");
      sub.add_option("--size", o->size, "With --update: frame size (default 1280x720)")
          ->type_name("WxH");
      sub.add_option("--view", o->view, "With --update: " + view_help() + " (default all)")
          ->type_name("NAME")
          ->check(view_check());
      sub.add_option("--threshold", o->tolerance.threshold,
                     "A pixel differs when a channel differs by more levels (default 32)")
          ->type_name("LEVELS");
      sub.add_option("--max-share", o->tolerance.max_share,
                     "A frame differs when a larger share of its pixels do (default 0.0002)")
          ->type_name("X");
      sub.add_option("--border", o->tolerance.border, "Ignore this many pixels along each side")
          ->type_name("PX");
      sub.add_flag_function(
          "--edge-mask", [o](std::int64_t) { o->edge_mask = 1; },
          "Ignore pixels on edges (anti-aliasing, one-pixel shifts)");
      sub.add_flag_function(
          "--no-edge-mask", [o](std::int64_t) { o->edge_mask = 0; },
          "Compare edges too (overrides the manifest)");
      sub.add_option("--tolerance", o->trace_tolerances,
                     "Traces: a column's tolerance, COLUMN=ABS[:REL] (COLUMN * for all; default "
                     "1e-6:1e-6, a value differs when |a - b| > ABS + REL |b|)")
          ->type_name("COL=ABS:REL");
      return [o] { return run_check(*o); };
    });

}  // namespace

}  // namespace panservo
