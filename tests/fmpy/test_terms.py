"""`furuta identify --terms` and `furuta select` on independent logs of rigs with and without
the optional terms.

The logs come from `independent_rig.py` (beside this file; NumPy and SciPy only, no code
shared with the project): the example rig, each case with one term on, read through x4
encoders of 500 and 1024 lines at random phases of their edges, the pendulum's encoder zeroed
off hanging, with an unlogged torque noise of 0.2 mN.m per sample. Each case's excitation is
chosen so that its term shows:

- spring: k0 = 1e-3 N.m/rad (a QUBE-like cable), a 12 s multisine of 50 mN.m RMS (0.2-4 Hz):
  the arm wanders over several radians, where the spring's torque is a few mN.m;
- bias: tau_bias = 3 mN.m (as large as the arm's Coulomb torque), the same multisine, which has
  no constant part: the bias is the only cause of the arm's drift;
- stribeck: Stribeck friction on both joints: the arm's static torque fs0 = 2 fc0 = 6 mN.m
  falling to fc0 over vs0 = 0.1 rad/s, the pendulum's fs1 = 2.5 fc1 = 1 mN.m over vs1 = 0.2
  rad/s, its Coulomb torque fc1 = 0.4 mN.m four times the example rig's, for its swings to
  die out in a drop test (as a real drop test's do: `resources/real/` has one). Its arm log is a
  gentle multisine, 8 mN.m RMS over 0.1-1 Hz, with a slow 8 mN.m sine at 0.2 Hz added: the
  torque hovers about the arm's static friction, so the arm sticks, breaks away and reverses
  slowly and often (a fifth of the time below vs0 / 2, and as long in [vs1 / 2, 2 vs1] for the
  pendulum, whose swings stay small; under 1 % with the multisine of the spring and bias
  cases). That log determines both joints' laws; the pendulum's is also fitted from
- stribeck-drop: a drop test (arm locked) of the same rig, released 30 deg from hanging: the
  swings die out within the 15 s log, the last ones slow enough for the Stribeck rise to set
  the decay;
- none: the example rig without any term, the multisine of the spring and bias cases.

The tests hold the fits to the targets of the terms' issue: `furuta identify LOG --terms T`
recovers k0 and tau_bias within 5 %, fs within 10 % and vs within 25 % (status converged); on
the rig without them, the k0 and tau_bias it fits are within 2 of their standard errors of 0;
and `furuta select LOG --validate HELD_OUT --terms spring,bias,stribeck` (the held-out log:
the same rig, another seed, phases and zero error) chooses the case's term, or none on the rig
without terms. The drop test is fitted twice: as given (the term off, fs1 = 0, where the fit
starts) and from a parameter file with a rough guess of the pendulum's law (DROP_START). A
case the program misses is marked xfail, strict, with what was measured (XFAIL).

The program is FURUTA_BIN (default target/release/furuta), or FURUTA_CLI where only that is
given. The logs are simulated once per session, two at a time, and then every run of the
program goes, two at a time, before the tests read their results.
"""

import json
import os
import shlex
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, cli_prefix

sys.path.insert(0, str(Path(__file__).resolve().parent))
import independent_rig as rig  # noqa: E402

FURUTA_BIN = Path(os.environ.get("FURUTA_BIN", REPO / "target" / "release" / "furuta"))

# Relative targets of the terms' issue.
TARGETS = dict(k0=0.05, tau_bias=0.05, fs0=0.10, fs1=0.10, vs0=0.25, vs1=0.25)
# An absent term's estimate lies within this many of its standard errors of 0.
ABSENT_SIGMAS = 2.0

# The rigs of the cases: the example rig with one term on.
RIGS = {
    "none": dict(rig.EXAMPLE_RIG),
    "spring": dict(rig.EXAMPLE_RIG, k0=1e-3),
    "bias": dict(rig.EXAMPLE_RIG, tau_bias=3e-3),
    "stribeck": dict(rig.EXAMPLE_RIG, fs0=6e-3, vs0=0.1, fc1=4e-4, fs1=1e-3, vs1=0.2),
}
# The excitations: keyword arguments of rig.true_motion.
MULTISINE = dict(excitation="multisine", rms=0.05, tau_noise=2e-4)
SLOW_REVERSALS = dict(excitation="multisine", rms=0.008, f_lo=0.1, f_hi=1.0, sine=(0.008, 0.2),
                      tau_noise=2e-4)
