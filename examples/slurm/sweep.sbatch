#!/bin/bash
# A bondkit sweep as a Slurm array job: task K of N runs shard K/N of the sweep
# into OUT/shard-K (a requeued or resubmitted task resumes where it stopped).
#
#   sbatch --array=0-7 examples/slurm/sweep.sbatch examples/sweeps/obstacle.ron out/obstacle
#   bondkit sweep merge out/obstacle/shard-* --out out/obstacle/merged
#
# or, to merge as soon as every task has succeeded:
#
#   job=$(sbatch --parsable --array=0-7 examples/slurm/sweep.sbatch SPEC OUT)
#   sbatch --dependency=afterok:$job --wrap "bondkit sweep merge OUT/shard-* --out OUT/merged"
#
# BONDKIT names the binary when it is not on PATH (say, target/release/bondkit).
#SBATCH --job-name=bondkit-sweep
#SBATCH --cpus-per-task=2
#SBATCH --output=bondkit-sweep-%A_%a.log
set -euo pipefail
spec=${1:?usage: sbatch --array=0-N-1 sweep.sbatch SPEC OUT}
out=${2:?usage: sbatch --array=0-N-1 sweep.sbatch SPEC OUT}
: "${SLURM_ARRAY_TASK_ID:?submit with --array}"
# Shards are numbered from 0 whatever the array starts at.
k=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
n=${SLURM_ARRAY_TASK_COUNT:-$((SLURM_ARRAY_TASK_MAX - SLURM_ARRAY_TASK_MIN + 1))}
"${BONDKIT:-bondkit}" sweep "$spec" --out "$out/shard-$k" --shard "$k/$n" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}"
