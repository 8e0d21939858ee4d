#!/usr/bin/env bash
# bench_cpu.sh: A/B of two strikelab binaries by the server's CPU time per
# request, the figure a shared machine's other jobs move least. Both
# servers run at once on copies of one fresh demo database; every round
# loads each in turn (wrk -t2, the same connections and seconds) and prints,
# per case, the requests per second and the server's utime + stime over the
# run divided by the requests it answered. A and B alternate, so a change in
# the machine's load falls on both.
# Usage: scripts/bench_cpu.sh OLD_BINARY NEW_BINARY [rounds (3)] [seconds (4)] [connections (64)]
# Env: THREADS (server threads, default nproc), CASES (space-separated
#   paths under /api/v1; "evaluate" is POST /evaluate with
#   docs/examples/rfs_state.json; default "strikes/1 strikes?limit=1 evaluate health").
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 2 ] || { sed -n '2,13p' "$0" >&2; exit 2; }
old=$1 new=$2 rounds=${3:-3} secs=${4:-4} conns=${5:-64}
for b in "$old" "$new"; do
  [ -x "$b" ] || { echo "bench_cpu: $b is not an executable strikelab (give two built binaries)" >&2; exit 2; }
done
command -v wrk >/dev/null || { echo "bench_cpu: wrk is not installed (scripts/setup.sh test)" >&2; exit 2; }
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null && wait "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
cat >"$tmp/eval.lua" <<LUA
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
local f = io.open("$root/docs/examples/rfs_state.json", "rb")
wrk.body = f:read("*a")
f:close()
LUA
start() { # name binary: prints "pid port"
  "$2" serve --db "$tmp/$1.db" --port 0 --threads "${THREADS:-$(nproc)}" >"$tmp/$1.out" 2>"$tmp/$1.err" &
  local pid=$!
  for _ in $(seq 600); do grep -q serving "$tmp/$1.out" 2>/dev/null && break; sleep 0.1; done
  local port
  port=$(sed -n 's/.*:\([0-9]*\)\/ (database.*/\1/p' "$tmp/$1.out")
  [ -n "$port" ] || { echo "bench_cpu: $2 did not start: $(cat "$tmp/$1.err")" >&2; exit 1; }
  echo "$pid $port"
}
# one demo database, made by the old binary (the new one migrates its copy
# where its schema is newer), copied, so both serve the same rows
read -r p port <<<"$(start seed "$old")"
kill "$p"; wait "$p" 2>/dev/null || true
cp "$tmp/seed.db" "$tmp/a.db"; cp "$tmp/seed.db" "$tmp/b.db"
read -r pa porta <<<"$(start a "$old")"; pids+=("$pa")
read -r pb portb <<<"$(start b "$new")"; pids+=("$pb")
cpu() { awk '{print $14 + $15}' "/proc/$1/stat"; } # clock ticks
tick=$(getconf CLK_TCK)
echo "load average at the start: $(cut -d' ' -f1-3 /proc/loadavg); A = $old, B = $new"
echo "$(nproc) CPUs shared by both servers and wrk; ${conns} connections, ${secs} s a run, ${rounds} rounds"
for r in $(seq "$rounds"); do
  for c in ${CASES:-strikes/1 strikes?limit=1 evaluate health}; do
    line="round $r $(printf '%-18s' "$c")"
    for side in A B; do
      if [ $side = A ]; then pid=$pa port=$porta; else pid=$pb port=$portb; fi
      args=()
      path=$c
      if [ "$c" = evaluate ]; then args=(-s "$tmp/eval.lua"); fi
      before=$(cpu "$pid")
      out=$(wrk -t2 -c"$conns" -d"${secs}s" "${args[@]}" "http://127.0.0.1:$port/api/v1/$path")
      after=$(cpu "$pid")
      n=$(awk '/requests in/ {print $1}' <<<"$out")
      rps=$(awk '/Requests\/sec/ {printf "%.0f", $2}' <<<"$out")
      us=$(awk -v a="$before" -v b="$after" -v n="$n" -v t="$tick" 'BEGIN {printf "%.1f", (n > 0) ? (b - a) / t * 1e6 / n : 0}')
      line="$line  $side $(printf '%7s' "$rps") req/s $(printf '%5s' "$us") us"
    done
    echo "$line"
  done
done
