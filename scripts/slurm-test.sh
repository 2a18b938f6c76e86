#!/usr/bin/env bash
# A real Slurm for the batch tests (issue 15): installs slurmctld, slurmd,
# slurm-client and munge from Debian's packages (root + apt-get), starts munge
# and a one-node Slurm on localhost (settings measured in
# shared/guide/dependency-facts.md), submits a 4-task job array over
# tests/data/batch_small.ron (48 planning attempts per item instead of 8, so
# that a task runs for seconds), kills one task mid-run, resubmits the missing
# shard with the generated resubmit script, merges, and checks the merged
# records equal a single-process run of the same manifest (timing and host
# fields aside). Shuts Slurm down at the end. Where Slurm cannot be installed
# it says so loudly and exits 0 (skipped, not passed).
# Usage: scripts/slurm-test.sh [SIMRUN]   (default: target/debug/simrun)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
simrun=$(readlink -f "${1:-target/debug/simrun}")
small=$root/tests/data/batch_small.ron
skip() { echo "grasplab: SKIPPED the Slurm test: $*" >&2; exit 0; }
[ -x "$simrun" ] || { echo "slurm-test: no simrun at $simrun" >&2; exit 1; }
command -v python3 >/dev/null || skip "python3 is needed to compare the records"
if ! command -v sbatch >/dev/null || ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "slurm-test: installing slurmctld slurmd slurm-client munge with apt-get" >&2
    export DEBIAN_FRONTEND=noninteractive
    { apt-get update -qq && apt-get install -y -qq --no-install-recommends \
        slurmctld slurmd slurm-client munge >/dev/null; } || skip "apt-get could not install Slurm"
  else
    skip "Slurm is not installed and this is not root with apt-get"
  fi
fi
[ "$(id -u)" = 0 ] || skip "the one-node Slurm needs root (SlurmUser=root)"

work=$(mktemp -d /tmp/grasplab-slurm.XXXXXX)
# The small batch with items long enough to be killed mid-run on an idle
# machine (measured: at 8 attempts a two-item task took 1.1 s and finished
# before the cancel, 1 s after it started; 48 attempts take several seconds).
manifest=$work/batch_slurm.ron
sed -e 's/attempts: 8,/attempts: 48,/' -e "s#\.\./\.\./#$root/#g" "$small" > "$manifest"
grep -q 'attempts: 48,' "$manifest" || { echo "slurm-test: could not derive $manifest from $small" >&2; exit 1; }
state=$work/state
mkdir -p "$state/spool" "$state/slurmd" "$state/log"
munged_pid=""
cleanup() {
  scontrol shutdown >/dev/null 2>&1 || true
  sleep 1
  [ -n "$munged_pid" ] && kill "$munged_pid" 2>/dev/null || true
}
trap cleanup EXIT

# munge: no systemd here, so its run folder and daemon by hand.
mkdir -p /run/munge && chown munge:munge /run/munge && chmod 0755 /run/munge
if [ ! -f /etc/munge/munge.key ]; then
  runuser -u munge -- mungekey --create >/dev/null
fi
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  runuser -u munge -- /usr/sbin/munged --origin=127.0.0.1
  sleep 0.5
fi
munged_pid=$(cat /run/munge/munged.pid 2>/dev/null || true)
munge -n | unmunge >/dev/null || skip "munge does not start here"

node=$(slurmd -C | head -1 | sed -e 's/^NodeName=[^ ]*/NodeName=localhost NodeAddr=127.0.0.1/' -e 's/ UpTime=.*//')
mkdir -p /etc/slurm
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=grasplab
SlurmctldHost=localhost
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=sched_min_interval=0,batch_sched_delay=0
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MailProg=/bin/true
ReturnToService=2
MinJobAge=600
StateSaveLocation=$state/spool
SlurmdSpoolDir=$state/slurmd
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
$node
PartitionName=main Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld
slurmd -N localhost
for _ in $(seq 1 40); do
  sinfo -h -o '%T' 2>/dev/null | grep -q idle && break
  scontrol update nodename=localhost state=resume >/dev/null 2>&1 || true
  sleep 0.5
done
sinfo -h -o '%T' | grep -q idle || { cat "$state/log/"*.log >&2; echo "slurm-test: the node never became idle" >&2; exit 1; }
echo "slurm-test: one-node Slurm up ($(sinfo -V))" >&2

# States of an array's tasks: "INDEX STATE" lines.
states() { squeue -h -j "$1" -t all -o '%K %T' 2>/dev/null || true; }
wait_done() {
  for _ in $(seq 1 1200); do
    if ! states "$1" | grep -Eq 'PENDING|RUNNING|CONFIGURING|COMPLETING'; then return 0; fi
    sleep 0.5
  done
  echo "slurm-test: job $1 did not finish" >&2; exit 1
}

out=$work/array
"$simrun" batch slurm --manifest "$manifest" --out "$out" --shards 4 --cpus 1 >&2
job=$(sbatch --parsable "$out/slurm/array.sbatch")
echo "slurm-test: submitted array job $job" >&2
# Kill task 1 as soon as it runs (its first item takes seconds).
for _ in $(seq 1 600); do
  states "$job" | grep -q '^1 RUNNING' && break
  sleep 0.2
done
sleep 1
scancel "${job}_1"
echo "slurm-test: cancelled task ${job}_1 mid-run" >&2
wait_done "$job"
states "$job" >&2
set +e
"$simrun" batch merge --manifest "$manifest" --out "$out" > "$work/merge1.txt"
code=$?
set -e
cat "$work/merge1.txt" >&2
[ "$code" = 1 ] || { echo "slurm-test: merge after the kill exited $code, expected 1 (incomplete)" >&2; exit 1; }
grep -q '^missing shards: 1$' "$work/merge1.txt" || { echo "slurm-test: merge did not list shard 1 as missing" >&2; exit 1; }
job2=$(bash "$out/slurm/resubmit.sh")
echo "slurm-test: resubmitted the missing shard as job $job2" >&2
wait_done "$job2"
"$simrun" batch merge --manifest "$manifest" --out "$out" >&2
ls "$out/slurm/logs" >&2

single=$work/single
"$simrun" batch run --manifest "$manifest" --out "$single" --shard 0/1 --threads 2 >&2
"$simrun" batch merge --manifest "$manifest" --out "$single" >&2
python3 - "$out/records.jsonl" "$single/records.jsonl" <<'PY'
import json, sys
def load(p):
    recs = [json.loads(l) for l in open(p) if l.strip()]
    for r in recs:
        for k in ("wall_s", "host", "threads"):
            r["provenance"].pop(k)
        if r.get("plan"):
            r["plan"].pop("time_s")
            for g in r["plan"]["grasps"]:
                g.pop("time_s", None)
        if r.get("validation"): r["validation"].pop("time_s")
    return recs
a, b = load(sys.argv[1]), load(sys.argv[2])
ids = [r["id"] for r in a]
assert len(ids) == len(set(ids)), "duplicated records"
assert len(a) == len(b) == 8, (len(a), len(b))
for x, y in zip(a, b):
    assert x == y, f"record {x['id']} differs between the Slurm array and one process"
print(f"slurm-test: {len(a)} merged records equal a single-process run (nothing lost, nothing duplicated)")
PY
echo "slurm-test: passed" >&2
