"""Balance the pendulum upright with an LQR, the FMU as the plant in FMPy.

    python3 examples/fmpy_lqr_balance.py [rig.toml]

The rig is a parameter file with friction (default resources/rigs/table1-friction.toml).
The `furuta` command line (FURUTA_CLI, a command prefix; default `cargo run --release -q --`
from the repository) writes the FMU of that rig (`furuta fmu --params`) and the model's
linearisation at upright (`furuta linearize --json`). The gain is computed here in numpy
alone: the zero-order-hold discretisation of (A, B) at the 1 ms sample period (a matrix
exponential by scaled Taylor series) and the discrete Riccati equation, iterated to its
fixed point. The design linearises the rig without its Coulomb friction (fc0 = fc1 = 0; the
smooth Coulomb law's slope at rest is a damping that a moving arm does not have), as
`furuta simulate --controller lqr` does.

The FMU runs in Co-Simulation, 1 ms steps, from 0.1 rad off upright; each step reads the
state (fmi2GetReal), sets tau = -K x, saturated at 0.2 N.m (fmi2SetReal), and steps. Prints
the gain and the figures, and exits with status 1 unless |theta1| <= 1e-3 rad after 2 s.
"""

import json
import math
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

REPO = Path(__file__).resolve().parents[1]
DEFAULT_RIG = REPO / "resources" / "rigs" / "table1-friction.toml"
STATES = ["theta0", "omega0", "theta1", "omega1"]
# The weights of `furuta simulate --controller lqr` (LqrWeights::default()).
Q = np.diag([1.0, 0.001, 100.0, 0.01])
R = 0.1
PERIOD = 1e-3  # [s] controller sample period = FMU communication step
MAX_TORQUE = 0.2  # [N.m]


def cli(*args):
    """Runs the `furuta` command line with `args` (FURUTA_CLI or cargo run from the repository)."""
    prefix = shlex.split(os.environ["FURUTA_CLI"]) if os.environ.get("FURUTA_CLI") else \
        ["cargo", "run", "--release", "-q", "--"]
    proc = subprocess.run(prefix + [str(a) for a in args], cwd=REPO, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"furuta {' '.join(map(str, args))} failed:\n{proc.stderr}")
    return proc


def load_rig(rig):
    """The parameters of the rig file `rig`; exits with a message naming it when it cannot be
    read or its drive is not the torque drive (these controllers compute a torque)."""
    try:
        params = tomllib.loads(Path(rig).read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        sys.exit(f"{rig}: cannot read the rig's parameter file: {e}")
    if params.get("drive", "torque") != "torque":
        sys.exit(f"{rig}: sets drive = \"{params['drive']}\"; this example computes a torque: give a parameter "
                 "file of a torque-driven rig (no `drive` key)")
    return params


def design_parameter_file(rig, folder):
    """The rig's parameter file without its Coulomb friction, written into `folder`."""
    params = load_rig(rig)
    params["fc0"] = params["fc1"] = 0.0
    path = Path(folder) / "design.toml"
    path.write_text("".join(f"{k} = {v!r}\n" if not isinstance(v, str) else f'{k} = "{v}"\n'
                            for k, v in params.items()))
    return path


def linearization(params, folder):
    """A, B of `furuta linearize --params PARAMS --json` at upright."""
    out = Path(folder) / "lin.json"
    cli("linearize", "--params", params, "--json", out)
    lin = json.loads(out.read_text())
    assert lin["state"] == STATES and lin["input"] == ["tau"], lin
    return np.array(lin["A"]), np.array(lin["B"])


def expm(m):
    """The matrix exponential by scaling and squaring a Taylor series."""
    s = max(0, int(math.ceil(math.log2(max(np.abs(m).sum(axis=1).max(), 1e-300)))) + 1)
    a = m / 2.0 ** s
    term = np.eye(len(m))
    total = term.copy()
    for k in range(1, 30):
        term = term @ a / k
        total = total + term
    for _ in range(s):
        total = total @ total
    return total


def discretize(a, b, h):
    """Ad = e^{A h}, Bd = int_0^h e^{A s} ds B: the zero-order hold, from exp([[A, B], [0, 0]] h)."""
    n, m = b.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n] = a * h
    block[:n, n:] = b * h
    e = expm(block)
    return e[:n, :n], e[:n, n:]


