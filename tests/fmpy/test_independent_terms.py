"""The independent rig's optional terms, checked on the rig itself (no `furuta` involved).

`independent_rig.py` adds to the paper's model an arm spring k0 (torque -k0 th0 on the arm), a
bias torque tau_bias on the arm and a Stribeck rise of each joint's Coulomb torque,
c_i(w) = fc_i + (fs_i - fc_i) exp(-(w/vs_i)^2) where fs_i > 0 (c_i = fc_i where fs_i = 0), and a
drop test (the arm locked). These tests hold the rig to that statement with formulas written
here: the law's values, the matrix form of the equations with the terms, the rest the arm
settles at (tau_bias / k0), the power balance dE/dt = (tau + tau_bias) w0 - F0 w0 - F1 w1 with
the spring's 1/2 k0 th0^2 in E, and the drop test's log. A few seconds on one core.
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import independent_rig as rig  # noqa: E402

# A rig with every term on: the example rig, a cable's spring, a bias, Stribeck on both joints.
ALL_TERMS = dict(rig.EXAMPLE_RIG, k0=2e-3, tau_bias=-1.5e-3, fs0=7e-3, vs0=0.15, fs1=2.5e-4, vs1=0.3)


def stribeck(w, b, fc, fs, vs, eps):
    """The statement's friction torque, written out: b w + c(w) tanh(w/eps)."""
    c = fc + (fs - fc) * math.exp(-((w / vs) ** 2)) if fs > 0 else fc
    return b * w + c * math.tanh(w / eps)


def test_the_terms_default_to_off():
    for name in rig.RIGS.values():
        assert (name["k0"], name["tau_bias"], name["fs0"], name["fs1"]) == (0.0, 0.0, 0.0, 0.0)
        assert (name["vs0"], name["vs1"]) == (0.1, 0.1)
    # The defaults give the same derivatives, bit for bit, as a rig that does not name them.
    bare = {k: v for k, v in rig.EXAMPLE_RIG.items() if k not in rig.TERMS}
    rng = np.random.default_rng(5)
    for _ in range(200):
        x = tuple(rng.uniform(-7, 7, 4))
        tau = float(rng.uniform(-0.2, 0.2))
        assert rig.derivatives(x, tau, rig.EXAMPLE_RIG) == rig.derivatives(x, tau, bare)
        assert rig.energy(x, rig.EXAMPLE_RIG) == rig.energy(x, bare)


def test_the_stribeck_law_has_its_values():
    fc, fs, vs = 1.5e-3, 4e-3, 0.2
    assert rig.coulomb(0.0, fc, fs, vs) == fs
    assert rig.coulomb(vs, fc, fs, vs) == pytest.approx(fc + (fs - fc) / math.e, rel=1e-15)
    assert rig.coulomb(-vs, fc, fs, vs) == rig.coulomb(vs, fc, fs, vs)
    assert rig.coulomb(2 * vs, fc, fs, vs) == pytest.approx(fc + (fs - fc) * math.exp(-4), rel=1e-15)
    assert abs(rig.coulomb(10 * vs, fc, fs, vs) - fc) < 1e-40
    # fs = 0: no Stribeck term, whatever vs is.
    for v in (0.0, 0.01, 1.0):
        assert rig.coulomb(v, fc, 0.0, 1e-6) == fc
    # The friction torque: b w + c(w) tanh(w/eps), odd in w, on either joint.
    p = dict(rig.EXAMPLE_RIG, fs0=fs, vs0=vs, fc0=fc, fs1=3e-4, vs1=0.5)
    for w in (-3.0, -vs, -0.003, 0.0, 0.003, 0.05, vs, 1.0, 3.0):
        assert rig.friction(w, p, 0) == pytest.approx(stribeck(w, p["b0"], fc, fs, vs, p["eps"]), rel=1e-14, abs=1e-300)
        assert rig.friction(w, p, 1) == pytest.approx(stribeck(w, p["b1"], p["fc1"], 3e-4, 0.5, p["eps"]), rel=1e-14, abs=1e-300)
        assert rig.friction(-w, p, 0) == -rig.friction(w, p, 0)
    # Above eps but below vs the arm's friction is near fs, far above vs near fc.
    assert rig.friction(0.05, dict(p, b0=0.0), 0) == pytest.approx(
        (fc + (fs - fc) * math.exp(-1 / 16)) * math.tanh(5.0), rel=1e-14)
    assert rig.friction(2.0, dict(p, b0=0.0), 0) == pytest.approx(fc, rel=1e-14)


