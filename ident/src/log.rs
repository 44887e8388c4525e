//! Rig logs: reading, validating and writing.

/// One recorded open-loop experiment, in SI units, uniformly sampled.
#[derive(Debug, Clone, PartialEq)]
pub struct RigLog {
    /// Where the log came from (a file name, or `synthetic`), for messages.
    pub source: String,
    /// Sample period h [s].
    pub dt: f64,
    /// Sample times [s], t[k] = t[0] + k·h.
    pub t: Vec<f64>,
    /// Motor torque τ [N·m] applied on [t_k, t_k+1) (zero-order hold).
    pub tau: Vec<f64>,
    /// Arm angle θ0 [rad].
    pub theta0: Vec<f64>,
    /// Pendulum angle θ1 [rad], 0 upright, rest at ±π.
    pub theta1: Vec<f64>,
    /// The arm was held still (a pendulum drop test): θ0 and τ carry no information.
    pub arm_locked: bool,
    /// Quantisation step of θ0 [rad] (2π/(4·CPR) for a ×4 decoded encoder), if known.
    pub resolution0: Option<f64>,
    /// Quantisation step of θ1 [rad], if known.
    pub resolution1: Option<f64>,
}
