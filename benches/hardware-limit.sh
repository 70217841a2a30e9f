#!/usr/bin/env bash
# The measures of "Simulator at the hardware limit", side by side for one or more release
# binaries (e.g. an old build and the current one), in one run:
#
#   benches/hardware-limit.sh target/release/jamcheck [/path/to/older/jamcheck ...]
#
# Every figure is a wall-clock time of a whole process (best of REPS, default 3), so it includes
# the process start. Set QUICK=1 to skip the large-graph rows. Nothing is asserted: the figures
# are for the issue note and the README, never for tests.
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

# attempts of one run of a simulate invocation (JSON), summed over agents
attempts() {
  "$@" --json 2> /dev/null | python3 -c 'import json,sys; d=json.load(sys.stdin); print(sum(sum(r["attempts"]) for r in d["runs"]))'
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
  if [ "${QUICK:-0}" != 1 ] && "$bin" simulate --help | grep -q -- '--graph'; then
    for g in ring:100 ring:1000000 grid:10x10 grid:1000x1000 regular:1000000,10,1; do
      # a short horizon keeps every size at ~10^6..10^7 attempts
      case $g in *:100|*10x10) h=2 ;; *) h=0.01 ;; esac
      n_att=$(attempts "$bin" simulate --preset paper-deterministic --graph "$g" --horizon "$h")
      t=$(best "$bin" simulate --preset paper-deterministic --graph "$g" --horizon "$h" --json)
      printf '  %-22s horizon %-5s %9d attempts  %7.1f ns per attempt (whole process)\n' "$g" "$h" "$n_att" "$(echo "$t * 1e9 / $n_att" | bc -l)"
    done
  fi
done
