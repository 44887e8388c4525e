"""The Furuta pendulum toolkit from Python: identify a rig's parameters from its logs,
simulate and linearize the model, and pack the FMU.

The names and defaults are the command line's (``furuta identify``, ``furuta synth``, …);
every quantity is in SI units: time [s], torque [N·m], voltage [V], current [A], angles
[rad] (θ1 = 0 upright, the rest at ±π).

    >>> import furuta
    >>> log = furuta.Log.read("log.csv")                # or furuta.Log(t, tau=…, theta0=…, theta1=…)
    >>> fit = furuta.identify(log)
    >>> fit.parameters["b1"]["value"], fit.parameters["b1"]["stderr"]
    >>> fit.write_params("rig.toml"); furuta.fmu("Furuta.fmu", rig=fit)
"""

from . import _furuta
from ._furuta import Fit, Log, PoorFit, Rig, __version__, design, fmu, linearize, simulate, synth, validate

__all__ = ["Log", "Fit", "Rig", "PoorFit", "identify", "simulate", "synth", "validate", "linearize", "fmu",
           "design", "__version__"]

def identify(logs, params=None, known=None, fix=None, free=None, method="oe", **options):
    """Fits the rig's parameters to ``logs`` (a Log or a list of them), as ``furuta identify``:
    ``params`` a Rig or a parameter file's path (known values, the drive, the encoders, the
    delays), ``known`` name → value [SI] held fixed, ``fix`` and ``free`` lists of names,
    ``method`` "ls", "consistent" or "oe" (default: all three stages), and the options
    ``tau_delay`` [samples], ``horizons`` [s], ``process_noise`` [N·m], ``max_iterations``,
    ``theta1_offset`` ("auto", "none" or [rad]). Returns a Fit; raises furuta.PoorFit
    (carrying ``.fit``) for a fit whose numbers mean nothing. The fit runs with the GIL
    released; Ctrl-C interrupts it."""
    if params is not None and not isinstance(params, Rig):
        params = str(params)
    if isinstance(fix, str):
        fix = [s.strip() for s in fix.split(",") if s.strip()]
    if isinstance(free, str):
        free = [s.strip() for s in free.split(",") if s.strip()]
    return _furuta.identify(logs, params=params, known=known, fix=fix, free=free, method=method, **options)
