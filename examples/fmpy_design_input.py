"""Drive Furuta.fmu from FMPy with an excitation table `furuta design` wrote.

    cargo run --release -- fmu -o Furuta.fmu
    cargo run --release -- design --duration 5 -o excitation.csv
    python3 examples/fmpy_design_input.py Furuta.fmu excitation.csv

The table's rows `t,tau` become FMPy's input (a structured array with the fields
`time` and `tau`); a drive rig's table (`furuta design --params rig.toml` of a rig with a
current or voltage drive) is `t,current_command` or `t,voltage`, the input of that rig's FMU
(`furuta fmu --params rig.toml`). The co-simulation steps on the table's grid (its first
interval), so each communication point sets the row's input and the FMU holds it over the
step: the zero-order hold of the logs. Prints one line: the rows, the end time, the input and
its peak, the arm's range and peak speed, and the pendulum's largest swing from hanging.
Given a result path as a third argument, writes `t,INPUT,theta0,omega0,theta1,omega1` there (the state at each
row's time and the input applied from it).
"""

import math
import sys

import numpy as np
from fmpy import simulate_fmu

OUTPUTS = ["theta0", "omega0", "theta1", "omega1"]

# The FMU's input by drive: torque, current command, voltage.
INPUTS = ["tau", "current_command", "voltage"]


def read_table(path):
    """The table as FMPy's input: a structured array (time, INPUT), and the input's name."""
    data = np.genfromtxt(path, delimiter=",", names=True)
    names = data.dtype.names
    found = [n for n in INPUTS if n in names]
    if "t" not in names or len(found) != 1:
        sys.exit(f"{path}: a `t,tau`, `t,current_command` or `t,voltage` table is needed "
                 f"(columns: {', '.join(names)})")
    name = found[0]
    table = np.zeros(len(data), dtype=[("time", np.double), (name, np.double)])
    table["time"], table[name] = data["t"], data[name]
    return table, name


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
    table, name = read_table(path)
    result = run(fmu, table)
    swing = np.max(np.abs(result["theta1"] - math.pi))
    print(f"design input: rows={len(table)} t_end={result['time'][-1]:.3f} "
          f"peak_{name}={np.max(np.abs(table[name])):.6f} "
          f"theta0=[{np.min(result['theta0']):.6f},{np.max(result['theta0']):.6f}] "
          f"peak_omega0={np.max(np.abs(result['omega0'])):.6f} swing={swing:.6f}")
    if len(argv) > 3:
        n = min(len(result), len(table))
        rows = np.column_stack([result["time"][:n], table[name][:n]] + [result[k][:n] for k in OUTPUTS])
        np.savetxt(argv[3], rows, delimiter=",", header=f"t,{name}," + ",".join(OUTPUTS), comments="", fmt="%.17g")
        print(f"wrote {argv[3]}")


if __name__ == "__main__":
    main(sys.argv)
