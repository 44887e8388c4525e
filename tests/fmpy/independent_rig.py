#!/usr/bin/env python3
"""An independent Furuta pendulum rig: logs that the project did not write.

The paper's equations (Antonio-Cruz et al. 2015, eqs. 10-11) with viscous and smooth
Coulomb friction on both joints, optionally a spring and a bias torque on the arm and a
Stribeck rise of either joint's Coulomb torque at low speed, written out here from the
model's statement alone and
integrated with SciPy (solve_ivp, DOP853, rtol = atol = 1e-12, restarted at every sample
instant, since the torque is held over each sample), then read through quantisers of
x4-decoded incremental encoders that count from wherever they powered up:

    tau + tau_bias - k0 th0 - F0 = alpha th0'' + beta w0 w1 + gamma th1'' - sigma w1^2
                             - F1 = gamma th0'' + (m1 l1^2 + J1) th1'' - beta/2 w0^2 - m1 g l1 sin th1
    alpha = I0 + m1 L0^2 + m1 l1^2 sin^2 th1,  beta = m1 l1^2 sin 2th1,
    gamma = m1 L0 l1 cos th1,                  sigma = m1 L0 l1 sin th1,
    Fi = bi wi + ci(wi) tanh(wi / eps)         (eps = 0.01 rad/s, the project's default)
    ci(w) = fci                                where fsi = 0 (no Stribeck term),
    ci(w) = fci + (fsi - fci) exp(-(w/vsi)^2)  where fsi > 0 (static torque fsi at rest,
                                               falling to fci over the Stribeck speed vsi)

The arm spring k0 [N.m/rad] pulls the arm back to th0 = 0 (a cable), tau_bias [N.m] is a
constant unlogged torque on the arm; both are 0 by default, fs0 = fs1 = 0 and vs0 = vs1 =
0.1 rad/s, which is the model without them, step for step. The energy adds the spring's
1/2 k0 th0^2, so that dE/dt = (tau + tau_bias) w0 - F0 w0 - F1 w1.

With the arm locked (excitation `drop`, a drop test: the pendulum released at rest from
th1(0), the arm held at th0 = 0, no torque) the pendulum alone obeys

    (J1 + m1 l1^2) th1'' = m1 g l1 sin th1 - F1

th1 = 0 upright, hanging rest th1 = pi. The logged torque tau_k acts on [t_k, t_k+1); an
unlogged torque noise (Gaussian, held per sample, numpy's default_rng(seed)) adds to it.
Encoder of `lines` lines, x4: Delta = 2 pi / (4 lines); it powers up (count 0) at `zero`,
its edges at zero + (phi + n) Delta for a phase phi in [0, 1) of a count:
count = floor((theta - zero - phi Delta) / Delta). The logger stores nominal + Delta count,
nominal being where it believes the encoder powered up: 0 for the arm (zero = 0), pi for the
pendulum, whose encoder powered up at zero = pi + (zero error). Without a zero error the
stored angle is zero + Delta floor((theta - zero - phi Delta) / Delta); with one, it is off
by the zero error too. Read as cell centres (stored + Delta/2, as identify reads them) the
pendulum's angle is then off by -(zero error + phi Delta); the arm's offset does not matter.

It shares no code with the project: NumPy and SciPy only. As a script it writes a CSV log
`t,tau,theta0,theta1` (s, N.m, rad, rad), the format `furuta identify` reads by default:

    python3 tests/fmpy/independent_rig.py -o log.csv --duration 12 --excitation multisine \
        --seed 3 --lines0 500 --lines1 1024 --phi1 0.25 --zero-error1-deg 0.5 \
        --tau-noise 1e-3 --set b0=4e-4,fc0=3e-3

A slow sine adds to any torque excitation with `--sine AMPLITUDE,FREQUENCY` (N.m, Hz): slow
reversals of the arm, for a Stribeck term to matter. A drop test (`--excitation drop`, arm
locked, released `--release-deg` from hanging) writes `t,theta1` only, as `furuta identify
--arm-locked` reads by default:

    python3 tests/fmpy/independent_rig.py -o drop.csv --excitation drop --duration 15 \
        --release-deg 90 --phi1 0.3 --set b1=1.2e-5,fc1=7e-5,fs1=2e-4,vs1=0.2

(a Python without NumPy and SciPy runs it with the repository's .venv/bin/python).
"""

import argparse
import math
import os
import sys
from pathlib import Path

try:
    import numpy as np
    from scipy.integrate import solve_ivp
