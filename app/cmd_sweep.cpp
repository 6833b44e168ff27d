// panservo sweep: a scene's runs over a grid of parameter values, starts and seeds, reduced to
// metrics in runs.csv and cells.csv (docs/sweeps.md).
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <toml++/toml.h>
#include <limits>
#include <map>
#include <regex>

#include "command.hpp"
#include "files.hpp"
#include "panservo/app/sweep.hpp"
#include "panservo/scene/keys.hpp"
#include "progress.hpp"
#include "scene_options.hpp"
#ifdef PANSERVO_WITH_RENDER
#include "sweep_figures.hpp"
#endif

namespace panservo {

namespace {

std::atomic<bool> g_stop{false};
constexpr long long kMaxShards = 1000000;
extern "C" void on_sweep_signal(int) {
  g_stop = true;
}

struct SweepOptions {
  SceneOptions scene;
  std::vector<std::string> grid;
  int starts = 0, seeds = 1, jobs = 0;
  long long seed = 0;
  double max_phi = 0.9, tolerance = 0.05;
  std::string out, shard, shard_from_env;
  bool resume = false;
  std::string file;                           // --file SWEEP.toml
  std::vector<std::string> heatmaps, plots;   // --heatmap, --plot
  std::vector<std::string> paired;            // a sweep file's paired = [A, B]: two series
  std::map<std::string, CLI::Option*> given;  // options, to tell given from default
  bool was_given(const std::string& name) const {
    const auto it = given.find(name);
    return it != given.end() && it->second->count() > 0;
  }
};

// One base scene of a sweep file's [[series]] (or the sweep's only one).
struct SeriesSpec {
  std::string name, scene;  // scene: a path, empty: the built-in default
  std::vector<std::string> set;
};

// Writes and checks; a failed write is a runtime failure naming the file and why.
void put(std::FILE* f, const std::string& path, const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fflush(f) != 0)
    throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
}

// cells.csv written as the rows come, one cell at a time (a shard's rows come in run order, so
// a cell's rows are consecutive): memory does not grow with the run count. It goes to
// cells.csv.part and becomes cells.csv only when whole.
class CellsFile {
 public:
  CellsFile(const Sweep& sweep, std::string path) : sweep_(sweep), path_(std::move(path)) {}
  ~CellsFile() {
    if (!f_) return;
    std::fclose(f_);  // not finished: the part goes
    std::error_code ec;
    std::filesystem::remove(part(), ec);
  }
  void add(const RunMetrics& m) {
    if (!cell_.empty() && cell_.back().cell != m.cell) flush();
    cell_.push_back(m);
  }
  // The last cell, the close, the rename.
  void finish() {
    flush();
    open();
    const std::FILE* f = f_;
    f_ = nullptr;
    if (std::fclose(const_cast<std::FILE*>(f)) != 0)
      throw std::runtime_error(part() + ": cannot close: " + std::strerror(errno));
    std::error_code ec;
    std::filesystem::rename(part(), path_, ec);
    if (ec) throw std::runtime_error(path_ + ": cannot write: " + ec.message());
  }

 private:
  std::string part() const { return path_ + ".part"; }
  void open() {
    if (f_) return;
    f_ = std::fopen(part().c_str(), "w");
    if (!f_) throw std::runtime_error(part() + ": cannot write: " + std::strerror(errno));
    const std::string head = sweep_.cells_csv({});
    put(f_, part(), head);
  }
  void flush() {
    if (cell_.empty()) return;
    open();
    const std::string text = sweep_.cells_csv(cell_);
    put(f_, part(), text.substr(text.find('\n') + 1));  // the rows, without the header
    cell_.clear();
  }

