//! FMI 3.0 through the loaded library's fmi3 C ABI: every function exported, the paper's
//! experiment in Co-Simulation (the reference table, and the FMI 2.0 run of the same library
//! bit for bit), Model Exchange derivatives equal to fmi2GetDerivatives', an integration of
//! them to the reference, directional and adjoint derivatives against central differences,
//! FMU states shared with FMI 2.0 instances, fmi3Reset, Int32 variables, the logger, and a
//! drive FMU from a resources folder.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::fmi3::{FUNCTIONS, Instance3, Kind, Options3, api3, assert_logged_error, paper_experiment3};
use crate::support::fmu::{self, DISCARD, ERROR, OK, REFERENCE, library_path, paper_experiment};
use libloading::Library;
use std::f64::consts::TAU;
use std::ffi::{CStr, c_int, c_void};

const STATES: [&str; 4] = ["theta0", "omega0", "theta1", "omega1"];
const DERIVATIVES: [&str; 4] = ["der(theta0)", "der(omega0)", "der(theta1)", "der(omega1)"];

#[test]
fn every_fmi3_function_is_exported_beside_the_fmi2_ones() {
    let path = library_path();
    // SAFETY: loading the FMU library runs no initialisers beyond Rust's std.
    let lib = unsafe { Library::new(&path) }.unwrap();
    for name in FUNCTIONS.iter().chain(fmu::FUNCTIONS.iter()) {
        // SAFETY: only the symbol's presence is checked.
        let found = unsafe { lib.get::<*const c_void>(format!("{name}\0").as_bytes()) };
        assert!(found.is_ok(), "{name} is not exported by {}", path.display());
    }
    // SAFETY: a static string returned by the library.
    assert_eq!(unsafe { CStr::from_ptr((api3().get_version)()) }.to_bytes(), b"3.0");
}

#[test]
fn co_simulation_reproduces_the_papers_experiment_as_fmi2_does_bit_for_bit() {
    let inst3 = Instance3::initialized(Kind::CoSimulation, Some(3.0));
    let (rows3, steps) = paper_experiment3(&inst3);
    let inst2 = fmu::Instance::initialized(None, Some(3.0));
    let rows2 = paper_experiment(&inst2);
    let mut worst: f64 = 0.0;
    for ((t3, x3), ((t2, x2), (t_ref, x_ref))) in rows3.iter().zip(rows2.iter().zip(REFERENCE)) {
        assert!((t3 - t_ref).abs() < 1e-12 && (t2 - t_ref).abs() < 1e-12);
        assert_eq!(x3, x2, "FMI 3.0 and FMI 2.0 at t = {t3} s");
        for j in [0, 2] {
            worst = worst.max((x3[j] - x_ref[j]).abs());
        }
    }
    assert!(worst < 1e-6, "max angle error {worst:e} rad");
    println!("FMI 3.0 Co-Simulation, paper's experiment: max angle error {worst:.1e} rad, equal to FMI 2.0's");
    for (k, s) in steps.iter().enumerate() {
        assert!(!s.event_handling_needed && !s.terminate_simulation && !s.early_return, "step {k}: {s:?}");
        assert!((s.last_successful_time - (k + 1) as f64 * 1e-3).abs() < 1e-12, "step {k}: {s:?}");
    }
    assert_eq!(inst3.f64s(&["time"]), [3.0]);
    // The stop time is never passed.
    assert_logged_error(&inst3, inst3.do_step(3.0, 1e-3).status, "fmi3DoStep");
    assert_eq!(inst3.terminate(), OK);
}

