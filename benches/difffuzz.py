#!/usr/bin/env python3
"""Differential fuzz of two jamcheck builds: random scenarios, the same commands, outputs compared.

    benches/difffuzz.py OLD NEW COUNT [FIRST_SEED] [OUTDIR]

OLD and NEW are release binaries; the reference for the fast paths of "Simulator at the hardware
limit" is a build of 15b6576 (the engine before them, with --graph):

    git worktree add /tmp/old 15b6576 && (cd /tmp/old && cargo build --release)

Scenario s (FIRST_SEED <= s < FIRST_SEED + COUNT, default 1) is drawn by Python's Random(s):
2-25 agents on a random connected graph, common or per-agent slot lengths, holds inside and
outside the hypotheses, every attack kind (budget-starved random ones included), the
self-triggered protocol, horizons to 30. Each runs `simulate --json` (3 runs, and 2 with
--windows), and at random `check --json` (fixed and --until-decided), `--graph` layouts (up to
70000 agents), `--trace` (to OUTDIR/trace-old.csv and trace-new.csv) and `--exact`, all with
--allow-outside-hypotheses. Exit statuses, stdout, stderr and trace files are compared with
wall-clock figures blanked; a command that takes more
than 120 s counts as differing (a hang). Scenarios go to OUTDIR (default /tmp/difffuzz), with
both outputs of every differing command. Prints each difference and a count per
(attack, command, exit status); needs only Python 3. Nothing here is a test: the engine's own
differential test is `sim::engine::differential` (shortcuts against the plain loop), and
`benches/identity.sh OLD NEW` compares a fixed set of 235 outputs the same way.
"""
import os, random, re, subprocess, sys


def usage(message):
    print(f"difffuzz: {message}\n{__doc__}", file=sys.stderr)
    sys.exit(2)


if not 4 <= len(sys.argv) <= 6:
    usage("expected OLD NEW COUNT [FIRST_SEED] [OUTDIR]")
OLD, NEW = sys.argv[1], sys.argv[2]
for b in (OLD, NEW):
    if not os.access(b, os.X_OK):
        usage(f"{b} is not an executable")
try:
    COUNT = int(sys.argv[3])
    FIRST = int(sys.argv[4]) if len(sys.argv) > 4 else 1
except ValueError:
    usage("COUNT and FIRST_SEED are integers")
OUT = sys.argv[5] if len(sys.argv) > 5 else "/tmp/difffuzz"
os.makedirs(OUT, exist_ok=True)


def dec(r, lo, hi, digits):
    v = r.uniform(lo, hi)
    s = f"{v:.{digits}f}"
    return "0" if float(s) == 0 else s


def graph(r, n):
    kind = r.choice(["ring", "path", "tree", "dense", "star"])
    edges = set()
    if kind in ("ring", "path"):
        for i in range(1, n):
            edges.add((i, i + 1))
        if kind == "ring" and n > 2:
            edges.add((1, n))
    elif kind == "star":
        for i in range(2, n + 1):
            edges.add((1, i))
    else:
        for i in range(2, n + 1):
            edges.add((r.randint(1, i - 1), i))
    extra = r.randint(0, n if kind == "dense" else 2)
    for _ in range(extra):
        a, b = r.sample(range(1, n + 1), 2)
        edges.add((min(a, b), max(a, b)))
    return sorted(edges)


def scenario(r):
    n = r.randint(2, 10) if r.random() < 0.8 else r.randint(11, 25)
    edges = graph(r, n)
    deg = [0] * (n + 1)
    for a, b in edges:
        deg[a] += 1
        deg[b] += 1
    eps = r.choice(["0.02", "0.05", "0.1", "0.2", "0.01"])
    x = [dec(r, -1, 1, r.choice([1, 2, 3])) for _ in range(n)]
    attack = r.choice(["none", "periodic", "periodic", "random", "random", "aware", "aware",
                       "schedule", "pinpoint", "clairvoyant", "optimal"])
    common = attack in ("aware", "optimal") or r.random() < 0.4
    base = r.choice(["0.001", "0.002", "0.005", "0.01", "0.0013"])
    if common:
        delta = f'"{base}"'
        deltas = [float(base)] * n
    else:
        ds = [dec(r, float(base), 3 * float(base), 5) for _ in range(n)]
        delta = "[" + ", ".join(f'"{d}"' for d in ds) + "]"
        deltas = [float(ds[i % len(ds)]) for i in range(n)]
    hold_line = r.choice(['hold_divisor = "1.01"', 'hold_divisor = "1.5"', 'hold_divisor = "3"',
                          "hold"])
    if hold_line == "hold":
        t = min(deltas) / r.choice([1.2, 2, 4])
        hold_line = f'hold = "{t:.6g}"'
    proto = "self-triggered" if (attack not in ("aware", "optimal") and r.random() < 0.15) else "randomized"
    if attack == "optimal":
        base = r.choice(["0.5", "1"])
        delta = f'"{base}"'
        deltas = [float(base)] * n
        hold_line = f'hold = "{float(base) / r.choice([8, 11]):.6g}"'
    kappa = r.choice(["0.2", "0.1", "0.05", "0.5", "1/5"])
    rho = r.choice(["0.8", "0.5", "0.3", "0.9", "0.6"])
    lines = [f'name = "fuzz"', "[graph]",
             "edges = [" + ",".join(f"[{a},{b}]" for a, b in edges) + "]",
             "[initial]", "x = [" + ", ".join(f'"{v}"' for v in x) + "]",
             "[protocol]", f'kind = "{proto}"',
             (f"retry = {delta}" if proto == "self-triggered" else f"delta = {delta}"),
             ("" if proto == "self-triggered" else hold_line), f'epsilon = "{eps}"',
             "[attack]", f'kind = "{attack}"', f'kappa = "{kappa}"', f'rho = "{rho}"']
    if attack == "periodic":
        lines.append(f'sigma = "{r.choice(["100", "1000", "100000", "37", "5000"])}"')
    elif attack == "random":
        lines.append(f'frequency = "{r.choice(["1.4", "100", "1587", "20", "500", "5000", "3000"])}"')
        if r.random() < 0.6:
            lines.append(f'duty = "{r.choice(["0.5", "0.8", "0.3", "0.95", "0.99", "0.85"])}"')
    elif attack == "aware":
        if r.random() < 0.5:
            k = r.randint(1, n)
            lines.append("targets = [" + ",".join(str(v) for v in sorted(r.sample(range(1, n + 1), k))) + "]")
    elif attack == "schedule":
        t, iv = 0.0, []
        for _ in range(r.randint(1, 30)):
            t += r.uniform(0.001, 0.5)
            d = r.uniform(0.0005, 0.05)
            iv.append(f'["{t:.4f}", "{d:.4f}"]')
            t += d
        lines.append("intervals = [" + ", ".join(iv) + "]")
    elif attack == "pinpoint":
        lines.append(f'width = "{r.choice(["0.0001", "0.00001", "0.001"])}"')
    elif attack == "optimal":
        lines.append(f"target = {r.randint(1, n)}")
        lines.append(f"cells = {r.choice([4, 8, 16])}")
    horizon = r.choice(["1", "2", "5", "10", "0.5", "30"])
    if attack == "optimal":
        kappa, rho = r.choice([("55/64", "1/2"), ("0.3", "0.5"), ("0.6", "0.7")])
        lines[lines.index(next(l for l in lines if l.startswith("kappa")))] = f'kappa = "{kappa}"'
        lines[lines.index(next(l for l in lines if l.startswith("rho")))] = f'rho = "{rho}"'
        horizon = r.choice(["20", "100", "300"])
    lines += ["[run]", f'horizon = "{horizon}"', f"seed = {r.randint(1, 10**6)}"]
    return "\n".join(lines) + "\n", attack


