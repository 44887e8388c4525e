"""Drive Furuta.fmu from FMPy: the paper's experiment, then a rig with arm
friction started from another state; read the encoder outputs; plot.

    cargo run --release -- fmu -o Furuta.fmu
    python3 examples/fmpy_simulate.py Furuta.fmu

Prints one line per run (the state and the encoder counts at the end). Given a
figure path after the FMU's (`python3 examples/fmpy_simulate.py Furuta.fmu figure.png`),
and if matplotlib is installed, writes the figure there; without
matplotlib it says so and skips the plot. Without a figure path it writes no file.
"""

import math
import sys

import numpy as np
from fmpy import simulate_fmu

OUTPUTS = ["theta0", "omega0", "theta1", "omega1", "counts0", "counts1", "tau"]


def paper_pulse():
    """tau = 0.17 N.m on [0, 0.2 s), then 0 (Table II). The two rows at 0.2 s
    make a step: FMPy takes the value after the event there."""
    dtype = [("time", np.double), ("tau", np.double)]
    return np.array([(0.0, 0.17), (0.2, 0.17), (0.2, 0.0), (3.0, 0.0)], dtype=dtype)


def run(fmu, start_values):
    """3 s of the pulse with these start values (parameters and initial state), 1 ms output."""
    return simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=3.0, output_interval=1e-3,
                        input=paper_pulse(), start_values=start_values, output=OUTPUTS)


def report(label, result):
    """One line: the initial pendulum angle, the state and encoder counts at the end."""
    end = result[-1]
    print(f"{label}: theta1(0)={result['theta1'][0]:.6f} t={end['time']:.3f} "
          f"theta0={end['theta0']:.6f} theta1={end['theta1']:.6f} "
          f"counts0={int(end['counts0'])} counts1={int(end['counts1'])}")


def plot(runs, path):
    """θ0 and θ1 of each run over time, and the encoder counts, if matplotlib is there."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
        return
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 8))
    for label, r in runs:
        axes[0].plot(r["time"], r["theta0"], label=label)
        axes[1].plot(r["time"], r["theta1"], label=label)
        axes[2].step(r["time"], r["counts1"], where="post", label=label)
    axes[0].set_ylabel("θ0 [rad]")
    axes[1].set_ylabel("θ1 [rad]")
    axes[2].set_ylabel("pendulum encoder [counts]")
    axes[2].set_xlabel("t [s]")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path)
    print(f"wrote {path}")


def main(argv):
    if len(argv) < 2:
        sys.exit(f"usage: {argv[0]} Furuta.fmu [figure.png]  (make it with: cargo run --release -- fmu -o Furuta.fmu)")
    fmu = argv[1]
    figure = argv[2] if len(argv) > 2 else None

    # The paper's experiment on the FMU's defaults (Table I, hanging at rest).
    paper = run(fmu, {})
    report("paper", paper)

    # A parameter (arm viscous friction b0) and the initial state set through start values.
    friction = run(fmu, {"b0": 2e-4, "theta1": math.pi - 0.3, "omega1": 0.0})
    report("friction", friction)

    if figure is not None:
        plot([("paper (Table I)", paper), ("b0 = 2e-4, θ1(0) = π − 0.3", friction)], figure)


if __name__ == "__main__":
    main(sys.argv)
