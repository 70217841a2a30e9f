"""Cross-check `jamcheck bounds --worst-case-cells M` against Storm (stormpy, exact mode).

For each (kappa, rho, Delta, m): export the MDP with `jamcheck export prism`, build it in Storm
with exact rational arithmetic (stormpy.build_model[stormpy.Rational], environment exact()),
compute Pmax=? [F "blocked"] from the initial state, and compare it *exactly* with
1 - V_m from `jamcheck bounds --json` (key worst_case.exact).

usage: python storm_check.py [path/to/jamcheck]     (needs `pip install stormpy`)
"""
import json, subprocess, sys, tempfile, time, os
from fractions import Fraction

import stormpy
import stormpy.environments as env

JAMCHECK = sys.argv[1] if len(sys.argv) > 1 else "target/release/jamcheck"
CASES = [
    ("1/5", "4/5", "3/5", [1, 2, 4, 8, 16, 32, 64]),  # gamma = 2
    ("1/5", "1/2", "1/2", [1, 2, 4, 8, 16, 32, 64]),  # gamma = 1
    ("1/5", "4/5", "2/5", [1, 2, 4, 8, 16, 32, 64]),  # gamma = 3
    ("1/3", "1/4", "1/5", [1, 2, 4, 8, 16]),          # gamma = 3, odd units
    ("0", "1/2", "1", [1, 4, 16]),                    # kappa = 0: nothing can be jammed
]


def storm_pmax(model, props):
    prog = stormpy.parse_prism_program(model)
    prop = stormpy.parse_properties(open(props).read(), prog)
    m = stormpy.build_model[stormpy.Rational](prog, prop)
    r = stormpy.model_checking(m, prop[0], environment=env.exact())
    return Fraction(str(r.get_value(m.initial_states[0]))), m.nr_states, m.nr_choices


ok = True
with tempfile.TemporaryDirectory() as d:
    for kappa, rho, delta, ms in CASES:
        for m in ms:
            model = os.path.join(d, "w.prism")
            subprocess.run([JAMCHECK, "export", "prism", "--kappa", kappa, "--rho", rho,
                            "--delta", delta, "--cells", str(m), "--out", model],
                           check=True, capture_output=True)
            out = subprocess.run([JAMCHECK, "bounds", "--kappa", kappa, "--rho", rho,
                                  "--delta", delta, "--worst-case-cells", str(m), "--json"],
                                 check=True, capture_output=True, text=True).stdout
            v = Fraction(json.loads(out)["worst_case"]["exact"])
            t0 = time.time()
            p, n, ch = storm_pmax(model, os.path.join(d, "w.props"))
            same = p == 1 - v
            ok &= same
            print(f"kappa={kappa} rho={rho} Delta={delta} m={m}: Storm Pmax={p} "
                  f"jamcheck 1-V_m={1 - v} {'EQUAL' if same else 'DIFFERENT'} "
                  f"({n} states, {ch} choices, {time.time() - t0:.2f} s)")
print("all equal" if ok else "MISMATCH")
sys.exit(0 if ok else 1)
