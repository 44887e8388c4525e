//! The drives against the torque model: the quasi-static voltage drive is the torque model
//! driven by km(v − km θ̇0)/Rm, the ideal current drive the torque model driven by km·u, the
//! clamps act, the torque drive is the model without a drive bit for bit, and parameter
//! files choose drives and refuse invalid ones at the key and line.

use core::f64::consts::PI;
use furuta_model::{
    DormandPrince, Drive, DriveKind, Excitation, ModelError, ParameterFile, Parameters, Pulse, Tolerances, Trajectory,
    simulate, simulate_with_current, simulate_with_drive, state::OMEGA0, state_derivative, table1,
};

/// The paper's experiment: from hanging at rest, 3 s sampled every 1 ms, tolerance 1e-10.
const STOP: f64 = 3.0;
/// Output step of the paper's experiment [s].
const STEP: f64 = 1e-3;
/// Hanging at rest.
const X0: [f64; 4] = [0.0, 0.0, PI, 0.0];

fn tol() -> Tolerances {
    Tolerances::uniform(1e-10).unwrap()
}

/// A pulse of `amplitude` on the paper's [0, 0.2) s.
fn pulse(amplitude: f64) -> Excitation {
    Excitation::Pulse(Pulse { amplitude, ..Pulse::PAPER })
}

/// Largest difference between two trajectories' states on the same grid.
fn max_difference(a: &Trajectory, b: &Trajectory) -> f64 {
    assert_eq!(a.t, b.t);
    a.x.iter().zip(&b.x).flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs())).fold(0.0, f64::max)
}

/// The torque model driven by τ = km(v − km θ̇0)/Rm for the voltage pulse `v` [V], integrated
/// here on the grid of [`simulate`] with the pulse's edge as a step boundary, without the
/// model's drive code.
fn torque_model_with_back_emf(p: &Parameters, km: f64, rm: f64, v: f64) -> Trajectory {
    let mut dp = DormandPrince::new(tol());
    let mut x = X0;
    let n = (STOP / STEP).round() as usize;
    let mut out = Trajectory::default();
    let edge = Pulse::PAPER.start + Pulse::PAPER.duration;
    for k in 0..=n {
        let t0 = k as f64 * STEP;
        out.t.push(t0);
        out.x.push(x);
        if k == n {
            break;
        }
        let t1 = (k + 1) as f64 * STEP;
        let mut pieces = vec![(t0, t1)];
        if t0 < edge - 1e-12 && edge < t1 - 1e-12 {
            pieces = vec![(t0, edge), (edge, t1)];
        }
        for (a, b) in pieces {
            let volts = if 0.5 * (a + b) < edge { v } else { 0.0 };
            dp.integrate(|x| state_derivative(p, x, km * (volts - km * x[OMEGA0]) / rm), &mut x, a, b).unwrap();
        }
    }
    out
}

#[test]
fn the_torque_drive_is_the_model_without_a_drive_bit_for_bit() {
    let p = table1();
    let plain = simulate(&p, X0, &Excitation::Pulse(Pulse::PAPER), STOP, STEP, tol()).unwrap();
    let driven =
        simulate_with_drive(&p, &Drive::TORQUE, X0, &Excitation::Pulse(Pulse::PAPER), STOP, STEP, tol()).unwrap();
    assert_eq!(plain.t, driven.t);
    assert_eq!(plain.tau, driven.tau);
    for (a, b) in plain.x.iter().zip(&driven.x) {
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
    }
    // and the pulse did move the rig
    assert!(plain.x.last().unwrap()[0].abs() > 0.1);
}

#[test]
fn the_quasi_static_voltage_drive_is_the_torque_model_driven_by_the_back_emf_law() {
    let mut p = table1();
    p.b0 = 2e-5;
    let (km, rm, volts) = (0.042, 8.4, 34.0);
    let drive = Drive::voltage_drive(km, rm, f64::INFINITY);
    let tr = simulate_with_drive(&p, &drive, X0, &pulse(volts), STOP, STEP, tol()).unwrap();
    let reference = torque_model_with_back_emf(&p, km, rm, volts);
    let d = max_difference(&tr, &reference);
    assert!(d < 1e-12, "largest difference {d:e}");
    assert_eq!(tr.tau[0], volts, "the trajectory holds the drive's command");
    // The back-EMF is felt: a torque pulse of the same initial size km·v/Rm without it ends elsewhere.
    let no_emf = simulate(&p, X0, &pulse(km * volts / rm), STOP, STEP, tol()).unwrap();
    assert!(max_difference(&tr, &no_emf) > 1e-3);
    // The same law read as extra arm damping km²/Rm and a torque km·v/Rm, through the plain model.
    let mut damped = p;
    damped.b0 += km * km / rm;
    let as_damping = simulate(&damped, X0, &pulse(km * volts / rm), STOP, STEP, tol()).unwrap();
    let d = max_difference(&tr, &as_damping);
    assert!(d < 1e-8, "as damping: largest difference {d:e}");
}