except ImportError as missing:
    # Run as a script by a Python without them: use the repository's .venv if it has them.
    venv = Path(__file__).resolve().parents[2] / ".venv"
    if __name__ == "__main__" and (venv / "bin" / "python").is_file() and Path(sys.prefix).resolve() != venv.resolve():
        os.execv(str(venv / "bin" / "python"), [str(venv / "bin" / "python"), __file__, *sys.argv[1:]])
    raise SystemExit(f"{missing}: this rig needs NumPy and SciPy (python3 -m venv .venv && "
                     ".venv/bin/pip install numpy scipy)") if __name__ == "__main__" else missing

# Table I of the paper (SI units), frictionless, with the project's default eps.
# The optional terms (spring, bias, Stribeck) are off: k0 = tau_bias = fs0 = fs1 = 0.
TABLE1 = dict(I0=0.4592e-3, L0=0.1414, m1=0.038, l1=0.1475, J1=0.2755e-3, g=9.81,
              b0=0.0, fc0=0.0, b1=0.0, fc1=0.0, eps=0.01,
              k0=0.0, tau_bias=0.0, fs0=0.0, fs1=0.0, vs0=0.1, vs1=0.1)
# The project's "example rig": Table I with these inertias and this friction.
EXAMPLE_RIG = dict(TABLE1, I0=6e-4, J1=2.2e-4, l1=0.13, b0=4e-4, fc0=3e-3, b1=2e-5, fc1=1e-4)
# Table I with the friction of the accuracy cases (a), (b) and (d).
TABLE1_FRICTION = dict(TABLE1, b0=3.5e-4, fc0=1.5e-3, b1=1.2e-5, fc1=7e-5)
RIGS = {"table1": TABLE1, "example": EXAMPLE_RIG, "table1-friction": TABLE1_FRICTION}

FITTED = ("I0", "J1", "l1", "b0", "fc0", "b1", "fc1")
KNOWN = ("m1", "L0", "g", "eps")
TERMS = ("k0", "tau_bias", "fs0", "fs1", "vs0", "vs1")


def coulomb(w, fc, fs=0.0, vs=0.1):
    """A joint's Coulomb torque at rate w: fc, or with a Stribeck term (fs > 0)
    fc + (fs - fc) exp(-(w/vs)^2)."""
    if fs > 0.0:
        return fc + (fs - fc) * math.exp(-(w / vs) ** 2)
    return fc


def friction(w, p, joint):
    """Friction torque of joint 0 (arm) or 1 (pendulum) at rate w: b w + c(w) tanh(w/eps)."""
    j = str(joint)
    c = coulomb(w, p["fc" + j], p.get("fs" + j, 0.0), p.get("vs" + j, 0.1))
    return p["b" + j] * w + c * math.tanh(w / p["eps"])


def derivatives(x, tau, p):
    """State derivative of x = (th0, w0, th1, w1) under the arm torque tau (scalar maths)."""
    th0, w0, th1, w1 = x
    m1, L0, l1 = p["m1"], p["L0"], p["l1"]
    s, c = math.sin(th1), math.cos(th1)
    alpha = p["I0"] + m1 * L0 * L0 + m1 * l1 * l1 * s * s
    beta = 2.0 * m1 * l1 * l1 * s * c  # m1 l1^2 sin 2th1
    gamma = m1 * L0 * l1 * c
    sigma = m1 * L0 * l1 * s
    d = p["J1"] + m1 * l1 * l1
    f0 = friction(w0, p, 0)
    f1 = friction(w1, p, 1)
    k0, bias = p.get("k0", 0.0), p.get("tau_bias", 0.0)
    if k0 != 0.0 or bias != 0.0:
        tau = tau + bias - k0 * th0
    # [alpha gamma; gamma d] (th0'', th1'') = (r0, r1)
    r0 = tau - f0 - beta * w0 * w1 + sigma * w1 * w1
    r1 = -f1 + 0.5 * beta * w0 * w0 + m1 * p["g"] * l1 * s
    det = alpha * d - gamma * gamma
    a0 = (d * r0 - gamma * r1) / det
    a1 = (alpha * r1 - gamma * r0) / det
    return [w0, a0, w1, a1]


def locked_derivatives(x, p):
    """State derivative with the arm held at rest (a drop test): th0, w0 stay, and
    (J1 + m1 l1^2) th1'' = m1 g l1 sin th1 - F1."""
    _, _, th1, w1 = x
    m1, l1 = p["m1"], p["l1"]
    a1 = (m1 * p["g"] * l1 * math.sin(th1) - friction(w1, p, 1)) / (p["J1"] + m1 * l1 * l1)
    return [0.0, 0.0, w1, a1]


