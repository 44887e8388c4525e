//! FMI 2.0 Model Exchange through the library's C ABI: a fixed-step
//! integrator of fmi2GetDerivatives reproduces the paper's experiment, the
//! calls of the Model Exchange state machine out of order are refused with
//! fmi2Error and a logged reason, FMU states round-trip, and
//! fmi2GetDirectionalDerivative agrees with central differences of
//! fmi2GetDerivatives.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::fmu::{
    CO_SIMULATION, ERROR, Instance, InstantiateOptions, MODEL_EXCHANGE, OK, api, library_path, vr,
};
use furuta_model::reference::PAPER_EXPERIMENT;
use libloading::Library;
use std::ffi::{c_int, c_void};
use std::sync::OnceLock;

type Comp = *mut c_void;

/// fmi2EventInfo.
#[repr(C)]
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct EventInfo {
    new_discrete_states_needed: c_int,
    terminate_simulation: c_int,
    nominals_of_continuous_states_changed: c_int,
    values_of_continuous_states_changed: c_int,
    next_event_time_defined: c_int,
    next_event_time: f64,
}

/// The Model Exchange functions of fmi2Functions.h.
pub(crate) struct Me {
    pub(crate) enter_event_mode: unsafe extern "C" fn(Comp) -> c_int,
    pub(crate) new_discrete_states: unsafe extern "C" fn(Comp, *mut EventInfo) -> c_int,
    pub(crate) enter_continuous_time_mode: unsafe extern "C" fn(Comp) -> c_int,
    pub(crate) completed_integrator_step: unsafe extern "C" fn(Comp, c_int, *mut c_int, *mut c_int) -> c_int,
    pub(crate) set_time: unsafe extern "C" fn(Comp, f64) -> c_int,
    pub(crate) set_continuous_states: unsafe extern "C" fn(Comp, *const f64, usize) -> c_int,
    pub(crate) get_derivatives: unsafe extern "C" fn(Comp, *mut f64, usize) -> c_int,
    pub(crate) get_event_indicators: unsafe extern "C" fn(Comp, *mut f64, usize) -> c_int,
    pub(crate) get_continuous_states: unsafe extern "C" fn(Comp, *mut f64, usize) -> c_int,
    pub(crate) get_nominals: unsafe extern "C" fn(Comp, *mut f64, usize) -> c_int,
    pub(crate) get_directional_derivative:
        unsafe extern "C" fn(Comp, *const u32, usize, *const u32, usize, *const f64, *mut f64) -> c_int,
}

pub(crate) fn me() -> &'static Me {
    static ME: OnceLock<(Library, Me)> = OnceLock::new();
    &ME.get_or_init(|| {
        let path = library_path();
        // SAFETY: loading the FMU library runs no initialisers beyond Rust's std.
        let lib = unsafe { Library::new(&path) }.unwrap_or_else(|e| panic!("loading {}: {e}", path.display()));
        macro_rules! f {
            ($name:literal) => {
                // SAFETY: the symbol has the FMI 2.0 signature declared in the field's type.
                *unsafe { lib.get(concat!($name, "\0").as_bytes()) }.unwrap_or_else(|e| panic!("{}: {e}", $name))
            };
        }
        let me = Me {
            enter_event_mode: f!("fmi2EnterEventMode"),
            new_discrete_states: f!("fmi2NewDiscreteStates"),
            enter_continuous_time_mode: f!("fmi2EnterContinuousTimeMode"),
            completed_integrator_step: f!("fmi2CompletedIntegratorStep"),
            set_time: f!("fmi2SetTime"),
            set_continuous_states: f!("fmi2SetContinuousStates"),
            get_derivatives: f!("fmi2GetDerivatives"),
            get_event_indicators: f!("fmi2GetEventIndicators"),
            get_continuous_states: f!("fmi2GetContinuousStates"),
            get_nominals: f!("fmi2GetNominalsOfContinuousStates"),
            get_directional_derivative: f!("fmi2GetDirectionalDerivative"),
        };
        (lib, me)
    })
    .1
}

fn me_instance() -> Instance {
    Instance::with(InstantiateOptions { fmu_type: MODEL_EXCHANGE, ..Default::default() }).unwrap()
}