#[test]
fn the_ideal_current_drive_is_the_torque_model_driven_by_km_times_the_command() {
    let p = table1();
    let (km, amps) = (0.085, 2.0);
    let tr =
        simulate_with_drive(&p, &Drive::current_drive(km, f64::INFINITY), X0, &pulse(amps), STOP, STEP, tol()).unwrap();
    let torque = simulate(&p, X0, &pulse(km * amps), STOP, STEP, tol()).unwrap();
    let d = max_difference(&tr, &torque);
    assert!(d < 1e-12, "largest difference {d:e}");
}

#[test]
fn the_clamps_act() {
    let p = table1();
    // current: a 2 A command through a 1.5 A limit is a 1.5 A command
    let km = 0.085;
    let limited = simulate_with_drive(&p, &Drive::current_drive(km, 1.5), X0, &pulse(2.0), STOP, STEP, tol()).unwrap();
    let at_limit = simulate(&p, X0, &pulse(km * 1.5), STOP, STEP, tol()).unwrap();
    assert!(max_difference(&limited, &at_limit) < 1e-12);
    let unlimited = simulate(&p, X0, &pulse(km * 2.0), STOP, STEP, tol()).unwrap();
    assert!(max_difference(&limited, &unlimited) > 1e-3);
    // negative commands clamp at −i_max
    let negative =
        simulate_with_drive(&p, &Drive::current_drive(km, 1.5), X0, &pulse(-2.0), STOP, STEP, tol()).unwrap();
    let at_minus = simulate(&p, X0, &pulse(-km * 1.5), STOP, STEP, tol()).unwrap();
    assert!(max_difference(&negative, &at_minus) < 1e-12);
    // voltage: 34 V through a ±10 V amplifier is 10 V
    let (km, rm) = (0.042, 8.4);
    let clamped =
        simulate_with_drive(&p, &Drive::voltage_drive(km, rm, 10.0), X0, &pulse(34.0), STOP, STEP, tol()).unwrap();
    let ten =
        simulate_with_drive(&p, &Drive::voltage_drive(km, rm, f64::INFINITY), X0, &pulse(10.0), STOP, STEP, tol())
            .unwrap();
    assert!(max_difference(&clamped, &ten) < 1e-12);
    let free =
        simulate_with_drive(&p, &Drive::voltage_drive(km, rm, f64::INFINITY), X0, &pulse(34.0), STOP, STEP, tol())
            .unwrap();
    assert!(max_difference(&clamped, &free) > 1e-3);
}

#[test]
fn simulate_refuses_invalid_drive_parameters() {
    let e = simulate_with_drive(&table1(), &Drive::voltage_drive(0.042, 0.0, 10.0), X0, &pulse(1.0), 1.0, 0.1, tol())
        .unwrap_err();
    assert!(matches!(e, ModelError::InvalidParameter { name: "Rm", .. }), "{e:?}");
}

#[test]
fn a_parameter_file_chooses_the_drive_and_writes_it_back() {
    let text = "m1 = 0.024\ndrive = \"voltage\"\nkm = 0.042\nRm = 8.4\nv_max = 10\ncpr0 = 512\n";
    let f = ParameterFile::from_toml_str(text).unwrap();
    assert_eq!(f.drive, Drive::voltage_drive(0.042, 8.4, 10.0));
    assert_eq!(f.parameters.m1, 0.024);
    let back = ParameterFile::from_toml_str(&f.to_toml_string()).unwrap();
    assert_eq!(back, f);
    let f = ParameterFile::from_toml_str("drive = \"current\"\nkm = 0.085\ni_max = 2.5\nwc = 0\n").unwrap();
    assert_eq!(f.drive, Drive::current_drive(0.085, 2.5));
    assert_eq!(ParameterFile::from_toml_str(&f.to_toml_string()).unwrap(), f);
    // no drive key and drive = "torque" are the same file
    let a = ParameterFile::from_toml_str("b0 = 1e-4\n").unwrap();
    let b = ParameterFile::from_toml_str("b0 = 1e-4\ndrive = \"torque\"\n").unwrap();
    assert_eq!(a, b);
    assert_eq!(a.drive, Drive::TORQUE);
    assert_eq!(a.require_torque_drive().unwrap().b0, 1e-4);
    assert!(!a.to_toml_string().contains("drive"));
}

