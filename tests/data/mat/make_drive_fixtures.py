"""Writes the MAT-file fixtures of a voltage-drive log for tests/cli/drive_ident.rs with
scipy.io.savemat, a writer independent of the reader under test.

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install scipy numpy
    target/release/furuta synth --params resources/rigs/qube-servo-2.toml --set b0=1e-4,b1=1e-5 \
        --amplitude 8 --duration 4 --rate 500 --current-column --delay voltage=1,current=1 \
        --torque-noise 1e-4 --seed 5 -o tests/data/mat/qube_voltage.csv
    /tmp/venv/bin/python tests/data/mat/make_drive_fixtures.py

qube_voltage.csv is a `furuta synth` log of the QUBE-Servo 2 (t,voltage,theta0,theta1,current
in SI units). The fixtures hold it as MATLAB users store logs: Simulink-style rows of `u` and
`y` (qube_rows.mat), and vectors named as the channels (qube_vectors.mat).
"""

import os

import numpy as np
import scipy.io

HERE = os.path.dirname(os.path.abspath(__file__))
log = np.loadtxt(os.path.join(HERE, "qube_voltage.csv"), delimiter=",", skiprows=1)
t, voltage, theta0, theta1, current = log.T

scipy.io.savemat(
    os.path.join(HERE, "qube_rows.mat"),
    {"time": t, "u": voltage.reshape(1, -1), "y": np.vstack([theta0, theta1, current])},
    do_compression=True,
    oned_as="row",
)
scipy.io.savemat(
    os.path.join(HERE, "qube_vectors.mat"),
    {"t": t, "voltage": voltage, "theta0": theta0, "theta1": theta1, "current": current},
    do_compression=False,
    oned_as="column",
)
