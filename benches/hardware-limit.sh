#!/usr/bin/env bash
# The measures of "Simulator at the hardware limit", side by side for one or more release
# binaries (e.g. an old build and the current one), in one run:
#
#   benches/hardware-limit.sh target/release/jamcheck [/path/to/older/jamcheck ...]
#
# Every figure is a wall-clock time of a whole process (best of REPS, default 3), so it includes
# the process start. The cost per attempt on large graphs is measured by
# `cargo run --release --example scaling` (engine only, set-up excluded). Nothing is asserted:
# the figures are for the issue note and the README, never for tests.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
reps=${REPS:-3}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

# best-of-$reps wall seconds of a command
best() {
  local best=""
  for _ in $(seq "$reps"); do
    local s e d
    s=$(date +%s.%N)
    "$@" > /dev/null 2>&1 || true
    e=$(date +%s.%N)
    d=$(echo "$e - $s" | bc -l)
    if [ -z "$best" ] || [ "$(echo "$d < $best" | bc -l)" = 1 ]; then best=$d; fi
  done
  echo "$best"
}

for bin in "$@"; do
  echo "== $bin"
  runs=1000
  t=$(best "$bin" simulate --scenario "$here/data/periodic-1e5.toml" --runs $runs --json)
  printf '  until-settle, periodic sigma=1e5 (%d runs, all cores): %.3f ms per run\n' $runs "$(echo "$t * 1000 / $runs" | bc -l)"
  t=$(best "$bin" simulate --preset paper-deterministic --runs $runs --json)
  printf '  until-settle, preset paper-deterministic (%d runs, all cores): %.3f ms per run\n' $runs "$(echo "$t * 1000 / $runs" | bc -l)"
  t2=$(best "$bin" check --quiet --threads 2)
  t1=$(best "$bin" check --quiet --threads 1)
  printf '  check (default suite): %.2f s on 2 threads, %.2f s on 1, speed-up %.2fx\n' "$t2" "$t1" "$(echo "$t1 / $t2" | bc -l)"
  t=$(best "$bin" reproduce all --runs 50 --out "$scratch/repro")
  printf '  reproduce all --runs 50: %.2f s\n' "$t"
done
