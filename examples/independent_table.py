#!/usr/bin/env python3
"""`furuta identify` on logs the project did not write: a table of fits.

usage: examples/independent_table.py [--seed 1] [--furuta PATH] [--keep DIR], e.g.

    python3 examples/independent_table.py

The logs come from tests/fmpy/independent_rig.py, a rig simulated apart from the project's
code (the paper's equations with joint friction, SciPy's DOP853 at 1e-12 between samples,
its own floor quantisers of x4 encoders of 500 and 1024 lines): a 12 s multisine of 50 mN·m
RMS over 0.2-4 Hz at 1 kHz on the demo rig (I0 = 6e-4, J1 = 2.2e-4, l1 = 0.13, b0 = 4e-4,
fc0 = 3e-3, b1 = 2e-5, fc1 = 1e-4), its phases from the seed, the arm encoder's phase drawn
from the seed too. Rows:

1. no torque noise, the pendulum encoder's edges at phase phi1 = 0 (the grid of hanging);
2. the same, phi1 = 1/4;  3. phi1 = 1/2;
4. phi1 = 1/4 with the pendulum's encoder zeroed 0.5 deg off hanging;
5. 1 mN·m of unlogged torque noise (another motion, same seed), phi1 = 1/2.

Each log is fitted as a user would a real rig's (`furuta identify LOG --known
m1=0.038,L0=0.1414,g=9.81,eps=0.01 --json FIT`). Per parameter the table gives the error in
% of the truth and, in brackets, |error| / the reported standard error (a ✗ marks a missed
accuracy target: I0, J1, l1 within 0.1 %; b0, fc0 within 2 %; b1, fc1 within 15 %; "bound" a parameter held at a bound, with no standard error); then the
disturbance torque the fit estimated (JSON noise.process_torque_std), its status, and its
pendulum zero offset c1 (JSON logs[0].theta1_offset, theta1 as logged = theta1 + c1) where it
reports one, beside the log's true c1 = -(zero error + phi1 * Delta) for readings taken as
the centres of their cells (Delta = 2 pi / 4096).

NumPy and SciPy (a Python without them runs it with the repository's .venv/bin/python);
about 6 s on 2 cores. `--furuta` defaults to FURUTA_BIN or target/release/furuta.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
try:
    import numpy as np
    import scipy  # noqa: F401 (the rig integrates with it)
except ImportError as missing:
    # Run by a Python without them: use the repository's .venv if it has them.
    venv = REPO / ".venv"
    if (venv / "bin" / "python").is_file() and Path(sys.prefix).resolve() != venv.resolve():
        os.execv(str(venv / "bin" / "python"), [str(venv / "bin" / "python"), __file__, *sys.argv[1:]])
    sys.exit(f"{missing}: needs NumPy and SciPy (python3 -m venv .venv && .venv/bin/pip install numpy scipy)")
sys.path.insert(0, str(REPO / "tests" / "fmpy"))
import independent_rig as rig  # noqa: E402

TARGETS = dict(I0=1e-3, J1=1e-3, l1=1e-3, b0=0.02, fc0=0.02, b1=0.15, fc1=0.15)
LINES1 = 1024

# (label, torque noise [N.m], phi1, pendulum zero error [deg])
ROWS = [
    ("multisine, no torque noise, φ1 = 0", 0.0, 0.0, 0.0),
    ("multisine, no torque noise, φ1 = ¼", 0.0, 0.25, 0.0),
    ("multisine, no torque noise, φ1 = ½", 0.0, 0.5, 0.0),
    ("multisine, no torque noise, φ1 = ¼, zeroed 0.5° off hanging", 0.0, 0.25, 0.5),
    ("multisine, 1 mN·m torque noise, φ1 = ½", 1e-3, 0.5, 0.0),
]


def motion(args):
    seed, noise = args
    return rig.true_motion(rig.EXAMPLE_RIG, 12.0, 1000.0, "multisine", seed, noise)


def fit(furuta, path):
    out = path.with_suffix(".json")
    p = subprocess.run([str(furuta), *rig.identify_args(path, params=rig.EXAMPLE_RIG), "--quiet",
                        "--json", str(out)], capture_output=True, text=True)
    if not out.is_file():
        return None, f"exit {p.returncode}: {(p.stderr or p.stdout).strip().splitlines()[-1:]}"
    return json.loads(out.read_text()), p.returncode


def cells(result, truth, c1_true):
    fitted, code = result
    if fitted is None:
        return ["—"] * len(TARGETS) + ["—", code, "—"]
    row = []
    for name, target in TARGETS.items():
        p = fitted["parameters"][name]
        err = p["value"] / truth[name] - 1
        mark = "" if abs(err) <= target else " ✗"
        z = f"{abs(p['value'] - truth[name]) / p['stderr']:.1f}" if p["stderr"] else "bound"
        row.append(f"{100 * err:+.3f} ({z}){mark}")
    row.append(f"{fitted['noise']['process_torque_std']:.2e}")
    row.append(fitted["status"] + ("" if code == 0 else f" (exit {code})"))
    logs = fitted.get("logs") or []
    c1 = logs[0].get("theta1_offset") if logs and isinstance(logs[0], dict) else None
    if c1 is None:
        row.append(f"none (true {c1_true:.3e})")
    else:
        s = c1.get("stderr")
        row.append(f"{c1['value']:.3e} ± {s:.1e} (true {c1_true:.3e})" if s else
                   f"{c1['value']:.3e} (true {c1_true:.3e})")
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=1, help="multisine phases, arm phase, torque noise")
    ap.add_argument("--furuta", type=Path,
                    default=Path(os.environ.get("FURUTA_BIN", REPO / "target" / "release" / "furuta")))
    ap.add_argument("--keep", type=Path, help="write the logs and fits here instead of a temporary folder")
    a = ap.parse_args()
    if not a.furuta.is_file():
        sys.exit(f"no furuta program at {a.furuta} (cargo build --release, or --furuta PATH)")
    noises = sorted({r[1] for r in ROWS})
    with ProcessPoolExecutor(max_workers=2) as pool:
        truths = dict(zip(noises, pool.map(motion, [(a.seed, n) for n in noises])))
    phi0 = float(np.random.default_rng([a.seed, 7]).uniform())
    truth = rig.EXAMPLE_RIG
    with tempfile.TemporaryDirectory() as tmp:
        out = a.keep or Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        table = []
        for i, (label, noise, phi1, zero) in enumerate(ROWS, 1):
            log = rig.make_log(truth, seed=a.seed, phi0=phi0, phi1=phi1, zero_error1_deg=zero,
                               truth=truths[noise])
            path = out / f"row{i}.csv"
            rig.write_csv(log, path)
            c1_true = 0.0 - (math.radians(zero) + phi1 * 2 * math.pi / (4 * LINES1))
            table.append([label] + cells(fit(a.furuta, path), truth, c1_true))
    print(f"seed {a.seed}, arm encoder phase φ0 = {phi0:.3f}; error [%] (|error| / stderr), ✗ target missed")
    head = ["log", *TARGETS, "disturbance [N·m]", "status", "θ1 offset c1 [rad]"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for row in table:
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