#[test]
fn a_failed_step_reports_its_start_and_asks_to_terminate() {
    let inst = Instance3::new(Kind::CoSimulation);
    assert_eq!(inst.set_f64(&["tau"], &[1e300]), OK);
    assert_eq!(inst.enter_init(None, 0.0, None), OK);
    assert_eq!(inst.exit_init(), OK);
    let before = inst.f64s(&STATES);
    let r = inst.do_step(0.0, 1.0);
    assert_eq!(r.status, DISCARD, "{:?}", inst.log.messages());
    assert!(r.terminate_simulation && !r.event_handling_needed && !r.early_return);
    assert_eq!(r.last_successful_time, 0.0);
    assert_eq!(inst.f64s(&STATES), before, "the state of the step's start is kept");
    assert_logged_error(&inst, inst.do_step(0.0, 1e-3).status, "fmi3DoStep");
    assert_eq!(inst.terminate(), OK);
}

/// `fmi2EventInfo`: five fmi2Booleans and the next event time.
#[repr(C)]
#[derive(Default)]
struct EventInfo2 {
    flags: [c_int; 5],
    next_event_time: f64,
}

/// fmi2GetDerivatives of an FMI 2.0 Model Exchange instance, loaded beside the fmi3 functions.
struct Me2 {
    _lib: Library,
    set_continuous_states: unsafe extern "C" fn(*mut c_void, *const f64, usize) -> c_int,
    get_derivatives: unsafe extern "C" fn(*mut c_void, *mut f64, usize) -> c_int,
    new_discrete_states: unsafe extern "C" fn(*mut c_void, *mut EventInfo2) -> c_int,
    enter_continuous_time_mode: unsafe extern "C" fn(*mut c_void) -> c_int,
}

fn me2() -> Me2 {
    // SAFETY: loading the FMU library; the symbols have the FMI 2.0 signatures declared.
    unsafe {
        let lib = Library::new(library_path()).unwrap();
        Me2 {
            set_continuous_states: *lib.get(b"fmi2SetContinuousStates\0").unwrap(),
            get_derivatives: *lib.get(b"fmi2GetDerivatives\0").unwrap(),
            new_discrete_states: *lib.get(b"fmi2NewDiscreteStates\0").unwrap(),
            enter_continuous_time_mode: *lib.get(b"fmi2EnterContinuousTimeMode\0").unwrap(),
            _lib: lib,
        }
    }
}

#[test]
fn model_exchange_derivatives_are_fmi2s() {
    let m = me2();
    let opts = fmu::InstantiateOptions { fmu_type: fmu::MODEL_EXCHANGE, ..Default::default() };
    let inst2 = fmu::Instance::with(opts).map_err(|l| l.messages()).unwrap();
    assert_eq!(inst2.setup(None, 0.0, None), OK);
    assert_eq!(inst2.enter_init(), OK);
    assert_eq!(inst2.exit_init(), OK);
    let mut info = EventInfo2::default();
    // SAFETY: live instance; `info` is laid out as fmi2EventInfo.
    unsafe {
        assert_eq!((m.new_discrete_states)(inst2.c, &mut info), OK);
        // The encoders' first sample after initialization's is the next time event.
        assert_eq!((info.flags, info.next_event_time), ([0, 0, 0, 0, 1], 1e-3));
        assert_eq!((m.enter_continuous_time_mode)(inst2.c), OK);
    }
    let inst3 = Instance3::continuous_time();
    let mut rng = crate::support::Rng(0x005e_edf3);
    for case in 0..200 {
        let mut x = [0.0; 4];
        for v in &mut x {
            *v = (rng.below(20001) as f64 - 10000.0) * 1e-3;
        }
        let tau = (rng.below(2001) as f64 - 1000.0) * 1e-3;
        assert_eq!(inst3.set_states(&x), OK);
        assert_eq!(inst3.set_f64(&["tau"], &[tau]), OK);
        let (s, dx3) = inst3.derivatives();
        assert_eq!(s, OK);
        let mut dx2 = [0.0; 4];
        // SAFETY: live instance, 4 elements.
        unsafe {
            assert_eq!((m.set_continuous_states)(inst2.c, x.as_ptr(), 4), OK);
            assert_eq!(inst2.set_real(&["tau"], &[tau]), OK);
            assert_eq!((m.get_derivatives)(inst2.c, dx2.as_mut_ptr(), 4), OK);
        }
        assert_eq!(dx3, dx2, "case {case}: x = {x:?}, tau = {tau}");
        assert_eq!(inst3.f64s(&DERIVATIVES), dx3.to_vec());
        assert_eq!(inst3.states(), (OK, x));
    }
}

