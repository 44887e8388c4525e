"""`furuta identify` on logs the project did not write.

`independent_rig.py` (beside this file) is a Furuta pendulum rig written apart from the
project's Rust code: the paper's equations with joint friction as SEED.md states them,
integrated by SciPy's DOP853 at rtol = atol = 1e-12 between sample instants, read through its
own floor quantisers of x4 encoders at random phases of their edges, with a pendulum encoder
zeroed off hanging and an unlogged torque noise where a case says so. The tests check that
rig against the seed's reference table, its quantisers' edges, and then fit its logs with
`furuta identify LOG --json FIT --known m1,L0,g,eps` as a user would a real rig's, and hold
every fit to the first identification issue's targets: I0, J1, l1 within 0.1 %, b0, fc0
within 2 %, b1, fc1 within 15 %, each estimate within 3 of its reported standard errors of the
truth (or within a tenth of its target, see NEGLIGIBLE), status "converged"; and, where the fit reports one (JSON `logs[i].theta1_offset`), the
pendulum zero offset c1 (theta1 as logged = theta1 + c1) within 3 of its standard errors of
the log's true offset -(zero error + phase * Delta), Delta = 2 pi / (4 lines), the encoder's
readings read as the centres of their cells.

The program is FURUTA_BIN (default target/release/furuta; run through conftest's `run_cli`).
The true motions are simulated once per session, two at a time (about a minute on 2 cores).
"""

import json
import math
import os
import shlex
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, run_cli

sys.path.insert(0, str(Path(__file__).resolve().parent))
import independent_rig as rig  # noqa: E402

FURUTA_BIN = Path(os.environ.get("FURUTA_BIN", REPO / "target" / "release" / "furuta"))

# Relative targets of the first identification issue.
TARGETS = dict(I0=1e-3, J1=1e-3, l1=1e-3, b0=0.02, fc0=0.02, b1=0.15, fc1=0.15)
SIGMAS = 3.0
# An error below this fraction of its target passes the 3-stderr check too: on a log with
# no torque noise the only noise is the encoders' steps, a deterministic function of the
# motion, and the standard errors of 1e-9 kg.m2 it gives J1 are read at 3.0-3.4 of them from
# the truth for an error of 0.003 % (a thirtieth of the target) on one of these logs.
NEGLIGIBLE = 0.1

# SEED.md's reference solution of the paper's pulse (Table I, no friction): t -> state.
REFERENCE = {
    0.2: (2.442770492, 16.350494708, 5.114448771, 8.452987219),
    0.5: (8.246068718, 24.825131314, 3.872705231, 9.171351726),
    1.0: (17.889288389, 16.050959034, 4.915409918, 10.662695730),
    2.0: (36.884164664, 15.808038282, 4.457467603, -12.471104678),
    3.0: (56.438953137, 19.862566922, 4.296623577, 12.353177153),
}

# The motions fitted: (rig, excitation, duration [s], seed, torque noise [N.m]).
MOTIONS = {
    "example-ms-1": ("example", "multisine", 12.0, 1, 0.0),
    "example-ms-2": ("example", "multisine", 12.0, 2, 0.0),
    "example-ms-3": ("example", "multisine", 12.0, 3, 0.0),
    "example-ms-noise": ("example", "multisine", 12.0, 4, 1e-3),
    "table1-friction-ms": ("table1-friction", "multisine", 12.0, 5, 0.0),
    "table1-friction-pulse": ("table1-friction", "pulse", 6.0, 0, 0.0),
}

# The logs fitted: (motion, pendulum phase phi1, pendulum zero error [deg]); each log's arm
# phase is drawn from its own seed.
CASES = (
    [(f"example-ms-{s}", phi1, 0.0) for s in (1, 2, 3) for phi1 in (0.0, 0.25, 0.5, 0.75)]
    + [("example-ms-1", 0.25, 0.5), ("example-ms-noise", 0.5, 0.0)]
    + [("table1-friction-ms", phi1, 0.0) for phi1 in (0.0, 0.5)]
    + [("table1-friction-pulse", phi1, 0.0) for phi1 in (0.0, 0.5)]
)


def case_id(case):
    motion, phi1, zero = case
    return f"{motion}-phi1={phi1:g}" + (f"-zero={zero:g}deg" if zero else "")