  const Sweep& sweep_;
  std::string path_;
  std::FILE* f_ = nullptr;
  std::vector<RunMetrics> cell_;  // the current cell's rows
};

// The text with CRLF line ends as LF (a file edited on Windows).
std::string without_cr(std::string text) {
  std::size_t w = 0;
  for (std::size_t i = 0; i < text.size(); ++i)
    if (!(text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n')) text[w++] = text[i];
  text.resize(w);
  return text;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  std::size_t at = 0;
  for (std::size_t nl; (nl = text.find('\n', at)) != std::string::npos; at = nl + 1)
    out.push_back(text.substr(at, nl - at));
  return out;  // a last line without its newline is not a complete row
}

// The output folder, made; refused when it holds a sweep already.
void prepare_out(const std::string& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw std::runtime_error(out + ": cannot make the folder: " + ec.message());
  const std::string runs = (fs::path(out) / "runs.csv").string();
  if (fs::exists(runs))
    throw SceneError(runs +
                     " exists: --resume continues that sweep; or remove it, or choose "
                     "another --out");
}

// --resume: the complete rows of an earlier run of the same sweep in `out`, checked (each the
// run that belongs at its place), handed to `each`, and the file cut after the last of them (a
// row cut by the interruption goes). The number of rows kept.
std::uint64_t resume_rows(const Sweep& sweep, const SweepSpec& spec, const std::string& out,
                          const std::function<void(const RunMetrics&)>& each) {
  namespace fs = std::filesystem;
  const std::string mpath = (fs::path(out) / "sweep.txt").string();
  const std::string rpath = (fs::path(out) / "runs.csv").string();
  if (!fs::exists(rpath)) return 0;
  if (!fs::exists(mpath) || without_cr(read_text_file(mpath)) != sweep.manifest())
    throw SceneError("--resume: " + out +
                     " holds another sweep (its sweep.txt differs from this "
                     "one's); give the same scene, grid, starts, seeds, seed and shard");
  std::ifstream in(rpath, std::ios::binary);
  if (!in) throw std::invalid_argument(rpath + ": cannot read");
  const std::string header = sweep.runs_header();
  std::string line;
  std::uint64_t keep = 0, rows = 0;
  bool crlf = false;
  for (std::uint64_t i = 1; std::getline(in, line) && !in.eof(); ++i) {
    // A complete line (with its newline); a CRLF file (edited on Windows) reads as LF.
    keep += line.size() + 1;
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
      crlf = true;
    }
    const std::string where = rpath + ":" + std::to_string(i);
    if (i == 1) {
      if (line != header)
        throw SceneError("--resume: " + rpath + " has another header than this sweep's");
      continue;
    }
    const std::uint64_t want =
        static_cast<std::uint64_t>(spec.shard) + (i - 2) * static_cast<std::uint64_t>(spec.shards);
    const std::string id = sweep.run_identity(want);
    if (line.compare(0, id.size() + 1, id + ",") != 0)
      throw SceneError(where + ": not run " + std::to_string(want) + " of this sweep: the row " +
                       "begins '" + truncated(line, id.size()) + "', the run is '" + truncated(id) +
                       "' (run,cell,grid values,start,start pose,seed)");
    each(parse_runs_row(header, line, where));
    ++rows;
  }
  if (keep == 0) throw SceneError("--resume: " + rpath + " has no header line");
  in.close();
  if (crlf) {
    // The complete rows again as this sweep writes them (LF), through a file beside it.
    std::ifstream again(rpath, std::ios::binary);
    const std::string tmp = rpath + ".lf";
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    if (!f) throw std::runtime_error(tmp + ": cannot write: " + std::strerror(errno));
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(f, &std::fclose);
    for (std::uint64_t used = 0; used < keep && std::getline(again, line);) {
      used += line.size() + 1;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      put(f, tmp, line + "\n");
    }
    if (std::fclose(file.release()) != 0)
      throw std::runtime_error(tmp + ": cannot close: " + std::strerror(errno));
    fs::rename(tmp, rpath);
  } else if (keep < fs::file_size(rpath)) {
    fs::resize_file(rpath, keep);
  }
  return rows;
}

// Each merged row (in run order) is the run that belongs at its place as far as sweep.txt
// says (docs/sweeps.md, "Runs, in one order"): its cell, grid values, start and seed; and a
// start has one pose in every row (another scene's rows under a copied sweep.txt have others).
void check_merged_rows(const std::vector<GridAxis>& axes, std::uint64_t starts, std::uint64_t seeds,
                       std::uint64_t seed,
                       const std::vector<std::pair<std::uint64_t, std::string>>& rows) {
  const std::uint64_t n_starts = std::max<std::uint64_t>(starts, 1);
  std::size_t seed_axis = axes.size();
  for (std::size_t k = 0; k < axes.size(); ++k)
    if (axes[k].key == keys::kSimSeed) seed_axis = k;
  std::map<std::string, std::string> pose;  // start -> p1_0,p2_0,theta_0,alpha_0
  std::string own_seed;                     // the scene's one seed, when every run keeps it
  for (const auto& [r, row] : rows) {
    const std::uint64_t start = r / seeds % n_starts, cell = r / seeds / n_starts;
    const std::vector<std::string> f = split_fields(row, ',');
    const std::size_t at = 3 + axes.size();  // the start's pose, then the seed
    const std::string where = "sweep merge: run " + std::to_string(r) + ": ";
    std::string id = std::to_string(r) + "," + std::to_string(cell) + cell_values(axes, cell) +
                     "," + std::to_string(start) + ",";
    if (row.compare(0, id.size(), id) != 0 || f.size() < at + 5)
      throw SceneError(where + "the row begins '" + truncated(row, id.size()) + "', not '" + id +
                       "' (run,cell,grid values,start): not this sweep's row");
    const std::string p = f[at] + "," + f[at + 1] + "," + f[at + 2] + "," + f[at + 3];
    if (const auto [it, fresh] = pose.emplace(f[2 + axes.size()], p); !fresh && it->second != p)
      throw SceneError(where + "start " + std::to_string(start) + " at (" + p +
                       "), another row has it at (" + it->second + "): rows of two sweeps");
    std::string want;
    if (seed_axis < axes.size())
      want = std::to_string(static_cast<std::uint64_t>(grid_cell(axes, cell)[seed_axis].second));
    else if (seeds == 1 && starts == 0)
      want = own_seed.empty() ? (own_seed = f[at + 4]) : own_seed;
    else
      want = std::to_string(mix(seed ^ mix(r + 1)) >> 12);
    if (f[at + 4] != want)
      throw SceneError(where + "seed " + truncated(f[at + 4]) + " where the sweep's seed is " +
                       want + ": not this sweep's row");
  }
}

// panservo sweep merge: shards of one sweep joined into the files one unsharded run writes.
int run_merge(const std::string& out, const std::vector<std::string>& dirs) {
  namespace fs = std::filesystem;
  if (out.empty()) throw SceneError("sweep merge: --out DIR is required");
  if (dirs.empty()) throw SceneError("sweep merge: name the shards' folders");
  std::string identity, header, first;
  std::uint64_t runs = 0;
  int shards = 0;
  std::vector<int> seen;
  std::vector<std::pair<std::uint64_t, std::string>> rows;
  for (const std::string& d : dirs) {
    const std::string mpath = (fs::path(d) / "sweep.txt").string();
    if (!fs::exists(mpath)) throw SceneError(d + ": no sweep.txt (not a sweep's folder)");
    std::string id;
    int shard = -1, n = -1;
    for (const std::string& l : split_lines(read_text_file(mpath))) {
      if (l.rfind("shard = ", 0) == 0) {
        shard = std::stoi(l.substr(8));
        continue;
      }
      if (l.rfind("shards = ", 0) == 0) n = std::stoi(l.substr(9));
      if (l.rfind("runs = ", 0) == 0) runs = std::stoull(l.substr(7));
      id += l + "\n";
    }
    if (first.empty()) {
      first = d;
      identity = id;
      shards = n;
      seen.assign(static_cast<std::size_t>(std::max(n, 1)), 0);
    } else if (id != identity) {
      throw SceneError("sweep merge: " + d + " and " + first + " are shards of different sweeps");
    }
    if (shard < 0 || shard >= shards) throw SceneError(mpath + ": no valid shard");
    if (seen[static_cast<std::size_t>(shard)]++)
      throw SceneError("sweep merge: shard " + std::to_string(shard) + " given twice (" + d + ")");
    const std::string rpath = (fs::path(d) / "runs.csv").string();
    const std::vector<std::string> lines = split_lines(read_text_file(rpath));
    if (lines.empty()) throw SceneError(rpath + ": empty");
    if (header.empty()) header = lines[0];
    if (lines[0] != header) throw SceneError(rpath + ": another header than " + first + "'s");
    for (std::size_t i = 1; i < lines.size(); ++i)
      rows.emplace_back(parse_runs_row(header, lines[i], rpath + ":" + std::to_string(i + 1)).run,
                        lines[i]);
  }
  for (int k = 0; k < shards; ++k)
    if (!seen[static_cast<std::size_t>(k)])
      throw SceneError("sweep merge: shard " + std::to_string(k) + " of " + std::to_string(shards) +
                       " is missing");
  std::sort(rows.begin(), rows.end());
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].first != i)
      throw SceneError("sweep merge: run " + std::to_string(i) +
                       " is missing or twice (a shard was interrupted?)");
  if (rows.size() != runs)
    throw SceneError("sweep merge: " + std::to_string(rows.size()) + " runs of " +
                     std::to_string(runs));
  // The grid again, for cells.csv's values and the rows' check.
  std::vector<GridAxis> axes;
  std::uint64_t starts = 0, seeds = 1, seed = 0;
  for (const std::string& l : split_lines(identity)) {
    if (l.rfind("grid =", 0) == 0) {
      std::istringstream is(l.substr(6));
      for (std::string spec; is >> spec;) axes.push_back(parse_grid_axis(spec));
    }
    if (l.rfind("starts = ", 0) == 0) starts = std::stoull(l.substr(9));
    if (l.rfind("seeds = ", 0) == 0) seeds = std::stoull(l.substr(8));
    if (l.rfind("seed = ", 0) == 0) seed = std::stoull(l.substr(7));
  }
  check_merged_rows(axes, starts, seeds, seed, rows);
  prepare_out(out);
  std::string manifest, runs_text = header + "\n";
  std::vector<RunMetrics> all;
  // One unsharded run's manifest: shards = 1, shard = 0.
  for (const std::string& l : split_lines(identity))
    manifest += (l.rfind("shards = ", 0) == 0 ? std::string("shards = 1") : l) + "\n";
  manifest += "shard = 0\n";
  for (const auto& [run, row] : rows) {
    runs_text += row + "\n";
    all.push_back(parse_runs_row(header, row, "merged run " + std::to_string(run)));
  }
  write_text_file((fs::path(out) / "sweep.txt").string(), manifest);
  write_text_file((fs::path(out) / "runs.csv").string(), runs_text);
  write_text_file((fs::path(out) / "cells.csv").string(), cells_csv(axes, all));
  std::printf("sweep merge: %zu runs from %zu shards into %s\n", rows.size(), dirs.size(),
              out.c_str());
  return kExitOk;
}

