#!/usr/bin/env bash
# Tools.SlurmSweep: tools/slurm/submit-sweep.sh on a real one-node Slurm cluster. Starts munged,
# slurmctld and slurmd on 127.0.0.1 under a temporary folder (free ports, never 6817/6818),
# submits a 4-task array sweep and its merge job, waits for the merge, compares the merged
# files' bytes with one local unsharded run, and stops the daemons it started whatever happens.
# Usage: test_slurm_sweep.sh PANSERVO SOURCE_DIR
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 PANSERVO SOURCE_DIR" >&2; exit 2; }
panservo=$1 src=$2
scene=$src/tests/scenes/model_example.toml
sweep_args=(--scene "$scene" --grid controller.k1=1:4:4 --starts 2)
PATH=$PATH:/usr/sbin:/sbin
# A scheduler around ctest must not leak into this cluster or into the unsharded run.
while read -r v; do unset "$v"; done < <(compgen -e | grep -E '^(SLURM|SBATCH|SALLOC|SRUN)_' || true)

for b in munged mungekey munge unmunge slurmctld slurmd sbatch scontrol sinfo squeue scancel; do
  command -v "$b" >/dev/null || {
    echo "FAIL: $b not found: run ./dev.sh test, which installs slurm-wlm and munge" >&2
    exit 1
  }
done

now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }
# wait_for SECONDS WHAT CMD...: run CMD every 0.2 s until it succeeds; fail after SECONDS, or
# as soon as a daemon this test started has exited.
wait_for() {
  local end what=$2
  end=$(awk -v t="$(now)" -v s="$1" 'BEGIN { printf "%.0f", t + s }')
  shift 2
  until "$@" >/dev/null 2>&1; do
    if [ "$(date +%s)" -ge "$end" ]; then echo "FAIL: timeout waiting for $what" >&2; return 1; fi
    for d in "munged:$MUNGE_PID" "slurmctld:$CTLD_PID" "slurmd:$SLURMD_PID"; do
      if [ -n "${d#*:}" ] && ! kill -0 "${d#*:}" 2>/dev/null; then
        echo "FAIL: ${d%%:*} exited while waiting for $what" >&2
        return 1
      fi
    done
    sleep 0.2
  done
}
# A port nothing listens on, from 20000-29999 (never 6817/6818).
free_port() {
  local p
  for _ in $(seq 50); do
    p=$((20000 + RANDOM % 10000))
    [ "$p" != "${1:-}" ] && ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null && { echo "$p"; return; }
  done
  echo "FAIL: no free port" >&2
  return 1
}