/// A Model Exchange instance after initialization and the first event iteration, in continuous-time mode.
fn running() -> Instance {
    let inst = me_instance();
    assert_eq!(inst.setup(None, 0.0, Some(3.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    let mut info = EventInfo { new_discrete_states_needed: 1, ..Default::default() };
    // SAFETY: live instance, valid out-pointer.
    unsafe {
        assert_eq!((me().new_discrete_states)(inst.c, &mut info), OK);
        assert_eq!(info.new_discrete_states_needed, 0);
        assert_eq!((me().enter_continuous_time_mode)(inst.c), OK);
    }
    inst
}

/// ẋ at time t and state x, through fmi2SetTime, fmi2SetContinuousStates, fmi2GetDerivatives.
fn derivatives(inst: &Instance, t: f64, x: &[f64; 4]) -> [f64; 4] {
    let mut dx = [0.0; 4];
    // SAFETY: live instance; arrays of nx = 4.
    unsafe {
        assert_eq!((me().set_time)(inst.c, t), OK);
        assert_eq!((me().set_continuous_states)(inst.c, x.as_ptr(), 4), OK);
        assert_eq!((me().get_derivatives)(inst.c, dx.as_mut_ptr(), 4), OK);
    }
    dx
}

/// The paper's experiment integrated by the classical Runge–Kutta method with
/// `steps_per_second` fixed steps; the pulse τ = 0.17 N·m on [0, 0.2 s) is an
/// input step handled in event mode at t = 0.2 s, a grid point. Returns the
/// state at the reference times.
fn rk4_experiment(steps_per_second: u32) -> Vec<[f64; 4]> {
    let inst = running();
    assert_eq!(inst.set_real(&["tau"], &[0.17]), OK);
    let mut x = [0.0; 4];
    // SAFETY: live instance; array of nx = 4.
    assert_eq!(unsafe { (me().get_continuous_states)(inst.c, x.as_mut_ptr(), 4) }, OK);
    let h = 1.0 / f64::from(steps_per_second);
    let mut out = Vec::new();
    let mut refs = PAPER_EXPERIMENT.iter().peekable();
    for k in 0..3 * steps_per_second {
        let t = f64::from(k) * h;
        if k == steps_per_second / 5 {
            // SAFETY: live instance; valid out-pointer.
            unsafe {
                assert_eq!((me().enter_event_mode)(inst.c), OK);
                assert_eq!(inst.set_real(&["tau"], &[0.0]), OK);
                assert_eq!((me().new_discrete_states)(inst.c, &mut EventInfo::default()), OK);
                assert_eq!((me().enter_continuous_time_mode)(inst.c), OK);
            }
        }
        let add = |x: &[f64; 4], d: &[f64; 4], s: f64| -> [f64; 4] { std::array::from_fn(|i| x[i] + s * d[i]) };
        let k1 = derivatives(&inst, t, &x);
        let k2 = derivatives(&inst, t + h / 2.0, &add(&x, &k1, h / 2.0));
        let k3 = derivatives(&inst, t + h / 2.0, &add(&x, &k2, h / 2.0));
        let k4 = derivatives(&inst, t + h, &add(&x, &k3, h));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        let (mut enter, mut stop) = (1, 1);
        // SAFETY: live instance; valid out-pointers.
        unsafe {
            assert_eq!((me().set_time)(inst.c, t + h), OK);
            assert_eq!((me().set_continuous_states)(inst.c, x.as_ptr(), 4), OK);
            assert_eq!((me().completed_integrator_step)(inst.c, 1, &mut enter, &mut stop), OK);
        }
        assert_eq!((enter, stop), (0, 0));
        if let Some((t_ref, _)) = refs.peek()
            && (f64::from(k + 1) * h - t_ref).abs() < h / 2.0
        {
            out.push(x);
            refs.next();
        }
    }
    assert_eq!(inst.state(), x, "fmi2GetReal of the state outputs reads the continuous states");
    // SAFETY: live instance.
    unsafe { assert_eq!((me().enter_event_mode)(inst.c), OK) };
    assert_eq!(inst.terminate(), OK);
    out
}

#[test]
fn fixed_step_integration_of_the_derivatives_meets_the_reference() {
    // RK4's global error is O(h⁴): halving h shrinks it 16-fold, so the
    // difference between 5 and 10 kHz bounds the error of the finer run
    // (Richardson). That bound must be far below the tolerance for the test to
    // say anything about the FMU rather than about the integrator.
    let coarse = rk4_experiment(5_000);
    let fine = rk4_experiment(10_000);
    let pairs = || coarse.iter().zip(&fine).flat_map(|(c, f)| c.iter().zip(f.iter()));
    let richardson = pairs().map(|(c, f)| (c - f).abs() / 15.0).fold(0.0, f64::max);
    assert!(richardson < 1e-9, "integrator error estimate {richardson:e}");
    // The reference table is rounded to 1e-9: that, plus the integrator's error
    // with a safety factor of 10, is what the fine run may differ by.
    let tol = 1e-9 + 10.0 * richardson;
    let mut worst: f64 = 0.0;
    for (f, (t, x_ref)) in fine.iter().zip(&PAPER_EXPERIMENT) {
        for i in 0..4 {
            let err = (f[i] - x_ref[i]).abs();
            worst = worst.max(err);
            assert!(err < tol, "x[{i}]({t}) = {}, reference {} (tolerance {tol:.1e})", f[i], x_ref[i]);
        }
    }
    eprintln!(
        "Model Exchange + RK4 (0.1 ms): max error {worst:.1e}, Richardson bound {richardson:.1e}, tolerance {tol:.1e}"
    );
}

#[test]
fn calls_out_of_order_are_refused_with_a_logged_reason() {
    let inst = me_instance();
    let (mut x, mut dx) = ([0.0; 4], [0.0; 4]);
    let refused = |s: c_int, function: &str| {
        assert_eq!(s, ERROR, "{function}");
        let m = inst.log.last();
        assert!(m.text.starts_with(function), "{function}: {}", m.text);
    };
    // SAFETY: live instances; arrays valid for the lengths passed (the short ones are the point).
    unsafe {
        let m = me();
        refused((m.set_time)(inst.c, 0.0), "fmi2SetTime");
        refused((m.get_derivatives)(inst.c, dx.as_mut_ptr(), 4), "fmi2GetDerivatives");
        refused((m.enter_continuous_time_mode)(inst.c), "fmi2EnterContinuousTimeMode");
        assert_eq!((m.get_nominals)(inst.c, x.as_mut_ptr(), 4), OK);
        assert_eq!(x, [1.0; 4]);
        assert_eq!(inst.setup(None, 0.0, None), OK);
        assert_eq!(inst.enter_init(), OK);
        refused((m.enter_event_mode)(inst.c), "fmi2EnterEventMode");
        assert_eq!((m.get_derivatives)(inst.c, dx.as_mut_ptr(), 4), OK);
        assert_eq!(inst.exit_init(), OK);
        refused((m.set_continuous_states)(inst.c, x.as_ptr(), 4), "fmi2SetContinuousStates");
        refused((m.completed_integrator_step)(inst.c, 1, &mut 0, &mut 0), "fmi2CompletedIntegratorStep");
        refused((m.enter_event_mode)(inst.c), "fmi2EnterEventMode");
        refused(inst.do_step(0.0, 1e-3), "fmi2DoStep");
        refused((api().get_real_status)(inst.c, 2, &mut 0.0), "fmi2GetRealStatus");
        assert_eq!((m.enter_continuous_time_mode)(inst.c), OK);
        refused((m.new_discrete_states)(inst.c, &mut EventInfo::default()), "fmi2NewDiscreteStates");
        refused((m.set_continuous_states)(inst.c, x.as_ptr(), 3), "fmi2SetContinuousStates");
        refused((m.get_derivatives)(inst.c, dx.as_mut_ptr(), 5), "fmi2GetDerivatives");
        refused((m.get_event_indicators)(inst.c, dx.as_mut_ptr(), 1), "fmi2GetEventIndicators");
        refused((m.set_continuous_states)(inst.c, std::ptr::null(), 4), "fmi2SetContinuousStates");
        refused((m.new_discrete_states)(inst.c, std::ptr::null_mut()), "fmi2NewDiscreteStates");
        refused(inst.set_real(&["b0"], &[1e-4]), "fmi2SetReal");
        assert_eq!((m.get_event_indicators)(inst.c, std::ptr::null_mut(), 0), OK);
        assert_eq!((m.enter_event_mode)(inst.c), OK);
        assert_eq!(inst.set_real(&["b0"], &[1e-4]), OK, "tunable parameters change in event mode");
        assert_eq!(inst.terminate(), OK);
        refused((m.set_time)(inst.c, 1.0), "fmi2SetTime");
        assert_eq!((m.get_continuous_states)(inst.c, x.as_mut_ptr(), 4), OK);

        let cs = Instance::initialized(None, None);
        assert_eq!(
            (m.get_derivatives)(cs.c, dx.as_mut_ptr(), 4),
            ERROR,
            "a Co-Simulation instance has no Model Exchange functions"
        );
        assert!(cs.log.last().text.contains("fmi2GetDerivatives"));
        let cs_type = Instance::with(InstantiateOptions { fmu_type: CO_SIMULATION, ..Default::default() }).unwrap();
        assert_eq!((m.enter_event_mode)(cs_type.c), ERROR);
        let text = cs_type.log.last().text;
        assert!(text.starts_with("fmi2EnterEventMode") && text.contains("CoSimulation"), "{text}");
    }
}

#[test]
fn fmu_states_round_trip_in_continuous_time_mode() {
    let inst = running();
    let x0 = [0.1, 0.2, 3.0, -0.4];
    let d0 = derivatives(&inst, 0.5, &x0);
    let (s, mut state) = inst.get_fmu_state();
    assert_eq!(s, OK);
    let (s, bytes) = inst.serialize(state);
    assert_eq!(s, OK);
    derivatives(&inst, 1.0, &[0.0, 5.0, 1.0, 2.0]);
    let (s, mut back) = inst.deserialize(&bytes);
    assert_eq!(s, OK);
    assert_eq!(inst.set_fmu_state(back), OK);
    let mut x = [0.0; 4];
    let mut dx = [0.0; 4];
    // SAFETY: live instance; arrays of nx = 4.
    unsafe {
        assert_eq!((me().get_continuous_states)(inst.c, x.as_mut_ptr(), 4), OK);
        assert_eq!((me().get_derivatives)(inst.c, dx.as_mut_ptr(), 4), OK);
    }
    assert_eq!((x, dx), (x0, d0));
    assert_eq!(inst.real(&["time"]), [0.5]);
    let cs = Instance::initialized(None, None);
    assert_eq!(cs.set_fmu_state(back), ERROR, "a Model Exchange state does not fit a Co-Simulation instance");
    assert_eq!(inst.free_fmu_state(&mut state), OK);
    assert_eq!(inst.free_fmu_state(&mut back), OK);
}

#[test]
fn directional_derivatives_match_central_differences_of_the_derivatives() {
    let inst = running();
    let x = [0.3, 1.7, 2.1, -3.2];
    assert_eq!(inst.set_real(&["tau"], &[0.05]), OK);
    let der: Vec<u32> = ["der(theta0)", "der(omega0)", "der(theta1)", "der(omega1)"].iter().map(|n| vr(n)).collect();
    let mut worst: f64 = 0.0;
    for (j, known) in ["theta0", "omega0", "theta1", "omega1", "tau"].iter().enumerate() {
        derivatives(&inst, 0.0, &x);
        let mut exact = [0.0; 4];
        // SAFETY: live instance; arrays valid for their lengths.
        let s = unsafe {
            (me().get_directional_derivative)(inst.c, der.as_ptr(), 4, &vr(known), 1, &1.0, exact.as_mut_ptr())
        };
        assert_eq!(s, OK);
        let h = 1e-6;
        let at = |d: f64| {
            if j < 4 {
                let mut xs = x;
                xs[j] += d;
                derivatives(&inst, 0.0, &xs)
            } else {
                assert_eq!(inst.set_real(&["tau"], &[0.05 + d]), OK);
                let r = derivatives(&inst, 0.0, &x);
                assert_eq!(inst.set_real(&["tau"], &[0.05]), OK);
                r
            }
        };
        let (p, m) = (at(h), at(-h));
        for i in 0..4 {
            let fd = (p[i] - m[i]) / (2.0 * h);
            let rel = (exact[i] - fd).abs() / fd.abs().max(exact[i].abs()).max(1e-3);
            worst = worst.max(rel);
            assert!(rel < 1e-6, "d der[{i}] / d {known}: {} vs {fd}", exact[i]);
        }
    }
    eprintln!("fmi2GetDirectionalDerivative vs central differences: max relative error {worst:.1e}");
}