// The sweep's spec from the options (the shard from the scheduler's variables when not given).
SweepSpec spec_of(const SweepOptions& o) {
  SweepSpec spec;
  for (const std::string& g : o.grid) spec.axes.push_back(parse_grid_axis(g));
  spec.starts = o.starts;
  spec.seeds = o.seeds;
  spec.seed = static_cast<std::uint64_t>(o.seed);
  spec.max_phi = o.max_phi;
  spec.tolerance = o.tolerance;
  spec.jobs =
      o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // The shard: --shard K/N; else the scheduler's variables (--shard-from-env K_VAR,N_VAR, or
  // Slurm's array task id and count when they are set).
  std::string shard = o.shard, from = "--shard " + o.shard;
  if (shard.empty()) {
    std::string kv = "SLURM_ARRAY_TASK_ID", nv = "SLURM_ARRAY_TASK_COUNT";
    if (!o.shard_from_env.empty()) {
      const auto comma = o.shard_from_env.find(',');
      if (comma == std::string::npos)
        throw SceneError("--shard-from-env " + o.shard_from_env +
                         ": expected K_VAR,N_VAR, e.g. PBS_ARRAYID,NTASKS");
      kv = o.shard_from_env.substr(0, comma);
      nv = o.shard_from_env.substr(comma + 1);
    }
    const char* k = std::getenv(kv.c_str());
    const char* n = std::getenv(nv.c_str());
    if (!o.shard_from_env.empty() && !(k && n))
      throw SceneError("--shard-from-env: " + kv + " and " + nv + " must both be set");
    if (k && n) {
      shard = std::string(k) + "/" + n;
      from = kv + "/" + nv + " = " + shard;
    }
  }
  if (!shard.empty()) {
    const auto slash = shard.find('/');
    const std::string_view text(shard);
    if (slash == std::string::npos ||
        !parse_whole(text.substr(0, slash), 0, kMaxShards, spec.shard) ||
        !parse_whole(text.substr(slash + 1), 1, kMaxShards, spec.shards))
      throw SceneError(from + ": expected K/N with 0 <= K < N <= " + std::to_string(kMaxShards) +
                       ", e.g. 0/4");
  }
  return spec;
}