#[test]
fn an_integration_of_the_fmi3_derivatives_meets_the_reference() {
    // Classical RK4 by the test at 0.1 ms over fmi3SetTime/SetContinuousStates/GetContinuousStateDerivatives,
    // with the encoders' time events every 1 ms handled in event mode (the pulse's edge at 0.2 s
    // handed over at one of them): the counts are the angles' at the last event, and change
    // only there.
    let inst = Instance3::continuous_time();
    let (mut x, mut t) = (inst.states().1, 0.0);
    let h = 1e-4;
    let f = |t: f64, x: &[f64; 4]| {
        assert_eq!(inst.set_time(t), OK);
        assert_eq!(inst.set_states(x), OK);
        inst.derivatives().1
    };
    let mut rows = Vec::new();
    assert_eq!(inst.set_f64(&["tau"], &[0.17]), OK);
    let counts = |x: &[f64; 4]| [(x[0] / TAU * 2000.0).floor() as i32, (x[2] / TAU * 4096.0).floor() as i32];
    let mut sample = counts(&x);
    for k in 0..30000u32 {
        assert_eq!(inst.get_i32(&["counts0", "counts1"]), (OK, sample.to_vec()), "t = {t}");
        if k % 10 == 0 && k > 0 {
            assert_eq!(inst.set_time(t), OK);
            assert_eq!(inst.enter_event_mode(), OK);
            if k == 2000 {
                assert_eq!(inst.set_f64(&["tau"], &[0.0]), OK);
            }
            let (s, flags, next) = inst.update_discrete_states();
            assert_eq!((s, flags), (OK, [false, false, false, false, true]));
            assert!((next - f64::from(k / 10 + 1) * 1e-3).abs() < 1e-12, "{next} at t = {t}");
            sample = counts(&x);
            assert_eq!(inst.get_i32(&["counts0", "counts1"]), (OK, sample.to_vec()), "sampled at t = {t}");
            assert_eq!(inst.enter_continuous_time_mode(), OK);
        }
        let add = |a: &[f64; 4], b: &[f64; 4], s: f64| std::array::from_fn::<f64, 4, _>(|i| a[i] + s * b[i]);
        let k1 = f(t, &x);
        let k2 = f(t + h / 2.0, &add(&x, &k1, h / 2.0));
        let k3 = f(t + h / 2.0, &add(&x, &k2, h / 2.0));
        let k4 = f(t + h, &add(&x, &k3, h));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        t = f64::from(k + 1) * h;
        assert_eq!(inst.set_states(&x), OK);
        assert_eq!(inst.completed_integrator_step(), (OK, false, false));
        if [2000, 5000, 10000, 20000, 30000].contains(&(k + 1)) {
            rows.push(x);
        }
    }
    for (x, (t_ref, x_ref)) in rows.iter().zip(REFERENCE) {
        for j in [0, 2] {
            assert!((x[j] - x_ref[j]).abs() < 1e-6, "theta{}({t_ref}) = {}, reference {}", j / 2, x[j], x_ref[j]);
        }
    }
    assert_eq!(inst.enter_event_mode(), OK);
    assert_eq!(inst.terminate(), OK);
}

/// The values of `unknowns` at states `x` and input `tau` of a continuous-time instance.
fn evaluate(inst: &Instance3, x: &[f64; 4], tau: f64, unknowns: &[&str]) -> Vec<f64> {
    assert_eq!(inst.set_states(x), OK);
    assert_eq!(inst.set_f64(&["tau"], &[tau]), OK);
    inst.f64s(unknowns)
}

