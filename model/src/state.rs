//! The state vector: its dimension, the position of each component and what each one is.
//!
//! x = (θ0, θ̇0, θ1, θ̇1): for each joint (0 the arm, 1 the pendulum) its angle
//! and then its rate. Code indexes states through the constants here, never
//! through literals, so a state added later (a motor current) changes this
//! table and the physics, not every consumer.

/// Number of state components.
pub const N: usize = STATES.len();

/// Number of joints (arm and pendulum), each with an angle and a rate in the state.
pub const N_JOINTS: usize = 2;

/// Index of the arm angle θ0 [rad].
pub const THETA0: usize = angle(0);
/// Index of the arm rate θ̇0 [rad/s].
pub const OMEGA0: usize = rate(0);
/// Index of the pendulum angle θ1 [rad], 0 upright.
pub const THETA1: usize = angle(1);
/// Index of the pendulum rate θ̇1 [rad/s].
pub const OMEGA1: usize = rate(1);

/// Index of the motor current i [A] in a [`StateWithCurrent`]: after the mechanical state.
pub const CURRENT: usize = N;

/// Number of components of a [`StateWithCurrent`].
pub const N_WITH_CURRENT: usize = N + 1;

/// State vector x = (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]), indexed by the
/// constants of this module.
pub type State<T = f64> = [T; N];

/// The state with the motor current: (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s], i [A]),
/// the first four as in [`State`], i at [`CURRENT`].
pub type StateWithCurrent<T = f64> = [T; N_WITH_CURRENT];

/// Index of the angle of joint `joint` (0 the arm, 1 the pendulum) [rad].
pub const fn angle(joint: usize) -> usize {
    2 * joint
}

/// Index of the rate of joint `joint` (0 the arm, 1 the pendulum) [rad/s].
pub const fn rate(joint: usize) -> usize {
    2 * joint + 1
}

/// What one state component is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateInfo {
    /// Name in the FMU, CSV headers and the command line (`theta0`, `omega0`, …).
    pub name: &'static str,
    /// Symbol in reports and documents (`θ0`, `θ̇0`, …).
    pub symbol: &'static str,
    /// Unit, in the FMI spelling (`rad`, `rad/s`).
    pub unit: &'static str,
    /// One-line meaning.
    pub description: &'static str,
}

/// Every state component, in the order of the state vector.
pub const STATES: [StateInfo; 4] = [
    StateInfo { name: "theta0", symbol: "θ0", unit: "rad", description: "Arm angle" },
    StateInfo { name: "omega0", symbol: "θ̇0", unit: "rad/s", description: "Arm angular velocity" },
    StateInfo {
        name: "theta1", symbol: "θ1", unit: "rad", description: "Pendulum angle from upright (hanging at pi)"
    },
    StateInfo { name: "omega1", symbol: "θ̇1", unit: "rad/s", description: "Pendulum angular velocity" },
];

/// The mechanical state x (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]) with one more
/// component `extra` after it: a motor current i [A], or a quadrature weight. The inverse of
/// [`split`].
pub fn join<T: Copy>(x: &[T; N], extra: T) -> [T; N + 1] {
    let mut y = [extra; N + 1];
    y[..N].copy_from_slice(x);
    y
}

/// The mechanical state x and the component after it of a state with one more component
/// (a motor current i [A]): the inverse of [`join`].
pub fn split<T: Copy>(y: &[T; N + 1]) -> ([T; N], T) {
    let mut x = [y[N]; N];
    x.copy_from_slice(&y[..N]);
    (x, y[N])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_indices_cover_the_state_once_each() {
        let mut seen = [false; N];
        for i in [THETA0, OMEGA0, THETA1, OMEGA1] {
            assert!(!seen[i], "index {i} named twice");
            seen[i] = true;
        }
        assert!(seen.iter().all(|&s| s));
        assert_eq!(N, 2 * N_JOINTS);
        for j in 0..N_JOINTS {
            assert_eq!(STATES[angle(j)].unit, "rad");
            assert_eq!(STATES[rate(j)].unit, "rad/s");
        }
    }

    #[test]
    fn join_and_split_are_inverse() {
        let x = [1.0, 2.0, 3.0, 4.0];
        let y = join(&x, 5.0);
        assert_eq!(y, [1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(split(&y), (x, 5.0));
    }
}