/// The error of reading `text`, as (line, column, message).
fn file_error(text: &str) -> (usize, usize, String) {
    match ParameterFile::from_toml_str(text) {
        Err(ModelError::ParameterFile { line, column, message }) => (line, column, message),
        other => panic!("{text:?}: {other:?}"),
    }
}

#[test]
fn invalid_drive_settings_name_the_key_and_its_line() {
    let cases: [(&str, usize, &[&str]); 9] = [
        ("b0 = 0\ndrive = \"servo\"\n", 2, &["servo", "\"torque\"", "\"current\"", "\"voltage\""]),
        ("drive = \"voltage\"\nkm = 0.042\nRm = 0\n", 3, &["Rm", "> 0"]),
        ("drive = \"voltage\"\nkm = 0.042\nRm = -8.4\n", 3, &["Rm", "> 0"]),
        ("drive = \"current\"\nkm = 0\n", 2, &["km", "> 0"]),
        ("drive = \"voltage\"\nRm = 8.4\nkm = -0.04\n", 3, &["km", "> 0"]),
        ("drive = \"voltage\"\nkm = 0.042\n", 1, &["Rm", "missing"]),
        ("\nkm = 0.042\n", 2, &["km", "drive"]),
        ("drive = \"current\"\nkm = 0.042\nv_max = 10\n", 3, &["v_max", "voltage"]),
        ("drive = \"current\"\nkm = 0.042\ni_max = -1\n", 3, &["i_max", "> 0"]),
    ];
    for (text, line, words) in cases {
        let (l, _, message) = file_error(text);
        assert_eq!(l, line, "{text:?}: {message}");
        for w in words {
            assert!(message.contains(w), "{text:?}: {message} lacks {w}");
        }
    }
    // the four-state reading of a file refuses a motor inductance: its state has no motor
    // current (the five-state readers take it; a current loop of finite bandwidth is read: see
    // the wc tests below)
    let (l, _, message) = file_error("drive = \"voltage\"\nkm = 0.04\nRm = 8\nLm = 1e-3\n");
    assert_eq!(l, 4, "{message}");
    assert!(message.contains("Lm") && message.contains("state"), "{message}");
    let (l, c, message) = file_error("drive = \"voltage\"\ndrive = \"current\"\n");
    assert_eq!((l, c), (2, 1), "{message}");
    let (l, _, message) = file_error("drive = 3\n");
    assert_eq!(l, 1, "{message}");
    assert!(ParameterFile::from_toml_str("drive = \"Voltage\"\nkm = 1\nRm = 1\n").is_err(), "names are case-sensitive");
}

#[test]
fn torque_only_readers_refuse_a_drive_at_its_key() {
    let text = "b0 = 1e-4\n\ndrive = \"current\"\nkm = 0.085\n";
    let e = Parameters::from_toml_str(text).unwrap_err();
    let ModelError::ParameterFile { line, column, message } = e else { panic!("{e:?}") };
    assert_eq!((line, column), (3, 9));
    assert!(message.contains("drive = \"current\"") && message.contains("torque"), "{message}");
    let f = ParameterFile::from_toml_str(text).unwrap();
    assert_eq!(f.drive.kind, DriveKind::Current);
    let e = f.require_torque_drive().unwrap_err();
    assert_eq!(e, ModelError::UnsupportedDrive { drive: "current" });
}

/// The model with the motor current as a fifth state: 1 s of the paper's experiment from
/// hanging at rest with no current, sampled every 10 ms, and the largest difference of the
/// mechanical states from `reference`.
fn with_current_difference(drive: &Drive, input: f64, reference: &Trajectory) -> (f64, Vec<f64>) {
    let x0 = [X0[0], X0[1], X0[2], X0[3], 0.0];
    let (tr, current) = simulate_with_current(&table1(), drive, x0, &pulse(input), 1.0, 0.01, tol()).unwrap();
    assert_eq!(tr.x[0], X0);
    (max_difference(&tr, reference), current)
}