#[test]
fn directional_and_adjoint_derivatives_match_central_differences() {
    let inst = Instance3::new(Kind::ModelExchange);
    // Friction on both joints, so that no column vanishes by accident.
    assert_eq!(inst.set_f64(&["b0", "fc0", "b1", "fc1"], &[1e-4, 2e-3, 5e-5, 1e-3]), OK);
    assert_eq!(inst.enter_init(None, 0.0, None), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.update_discrete_states().0, OK);
    assert_eq!(inst.enter_continuous_time_mode(), OK);
    let unknowns = ["der(theta0)", "der(omega0)", "der(theta1)", "der(omega1)", "energy", "theta1"];
    let knowns = ["theta0", "omega0", "theta1", "omega1", "tau"];
    let (x, tau, h) = ([0.3, 1.7, 2.1, -3.2], 0.05, 1e-6);
    let mut jacobian = vec![[0.0; 5]; unknowns.len()];
    let mut worst: f64 = 0.0;
    for (j, known) in knowns.iter().enumerate() {
        evaluate(&inst, &x, tau, &unknowns);
        let (s, exact) = inst.directional(&unknowns, &[known], &[1.0]);
        assert_eq!(s, OK, "{:?}", inst.log.messages());
        let (mut xp, mut xm, mut up, mut um) = (x, x, tau, tau);
        if j < 4 {
            xp[j] += h;
            xm[j] -= h;
        } else {
            (up, um) = (tau + h, tau - h);
        }
        let (fp, fm) = (evaluate(&inst, &xp, up, &unknowns), evaluate(&inst, &xm, um, &unknowns));
        for i in 0..unknowns.len() {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            let rel = (exact[i] - fd).abs() / fd.abs().max(exact[i].abs()).max(1e-3);
            worst = worst.max(rel);
            assert!(rel < 1e-6, "d {} / d {known}: {} vs {fd}", unknowns[i], exact[i]);
            jacobian[i][j] = exact[i];
        }
    }
    evaluate(&inst, &x, tau, &unknowns);
    // A combined seed is the Jacobian times the seed; the adjoint is its transpose times a seed.
    let seed = [0.5, -2.0, 1.5, 0.25, 3.0];
    let (s, combined) = inst.directional(&unknowns, &knowns, &seed);
    assert_eq!(s, OK);
    for (i, row) in jacobian.iter().enumerate() {
        let expected: f64 = row.iter().zip(seed).map(|(a, b)| a * b).sum();
        assert!((combined[i] - expected).abs() <= 1e-12 * expected.abs().max(1.0), "row {i}");
    }
    let weights = [1.0, -0.5, 2.0, 0.75, -1.25, 3.0];
    let (s, adjoint) = inst.adjoint(&unknowns, &knowns, &weights);
    assert_eq!(s, OK, "{:?}", inst.log.messages());
    for (j, a) in adjoint.iter().enumerate() {
        let expected: f64 = jacobian.iter().zip(weights).map(|(row, w)| row[j] * w).sum();
        assert!((a - expected).abs() <= 1e-12 * expected.abs().max(1.0), "column {j}: {a} vs {expected}");
    }
    println!("fmi3GetDirectionalDerivative vs central differences: max relative error {worst:.1e}");
    // Lengths that do not match their arrays, and variables that are no known / unknown.
    let k = [fmu::vr("tau")];
    let u = [fmu::vr("der(omega0)")];
    let mut out = [0.0; 2];
    // SAFETY: live instance; each array valid for the length given where it is read.
    unsafe {
        let f = api3().get_directional_derivative;
        let s = f(inst.c, u.as_ptr(), 1, k.as_ptr(), 1, [1.0, 2.0].as_ptr(), 2, out.as_mut_ptr(), 1);
        assert_logged_error(&inst, s, "fmi3GetDirectionalDerivative");
        let s = f(inst.c, u.as_ptr(), 1, k.as_ptr(), 1, [1.0].as_ptr(), 1, out.as_mut_ptr(), 2);
        assert_logged_error(&inst, s, "fmi3GetDirectionalDerivative");
        let g = api3().get_adjoint_derivative;
        let s = g(inst.c, u.as_ptr(), 1, k.as_ptr(), 1, [1.0].as_ptr(), 1, out.as_mut_ptr(), 2);
        assert_logged_error(&inst, s, "fmi3GetAdjointDerivative");
    }
    assert_logged_error(&inst, inst.directional(&["der(omega0)"], &["b0"], &[1.0]).0, "fmi3GetDirectionalDerivative");
    assert_logged_error(&inst, inst.adjoint(&["b0"], &["tau"], &[1.0]).0, "fmi3GetAdjointDerivative");
}

