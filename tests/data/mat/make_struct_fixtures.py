"""Writes the MAT-file fixtures of Simulink's struct logs for tests/cli/log_mat_struct.rs with
scipy.io.savemat, a writer independent of the reader under test.

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install scipy numpy
    /tmp/venv/bin/python tests/data/mat/make_struct_fixtures.py

Every fixture holds the first 200 samples of synth.csv (a `furuta synth` log, t,tau,theta0,theta1
in SI units) as Simulink and MATLAB users store them: a To Workspace block's "Structure With
Time" (`simout.time`, `simout.signals.values` N×3), its "Structure" (the same, the time empty)
and "Array" (a plain N×4 matrix), a struct nested three deep, a Scope's struct array of signals
(one per port), and a timeseries object as MATLAB's `save` writes it (an opaque MCOS object,
hand-written here since savemat writes none) beside one of the older class objects
(`mxOBJECT_CLASS`, savemat's MatlabObject). The tests read the committed files.
"""

import os
import struct

import numpy as np
import scipy.io
from scipy.io.matlab import MatlabObject

HERE = os.path.dirname(os.path.abspath(__file__))
log = np.loadtxt(os.path.join(HERE, "synth.csv"), delimiter=",", skiprows=1)[:200]
t, tau, theta0, theta1 = log.T
col = lambda v: v.reshape(-1, 1)
values = np.column_stack([tau, theta0, theta1])


def to_workspace(time):
    """A To Workspace block's struct: `time`, and `signals` with the values N×3."""
    return {
        "time": time,
        "signals": {"values": values, "dimensions": 3.0, "label": "", "blockName": "furuta_rig/To Workspace"},
        "blockName": "furuta_rig/To Workspace",
    }


def save(name, variables, compress=True):
    scipy.io.savemat(os.path.join(HERE, name), variables, do_compression=compress, oned_as="column")


# Structure With Time (compressed, as MATLAB's `save` writes by default), Structure (the time
# empty) and Array; a struct nested three deep (uncompressed).
save(
    "simulink.mat",
    {
        "simout": to_workspace(col(t)),
        "simout_structure": to_workspace(np.zeros((0, 0))),
        "simout_array": np.column_stack([t, values]),
        "rig": {"run": {"log": {"t": col(t), "y": values.T}, "operator": "test"}, "rate": 200.0},
    },
)
save("simulink_plain.mat", {"rig": {"run": {"log": {"t": col(t), "y": values.T}}}}, compress=False)

# A Scope's "Structure With Time" with two ports: `signals` a 1×2 struct array.
signals = np.zeros((1, 2), dtype=[("values", object), ("dimensions", object), ("label", object)])
signals[0, 0] = (col(tau), 1.0, "u")
signals[0, 1] = (np.column_stack([theta0, theta1]), 2.0, "y")
save("scope.mat", {"ScopeData": {"time": col(t), "signals": signals, "blockName": "furuta_rig/Scope"}})


# A timeseries: as an old-style class object (mxOBJECT_CLASS) and as MATLAB saves one since
# R2010 (an opaque MCOS object, mxOPAQUE_CLASS 17, its data a reference into the file's
# unnamed subsystem variable), the log's vectors beside it.
fields = np.zeros((1, 1), dtype=[("Time", object), ("Data", object)])
fields[0, 0] = (col(t), values)
save("timeseries_object.mat", {"ts": MatlabObject(fields, "timeseries"), "theta1": col(theta1)}, compress=False)


def element(kind, data):
    """A Level 5 element: tag and data padded to 8 bytes (little-endian)."""
    return struct.pack("<II", kind, len(data)) + data + b"\0" * (-len(data) % 8)


def text(s):
    return element(1, s.encode())  # miINT8


def opaque(name, classname):
    """An miMATRIX of class mxOPAQUE_CLASS: flags, the name, type system and class name, and
    the uint32 reference MATLAB writes as its data."""
    flags = element(6, struct.pack("<II", 17, 0))
    ref = np.array([0xDD000000, 2, 1, 1, 1, 1], dtype="<u4")
    data = element(6, struct.pack("<II", 13, 0)) + element(5, struct.pack("<ii", 6, 1)) + text("")
    data += element(6, ref.tobytes())  # miUINT32
    return element(14, flags + text(name) + text("MCOS") + text(classname) + element(14, data))


path = os.path.join(HERE, "timeseries.mat")
save("timeseries.mat", {"t": col(t), "theta0": col(theta0), "theta1": col(theta1)}, compress=False)
with open(path, "ab") as f:
    f.write(opaque("simout", "timeseries"))
    f.write(opaque("logsout", "Simulink.SimulationData.Dataset"))
print("wrote the struct fixtures in", HERE)