// A sweep file's paired = [A, B]: OUT/paired.csv from the two series' runs.csv (paired_csv),
// and a line per cell.
void write_paired(const SweepOptions& o, const SweepSpec& spec,
                  const std::vector<SeriesSpec>& series,
                  const std::vector<std::pair<std::string, std::string>>& dirs) {
  namespace fs = std::filesystem;
  std::vector<RunMetrics> runs[2];
  for (int k = 0; k < 2; ++k) {
    const auto it = std::find_if(series.begin(), series.end(),
                                 [&](const SeriesSpec& se) { return se.name == o.paired[k]; });
    const std::string path =
        (fs::path(dirs[static_cast<std::size_t>(it - series.begin())].second) / "runs.csv")
            .string();
    const std::vector<std::string> lines = split_lines(read_text_file(path));
    for (std::size_t i = 1; i < lines.size(); ++i)
      runs[k].push_back(parse_runs_row(lines[0], lines[i], path + ":" + std::to_string(i + 1)));
  }
  const std::string text = paired_csv(spec.axes, runs[0], runs[1]);
  const std::string path = (fs::path(o.out) / "paired.csv").string();
  write_text_file(path, text);
  std::printf("sweep: paired %s (A) against %s (B), run by run: %s\n", o.paired[0].c_str(),
              o.paired[1].c_str(), path.c_str());
  const std::vector<std::string> lines = split_lines(text);
  for (const std::string& l : lines) std::printf("  %s\n", l.c_str());
}

