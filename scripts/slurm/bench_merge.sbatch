#!/usr/bin/env bash
# The merge of a sharded `earol bench paper|tracking` sweep (queued by submit_paper.sh to start after
# every task of the array succeeded): SWEEP_DIR/shard-1..N → SWEEP_DIR/report (results.json,
# report.md, figures). Shards without a manifest are left out, so that the merge names the
# runs they miss (exit 2).
#SBATCH --job-name=earol-paper-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${EAROL_SWEEP_DIR:?EAROL_SWEEP_DIR is not set}"
: "${EAROL_SHARDS:?EAROL_SHARDS is not set}"
dirs=()
for k in $(seq 1 "$EAROL_SHARDS"); do
  if [ -f "$EAROL_SWEEP_DIR/shard-$k/shard.json" ]; then dirs+=("$EAROL_SWEEP_DIR/shard-$k"); fi
done
if [ ${#dirs[@]} = 0 ]; then echo "bench_merge: no shard of $EAROL_SWEEP_DIR finished" >&2; exit 2; fi
# shellcheck disable=SC2086
exec "${EAROL_EXE:-earol}" bench merge "${dirs[@]}" --out "$EAROL_SWEEP_DIR/report" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" ${EAROL_MERGE_ARGS:-}