def energy(x, p):
    """Kinetic plus potential energy (V = m1 g l1 (cos th1 - 1) + 1/2 k0 th0^2), for checks."""
    th0, w0, th1, w1 = x
    m1, L0, l1 = p["m1"], p["L0"], p["l1"]
    k = 0.5 * p["I0"] * w0 ** 2 + 0.5 * p["J1"] * w1 ** 2 + 0.5 * m1 * (
        (w0 * L0) ** 2 + (l1 * w0 * math.sin(th1)) ** 2 + (l1 * w1) ** 2
        + 2 * w0 * w1 * L0 * l1 * math.cos(th1))
    return k + m1 * p["g"] * l1 * (math.cos(th1) - 1) + 0.5 * p.get("k0", 0.0) * th0 * th0


def simulate(t, tau, p, x0=(0.0, 0.0, math.pi, 0.0), rtol=1e-12, atol=1e-12, locked=False):
    """True states at the instants t (shape (n, 4)) with tau[k] held on [t[k], t[k+1]);
    `locked`: the arm held at rest (tau unused)."""
    t = np.asarray(t, dtype=float)
    tau = np.asarray(tau, dtype=float)
    xs = np.empty((len(t), 4))
    xs[0] = x0
    x = list(x0)
    h = None
    for k in range(len(t) - 1):
        u = float(tau[k])
        f = (lambda _t, y: locked_derivatives(y, p)) if locked else (lambda _t, y: derivatives(y, u, p))
        sol = solve_ivp(f, (t[k], t[k + 1]), x,
                        method="DOP853", rtol=rtol, atol=atol,
                        first_step=h)
        if not sol.success:
            raise RuntimeError(f"integration failed on [{t[k]}, {t[k + 1]}]: {sol.message}")
        x = sol.y[:, -1]
        xs[k + 1] = x
        # Start the next interval with the last accepted step, capped by its length.
        if k + 2 < len(t) and len(sol.t) > 1:
            h = min(float(np.max(np.diff(sol.t))), float(t[k + 2] - t[k + 1]))
    return xs


def counts(theta, lines, phase=0.0, zero=0.0):
    """Raw counts of a x4-decoded encoder of `lines` lines that powered up (count 0) at the
    angle `zero`, its edges at zero + (phase + n) Delta, Delta = 2 pi / (4 lines):
    floor((theta - zero - phase Delta) / Delta)."""
    delta = 2.0 * math.pi / (4 * lines)
    return np.floor((np.asarray(theta, dtype=float) - zero - phase * delta) / delta).astype(np.int64)


def quantise(theta, lines, phase=0.0, zero=0.0, logged_zero=None):
    """The angle a logger stores from `counts`: logged_zero + Delta counts, where logged_zero is
    where the logger believes the encoder powered up (default `zero`, i.e. no zero error):
    zero + Delta floor((theta - zero - phase Delta) / Delta) when the two agree."""
    delta = 2.0 * math.pi / (4 * lines)
    base = zero if logged_zero is None else logged_zero
    return base + delta * counts(theta, lines, phase, zero)


def multisine(t, rng, rms=0.05, f_lo=0.2, f_hi=4.0, period=None):
    """Equal-amplitude sines on the grid k/period within [f_lo, f_hi], random phases from
    rng, scaled to `rms` over the samples t (period defaults to the log's length)."""
    t = np.asarray(t, dtype=float)
    period = period or float(t[-1] - t[0]) or 1.0
    freqs = np.arange(math.ceil(f_lo * period - 1e-9), math.floor(f_hi * period + 1e-9) + 1) / period
    phases = rng.uniform(0.0, 2.0 * math.pi, len(freqs))
    u = np.sin(2 * math.pi * freqs[None, :] * t[:, None] + phases[None, :]).sum(axis=1)
    return u * (rms / math.sqrt(np.mean(u * u)))


def pulse(t, amplitude=0.17, width=0.2):
    """The paper's pulse: amplitude on [0, width), then 0 (sample by sample)."""
    t = np.asarray(t, dtype=float)
    return np.where(t < width - 1e-9, amplitude, 0.0)


