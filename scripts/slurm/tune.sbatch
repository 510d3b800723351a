#!/bin/bash
#SBATCH --job-name=phri-tune-elderly
#SBATCH --nodes=4
#SBATCH --ntasks=4                # MPI ranks (one per node)
#SBATCH --cpus-per-task=32        # threads per rank
#SBATCH --time=12:00:00
#SBATCH --output=phri-tune-%j.log
# One tuning over several nodes (docs/cluster.md). Arguments after the script go to phri tune.
set -euo pipefail
# On the shared file system: inputs (robot.yaml, spec.yaml), checkpoint, outputs.
work=${PHRI_WORK:-/shared/$USER/phri/elderly}
mkdir -p "$work"
# The checkpoint (evaluation log) goes to $work/tuned.tuning/checkpoint.json, written by rank 0
# after every evaluation. Resubmitting this same script continues from it.
resume=()
[ -f "$work/tuned.tuning/checkpoint.json" ] && resume=(--resume "$work/tuned.tuning")
mpirun -np "$SLURM_NTASKS" --map-by "node:PE=$SLURM_CPUS_PER_TASK" \
  phri tune --profile elderly --robot "$work/robot.yaml" --spec "$work/spec.yaml" \
    --threads "$SLURM_CPUS_PER_TASK" --checkpoint "$work/tuned.tuning" "${resume[@]}" \
    --progress --out "$work/tuned.yaml" --manifest "$work/tuned.json" "$@"
