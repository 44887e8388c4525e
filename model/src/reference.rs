//! Reference solutions shared by the tests and benchmarks of every crate.

use crate::state::State;

/// The paper's open-loop experiment (Table I parameters, no friction; τ = 0.17 N·m on
/// [0, 0.2 s), then 0; from rest with θ0 = 0, θ1 = π), solved independently with the
/// explicit Runge–Kutta method DOP853 at tolerance 1e-13 (SEED.md): pairs of
/// t [s] and the state (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]).
pub const PAPER_EXPERIMENT: [(f64, State); 5] = [
    (0.2, [2.442770492, 16.350494708, 5.114448771, 8.452987219]),
    (0.5, [8.246068718, 24.825131314, 3.872705231, 9.171351726]),
    (1.0, [17.889288389, 16.050959034, 4.915409918, 10.662695730]),
    (2.0, [36.884164664, 15.808038282, 4.457467603, -12.471104678]),
    (3.0, [56.438953137, 19.862566922, 4.296623577, 12.353177153]),
];
