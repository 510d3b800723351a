#!/bin/bash
#SBATCH --job-name=phri-users
#SBATCH --array=0-19%5            # 20 users (lines of users.txt), at most 5 at a time
#SBATCH --nodes=1
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=16
#SBATCH --time=06:00:00
#SBATCH --output=phri-user-%A_%a.log
# Many users in one job array (docs/cluster.md). Arguments after the script go to phri tune.
set -euo pipefail
shared=${PHRI_SHARED:-/shared/phri}  # users.txt, robot.yaml; the users' outputs go below it
# users.txt: one line per user: NAME PROFILE OPERATOR_YAML (from phri identify-person)
read -r name profile person < <(sed -n "$((SLURM_ARRAY_TASK_ID + 1))p" "$shared/users.txt")
out=$shared/users/$name
mkdir -p "$out"
# Tune for that person: the profile's bank with its people replaced by the identified one.
printf 'bank: {operators: ["%s"]}\nheld_out: {operators: ["%s"]}\n' "$person" "$person" \
  > "$out/person.spec.yaml"
resume=()
[ -f "$out/tuned.tuning/checkpoint.json" ] && resume=(--resume "$out/tuned.tuning")
mpirun -np "$SLURM_NTASKS" --map-by "slot:PE=$SLURM_CPUS_PER_TASK" \
  phri tune --profile "$profile" --spec "$out/person.spec.yaml" --robot "$shared/robot.yaml" \
    --threads "$SLURM_CPUS_PER_TASK" --checkpoint "$out/tuned.tuning" "${resume[@]}" \
    --out "$out/tuned.yaml" --manifest "$out/tuned.json" "$@"
