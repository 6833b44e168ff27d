#include "sweep_job.hpp"

namespace panservo::gui {

// A refused cell or spec throws: BackgroundJob's final result then carries the error.
void SweepJob::start(const Scene& base, const SweepSpec& spec, std::uint64_t tag) {
  run([base, spec, tag](Context& c) {
    Result r;
    r.base = base;
    r.spec = spec;
    r.tag = tag;
    // Every cell's scene is checked here, on this thread: a value the scene refuses would
    // otherwise throw on one of the sweep's workers.
    const std::uint64_t cells = grid_cell_count(spec.axes);
    for (std::uint64_t k = 0; k < cells; ++k) (void)apply_grid_cell(base, spec.axes, k);
    auto sweep = std::make_shared<const Sweep>(base, spec);
    c.total = sweep->shard_runs();
    r.runs.reserve(static_cast<std::size_t>(sweep->shard_runs()));
    sweep->run_all(
        [&](const RunMetrics& m) {
          r.runs.push_back(m);
          ++c.done;
        },
        &c.stop);
    r.sweep = std::move(sweep);
    r.cancelled = r.runs.size() < c.total.load();
    c.post(std::move(r));
  });
}

}  // namespace panservo::gui
