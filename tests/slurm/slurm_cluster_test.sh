#!/usr/bin/env bash
# The Slurm scripts of scripts/slurm/ under a real single-node Slurm cluster on localhost.
#
#   tests/slurm/slurm_cluster_test.sh SCREWPROP_BINARY
#
# Starts munged, slurmctld and slurmd in the foreground with all their state (configuration, spool, logs,
# munge key and socket) in a temporary folder, and stops them by process id on exit. Then, from the
# repository root:
#   1. a quick manifest as a 4-task array plus the merge job (afterany, as scripts/slurm/ says): the merged results.csv must equal
#      that of one unsharded run byte for byte;
#   2. a slower manifest whose array task 2 is cancelled mid-run, then resubmitted alone (it resumes), then
#      merged: the same byte equality.
# Exit code 77 (skipped) when the Slurm or munge programs are missing; scripts/setup-deps installs them.
set -euo pipefail

bin=${1:?usage: slurm_cluster_test.sh SCREWPROP_BINARY}
[ -x "$bin" ] || { echo "slurm test: $bin is not a program" >&2; exit 1; }
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
repo=$(cd "$(dirname "$0")/../.." && pwd)
time_limit=${SCREWPROP_SLURM_TEST_LIMIT:-240}  # seconds for everything; ctest's TIMEOUT is larger, so that the clean-up always runs

PATH=$PATH:/usr/sbin
for p in munged slurmctld slurmd sbatch scontrol scancel squeue; do
  if ! command -v "$p" >/dev/null; then
    echo "SKIPPED: $p not found; install Debian's slurm-wlm and munge (scripts/setup-deps does)"
    exit 77
  fi
done