R=$(mktemp -d "${TMPDIR:-/tmp}/panservo-slurm.XXXXXX")
MUNGE_PID='' CTLD_PID='' SLURMD_PID='' ok=0 t0=$(now) t_stop=''
cleanup() {
  set +e
  t_stop=$(now)
  if [ -n "$CTLD_PID" ] && kill -0 "$CTLD_PID" 2>/dev/null; then
    # Jobs still there (a failure): cancel them so that no slurmstepd outlives the test.
    local jobs
    mapfile -t jobs < <(squeue -h -o %A 2>/dev/null | sort -u)
    [ ${#jobs[@]} -gt 0 ] && scancel --quiet "${jobs[@]}" 2>/dev/null
    for _ in $(seq 50); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  # Until the jobs' slurmstepd have gone (each keeps a folder in the spool while it runs).
  if [ -n "$SLURMD_PID" ] && kill -0 "$SLURMD_PID" 2>/dev/null; then
    for _ in $(seq 50); do compgen -G "$R/spool/job*" >/dev/null || break; sleep 0.2; done
  fi
  # Only the PIDs this test started: TERM, up to 10 s, then KILL.
  for p in $SLURMD_PID $CTLD_PID $MUNGE_PID; do kill "$p" 2>/dev/null; done
  for p in $SLURMD_PID $CTLD_PID $MUNGE_PID; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.2; done
    kill -KILL "$p" 2>/dev/null
  done
  wait 2>/dev/null
  [ -n "$t_stop" ] && echo "stop: $(since "$t_stop") s; whole test: $(since "$t0") s"
  if [ "$ok" = 1 ]; then
    rm -rf "$R"
  else
    for f in "$R"/log/slurm* "$R"/sweep/logs/*; do
      [ -s "$f" ] && { echo "--- $f (last lines)"; tail -n 10 "$f"; }
    done >&2
    echo "left for inspection: $R" >&2
  fi
}
trap cleanup EXIT
trap 'echo "FAIL: interrupted" >&2; exit 130' INT TERM

H=$(hostname -s)
CTLD_PORT=$(free_port)
SLURMD_PORT=$(free_port "$CTLD_PORT")
export SLURM_CONF=$R/slurm.conf
mkdir -p "$R"/{munge,state,spool,log}
chmod 755 "$R" "$R/munge" # munged wants its socket's folder searchable
mungekey -c -k "$R/munge/munge.key"
cat >"$SLURM_CONF" <<CONF
ClusterName=panservotest
SlurmctldHost=$H(127.0.0.1)
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$R/munge/munge.socket
StateSaveLocation=$R/state
SlurmdSpoolDir=$R/spool
SlurmctldPidFile=$R/slurmctld.pid
SlurmdPidFile=$R/slurmd.pid
SlurmctldLogFile=$R/log/slurmctld.log
SlurmdLogFile=$R/log/slurmd.log
MailProg=/bin/true
SchedulerParameters=batch_sched_delay=0
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=$H NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=$H Default=YES MaxTime=INFINITE State=UP
CONF

# 1. Start-up: munged, then slurmctld (until scontrol ping answers), then slurmd (until idle).
t_up=$(now)
munged -F -S "$R/munge/munge.socket" --key-file="$R/munge/munge.key" \
  --pid-file="$R/munge/munged.pid" --seed-file="$R/munge/munged.seed" \
  --log-file="$R/log/munged.log" 2>"$R/log/munged.err" &
MUNGE_PID=$!
munge_ok() { munge -n -S "$R/munge/munge.socket" | unmunge -S "$R/munge/munge.socket"; }
wait_for 20 "munged" munge_ok
slurmctld -D -f "$SLURM_CONF" >"$R/log/slurmctld.out" 2>&1 &
CTLD_PID=$!
wait_for 30 "slurmctld (scontrol ping, port $CTLD_PORT)" scontrol ping
slurmd -D -f "$SLURM_CONF" >"$R/log/slurmd.out" 2>&1 &
SLURMD_PID=$!
node_idle() { [ "$(sinfo -h -N -n "$H" -o %t)" = idle ]; }
wait_for 30 "node $H idle (slurmd, port $SLURMD_PORT)" node_idle
echo "start-up: $(since "$t_up") s"

# The reference while the cluster is up: one local unsharded run.
t=$(now)
"$panservo" sweep "${sweep_args[@]}" --out "$R/local" >/dev/null
echo "local unsharded run: $(since "$t") s"

# 2. The array, 4 tasks, through tools/slurm.
t1=$(now)
read -r array merge < <(cd "$R" && "$src/tools/slurm/submit-sweep.sh" --panservo "$panservo" 4 \
  "$R/sweep" "${sweep_args[@]}")
[ -n "$merge" ] || { echo "FAIL: submit-sweep.sh printed no job ids" >&2; exit 1; }
# job_states JOB: the states of JOB's tasks, one a line, while slurmctld remembers them.
job_states() { scontrol show job -o "$1" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p'; }
# job_done JOB: every task of JOB has ended (any state but pending, running, completing...).
job_done() {
  local s
  s=$(job_states "$1") && [ -n "$s" ] &&
    ! grep -qvE '^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED)$' <<<"$s"
}
wait_for 90 "array job $array" job_done "$array"
echo "array ($array, 4 tasks): $(since "$t1") s"
if grep -qv '^COMPLETED$' < <(job_states "$array"); then
  echo "FAIL: array job $array: $(job_states "$array" | sort | uniq -c | tr -s ' \n' ' ')" >&2
  exit 1
fi
for k in 0 1 2 3; do
  grep -qx 'shard = '$k "$R/sweep/shard_$k/sweep.txt" || { echo "FAIL: shard_$k/sweep.txt" >&2; exit 1; }
done

# 3. The merge job, which waited for the array (afterok).
t2=$(now)
wait_for 60 "merge job $merge" job_done "$merge"
echo "merge ($merge): $(since "$t2") s after the array"
[ "$(job_states "$merge")" = COMPLETED ] || { echo "FAIL: merge job $merge: $(job_states "$merge")" >&2; exit 1; }

for f in sweep.txt runs.csv cells.csv; do
  cmp "$R/local/$f" "$R/sweep/$f" || { echo "FAIL: merged $f differs from the unsharded run's" >&2; exit 1; }
done
echo "merged sweep.txt, runs.csv, cells.csv: the same bytes as the unsharded run ($(($(wc -l <"$R/local/runs.csv") - 1)) runs)"
ok=1
