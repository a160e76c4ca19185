#!/usr/bin/env bash
# rotorphase workers as a Slurm job array against a shared PostgreSQL: each array task runs one
# worker until the time limit, when Slurm's SIGTERM (120 s before the end) makes it finish its
# batch and release its job to the queue for another worker.
#
#   ROTORPHASE_DATABASE=postgres://USER:PASS@HOST/DB sbatch --array=0-3 deploy/slurm/workers.sbatch
#
# The API runs elsewhere (`rotorphase serve --role api`) on the same database; jobs submitted
# there are claimed by whichever worker is free.
#SBATCH --job-name=rotorphase-worker
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=04:00:00
#SBATCH --signal=B:TERM@120
#SBATCH --output=rotorphase-worker-%A_%a.log
set -euo pipefail

: "${ROTORPHASE_DATABASE:?set ROTORPHASE_DATABASE to the shared postgres:// URL}"
binary="${ROTORPHASE_BIN:-rotorphase}"
# solution payloads in a bucket every node reaches (ROTORPHASE_SOLUTIONS_URL=s3://BUCKET/PREFIX
# with the AWS_* variables), else a directory per node shared by the node's tasks (a missing
# payload is rebuilt from the stored request)
if [ -n "${ROTORPHASE_SOLUTIONS_URL:-}" ]; then
    payloads=(--solutions-url "$ROTORPHASE_SOLUTIONS_URL")
else
    cache="${ROTORPHASE_CACHE:-${TMPDIR:-/tmp}/rotorphase-cache-${USER:-worker}}"
    mkdir -p "$cache"
    payloads=(--cache-dir "$cache")
fi

# the HTTP routes of a worker (probes, metrics) on a free loopback port
"$binary" serve --role worker --addr 127.0.0.1:0 --database "$ROTORPHASE_DATABASE" "${payloads[@]}" \
    --lease-s "${ROTORPHASE_LEASE_S:-30}" --heartbeat-s "${ROTORPHASE_HEARTBEAT_S:-5}" &
worker=$!
# the batch shell gets Slurm's signal (B:): hand it to the worker and wait for its release
trap 'kill -TERM "$worker" 2>/dev/null || true' TERM INT
status=0
wait "$worker" || status=$?
# the signal interrupted the wait (status above 128): wait for the worker's own exit
if [ "$status" -gt 128 ]; then
    status=0
    wait "$worker" || status=$?
fi
exit "$status"