DROP = dict(excitation="drop", release_deg=30.0)
DROP_HELD = dict(excitation="drop", release_deg=25.0)
# The logs: (rig, excitation, duration [s], seed, pendulum zero error [deg]); the encoders'
# phases are drawn from the seed. "NAME" is fitted, "NAME-held" held out for select.
LOGS = {
    "none": ("none", MULTISINE, 12.0, 41, 0.5),
    "none-held": ("none", MULTISINE, 6.0, 42, -0.3),
    "spring": ("spring", MULTISINE, 12.0, 43, 0.5),
    "spring-held": ("spring", MULTISINE, 6.0, 44, -0.3),
    "bias": ("bias", MULTISINE, 12.0, 45, 0.5),
    "bias-held": ("bias", MULTISINE, 6.0, 46, -0.3),
    "stribeck": ("stribeck", SLOW_REVERSALS, 12.0, 47, 0.5),
    "stribeck-held": ("stribeck", SLOW_REVERSALS, 6.0, 48, -0.3),
    "stribeck-drop": ("stribeck", DROP, 15.0, 49, 0.5),
    "stribeck-drop-held": ("stribeck", DROP_HELD, 10.0, 50, -0.3),
}
# A drop test's fit started from a parameter file with these values (as a user's guess from a
# fit without the term, 0.44 mN.m of Coulomb torque: fc = 0.7 c, fs = 1.5 c as identify splits
# the Coulomb torque of an arm log itself) instead of the term off (fs1 = 0).
DROP_START = dict(fc1=3e-4, fs1=6e-4, vs1=0.1)
# Each term's parameters.
TERM_PARAMETERS = dict(spring=("k0",), bias=("tau_bias",), stribeck=("fs0", "fs1", "vs0", "vs1"))
# The identify cases: (log, the term fitted, the parameters checked, a starting parameter file's
# values or None). A drop test informs only the pendulum's Stribeck pair.
RECOVERED = {
    "spring": ("spring", "spring", ("k0",), None),
    "bias": ("bias", "bias", ("tau_bias",), None),
    "stribeck": ("stribeck", "stribeck", ("fs0", "fs1", "vs0", "vs1"), None),
    "stribeck-drop": ("stribeck-drop", "stribeck", ("fs1", "vs1"), None),
    "stribeck-drop-start": ("stribeck-drop", "stribeck", ("fs1", "vs1"), DROP_START),
}


# The terms whose estimates the rig without terms must put at 0.
ABSENT = ("spring", "bias")
# The select cases: (log, the terms offered, the candidate to be chosen, a starting parameter
# file's values or None). A drop test holds the arm: it offers only the Stribeck term.
SELECT = {
    "none": ("none", "spring,bias,stribeck", "none", None),
    "spring": ("spring", "spring,bias,stribeck", "spring", None),
    "bias": ("bias", "spring,bias,stribeck", "bias", None),
    "stribeck": ("stribeck", "spring,bias,stribeck", "stribeck", None),
    "stribeck-drop": ("stribeck-drop", "stribeck", "stribeck", None),
    "stribeck-drop-start": ("stribeck-drop", "stribeck", "stribeck", DROP_START),
}
# The cases the program misses, as measured (strict: a case that passes fails the run, to be
# moved out of here).
# None today: every case meets its target (a case the program missed would be listed here with
# what was measured, strict, so that its fix shows).
XFAIL = {}
# select's options beside the case's: the candidates without the Stribeck term on the Stribeck
# rig's log reach the iteration limit, and 30 iterations instead of 100 take a minute off.
SELECT_OPTIONS = {"stribeck": ["--max-iterations", "30"]}


def cases(kind, table):
    """The table's cases as pytest parameters, those of XFAIL marked."""
    return [pytest.param(c, marks=pytest.mark.xfail(strict=True, reason=XFAIL[(kind, c)]))
            if (kind, c) in XFAIL else c for c in sorted(table)]


def program():
    """The command that runs `furuta`: FURUTA_BIN, or FURUTA_CLI when only that is given."""
    if "FURUTA_BIN" in os.environ or "FURUTA_CLI" not in os.environ:
        if not FURUTA_BIN.is_file():
            pytest.fail(f"no furuta program at {FURUTA_BIN} (build it, or set FURUTA_BIN)")
        return [str(FURUTA_BIN)]
    return cli_prefix()


def phases(seed):
    """The arm's and the pendulum's encoder phases of a log, drawn from its seed."""
    return tuple(float(v) for v in np.random.default_rng([seed, 7]).uniform(size=2))


def _write(item):
    name, directory = item
    rig_name, excitation, duration, seed, zero = LOGS[name]
    phi0, phi1 = phases(seed)
    log = rig.make_log(RIGS[rig_name], duration, 1000.0, seed=seed, phi0=phi0, phi1=phi1,
                       zero_error1_deg=zero, **excitation)
    path = Path(directory) / f"{name}.csv"
    rig.write_csv(log, path)
    return name, str(path)


@pytest.fixture(scope="session")
def logs(tmp_path_factory):
    """Every log of LOGS written as CSV (simulated two at a time): name -> path."""
    directory = tmp_path_factory.mktemp("term-logs")
    with ProcessPoolExecutor(max_workers=2) as pool:
        return dict(pool.map(_write, [(name, str(directory)) for name in LOGS]))


def read_args(name):
    """The arguments that read log `name` as a user reads a real rig's: the known m1, L0, g,
    eps (and l1 for a drop test), --arm-locked for a drop test."""
    rig_name, excitation, *_ = LOGS[name]
    locked = excitation["excitation"] == "drop"
    args = rig.identify_args("LOG", params=RIGS[rig_name], arm_locked=locked)
    return args[2:]


