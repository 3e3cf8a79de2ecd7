#!/usr/bin/env bash
# Example: a 1200-frame turntable as a Slurm job array of 16 tasks, each one slice, all
# writing into one folder on a file system every node mounts. Adjust the #SBATCH lines to
# your cluster. Submit from the repository root (Slurm does not make the log folder):
#
#   mkdir -p logs && sbatch scripts/farm/slurm-turntable.sbatch
#
# A task that died (node lost, time limit) is resumed by submitting its index again, or the
# whole array: frames already written are skipped.
#   sbatch --array=5 scripts/farm/slurm-turntable.sbatch
#SBATCH --job-name=speculum-turntable
#SBATCH --array=0-15
#SBATCH --cpus-per-task=8
#SBATCH --mem=4G
#SBATCH --time=01:00:00
#SBATCH --output=logs/turntable-%A_%a.out
#SBATCH --requeue
set -euo pipefail

FRAMES=${FRAMES:-1200}
OUT=${OUT:-$PWD/frames}
# The number of slices is the array's size, so --array=5 alone reruns slice 5 of 16.
COUNT=${COUNT:-16}

scripts/farm/render-slice.sh "$SLURM_ARRAY_TASK_ID" "$COUNT" "$FRAMES" "$OUT" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --size 1920x1080 scenes/glass.toml