def dlqr(ad, bd, q, r):
    """The discrete LQR gain K (tau = -K x) and P: the Riccati difference equation from P = Q,
    iterated until P stops changing."""
    p = q.copy()
    for _ in range(1_000_000):
        s = r + bd.T @ p @ bd
        nxt = q + ad.T @ p @ ad - ad.T @ p @ bd @ np.linalg.solve(s, bd.T @ p @ ad)
        if np.linalg.norm(nxt - p) <= 1e-13 * np.linalg.norm(nxt):
            p = nxt
            break
        p = nxt
    else:
        sys.exit("the Riccati iteration did not converge")
    k = np.linalg.solve(r + bd.T @ p @ bd, bd.T @ p @ ad)
    return k.ravel(), p


def lqr_gain(rig, folder):
    """The LQR gain for the rig's linearisation at upright (without Coulomb friction), 1 ms."""
    a, b = linearization(design_parameter_file(rig, folder), folder)
    ad, bd = discretize(a, b, PERIOD)
    k, _ = dlqr(ad, bd, Q, np.array([[R]]))
    radius = max(abs(np.linalg.eigvals(ad - bd @ k[None, :])))
    assert radius < 1.0, f"the loop is unstable: spectral radius {radius}"
    return k


def wrap(theta):
    """theta [rad] wrapped into [-pi, pi)."""
    return (theta + math.pi) % (2.0 * math.pi) - math.pi


class Plant:
    """The FMU in Co-Simulation through FMPy's FMU2Slave, from a given initial state."""

    def __init__(self, fmu_path, folder, start):
        self.md = read_model_description(fmu_path)
        self.unzipdir = extract(fmu_path, unzipdir=str(Path(folder) / "unzipped"))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="plant")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.setReal([self.vr[n] for n in start], list(start.values()))
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.t = 0.0
        self.steps = 0

    def parameter(self, name):
        """The start value of the FMU's parameter `name`: the rig file's value, or Table I's
        where the file does not give it (`furuta fmu --params` makes them the defaults)."""
        return next(float(v.start) for v in self.md.modelVariables if v.name == name)

    def state(self):
        """(theta0, omega0, theta1, omega1) now."""
        return np.array(self.fmu.getReal([self.vr[n] for n in STATES]))

    def set_torque(self, tau):
        self.fmu.setReal([self.vr["tau"]], [tau])

    def arm_acceleration(self, tau):
        """The arm's acceleration der(omega0) [rad/s2] the FMU's model gives for the torque tau now."""
        self.set_torque(tau)
        return self.fmu.getReal([self.vr["der(omega0)"]])[0]

    def step(self):
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=PERIOD)
        self.steps += 1
        self.t = self.steps * PERIOD

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)


def build_fmu(rig, folder):
    """`furuta fmu --params RIG`: the FMU with the rig's parameters as its defaults."""
    path = Path(folder) / "Furuta.fmu"
    cli("fmu", "--params", rig, "-o", path)
    return path


def main(argv):
    rig = Path(argv[1]) if len(argv) > 1 else DEFAULT_RIG
    with tempfile.TemporaryDirectory() as folder:
        k = lqr_gain(rig, folder)
        print("K = [" + ", ".join(repr(float(v)) for v in k) + "]")
        plant = Plant(build_fmu(rig, folder), folder, {"theta0": 0.0, "omega0": 0.0, "theta1": 0.1, "omega1": 0.0})
        worst_after_2s, peak, stop = 0.0, 0.0, 3.0
        while plant.t < stop - PERIOD / 2:
            x = plant.state()
            e = np.array([wrap(x[0]), x[1], wrap(x[2]), x[3]])
            tau = float(np.clip(-k @ e, -MAX_TORQUE, MAX_TORQUE))
            plant.set_torque(tau)
            peak = max(peak, abs(tau))
            plant.step()
            if plant.t >= 2.0 - PERIOD / 2:
                worst_after_2s = max(worst_after_2s, abs(wrap(plant.state()[2])))
        final = plant.state()
        plant.close()
    print(f"rig: {rig}")
    print(f"from theta1 = 0.1 rad: max |theta1| after 2 s = {worst_after_2s:.3e} rad, peak |tau| = {peak:.4f} N.m, "
          f"theta1({stop:g} s) = {final[2]:.3e} rad")
    if worst_after_2s <= 1e-3:
        print("holds: |theta1| <= 1e-3 rad after 2 s")
    else:
        print("does not hold: |theta1| > 1e-3 rad after 2 s")
        sys.exit(1)


if __name__ == "__main__":
    main(sys.argv)