def norm(text):
    text = re.sub(r'"wall_seconds": ?[0-9.eE+-]+', '"wall_seconds":X', text)
    return re.sub(r"wall[ _]seconds[^,}\n]*", "WALL", text)


def run(binary, args, side):
    """Exit status, stdout and stderr (normalized), and the trace file's text if one is asked."""
    trace = f"{OUT}/trace-{side}.csv"
    args = [trace if a == "TRACE" else a for a in args]
    if os.path.exists(trace):
        os.remove(trace)
    try:
        p = subprocess.run([binary] + args, capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        return "timeout", "", "", ""
    text = ""
    if trace in args and os.path.exists(trace):
        with open(trace) as f:
            text = f.read()
    return p.returncode, norm(p.stdout).replace(trace, "TRACE"), norm(p.stderr).replace(trace, "TRACE"), text


bad = ran = 0
kinds = {}
for s in range(FIRST, FIRST + COUNT):
    r = random.Random(s)
    text, attack = scenario(r)
    path = f"{OUT}/s{s:05d}.toml"
    with open(path, "w") as f:
        f.write(text)
    cmds = [["simulate", "--scenario", path, "--runs", "3", "--json", "--allow-outside-hypotheses"],
            ["simulate", "--scenario", path, "--runs", "2", "--windows", "--json",
             "--allow-outside-hypotheses"]]
    if r.random() < 0.25:
        cmds.append(["check", "--scenario", path, "--replicates", "12", "--threads", "2", "--json",
                     "--allow-outside-hypotheses"])
    if r.random() < 0.2:
        g = r.choice(["ring:40", "grid:4x6", "regular:30,4,7", "ring:3"])
        cmds.append(["simulate", "--scenario", path, "--runs", "2", "--windows", "--json",
                     "--allow-outside-hypotheses", "--graph", g])
    if r.random() < 0.03:
        g = r.choice(["ring:70000", "grid:260x260", "regular:66000,4,3"])
        cmds.append(["simulate", "--scenario", path, "--runs", "1", "--json",
                     "--allow-outside-hypotheses", "--graph", g, "--horizon", "0.02"])
    if r.random() < 0.1:
        cmds.append(["check", "--scenario", path, "--replicates", "30", "--until-decided",
                     "--threads", "1", "--json", "--allow-outside-hypotheses", "--seed", "9"])
    if r.random() < 0.1:
        cmds.append(["simulate", "--scenario", path, "--trace", "TRACE",
                     "--allow-outside-hypotheses"])
    if r.random() < 0.1:
        cmds.append(["simulate", "--scenario", path, "--runs", "1", "--exact", "--json",
                     "--allow-outside-hypotheses", "--horizon", "0.2"])
    for k, c in enumerate(cmds):
        a, b = run(OLD, c, "old"), run(NEW, c, "new")
        ran += 1
        key = (attack, c[0] + (" --trace" if "TRACE" in c else ""), str(a[0]))
        kinds[key] = kinds.get(key, 0) + 1
        if a != b:
            bad += 1
            tag = f"{OUT}/s{s:05d}-{k}-{c[0]}"
            for name, o in (("old", a), ("new", b)):
                with open(f"{tag}.{name}", "w") as f:
                    f.write(f"exit {o[0]}\n--stdout--\n{o[1]}\n--stderr--\n{o[2]}\n--trace--\n{o[3]}")
            print(f"DIFF s{s} {attack} {' '.join(c[:1] + c[3:])}: exit {a[0]} vs {b[0]}", flush=True)
print(f"commands {ran}, differing {bad}")
for k in sorted(kinds):
    print("  ", k, kinds[k])