#[test]
fn the_current_loop_converges_to_the_ideal_drive_as_its_bandwidth_grows() {
    let (km, amps, i_max) = (0.085, 2.0, 1.5);
    let ideal = Drive::current_drive(km, i_max);
    let reference = simulate_with_drive(&table1(), &ideal, X0, &pulse(amps), 1.0, 0.01, tol()).unwrap();
    let mut last = f64::INFINITY;
    for wc in [1e2, 1e3, 1e4, 1e5] {
        let mut drive = ideal;
        drive.parameters.wc = wc;
        let (d, current) = with_current_difference(&drive, amps, &reference);
        // a first-order lag of 1/wc
        // first-order convergence: a tenth of the difference per decade
        assert!(last.is_infinite() || (last / d - 10.0).abs() < 1.0, "wc = {wc}: {d:e} after {last:e}");
        last = d;
        // the loop follows the clamped command: at 0.19 s it has settled at i_max
        assert!((current[19] - i_max).abs() < 1e-6, "wc = {wc}: i = {}", current[19]);
    }
    assert!(last < 5e-3, "{last:e}");
    // the ideal loop on the five-state path: i frozen at its start, the same motion up to the
    // integrator (its error norm averages over five components instead of four)
    let (d, current) = with_current_difference(&ideal, amps, &reference);
    assert!(d < 1e-7 && current.iter().all(|&i| i == 0.0), "{d:e}");
}

#[test]
fn the_motor_with_inductance_converges_to_the_quasi_static_one_as_lm_vanishes() {
    let (km, rm, volts) = (0.042, 8.4, 34.0);
    let quasi_static = Drive::voltage_drive(km, rm, f64::INFINITY);
    let reference = simulate_with_drive(&table1(), &quasi_static, X0, &pulse(volts), 1.0, 0.01, tol()).unwrap();
    let mut last = f64::INFINITY;
    for lm in [1e-2, 1e-3, 1e-4, 1e-5] {
        let mut drive = quasi_static;
        drive.parameters.lm = lm;
        let (d, current) = with_current_difference(&drive, volts, &reference);
        // first-order convergence: a tenth of the difference per decade
        assert!(last.is_infinite() || (last / d - 10.0).abs() < 1.0, "Lm = {lm}: {d:e} after {last:e}");
        last = d;
        // after the pulse (t = 0.5 s) the current is the back-EMF's, −km θ̇0/Rm, to O(Lm)
        let reference_current = -km * reference.x[50][1] / rm;
        assert!((current[50] - reference_current).abs() < 1e-3, "Lm = {lm}: {} vs {reference_current}", current[50]);
    }
    assert!(last < 1e-3, "{last:e}");
}

#[test]
fn the_four_state_path_and_parameter_files_refuse_a_current_state() {
    let mut drive = Drive::voltage_drive(0.042, 8.4, 10.0);
    drive.parameters.lm = 1.16e-3;
    drive.validate_with_current().unwrap();
    let e = simulate_with_drive(&table1(), &drive, X0, &pulse(1.0), 1.0, 0.1, tol()).unwrap_err();
    assert!(matches!(e, ModelError::InvalidParameter { name: "Lm", .. }), "{e:?}");
    drive.parameters.lm = -1.0;
    assert!(drive.validate_with_current().is_err());
}

/// A current drive of the paper's rig: km = 0.05 N·m/A, i_max = 1.5 A, loop bandwidth `wc` [rad/s].
fn current_loop(wc: f64) -> Drive {
    let mut d = Drive::current_drive(0.05, 1.5);
    d.parameters.wc = wc;
    d
}

#[test]
fn the_closed_form_current_loop_equals_the_loop_integrated_as_a_fifth_state() {
    // The command pulse 2 A is clamped at 1.5 A; the loop starts at rest, as simulate_with_drive's.
    for wc in [20.0, 200.0, 2000.0] {
        let drive = current_loop(wc);
        let closed = simulate_with_drive(&table1(), &drive, X0, &pulse(2.0), 1.0, 0.01, tol()).unwrap();
        let (d, current) = with_current_difference(&drive, 2.0, &closed);
        assert!(d < 1e-7, "wc = {wc}: {d:e}");
        // and the integrated current follows the exact recursion i_{k+1} = a·i_k + (1 − a)·u_c
        let a = (-wc * 0.01f64).exp();
        let mut i = 0.0;
        for k in 0..current.len() {
            assert!((current[k] - i).abs() < 1e-7, "wc = {wc}, k = {k}: {} vs {i}", current[k]);
            let uc = if closed.tau[k] > 0.0 { 1.5 } else { 0.0 };
            i = a * i + (1.0 - a) * uc;
        }
    }
}

