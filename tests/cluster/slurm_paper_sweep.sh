#!/usr/bin/env bash
# slurm_paper_sweep.sh EXE SOURCE_DIR WORK: a one-node Slurm cluster on localhost (munged,
# slurmctld, slurmd, each with its own key, config and state in a temporary folder; nothing is
# installed and the machine's own Slurm/munge configuration is not used), the job array of
# scripts/slurm/submit_paper.sh for `earol bench paper --seeds 1-2 --quick` over 3 shards and
# its merge, compared with an unsharded run of the same seeds: results.json must be equal (it
# holds no timing fields). Every daemon started here is stopped on exit. Exit 77 (skipped) when
# Slurm or munge is not installed (scripts/setup.sh --cluster installs them).
set -u
exe=$1; src=$2; work=$3
# EAROL_CLUSTER_BENCH_ARGS="" runs the full-length experiments (the issue's check, ~2x longer).
seeds=1-2; shards=3; bench_args=${EAROL_CLUSTER_BENCH_ARGS---quick}
for tool in munged slurmctld slurmd sbatch squeue sinfo scontrol; do
  if ! command -v "$tool" >/dev/null 2>&1 && [ ! -x "/usr/sbin/$tool" ]; then
    echo "SKIP: $tool not found (Debian slurm-wlm and munge; scripts/setup.sh --cluster installs them)"
    exit 77
  fi
done
export PATH=$PATH:/usr/sbin
rm -rf "$work"; mkdir -p "$work"
t0=$(date +%s)
elapsed() { echo $(( $(date +%s) - t0 )); }