// One sweep of one base scene into `out`; 0, or 130 when interrupted. A failure (a write, a
// thread) stops every worker and leaves runs.csv with its complete rows.
int run_one(const Sweep& sweep, const SweepSpec& spec, const std::string& out, bool resume) {
  namespace fs = std::filesystem;
  const std::string runs_path = (fs::path(out) / "runs.csv").string();
  const std::string cells_path = (fs::path(out) / "cells.csv").string();
  CellsFile cells(sweep, cells_path);
  const std::uint64_t skip =
      resume ? resume_rows(sweep, spec, out, [&](const RunMetrics& m) { cells.add(m); }) : 0;
  const bool resumed = resume && fs::exists(runs_path);
  if (!resumed) {
    prepare_out(out);
    write_text_file((fs::path(out) / "sweep.txt").string(), sweep.manifest());
  }
  std::FILE* f = std::fopen(runs_path.c_str(), resumed ? "a" : "w");
  if (!f) throw std::runtime_error(runs_path + ": cannot write: " + std::strerror(errno));
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(f, &std::fclose);
  if (!resumed) put(f, runs_path, sweep.runs_header() + "\n");
  std::uintmax_t whole = fs::file_size(runs_path);  // bytes up to the last complete row
  if (resumed)
    std::fprintf(stderr, "sweep: resuming after %llu complete runs in %s\n",
                 static_cast<unsigned long long>(skip), runs_path.c_str());

  if (spec.seeds > 1 && !sweep.base_seeded())
    std::fprintf(stderr,
                 "sweep: warning: the scene has nothing random (no noise, random disturbance, "
                 "slab jitter or gait phase), so its %d seeds per start repeat one run; "
                 "cells.csv's distinct_runs counts each once\n",
                 spec.seeds);
  std::signal(SIGINT, on_sweep_signal);
  std::signal(SIGTERM, on_sweep_signal);
  const auto t0 = std::chrono::steady_clock::now();
  Progress progress(sweep.shard_runs() - skip, "runs");
  std::uint64_t done = 0;
  try {
    sweep.run_all(
        [&](const RunMetrics& m) {
          const std::string row = sweep.runs_row(m);
          put(f, runs_path, row + "\n");
          whole += row.size() + 1;
          ++done;
          // cells.csv from the rows as written, so that merged shards give the same bytes.
          cells.add(parse_runs_row(sweep.runs_header(), row, runs_path));
          progress.update(done);
        },
        &g_stop, skip);
  } catch (const std::exception& e) {
    // What did not reach the disk whole is cut off (a row cut in half), as --resume would.
    std::fclose(file.release());
    std::error_code ec;
    fs::resize_file(runs_path, whole, ec);
    throw std::runtime_error(std::string(e.what()) + "; " + runs_path + " keeps " +
                             std::to_string(skip + done) + " complete rows (--resume continues)");
  }
  if (std::fclose(file.release()) != 0)
    throw std::runtime_error(runs_path + ": cannot close: " + std::strerror(errno));
  if (g_stop) {
    std::fprintf(stderr, "sweep: interrupted after %llu complete rows in %s\n",
                 static_cast<unsigned long long>(done), runs_path.c_str());
    return 130;
  }
  cells.finish();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("sweep: %llu runs (%llu cells) in %.2f s on %d threads: %s, %s\n",
              static_cast<unsigned long long>(done), static_cast<unsigned long long>(sweep.cells()),
              s, spec.jobs, runs_path.c_str(), cells_path.c_str());
  return kExitOk;
}

#ifdef PANSERVO_WITH_RENDER
std::vector<std::string> grid_keys(const SweepSpec& spec) {
  std::vector<std::string> keys;
  for (const GridAxis& a : spec.axes) keys.push_back(a.key);
  return keys;
}
#endif

// The figures asked for, from the cells.csv of each series (each in its folder).
int draw_figures(const SweepOptions& o, const SweepSpec& spec,
                 const std::vector<std::pair<std::string, std::string>>& dirs) {
  namespace fs = std::filesystem;
  if (o.heatmaps.empty() && o.plots.empty()) return kExitOk;
#ifdef PANSERVO_WITH_RENDER
  const int per_cell = std::max(spec.starts, 1) * spec.seeds;
  std::vector<Series> series;
  for (const auto& [name, dir] : dirs)
    series.push_back({name, read_cells_csv((fs::path(dir) / "cells.csv").string())});
  try {
    for (const std::string& h : o.heatmaps) {
      const HeatmapSpec hs = parse_heatmap_spec(h);
      for (const Series& se : series) {
        const std::string png =
            (fs::path(dirs[&se - series.data()].second) / ("heatmap_" + hs.metric + ".png"))
                .string();
        write_heatmap(png, se.cells, grid_keys(spec), hs, per_cell,
                      hs.metric + (se.name.empty() ? "" : " (" + se.name + ")"));
        std::printf("sweep: heatmap %s\n", png.c_str());
      }
    }
    for (const std::string& p : o.plots) {
      const PlotSpec ps = parse_plot_spec(p);
      const std::string png = (fs::path(o.out) / ("plot_" + ps.metric + ".png")).string();
      write_curves(png, series, grid_keys(spec), ps, "");
      std::printf("sweep: plot %s\n", png.c_str());
    }
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sweep: the figures were not drawn: %s (the CSVs are complete)\n",
                 e.what());
    return kExitRuntime;
  }
  return kExitOk;
#else
  (void)spec;
  (void)dirs;
  throw SceneError("--heatmap and --plot need the render library (this build has none)");
#endif
}

// A sweep file (docs/sweeps.md, "Sweep files"): what the command line says, as TOML; the
// options given on the command line win.
std::vector<SeriesSpec> read_sweep_file(SweepOptions& o);

