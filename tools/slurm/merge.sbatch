#!/usr/bin/env bash
# The merge job of a sharded `panservo sweep`: joins OUT/shard_0 .. OUT/shard_(N-1) into
# OUT/sweep.txt, OUT/runs.csv and OUT/cells.csv (the bytes of one unsharded run).
# Usage (submit-sweep.sh does this):
#   sbatch --dependency=afterok:ARRAY_JOB_ID merge.sbatch PANSERVO OUT N
#SBATCH --job-name=panservo-merge
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: sbatch merge.sbatch PANSERVO OUT N" >&2; exit 2; }
panservo=$1 out=$2 n=$3
shards=()
for ((k = 0; k < n; ++k)); do shards+=("$out/shard_$k"); done
exec "$panservo" sweep merge --out "$out" "${shards[@]}"
