//! The Furuta pendulum model: parameters, dynamics, integrators.
//!
//! The equations are those of Antonio-Cruz et al. (2015), eqs. (10)–(11), with
//! viscous and Coulomb friction added on both joints. The state is
//! x = (θ0, θ̇0, θ1, θ̇1) with θ1 = 0 upright (rest at ±π), and the input is the
//! motor torque τ on the arm, held constant over each integration step, or the command of
//! a drive (a current loop or a DC motor on a voltage amplifier, [`Drive`]) that makes it.
//!
//! The dynamics are written once, generic over the scalar type ([`Real`]), so the
//! same code runs in `f64` inside the FMU and with dual numbers ([`Dual`]) in the
//! identification, the FMU's directional derivatives and the linearisation (exact
//! derivatives, no finite differences).
#![forbid(unsafe_code)]
#![warn(clippy::unwrap_used, clippy::expect_used)]

pub mod control;
mod drive;
mod dual;
mod dynamics;
mod error;
pub mod geometry;
mod input;
mod integrate;
mod linearize;
mod parameter_file;
mod params;
pub mod reference;
mod scalar;
mod simulate;
pub mod state;

pub use control::{
    Balance, ClosedLoopRun, Controller, Lqr, LqrWeights, SwingUp, SwingUpSettings, ThroughCurrentLoop,
    simulate_closed_loop, simulate_closed_loop_with_drive,
};
pub use drive::{
    DRIVE_PARAMETERS, Drive, DriveKind, DriveParameterId, DriveParameterInfo, DriveParameters, LOOP_INITIAL_CURRENT,
    N_DRIVE_PARAMETERS,
};
pub use dual::Dual;
pub use dynamics::{
    JointFriction, MassMatrix, accelerations, arm_locked_derivative, arm_torque, derivative_with_current,
    disturbed_derivative_with_current, disturbed_loop_rk4_step, driven_derivative, energy, loop_rk4_step, mass_matrix,
    state_derivative,
};
pub use error::ModelError;
pub use geometry::{Geometry, GeometryError};
pub use input::{Excitation, Pulse, TABLE_TIME_TOLERANCE, TableError};
pub use integrate::{DormandPrince, StepStats, Tolerances, rk4_step};
pub use linearize::{Coulomb, Linearization, N_INPUTS, N_OUTPUTS, OUTPUTS, RANK_RULE};
pub use parameter_file::{DELAY_KEYS, ENCODER_KEYS, MAX_SAMPLE_DELAY, ParameterFile, SampleDelays};
pub use params::{
    N_CORE_PARAMETERS, N_PARAMETERS, PARAMETERS, ParameterId, ParameterInfo, Parameters, TERM_PARAMETERS, table1,
};
pub use scalar::Real;
pub use simulate::{
    Hold, MAX_SAMPLES, Trajectory, advance, advance_state_with_current, advance_state_with_current_disturbed,
    advance_with_current, advance_with_current_disturbed, advance_with_drive, simulate, simulate_with_current,
    simulate_with_drive,
};

pub use state::N as N_STATES;
pub use state::{CURRENT, N_WITH_CURRENT, State, StateWithCurrent};
