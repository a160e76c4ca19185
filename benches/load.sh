#!/usr/bin/env bash
# Load benchmark of the HTTP service on loopback (wrk, bounded duration): the sector evaluation
# route (one phase vector, the quad's front sector on the thesis ground plane, 559 observers) and
# job status polling. Usage: benches/load.sh [SECONDS] [CONNECTIONS]; needs wrk
# (apt-get install wrk) and a release build (cargo build --release).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-10}"
connections="${2:-32}"
command -v wrk >/dev/null || { echo "wrk not found: apt-get install wrk" >&2; exit 1; }
bin=./target/release/rotorphase
[ -x "$bin" ] || { echo "build first: cargo build --release" >&2; exit 1; }

work="$(mktemp -d)"
ROTORPHASE_LOG=warn "$bin" serve --addr 127.0.0.1:0 --database "sqlite://$work/load.db" >"$work/stdout" 2>"$work/stderr" &
server=$!
trap 'kill "$server" 2>/dev/null || true; rm -rf "$work"' EXIT
for _ in $(seq 100); do grep -q "listening on" "$work/stdout" && break; sleep 0.1; done
url="$(sed -n 's/^listening on //p' "$work/stdout")"

json() { python3 -c "import json,sys; print(json.load(sys.stdin)$1)"; }
solution="$(curl -sf -X POST "$url/v1/solutions" -H 'content-type: application/json' \
    -d '{"case": "quad_forward"}' | json "['id']")"
until [ "$(curl -sf "$url/v1/solutions/$solution" | json "['status']")" = ready ]; do sleep 0.5; done
job="$(curl -sf -X POST "$url/v1/jobs" -H 'content-type: application/json' \
    -d "{\"solution_id\": \"$solution\", \"method\": \"random\", \"budget\": 200}" | json "['id']")"
until [ "$(curl -sf "$url/v1/jobs/$job" | json "['state']")" = succeeded ]; do sleep 0.2; done

cat >"$work/evaluate.lua" <<LUA
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.body = '{"sector": "front", "phases_deg": [[0, 90, -45, -45]]}'
LUA
echo "== POST /v1/solutions/{id}/evaluations, one phase vector, front sector: ${connections} connections, ${seconds} s"
wrk -t2 -c"$connections" -d"${seconds}s" --latency -s "$work/evaluate.lua" "$url/v1/solutions/$solution/evaluations"
echo "== GET /v1/jobs/{id}: ${connections} connections, ${seconds} s"
wrk -t2 -c"$connections" -d"${seconds}s" --latency "$url/v1/jobs/$job"
kill -TERM "$server"
wait "$server"
