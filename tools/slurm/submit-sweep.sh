#!/usr/bin/env bash
# Submit a `panservo sweep` to Slurm as an N-task job array (sweep.sbatch: shard K into
# OUT/shard_K) and a merge job that runs once every task succeeded (merge.sbatch: OUT/runs.csv,
# OUT/cells.csv, OUT/sweep.txt). Prints "ARRAY_JOB_ID MERGE_JOB_ID"; logs go to OUT/logs/.
# Usage: submit-sweep.sh [--panservo PATH] [--sbatch OPTION]... N OUT SWEEP_ARGS...
#   --panservo PATH  the panservo binary (default: $PANSERVO, else panservo on PATH)
#   --sbatch OPTION  one more sbatch option for both jobs, e.g. --sbatch=--partition=long
#                    (--sbatch=--cpus-per-task=4 also gives each task 4 threads)
# SWEEP_ARGS are panservo sweep's, less --out, --shard and --jobs; relative paths in them are
# taken from the current folder, which must be reachable from the compute nodes.
set -euo pipefail
usage() { sed -n 's/^# \{0,1\}//;5,10p' "$0" >&2; exit 2; }
die() { echo "submit-sweep.sh: $*" >&2; exit 2; }

panservo=${PANSERVO:-panservo}
extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --panservo) [ $# -ge 2 ] || usage; panservo=$2; shift 2 ;;
    --panservo=*) panservo=${1#*=}; shift ;;
    --sbatch) [ $# -ge 2 ] || usage; extra+=("$2"); shift 2 ;;
    --sbatch=*) extra+=("${1#*=}"); shift ;;
    -h | --help) usage ;;
    *) break ;;
  esac
done
[ $# -ge 2 ] || usage
n=$1 out=$2
shift 2
[[ $n =~ ^[1-9][0-9]*$ ]] || die "N must be a positive integer, not '$n'"

# Absolute paths, so the jobs do not depend on their working folder.
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if [[ $panservo == */* ]]; then
  dir=$(cd "$(dirname "$panservo")" 2>/dev/null && pwd) || die "no folder for $panservo"
  panservo=${dir%/}/$(basename "$panservo")
else
  found=$(command -v "$panservo") || die "no $panservo on PATH (use --panservo PATH or PANSERVO)"
  panservo=$found
fi
[ -x "$panservo" ] || die "$panservo is not executable"
if [ -e "$out/runs.csv" ] || compgen -G "$out/shard_*" >/dev/null; then
  die "$out already holds a sweep (runs.csv or shard_*)"
fi
mkdir -p "$out/logs"
out=$(cd "$out" && pwd)

array=$(sbatch --parsable "${extra[@]}" --array="0-$((n - 1))" \
  --output="$out/logs/sweep-%A_%a.out" "$here/sweep.sbatch" "$panservo" "$out" "$@")
array=${array%%;*}
if ! merge=$(sbatch --parsable "${extra[@]}" --dependency="afterok:$array" \
  --kill-on-invalid-dep=yes --output="$out/logs/merge-%j.out" \
  "$here/merge.sbatch" "$panservo" "$out" "$n"); then
  scancel "$array" || true
  echo "submit-sweep.sh: the merge job was not accepted; array job $array cancelled" >&2
  exit 1
fi
merge=${merge%%;*}
echo "submit-sweep.sh: array job $array ($n tasks), merge job $merge; logs in $out/logs" >&2
echo "$array $merge"
