#!/usr/bin/env bash
# One array task of a sharded `panservo sweep`: runs shard K of N (K, N: Slurm's array task id
# and count, so the array must be 0-(N-1)) into OUT/shard_K, with one thread per CPU of the task.
# Usage (submit-sweep.sh does this):
#   sbatch --array=0-<N-1> sweep.sbatch PANSERVO OUT SWEEP_ARGS...
#SBATCH --job-name=panservo-sweep
set -euo pipefail
usage="usage: sbatch --array=0-<N-1> sweep.sbatch PANSERVO OUT SWEEP_ARGS..."
[ $# -ge 2 ] || { echo "$usage" >&2; exit 2; }
: "${SLURM_ARRAY_TASK_ID:?sweep.sbatch: not a job array task ($usage)}"
: "${SLURM_ARRAY_TASK_COUNT:?sweep.sbatch: SLURM_ARRAY_TASK_COUNT is not set}"
panservo=$1 out=$2
shift 2
exec "$panservo" sweep "$@" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --out "$out/shard_$SLURM_ARRAY_TASK_ID"
