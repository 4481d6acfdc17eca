#!/usr/bin/env bash
# A Slurm job array over an hdgltf batch manifest: each array task runs the jobs of its shard
# (hdgltf batch --shard slurm reads SLURM_ARRAY_TASK_ID/_MIN/_STEP/_COUNT), skipping those
# already done, so re-submitting after a failure or a cancelled task does only what is missing.
#   sbatch --array=0-7 testenv/slurm/render-array.sbatch HDGLTF MANIFEST [more batch options]
# Each task writes its report beside the manifest: report-<array job>_<task>.json.
#SBATCH --job-name=hdgltf-batch
#SBATCH --cpus-per-task=1
#SBATCH --output=hdgltf-batch-%A_%a.out
set -euo pipefail
hdgltf=${1:?usage: sbatch --array=0-N render-array.sbatch HDGLTF MANIFEST [batch options]}
manifest=${2:?usage: sbatch --array=0-N render-array.sbatch HDGLTF MANIFEST [batch options]}
shift 2
report="$(dirname "$manifest")/report-${SLURM_ARRAY_JOB_ID:-0}_${SLURM_ARRAY_TASK_ID:-0}.json"
exec "$hdgltf" batch "$manifest" --shard slurm --skip-existing --report "$report" "$@"
