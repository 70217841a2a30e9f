#!/usr/bin/env bash
# The five measures of "Simulator at the hardware limit", side by side for one or more release
# binaries (e.g. an old build and the current one), in one run, each against its target:
#
#   benches/hardware-limit.sh target/release/jamcheck [/path/to/older/jamcheck ...]
#
# Every figure but the last is a wall-clock time of a whole process (best of REPS rounds,
# default 3, which interleave the binaries), so it includes the process start; the user CPU
# time of that best run and the range over the rounds are printed beside it, since on a shared
# machine the wall time moves with the machine's phase. The speed-up is the median over the
# rounds of each round's 1-thread time over its 2-thread time. The last figure, the cost per
# attempt on large graphs against n = 10², is measured once, for this checkout, by
# `examples/scaling.rs` (engine only, set-up excluded, at equal slots: the median of REPS
# differences of back-to-back runs; built here with cargo; SCALING=0 leaves it out), followed
# by what a random cache line of 512 MiB costs the machine in that phase (`scaling memory`).
# Nothing is asserted: the figures are for the issue note and the README, never for tests.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
reps=${REPS:-3}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

# wall and user seconds of one run of a command ("WALL USER"; bash's `time`, 3 decimals)
timed() {
  { TIMEFORMAT='%3R %3U'; time "$@" > /dev/null 2>&1 || true; } 2>&1 | tail -n 1
}

# "met" or "not met": whether $1 $2 $3 holds (bc's comparison, e.g. 0.31 "<=" 0.3)
verdict() {
  if [ "$(echo "$1 $2 $3" | bc -l)" = 1 ]; then echo "met"; else echo "not met"; fi
}

# The least wall time of a measure's rounds, its user time, and the range of the wall times:
# "BEST USER LO HI".
summary() {
  sort -g "$1" | awk 'NR == 1 {b = $1; u = $2} {w[NR] = $1} END {print b, u, w[1], w[NR]}'
}

runs=1000
measures=(settle paperdet check2 check1 repro)
command_of() { # measure binary
  case $1 in
    settle) echo "$2 simulate --scenario $here/data/periodic-1e5.toml --runs $runs --json" ;;
    paperdet) echo "$2 simulate --preset paper-deterministic --runs $runs --json" ;;
    check2) echo "$2 check --quiet --threads 2" ;;
    check1) echo "$2 check --quiet --threads 1" ;;
    repro) echo "$2 reproduce all --runs 50 --out $scratch/repro" ;;
  esac
}

# The rounds interleave the binaries (round 1: every measure of each binary, then round 2, ...),
# so that a drift of the machine's speed reaches all of them alike.
for round in $(seq "$reps"); do
  k=0
  for bin in "$@"; do
    for m in "${measures[@]}"; do
      # (the paths have no spaces: word splitting of the command is intended)
      # shellcheck disable=SC2046
      timed $(command_of "$m" "$bin") >> "$scratch/$k.$m"
    done
    k=$((k + 1))
    echo "  (round $round of $reps: $bin done)" >&2
  done
done

echo "best of $reps interleaved rounds (wall seconds; user seconds of that run; range of the rounds)"
k=0
for bin in "$@"; do
  echo "== $bin"
  read -r t u lo hi < <(summary "$scratch/$k.settle")
  ms=$(echo "$t * 1000 / $runs" | bc -l)
  printf '  until settle, periodic-1e5.toml (%d runs, all cores): %.3f ms per run (user %.2f s; %.3f-%.3f) [target <= 0.3 ms: %s]\n' \
    $runs "$ms" "$u" "$(echo "$lo / $runs * 1000" | bc -l)" "$(echo "$hi / $runs * 1000" | bc -l)" \
    "$(verdict "$ms" "<=" 0.3)"
  read -r t u lo hi < <(summary "$scratch/$k.paperdet")
  printf '  until settle, preset paper-deterministic (%d runs, all cores): %.3f ms per run (user %.2f s; %.3f-%.3f)\n' \
    $runs "$(echo "$t * 1000 / $runs" | bc -l)" "$u" "$(echo "$lo / $runs * 1000" | bc -l)" \
    "$(echo "$hi / $runs * 1000" | bc -l)"
  read -r t2 u2 lo2 hi2 < <(summary "$scratch/$k.check2")
  read -r t1 u1 lo1 hi1 < <(summary "$scratch/$k.check1")
  best_up=$(echo "$t1 / $t2" | bc -l)
  # the speed-up of each round, from its own two runs, one right after the other: their median
  # and range (best against best can pair runs of different phases of the machine)
  paste -d ' ' "$scratch/$k.check1" "$scratch/$k.check2" | awk '{print $1 / $3}' | sort -g > "$scratch/$k.up"
  up=$(awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}' "$scratch/$k.up")
  ups=$(awk 'NR == 1 {lo = $1} {hi = $1} END {printf "%.2f-%.2f", lo, hi}' "$scratch/$k.up")
  printf '  check (default suite), 2 threads: %.2f s (user %.2f s; %.2f-%.2f) [target <= 0.8 s: %s]\n' \
    "$t2" "$u2" "$lo2" "$hi2" "$(verdict "$t2" "<=" 0.8)"
  printf '  check (default suite), 1 thread: %.2f s (user %.2f s; %.2f-%.2f)\n' "$t1" "$u1" "$lo1" "$hi1"
  printf '  speed-up of check, median of the rounds: %.2fx (rounds %s; best against best %.2fx) [target >= 1.9: %s]\n' \
    "$up" "$ups" "$best_up" "$(verdict "$up" ">=" 1.9)"
  read -r t u lo hi < <(summary "$scratch/$k.repro")
  printf '  reproduce all --runs 50: %.2f s (user %.2f s; %.2f-%.2f) [target <= 0.5 s: %s]\n' \
    "$t" "$u" "$lo" "$hi" "$(verdict "$t" "<=" 0.5)"
  k=$((k + 1))
done

if [ "${SCALING:-1}" != 0 ]; then
  echo "== this checkout: ns per attempt at equal slots (examples/scaling.rs, median of $reps)"
  (cd "$here/.." && cargo build --release --quiet --example scaling)
  "$here/../target/release/examples/scaling" 2000000 "$reps" ring:100 ring:1000000 grid:100 grid:1000000 \
    > "$scratch/scaling"
  # columns: family n attempts whole marginal equal_slots
  for family in ring grid; do
    small=$(awk -v f=$family '$1 == f && $2 == 100 {print $6}' "$scratch/scaling")
    large=$(awk -v f=$family '$1 == f && $2 == 1000000 {print $6}' "$scratch/scaling")
    ratio=$(echo "$large / $small" | bc -l)
    printf '  %s: n = 10^2 %s ns, n = 10^6 %s ns, ratio %.1fx [target <= 2x: %s]\n' \
      "$family" "$small" "$large" "$ratio" "$(verdict "$ratio" "<=" 2)"
  done
  # The machine's memory in the same phase: at n = 10^6 an attempt's lines are out of cache,
  # so the ratio moves with what a random line costs (`scaling memory`, 512 MiB, best of REPS).
  "$here/../target/release/examples/scaling" memory 512 "$reps" | sed 's/^/  /'
fi
