#!/usr/bin/env bash
# The Slurm test, on a real single-node Slurm (called by .ci/run; needs root): installs munge and
# Slurm when missing, starts munged, slurmctld and slurmd itself (no systemd), submits a 4-task
# array of a small sweep and its merge through scripts/slurm/submit.sh, checks the merged file
# equals a local run of the same sweep; then kills one task's fibersweep mid-run, resubmits that
# shard (it resumes) and checks the merge then succeeds and still equals the local run. Stops
# every daemon it started, by its pid file. About a minute here.
set -euo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$repo"
log() { echo "test-cluster: $*"; }

if ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
    log "installing munge and Slurm"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge > /dev/null
fi
cargo build --release --quiet -p sweep-runner
fibersweep="$repo/target/release/fibersweep"

work="$(mktemp -d /tmp/fibersweep-slurm.XXXXXX)"
started=()
stop() { # each daemon we started, by its pid file; then until they have exited (slurmctld saves its state)
    local pids=()
    for pidfile in "${started[@]}"; do
        [[ -f "$pidfile" ]] && pids+=("$(cat "$pidfile")")
    done
    started=()
    for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done
    for _ in $(seq 100); do
        local alive=0
        for pid in "${pids[@]}"; do [[ -d "/proc/$pid" && "$(cut -d' ' -f3 "/proc/$pid/stat" 2> /dev/null)" != Z ]] && alive=1; done
        [[ $alive == 0 ]] && break
        sleep 0.1
    done
}
trap stop EXIT

# munge: its run directory and key owned by munge, the daemon run as munge.
mkdir -p /run/munge && chown munge:munge /run/munge && chmod 0755 /run/munge
if [[ ! -f /etc/munge/munge.key ]]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chown munge:munge /etc/munge/munge.key && chmod 0400 /etc/munge/munge.key
if ! munge -n > /dev/null 2>&1; then
    runuser -u munge -- munged --pid-file=/run/munge/munged.pid
    started+=(/run/munge/munged.pid)
fi

host="$(hostname -s)"
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" << CONF
ClusterName=fibersweep-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
MpiDefault=none
MailProg=/bin/true
SchedulerParameters=batch_sched_delay=0
DependencyParameters=kill_invalid_depend
ReturnToService=2
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
$(slurmd -C | head -1) NodeAddr=127.0.0.1
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -f "$SLURM_CONF"
started+=("$work/slurmctld.pid")
slurmd -f "$SLURM_CONF"
started+=("$work/slurmd.pid")
for _ in $(seq 100); do
    sinfo -h -o %t 2> /dev/null | grep -q idle && break
    sleep 0.1
done
sinfo -h -o %t | grep -q idle || { log "the node did not come up"; cat "$work/slurmctld.log" "$work/slurmd.log"; exit 1; }
log "a single-node Slurm is up ($(sinfo -h -o '%P %D %t'))"

# A small sweep: 24 jobs of the paper's fiber, a second or so each on one core.
sweep="$work/sweep.toml"
printf '[fixed]\nn_beads = 15\nk1 = 0.1\nk2 = 0.1\nc0 = 0.5\nperiods = 2\nintegrator = "bs32"\n[grid]\nk_bend = [%s]\n' \
    "$(seq -s ', ' 10 33)" > "$sweep"
"$fibersweep" run "$sweep" -o "$work/local.h5" --quiet
wait_for() { # job ids: until none of them is queued or running
    while [[ -n "$(squeue -h -j "$1" -o %i 2> /dev/null)" ]]; do sleep 0.2; done
}

log "a 4-task array and its merge"
read -r _ array _ merge < <(FIBERSWEEP="$fibersweep" scripts/slurm/submit.sh "$sweep" 4 "$work/run1" | tr -d ,)
wait_for "$array,$merge"
[[ -f "$work/run1/sweep.h5" ]] || { log "no merged file"; cat "$work"/run1/*.out; exit 1; }
python3 scripts/compare_results.py "$work/run1/sweep.h5" "$work/local.h5"
python3 scripts/validate_results.py "$work/run1/sweep.h5" --complete

log "a task killed mid-run, its shard resubmitted"
read -r _ array _ merge < <(FIBERSWEEP="$fibersweep" scripts/slurm/submit.sh "$sweep" 4 "$work/run2" | tr -d ,)
journal="$work/run2/shard-2.h5.journal"
# Until shard 2 has finished a job (its journal holds a record: more than the header).
for _ in $(seq 600); do
    [[ -f "$journal" && $(stat -c %s "$journal") -gt 2000 ]] && break
    sleep 0.05
done
pid="$(pgrep -f -- "-o $work/run2/shard-2.h5" || true)"
[[ -n "$pid" ]] || { log "shard 2 was not running to be killed"; exit 1; }
kill -9 $pid
wait_for "$array,$merge"
[[ ! -f "$work/run2/sweep.h5" ]] || { log "the merge ran although a shard died"; exit 1; }
status="$("$fibersweep" status "$work/run2/shard-2.h5")"
log "after the kill: $(echo "$status" | sed -n 2p)"
read -r _ array _ merge < <(FIBERSWEEP="$fibersweep" scripts/slurm/submit.sh --task 2 "$sweep" 4 "$work/run2" | tr -d ,)
wait_for "$array,$merge"
grep -q "resuming:" "$work"/run2/fibersweep-"$array"_2.out || { log "the resubmitted shard did not resume"; cat "$work"/run2/*.out; exit 1; }
log "resubmitted: $(grep resuming: "$work"/run2/fibersweep-"$array"_2.out)"
python3 scripts/compare_results.py "$work/run2/sweep.h5" "$work/local.h5"
"$fibersweep" status "$work/run2/sweep.h5" | tail -1
stop
log "passed"
rm -rf "$work"