#[test]
fn co_simulation_gives_derivatives_of_its_outputs() {
    let inst = Instance3::initialized(Kind::CoSimulation, None);
    assert_eq!(inst.set_f64(&["tau"], &[0.17]), OK);
    for k in 0..100 {
        assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3).status, OK);
    }
    let v = inst.f64s(&["theta1", "omega0", "omega1", "J1", "m1", "l1", "L0"]);
    let [th1, w0, w1, j1, m1, l1, l0] = v[..] else { unreachable!() };
    // ∂E/∂ω1 of K = ½J1ω1² + ½m1((l1ω1)² + 2ω0ω1L0l1cosθ1 + …): closed form.
    let expected = j1 * w1 + m1 * (l1 * l1 * w1 + w0 * l0 * l1 * th1.cos());
    let (s, de) = inst.directional(&["energy"], &["omega1"], &[1.0]);
    assert_eq!(s, OK);
    assert!((de[0] - expected).abs() <= 1e-12 * expected.abs(), "{} vs {expected}", de[0]);
    let (s, adj) = inst.adjoint(&["energy", "theta0"], &["omega1", "theta0"], &[1.0, 2.0]);
    assert_eq!((s, adj[1]), (OK, 2.0));
    assert!((adj[0] - expected).abs() <= 1e-12 * expected.abs());
}

#[test]
fn fmu_states_are_the_fmi2_bytes_and_move_between_versions() {
    let inst3 = Instance3::initialized(Kind::CoSimulation, None);
    assert_eq!(inst3.set_f64(&["tau"], &[0.17]), OK);
    for k in 0..50 {
        assert_eq!(inst3.do_step(f64::from(k) * 1e-3, 1e-3).status, OK);
    }
    let bytes = inst3.serialized();
    assert_eq!(bytes.len(), furuta_fmu::SERIALIZED_SIZE);
    // An FMI 2.0 instance restores the FMI 3.0 bytes and steps on exactly as the FMI 3.0 one does.
    let inst2 = fmu::Instance::initialized(None, None);
    let (s, p) = inst2.deserialize(&bytes);
    assert_eq!(s, OK);
    assert_eq!(inst2.set_fmu_state(p), OK);
    let mut p = p;
    assert_eq!(inst2.free_fmu_state(&mut p), OK);
    for k in 50..100 {
        assert_eq!(inst2.do_step(f64::from(k) * 1e-3, 1e-3), OK);
        assert_eq!(inst3.do_step(f64::from(k) * 1e-3, 1e-3).status, OK);
    }
    assert_eq!(inst2.state().to_vec(), inst3.f64s(&STATES));
    let (s, saved) = inst2.get_fmu_state();
    assert_eq!(s, OK);
    let (s, bytes2) = inst2.serialize(saved);
    assert_eq!(s, OK);
    assert_eq!(bytes2, inst3.serialized(), "the same state gives the same bytes in both versions");
    let mut saved = saved;
    assert_eq!(inst2.free_fmu_state(&mut saved), OK);
    // Get/set on the instance itself; a state of a Model Exchange instance is refused.
    let (s, mut own) = inst3.get_state();
    assert_eq!(s, OK);
    assert_eq!(inst3.do_step(0.1, 0.05).status, OK);
    assert_eq!(inst3.set_state(own), OK);
    assert_eq!(inst3.f64s(&["time"]), [0.1]);
    assert_eq!(inst3.free_state(&mut own), OK);
    assert!(own.is_null());
    let me = Instance3::continuous_time();
    assert_logged_error(&inst3, inst3.restore(&me.serialized()), "fmi3SetFMUState");
    let mut bad = bytes.clone();
    bad[0] ^= 0xff;
    assert_logged_error(&inst3, inst3.restore(&bad), "fmi3DeserializeFMUState");
}

