#!/usr/bin/env python3
"""A drive rig's designed command against the flat multisine of the same RMS command, over
seeded synthetic logs, through the command line as a user runs it.

usage: examples/design_drive_accuracy.py RIG.toml [--seeds N] [--furuta PATH] [--keep DIR]
        [-- DESIGN OPTIONS...], e.g. a 3 s design and one seed (seconds; docs/design.md runs
        the study, 20 seeds of the 20 s design, on three rigs):

    python3 examples/design_drive_accuracy.py resources/rigs/table1-current-ideal.toml --seeds 1 -- --duration 3

`furuta design --params RIG.toml` designs the drive's command (targets b1 and fc1 by default;
options after `--` go to it); for each seed 1..N, `furuta synth --params RIG.toml --input` plays
the design and `furuta synth --excitation multisine --amplitude RMS` the flat multisine of the
design's RMS command, and `furuta identify --params RIG.toml` fits each log. Per parameter it
prints the RMS error of each signal's fits (% of the rig's value), the design's predicted
standard error (the Cramér–Rao bound) against the designed logs' RMS error, the RMS of the
standard errors identify reported, and the gain (flat RMS error / designed RMS error). A seed
whose fit of either log does not converge (identify's exit 3) is named and left out of both.

Standard library only; `--furuta` defaults to target/release/furuta (build it with
`cargo build --release`).
"""

import argparse
import json
import math
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path


def run(furuta, *args, allow=(0,)):
    """Runs `furuta ARGS`; exits with its message if it ends with a code not in `allow`."""
    p = subprocess.run([str(furuta), *map(str, args)], capture_output=True, text=True)
    if p.returncode not in allow:
        sys.exit(f"furuta {' '.join(map(str, args))} failed ({p.returncode}):\n{p.stdout}{p.stderr}")
    return p.stdout


def rms(values):
    return math.sqrt(sum(v * v for v in values) / len(values)) if values else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("rig", type=Path, help="the drive rig's parameter file")
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--furuta", type=Path, default=Path(__file__).resolve().parent.parent / "target/release/furuta")
    ap.add_argument("--keep", type=Path, help="write the logs and fits here instead of a temporary folder")
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    a = ap.parse_args(argv[:cut])
    a.design = argv[cut + 1:]
    with tempfile.TemporaryDirectory() as tmp:
        out = a.keep or Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        exc, report = out / "excitation.csv", out / "design.json"
        print(run(a.furuta, "design", "--params", a.rig, "-o", exc, "--json", report, *a.design))
        d = json.loads(report.read_text())
        truth = d["design_point"]["parameters"]
        rms_input = d["signals"]["designed"]["reached"]["rms_input"]
        duration = d["duration"]

        def seed(s):
            fits = {}
            for kind, play in [
                ("designed", ["--input", exc]),
                ("flat", ["--excitation", "multisine", "--amplitude", rms_input, "--duration", duration]),
            ]:
                log, fit = out / f"{kind}{s}.csv", out / f"{kind}{s}.json"
                run(a.furuta, "synth", "--params", a.rig, *play, "--seed", s, "-o", log)
                # Exit 3: a fit without a result (not converged, poor fit); its JSON says which.
                run(a.furuta, "identify", log, "--params", a.rig, "--json", fit, "-q", allow=(0, 3))
                result = json.loads(fit.read_text())
                fits[kind] = result["parameters"] if result["status"] == "converged" else None
                if fits[kind] is None:
                    print(f"seed {s}, {kind}: {result['status']} ({fit.name})")
            return fits

        with ThreadPoolExecutor(max_workers=2) as pool:
            fits = list(pool.map(seed, range(1, a.seeds + 1)))
    failed = {k: sum(f[k] is None for f in fits) for k in ("designed", "flat")}
    fits = [f for f in fits if f["designed"] is not None and f["flat"] is not None]
    print(f"{a.rig}: {a.seeds} seeds, {len(fits)} with both fits converged (not converged: designed {failed['designed']}, "
          f"flat {failed['flat']}); errors and standard errors in % of the rig's value")
    print("| param | designed RMS error | predicted | predicted / measured | reported | flat RMS error | gain |")
    print("|---|---|---|---|---|---|---|")
    for name in d["targets"] + [n for n in d["free"] if n not in d["targets"]]:
        value = truth[name]
        errors = {k: [100 * (f[k][name]["value"] / value - 1) for f in fits if f[k][name]["value"] is not None]
                  for k in ("designed", "flat")}
        if not errors["designed"] or not errors["flat"]:
            print(f"| {name} | not presented as fitted (see identify's notes) | | | | | |")
            continue
        reported = rms([100 * f["designed"][name]["stderr"] / value for f in fits
                        if f["designed"][name]["stderr"] is not None])
        predicted = 100 * d["signals"]["designed"]["relative_std"][name]
        measured, flat = rms(errors["designed"]), rms(errors["flat"])
        star = "*" if name in d["targets"] else ""
        print(f"| {name}{star} | {measured:.3f} | {predicted:.3f} | {predicted / measured:.2f} | {reported:.3f} "
              f"| {flat:.3f} | {flat / measured:.2f} |")


if __name__ == "__main__":
    main()