def make_log(params=None, duration=12.0, rate=1000.0, excitation="multisine", seed=1,
             lines0=500, lines1=1024, phi0=0.0, phi1=0.0, zero_error1_deg=0.0,
             tau_noise=0.0, rms=0.05, f_lo=0.2, f_hi=4.0, amplitude=0.17, width=0.2,
             truth=None, sine=None, release_deg=90.0):
    """A log as a dict of arrays t, tau, theta0, theta1 (and the true `states`); `arm_locked`
    says whether it is a drop test (excitation `drop`: tau and theta0 are 0 and not written).

    `truth` may be a (t, tau, states) triple from an earlier call with the same rig,
    excitation and seed, to re-read the same motion through other encoders (a drop test's
    with excitation="drop")."""
    p = dict(EXAMPLE_RIG if params is None else params)
    if truth is None:
        truth = true_motion(p, duration, rate, excitation, seed, tau_noise, rms, f_lo, f_hi,
                            amplitude, width, sine, release_deg)
    t, tau, xs = truth
    # The arm's encoder counts from 0; the pendulum's powered up at pi + the zero error, and
    # the logger takes that for hanging (pi): the logged angle is off by the zero error.
    zero1 = math.pi + math.radians(zero_error1_deg)
    n0 = counts(xs[:, 0], lines0, phi0, 0.0)
    n1 = counts(xs[:, 2], lines1, phi1, zero1)
    return dict(t=t, tau=tau, theta0=quantise(xs[:, 0], lines0, phi0, 0.0),
                theta1=quantise(xs[:, 2], lines1, phi1, zero1, logged_zero=math.pi),
                counts0=n0, counts1=n1, states=xs, params=p, lines0=lines0, lines1=lines1,
                arm_locked=excitation == "drop")


def true_motion(p, duration=12.0, rate=1000.0, excitation="multisine", seed=1, tau_noise=0.0,
                rms=0.05, f_lo=0.2, f_hi=4.0, amplitude=0.17, width=0.2, sine=None,
                release_deg=90.0):
    """(t, logged tau, true states) from rest hanging; the noise is applied, not logged.

    `sine` = (amplitude [N.m], frequency [Hz]) adds amplitude sin(2 pi frequency t) to the
    torque. Excitation `drop`: the arm locked, no torque, the pendulum released at rest
    `release_deg` from hanging (th1(0) = pi - release)."""
    n = int(round(duration * rate))
    t = np.arange(n + 1) / rate
    rng = np.random.default_rng(seed)
    if excitation == "drop":
        if sine is not None or tau_noise > 0:
            raise ValueError("a drop test (arm locked) takes no torque: no sine, no torque noise")
        x0 = (0.0, 0.0, math.pi - math.radians(release_deg), 0.0)
        return t, np.zeros_like(t), simulate(t, np.zeros_like(t), p, x0, locked=True)
    if excitation == "multisine":
        tau = multisine(t, rng, rms, f_lo, f_hi)
    elif excitation == "pulse":
        tau = pulse(t, amplitude, width)
    else:
        raise ValueError(f"unknown excitation {excitation!r} (multisine, pulse or drop)")
    if sine is not None:
        tau = tau + sine[0] * np.sin(2 * math.pi * sine[1] * t)
    applied = tau + (rng.normal(0.0, tau_noise, len(t)) if tau_noise > 0 else 0.0)
    xs = simulate(t, applied, p)
    return t, tau, xs


def write_csv(log, path, units="rad"):
    """Writes `t,tau,theta0,theta1`: angles in radians (`rad`, theta1 = 0 upright, all SI),
    or as the raw x4 counts (`counts`, each encoder's count 0 where it powered up: hanging for
    the pendulum). A drop test (arm locked) writes `t,theta1` only."""
    if units == "rad":
        angles = [log["theta0"], log["theta1"]]
    elif units == "counts":
        angles = [log["counts0"].astype(float), log["counts1"].astype(float)]
    else:
        raise ValueError(f"unknown units {units!r} (rad or counts)")
    angle_fmt = "%.17g" if units == "rad" else "%d"
    if log.get("arm_locked"):
        np.savetxt(path, np.column_stack([log["t"], angles[1]]), delimiter=",", header="t,theta1",
                   comments="", fmt=["%.17g", angle_fmt])
        return
    data = np.column_stack([log["t"], log["tau"], *angles])
    np.savetxt(path, data, delimiter=",", header="t,tau,theta0,theta1", comments="",
               fmt=["%.17g", "%.17g", angle_fmt, angle_fmt])