#[test]
fn reset_returns_to_the_instantiated_state_with_the_baked_parameters() {
    let inst = Instance3::new(Kind::CoSimulation);
    let fresh = inst.serialized();
    assert_eq!(inst.set_f64(&["b0", "theta1"], &[3e-4, 0.5]), OK);
    assert_eq!(inst.set_i32(&["cpr0"], &[2000]), OK);
    assert_eq!(inst.enter_init(Some(1e-6), 0.0, Some(1.0)), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.do_step(0.0, 0.1).status, OK);
    let theta1 = inst.f64s(&["theta1"])[0];
    let counts1 = (theta1 / std::f64::consts::TAU * 4096.0).floor() as i32;
    assert_eq!(inst.get_i32(&["cpr0", "counts1"]), (OK, vec![2000, counts1]));
    assert_eq!(inst.terminate(), OK);
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.serialized(), fresh);
    assert_eq!(inst.enter_init(None, 0.0, None), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.f64s(&["b0", "theta1"]), [furuta_model::table1().b0, std::f64::consts::PI]);
    assert_eq!(inst.get_i32(&["cpr0"]), (OK, vec![500]));
    // Int32 setters: a resolution below 1 is refused, a fixed parameter after initialization too.
    assert_logged_error(&inst, inst.set_i32(&["cpr0"], &[1000]), "fmi3SetInt32");
    assert_eq!(inst.reset(), OK);
    assert_logged_error(&inst, inst.set_i32(&["cpr1"], &[0]), "fmi3SetInt32");
}

#[test]
fn errors_reach_the_fmi3_logger_and_notes_only_with_logging_on() {
    let quiet = Instance3::with(Options3 { logging_on: false, ..Options3::new(Kind::CoSimulation) }).unwrap();
    assert!(quiet.log.messages().is_empty(), "{:?}", quiet.log.messages());
    let s = quiet.set_f64(&["tau"], &[f64::NAN]);
    assert_logged_error(&quiet, s, "fmi3SetFloat64");
    assert!(quiet.log.last().text.contains("tau"), "{:?}", quiet.log.last());
    let loud = Instance3::new(Kind::ModelExchange);
    let first = loud.log.messages();
    assert!(
        first.iter().any(|m| m.status == OK && m.category == "logEvents" && m.text.contains("Table I")),
        "{first:?}"
    );
    // SAFETY: live instance; no categories.
    assert_eq!(unsafe { (api3().set_debug_logging)(loud.c, false, 0, std::ptr::null()) }, OK);
    loud.log.clear();
    assert_eq!(loud.enter_init(None, 0.0, None), OK);
    assert_eq!(loud.exit_init(), OK);
    assert!(loud.log.messages().is_empty(), "{:?}", loud.log.messages());
    let unknown = [c"logNothing".as_ptr()];
    // SAFETY: live instance, one category string.
    let s = unsafe { (api3().set_debug_logging)(loud.c, true, 1, unknown.as_ptr()) };
    assert_logged_error(&loud, s, "fmi3SetDebugLogging");
    // A message with a `%` arrives as it is (FMI 3.0 has no format string).
    let s = loud.set_f64(&["b0"], &[-1.0]);
    assert_logged_error(&loud, s, "fmi3SetFloat64");
}