# The runs of `furuta`: key -> (arguments, "{0}", "{1}" standing for the files named after
# them: logs, or "start" for the case's starting parameter file). Each test reads its run's
# result; the runs go two at a time, the longest first.
def runs():
    out = {}
    for case, (name, term, _, start) in RECOVERED.items():
        extra = ["--params", "{1}"] if start else []
        out[("identify", case)] = (["identify", "{0}", *read_args(name), "--terms", term, *extra],
                                   [name] + (["start"] if start else []))
    for term in ABSENT:
        out[("absent", term)] = (["identify", "{0}", *read_args("none"), "--terms", term], ["none"])
    for case, (name, terms, _, start) in SELECT.items():
        extra = (["--params", "{2}"] if start else []) + SELECT_OPTIONS.get(case, [])
        out[("select", case)] = (["select", "{0}", "--validate", "{1}", *read_args(name), "--terms", terms, *extra],
                                 [name, f"{name}-held"] + (["start"] if start else []))
    return out


def _run(item):
    key, args, paths, out = item
    cmd = program() + [a.format(*paths) for a in args] + ["--quiet", "--json", str(out)]
    started = time.monotonic()
    proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    result = dict(cmd=" ".join(shlex.quote(c) for c in cmd), returncode=proc.returncode,
                  stderr=proc.stderr, seconds=time.monotonic() - started)
    if proc.returncode == 0:
        result["json"] = json.loads(Path(out).read_text())
    return key, result


@pytest.fixture(scope="session")
def results(logs, tmp_path_factory):
    """Every run of `runs()` on the logs, two at a time: key -> its command, return code,
    stderr, seconds and (where it succeeded) JSON."""
    directory = tmp_path_factory.mktemp("term-fits")
    start = directory / "drop-start.toml"
    start.write_text("".join(f"{k} = {v!r}\n" for k, v in DROP_START.items()))
    files = dict(logs, start=str(start))
    items = [(key, args, [files[n] for n in names], directory / f"{'-'.join(key)}.json")
             for key, (args, names) in runs().items()]
    # The longest first: select on the Stribeck rig, then the other selects.
    items.sort(key=lambda item: (item[0] != ("select", "stribeck"), item[0][0] != "select"))
    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(pool.map(_run, items))


def result_of(results, key):
    """The JSON of run `key`, failing the test with the command's output where it failed."""
    r = results[key]
    if r["returncode"] != 0:
        pytest.fail(f"{r['cmd']} failed ({r['returncode']}):\n{r['stderr']}")
    return r["json"]


def describe(fit, names, truth):
    """The fit's values of `names` against the truth, for messages."""
    out = []
    for n in names:
        p = fit["parameters"][n]
        v, s, t = p["value"], p.get("stderr"), truth[n]
        rel = f"{100 * (v / t - 1):+.2f} %" if t else "truth 0"
        out.append(f"{n} {v:.5e} ± {s if s is None else f'{s:.2e}'} ({rel})")
    return "; ".join(out)


def candidate_line(c):
    """One candidate of select's JSON, for messages."""
    v = c.get("validation") or {}
    return (f"{c['name']}: cost {c.get('cost')}, aic {c.get('aic')}, bic {c.get('bic')}, validation "
            f"nrmse {v.get('nrmse')} (theta0 {v.get('nrmse_theta0')}, theta1 {v.get('nrmse_theta1')}), "
            f"{c.get('status')}")


@pytest.mark.parametrize("case", cases("identify", RECOVERED))
def test_identify_recovers_the_term(case, results):
    name, term, names, _ = RECOVERED[case]
    truth = RIGS[LOGS[name][0]]
    fit = result_of(results, ("identify", case))
    problems = []
    if fit["status"] != "converged":
        problems.append(f"status {fit['status']!r} ({fit.get('status_detail')})")
    for n in names:
        rel = fit["parameters"][n]["value"] / truth[n] - 1
        if not abs(rel) <= TARGETS[n]:
            problems.append(f"{n} {100 * rel:+.2f} % off (target {100 * TARGETS[n]:g} %)")
    assert not problems, f"{case}: " + "; ".join(problems) + " -- " + describe(fit, names, truth)


@pytest.mark.parametrize("term", ABSENT)
def test_identify_finds_no_term_where_the_rig_has_none(term, results):
    fit = result_of(results, ("absent", term))
    assert fit["status"] == "converged", (fit["status"], fit.get("status_detail"))
    (name,) = TERM_PARAMETERS[term]
    p = fit["parameters"][name]
    assert p["stderr"] is not None and p["stderr"] > 0, p
    assert abs(p["value"]) <= ABSENT_SIGMAS * p["stderr"], describe(fit, [name], RIGS["none"])


@pytest.mark.parametrize("case", cases("select", SELECT))
def test_select_chooses_the_rigs_terms(case, results):
    name, terms, expected, _ = SELECT[case]
    result = result_of(results, ("select", case))
    names = [c["name"] for c in result["candidates"]]
    assert "none" in names and expected in names, names
    table = "; ".join(candidate_line(c) for c in result["candidates"])
    assert result["chosen"] == expected, f"chose {result['chosen']!r} on the {case} log: {table}"
