#!/usr/bin/env bash
# One task of a sharded `earol bench paper` sweep (or `bench tracking`: EAROL_BENCH=tracking,
# EAROL_BENCH_ARGS="--world maze"): task K of the job array runs shard K/N into
# SWEEP_DIR/shard-K (its runs and shard.json). Submitted by submit_paper.sh, which also queues
# bench_merge.sbatch after the whole array. Environment (exported by submit_paper.sh):
#   EAROL_EXE         the earol executable (default: earol on PATH)
#   EAROL_SWEEP_DIR   the sweep's folder, shared by the nodes
#   EAROL_SHARDS      N, the number of array tasks
#   EAROL_BENCH       paper (default) or tracking
#   EAROL_SEEDS       seeds of the sweep (default 1-10)
#   EAROL_BENCH_ARGS  further options of `earol bench paper` (e.g. --quick), the same for all
#                     shards: the merge refuses shards of different options
#SBATCH --job-name=earol-paper
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?submit as a job array: sbatch --array=1-N (see submit_paper.sh)}"
: "${EAROL_SWEEP_DIR:?EAROL_SWEEP_DIR is not set}"
: "${EAROL_SHARDS:?EAROL_SHARDS is not set}"
k=$SLURM_ARRAY_TASK_ID
bench=${EAROL_BENCH:-paper}
plots=()
if [ "$bench" = paper ]; then plots=(--no-plots); fi  # the merge draws the figures
# --reuse: a shard rerun after a failure (sbatch --array=K) keeps its completed runs.
# shellcheck disable=SC2086
exec "${EAROL_EXE:-earol}" bench "$bench" --seeds "${EAROL_SEEDS:-1-10}" ${EAROL_BENCH_ARGS:-} \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" "${plots[@]}" --reuse --shard "$k/$EAROL_SHARDS" \
  --out "$EAROL_SWEEP_DIR/shard-$k"
