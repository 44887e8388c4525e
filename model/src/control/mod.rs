//! Controllers in the loop: an LQR that balances the pendulum upright, the energy-based
//! swing-up of Åström and Furuta that hands over to it, and a closed-loop simulation that
//! samples a controller at its own rate and holds its torque between samples.
//!
//! The LQR is designed in discrete time: the controller runs on a sampled rig (a DAC that
//! holds the torque between samples), so the plant it sees is the zero-order-hold
//! discretisation (Ad, Bd) of the model's linearisation at upright ([`Linearization`](crate::Linearization), of the
//! parameters without Coulomb friction: [`design_parameters`]), and
//! the discrete Riccati equation of (Ad, Bd, Q, R) gives the gain that is optimal for that
//! sampled plant at any rate, not only at rates fast enough for a continuous design to carry
//! over. The Riccati equation is solved by the structure-preserving doubling algorithm
//! (quadratic convergence, no inverse of Ad needed).
//!
//! The swing-up ("Swinging up a pendulum by energy control", Automatica 36, 2000) pumps the
//! pendulum's energy E = ½ (J1 + m1 l1²) θ̇1² + m1 g l1 (cos θ1 − 1), zero upright at rest,
//! towards E0 = 0 with an arm acceleration a = sat(k (E − E0) sign(θ̇1 cos θ1)); the model's
//! own dynamics turn the acceleration into the torque that makes it, and the torque is
//! saturated at ±τ_max. Near upright it hands over to the LQR.
//!
//! Through a drive (a current command or a voltage) the controllers' input is the drive's
//! command: the LQR is designed on the command ([`Lqr::design_through`]), the swing-up's
//! torque is turned into the command the drive needs for it, and the closed loop
//! ([`simulate_closed_loop_with_drive`]) integrates the drive itself.
//!
//! The files, from the bottom up: [`Controller`] (what the loop samples), the LQR
//! (`lqr.rs`: its design and [`Balance`]), the swing-up (`swing_up.rs`) and the closed-loop
//! simulation (`closed_loop.rs`).

mod closed_loop;
mod controller;
mod lqr;
mod swing_up;

pub use closed_loop::{ClosedLoopRun, MAX_CONTROL_SAMPLES, simulate_closed_loop, simulate_closed_loop_with_drive};
pub use controller::{Controller, ThroughCurrentLoop};
pub use lqr::{Balance, InputMatrix, Lqr, LqrWeights, StateMatrix, dare, design_parameters, upright_error, wrap_angle};
pub use swing_up::{SwingUp, SwingUpSettings, arm_torque, pendulum_energy};
