"""The FMPy example runs and prints what it promises: examples/fmpy_simulate.py
reproduces the paper's experiment, honours a parameter and an initial state
set as start values, reports encoder counts that follow the angles, and plots
when matplotlib is there (and says it skips the plot when it is not)."""

import importlib.util
import math
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "fmpy_simulate.py"

# SEED.md: independent DOP853 solution (tolerance 1e-13) at 3 s.
THETA0_3S, THETA1_3S = 56.438953137, 4.296623577
LINE = re.compile(r"^(\w+): theta1\(0\)=(\S+) t=(\S+) theta0=(\S+) theta1=(\S+) counts0=(-?\d+) counts1=(-?\d+)$")


def run_example(fmu_path, *args, cwd):
    proc = subprocess.run([sys.executable, str(EXAMPLE), fmu_path, *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{EXAMPLE.name} failed:\n{proc.stdout}\n{proc.stderr}"
    runs = {}
    for line in proc.stdout.splitlines():
        m = LINE.match(line)
        if m:
            runs[m[1]] = dict(zip(["theta1_0", "t", "theta0", "theta1"], map(float, m.groups()[1:5])),
                              counts0=int(m[6]), counts1=int(m[7]))
    assert set(runs) == {"paper", "friction"}, proc.stdout
    return runs, proc.stdout


def test_fmpy_example_reproduces_the_paper_and_sets_start_values(fmu_path, tmp_path):
    runs, _ = run_example(fmu_path, str(tmp_path / "figure.png"), cwd=tmp_path)
    paper, friction = runs["paper"], runs["friction"]
    assert paper["t"] == 3.0 and friction["t"] == 3.0
    # Printed to 6 decimals: the reference to within 1e-6 and the rounding.
    assert abs(paper["theta0"] - THETA0_3S) < 2e-6 and abs(paper["theta1"] - THETA1_3S) < 2e-6
    assert paper["theta1_0"] == round(math.pi, 6)
    # The start values took effect: θ1(0) = π − 0.3, and arm friction slows the arm.
    assert abs(friction["theta1_0"] - (math.pi - 0.3)) < 1e-6
    assert friction["theta0"] < paper["theta0"] - 1.0
    # ×4 encoders of 500 and 1024 lines: counts = floor(θ / 2π · 4·CPR).
    for r in (paper, friction):
        assert abs(r["counts0"] - r["theta0"] / (2 * math.pi) * 2000) <= 1.0
        assert abs(r["counts1"] - r["theta1"] / (2 * math.pi) * 4096) <= 1.0


def test_fmpy_example_writes_nothing_without_a_figure_path(fmu_path, tmp_path):
    """Run in an empty working folder without a figure argument: it prints and writes no file."""
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    _, out = run_example(fmu_path, cwd=cwd)
    assert list(cwd.iterdir()) == [], out
    assert "wrote" not in out and "matplotlib" not in out


def test_fmpy_example_plots_only_with_matplotlib(fmu_path, tmp_path):
    figure = tmp_path / "figure.png"
    _, out = run_example(fmu_path, str(figure), cwd=tmp_path)
    if importlib.util.find_spec("matplotlib") is None:
        assert "matplotlib is not installed: no plot" in out
        assert not figure.exists()
    else:
        assert f"wrote {figure}" in out
        assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