#[test]
fn the_current_loop_on_the_carried_path_converges_to_the_ideal_drive_as_wc_grows() {
    let ideal = Drive::current_drive(0.05, 1.5);
    let reference = simulate_with_drive(&table1(), &ideal, X0, &pulse(2.0), 1.0, 0.01, tol()).unwrap();
    let mut last = f64::INFINITY;
    for wc in [1e2, 1e3, 1e4, 1e5] {
        let tr = simulate_with_drive(&table1(), &current_loop(wc), X0, &pulse(2.0), 1.0, 0.01, tol()).unwrap();
        let d = max_difference(&tr, &reference);
        // a lag of 1/wc: a tenth of the difference per decade
        assert!(last.is_infinite() || (last / d - 10.0).abs() < 1.0, "wc = {wc}: {d:e} after {last:e}");
        last = d;
    }
    assert!(last < 5e-3, "{last:e}");
}

#[test]
fn the_loop_current_has_exact_derivatives_in_wc_and_its_rk4_step_converges() {
    use furuta_model::{DriveParameters, Dual, loop_rk4_step};
    let d = current_loop(200.0);
    let lifted = Drive {
        kind: d.kind,
        parameters: DriveParameters { wc: Dual::<1>::variable(200.0, 0), ..d.parameters.map(Dual::<1>::constant) },
    };
    let (i0, u, tau) = (0.3, 1.0, 2e-3);
    let i = lifted.loop_current(Dual::constant(i0), Dual::constant(u), tau);
    let e = (-200.0 * tau).exp();
    assert!((i.re - (u + (i0 - u) * e)).abs() < 1e-15);
    // ∂i/∂wc = −τ·(i0 − u)·e^{−wc τ}
    assert!((i.du[0] + tau * (i0 - u) * e).abs() < 1e-15, "{}", i.du[0]);
    // RK4 with the closed-form torque against the adaptive integration of the same 10 ms
    let p = table1();
    let x = [0.1, 2.0, 3.0, -1.0];
    let mut dp = DormandPrince::new(tol());
    let (mut reference, mut ir) = (x, i0);
    let hold = furuta_model::Hold { t0: 0.0, t1: 0.01, u };
    furuta_model::advance_with_current(&mut dp, &p, &d, &mut reference, &mut ir, hold).unwrap();
    let mut err = Vec::new();
    for n in [10, 20] {
        let (mut y, mut iy) = (x, i0);
        for _ in 0..n {
            (y, iy) = loop_rk4_step(&p, &d, &y, iy, u, 0.01 / n as f64);
        }
        assert!((iy - ir).abs() < 1e-12);
        err.push(y.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max));
    }
    // fourth order: halving the step divides the error by about 16
    assert!(err[0] / err[1] > 12.0 && err[1] < 1e-7, "{err:?}");
}

#[test]
fn a_current_loop_of_finite_bandwidth_is_the_fmu_current_state_and_a_stateless_check_refuses_it() {
    let text = "drive = \"current\"\nkm = 0.05\ni_max = 2\nwc = 200\n";
    let f = ParameterFile::from_toml_str(text).unwrap();
    assert_eq!(f.drive.parameters.wc, 200.0);
    f.drive.validate_with_loop().unwrap();
    // The FMU's reading of the file: the loop's current is a state there.
    let fmu = ParameterFile::with_current_from_toml_str(text).unwrap();
    assert!(fmu.drive.has_current_state() && fmu.drive.has_current_loop());
    fmu.drive.validate_with_current().unwrap();
    // The check of a path whose state has no motor current refuses it, naming wc.
    let e = f.drive.validate().unwrap_err();
    assert!(matches!(e, ModelError::InvalidParameter { name: "wc", .. }), "{e:?}");
    assert!(e.to_string().contains("no motor current"), "{e}");
    let e = ParameterFile::from_toml_str("drive = \"current\"\nkm = 0.05\nwc = -1\n").unwrap_err();
    assert!(matches!(e, ModelError::ParameterFile { line: 3, .. }), "{e:?}");
}