# Daemon state in a short /tmp path: munge's socket path must fit a Unix socket address.
tmp=$(mktemp -d /tmp/earol-slurm.XXXXXX)
chmod 700 "$tmp"
pids=()
ids=""
stop_daemons() {
  # Jobs still queued or running (a failed or timed-out sweep) go first, with their processes.
  if [ -n "$ids" ] && [ ${#pids[@]} -gt 0 ]; then
    # shellcheck disable=SC2086
    scancel $ids 2>/dev/null
    for _ in $(seq 1 50); do squeue -h -j "${ids// /,}" 2>/dev/null | grep -q . || break; sleep 0.2; done
  fi
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
  done
  pids=()
}
trap 'stop_daemons; rm -rf "$tmp"' EXIT
trap 'exit 1' INT TERM  # so that the EXIT trap runs when ctest stops the test
fail() {
  echo "FAIL: $*"
  for f in "$tmp"/*.log "$work"/sweep/slurm/*.out; do [ -f "$f" ] && { echo "--- $f"; tail -15 "$f"; }; done
  exit 1
}

# --- munge: its own key, socket and state ---
dd if=/dev/urandom of="$tmp/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge.key"
mkdir -m 700 "$tmp/munge"
munged --foreground --force --key-file="$tmp/munge.key" --socket="$tmp/munge/munge.sock" \
  --pid-file="$tmp/munge/munged.pid" --seed-file="$tmp/munge/munge.seed" \
  --log-file="$tmp/munged.log" >/dev/null 2>&1 &
pids+=($!)
for _ in $(seq 1 50); do [ -S "$tmp/munge/munge.sock" ] && break; sleep 0.1; done
[ -S "$tmp/munge/munge.sock" ] || fail "munged did not start"

# --- slurm.conf: one node, no cgroups, no accounting, ports picked at random ---
port=$(( 20000 + RANDOM % 20000 ))
if command -v ss >/dev/null 2>&1; then  # two free ports, if ss can tell
  for _ in $(seq 1 20); do
    ss -Htln | awk '{print $4}' | grep -qE ":($port|$(( port + 1 )))\$" || break
    port=$(( 20000 + RANDOM % 20000 ))
  done
fi
user=$(id -un)
mkdir -p "$tmp/state" "$tmp/spool"
cat > "$tmp/slurm.conf" <<CONF
ClusterName=earoltest
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=$user
SlurmdUser=$user
SlurmctldPort=$port
SlurmdPort=$(( port + 1 ))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.sock
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
PlugStackConfig=$tmp/plugstack.conf
NodeName=earolnode NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=earolnode Default=YES MaxTime=INFINITE State=UP
CONF
: > "$tmp/plugstack.conf"
export SLURM_CONF=$tmp/slurm.conf
slurmctld -D -i -f "$SLURM_CONF" >"$tmp/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N earolnode -f "$SLURM_CONF" >"$tmp/slurmd.out" 2>&1 &
pids+=($!)
state=""
for _ in $(seq 1 100); do
  state=$(sinfo -h -n earolnode -o %T 2>/dev/null)
  [ "$state" = idle ] && break
  sleep 0.3
done
[ "$state" = idle ] || fail "the node did not come up (state '$state')"
echo "cluster up after $(elapsed) s"

# --- the sharded sweep on the cluster ---
ids=$(EAROL_EXE=$exe EAROL_SEEDS=$seeds EAROL_BENCH_ARGS=$bench_args EAROL_MERGE_ARGS=--no-plots \
  "$src/scripts/slurm/submit_paper.sh" "$work/sweep" "$shards") || fail "submit_paper.sh failed"
merge_id=${ids##* }
echo "submitted: array and merge jobs $ids"
deadline=$(( $(date +%s) + 1500 ))
while squeue -h -j "${ids// /,}" 2>/dev/null | grep -q .; do
  [ "$(date +%s)" -lt "$deadline" ] || fail "the sweep did not finish within 1500 s"
  sleep 2
done
echo "sweep (3 shards + merge) done after $(elapsed) s"
[ -f "$work/sweep/report/results.json" ] || fail "merge job $merge_id wrote no results.json"
grep -q "Headline comparisons" "$work/sweep/report/report.md" || fail "the merged report.md lacks its tables"
stop_daemons  # the cluster's part is done: the rest runs on this machine alone

# --- the same seeds unsharded, on this machine ---
t1=$(date +%s)
# shellcheck disable=SC2086  # bench_args: zero or more words
"$exe" bench paper --out "$work/plain" --seeds "$seeds" $bench_args --jobs 2 --no-plots >"$work/plain.log" 2>&1 ||
  fail "the unsharded run failed (exit $?)"
echo "unsharded run: $(( $(date +%s) - t1 )) s"

# --- a shard missing: exit 2 naming its runs ---
"$exe" bench merge "$work/sweep/shard-1" "$work/sweep/shard-3" --out "$work/partial" --no-plots \
  >"$work/partial.out" 2>"$work/partial.err"
code=$?
[ "$code" = 2 ] || fail "merge without shard 2 exited $code, expected 2"
/usr/bin/python3 - "$work" <<'PY' || fail "comparison"
import json, sys
work = sys.argv[1]
sharded = json.load(open(f"{work}/sweep/report/results.json"))
plain = json.load(open(f"{work}/plain/results.json"))
# results.json holds no timing (those are in timing.json): the whole file must be equal.
timed = [k for k in plain if "time" in k or "wall" in k or "cpu" in k]
assert not timed, f"timing fields in results.json: {timed}"
diff = sorted(k for k in set(plain) | set(sharded) if plain.get(k) != sharded.get(k))
assert not diff, "merged results.json differs from the unsharded run in: " + ", ".join(diff)
assert not plain["failed_runs"], plain["failed_runs"]
m2 = json.load(open(f"{work}/sweep/shard-2/shard.json"))
err = open(f"{work}/partial.err").read()
assert len(err.strip().splitlines()) == 1, f"expected a one-line error, got {err!r}"
named = [r["name"] for r in m2["runs"]]
assert named, "shard 2 owns no runs: the missing-shard check checks nothing"
assert all(n in err for n in named) and "shard 2/3" in err, f"the error does not name shard 2's runs {named}: {err}"
owned = {k: len(json.load(open(f"{work}/sweep/shard-{k}/shard.json"))["runs"]) for k in (1, 2, 3)}
print("ok: merged results.json equals the unsharded run's;", len(plain["runs"]), "runs over shards", owned)
PY
echo "total $(elapsed) s"
