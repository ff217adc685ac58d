#!/bin/sh
# A relief batch as a Slurm array job: task I of N runs shard I/N of the manifest and writes
# its own report; `relief batch --merge-reports` joins them afterwards (docs/batch.md).
#
#   sbatch --array=0-7 scripts/slurm-batch.sbatch MANIFEST [REPORT_DIR]
#   relief batch --merge-reports REPORT_DIR/shard-*.json --report merged.json
#
# RELIEF (environment) names the relief executable (default: relief on PATH). Every task
# needs the manifest, the inputs and the output folders on a file system all nodes share.
# Each task uses the CPUs Slurm gave it (-j $SLURM_CPUS_PER_TASK, or all of the node's).
#SBATCH --job-name=relief-batch
#SBATCH --cpus-per-task=1
#SBATCH --output=relief-batch-%A_%a.log
set -eu
manifest=${1:?usage: sbatch --array=0-N scripts/slurm-batch.sbatch MANIFEST [REPORT_DIR]}
reports=${2:-.}
relief=${RELIEF:-relief}
index=${SLURM_ARRAY_TASK_ID:?not running as a Slurm array task}
count=${SLURM_ARRAY_TASK_COUNT:?not running as a Slurm array task}
mkdir -p "$reports"
exec "$relief" -j "${SLURM_CPUS_PER_TASK:-0}" batch "$manifest" --shard "$index/$count" \
  --report "$reports/shard-$index.json"
