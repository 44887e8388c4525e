//! fmi2GetDirectionalDerivative (FMI 2.0 §2.1.9): Δunknowns = J·Δknowns, with
//! J the partial derivatives of the unknowns (the state derivatives, the Real
//! outputs) with respect to the knowns (the input τ and the states x), at the
//! instance's current values.
//!
//! The model runs in one-direction dual numbers ([`crate::dual`]) seeded with
//! the importer's Δknowns, so J·Δknowns comes out exactly, for any seed, in one
//! evaluation of the dynamics and one of the energy.

use super::lifecycle::Instance;
use crate::mode::{Interface, Mode};
use furuta_model::Dual as DualN;

/// One seeded direction: the derivative along the importer's seed vector.
type Dual = DualN<1>;
use crate::error::FmiError;
use crate::variables::{self, Causality, Slot, VarType};
use furuta_model::state::OMEGA0;
use furuta_model::{CURRENT, Drive, N_STATES, N_WITH_CURRENT, Real, derivative_with_current, energy};

impl Instance {
    /// fmi2GetDirectionalDerivative: `dv_unknown[i]` = Σ_j ∂unknown_i/∂known_j · `dv_known[j]`.
    ///
    /// Knowns are the input u (τ [N·m], current command \[A\] or voltage \[V\]) and the states
    /// θ0 \[rad\], θ̇0 [rad/s], θ1 \[rad\], θ̇1 [rad/s] (and the motor current i \[A\] where it
    /// is a state); unknowns the state derivatives `der(...)` and the Real outputs (the
    /// states, whose derivative is their own seed, the energy \[J\], the drive's current and torque).
    /// As with fmi2GetReal, `dv_unknown` may be partly written when an error is returned.
    ///
    /// # Errors
    /// Wrong mode; a value reference that is no Real variable, or not a known /
    /// an unknown; a seed that is not finite; a result that is not finite.
    pub fn get_directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), FmiError> {
        const F: &str = "fmi2GetDirectionalDerivative";
        let modes: &[Mode] = match self.interface {
            Interface::CoSimulation => {
                &[Mode::InitializationMode, Mode::StepComplete, Mode::StepFailed, Mode::Terminated]
            }
            Interface::ModelExchange => {
                &[Mode::InitializationMode, Mode::EventMode, Mode::ContinuousTimeMode, Mode::Terminated]
            }
        };
        self.require(F, modes)?;
        let c = &self.core;
        let structure = c.structure();
        // (θ0, θ̇0, θ1, θ̇1) and the motor current i, a known only where it is a state.
        let mut seed_x = [0.0; N_WITH_CURRENT];
        let mut seed_tau = 0.0;
        for (&vr, &dv) in knowns.iter().zip(dv_known) {
            let v = variables::lookup_for(structure, VarType::Real, vr)
                .ok_or(FmiError::UnknownValueReference { vr, ty: VarType::Real })?;
            if !dv.is_finite() {
                return Err(FmiError::NonFinite { name: v.name, value: dv });
            }
            match v.slot {
                Slot::State(i) => seed_x[i] += dv,
                Slot::Current if structure.current_state => seed_x[CURRENT] += dv,
                Slot::Tau => seed_tau += dv,
                _ => return Err(FmiError::NotDifferentiable { name: v.name, role: "a known" }),
            }
        }
        let p = c.params.map(Dual::cst);
        let drive = Drive { kind: c.drive.kind, parameters: c.drive.parameters.map(Dual::cst) };
        let y = c.state_with_current();
        let x5: [Dual; N_WITH_CURRENT] = core::array::from_fn(|i| Dual { re: y[i], du: [seed_x[i]] });
        let x: [Dual; N_STATES] = core::array::from_fn(|i| x5[i]);
        let tau = Dual { re: c.tau, du: [seed_tau] };
        let mut dx: Option<[Dual; N_WITH_CURRENT]> = None;
        let mut e: Option<Dual> = None;
        for (&vr, out) in unknowns.iter().zip(dv_unknown.iter_mut()) {
            let v = variables::lookup_for(structure, VarType::Real, vr)
                .ok_or(FmiError::UnknownValueReference { vr, ty: VarType::Real })?;
            let d = match v.slot {
                Slot::Derivative(i) => dx.get_or_insert_with(|| derivative_with_current(&p, &drive, &x5, tau))[i].du[0],
                // τ = km·i with the current a state; the drive's static torque otherwise.
                Slot::Torque if structure.current_state => (drive.parameters.km * x5[CURRENT]).du[0],
                Slot::Torque => drive.torque(tau, x[OMEGA0]).du[0],
                Slot::Current if structure.current_state => x5[CURRENT].du[0],
                Slot::Current => drive.current(tau, x[OMEGA0]).map_or(f64::NAN, |i| i.du[0]),
                Slot::State(i) if v.causality == Causality::Output => x[i].du[0],
                Slot::Energy => e.get_or_insert_with(|| energy(&p, &x)).du[0],
                _ => return Err(FmiError::NotDifferentiable { name: v.name, role: "an unknown" }),
            };
            if !d.is_finite() {
                return Err(FmiError::NonFinite { name: v.name, value: d });
            }
            *out = d;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::lifecycle::tests::{Collect, initialized, vr};
    use crate::variables::{Phase, VARIABLES};

    const KNOWNS: [&str; 5] = ["theta0", "omega0", "theta1", "omega1", "tau"];
    const UNKNOWNS: [&str; 9] =
        ["der(theta0)", "der(omega0)", "der(theta1)", "der(omega1)", "theta0", "omega0", "theta1", "omega1", "energy"];

    /// An instance at an off-equilibrium point with friction and every optional term on (the
    /// Stribeck speeds of the order of the rates), so that no derivative vanishes by accident.
    fn at_point(log: &Collect) -> Instance {
        let mut inst = crate::instance::lifecycle::tests::new_instance(log);
        inst.set_real(
            &[
                vr("theta0"),
                vr("omega0"),
                vr("theta1"),
                vr("omega1"),
                vr("tau"),
                vr("b0"),
                vr("fc0"),
                vr("b1"),
                vr("fc1"),
                vr("k0"),
                vr("tau_bias"),
                vr("fs0"),
                vr("fs1"),
                vr("vs0"),
                vr("vs1"),
            ],
            &[0.3, 1.7, 2.1, -3.2, 0.05, 1e-4, 2e-3, 5e-5, 1e-3, 2e-3, -1e-3, 4e-3, 3e-3, 2.0, 4.0],
        )
        .unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst
    }

    fn values(inst: &Instance, names: &[&str]) -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let mut v = vec![0.0; vrs.len()];
        inst.get_real(&vrs, &mut v).unwrap();
        v
    }

    #[test]
    fn every_partial_derivative_matches_central_differences() {
        let log = Collect::default();
        let inst = at_point(&log);
        let unknowns: Vec<u32> = UNKNOWNS.iter().map(|n| vr(n)).collect();
        let mut worst: f64 = 0.0;
        for known in KNOWNS {
            let mut exact = vec![0.0; unknowns.len()];
            inst.get_directional_derivative(&unknowns, &[vr(known)], &[1.0], &mut exact).unwrap();
            let h = 1e-6;
            let shifted = |d: f64| {
                let mut i = at_point(&log);
                let x0 = values(&i, &[known])[0];
                i.set_real(&[vr(known)], &[x0 + d]).unwrap();
                values(&i, &UNKNOWNS)
            };
            let (plus, minus) = (shifted(h), shifted(-h));
            for (k, name) in UNKNOWNS.iter().enumerate() {
                let fd = (plus[k] - minus[k]) / (2.0 * h);
                let scale = fd.abs().max(exact[k].abs()).max(1e-3);
                let rel = (exact[k] - fd).abs() / scale;
                worst = worst.max(rel);
                assert!(rel < 1e-6, "d {name} / d {known}: exact {} vs central difference {fd}", exact[k]);
            }
        }
        eprintln!("directional derivatives vs central differences: max relative error {worst:.1e}");
        assert!(worst < 1e-6);
    }

    #[test]
    fn any_seed_is_the_jacobian_times_the_seed() {
        let log = Collect::default();
        let inst = at_point(&log);
        let unknowns: Vec<u32> = UNKNOWNS.iter().map(|n| vr(n)).collect();
        let knowns: Vec<u32> = KNOWNS.iter().map(|n| vr(n)).collect();
        let seed = [0.5, -2.0, 1.5, 0.25, 3.0];
        let mut combined = vec![0.0; unknowns.len()];
        inst.get_directional_derivative(&unknowns, &knowns, &seed, &mut combined).unwrap();
        let mut sum = vec![0.0; unknowns.len()];
        for (k, s) in knowns.iter().zip(seed) {
            let mut column = vec![0.0; unknowns.len()];
            inst.get_directional_derivative(&unknowns, &[*k], &[1.0], &mut column).unwrap();
            for (acc, c) in sum.iter_mut().zip(column) {
                *acc += s * c;
            }
        }
        for (a, b) in combined.iter().zip(&sum) {
            assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{a} vs {b}");
        }
    }

    #[test]
    fn declared_dependencies_are_the_nonzero_partial_derivatives() {
        let log = Collect::default();
        let inst = at_point(&log);
        for v in VARIABLES.iter().filter(|v| v.ty == VarType::Real) {
            let Some(deps) = v.dependencies(Phase::Continuous) else { continue };
            for known in KNOWNS {
                let mut d = [0.0];
                inst.get_directional_derivative(&[v.value_reference], &[vr(known)], &[1.0], &mut d).unwrap();
                // A state output lists its own state: d theta1 / d theta1 = 1.
                let declared = deps.iter().any(|k| k.name == known);
                assert_eq!(d[0] != 0.0, declared, "{} on {known}: {}", v.name, d[0]);
            }
        }
    }

    #[test]
    fn knowns_and_unknowns_are_checked_and_modes_enforced() {
        let log = Collect::default();
        let inst = initialized(&log);
        let mut d = [0.0];
        let call = |u: &str, k: &str, d: &mut [f64]| inst.get_directional_derivative(&[vr(u)], &[vr(k)], &[1.0], d);
        assert!(matches!(call("der(omega0)", "b0", &mut d), Err(FmiError::NotDifferentiable { role: "a known", .. })));
        assert!(matches!(call("tau", "theta1", &mut d), Err(FmiError::NotDifferentiable { role: "an unknown", .. })));
        assert!(matches!(call("counts0", "theta0", &mut d), Err(FmiError::UnknownValueReference { .. })));
        let nan = inst.get_directional_derivative(&[vr("energy")], &[vr("omega0")], &[f64::NAN], &mut d);
        assert!(matches!(nan, Err(FmiError::NonFinite { .. })));
        call("theta1", "theta1", &mut d).unwrap();
        assert_eq!(d[0], 1.0);
        let fresh = crate::instance::lifecycle::tests::new_instance(&log);
        assert!(matches!(
            fresh.get_directional_derivative(&[vr("energy")], &[vr("omega0")], &[1.0], &mut d),
            Err(FmiError::WrongState { .. })
        ));
    }
}

