"""Writes the MAT-file fixtures of tests/cli/log_mat.rs with scipy.io.savemat, a writer
independent of the reader under test.

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install scipy numpy
    target/release/furuta synth --duration 4 --rate 200 --seed 3 -o tests/data/mat/synth.csv
    /tmp/venv/bin/python tests/data/mat/make_fixtures.py

Every fixture holds the same log, the first samples of synth.csv (a `furuta synth` log, in
the project's CSV format t,tau,theta0,theta1 in SI units), laid out as MATLAB users store
logs: vectors, rows or columns of a matrix, a 3-D array, compressed or not, big-endian, in
double, single and integer classes, and a file of variables that are no channels. The tests read the committed files, so they need no scipy.
"""

import os

import numpy as np
import scipy.io

HERE = os.path.dirname(os.path.abspath(__file__))

# 800 samples, 5 ms apart, of a log with quantised encoder angles.
log = np.loadtxt(os.path.join(HERE, "synth.csv"), delimiter=",", skiprows=1)
t, tau, theta0, theta1 = log.T


def save(name, variables, compress):
    scipy.io.savemat(os.path.join(HERE, name), variables, do_compression=compress, oned_as="row")


# The whole log, converted as a whole (compressed, as MATLAB's `save` writes by default):
# time as a row vector, inputs as rows of u, outputs as rows of y.
save(
    "synth.mat",
    {"time": t, "u": np.vstack([tau, np.zeros_like(tau)]), "y": np.vstack([theta0, theta1, np.zeros_like(t)])},
    True,
)

# The first 200 samples in every layout.
n = 200
t, tau, theta0, theta1 = t[:n], tau[:n], theta0[:n], theta1[:n]
# Row vectors named as the channels: read without --mat.
save("vectors_row.mat", {"t": t, "tau": tau, "theta0": theta0, "theta1": theta1}, False)
# Column vectors, time named `time`, compressed.
col = lambda v: v.reshape(-1, 1)
save("vectors_column.mat", {"time": col(t), "tau": col(tau), "theta0": col(theta0), "theta1": col(theta1)}, True)
# Rows of matrices (Simulink's "Structure"/"Array" logging stores signals so).
save("rows.mat", {"time": t, "u": np.vstack([tau, -tau]), "y": np.vstack([theta0, theta1, theta0 + theta1])}, True)
# Columns of one matrix, uncompressed: Y(:,1) time, Y(:,2) torque, …
save("columns.mat", {"Y": np.column_stack([t, tau, theta0, theta1])}, False)
# A 3-D array y_all(channel, run, sample): run 1 is the log, run 2 its negative.
y_all = np.zeros((3, 2, n))
y_all[:, 0, :] = [tau, theta0, theta1]
y_all[:, 1, :] = [-tau, -theta0, -theta1]
save("array3d.mat", {"tout": t, "y_all": y_all}, True)
# Integer and single classes: time in int32 milliseconds, torque in single, the angles in
# raw ×4 encoder counts (int32 arm with 500 lines, int16 pendulum with 1024 lines, as the
# synthetic log's encoders quantise them).
counts0 = np.round(theta0 / (2 * np.pi / 2000)).astype(np.int32)
counts1 = np.round(theta1 / (2 * np.pi / 4096)).astype(np.int16)
save(
    "types.mat",
    {"t_ms": np.round(t * 1000).astype(np.int32), "tau": tau.astype(np.float32), "enc0": counts0, "enc1": counts1},
    False,
)


def big_endian(little):
    """The uncompressed little-endian Level 5 file `little` (numeric variables only) with
    every number byte-swapped and the header's byte-order mark `MI`: the file a big-endian
    machine writes (savemat writes the machine's own byte order only)."""
    import struct

    size = {1: 1, 2: 1, 3: 2, 4: 2, 5: 4, 6: 4, 7: 4, 9: 8, 12: 8, 13: 8, 16: 1}

    def swap(data, width):
        return b"".join(data[k : k + width][::-1] for k in range(0, len(data), width))

    def elements(body):
        out, at = b"", 0
        while at < len(body):
            (word,) = struct.unpack_from("<I", body, at)
            if word >> 16:
                kind, n = word & 0xFFFF, word >> 16
                out += struct.pack(">I", word) + swap(body[at + 4 : at + 4 + n], size[kind]).ljust(4, b"\0")
                at += 8
            else:
                kind, n = struct.unpack_from("<II", body, at)
                padded = (n + 7) // 8 * 8
                out += struct.pack(">II", kind, n) + swap(body[at + 8 : at + 8 + n], size[kind]).ljust(padded, b"\0")
                at += 8 + padded
        return out

    out, at = little[:124] + b"\x01\x00MI", 128
    while at < len(little):
        kind, n = struct.unpack_from("<II", little, at)
        assert kind == 14, "uncompressed variables only"
        padded = (n + 7) // 8 * 8
        body = elements(little[at + 8 : at + 8 + n])
        out += struct.pack(">II", kind, len(body)) + body
        at += 8 + padded
    return out


with open(os.path.join(HERE, "columns.mat"), "rb") as f:
    columns = f.read()
with open(os.path.join(HERE, "columns_be.mat"), "wb") as f:
    f.write(big_endian(columns))

# Variables that are not channels: a struct, a cell, text, a complex vector, a sparse matrix,
# a channel one sample short, a matrix, NaN in the pendulum angle; and a proper log beside them.
import scipy.sparse

bad = theta1.copy()
bad[36] = np.nan
save(
    "malformed.mat",
    {
        "t": t,
        "tau": tau,
        "theta0": theta0,
        "theta1": theta1,
        "meta": {"rig": "table1", "rate": 50.0},
        "notes": np.array([["a"], ["b"]], dtype=object),
        "label": "run 1",
        "z": theta0 + 1j * theta1,
        "S": scipy.sparse.csc_matrix(np.eye(3)),
        "short": theta0[:-1],
        "Y": np.column_stack([t, tau, theta0, theta1]),
        "nan_theta1": bad,
    },
    False,
)
print("wrote the fixtures in", HERE)