def test_the_equations_with_the_terms_are_the_matrix_form():
    # M(th1) q'' + C(th1, q') q' + G(th1) + F(q') = (tau + tau_bias - k0 th0, 0).
    p = ALL_TERMS
    m1, L0, l1, g = p["m1"], p["L0"], p["l1"], p["g"]
    rng = np.random.default_rng(12)
    for _ in range(50):
        th0, w0, th1, w1 = rng.uniform(-7, 7, 4)
        w0, w1 = (w * 10.0 ** rng.uniform(-3, 0) for w in (w0, w1))  # low speeds too
        tau = rng.uniform(-0.2, 0.2)
        s, c = math.sin(th1), math.cos(th1)
        M = np.array([[p["I0"] + m1 * L0 ** 2 + m1 * l1 ** 2 * s * s, m1 * L0 * l1 * c],
                      [m1 * L0 * l1 * c, p["J1"] + m1 * l1 ** 2]])
        C = np.array([[2 * m1 * l1 ** 2 * s * c * w1, -m1 * L0 * l1 * s * w1],
                      [-m1 * l1 ** 2 * s * c * w0, 0.0]])
        G = np.array([0.0, -m1 * g * l1 * s])
        F = np.array([stribeck(w0, p["b0"], p["fc0"], p["fs0"], p["vs0"], p["eps"]),
                      stribeck(w1, p["b1"], p["fc1"], p["fs1"], p["vs1"], p["eps"])])
        d = rig.derivatives((th0, w0, th1, w1), tau, p)
        rhs = np.array([tau + p["tau_bias"] - p["k0"] * th0, 0.0])
        residual = M @ np.array([d[1], d[3]]) + C @ np.array([w0, w1]) + G + F - rhs
        assert d[0] == w0 and d[2] == w1
        assert np.max(np.abs(residual)) < 1e-15, residual


def test_the_spring_and_the_bias_are_a_torque_on_the_arm():
    p = dict(rig.EXAMPLE_RIG, k0=1e-3, tau_bias=2e-4)
    x = (0.5, 0.3, 2.9, -0.2)
    assert rig.derivatives(x, 0.01, p) == pytest.approx(
        rig.derivatives(x, 0.01 + 2e-4 - 1e-3 * 0.5, rig.EXAMPLE_RIG), rel=1e-14, abs=1e-18)


@pytest.mark.parametrize("fc0", [0.0, 1e-3])
def test_the_arm_settles_where_the_spring_holds_the_bias(fc0):
    # k0 = 0.05 N.m/rad, tau_bias = 5 mN.m: rest at th0 = 0.1 rad, reached within 5 s with
    # b0 for a damping ratio of about a half; with Coulomb friction the arm stops within
    # fc0 / k0 of it (the smooth law's creep moves it on, slowly).
    p = dict(rig.EXAMPLE_RIG, k0=0.05, tau_bias=5e-3, b0=8e-3, fc0=fc0, b1=2e-4, fs0=0.0)
    t = np.arange(0, 501) / 100.0
    xs = rig.simulate(t, np.zeros_like(t), p, rtol=1e-10, atol=1e-10)
    rest = p["tau_bias"] / p["k0"]
    assert xs[0, 0] == 0.0 and xs[50, 0] > 0.5 * rest  # it moved there
    if fc0 == 0:
        assert abs(xs[-1, 0] - rest) < 1e-4, xs[-1]
    else:
        assert abs(xs[-1, 0] - rest) <= fc0 / p["k0"], xs[-1]
    assert np.max(np.abs(xs[-20:, 1])) < 1e-3, xs[-1]
    assert abs(xs[-1, 2] - math.pi) < 1e-3 and abs(xs[-1, 3]) < 1e-2, xs[-1]


def test_the_energy_with_the_spring_keeps_the_power_balance():
    p = ALL_TERMS
    rng = np.random.default_rng(8)
    # At a point: dE/dt along the derivative, by central difference.
    for _ in range(30):
        x = np.array([rng.uniform(-3, 3), rng.uniform(-2, 2), rng.uniform(0, 2 * math.pi), rng.uniform(-5, 5)])
        tau = float(rng.uniform(-0.05, 0.05))
        d = np.array(rig.derivatives(x, tau, p))
        h = 1e-6
        de = (rig.energy(x + h * d, p) - rig.energy(x - h * d, p)) / (2 * h)
        power = ((tau + p["tau_bias"]) * x[1]
                 - stribeck(x[1], p["b0"], p["fc0"], p["fs0"], p["vs0"], p["eps"]) * x[1]
                 - stribeck(x[3], p["b1"], p["fc1"], p["fs1"], p["vs1"], p["eps"]) * x[3])
        assert abs(de - power) < 1e-9 + 1e-7 * abs(power), (x, de, power)
    # Along a trajectory (a multisine with slow reversals, 1 kHz): the energy's change over each
    # sample is the power integrated by the trapezoidal rule with the torque held over it.
    t = np.arange(2001) / 1000.0
    tau = rig.multisine(t, np.random.default_rng(3), 0.02) + 0.01 * np.sin(2 * math.pi * 0.5 * t)
    xs = rig.simulate(t, tau, p)
    e = np.array([rig.energy(x, p) for x in xs])

    def power(k, u):
        _, w0, _, w1 = xs[k]
        return ((u + p["tau_bias"]) * w0 - stribeck(w0, p["b0"], p["fc0"], p["fs0"], p["vs0"], p["eps"]) * w0
                - stribeck(w1, p["b1"], p["fc1"], p["fs1"], p["vs1"], p["eps"]) * w1)

    de = np.diff(e)
    work = np.array([0.5e-3 * (power(k, tau[k]) + power(k + 1, tau[k])) for k in range(len(t) - 1)])
    assert np.max(np.abs(de)) > 1e-5  # the energy changes
    assert np.max(np.abs(de - work)) < 1e-3 * np.max(np.abs(de)), np.max(np.abs(de - work))
    # Without the spring's energy in E the balance is off: the spring matters here.
    e_bare = e - 0.5 * p["k0"] * xs[:, 0] ** 2
    assert np.max(np.abs(np.diff(e_bare) - work)) > 10 * np.max(np.abs(de - work))