#[cfg(test)]
mod initial_unknowns {
    use super::tests_support::*;
    use crate::variables::{Causality, Initial, Phase, Slot, VARIABLES};

    #[test]
    fn initial_dependencies_are_the_knowns_that_change_the_value() {
        // In initialization mode the knowns are τ and every variable with initial="exact":
        // the states and the parameters. A known is a dependency exactly when moving it
        // moves the unknown (structural zeros do not move it by a single bit).
        let knowns: Vec<_> =
            VARIABLES.iter().filter(|v| v.causality == Causality::Input || v.initial == Some(Initial::Exact)).collect();
        for v in VARIABLES.iter() {
            let Some(deps) = v.dependencies(Phase::Initialization) else { continue };
            if v.causality == Causality::Output && matches!(v.slot, Slot::State(_)) {
                continue;
            }
            for k in &knowns {
                let moved = [-1.0, 1.0].map(|s| value_with(v, k, s));
                let declared = deps.iter().any(|d| d.name == k.name);
                assert_eq!(moved[0] != moved[1], declared, "{} on {}: {moved:?}", v.name, k.name);
            }
        }
    }
}

#[cfg(test)]
mod tests_support {
    use crate::instance::lifecycle::Instance;
    use crate::instance::lifecycle::tests::{Collect, new_instance, vr};
    use crate::variables::{VarType, Variable};

