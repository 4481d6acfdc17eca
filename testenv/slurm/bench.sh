#!/usr/bin/env bash
# `hdgltf bench batch` with the job-array row: starts a single-node cluster (cluster.sh),
# runs the benchmark with --slurm-array TASKS, and stops the cluster.
#   bash testenv/slurm/bench.sh HDGLTF TASKS [bench batch options...]
#   bash testenv/slurm/bench.sh build/default/bin/hdgltf 2 --input ../shared/corpus/gltf-transform \
#        --env ../shared/corpus/gltf-transform/royal_esplanade_1k.hdr --repeats 3
set -euo pipefail
hdgltf=$(realpath "${1:?usage: bench.sh HDGLTF TASKS [bench batch options]}")
tasks=${2:?usage: bench.sh HDGLTF TASKS [bench batch options]}
shift 2
here=$(cd "$(dirname "$0")" && pwd)
dir=$(mktemp -d)
eval "$(bash "$here/cluster.sh" start "$dir")"
trap 'bash "$here/cluster.sh" stop "$dir"; rm -rf "$dir"' EXIT
"$hdgltf" bench batch --slurm-array "$tasks" --slurm-script "$here/render-array.sbatch" "$@"