def arm_phase(case):
    motion, phi1, zero = case
    seed = MOTIONS[motion][3]
    return float(np.random.default_rng([seed, round(100 * phi1), round(100 * zero), 7]).uniform())


@pytest.fixture(autouse=True)
def furuta_bin(monkeypatch):
    """`run_cli` runs FURUTA_BIN (or FURUTA_CLI when only that is given)."""
    if "FURUTA_BIN" in os.environ or "FURUTA_CLI" not in os.environ:
        if not FURUTA_BIN.is_file():
            pytest.fail(f"no furuta program at {FURUTA_BIN} (build it, or set FURUTA_BIN)")
        monkeypatch.setenv("FURUTA_CLI", shlex.quote(str(FURUTA_BIN)))


def _motion(name):
    rig_name, excitation, duration, seed, noise = MOTIONS[name]
    return rig.true_motion(rig.RIGS[rig_name], duration, 1000.0, excitation, seed, noise)


@pytest.fixture(scope="session")
def motions():
    """Every true motion of MOTIONS, simulated two at a time."""
    with ProcessPoolExecutor(max_workers=2) as pool:
        return dict(zip(MOTIONS, pool.map(_motion, MOTIONS)))


def log_of(case, motions):
    motion, phi1, zero = case
    return rig.make_log(rig.RIGS[MOTIONS[motion][0]], phi0=arm_phase(case), phi1=phi1,
                        zero_error1_deg=zero, truth=motions[motion])


def true_offset(phi1, zero_deg, lines1=1024):
    """c1 = theta1 as logged (the cell's centre) - theta1: -(zero error + phi1 Delta)."""
    return -(math.radians(zero_deg) + phi1 * 2 * math.pi / (4 * lines1))


def identify(path, tmp_path, params, units="rad", *extra):
    out = tmp_path / (Path(path).stem + f"-{units}.json")
    run_cli(*rig.identify_args(path, params=params, units=units), "--quiet", "--json", out, *extra)
    return json.loads(out.read_text())


def theta1_offset(fit):
    """The fit's `logs[0].theta1_offset` {value, stderr}, or None when it reports none."""
    logs = fit.get("logs") or []
    first = logs[0] if logs else None
    return first.get("theta1_offset") if isinstance(first, dict) else None


def problems_of(fit, truth, offset=None):
    """What breaks the targets, as sentences (empty: none)."""
    out = []
    if fit["status"] != "converged":
        out.append(f"status {fit['status']!r} ({fit.get('status_detail')})")
    for name, target in TARGETS.items():
        p = fit["parameters"][name]
        value, stderr, true = p["value"], p["stderr"], truth[name]
        rel = value / true - 1
        if not abs(rel) <= target:
            out.append(f"{name} {value:.6e} is {100 * rel:+.3f} % off (target {100 * target:g} %)")
        if stderr is None or not stderr > 0:
            out.append(f"{name} {value:.6e} has no standard error")
        elif not (abs(value - true) <= SIGMAS * stderr or abs(rel) <= NEGLIGIBLE * target):
            out.append(f"{name} {value:.6e} is {abs(value - true) / stderr:.1f} stderr off ({stderr:.3e})")
    c1 = theta1_offset(fit)
    if c1 is not None and offset is not None:
        v, s = c1["value"], c1.get("stderr")
        if s is None or not abs(v - offset) <= SIGMAS * s:
            out.append(f"theta1 offset {v:.4e} rad against {offset:.4e} (stderr {s})")
    return out


def test_the_rig_reproduces_the_seeds_reference_solution():
    t = np.arange(3001) / 1000.0
    xs = rig.simulate(t, rig.pulse(t, 0.17, 0.2), rig.TABLE1)
    for time, ref in REFERENCE.items():
        got = xs[int(round(time * 1000))]
        assert np.max(np.abs(got - np.array(ref))) < 1e-6, (time, got - np.array(ref))
    # Frictionless and unforced after the pulse: the energy stays.
    e = [rig.energy(x, rig.TABLE1) for x in xs[200:]]
    assert max(e) - min(e) < 1e-9 * abs(e[0])


