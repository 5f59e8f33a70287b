#!/usr/bin/env bash
# One task of a host-sim sweep on a Slurm cluster (submit with `submit`).
#
# As a task of an array job (`sbatch --array=1-N`), it runs shard
# $SLURM_ARRAY_TASK_ID of $SLURM_ARRAY_TASK_COUNT into $SWEEP_OUT/shards/K;
# with SWEEP_STEP=merge (the job that depends on the array), it merges every
# shard into $SWEEP_OUT/merged. The environment it needs:
#   HOST_SIM    the host-sim binary (on a filesystem every node sees)
#   SWEEP_GRID  the grid file
#   SWEEP_OUT   the sweep's directory
#   SWEEP_ARGS  more flags for `host-sim sweep` (--trials, --seed, --yes ...)
#SBATCH --job-name=host-sim-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail
: "${HOST_SIM:?}" "${SWEEP_GRID:?}" "${SWEEP_OUT:?}"

if [ "${SWEEP_STEP:-shard}" = merge ]; then
  shopt -s nullglob
  shards=("$SWEEP_OUT"/shards/*)
  # host-sim merge checks that every shard is there once, from one sweep.
  exec "$HOST_SIM" merge "${shards[@]}" --out "$SWEEP_OUT/merged" ${SWEEP_MERGE_ARGS:-}
fi

k="${SLURM_ARRAY_TASK_ID:?not an array task}"
n="${SLURM_ARRAY_TASK_COUNT:?not an array task}"
# shellcheck disable=SC2086
exec "$HOST_SIM" sweep --grid "$SWEEP_GRID" --shard "$k/$n" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --out "$SWEEP_OUT/shards/$k" --quiet ${SWEEP_ARGS:-}
