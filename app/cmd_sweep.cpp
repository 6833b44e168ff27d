// panservo sweep: a scene's runs over a grid of parameter values, starts and seeds, reduced to
// metrics in runs.csv and cells.csv (docs/sweeps.md).
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "panservo/app/sweep.hpp"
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
  std::string out, shard;
};

// Writes and checks; a failed write is a runtime failure naming the file.
void put(std::FILE* f, const std::string& path, const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fflush(f) != 0)
    throw std::runtime_error(path + ": cannot write");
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
  if (!o.shard.empty()) {
    int k = -1, n = -1;
    char tail = 0;
    if (std::sscanf(o.shard.c_str(), "%d/%d%c", &k, &n, &tail) != 2)
      throw SceneError("--shard " + o.shard + ": expected K/N, e.g. 0/4");
    spec.shard = k;
    spec.shards = n;
  }
  const Sweep sweep(base, spec);  // refuses an impossible grid before anything is written

  namespace fs = std::filesystem;
  const std::string runs_path = (fs::path(o.out) / "runs.csv").string();
  const std::string cells_path = (fs::path(o.out) / "cells.csv").string();
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) throw std::runtime_error(o.out + ": cannot make the folder: " + ec.message());
  if (fs::exists(runs_path))
    throw SceneError(runs_path + " exists: remove it or choose another --out");
  std::FILE* f = std::fopen(runs_path.c_str(), "w");
  if (!f) throw std::runtime_error(runs_path + ": cannot write");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(f, &std::fclose);
  put(f, runs_path, sweep.runs_header() + "\n");

  std::signal(SIGINT, on_sweep_signal);
  std::signal(SIGTERM, on_sweep_signal);
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  std::uint64_t done = 0;
  const std::uint64_t mine = (sweep.runs() - static_cast<std::uint64_t>(spec.shard) +
                              static_cast<std::uint64_t>(spec.shards) - 1) /
                             static_cast<std::uint64_t>(spec.shards);
  std::vector<RunMetrics> all;
  sweep.run_all(
      [&](const RunMetrics& m) {
        put(f, runs_path, sweep.runs_row(m) + "\n");
        all.push_back(m);
        ++done;
        const auto now = std::chrono::steady_clock::now();
        if (now - last > std::chrono::milliseconds(500) || done == mine) {
          last = now;
          const double s = std::chrono::duration<double>(now - t0).count();
          const double rate = s > 0 ? static_cast<double>(done) / s : 0;
          std::fprintf(stderr, "\rsweep: %llu/%llu runs, %.1f runs/s, ETA %.0f s   ",
                       static_cast<unsigned long long>(done), static_cast<unsigned long long>(mine),
                       rate, rate > 0 ? static_cast<double>(mine - done) / rate : 0.0);
        }
      },
      &g_stop);
  std::fprintf(stderr, "\n");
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
      sub.add_option("--out", o->out, "Folder for runs.csv and cells.csv")->required();
      sub.add_option("--jobs", o->jobs, "Threads (default: every core)")
          ->check(CLI::Range(0, 1024));
      sub.add_option("--shard", o->shard, "Run only the K-th of N interleaved shares of the runs")
          ->type_name("K/N");
      return [o] { return run_sweep(*o); };
    });

}  // namespace

}  // namespace panservo
