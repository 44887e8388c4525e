"""Drive Furuta.fmu from FMPy with an excitation table `furuta design` wrote.

    cargo run --release -- fmu -o Furuta.fmu
    cargo run --release -- design --duration 20 -o excitation.csv
    python3 examples/fmpy_design_input.py Furuta.fmu excitation.csv [result.csv]

The table's rows `t,tau` become FMPy's input (a structured array with the fields
`time` and `tau`). The co-simulation steps on the table's grid (its first interval),
so each communication point sets the row's torque and the FMU holds it over the step:
the zero-order hold of the logs. Prints one line: the rows, the end time, the peak
torque, the arm's range and peak speed, and the pendulum's largest swing from hanging.
Given a result path, writes `t,tau,theta0,omega0,theta1,omega1` there (the state at
each row's time and the torque applied from it).
"""

import math
import sys

import numpy as np
from fmpy import simulate_fmu

OUTPUTS = ["theta0", "omega0", "theta1", "omega1"]


def read_table(path):
    """The table as FMPy's input: a structured array (time, tau)."""
    data = np.genfromtxt(path, delimiter=",", names=True)
    if "t" not in data.dtype.names or "tau" not in data.dtype.names:
        sys.exit(f"{path}: a `t,tau` table is needed (columns: {', '.join(data.dtype.names)})")
    table = np.zeros(len(data), dtype=[("time", np.double), ("tau", np.double)])
    table["time"], table["tau"] = data["t"], data["tau"]
    return table


def run(fmu, table):
    """The FMU driven by the table, from rest hanging, output on the table's grid."""
    step = float(table["time"][1] - table["time"][0])
    return simulate_fmu(fmu, fmi_type="CoSimulation", start_time=float(table["time"][0]),
                        stop_time=float(table["time"][-1]), output_interval=step, step_size=step,
                        input=table, output=OUTPUTS)


def main(argv):
    if len(argv) < 3:
        sys.exit(f"usage: {argv[0]} Furuta.fmu excitation.csv [result.csv]")
    fmu, path = argv[1], argv[2]
    table = read_table(path)
    result = run(fmu, table)
    swing = np.max(np.abs(result["theta1"] - math.pi))
    print(f"design input: rows={len(table)} t_end={result['time'][-1]:.3f} "
          f"peak_tau={np.max(np.abs(table['tau'])):.6f} "
          f"theta0=[{np.min(result['theta0']):.6f},{np.max(result['theta0']):.6f}] "
          f"peak_omega0={np.max(np.abs(result['omega0'])):.6f} swing={swing:.6f}")
    if len(argv) > 3:
        n = min(len(result), len(table))
        rows = np.column_stack([result["time"][:n], table["tau"][:n]] + [result[k][:n] for k in OUTPUTS])
        np.savetxt(argv[3], rows, delimiter=",", header="t,tau," + ",".join(OUTPUTS), comments="", fmt="%.17g")
        print(f"wrote {argv[3]}")


if __name__ == "__main__":
    main(sys.argv)
