//! Stage 3: output-error identification by multiple shooting with continuity.
//!
//! The parameters are fitted by maximum likelihood on simulated against measured
//! angles. Each log is cut into short segments, each simulated from its own
//! estimated initial state, and each segment's end is tied to the next segment's
//! initial state by a continuity defect (Bock & Plitt 1984; Bock, "Recent advances
//! in parameter identification techniques for ODE", 1983): the states of the
//! segments are unknowns, so the nearly chaotic free motion of a long open-loop log
//! does not trap the fit in a local minimum, while the continuity makes the fit use
//! what the log says over its whole length (the slow decay of a swing).
//!
//! The torque a log does not record enters as a disturbance torque on the arm, white
//! with standard deviation σ_τ per sample; the defects are weighted by the covariance
//! it gives them (plus a state noise far below an encoder's resolution,
//! `STATE_NOISE`). This is the maximum-likelihood smoothing formulation: with
//! σ_τ = 0 the defects are equality constraints and the optimum is single shooting's
//! over the whole log; a large σ_τ frees the segments. σ_τ is estimated from the logs
//! by maximising the Laplace approximation of its likelihood ([`ProcessNoise::Auto`]).
//!
//! The Jacobian is exact: the RK4 map is run in dual numbers ([`furuta_model::Dual`]),
//! giving the forward sensitivities of the discrete simulation. Each iteration is a
//! Levenberg–Marquardt step solved by a Riccati recursion along each log
//! (`structured`): time and memory grow linearly with the length of the logs,
//! and there is no limit on the number of unknowns other than memory (about 4 kB
//! per segment).

mod bounds;
mod fit;
mod initial;
mod marquardt;
mod settings;
mod shooting;
mod structured;
mod substeps;
mod summary;

pub use bounds::stage;
pub use fit::fit;
pub use settings::{
    DEFAULT_CURRENT_SIGMA, DEFAULT_HORIZON, MIN_SEGMENT_SAMPLES, OutputErrorSettings, PREDICTION_HORIZON, ProcessNoise,
    TORQUE_STD_MAX,
};
pub use shooting::RUN_SAMPLES;
pub(crate) use substeps::sample_substeps;
pub use summary::OutputErrorFit;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ParameterMask;
    use furuta_model::{ParameterId, Parameters};

    #[test]
    fn a_diverging_start_is_reported_as_an_error() {
        // A start whose simulation leaves the f64 range within the first segment: every cost is ∞.
        let p = Parameters { b0: 0.0, fc0: 0.0, b1: 0.0, fc1: 0.0, ..furuta_model::table1() };
        let log = crate::synth::synthesize(&crate::synth::SynthSettings {
            parameters: p,
            duration: 1.0,
            torque_noise: 0.0,
            excitation: furuta_model::Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 5 },
            ..Default::default()
        })
        .unwrap();
        let mut log = log;
        log.tau.iter_mut().for_each(|t| *t *= 1e300);
        let mask = ParameterMask::with_free(&[ParameterId::B1]);
        let settings = OutputErrorSettings { threads: 1, max_iterations: 5, ..Default::default() };
        let e = fit(&[log], &p, &mask, &settings).unwrap_err();
        assert!(e.to_string().contains("not finite"), "{e}");
    }
}