tmp=$(mktemp -d "${TMPDIR:-/tmp}/screwprop-slurm.XXXXXX")
pids=()
stop_daemons() {  # no job left running under slurmd, then SIGTERM, then SIGKILL after 10 s
  if [ -n "${SLURM_CONF:-}" ] && [ ${#pids[@]} -ge 3 ]; then
    [ -s "$tmp/jobs" ] && scancel --quiet $(cat "$tmp/jobs") 2>/dev/null || true
    for _ in $(seq 50); do
      [ -z "$(squeue --noheader 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for _ in $(seq 100); do
    local alive=0
    for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [ "$alive" = 0 ] && break
    sleep 0.1
  done
  for pid in "${pids[@]}"; do kill -9 "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
}
cleanup() {
  local rc=$?
  kill "$watchdog" 2>/dev/null || true
  stop_daemons
  if [ "$rc" -ne 0 ]; then
    for daemon in slurmctld slurmd munged; do  # the log file, or what the daemon said before it had one
      log=$tmp/log/$daemon.log
      [ -s "$log" ] || log=$tmp/log/$daemon.stderr
      [ -s "$log" ] || continue
      echo "---- tail of $(basename "$log")"
      tail -n 30 "$log"
    done
    for out in "$tmp"/out/*.out; do
      [ -e "$out" ] || continue
      echo "---- $(basename "$out")"
      tail -n 4 "$out"
    done
    echo "slurm test: FAILED (exit code $rc)"
  fi
  rm -rf "$tmp"
  exit "$rc"
}
fail() {
  echo "slurm test: $*" >&2
  exit 1
}
trap cleanup EXIT
trap 'exit 130' INT TERM
trap 'fail "time limit of $time_limit s reached"' USR1
(
  trap 'kill "$sleeper" 2>/dev/null; exit 0' TERM
  sleep "$time_limit" &
  sleeper=$!
  wait "$sleeper" && kill -USR1 $$
) &
watchdog=$!

# A TCP port nothing listens on, so that clusters of several developers or runs do not collide.
free_port() {
  local p
  for _ in $(seq 100); do
    p=$((20000 + RANDOM % 40000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
      echo "$p"
      return
    fi
  done
  fail "no free TCP port found"
}

# ---- munge: its own key, socket, pid and log in the temporary folder
mkdir -p "$tmp"/munge "$tmp"/log "$tmp"/ctld "$tmp"/spool "$tmp"/out
chmod 0755 "$tmp" "$tmp/munge"  # clients must reach the socket
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$tmp/munge/munge.key"
socket=$tmp/munge/munge.socket
munged -F --force --key-file="$tmp/munge/munge.key" --socket="$socket" --pid-file="$tmp/munge/munged.pid" \
  --seed-file="$tmp/munge/munged.seed" --log-file="$tmp/log/munged.log" 2>"$tmp/log/munged.stderr" &
pids+=($!)
for _ in $(seq 100); do
  [ -S "$socket" ] && break
  sleep 0.1
done
[ -S "$socket" ] || fail "munged did not create its socket"

# ---- slurm.conf: one node, localhost, with the CPUs and memory slurmd detects
ctld_port=$(free_port)
slurmd_port=$(free_port)
[ "$ctld_port" != "$slurmd_port" ] || slurmd_port=$((ctld_port + 1))
node=$(slurmd -C | head -n 1 | sed 's/^NodeName=[^ ]*/NodeName=localhost/')
export SLURM_CONF=$tmp/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=screwproptest
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$tmp/ctld
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
MailProg=/bin/true
KillWait=10
$node
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -f "$SLURM_CONF" >"$tmp/log/slurmctld.stderr" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$tmp/log/slurmd.stderr" 2>&1 &
pids+=($!)
for _ in $(seq 300); do
  state=$(scontrol show node localhost 2>/dev/null | sed -n 's/.*State=\([A-Z+]*\).*/\1/p' || true)
  [ "$state" = IDLE ] && break
  sleep 0.1
done
[ "${state:-}" = IDLE ] || fail "the node did not come up (state '${state:-none}')"

# ---- helpers
job_state() {  # JOBID: the state of a job, or of each task of an array ("" once Slurm forgot it)
  scontrol show job "$1" 2>/dev/null | sed -n 's/^ *JobState=\([A-Z_]*\).*/\1/p' || true
}
wait_for() {  # JOBID SECONDS: until the job (every task of an array) has ended; its final states on stdout
  local deadline=$((SECONDS + $2)) states
  while :; do
    states=$(job_state "$1")
    if [ -n "$states" ] && ! grep -qvE '^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|PREEMPTED|BOOT_FAIL|DEADLINE)$' <<<"$states"; then
      echo "$states" | sort | uniq -c | tr '\n' ' '
      return
    fi
    [ "$SECONDS" -lt "$deadline" ] || {
      scontrol show job "$1" >&2 || true
      fail "job $1 still not done after $2 s"
    }
    sleep 0.2
  done
}
expect_completed() {  # JOBID SECONDS
  local states
  states=$(wait_for "$1" "$2")
  grep -qvE '^ *[0-9]+ COMPLETED $' <<<"$states" && fail "job $1 ended as: $states"
  true
}
submit() {  # sbatch arguments: the job id (also kept in $tmp/jobs, for the clean-up)
  local id
  id=$(sbatch --parsable --chdir="$repo" --cpus-per-task=1 "$@" | cut -d ';' -f 1)
  echo "$id" >>"$tmp/jobs"
  echo "$id"
}
export SCREWPROP_BIN=$bin
cd "$repo"

# ---- 1. a 4-task array and its merge against one unsharded run
t0=$SECONDS
manifest=tests/slurm/data/quick.batch.yaml
"$bin" batch "$manifest" -j 2 --quiet --out "$tmp/quick-reference" >/dev/null
array=$(submit --array=1-4 --output="$tmp/out/quick-%A_%a.out" scripts/slurm/screwprop-array.sbatch "$manifest" "$tmp/quick-shards")
merge=$(submit --dependency=afterany:"$array" --output="$tmp/out/quick-merge-%j.out" \
  scripts/slurm/screwprop-merge.sbatch "$tmp/quick-shards" "$tmp/quick-merged")
expect_completed "$array" 60
expect_completed "$merge" 60
cmp "$tmp/quick-reference/results.csv" "$tmp/quick-merged/results.csv" || fail "quick: merged results.csv differs from the unsharded one"
echo "slurm test: a 4-task array and its merge equal the unsharded run ($(($(wc -l <"$tmp/quick-merged/results.csv") - 1)) cases, $((SECONDS - t0)) s)"

# ---- 2. task 2 cancelled mid-run, resubmitted alone (it resumes), then merged
t0=$SECONDS
manifest=tests/slurm/data/slow.batch.yaml
shards=$tmp/slow-shards
"$bin" batch "$manifest" -j 2 --quiet --out "$tmp/slow-reference" >/dev/null
total=$(($(wc -l <"$tmp/slow-reference/results.csv") - 1))
array=$(submit --array=1-4 --output="$tmp/out/slow-%A_%a.out" scripts/slurm/screwprop-array.sbatch "$manifest" "$shards")
deadline=$((SECONDS + 60))
records() { cat "$1"/journal/*.jsonl 2>/dev/null | grep -c '^{"index":' || true; }
until [ "$(job_state "${array}_2")" = RUNNING ] && [ "$(records "$shards/shard-2")" -gt 0 ]; do
  [ "$SECONDS" -lt "$deadline" ] || fail "array task 2 finished no case in 60 s"
  sleep 0.05
done
scancel "${array}_2"
states=$(wait_for "$array" 90)
[ "$(job_state "${array}_2")" = CANCELLED ] || fail "array task 2 was not cancelled: $(job_state "${array}_2")"
grep -qE '^ *3 COMPLETED  *1 CANCELLED $|^ *1 CANCELLED  *3 COMPLETED $' <<<"$states" || fail "slow array ended as: $states"
done_before=$(records "$shards/shard-2")
[ "$done_before" -lt $((total / 4)) ] || fail "array task 2 finished all its cases before it was cancelled"
grep -q '"interrupted": true' "$shards/shard-2/summary.json" || fail "the cancelled task did not stop cleanly on SIGTERM"
again=$(submit --array=2 --output="$tmp/out/slow-resubmitted-%A_%a.out" scripts/slurm/screwprop-array.sbatch "$manifest" "$shards" 4)
merge=$(submit --dependency=afterany:"$again" --output="$tmp/out/slow-merge-%j.out" \
  scripts/slurm/screwprop-merge.sbatch "$shards" "$tmp/slow-merged")
expect_completed "$again" 60
expect_completed "$merge" 60
grep -q "($done_before already done)" "$tmp"/out/slow-resubmitted-*.out || fail "the resubmitted task did not resume"
cmp "$tmp/slow-reference/results.csv" "$tmp/slow-merged/results.csv" || fail "slow: merged results.csv differs from the unsharded one"
echo "slurm test: task 2 cancelled after $done_before of $((total / 4)) cases, resumed, merged: equal to the unsharded run ($total cases, $((SECONDS - t0)) s)"
