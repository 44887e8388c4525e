"""The optional terms of real rigs in FMPy: an arm spring k0 and a bias torque tau_bias
given as start values (FMI 2.0 Co-Simulation and Model Exchange, FMI 3.0 Co-Simulation)
hold the arm where the spring balances the bias, theta0 = tau_bias/k0, once the friction
has damped the swing out; a Stribeck torque below the Coulomb torque is refused."""

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException

from conftest import run_cli

# k0 = 0.01 N.m/rad against tau_bias = 5 mN.m: theta0 -> 0.5 rad. With the Table I arm
# (about 1.2e-3 kg.m2 with the hanging pendulum) the spring's natural frequency is about
# 2.9 rad/s; b0 = 3.5e-3 N.m.s/rad damps it at about 0.5 of critical, the pendulum's b1
# its swing at 0.45/s, and a smooth Coulomb torque fc0 (zero at rest) adds to both.
TERMS = {"k0": 0.01, "tau_bias": 5e-3, "b0": 3.5e-3, "fc0": 2e-4, "b1": 1e-3}
BALANCE = TERMS["tau_bias"] / TERMS["k0"]
STOP = 20.0


def settled(result):
    """The arm's angle and rate and the pendulum's rate at the end of the run."""
    last = result[-1]
    assert abs(last["time"] - STOP) < 1e-9
    return last["theta0"], last["omega0"], last["omega1"]


def simulate_terms(path, fmi_type):
    """The FMU at `path` with the spring and the bias of TERMS, run to STOP in FMPy."""
    return simulate_fmu(
        path,
        fmi_type=fmi_type,
        start_values=TERMS,
        stop_time=STOP,
        output_interval=0.01,
        output=["theta0", "omega0", "omega1"],
    )


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_the_arm_settles_where_the_spring_balances_the_bias(fmu_path, fmi_type):
    result = simulate_terms(fmu_path, fmi_type)
    theta0, omega0, omega1 = settled(result)
    assert abs(theta0 - BALANCE) < 1e-3 * BALANCE, f"{fmi_type}: theta0 = {theta0} rad, not {BALANCE}"
    assert abs(omega0) < 1e-3 and abs(omega1) < 1e-2, (omega0, omega1)
    # On the way the arm overshoots (damped below critical): it is the spring that holds it.
    assert max(result["theta0"]) > 1.05 * BALANCE


def test_the_fmi3_fmu_settles_the_same(tmp_path):
    path = tmp_path / "Furuta3.fmu"
    run_cli("fmu", "--fmi-version", "3", "-o", path)
    result = simulate_terms(str(path), "CoSimulation")
    theta0, _, _ = settled(result)
    assert abs(theta0 - BALANCE) < 1e-3 * BALANCE, f"FMI 3.0: theta0 = {theta0} rad"


def test_the_terms_are_tunable_parameters_appended_after_revision_3(fmu_path):
    md = read_model_description(fmu_path, validate=True)
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["encoder_period"].valueReference == 26
    for vr, name in enumerate(["k0", "tau_bias", "fs0", "fs1", "vs0", "vs1"], start=27):
        v = by_name[name]
        assert (v.valueReference, v.causality, v.variability) == (vr, "parameter", "tunable"), name
    assert by_name["k0"].min is None and by_name["tau_bias"].min is None
    assert float(by_name["fs1"].min) == 0.0 and float(by_name["vs1"].min) == 0.0


def test_a_stribeck_torque_below_the_coulomb_torque_is_refused(fmu_path):
    with pytest.raises(FMICallException):
        simulate_fmu(fmu_path, fmi_type="CoSimulation", start_values={"fc1": 2e-4, "fs1": 1e-4}, stop_time=0.01)
