#!/usr/bin/env bash
# Byte identity of two jamcheck builds on a fixed set of outputs ("Simulator at the hardware
# limit": the JSON of `simulate`, `check` and `reproduce` unchanged for the same seeds).
#
#   benches/identity.sh OLD NEW [OUTDIR]
#
# OLD and NEW are release binaries; the reference for the engine's fast paths is a build of
# 15b6576 (the engine before them, with --graph):
#
#   git worktree add /tmp/old 15b6576 && (cd /tmp/old && cargo build --release)
#
# Each build writes the same 235 files into OUTDIR/old and OUTDIR/new (default: a temporary
# directory, removed at the end): every preset through `simulate` (runs, --windows, --trace,
# --exact, --graph ring/grid/regular), `check` (fixed and --until-decided, 1 and 2 threads),
# the embedded scenario `benches/data/periodic-1e5.toml`, the default `check` suite as JSON and
# as text, 10⁵–10⁶-agent rings and a 70 000-agent grid, `reproduce all` and each experiment
# with another seed (their CSV and SVG files too), `bounds`, and a rejected input (its message
# and exit status). Every command's stdout, stderr and exit status are kept; wall-clock figures
# (`wall_seconds`, "(0.3 s)", "s wall", "total … s") and the output directory's name are
# blanked, nothing else. Prints IDENTICAL with the file count and exits 0, or the first lines
# of `diff -r` and exits 1; exits 2 on bad usage. Takes ≈ 2–4 minutes per build on 2 cores.
# Nothing here is a test: `benches/difffuzz.py` compares random scenarios the same way.
set -euo pipefail

usage() {
  sed -n '2,22p' "$0" >&2
  exit 2
}
if [ $# -lt 2 ] || [ $# -gt 3 ]; then
  usage
fi
for b in "$1" "$2"; do
  [ -x "$b" ] || { echo "identity.sh: $b is not an executable" >&2; exit 2; }
done
here=$(cd "$(dirname "$0")" && pwd)
data=$here/data
if [ $# -eq 3 ]; then
  out=$3
  mkdir -p "$out"
else
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi

# snapshot BIN DIR: the outputs of BIN into DIR, wall-clock figures and DIR's name blanked.
snapshot() {
  local bin o
  o=$2
  rm -rf "$o" "$o.bin"
  mkdir -p "$o" "$o.bin"
  # (called as `jamcheck` whatever the file's name: usage messages print it)
  ln -s "$(readlink -f "$1")" "$o.bin/jamcheck"
  bin=$o.bin/jamcheck
  strip() {
    sed -E "s|$o|OUT|g" |
      sed -E 's/"wall_seconds": *[0-9.e+-]+/"wall_seconds": X/g; s/[0-9.]+ s wall/X s wall/g; s/\([0-9.]+ s\)/(X s)/g; s/total [0-9.]+ s/total X s/g'
  }
  run() {
    local name=$1
    shift
    local rc=0
    "$bin" "$@" 2>"$o/$name.err" | strip >"$o/$name.out" || rc=${PIPESTATUS[0]}
    echo "rc=$rc" >>"$o/$name.err"
  }
  for p in paper-deterministic paper-deterministic-lowfreq paper-aware nonvacuous nonvacuous-aware aware-gamma2 worst-case; do
    run "sim-$p" simulate --preset "$p" --runs 12 --json
    run "simw-$p" simulate --preset "$p" --runs 3 --windows --json
    run "simt-$p" simulate --preset "$p" --runs 1 --trace "$o/trace-$p.csv" --horizon 2
    run "chk-$p" check --preset "$p" --replicates 40 --json --threads 2
    run "chku-$p" check --preset "$p" --replicates 300 --until-decided --json --threads 1
    run "simx-$p" simulate --preset "$p" --runs 1 --exact --horizon 0.05 --json
    run "simg-$p" simulate --preset "$p" --graph ring:300 --allow-outside-hypotheses --runs 2 --json --horizon 3
    run "simgg-$p" simulate --preset "$p" --graph grid:20x30 --allow-outside-hypotheses --runs 1 --windows --json --horizon 2
    run "simgr-$p" simulate --preset "$p" --graph regular:500,4,7 --allow-outside-hypotheses --runs 1 --json --horizon 2
  done
  run per simulate --scenario "$data/periodic-1e5.toml" --runs 40 --json
  run perw simulate --scenario "$data/periodic-1e5.toml" --runs 2 --windows --json
  run check-default check --json --threads 2
  run check-text check --threads 1
  run ring200k simulate --preset paper-deterministic --graph ring:200000 --allow-outside-hypotheses --horizon 0.01 --json
  run ring1m simulate --preset paper-deterministic --graph ring:1000000 --allow-outside-hypotheses --horizon 0.000001 --json
  run grid70k simulate --preset paper-aware --graph grid:200x350 --allow-outside-hypotheses --horizon 0.02 --json --windows
  run repro reproduce all --runs 20 --json --out "$o/repro"
  for e in table1 fig5 fig6 fig7 hold baseline tightness targeted; do
    run "repro-$e" reproduce "$e" --runs 7 --seed 3 --out "$o/repro-$e"
  done
  run bounds bounds
  run bounds2 bounds --kappa 1/1000 --rho 0.6 --delta 0.0012,0.0017 --windows 40 --worst-case-cells 4 --json
  run bounds3 bounds --attack aware --agents 4 --targets 2 --json
  run bad1 simulate --preset paper-deterministic --horizon -1
  find "$o" \( -name '*.svg' -o -name '*.csv' -o -name '*.json' \) -print | sort | while read -r f; do
    strip <"$f" >"$f.s" && mv "$f.s" "$f"
  done
}

echo "identity.sh: $1 → $out/old" >&2
snapshot "$1" "$out/old"
echo "identity.sh: $2 → $out/new" >&2
snapshot "$2" "$out/new"
status=0
if diff -r "$out/old" "$out/new" >"$out/diff.txt"; then
  echo "IDENTICAL ($(find "$out/new" -type f | wc -l) files)"
else
  echo "DIFFER (diff -r, first lines):"
  head -30 "$out/diff.txt"
  status=1
fi
exit "$status"