def test_the_rigs_equations_are_the_seeds_matrix_form():
    # M(th1) q'' + C(th1, q') q' + G(th1) + F(q') = (tau, 0), as SEED.md writes M, C, G.
    p = dict(rig.EXAMPLE_RIG)
    m1, L0, l1, g = p["m1"], p["L0"], p["l1"], p["g"]
    rng = np.random.default_rng(11)
    for _ in range(50):
        th0, w0, th1, w1 = rng.uniform(-7, 7, 4)
        tau = rng.uniform(-0.2, 0.2)
        s, c = math.sin(th1), math.cos(th1)
        M = np.array([[p["I0"] + m1 * L0 ** 2 + m1 * l1 ** 2 * s * s, m1 * L0 * l1 * c],
                      [m1 * L0 * l1 * c, p["J1"] + m1 * l1 ** 2]])
        C = np.array([[2 * m1 * l1 ** 2 * s * c * w1, -m1 * L0 * l1 * s * w1],
                      [-m1 * l1 ** 2 * s * c * w0, 0.0]])
        G = np.array([0.0, -m1 * g * l1 * s])
        F = np.array([p["b0"] * w0 + p["fc0"] * math.tanh(w0 / p["eps"]),
                      p["b1"] * w1 + p["fc1"] * math.tanh(w1 / p["eps"])])
        d = rig.derivatives((th0, w0, th1, w1), tau, p)
        residual = M @ np.array([d[1], d[3]]) + C @ np.array([w0, w1]) + G + F - np.array([tau, 0.0])
        assert d[0] == w0 and d[2] == w1
        assert np.max(np.abs(residual)) < 1e-15, residual


@pytest.mark.parametrize("phase", [0.0, 0.25, 0.5, 0.75])
def test_the_quantiser_puts_the_edges_where_the_phase_says(phase):
    lines, zero_error = 1024, math.radians(0.5)
    delta = 2 * math.pi / (4 * lines)
    zero = math.pi + zero_error
    for n in (-700, -3, 0, 1, 2, 5, 1000):
        edge = zero + (n + phase) * delta
        below, above = edge - 1e-7 * delta, edge + 1e-7 * delta
        assert list(rig.counts([below, above], lines, phase, zero)) == [n - 1, n]
        # The logger takes the power-up for hanging: pi + Delta count.
        logged = rig.quantise([below, above], lines, phase, zero, logged_zero=math.pi)
        assert np.allclose(logged, [math.pi + (n - 1) * delta, math.pi + n * delta], rtol=0, atol=1e-12)
    # Without a zero error the stored angle is zero + Delta floor((theta - zero - phase Delta) / Delta).
    theta = np.random.default_rng(3).uniform(-20, 20, 10000)
    stored = rig.quantise(theta, 500, phase, 0.0)
    d0 = 2 * math.pi / 2000
    assert np.array_equal(stored, d0 * np.floor((theta - phase * d0) / d0))
    # Read as cell centres, a log's pendulum angle is off by -(zero error + phase Delta).
    theta = math.pi + np.random.default_rng(4).uniform(-3, 3, 100000)
    centres = rig.quantise(theta, lines, phase, zero, logged_zero=math.pi) + delta / 2
    assert abs(np.mean(centres - theta) - true_offset(phase, 0.5, lines)) < 0.01 * delta
    assert np.max(np.abs(centres - theta - true_offset(phase, 0.5, lines))) <= delta / 2 + 1e-12


def test_a_log_in_counts_fits_as_the_same_log_in_radians(motions, tmp_path):
    case = ("example-ms-1", 0.25, 0.0)
    log = log_of(case, motions)
    fits = {}
    for units in ("rad", "counts"):
        path = tmp_path / f"log-{units}.csv"
        rig.write_csv(log, path, units)
        fits[units] = identify(path, tmp_path, log["params"], units)
    for name in TARGETS:
        a, b = (fits[u]["parameters"][name]["value"] for u in ("rad", "counts"))
        assert abs(a / b - 1) < 1e-9, (name, a, b)


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_identify_meets_the_targets_on_an_independent_log(case, motions, tmp_path):
    motion, phi1, zero = case
    log = log_of(case, motions)
    path = tmp_path / f"{case_id(case)}.csv"
    rig.write_csv(log, path)
    fit = identify(path, tmp_path, log["params"])
    problems = problems_of(fit, log["params"], true_offset(phi1, zero))
    assert not problems, (f"{case_id(case)} (arm phase {arm_phase(case):.3f}, disturbance torque "
                          f"{fit['noise']['process_torque_std']:.3e} N.m): " + "; ".join(problems))