int run_sweep(SweepOptions o) {
  namespace fs = std::filesystem;
  std::vector<SeriesSpec> series;
  if (!o.file.empty())
    series = read_sweep_file(o);
  else
    series.push_back({"", o.scene.path, o.scene.overrides});
  if (o.out.empty()) throw SceneError("sweep: --out DIR is required");
  const SweepSpec spec = spec_of(o);
#ifdef PANSERVO_WITH_RENDER
  // The figures' metrics and keys are columns of cells.csv, checked before any run.
  const std::string header = cells_csv(spec.axes, {});
  const std::string columns = "," + header.substr(0, header.find('\n')) + ",";
  const auto known = [&](const std::string& what, const std::string& name) {
    if (!name.empty() && columns.find("," + name + ",") == std::string::npos)
      throw SceneError(what + " '" + name + "' is not a column of cells.csv (" +
                       columns.substr(1, columns.size() - 2) + ")");
  };
  for (const std::string& h : o.heatmaps) {
    const HeatmapSpec hs = parse_heatmap_spec(h);
    known("--heatmap", hs.metric);
    known("--heatmap", hs.x);
    known("--heatmap", hs.y);
    if (hs.x.empty() && spec.axes.size() < 2)
      throw SceneError("--heatmap " + h + ": a heatmap needs two grid keys");
  }
  for (const std::string& p : o.plots) {
    const PlotSpec ps = parse_plot_spec(p);
    known("--plot", ps.metric);
    known("--plot", ps.x);
    known("--plot", ps.curves);
    if (ps.x.empty() && spec.axes.empty()) throw SceneError("--plot " + p + ": no grid key");
  }
#else
  if (!o.heatmaps.empty() || !o.plots.empty())
    throw SceneError("--heatmap and --plot need the render library (this build has none)");
#endif
  // Every series' scene and grid checked before anything runs.
  std::vector<std::unique_ptr<Sweep>> sweeps;
  std::vector<std::pair<std::string, std::string>> dirs;
  for (const SeriesSpec& se : series) {
    const Scene base = se.scene.empty()
                           ? parse_scene(default_scene_text(), "<default scene>", se.set)
                           : load_scene_file(se.scene, se.set);
    sweeps.push_back(std::make_unique<Sweep>(base, spec));
    dirs.emplace_back(se.name, se.name.empty() ? o.out : (fs::path(o.out) / se.name).string());
  }
  for (std::size_t i = 0; i < sweeps.size(); ++i) {
    if (!series[i].name.empty()) std::printf("sweep: series %s\n", series[i].name.c_str());
    const int st = run_one(*sweeps[i], spec, dirs[i].second, o.resume);
    if (st != kExitOk) return st;
  }
  if (!o.paired.empty() && spec.shards == 1) write_paired(o, spec, series, dirs);
  if (spec.shards > 1 && (!o.heatmaps.empty() || !o.plots.empty())) {
    std::printf("sweep: a shard draws no figures; `panservo sweep plot` after the merge does\n");
    return kExitOk;
  }
  return draw_figures(o, spec, dirs);
}

// A sweep file's reading: its messages name the file, the line and the key.
class SweepFile {
 public:
  explicit SweepFile(const std::string& file) : file_(file) {}

