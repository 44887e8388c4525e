"""The loop a Python user runs, as a tutorial: a rig with friction simulated in FMPy, its
recorded result identified with `furuta.identify`, and the fitted rig's FMU run again in FMPy
to reproduce the recording.

    pip install ./python fmpy
    python3 examples/python_identify.py

It writes its files into out/, or into the folder given as its argument.

Every quantity is in SI units: time [s], torque [N·m], angles [rad] (θ1 = 0 upright).
"""

import sys
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

import furuta

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
out.mkdir(parents=True, exist_ok=True)

# 1. The "real" rig: Table I with viscous and Coulomb friction on both joints, packed as an FMU
#    (the library the package carries is the FMU's binary; no `furuta` program is needed).
truth = furuta.Rig(b0=4e-4, fc0=2e-3, b1=3e-5, fc1=1e-4)
furuta.fmu(out / "rig.fmu", rig=truth)

# 2. An experiment in FMPy: 12 s of a multisine torque around the hanging rest, recorded at 1 kHz.
t = np.arange(0.0, 12.0005, 1e-3)
tau = 0.04 * (np.sin(2 * np.pi * 0.6 * t) + 0.7 * np.sin(2 * np.pi * 1.7 * t + 1) + 0.5 * np.sin(2 * np.pi * 3.1 * t + 2))
signal = np.array(list(zip(t, tau)), dtype=[("time", np.double), ("tau", np.double)])
recorded = simulate_fmu(str(out / "rig.fmu"), fmi_type="CoSimulation", stop_time=12.0, output_interval=1e-3,
                        input=signal, output=["theta0", "theta1", "tau"], start_values={"theta1": np.pi})

# 3. The recording as a log: FMPy's result array has named columns (`time`, `tau`, `theta0`,
#    `theta1`); FMPy records an input with the step it acted on, hence tau_acts="before".
log = furuta.Log(recorded, tau_acts="before", source="FMPy result")
print(log)

# 4. The fit, as `furuta identify` makes it, and the parameter file it writes.
fit = furuta.identify(log)
print("status:", fit.status_line)  # fit.table() is the command line's whole report, notes and all
for name in ["I0", "J1", "l1", "b0", "fc0", "b1", "fc1"]:
    p = fit.parameters[name]
    print(f"{name:>4} = {p['value']:.6e} ± {p['stderr']:.1e} {p['unit']:<10} (true {truth[name]:.6e})")
fit.write_params(out / "fitted.toml")

# 5. The fitted rig's FMU in FMPy again, with the same input: it reproduces the recording.
furuta.fmu(out / "fitted.fmu", rig=fit)
replay = simulate_fmu(str(out / "fitted.fmu"), fmi_type="CoSimulation", stop_time=12.0, output_interval=1e-3,
                      input=signal, output=["theta0", "theta1"], start_values={"theta1": np.pi})
for name in ["theta0", "theta1"]:
    error = np.max(np.abs(replay[name] - recorded[name]))
    print(f"largest {name} difference between the recording and the fitted FMU: {error:.2e} rad")
