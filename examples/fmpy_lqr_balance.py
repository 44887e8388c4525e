"""Balance the pendulum upright with an LQR, the FMU as the plant in FMPy.

    FURUTA_CLI=furuta python3 examples/fmpy_lqr_balance.py
    FURUTA_CLI=furuta python3 examples/fmpy_lqr_balance.py resources/rigs/qube-servo-2.toml

The rig is a parameter file, the optional argument (default resources/rigs/table1-friction.toml, a torque-driven rig
with friction; resources/rigs/qube-servo-2.toml is the QUBE-Servo 2 driven by its motor
voltage). The `furuta` command line (FURUTA_CLI, a command prefix such as `furuta` when it is
on PATH; without it `cargo run --release -q --` in the source tree, which builds it) writes the FMU of that rig
(`furuta fmu --params`) and the model's linearisation at upright through the rig's drive
(`furuta linearize --json`: the input u is the torque `tau` [N.m] or the motor `voltage` [V],
the smooth Coulomb law's slope dropped, as `furuta simulate --controller lqr` designs). The
gain is computed here in numpy alone: the zero-order-hold discretisation of (A, B) at the 1 ms
sample period (a matrix exponential by scaled Taylor series) and the discrete Riccati equation,
iterated to its fixed point, with Q = diag(1, 0.001, 100, 0.01) and R = 0.1 per (N.m)^2 scaled
by the linearisation's torque_per_input^2 (km/Rm for a voltage), as the command line does.

The FMU runs in Co-Simulation, 1 ms steps, from 0.1 rad off upright; each step reads the
state (fmi2GetReal), sets u = -K x (fmi2SetReal), saturated at 0.2 N.m for a torque or at the
FMU's v_max for a voltage, and steps. Prints the gain and the figures, and exits with status 1
unless |theta1| <= 1e-3 rad after 2 s. A drive whose motor current is a state (a current loop,
a motor with inductance) is refused: its FMU's input acts through that current.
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
    read or its drive is neither the torque nor a voltage without inductance (Lm = 0)."""
    try:
        params = tomllib.loads(Path(rig).read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        sys.exit(f"{rig}: cannot read the rig's parameter file: {e}")
    drive = params.get("drive", "torque")
    if drive not in ("torque", "voltage") or params.get("Lm", 0.0) != 0.0:
        sys.exit(f"{rig}: sets drive = \"{drive}\"{' with Lm > 0' if drive == 'voltage' else ''}; this example "
                 "drives the FMU's torque or the voltage of a motor without inductance, whose FMU has the four "
                 "mechanical states: give a torque-driven rig or one like resources/rigs/qube-servo-2.toml")
    return params


def linearization(rig, folder):
    """`furuta linearize --params RIG --json` at upright: A, B, the input's name (`tau` or
    `voltage`) and the torque per unit of input (1, or km/Rm [N.m/V])."""
    out = Path(folder) / "lin.json"
    cli("linearize", "--params", rig, "--json", out)
    lin = json.loads(out.read_text())
    assert lin["state"] == STATES and lin["input"][0] in ("tau", "voltage") and not lin["coulomb_slope"], lin
    return np.array(lin["A"]), np.array(lin["B"]), lin["input"][0], lin["torque_per_input"]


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
    """The LQR gain for the rig's linearisation at upright (without the Coulomb slope), 1 ms,
    and the input's name: R weighs the torque the input makes, R (dtau/du)^2 per unit of u^2."""
    load_rig(rig)
    a, b, name, per_input = linearization(rig, folder)
    ad, bd = discretize(a, b, PERIOD)
    k, _ = dlqr(ad, bd, Q, np.array([[R * per_input ** 2]]))
    radius = max(abs(np.linalg.eigvals(ad - bd @ k[None, :])))
    assert radius < 1.0, f"the loop is unstable: spectral radius {radius}"
    return k, name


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

    def input_name(self):
        """The FMU's input: `tau` [N.m], or `voltage` [V] for a voltage drive."""
        return "voltage" if "voltage" in self.vr else "tau"

    def input_limit(self):
        """The limit of the input: MAX_TORQUE [N.m], or the FMU's v_max [V]."""
        return self.parameter("v_max") if self.input_name() == "voltage" else MAX_TORQUE

    def set_input(self, u):
        self.fmu.setReal([self.vr[self.input_name()]], [u])

    def torque(self):
        """The torque on the arm [N.m] now (the FMU's output `tau` of a drive, or its input)."""
        return self.fmu.getReal([self.vr["tau"]])[0]

    def arm_acceleration(self, u):
        """The arm's acceleration der(omega0) [rad/s2] the FMU's model gives for the input u now."""
        self.set_input(u)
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
    rig = Path(argv[1]).resolve() if len(argv) > 1 else DEFAULT_RIG
    with tempfile.TemporaryDirectory() as folder:
        k, name = lqr_gain(rig, folder)
        print("K = [" + ", ".join(repr(float(v)) for v in k) + "]")
        plant = Plant(build_fmu(rig, folder), folder, {"theta0": 0.0, "omega0": 0.0, "theta1": 0.1, "omega1": 0.0})
        assert plant.input_name() == name, (plant.input_name(), name)
        limit = plant.input_limit()
        worst_after_2s, peak, peak_u, stop = 0.0, 0.0, 0.0, 3.0
        while plant.t < stop - PERIOD / 2:
            x = plant.state()
            e = np.array([wrap(x[0]), x[1], wrap(x[2]), x[3]])
            u = float(np.clip(-k @ e, -limit, limit))
            plant.set_input(u)
            peak, peak_u = max(peak, abs(plant.torque())), max(peak_u, abs(u))
            plant.step()
            if plant.t >= 2.0 - PERIOD / 2:
                worst_after_2s = max(worst_after_2s, abs(wrap(plant.state()[2])))
        final = plant.state()
        plant.close()
    print(f"rig: {rig}")
    command = f", peak |voltage| = {peak_u:.4f} V (limit {limit:g} V)" if name == "voltage" else ""
    print(f"from theta1 = 0.1 rad: max |theta1| after 2 s = {worst_after_2s:.3e} rad, peak |tau| = {peak:.4f} N.m"
          f"{command}, theta1({stop:g} s) = {final[2]:.3e} rad")
    if worst_after_2s <= 1e-3:
        print("holds: |theta1| <= 1e-3 rad after 2 s")
    else:
        print("does not hold: |theta1| > 1e-3 rad after 2 s")
        sys.exit(1)


if __name__ == "__main__":
    main(sys.argv)
