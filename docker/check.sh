#!/usr/bin/env bash
# docker/check.sh: rehearse docker/Dockerfile's steps without Docker (which
# cannot run on the development machines): the build stage's commands on a
# clean copy of the committed tree, the runtime stage's package check
# (setup.sh runtime), then the image's command as an unprivileged user with
# a fresh data folder: it must refuse to serve 0.0.0.0 without accounts,
# accept `user add`, serve, answer /api/v1/health and stop on SIGTERM.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
pid=""
cleanup() { [ -n "$pid" ] && kill "$pid" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT
echo "== build stage (clean copy of HEAD)"
git -C "$root" archive HEAD | tar -x -C "$work"
cd "$work"
scripts/setup.sh run >/dev/null
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target strikelab >/dev/null
mkdir -p out/bin out/web data
cp build/server/strikelab out/bin/
echo "== runtime stage packages"
scripts/setup.sh runtime
missing=$(ldd out/bin/strikelab | awk '/not found/ {print $1}')
[ -z "$missing" ] || { echo "missing libraries: $missing" >&2; exit 1; }
echo "== image command"
run_as=()
if [ "$(id -u)" -eq 0 ] && id nobody >/dev/null 2>&1 && command -v setpriv >/dev/null; then
  chown -R nobody "$work/data"
  chmod o+rx "$work" "$work/out" "$work/out/bin"
  run_as=(setpriv --reuid=nobody --regid=nogroup --clear-groups)
fi
cd "$work/data"
if "${run_as[@]}" "$work/out/bin/strikelab" serve --db "$work/data/strikelab.db" --bind 0.0.0.0 --port 0 2>err.txt; then
  echo "served 0.0.0.0 without accounts" >&2; exit 1
fi
grep -q refusing err.txt
echo "check-password-1" | "${run_as[@]}" "$work/out/bin/strikelab" user add admin --role admin --db "$work/data/strikelab.db"
"${run_as[@]}" "$work/out/bin/strikelab" serve --db "$work/data/strikelab.db" --bind 0.0.0.0 --port 0 >out.txt 2>err.txt &
pid=$!
for _ in $(seq 100); do grep -q serving out.txt 2>/dev/null && break; sleep 0.1; done
port=$(sed -n 's/.*:\([0-9]*\)\/ (database.*/\1/p' out.txt)
curl -sf "http://127.0.0.1:$port/api/v1/health" | grep -q '"mode":"accounts"'
kill -TERM "$pid"
wait "$pid"
pid=""
echo "docker/check.sh: ok (build, runtime libraries, refusal, user add, serve, health, SIGTERM)"