def identify_args(log_path, lines0=500, lines1=1024, params=None, units="rad", arm_locked=False):
    """`furuta identify` arguments that read the log as a user reads a real rig's log, with
    the known m1, L0, g and eps given. A log in radians needs nothing else (identify finds
    the encoders' steps in the values); one in counts names the encoders' lines and reads
    the pendulum's count 0 as hanging. A drop test is read `--arm-locked`, with l1 known too."""
    p = dict(EXAMPLE_RIG if params is None else params)
    known = ",".join(f"{k}={p[k]!r}" for k in KNOWN + (("l1",) if arm_locked else ()))
    args = ["identify", str(log_path), "--known", known]
    if arm_locked:
        # A drop test determines the pendulum's inertia and friction for a given l1 only.
        args.append("--arm-locked")
    if units == "counts":
        args += ["--lines0", str(lines0), "--lines1", str(lines1), "--theta1-zero-hanging"]
    return args


def _parse_set(text):
    out = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        key, _, value = item.partition("=")
        if key not in TABLE1:
            raise argparse.ArgumentTypeError(f"unknown parameter {key!r} (one of {', '.join(TABLE1)})")
        out[key] = float(value)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(
        description="Writes a Furuta pendulum log (t,tau,theta0,theta1; SI) from an independent "
                    "SciPy simulation with x4 encoder quantisers and unlogged torque noise.")
    ap.add_argument("-o", "--output", required=True, help="CSV file to write")
    ap.add_argument("--rig", choices=sorted(RIGS), default="example",
                    help="starting parameters: example (default), table1, table1-friction")
    ap.add_argument("--set", type=_parse_set, default={}, metavar="K=V,...",
                    help="override parameters, e.g. I0=6e-4,b0=4e-4 (names: " + ", ".join(TABLE1) + ")")
    ap.add_argument("--duration", type=float, default=12.0, help="[s] (default 12)")
    ap.add_argument("--rate", type=float, default=1000.0, help="sample rate [Hz] (default 1000)")
    ap.add_argument("--excitation", choices=["multisine", "pulse", "drop"], default="multisine",
                    help="multisine (default), pulse, or drop: a drop test, the arm locked, no torque")
    ap.add_argument("--rms", type=float, default=0.05, help="multisine RMS [N.m] (default 0.05)")
    ap.add_argument("--band", default="0.2,4", help="multisine band [Hz] (default 0.2,4)")
    ap.add_argument("--amplitude", type=float, default=0.17, help="pulse torque [N.m] (default 0.17)")
    ap.add_argument("--width", type=float, default=0.2, help="pulse length [s] (default 0.2)")
    ap.add_argument("--sine", default=None, metavar="A,F",
                    help="add A sin(2 pi F t) to the torque: A [N.m], F [Hz] (slow reversals)")
    ap.add_argument("--release-deg", type=float, default=90.0,
                    help="drop test: the pendulum released at rest this far from hanging [deg] (default 90)")
    ap.add_argument("--seed", type=int, default=1, help="multisine phases and torque noise")
    ap.add_argument("--lines0", type=int, default=500, help="arm encoder lines, x4 decoded (default 500)")
    ap.add_argument("--lines1", type=int, default=1024, help="pendulum encoder lines, x4 decoded (default 1024)")
    ap.add_argument("--phi0", type=float, default=0.0, help="arm encoder edge phase, fraction of a count")
    ap.add_argument("--phi1", type=float, default=0.0, help="pendulum encoder edge phase, fraction of a count")
    ap.add_argument("--zero-error1-deg", type=float, default=0.0,
                    help="the pendulum's encoder powered up (count 0) this many degrees off hanging, "
                         "and the logger took that for hanging [deg]")
    ap.add_argument("--tau-noise", type=float, default=0.0,
                    help="unlogged Gaussian torque noise per sample [N.m] (default 0)")
    ap.add_argument("--units", choices=["rad", "counts"], default="rad",
                    help="angles in radians (default; theta1 = 0 upright) or as raw x4 counts "
                         "(count 0 where each encoder powered up: hanging for the pendulum)")
    a = ap.parse_args(argv)
    p = dict(RIGS[a.rig], **a.set)
    f_lo, f_hi = (float(v) for v in a.band.split(","))
    sine = tuple(float(v) for v in a.sine.split(",")) if a.sine else None
    log = make_log(p, a.duration, a.rate, a.excitation, a.seed, a.lines0, a.lines1, a.phi0, a.phi1,
                   a.zero_error1_deg, a.tau_noise, a.rms, f_lo, f_hi, a.amplitude, a.width,
                   sine=sine, release_deg=a.release_deg)
    write_csv(log, a.output, a.units)
    print(f"wrote {a.output}: {len(log['t'])} samples; identify it with:\n  furuta "
          + " ".join(identify_args(a.output, a.lines0, a.lines1, p, a.units, log["arm_locked"])),
          file=sys.stderr)


if __name__ == "__main__":
    main()
