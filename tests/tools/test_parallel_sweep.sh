#!/usr/bin/env bash
# Tools.ParallelSweep: docs/sweeps.md's single-machine recipe. GNU parallel runs the 4 shards of
# a sweep, `panservo sweep merge` joins them, and the merged files must be the same bytes as one
# local unsharded run of the same sweep.
# Usage: test_parallel_sweep.sh PANSERVO SOURCE_DIR
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 PANSERVO SOURCE_DIR" >&2; exit 2; }
panservo=$1 src=$2
sweep_args=(--scene "$src/tests/scenes/model_example.toml" --grid controller.k1=1:4:4 --starts 2)
command -v parallel >/dev/null || {
  echo "FAIL: GNU parallel not found: run ./dev.sh test, which installs it" >&2
  exit 1
}
# A scheduler around ctest must not shard the unsharded run.
unset SLURM_ARRAY_TASK_ID SLURM_ARRAY_TASK_COUNT

R=$(mktemp -d "${TMPDIR:-/tmp}/panservo-parallel.XXXXXX")
trap 'rm -rf "$R"' EXIT
cd "$R"
"$panservo" sweep "${sweep_args[@]}" --out local >/dev/null
parallel --jobs 2 --halt now,fail=1 "$panservo" sweep "${sweep_args[@]}" \
  --jobs 1 --shard {}/4 --out shard{} ::: 0 1 2 3 >/dev/null
"$panservo" sweep merge --out all shard0 shard1 shard2 shard3
for f in sweep.txt runs.csv cells.csv; do
  cmp "local/$f" "all/$f" || { echo "FAIL: merged $f differs from the unsharded run's" >&2; exit 1; }
done
echo "merged sweep.txt, runs.csv, cells.csv: the same bytes as the unsharded run"
