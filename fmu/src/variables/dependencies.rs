//! The dependencies ModelStructure lists for each unknown (FMI 2.0 §2.2.8), from the
//! structure of the model's equations.

use super::tables::table_of;
use super::types::{Causality, Phase, Slot, Variable};
use furuta_model::state::{self, N_JOINTS};
use furuta_model::{CURRENT, DriveParameterId, PARAMETERS};

impl Variable {
    /// The knowns this variable depends on, as ModelStructure lists them (FMI 2.0
    /// §2.2.8), sorted by index; `None` for a variable that is no unknown (not
    /// an output, a state derivative or an initial unknown).
    ///
    /// In `phase` [`Phase::Continuous`] (Outputs, Derivatives) the knowns are the
    /// input τ and the continuous states; in [`Phase::Initialization`]
    /// (InitialUnknowns) they are τ and the variables with `initial="exact"`: the
    /// states and the parameters. The lists follow eqs. (10)–(11) of the paper with
    /// the optional terms: the accelerations and the energy depend on θ0 only through
    /// the arm spring k0 (a tunable parameter, so listed whatever its value), only
    /// the accelerations depend on τ, the energy's kinetic and potential parts on
    /// θ1, θ̇0, θ̇1. An output that is itself a
    /// continuous state (θ0, θ̇0, θ1, θ̇1, the motor current of a five-state FMU)
    /// depends on that state, a known of Outputs (FMI 2.0.4 §2.2.8: "If present as
    /// empty list, the Unknown depends on none of the Knowns", and the knowns
    /// include the continuous states; FMI 3.0 §2.4.8 the same): it lists its own
    /// index. The encoder counts depend on their angle at the events that sample
    /// them (Model Exchange) or at the communication points (Co-Simulation).
    pub fn dependencies(&self, phase: Phase) -> Option<Vec<&'static Variable>> {
        use furuta_model::ParameterId as P;
        use state::{OMEGA0, OMEGA1, THETA0, THETA1};
        let joint_of_angle = |i: usize| (0..N_JOINTS).find(|&j| state::angle(j) == i);
        let init = phase == Phase::Initialization;
        let states = |ids: &[usize]| ids.iter().map(|&i| Slot::State(i)).collect::<Vec<_>>();
        let params = |ids: &[P]| ids.iter().map(|&id| Slot::Parameter(id)).collect::<Vec<_>>();
        let table = table_of(self);
        let drive_params = || table.iter().filter(|v| matches!(v.slot, Slot::DriveParameter(_))).map(|v| v.slot);
        let back_emf = table.iter().any(|v| v.slot == Slot::DriveParameter(DriveParameterId::Rm));
        let current_state = table.iter().any(|v| v.slot == Slot::Derivative(CURRENT));
        let km = Slot::DriveParameter(DriveParameterId::Km);
        let mut slots: Vec<Slot> = match self.slot {
            // The output is the continuous state itself, one of the knowns.
            Slot::State(i) if self.causality == Causality::Output && !init => vec![Slot::State(i)],
            Slot::State(_) if self.causality == Causality::Output => Vec::new(),
            // With the motor current as a state, the output `current` is that state.
            Slot::Current if current_state && !init => vec![Slot::Current],
            Slot::Current if current_state => Vec::new(),
            // tau = km*i with i the state.
            Slot::Torque if current_state => {
                let mut d = vec![Slot::Current];
                if init {
                    d.push(km);
                }
                d
            }
            // di/dt = wc*(clamp(u) - i)  or  (clamp(v) - Rm*i - km*omega0)/Lm.
            Slot::Derivative(CURRENT) => {
                let mut d = vec![Slot::Tau, Slot::Current];
                if back_emf {
                    d.push(Slot::State(OMEGA0));
                }
                if init {
                    d.extend(drive_params());
                }
                d
            }
            // The accelerations with the torque km*i: the current instead of the input.
            Slot::Derivative(i) if current_state && joint_of_angle(i).is_none() => {
                let mut d = states(&[THETA0, OMEGA0, THETA1, OMEGA1]);
                d.push(Slot::Current);
                if init {
                    d.extend(PARAMETERS.iter().map(|p| Slot::Parameter(p.id)));
                    d.push(km);
                }
                d
            }
            // i = clamp(u)  or  i = (clamp(u) - km*omega0)/Rm, and tau = km*i.
            Slot::Current | Slot::Torque => {
                let mut d = vec![Slot::Tau];
                if back_emf {
                    d.push(Slot::State(OMEGA0));
                }
                if init {
                    d.extend(drive_params());
                }
                d
            }
            // The kinetic and potential energy, with the arm spring's ½·k0·θ0².
            Slot::Energy => {
                let mut d = states(&[THETA0, OMEGA0, THETA1, OMEGA1]);
                if init {
                    d.extend(params(&[P::I0, P::L0, P::M1, P::L1, P::J1, P::G, P::K0]));
                }
                d
            }
            Slot::Counts(joint) => {
                let mut d = vec![Slot::State(state::angle(joint))];
                if init {
                    d.push(Slot::Cpr(joint));
                }
                d
            }
            // der(θj) = θ̇j for the angle of each joint j.
            Slot::Derivative(i) if joint_of_angle(i).is_some() => {
                joint_of_angle(i).map(|j| Slot::State(state::rate(j))).into_iter().collect()
            }
            // The accelerations of eq. (10)-(11) with the spring's torque -k0*theta0 on the arm:
            // every parameter but the encoders'.
            Slot::Derivative(_) => {
                let mut d = states(&[THETA0, OMEGA0, THETA1, OMEGA1]);
                d.push(Slot::Tau);
                if init {
                    d.extend(PARAMETERS.iter().map(|p| Slot::Parameter(p.id)));
                    d.extend(drive_params());
                }
                d
            }
            _ => return None,
        };
        slots.sort_by_key(|s| table.iter().position(|v| v.slot == *s));
        Some(slots.iter().filter_map(|s| table.iter().find(|v| v.slot == *s)).collect())
    }
}
