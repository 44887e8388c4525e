//! The states of the FMI 3.0 state machines this FMU has ([`State`]), the instantiation options
//! of a rig, and a new instance of a rig in any of the states ([`reach`]).

use super::super::fmi3::{Instance3, Kind, Options3};
use super::super::fmu::{DISCARD, OK};
use super::super::misuse::{INPUT, Rig, per_rig};

/// The states of the FMI 3.0 state machines this FMU has (Co-Simulation without event mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    CsInstantiated,
    CsInitialization,
    CsStep,
    /// Step mode after an fmi3DoStep that returned fmi3Discard.
    CsStepFailed,
    CsTerminated,
    MeInstantiated,
    MeInitialization,
    MeEvent,
    MeContinuousTime,
    MeTerminated,
}

use State::*;

/// Every state.
pub const STATES: [State; 10] = [
    CsInstantiated,
    CsInitialization,
    CsStep,
    CsStepFailed,
    CsTerminated,
    MeInstantiated,
    MeInitialization,
    MeEvent,
    MeContinuousTime,
    MeTerminated,
];

impl State {
    pub(super) fn is_cs(self) -> bool {
        matches!(self, CsInstantiated | CsInitialization | CsStep | CsStepFailed | CsTerminated)
    }
    pub(super) fn instantiated(self) -> bool {
        matches!(self, CsInstantiated | MeInstantiated)
    }
    pub(super) fn initialization(self) -> bool {
        matches!(self, CsInitialization | MeInitialization)
    }
    pub(super) fn terminated(self) -> bool {
        matches!(self, CsTerminated | MeTerminated)
    }
    /// fmi3Get* is allowed.
    pub(super) fn get(self) -> bool {
        !self.instantiated()
    }
    /// fmi3Set* of an input is allowed.
    pub(super) fn set(self) -> bool {
        !matches!(self, CsStepFailed | CsTerminated | MeTerminated)
    }
    /// The Model Exchange reads (states, derivatives, event indicators).
    pub(super) fn me_read(self) -> bool {
        matches!(self, MeInitialization | MeEvent | MeContinuousTime | MeTerminated)
    }
}

/// The fmi3 instantiation options of the FMU `rig` (its token and resources, logging on).
pub fn options(rig: &Rig, kind: Kind) -> Options3 {
    Options3 {
        token: Some(rig.guid.clone()),
        resource_path: rig.resource_path(),
        n_states: rig.structure.n_states(),
        ..Options3::new(kind)
    }
}

/// The cases `group` ran on all the FMUs of [`Rig::all`].
pub(super) fn on_all(group: impl Fn(&Rig) -> usize) -> usize {
    per_rig(group).iter().map(|(_, n)| n).sum()
}

/// A new instance of the FMU `rig`.
pub fn instance(rig: &Rig, kind: Kind) -> Instance3 {
    Instance3::with(options(rig, kind)).map_err(|l| l.messages()).expect("fmi3 instantiation")
}

/// A new instance of the FMU `rig` in `state` (at t = 0).
pub fn reach(rig: &Rig, state: State) -> Instance3 {
    let kind = if state.is_cs() { Kind::CoSimulation } else { Kind::ModelExchange };
    let inst = instance(rig, kind);
    if state == CsStepFailed {
        // An absurd input (through a drive whose limit is raised to pass it on): the
        // integrator gives up.
        let limit = match rig.kind {
            furuta_model::DriveKind::Torque => None,
            furuta_model::DriveKind::Current => Some("i_max"),
            furuta_model::DriveKind::Voltage => Some("v_max"),
        };
        if let Some(limit) = limit {
            assert_eq!(inst.set_f64_vr(&[rig.vr(limit)], &[1e300]), OK);
        }
        assert_eq!(inst.set_f64_vr(&[INPUT], &[1e300]), OK);
    }
    if state.instantiated() {
        return inst;
    }
    assert_eq!(inst.enter_init(None, 0.0, None), OK);
    if state.initialization() {
        return inst;
    }
    assert_eq!(inst.exit_init(), OK);
    match state {
        CsStepFailed => assert_eq!(inst.do_step(0.0, 1.0).status, DISCARD),
        MeContinuousTime => assert_eq!(inst.enter_continuous_time_mode(), OK),
        CsTerminated | MeTerminated => assert_eq!(inst.terminate(), OK),
        _ => {}
    }
    inst
}