    /// The value of `unknown` in initialization mode at an off-equilibrium point with
    /// friction, with `known` moved by 5 % (1e-3 from 0) in direction `sign`.
    pub(super) fn value_with(unknown: &Variable, known: &Variable, sign: f64) -> f64 {
        let log = Collect::default();
        let mut inst: Instance = new_instance(&log);
        let names = [
            "theta0", "omega0", "theta1", "omega1", "tau", "b0", "fc0", "b1", "fc1", "k0", "tau_bias", "fs0", "fs1",
            "vs0", "vs1",
        ];
        // Rates of the order of eps, where the Coulomb law fc·tanh(θ̇/eps) is not saturated,
        // and of the Stribeck speeds; every optional term on.
        let values = [0.3, 0.017, 2.1, -0.012, 0.05, 1e-4, 2e-3, 5e-5, 1e-3, 2e-3, -1e-3, 4e-3, 3e-3, 0.02, 0.015];
        inst.set_real(&names.map(vr), &values).unwrap();
        match known.ty {
            VarType::Real => {
                let mut x = [0.0];
                inst.setup_experiment(None, 0.0, None).unwrap();
                inst.enter_initialization_mode().unwrap();
                inst.get_real(&[known.value_reference], &mut x).unwrap();
                let mut moved = new_instance(&log);
                moved.set_real(&names.map(vr), &values).unwrap();
                moved
                    .set_real(
                        &[known.value_reference],
                        &[if x[0] == 0.0 { sign * 1e-3 } else { x[0] * (1.0 + sign * 0.05) }],
                    )
                    .unwrap();
                inst = moved;
            }
            _ => {
                inst.set_integer(&[known.value_reference], &[if sign > 0.0 { 2000 } else { 100 }]).unwrap();
            }
        }
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        match unknown.ty {
            VarType::Real => {
                let mut y = [0.0];
                inst.get_real(&[unknown.value_reference], &mut y).unwrap();
                y[0]
            }
            _ => {
                let mut n = [0];
                inst.get_integer(&[unknown.value_reference], &mut n).unwrap();
                f64::from(n[0])
            }
        }
    }
}
