#!/usr/bin/env bash
# One building of an indoormap batch per task of a Slurm array job (docs/batch.md, "Slurm").
#
#   build/bin/indoormap batch buildings.yaml --out runs/ --prepare   # check the manifest; "N buildings checked"
#   sbatch --array=0-$((N-1)) batch/slurm_array.sh runs/            # task I runs building I (0-based)
#   build/bin/indoormap batch buildings.yaml --out runs/             # afterwards: reruns what failed, writes index.html
#
# Every node must see runs/, the scans and the indoormap binary at the same paths (a shared file system).
# A task whose building is done already does nothing, so the array can be submitted again after a failure;
# a failed run is retried once within its task. Each run uses the task's --cpus-per-task threads.
#
#SBATCH --job-name=indoormap
#SBATCH --cpus-per-task=4
#SBATCH --mem=16G
#SBATCH --time=02:00:00
#SBATCH --output=indoormap-%A_%a.out
set -euo pipefail

OUT=${1:?usage: sbatch --array=0-N batch/slurm_array.sh DIR  (DIR prepared by indoormap batch MANIFEST --out DIR --prepare)}
: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=0-N}"
JOBS="$OUT/.batch/jobs.json"
[ -f "$JOBS" ] || { echo "error: $JOBS: not found; run indoormap batch MANIFEST --out $OUT --prepare first" >&2; exit 1; }

# The driver and the interpreter that `indoormap batch` chose are written in the jobs file.
field() { sed -n "s/^  \"$1\": \"\(.*\)\",\{0,1\}$/\1/p" "$JOBS"; }
PYTHON=${INDOORMAP_PYTHON:-$(field python)}
DRIVER=${INDOORMAP_BATCH_DRIVER:-$(field driver)}

exec "$PYTHON" "$DRIVER" run-one "$OUT" --index "$SLURM_ARRAY_TASK_ID" --threads "${SLURM_CPUS_PER_TASK:-0}"
