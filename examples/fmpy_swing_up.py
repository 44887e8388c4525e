"""Swing the pendulum up from hanging at rest and catch it upright, the FMU as the plant in FMPy.

    FURUTA_CLI=furuta python3 examples/fmpy_swing_up.py
    FURUTA_CLI=furuta python3 examples/fmpy_swing_up.py resources/rigs/qube-servo-2.toml

An importer-side controller: Astrom and Furuta's energy swing-up ("Swinging up a pendulum by
energy control", Automatica 36, 2000), written here in a few lines, hands over to the LQR of
examples/fmpy_lqr_balance.py near upright. The rig is a parameter file, the optional argument (default
resources/rigs/table1-friction.toml, torque-driven; resources/rigs/qube-servo-2.toml drives the
QUBE-Servo 2's motor voltage); the `furuta` command line (FURUTA_CLI, or `cargo run` in the source tree without it) writes its FMU and its
linearisation, as in that example.

The law, with the settings of `furuta simulate --controller swing-up`:
  E = 1/2 (J1 + m1 l1^2) omega1^2 + m1 g l1 (cos theta1 - 1)   (the pendulum's energy, 0 upright)
  a = sat_amax(k E sign(omega1 cos theta1)) - 2 theta0 - 2 omega0   (the arm's acceleration;
      amax = 0.3 g / L0, k = amax / (0.1 * 2 m1 g l1); sign(0) = +1 starts the swing from rest)
  u = the input that gives the arm that acceleration: the FMU's own der(omega0) is affine
      in its input (the torque, or the voltage through the motor's km, Rm and back-EMF), so two
      evaluations of it (u = 0 and u = 1) give it, friction included,
then |u| <= 0.2 N.m for a torque, <= the FMU's v_max for a voltage (the command line's
v = Rm tau/km + km omega0, limited to v_max). The LQR takes over when |theta1| < 0.35 rad and
lets go beyond 0.7 rad.
Co-Simulation at 1 ms steps for 12 s. Prints the figures and exits with status 1 unless the
pendulum is upright (|theta1| <= 0.1 rad) from some time within 10 s to the end.
"""

import math
import sys
import tempfile
from pathlib import Path

import numpy as np

from fmpy_lqr_balance import DEFAULT_RIG, PERIOD, Plant, build_fmu, load_rig, lqr_gain, wrap

CATCH, RELEASE = 0.35, 0.7  # [rad] the LQR takes over below CATCH and lets go above RELEASE
ARM_POSITION_GAIN, ARM_RATE_GAIN = 2.0, 2.0  # [1/s2], [1/s] the term that keeps the arm from drifting
STOP = 12.0  # [s]
UPRIGHT = 0.1  # [rad]


def main(argv):
    rig = Path(argv[1]).resolve() if len(argv) > 1 else DEFAULT_RIG
    load_rig(rig)
    with tempfile.TemporaryDirectory() as folder:
        k, name = lqr_gain(rig, folder)
        plant = Plant(build_fmu(rig, folder), folder,
                      {"theta0": 0.0, "omega0": 0.0, "theta1": math.pi, "omega1": 0.0})
        m1, l1, j1, g, l0 = (plant.parameter(n) for n in ("m1", "l1", "J1", "g", "L0"))
        limit = plant.input_limit()
        peak_u = 0.0
        mgl = m1 * g * l1
        a_max = 0.3 * g / l0
        k_energy = a_max / (0.1 * 2.0 * mgl)
        balancing, caught_at, last_off, peak = False, math.nan, 0.0, 0.0
        while plant.t < STOP - PERIOD / 2:
            th0, w0, th1, w1 = plant.state()
            off = abs(wrap(th1))
            if off > UPRIGHT:
                last_off = plant.t
            if balancing and off > RELEASE:
                balancing = False
            elif not balancing and off < CATCH:
                balancing, caught_at = True, plant.t
            if balancing:
                u = -k @ np.array([wrap(th0), w0, wrap(th1), w1])
            else:
                energy = 0.5 * (j1 + m1 * l1 * l1) * w1 * w1 + mgl * (math.cos(th1) - 1.0)
                sign = 1.0 if w1 * math.cos(th1) >= 0.0 else -1.0
                a = float(np.clip(k_energy * energy * sign, -a_max, a_max)) - ARM_POSITION_GAIN * wrap(th0) \
                    - ARM_RATE_GAIN * w0
                free = plant.arm_acceleration(0.0)
                per_input = plant.arm_acceleration(1.0) - free
                u = (a - free) / per_input
            u = float(np.clip(u, -limit, limit))
            plant.set_input(u)
            peak, peak_u = max(peak, abs(plant.torque())), max(peak_u, abs(u))
            plant.step()
        final = plant.state()
        if abs(wrap(final[2])) > UPRIGHT:
            last_off = plant.t
        plant.close()
    upright_from = last_off + PERIOD
    print(f"rig: {rig}")
    print(f"swing-up from hanging at rest: caught by the LQR at t = {caught_at:.3f} s, upright (|theta1| <= {UPRIGHT} rad) "
          f"from t = {upright_from:.3f} s to {STOP:g} s, peak |tau| = {peak:.4f} N.m, "
          + (f"peak |voltage| = {peak_u:.4f} V, " if name == "voltage" else "")
          + f"theta1({STOP:g} s) = {wrap(final[2]):.3e} rad")
    if balancing and upright_from <= 10.0 and peak_u <= limit:
        print(f"upright within 10 s with |{name}| <= {limit:g} {'V' if name == 'voltage' else 'N.m'}")
    else:
        print("not upright within 10 s")
        sys.exit(1)


if __name__ == "__main__":
    main(sys.argv)