#[test]
fn a_drive_fmu_reads_its_parameters_from_the_resource_path() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(furuta_fmu::PARAMETER_FILE), "drive = \"voltage\"\nkm = 0.05\nRm = 2\nv_max = 12\n")
        .unwrap();
    let path = format!("{}/", dir.path().display());
    let token = furuta_fmu::guid_of(furuta_model::DriveKind::Voltage);
    // The torque FMU's token with the voltage drive's resources is refused, with the reason.
    let refused = Instance3::with(Options3 { resource_path: Some(path.clone()), ..Options3::new(Kind::CoSimulation) });
    let log = refused.err().expect("a torque token with a voltage parameter file");
    let m = log.last();
    assert!(m.text.starts_with("fmi3InstantiateCoSimulation") && m.text.contains("voltage"), "{m:?}");
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        let o = Options3 { resource_path: Some(path.clone()), token: Some(token.clone()), ..Options3::new(kind) };
        let inst = Instance3::with(o).map_err(|l| l.messages()).unwrap();
        let vrs = |names: &[&str]| -> Vec<u32> {
            let table = furuta_fmu::variables_for(furuta_model::DriveKind::Voltage);
            names.iter().map(|n| table.iter().find(|v| v.name == *n).unwrap().value_reference).collect()
        };
        assert_eq!(inst.enter_init(None, 0.0, None), OK);
        let (s, v) = inst.get_f64_vr(&vrs(&["km", "Rm", "v_max"]));
        assert_eq!((s, v), (OK, vec![0.05, 2.0, 12.0]));
        let volts = vrs(&["voltage"]);
        // SAFETY: live instance, one value.
        assert_eq!(unsafe { (api3().set_float64)(inst.c, volts.as_ptr(), 1, [6.0].as_ptr(), 1) }, OK);
        let (s, i) = inst.get_f64_vr(&vrs(&["current", "tau"]));
        assert_eq!(s, OK);
        assert_eq!(i, vec![3.0, 0.05 * 3.0], "i = v/Rm at rest, tau = km*i");
        assert_eq!(inst.exit_init(), OK);
    }
}

#[test]
fn instantiation_refuses_bad_arguments_with_a_logged_reason() {
    let cases: Vec<(&str, Options3)> = vec![
        ("instanceName is NULL", Options3 { name: None, ..Options3::new(Kind::CoSimulation) }),
        ("instanceName is empty", Options3 { name: Some(String::new()), ..Options3::new(Kind::ModelExchange) }),
        ("instantiationToken is NULL", Options3 { token: None, ..Options3::new(Kind::ModelExchange) }),
        (
            "not a GUID of this FMU",
            Options3 {
                token: Some("{00000000-0000-8000-8000-000000000000}".into()),
                ..Options3::new(Kind::CoSimulation)
            },
        ),
        ("eventModeUsed", Options3 { event_mode_used: true, ..Options3::new(Kind::CoSimulation) }),
    ];
    for (why, o) in cases {
        let log = Instance3::with(o).err().unwrap_or_else(|| panic!("{why}: instantiated"));
        let m = log.last();
        assert_eq!((m.status, m.category.as_str()), (ERROR, "logStatusError"), "{why}");
        assert!(m.text.starts_with("fmi3Instantiate"), "{why}: {}", m.text);
        assert!(
            m.text.contains(why) || why == "not a GUID of this FMU" && m.text.contains("is not a GUID"),
            "{why}: {}",
            m.text
        );
    }
    let log = Box::new(crate::support::fmi3::Log3::default());
    let env = &*log as *const _ as *mut c_void;
    // SAFETY: valid strings and callback; the log outlives the call.
    let c = unsafe {
        (api3().instantiate_se)(
            c"se".as_ptr(),
            c"{x}".as_ptr(),
            std::ptr::null(),
            false,
            true,
            env,
            Some(crate::support::fmi3::logger3),
            None,
            None,
            None,
        )
    };
    assert!(c.is_null());
    assert!(log.last().text.contains("not supported"), "{:?}", log.last());
}
