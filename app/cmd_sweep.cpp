// panservo sweep: a scene's runs over a grid of parameter values, starts and seeds, reduced to
// metrics in runs.csv and cells.csv (docs/sweeps.md).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "files.hpp"
#include "panservo/app/sweep.hpp"
#include "progress.hpp"
#include "scene_options.hpp"

namespace panservo {

namespace {

std::atomic<bool> g_stop{false};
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
};

// Writes and checks; a failed write is a runtime failure naming the file.
void put(std::FILE* f, const std::string& path, const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fflush(f) != 0)
    throw std::runtime_error(path + ": cannot write");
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
  if (fs::exists(runs)) throw SceneError(runs + " exists: remove it or choose another --out");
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
  // The grid again, for cells.csv's values.
  std::vector<GridAxis> axes;
  for (const std::string& l : split_lines(identity))
    if (l.rfind("grid =", 0) == 0) {
      std::istringstream is(l.substr(6));
      for (std::string spec; is >> spec;) axes.push_back(parse_grid_axis(spec));
    }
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

int run_sweep(const SweepOptions& o) {
  const Scene base = o.scene.load();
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
    int k = -1, n = -1;
    char tail = 0;
    if (std::sscanf(shard.c_str(), "%d/%d%c", &k, &n, &tail) != 2)
      throw SceneError(from + ": expected K/N, e.g. 0/4");
    spec.shard = k;
    spec.shards = n;
  }
  const Sweep sweep(base, spec);  // refuses an impossible grid before anything is written

  namespace fs = std::filesystem;
  if (o.out.empty()) throw SceneError("sweep: --out DIR is required");
  const std::string runs_path = (fs::path(o.out) / "runs.csv").string();
  const std::string cells_path = (fs::path(o.out) / "cells.csv").string();
  prepare_out(o.out);
  write_text_file((fs::path(o.out) / "sweep.txt").string(), sweep.manifest());
  std::FILE* f = std::fopen(runs_path.c_str(), "w");
  if (!f) throw std::runtime_error(runs_path + ": cannot write");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(f, &std::fclose);
  put(f, runs_path, sweep.runs_header() + "\n");

  std::signal(SIGINT, on_sweep_signal);
  std::signal(SIGTERM, on_sweep_signal);
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t mine = (sweep.runs() - static_cast<std::uint64_t>(spec.shard) +
                              static_cast<std::uint64_t>(spec.shards) - 1) /
                             static_cast<std::uint64_t>(spec.shards);
  Progress progress(mine, "runs");
  std::uint64_t done = 0;
  std::vector<RunMetrics> all;
  sweep.run_all(
      [&](const RunMetrics& m) {
        const std::string row = sweep.runs_row(m);
        put(f, runs_path, row + "\n");
        // cells.csv from the rows as written, so that merged shards give the same bytes.
        all.push_back(parse_runs_row(sweep.runs_header(), row, runs_path));
        progress.update(++done);
      },
      &g_stop);
  if (std::fclose(file.release()) != 0) throw std::runtime_error(runs_path + ": cannot close");
  if (g_stop) {
    std::fprintf(stderr, "sweep: interrupted after %llu complete rows in %s\n",
                 static_cast<unsigned long long>(done), runs_path.c_str());
    return 130;
  }
  std::FILE* c = std::fopen(cells_path.c_str(), "w");
  if (!c) throw std::runtime_error(cells_path + ": cannot write");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> cells(c, &std::fclose);
  put(c, cells_path, sweep.cells_csv(all));
  if (std::fclose(cells.release()) != 0) throw std::runtime_error(cells_path + ": cannot close");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("sweep: %llu runs (%llu cells) in %.2f s on %d threads: %s, %s\n",
              static_cast<unsigned long long>(done), static_cast<unsigned long long>(sweep.cells()),
              s, spec.jobs, runs_path.c_str(), cells_path.c_str());
  return kExitOk;
}

const Subcommand sweep_command(
    "sweep", "Run a scene over a grid of parameters, starts and seeds; write runs.csv, cells.csv",
    [](CLI::App& sub) {
      auto o = std::make_shared<SweepOptions>();
      o->scene.add_to(sub, false);
      sub.add_option("--grid", o->grid,
                     "A grid axis: KEY=LO:HI:N, KEY=LO:HI:N:log or KEY=V1,V2,... (any number; "
                     "their product); keys as panservo params lists them")
          ->type_name("KEY=RANGE");
      sub.add_option("--starts", o->starts,
                     "Random starts per cell, at rest in V with phi <= --max-phi (0: the "
                     "scene's start)")
          ->check(CLI::Range(0, 1000000));
      sub.add_option("--seeds", o->seeds, "Disturbance and noise seeds per start")
          ->check(CLI::Range(1, 1000000));
      sub.add_option("--seed", o->seed, "Seed of the starts and the run seeds")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--max-phi", o->max_phi, "Largest phi of a start")
          ->check(CLI::Range(0.0, 1.0));
      sub.add_option("--tolerance", o->tolerance,
                     "Converged: the camera within this of the goal [m]")
          ->check(CLI::Range(1e-6, 10.0));
      sub.add_option("--out", o->out, "Folder for sweep.txt, runs.csv and cells.csv");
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
      return [o, merge, merge_out, merge_dirs] {
        return merge->parsed() ? run_merge(*merge_out, *merge_dirs) : run_sweep(*o);
      };
    });

}  // namespace

}  // namespace panservo