  SceneError fail(const toml::node* n, const std::string& key, const std::string& why) const {
    std::string where = file_;
    if (n && n->source().begin.line > 0) where += ":" + std::to_string(n->source().begin.line);
    return SceneError(where + ": " + key + ": " + why + " (docs/sweeps.md, \"Sweep files\")");
  }
  std::vector<std::string> strings(const toml::node& n, const std::string& key) const {
    std::vector<std::string> out;
    if (const auto v = n.value<std::string>()) return std::vector<std::string>{*v};
    const toml::array* a = n.as_array();
    if (!a) throw fail(&n, key, "expected a string or an array of strings");
    for (const toml::node& e : *a) {
      const auto v = e.value<std::string>();
      if (!v) throw fail(&e, key, "expected strings");
      out.push_back(*v);
    }
    return out;
  }
  // A path the file names, relative to the file's folder.
  std::string relative(const std::string& path) const {
    namespace fs = std::filesystem;
    return fs::path(path).is_absolute()
               ? path
               : (fs::path(file_).parent_path() / path).lexically_normal().string();
  }
  long long integer(const toml::node& n, const std::string& key, long long lo, long long hi) const {
    const auto v = n.value<std::int64_t>();
    if (!v || *v < lo || *v > hi)
      throw fail(
          &n, key,
          "expected a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<long long>(*v);
  }
  double real(const toml::node& n, const std::string& key, double lo, double hi) const {
    const auto v = n.value<double>();
    if (!v || !(*v >= lo && *v <= hi))
      throw fail(&n, key,
                 "expected a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return *v;
  }

  // The [[series]] tables, each added to `series`.
  void read_series(const toml::node& node, std::vector<SeriesSpec>& series) const {
    const toml::array* a = node.as_array();
    if (!a || !a->is_array_of_tables()) throw fail(&node, "series", "expected [[series]] tables");
    for (const toml::node& e : *a) {
      const toml::table& t = *e.as_table();
      SeriesSpec se;
      for (const auto& [sk, sn] : t) {
        const std::string skey = "series." + std::string(sk.str());
        if (sk.str() == "name") {
          const auto v = sn.value<std::string>();
          static const std::regex ok("[A-Za-z0-9_.-]+");
          if (!v || !std::regex_match(*v, ok) || *v == "." || *v == "..")
            throw fail(&sn, skey, "expected a folder name of letters, digits, '_', '-', '.'");
          se.name = *v;
        } else if (sk.str() == "scene") {
          const auto v = sn.value<std::string>();
          if (!v) throw fail(&sn, skey, "expected a file name");
          se.scene = relative(*v);
        } else if (sk.str() == "set") {
          se.set = strings(sn, skey);
        } else {
          throw fail(&sn, skey, "unknown key (name, scene, set)");
        }
      }
      if (se.name.empty()) throw fail(&e, "series", "needs a name (its folder under --out)");
      for (const SeriesSpec& other : series)
        if (other.name == se.name) throw fail(&e, "series.name", "'" + se.name + "' twice");
      series.push_back(se);
    }
  }

 private:
  const std::string& file_;
};

std::vector<SeriesSpec> read_sweep_file(SweepOptions& o) {
  toml::table doc;
  try {
    doc = toml::parse(read_text_file(o.file), o.file);
  } catch (const toml::parse_error& e) {
    throw SceneError(o.file + ":" + std::to_string(e.source().begin.line) + ": " +
                     std::string(e.description()));
  }
  const SweepFile f(o.file);
  std::string scene = o.scene.path;
  std::vector<std::string> set;
  std::vector<SeriesSpec> series;
  for (const auto& [k, node] : doc) {
    const std::string key(k.str());
    const bool cli = o.was_given("--" + (key == "max_phi" ? std::string("max-phi") : key));
    if (key == "scene") {
      const auto v = node.value<std::string>();
      if (!v) throw f.fail(&node, key, "expected a file name");
      if (!cli) scene = f.relative(*v);
    } else if (key == "set") {
      set = f.strings(node, key);
    } else if (key == "grid") {
      const std::vector<std::string> grid = f.strings(node, key);
      for (const std::string& g : grid) {
        try {
          parse_grid_axis(g);
        } catch (const SceneError& e) {
          throw f.fail(&node, key, e.what());
        }
      }
      if (!cli) o.grid = grid;
    } else if (key == "starts") {
      const auto v = f.integer(node, key, 0, 1000000);
      if (!cli) o.starts = static_cast<int>(v);
    } else if (key == "seeds") {
      const auto v = f.integer(node, key, 1, 1000000);
      if (!cli) o.seeds = static_cast<int>(v);
    } else if (key == "seed") {
      const auto v = f.integer(node, key, 0, std::numeric_limits<std::int64_t>::max());
      if (!cli) o.seed = v;
    } else if (key == "max_phi") {
      const double v = f.real(node, key, 0, 1);
      if (!cli) o.max_phi = v;
    } else if (key == "tolerance") {
      const double v = f.real(node, key, 1e-6, 10);
      if (!cli) o.tolerance = v;
    } else if (key == "heatmap") {
      const auto v = f.strings(node, key);
      if (!cli) o.heatmaps = v;
    } else if (key == "plot") {
      const auto v = f.strings(node, key);
      if (!cli) o.plots = v;
    } else if (key == "paired") {
      o.paired = f.strings(node, key);
      if (o.paired.size() != 2 || o.paired[0] == o.paired[1])
        throw f.fail(&node, key, "expected two different series names [A, B]");
    } else if (key == "series") {
      f.read_series(node, series);
    } else {
      throw f.fail(&node, key,
                   "unknown key (scene, set, grid, starts, seeds, seed, max_phi, tolerance, "
                   "heatmap, plot, paired, [[series]])");
    }
  }
  for (const std::string& name : o.paired)
    if (std::none_of(series.begin(), series.end(),
                     [&](const SeriesSpec& se) { return se.name == name; }))
      throw f.fail(doc.get("paired"), "paired", "'" + name + "' is not a [[series]] name");
  if (series.empty()) series.push_back({"", "", {}});
  for (SeriesSpec& se : series) {
    if (se.scene.empty()) se.scene = scene;
    std::vector<std::string> all = set;
    all.insert(all.end(), se.set.begin(), se.set.end());
    all.insert(all.end(), o.scene.overrides.begin(), o.scene.overrides.end());
    se.set = all;
  }
  return series;
}

// panservo sweep plot DIR: the figures of a finished sweep, its grid from DIR/sweep.txt.
int run_plot(SweepOptions o, const std::string& dir) {
  namespace fs = std::filesystem;
  if (o.heatmaps.empty() && o.plots.empty())
    throw SceneError("sweep plot: name a figure with --heatmap or --plot");
  const std::string mpath = (fs::path(dir) / "sweep.txt").string();
  if (!fs::exists(mpath)) throw SceneError(dir + ": no sweep.txt (not a sweep's folder)");
  SweepSpec spec;
  for (const std::string& l : split_lines(read_text_file(mpath))) {
    if (l.rfind("grid =", 0) == 0) {
      std::istringstream is(l.substr(6));
      for (std::string g; is >> g;) spec.axes.push_back(parse_grid_axis(g));
    }
    if (l.rfind("starts = ", 0) == 0) spec.starts = std::stoi(l.substr(9));
    if (l.rfind("seeds = ", 0) == 0) spec.seeds = std::stoi(l.substr(8));
  }
  o.out = dir;
  return draw_figures(o, spec, {{"", dir}});
}

const Subcommand sweep_command(
    "sweep", "Run a scene over a grid of parameters, starts and seeds; write runs.csv, cells.csv",
    [](CLI::App& sub) {
      auto o = std::make_shared<SweepOptions>();
      o->scene.add_to(sub, false);
      sub.add_option("--file", o->file,
                     "A sweep file (TOML, docs/sweeps.md): the options below as keys, and "
                     "[[series]] of base scenes; options given here win")
          ->type_name("SWEEP.toml")
          ->check(CLI::ExistingFile);
      sub.add_option("--heatmap", o->heatmaps,
                     "Draw DIR/heatmap_METRIC.png: a cells.csv column over two grid keys (default "
                     "the first two)")
          ->type_name("METRIC[:X,Y]");
      sub.add_option("--plot", o->plots,
                     "Draw DIR/plot_METRIC.png: a cells.csv column against a grid key, one curve "
                     "per series or per value of CURVES")
          ->type_name("METRIC:X[,CURVES]");
      o->given["--heatmap"] = sub.get_option("--heatmap");
      o->given["--plot"] = sub.get_option("--plot");
      o->given["--scene"] = sub.get_option("--scene");
      o->given["--grid"] =
          sub.add_option("--grid", o->grid,
                         "A grid axis: KEY=LO:HI:N, KEY=LO:HI:N:log or KEY=V1,V2,... (any number; "
                         "their product); keys as panservo params lists them")
              ->type_name("KEY=RANGE");
      o->given["--starts"] =
          sub.add_option("--starts", o->starts,
                         "Random starts per cell, at rest in V with phi <= --max-phi (0: the "
                         "scene's start)")
              ->check(CLI::Range(0, 1000000));
      o->given["--seeds"] =
          sub.add_option("--seeds", o->seeds, "Disturbance and noise seeds per start")
              ->check(CLI::Range(1, 1000000));
      o->given["--seed"] = sub.add_option("--seed", o->seed, "Seed of the starts and the run seeds")
                               ->check(whole_in(0, std::numeric_limits<long long>::max()));
      o->given["--max-phi"] = sub.add_option("--max-phi", o->max_phi, "Largest phi of a start")
                                  ->check(CLI::Range(0.0, 1.0));
      o->given["--tolerance"] = sub.add_option("--tolerance", o->tolerance,
                                               "Converged: the camera within this of the goal [m]")
                                    ->check(CLI::Range(1e-6, 10.0));
      sub.add_option("--out", o->out, "Folder for sweep.txt, runs.csv and cells.csv");
      sub.add_flag("--resume", o->resume,
                   "Continue an interrupted sweep in --out: its complete rows are kept and "
                   "their runs skipped");
      sub.add_option("--jobs", o->jobs, "Threads (default: every core)")
          ->check(CLI::Range(0, 1024));
      sub.add_option("--shard", o->shard,
                     "Run only the K-th of N interleaved shares of the runs (default: "
                     "SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT when set)")
          ->type_name("K/N");
      sub.add_option("--shard-from-env", o->shard_from_env,
                     "Take K and N from these environment variables (other schedulers)")
          ->type_name("K_VAR,N_VAR");
      auto merge_out = std::make_shared<std::string>();
      auto merge_dirs = std::make_shared<std::vector<std::string>>();
      CLI::App* merge = sub.add_subcommand(
          "merge", "Join the folders of a sweep's shards into the files of one unsharded run");
      merge->add_option("--out", *merge_out, "Folder for the merged sweep")->required();
      merge->add_option("shards", *merge_dirs, "The shards' folders")->required();
      auto plot_dir = std::make_shared<std::string>();
      CLI::App* plot = sub.add_subcommand(
          "plot", "Draw a finished (or merged) sweep's figures from its cells.csv");
      plot->add_option("dir", *plot_dir, "The sweep's folder")->required();
      plot->add_option("--heatmap", o->heatmaps, "As for sweep")->type_name("METRIC[:X,Y]");
      plot->add_option("--plot", o->plots, "As for sweep")->type_name("METRIC:X[,CURVES]");
      return [o, merge, merge_out, merge_dirs, plot, plot_dir] {
        if (merge->parsed()) return run_merge(*merge_out, *merge_dirs);
        if (plot->parsed()) return run_plot(*o, *plot_dir);
        return run_sweep(*o);
      };
    });

}  // namespace

}  // namespace panservo
