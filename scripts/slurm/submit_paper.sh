#!/usr/bin/env bash
# submit_paper.sh SWEEP_DIR [N_SHARDS]: queue a sharded `earol bench paper` sweep on Slurm, a
# job array of N shards (bench_paper.sbatch) and its merge (bench_merge.sbatch), which starts
# when every shard succeeded. SWEEP_DIR must be on a file system all nodes share. Prints the
# two job ids ("ARRAY_ID MERGE_ID"). Environment: EAROL_EXE, EAROL_BENCH, EAROL_SEEDS, EAROL_BENCH_ARGS
# (see bench_paper.sbatch), EAROL_MERGE_ARGS (e.g. --no-plots), EAROL_SBATCH_ARGS (e.g.
# --partition=...; given to both sbatch calls).
#   EAROL_SEEDS=1-100 scripts/slurm/submit_paper.sh /shared/sweeps/paper 20
# A failed shard K is rerun alone with the same environment:
#   sbatch --array=K --export=ALL,EAROL_SWEEP_DIR=...,EAROL_SHARDS=N scripts/slurm/bench_paper.sbatch
set -euo pipefail
if [ $# -lt 1 ] || [ $# -gt 2 ]; then echo "usage: $0 SWEEP_DIR [N_SHARDS]" >&2; exit 2; fi
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$1/slurm"
sweep=$(cd "$1" && pwd)
n=${2:-4}
case $n in '' | *[!0-9]* | 0) echo "$0: N_SHARDS must be a positive integer, got '$n'" >&2; exit 2 ;; esac
exe=${EAROL_EXE:-$(command -v earol || true)}
if [ -z "$exe" ]; then echo "$0: no earol on PATH: set EAROL_EXE" >&2; exit 2; fi
export EAROL_EXE=$exe EAROL_SWEEP_DIR=$sweep EAROL_SHARDS=$n
# shellcheck disable=SC2086
array=$(sbatch --parsable ${EAROL_SBATCH_ARGS:-} --array="1-$n" --export=ALL \
  --output="$sweep/slurm/shard-%a.out" "$here/bench_paper.sbatch")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${EAROL_SBATCH_ARGS:-} --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --export=ALL --output="$sweep/slurm/merge.out" "$here/bench_merge.sbatch")
merge=${merge%%;*}
echo "$array $merge"
