#!/usr/bin/env bash
# A sweep's emitted Slurm array run on a real single-node Slurm (Debian's slurm-wlm and munge),
# started here and torn down on every exit: its merged trials.csv must equal the local sweep's
# byte for byte.
#   sweep_on_slurm.sh RATSIM SCENARIO DIR [DURATION_S]
# DIR (a build folder) holds the private cluster (munge key and socket, slurm.conf, state, spool,
# logs) and the sweeps. Every process the test starts carries RATSIM_SLURM_CLUSTER=DIR in its
# environment; the cleanup ends exactly those, also ones left by an earlier run that was killed.
set -euo pipefail

if [ $# -lt 3 ]; then
  echo "usage: $0 RATSIM SCENARIO DIR [DURATION_S]" >&2
  exit 2
fi
ratsim=$1
scenario=$2
duration_s=${4:-12}
# Three trials of the template threshold: more than one array task, each a short replay.
param=templates.default_threshold=0.03,0.05,0.07

# The daemons live in /usr/sbin, often not on a user's PATH.
export PATH="$PATH:/usr/sbin:/sbin"
missing=()
for tool in munged mungekey slurmctld slurmd sbatch sinfo squeue scancel; do
  command -v "$tool" > /dev/null || missing+=("$tool")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "slurm.sweep needs ${missing[*]}: run ./setup.sh (it installs Debian's slurm-wlm and munge)" \
       "or configure with -DRATSIM_SLURM_TESTS=OFF" >&2
  exit 1
fi

# Run on a real cluster's login node or inside a job, the user's Slurm settings (SBATCH_PARTITION,
# SLURM_CONF, ...) would reach this cluster's commands.
while read -r var; do
  unset "$var"
done < <(compgen -e | grep -E '^(SBATCH|SLURM)_' || true)

mkdir -p "$3"
dir=$(cd "$3" && pwd)
marker="RATSIM_SLURM_CLUSTER=$dir"
conf=$dir/slurm.conf

# PIDs of this cluster's processes: those whose environment holds the marker (the daemons, the
# job tasks) and those holding a file of DIR/log open (slurmstepd, which starts with an empty
# environment, writes to slurmd's log).
cluster_pids() {
  {
    grep -lzxF "$marker" /proc/[0-9]*/environ 2> /dev/null | sed -n 's|^/proc/\([0-9]*\)/environ$|\1|p'
    find /proc/[0-9]*/fd -maxdepth 1 -lname "$dir/log/*" 2> /dev/null | cut -d/ -f3
  } | sort -u | grep -vx "$$" || true
}

# Those of cluster_pids whose command is (is NAME) or is not (not NAME) NAME.
cluster_pids_whose() {
  local pid comm
  for pid in $(cluster_pids); do
    comm=$(cat "/proc/$pid/comm" 2> /dev/null) || continue
    if [ "$1" = is ]; then
      [ "$comm" = "$2" ] && echo "$pid"
    else
      [ "$comm" != "$2" ] && echo "$pid"
    fi
  done
  return 0
}

# SIGTERM to the PIDs the command "$@" lists, SIGKILL to those it still lists 10 s later.
end_processes() {
  local pids
  pids=$("$@")
  [ -z "$pids" ] && return 0
  # shellcheck disable=SC2086
  kill -TERM $pids 2> /dev/null || true
  for _ in $(seq 100); do
    pids=$("$@")
    [ -z "$pids" ] && return 0
    sleep 0.1
  done
  echo "slurm.sweep: killing what did not stop: $pids" >&2
  # shellcheck disable=SC2086
  kill -KILL $pids 2> /dev/null || true
}

# Ends this cluster. The jobs first, while the daemons still run (a slurmstepd whose slurmctld is
# gone waits for it forever), then everything but munged, then munged, which the others need to
# authenticate to the end.
stop_cluster() {
  [ -n "$(cluster_pids)" ] || return 0
  if [ -f "$conf" ]; then
    SLURM_CONF=$conf timeout 10 scancel --quiet --user="$(id -un)" > /dev/null 2>&1 || true
    local queue
    for _ in $(seq 100); do
      queue=$(SLURM_CONF=$conf timeout 5 squeue -h 2> /dev/null) || break
      [ -z "$queue" ] && [ -z "$(cluster_pids_whose is slurmstepd)" ] && break
      sleep 0.2
    done
  fi
  end_processes cluster_pids_whose not munged
  end_processes cluster_pids
}

fail() {
  echo "slurm.sweep: $*" >&2
  for log in "$dir"/log/*.log "$dir"/array/slurm-*.log; do
    [ -f "$log" ] && { echo "--- tail of $log" >&2; tail -n 20 "$log" >&2; }
  done
  exit 1
}

# Runs a command in folder $1, marked, in the background: a signal to this script then ends the
# test at once (bash defers traps while a foreground command runs) and the cleanup ends the step.
step_in() {
  local folder=$1
  shift
  (cd "$folder" && exec env "$marker" "$@") &
  wait $!
}

trap stop_cluster EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
trap 'exit 129' HUP
trap 'exit 141' PIPE

stop_cluster  # what an earlier, killed run left behind
# The test's own deadline, below ctest's TIMEOUT (400 s), so that a hung step still ends in the
# cleanup rather than in ctest's SIGKILL. Marked: the cleanup ends the timer too.
# shellcheck disable=SC2016  # expanded by the inner bash
env "$marker" bash -c 'sleep "$1" && echo "slurm.sweep: over $1 s, stopping" >&2 && kill -TERM "$2"' \
  _ "${RATSIM_SLURM_TEST_DEADLINE_S:-300}" "$$" &
rm -rf "$dir"/munge "$dir"/state "$dir"/spool "$dir"/log "$dir"/recording "$dir"/local "$dir"/array \
       "$dir"/submit "$conf"
mkdir -p "$dir"/munge "$dir"/state "$dir"/spool "$dir"/log "$dir"/submit
# munged wants its socket folder searchable by all and writable by its owner alone.
chmod 755 "$dir"/munge

# Two free TCP ports for slurmctld and slurmd (a system Slurm may hold the default 6817/6818).
port_free() { ! (exec 3<> "/dev/tcp/127.0.0.1/$1") 2> /dev/null; }
ctld_port=0
for _ in $(seq 50); do
  p=$((20000 + RANDOM % 20000))
  if port_free "$p" && port_free $((p + 1)); then
    ctld_port=$p
    break
  fi
done
[ "$ctld_port" -ne 0 ] || fail "found no two free TCP ports"

host=$(hostname -s)
user=$(id -un)
# The node as slurmd sees it (CPUs, sockets, cores, threads, RealMemory), so it registers idle.
node=$(slurmd -C | head -n 1 | sed 's/^NodeName=[^ ]* //')
[ -n "$node" ] || fail "slurmd -C printed no node description"

mungekey --create --keyfile="$dir/munge/munge.key" > /dev/null
cat > "$conf" << EOF
# Private single-node cluster of the slurm.sweep test (tests/slurm/sweep_on_slurm.sh).
ClusterName=ratsim-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$((ctld_port + 1))
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/state/slurmctld.pid
SlurmdPidFile=$dir/spool/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 $node State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

env "$marker" munged --foreground --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munge/munged.pid" --seed-file="$dir/munge/munged.seed" \
    --log-file="$dir/log/munged.log" > "$dir/log/munged.out" 2>&1 &
for _ in $(seq 100); do
  [ -S "$dir/munge/munge.socket" ] && break
  sleep 0.1
done
[ -S "$dir/munge/munge.socket" ] || fail "munged did not open its socket"

env "$marker" SLURM_CONF="$conf" slurmctld -D -c -f "$conf" > "$dir/log/slurmctld.out" 2>&1 &
env "$marker" SLURM_CONF="$conf" slurmd -D -f "$conf" -N "$host" > "$dir/log/slurmd.out" 2>&1 &
export SLURM_CONF=$conf
state=""
for _ in $(seq 300); do
  state=$(sinfo -h -N -o %t 2> /dev/null || true)
  [ "$state" = "idle" ] && break
  sleep 0.2
done
[ "$state" = "idle" ] || fail "node $host not idle after 60 s (sinfo: '${state}')"
echo "slurm.sweep: cluster up after ${SECONDS} s (node $host: $node; ports $ctld_port, $((ctld_port + 1)))"

# One recording for both sweeps; the local sweep runs the trials in this process.
step_in "$dir" "$ratsim" record "$scenario" --duration "$duration_s" --out recording --quiet > /dev/null ||
  fail "ratsim record failed"
step_in "$dir" "$ratsim" sweep "$scenario" --recording recording --param "$param" --out local --quiet > /dev/null ||
  fail "local ratsim sweep failed"
echo "slurm.sweep: recording and local sweep done at ${SECONDS} s"
# Emitted with a relative --out and submitted from another folder: nothing may depend on where
# ratsim or sbatch ran.
step_in "$dir" "$ratsim" sweep "$scenario" --recording recording --param "$param" --out array --emit slurm \
  --quiet > /dev/null || fail "ratsim sweep --emit slurm failed"
script=$dir/array/sweep.slurm
[ -f "$script" ] || fail "no $script"
step_in "$dir/submit" timeout 150 sbatch --wait --quiet "$script" ||
  fail "the array job failed or timed out (task logs: $dir/array/slurm-*.log)"
echo "slurm.sweep: array job done at ${SECONDS} s"
tasks=$(find "$dir/array" -maxdepth 1 -name 'slurm-*.log' | wc -l)
[ "$tasks" -eq 3 ] || fail "expected 3 task logs, found $tasks"

# The merge command the script names, run as a user would, from yet another folder.
merge=$(sed -n 's/^# When every task is done: //p' "$script")
[ -n "$merge" ] || fail "$script names no merge command"
step_in "$dir/submit" bash -c "$merge" > /dev/null || fail "merge failed: $merge"
cmp "$dir/local/trials.csv" "$dir/array/trials.csv" ||
  fail "trials.csv of the Slurm array differs from the local sweep's"
for trial in "$dir"/local/trials/*/; do
  name=$(basename "$trial")
  cmp "$trial/metrics.json" "$dir/array/trials/$name/metrics.json" || fail "trial $name: metrics.json differs"
done
echo "slurm.sweep: 3 array tasks on Slurm merged to the local sweep's trials.csv byte for byte (${SECONDS} s)"