def test_a_slow_sine_adds_to_the_torque_and_nothing_else():
    base = rig.true_motion(rig.EXAMPLE_RIG, 0.5, 1000.0, "multisine", 3, 1e-3)
    slow = rig.true_motion(rig.EXAMPLE_RIG, 0.5, 1000.0, "multisine", 3, 1e-3, sine=(0.01, 0.25))
    assert np.array_equal(slow[0], base[0])
    assert np.allclose(slow[1] - base[1], 0.01 * np.sin(2 * math.pi * 0.25 * base[0]), rtol=0, atol=1e-16)
    assert not np.array_equal(slow[2], base[2])


def test_a_drop_test_swings_the_pendulum_alone_and_loses_its_friction_work(tmp_path):
    p = dict(rig.EXAMPLE_RIG, fs1=3e-4, vs1=0.2)
    log = rig.make_log(p, 2.0, 1000.0, "drop", phi1=0.3, zero_error1_deg=0.2, release_deg=60.0)
    xs = log["states"]
    assert log["arm_locked"]
    assert np.all(xs[:, :2] == 0.0) and not np.any(log["tau"])
    assert xs[0, 2] == pytest.approx(math.pi - math.radians(60.0), rel=1e-15) and xs[0, 3] == 0.0
    # (J1 + m1 l1^2) th1'' = m1 g l1 sin th1 - F1 at every point.
    for x in xs[::97]:
        d = rig.locked_derivatives(x, p)
        lhs = (p["J1"] + p["m1"] * p["l1"] ** 2) * d[3]
        rhs = p["m1"] * p["g"] * p["l1"] * math.sin(x[2]) - stribeck(x[3], p["b1"], p["fc1"], p["fs1"], p["vs1"], p["eps"])
        assert d[:3] == [0.0, 0.0, x[3]] and lhs == pytest.approx(rhs, rel=1e-12, abs=1e-16)
    # The energy falls by the friction work (on a finer grid: the Coulomb law's tanh turns
    # over 0.2 ms at the reversals).
    h = 1e-4
    t = np.arange(10001) * h
    fine = rig.simulate(t, np.zeros_like(t), p, xs[0], locked=True)
    assert np.allclose(fine[::10], xs[:1001], rtol=0, atol=1e-9)
    e = np.array([rig.energy(x, p) for x in fine])
    loss = np.array([stribeck(w, p["b1"], p["fc1"], p["fs1"], p["vs1"], p["eps"]) * w for w in fine[:, 3]])
    work = -0.5 * h * (loss[1:] + loss[:-1])
    assert np.all(np.diff(e) <= 1e-15)
    assert np.max(np.abs(np.diff(e) - work)) < 1e-3 * np.max(np.abs(work))
    # The log: `t,theta1`, read with --arm-locked and l1 known.
    path = tmp_path / "drop.csv"
    rig.write_csv(log, path)
    lines = path.read_text().splitlines()
    assert lines[0] == "t,theta1" and len(lines) == len(xs) + 1
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert np.array_equal(data[:, 1], log["theta1"])
    args = rig.identify_args(path, params=p, arm_locked=True)
    assert "--arm-locked" in args and "l1=" in args[args.index("--known") + 1]
    with pytest.raises(ValueError):
        rig.true_motion(p, 0.1, 1000.0, "drop", sine=(0.01, 1.0))


def test_the_script_takes_the_terms_in_set(tmp_path):
    out = tmp_path / "log.csv"
    rig.main(["-o", str(out), "--duration", "1", "--set", "k0=1e-3,tau_bias=2e-3,fs0=6e-3,vs0=0.2",
              "--sine", "0.01,0.5"])
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    expected = rig.make_log(dict(rig.EXAMPLE_RIG, k0=1e-3, tau_bias=2e-3, fs0=6e-3, vs0=0.2), 1.0,
                            sine=(0.01, 0.5))
    assert np.array_equal(data[:, 2], expected["theta0"]) and np.array_equal(data[:, 1], expected["tau"])
    drop = tmp_path / "drop.csv"
    rig.main(["-o", str(drop), "--duration", "0.2", "--excitation", "drop", "--set", "fs1=2e-4,vs1=0.2"])
    assert drop.read_text().startswith("t,theta1\n")
    with pytest.raises(SystemExit):
        rig.main(["-o", str(out), "--set", "k1=1"])
