"""`furuta linearize --json`'s controllability rank agrees with numpy's matrix_rank.

For each rig (torque, with friction with and without --coulomb-slope, the QUBE-Servo 2's voltage
with and without its inductance, Table I on a current loop) the controllability matrix
K = [B, AB, ..., A^(n-1) B] is built here from the JSON's A and B, each column scaled to unit
length as the reported rule says, and numpy.linalg.matrix_rank (tol = S.max() * max(M, N) * eps)
of it must be the reported rank. The rank is also checked to be the full n of these rigs, and
numpy's plain matrix_rank of the unscaled K where its columns are within 1e6 of each other in
length (beyond that the plain tolerance buries the smallest singular values in rounding).
"""

import json

import numpy as np
import pytest

from conftest import REPO, run_cli

RIGS = REPO / "resources" / "rigs"
CASES = [
    ("table1.toml", []),
    ("table1-friction.toml", []),
    ("table1-friction.toml", ["--coulomb-slope"]),
    ("qube-servo-2.toml", []),
    ("qube-servo-2-inductance.toml", []),
    ("table1-current.toml", []),
]


@pytest.mark.parametrize("rig,args", CASES, ids=[f"{r}{' '.join(a)}" for r, a in CASES])
def test_reported_rank_is_numpys_matrix_rank(tmp_path, rig, args):
    out = tmp_path / "lin.json"
    text = run_cli("linearize", "--params", RIGS / rig, *args, "--json", out).stdout
    lin = json.loads(out.read_text())
    a, b = np.array(lin["A"]), np.array(lin["B"])
    n = a.shape[0]
    assert n == len(lin["state"]) and b.shape == (n, 1)
    cols = [b[:, 0]]
    for _ in range(n - 1):
        cols.append(a @ cols[-1])
    k = np.column_stack(cols)
    norms = np.linalg.norm(k, axis=0)
    scaled = k / np.where(norms > 0, norms, 1.0)
    assert np.linalg.matrix_rank(scaled) == lin["controllability_rank"], (rig, args, lin["controllability_rank"])
    assert lin["controllability_rank"] == n, (rig, args)
    assert f"controllability rank: {n} of {n}" in text and "matrix_rank" in text, text
    if norms.max() / norms.min() < 1e6:
        assert np.linalg.matrix_rank(k) == lin["controllability_rank"], (rig, args)
