#!/usr/bin/env bash
# run.sh: build strikelab (Release) and run the main job.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc 2>/dev/null || echo 2)"
bin=build/server/strikelab
if "$bin" help 2>/dev/null | grep -q ' serve '; then
  exec "$bin" serve "$@"
fi
echo "strikelab: evaluating the example RFS state (docs/examples/rfs_state.json):"
exec "$bin" eval docs/examples/rfs_state.json
