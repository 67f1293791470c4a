#!/usr/bin/env bash
# The Slurm path of `bondkit sweep`, for real: a one-node Slurm cluster on this
# machine (munged, slurmctld and slurmd, with a minimal slurm.conf for it) runs
# examples/slurm/sweep.sbatch as an array job of three tasks on
# examples/sweeps/small.ron; the merged shards must equal the unsharded run, file
# for file. Installs Debian's slurm-wlm and munge when they are missing (needs
# root, as CI has). Stops the daemons it started, and only those.
#
#   bash tests/slurm/run.sh        # BONDKIT=path/to/bondkit, default target/debug/bondkit
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$PWD
bondkit=$(realpath "${BONDKIT:-${CARGO_TARGET_DIR:-target}/debug/bondkit}")
test -x "$bondkit" || { echo "no bondkit binary at $bondkit (build it first)" >&2; exit 1; }

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

work=$(mktemp -d /tmp/bondkit-slurm.XXXXXX)
mkdir -p "$work/state" "$work/spool" "$work/log"
started=()
passed=false
finish() {
    for pid in "${started[@]}"; do
        kill "$pid" 2>/dev/null || true
    done
    for pid in "${started[@]}"; do
        wait "$pid" 2>/dev/null || true
    done
    if $passed; then
        rm -rf "$work"
    else
        echo "slurm test failed; the daemons' logs are in $work/log" >&2
    fi
}
trap finish EXIT

# munge: a key if the package left none, and a daemon unless one is running.
if [ ! -s /etc/munge/munge.key ]; then
    mkdir -p /etc/munge
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
mkdir -p /var/lib/munge /var/log/munge /run/munge
chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge /run/munge
chmod 700 /etc/munge
chmod 400 /etc/munge/munge.key
if ! munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
    # It forks into the background and writes its pid, which is the one to stop.
    runuser -u munge -- /usr/sbin/munged >"$work/log/munged.out" 2>&1
    started+=("$(cat /run/munge/munged.pid)")
    for _ in $(seq 50); do
        munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.2
    done
fi

# A cluster of one node: this machine, under its own name, on ports of its own.
host=$(hostname -s)
cpus=$(nproc)
export SLURM_CONF=$work/slurm.conf
cat >"$SLURM_CONF" <<CONF
ClusterName=bondkit-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -D -i -f "$SLURM_CONF" >"$work/log/slurmctld.out" 2>&1 &
started+=($!)
slurmd -D -f "$SLURM_CONF" >"$work/log/slurmd.out" 2>&1 &
started+=($!)
for _ in $(seq 100); do
    state=$(sinfo -h -o %t 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.3
done
if [ "$state" != idle ]; then
    echo "the one-node Slurm cluster did not come up (node state: '${state:-none}')" >&2
    tail -n 20 "$work"/log/*.log >&2 || true
    exit 1
fi

# The array job (three shards of six points), waited for; then the merge.
cd "$work"
BONDKIT=$bondkit sbatch --wait --quiet --array=0-2 --cpus-per-task=1 \
    "$repo/examples/slurm/sweep.sbatch" "$repo/examples/sweeps/small.ron" "$work/out"
"$bondkit" sweep merge "$work"/out/shard-* --out "$work/merged" >/dev/null
"$bondkit" sweep "$repo/examples/sweeps/small.ron" --out "$work/whole" --jobs 1 >/dev/null
for file in results.csv results.parquet sweep.json; do
    cmp "$work/merged/$file" "$work/whole/$file"
done
rows=$(($(wc -l <"$work/merged/results.csv") - 1))
[ "$rows" -eq 6 ] || { echo "expected 6 rows, got $rows" >&2; exit 1; }
echo "slurm: 3 array tasks, merged $rows points, equal to the unsharded run"
passed=true
