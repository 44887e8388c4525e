//! FMUs whose motor current is a fifth continuous state, through the C ABI: a current loop of
//! finite bandwidth (wc > 0) and a DC motor with inductance (Lm > 0, the QUBE-Servo 2's
//! published 1.16 mH). Co-Simulation (FMI 2.0 and 3.0) and Model Exchange against an
//! independent fine fixed-step RK4 integration of the model's five-state derivative
//! (`derivative_with_current`); wc → ∞ gives the ideal-loop FMU and Lm → 0 the quasi-static
//! FMU; the serialized state (format version 9) round-trips and states of another structure,
//! drive or version are refused with a message; directional derivatives over the five states
//! agree with central differences.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose
use crate::model_exchange::{EventInfo, me};
use crate::support::fmi3::{Kind, Options3, api3};
use crate::support::fmu::{CO_SIMULATION, ERROR, Instance, InstantiateOptions, MODEL_EXCHANGE, OK, api};
use furuta_fmu::{Defaults, Structure, variables_for};
use furuta_model::{Drive, DriveKind, N_WITH_CURRENT, ParameterFile, Parameters, derivative_with_current};

/// The QUBE-Servo 2 of resources/rigs/qube-servo-2-inductance.toml: its mechanics, its motor
/// (km = 0.042 N·m/A, Rm = 8.4 Ω, Lm = 1.16 mH) on a ±10 V amplifier.
fn qube(lm: f64) -> String {
    format!(
        "I0 = 2.3339166666666672e-4\nL0 = 0.085\nm1 = 0.024\nl1 = 0.0645\nJ1 = 3.3282e-5\nb0 = 0\nfc0 = 0\n\
         b1 = 0\nfc1 = 0\ndrive = \"voltage\"\nkm = 0.042\nRm = 8.4\nLm = {lm:e}\nv_max = 10\n"
    )
}

/// The paper's rig with illustrative friction on a servo drive: km = 0.05 N·m/A, i_max = 2 A
/// and a current loop of bandwidth `wc` [rad/s] (0: the ideal loop).
fn current_loop(wc: f64) -> String {
    format!("b0 = 4e-4\nfc0 = 3e-3\nb1 = 2e-5\nfc1 = 1e-4\ndrive = \"current\"\nkm = 0.05\ni_max = 2\nwc = {wc:e}\n")
}

/// The shipped parameter file of the QUBE-Servo 2 with its inductance.
const QUBE_RIG_FILE: &str = include_str!("../../resources/rigs/qube-servo-2-inductance.toml");

/// A resources folder holding `toml`, its URI, the GUID of the FMU packed with it and its file.
fn resources(toml: &str) -> (tempfile::TempDir, String, String, ParameterFile) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(furuta_fmu::PARAMETER_FILE), toml).unwrap();
    let file = ParameterFile::with_current_from_toml_str(toml).unwrap();
    let guid = furuta_fmu::guid_for(&Defaults::from_file(&file));
    let uri = format!("file://{}/", dir.path().display());
    (dir, uri, guid, file)
}

/// An instance of the FMU packed with `toml`, set up with tolerance `tol` and initialized.
fn instance(toml: &str, fmu_type: std::ffi::c_int, tol: f64) -> (tempfile::TempDir, Instance, ParameterFile) {
    let (dir, uri, guid, file) = resources(toml);
    let inst =
        Instance::with(InstantiateOptions { resource_location: Some(uri), guid, fmu_type, ..Default::default() })
            .unwrap_or_else(|log| panic!("{:?}", log.messages()));
    assert_eq!(inst.setup(Some(tol), 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    (dir, inst, file)
}

/// The value reference of `name` in the FMU of `drive`.
fn vr(drive: &Drive, name: &str) -> u32 {
    variables_for(drive).iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no {name}")).value_reference
}

fn reals(inst: &Instance, drive: &Drive, names: &[&str]) -> Vec<f64> {
    let vrs: Vec<u32> = names.iter().map(|n| vr(drive, n)).collect();
    let (s, v) = inst.get_real_vr(&vrs);
    assert_eq!(s, OK, "{names:?}: {:?}", inst.log.messages().last());
    v
}

/// The input of the experiments: `amplitude` (V or A) over the first 0.2 s, then 0.
fn input(k: u32, amplitude: f64) -> f64 {
    if k < 200 { amplitude } else { 0.0 }
}

/// The states (θ0, θ̇0, θ1, θ̇1, i) after each 1 ms step of a run of `ms` steps.
type Run = Vec<[f64; N_WITH_CURRENT]>;

/// The independent reference: RK4 of the model's five-state derivative with `sub` fixed steps
/// per 1 ms, the input held over each millisecond, from rest hanging with i = 0.
fn rk4(p: &Parameters, drive: &Drive, amplitude: f64, ms: u32, sub: u32) -> Run {
    let mut y = [0.0, 0.0, std::f64::consts::PI, 0.0, 0.0];
    let h = 1e-3 / f64::from(sub);
    let add = |a: &[f64; 5], k: &[f64; 5], c: f64| -> [f64; 5] { core::array::from_fn(|j| a[j] + c * k[j]) };
    let mut out = Vec::new();
    for k in 0..ms {
        let u = input(k, amplitude);
        let f = |y: &[f64; 5]| derivative_with_current(p, drive, y, u);
        for _ in 0..sub {
            let k1 = f(&y);
            let k2 = f(&add(&y, &k1, 0.5 * h));
            let k3 = f(&add(&y, &k2, 0.5 * h));
            let k4 = f(&add(&y, &k3, h));
            y = core::array::from_fn(|j| y[j] + h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]));
        }
        out.push(y);
    }
    out
}

/// A Co-Simulation run of `inst` (FMI 2.0): 1 ms steps with [`input`], the outputs after each.
fn cs_run(inst: &Instance, drive: &Drive, amplitude: f64, ms: u32) -> Run {
    let u = vr(drive, drive.kind.input_name());
    let mut out = Vec::new();
    for k in 0..ms {
        assert_eq!(inst.set_real_vr(&[u], &[input(k, amplitude)]), OK);
        assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK, "{:?}", inst.log.messages().last());
        let v = reals(inst, drive, &["theta0", "omega0", "theta1", "omega1", "current", "tau"]);
        assert!((v[5] - drive.parameters.km * v[4]).abs() <= 1e-15, "tau = km*i: {v:?}");
        out.push([v[0], v[1], v[2], v[3], v[4]]);
    }
    out
}

/// A Model Exchange run of `inst` (FMI 2.0): the same RK4 as [`rk4`], of fmi2GetDerivatives,
/// through fmi2SetContinuousStates and fmi2GetContinuousStates.
fn me_run(inst: &Instance, drive: &Drive, amplitude: f64, ms: u32, sub: u32) -> Run {
    let m = me();
    let c = inst.c;
    let u = vr(drive, drive.kind.input_name());
    let mut info = EventInfo::default();
    // SAFETY: live instance, arrays of the lengths given throughout.
    unsafe {
        assert_eq!((m.new_discrete_states)(c, &mut info), OK);
        assert_eq!((m.enter_continuous_time_mode)(c), OK);
    }
    let h = 1e-3 / f64::from(sub);
    let f = |t: f64, y: &[f64; 5]| -> [f64; 5] {
        let mut d = [f64::NAN; 5];
        // SAFETY: as above.
        unsafe {
            assert_eq!((m.set_time)(c, t), OK);
            assert_eq!((m.set_continuous_states)(c, y.as_ptr(), 5), OK);
            assert_eq!((m.get_derivatives)(c, d.as_mut_ptr(), 5), OK);
        }
        d
    };
    let mut y = [0.0; 5];
    // SAFETY: as above.
    unsafe { assert_eq!((m.get_continuous_states)(c, y.as_mut_ptr(), 5), OK) };
    assert_eq!(y, [0.0, 0.0, std::f64::consts::PI, 0.0, furuta_model::LOOP_INITIAL_CURRENT]);
    let add = |a: &[f64; 5], k: &[f64; 5], c: f64| -> [f64; 5] { core::array::from_fn(|j| a[j] + c * k[j]) };
    let mut out = Vec::new();
    for k in 0..ms {
        // SAFETY: as above; the input changes in event mode.
        unsafe {
            assert_eq!((m.enter_event_mode)(c), OK);
            assert_eq!(inst.set_real_vr(&[u], &[input(k, amplitude)]), OK);
            assert_eq!((m.new_discrete_states)(c, &mut info), OK);
            assert_eq!((m.enter_continuous_time_mode)(c), OK);
        }
        for j in 0..sub {
            let t = f64::from(k) * 1e-3 + f64::from(j) * h;
            let k1 = f(t, &y);
            let k2 = f(t + 0.5 * h, &add(&y, &k1, 0.5 * h));
            let k3 = f(t + 0.5 * h, &add(&y, &k2, 0.5 * h));
            let k4 = f(t + h, &add(&y, &k3, h));
            y = core::array::from_fn(|j| y[j] + h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]));
        }
        out.push(y);
    }
    out
}

/// The largest difference of the angles θ0, θ1 [rad] and of the current [A] between two runs.
fn difference(a: &Run, b: &Run) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    let mut angle: f64 = 0.0;
    let mut current: f64 = 0.0;
    for (x, y) in a.iter().zip(b) {
        angle = angle.max((x[0] - y[0]).abs()).max((x[2] - y[2]).abs());
        current = current.max((x[4] - y[4]).abs());
    }
    (angle, current)
}

#[test]
fn the_shipped_qube_file_has_the_published_inductance_and_exports_five_states() {
    let file = ParameterFile::with_current_from_toml_str(QUBE_RIG_FILE).unwrap();
    assert_eq!((file.drive.kind, file.drive.parameters.lm), (DriveKind::Voltage, 1.16e-3));
    assert_eq!((file.drive.parameters.km, file.drive.parameters.rm, file.drive.parameters.v_max), (0.042, 8.4, 10.0));
    let s = Structure::from(&file.drive);
    assert_eq!((s.n_states(), s.current_state), (5, true));
    let d = variables_for(file.drive).iter().find(|v| v.name == "der(current)").unwrap();
    assert_eq!(d.derivative_of().map(|v| v.name), Some("current"));
    // The four-state file's FMU keeps its four states and no der(current).
    let quasi = ParameterFile::with_current_from_toml_str(&qube(0.0)).unwrap();
    assert!(variables_for(quasi.drive).iter().all(|v| v.name != "der(current)" && v.name != "Lm"));
}

#[test]
fn a_qube_fmu_with_inductance_follows_the_five_state_model_in_co_simulation_and_model_exchange() {
    let toml = qube(1.16e-3);
    let (_d, cs, file) = instance(&toml, CO_SIMULATION, 1e-12);
    let drive = file.drive;
    assert_eq!(reals(&cs, &drive, &["Lm", "current"]), [1.16e-3, 0.0]);
    let reference = rk4(&file.parameters, &drive, 8.0, 3000, 100);
    let fmu = cs_run(&cs, &drive, 8.0, 3000);
    let swing = reference.iter().map(|y| (y[2] - std::f64::consts::PI).abs()).fold(0.0, f64::max);
    let peak = reference.iter().map(|y| y[4].abs()).fold(0.0, f64::max);
    assert!(swing > 0.5 && peak > 0.5, "the 8 V pulse swings the pendulum ({swing} rad) with {peak} A");
    let (angle, current) = difference(&fmu, &reference);
    eprintln!("QUBE Lm = 1.16 mH, CS vs RK4: {angle:.1e} rad, {current:.1e} A");
    assert!(angle <= 1e-6 && current <= 1e-6, "CS: {angle:e} rad, {current:e} A");
    // The current lags the voltage: 0.138 ms after the pulse starts it has not reached (8 V - back-EMF)/Rm.
    let (_d, me_inst, _) = instance(&toml, MODEL_EXCHANGE, 1e-12);
    let me = me_run(&me_inst, &drive, 8.0, 3000, 100);
    let (angle, current) = difference(&me, &reference);
    eprintln!("QUBE Lm = 1.16 mH, ME vs RK4: {angle:.1e} rad, {current:.1e} A");
    assert!(angle <= 1e-9 && current <= 1e-9, "ME: {angle:e} rad, {current:e} A");
}

#[test]
fn a_current_loop_fmu_follows_the_five_state_model_in_co_simulation_and_model_exchange() {
    let toml = current_loop(200.0);
    let (_d, cs, file) = instance(&toml, CO_SIMULATION, 1e-12);
    let drive = file.drive;
    let reference = rk4(&file.parameters, &drive, 3.0, 3000, 20);
    let fmu = cs_run(&cs, &drive, 3.0, 3000);
    // The loop's current after the first millisecond: 2 A (clamped) times 1 - e^{-wc·1 ms}.
    assert!((fmu[0][4] - 2.0 * (1.0 - (-0.2f64).exp())).abs() < 1e-12, "{}", fmu[0][4]);
    let (angle, current) = difference(&fmu, &reference);
    eprintln!("current loop wc = 200 rad/s, CS vs RK4: {angle:.1e} rad, {current:.1e} A");
    assert!(angle <= 1e-6 && current <= 1e-6, "CS: {angle:e} rad, {current:e} A");
    let (_d, me_inst, _) = instance(&toml, MODEL_EXCHANGE, 1e-12);
    let me = me_run(&me_inst, &drive, 3.0, 3000, 20);
    let (angle, current) = difference(&me, &reference);
    assert!(angle <= 1e-9 && current <= 1e-9, "ME: {angle:e} rad, {current:e} A");
}

#[test]
fn a_fast_current_loop_is_the_ideal_loop_fmu() {
    let ideal = {
        let (_d, inst, file) = instance(&current_loop(0.0), CO_SIMULATION, 1e-12);
        assert_eq!(Structure::from(&file.drive).n_states(), 4);
        cs_run(&inst, &file.drive, 3.0, 1000)
    };
    let mut last = f64::INFINITY;
    for wc in [1e3, 1e4, 1e5, 1e8] {
        let (_d, inst, file) = instance(&current_loop(wc), CO_SIMULATION, 1e-12);
        let run = cs_run(&inst, &file.drive, 3.0, 1000);
        // The ideal loop's current output is the clamped command of the step that just ended;
        // compare the angles only.
        let (d, _) = difference(&run, &ideal);
        eprintln!("wc = {wc:e} rad/s: {d:.2e} rad from the ideal loop");
        assert!(d < last / 5.0, "wc = {wc:e}: {d:e} after {last:e}");
        last = d;
    }
    assert!(last < 1e-6, "{last:e}");
}

#[test]
fn a_small_inductance_converges_to_the_quasi_static_fmu() {
    let quasi = {
        let (_d, inst, file) = instance(&qube(0.0), CO_SIMULATION, 1e-12);
        assert_eq!(Structure::from(&file.drive).n_states(), 4);
        cs_run(&inst, &file.drive, 8.0, 1000)
    };
    let mut last = f64::INFINITY;
    for lm in [1e-3, 1e-4, 1e-5] {
        let (_d, inst, file) = instance(&qube(lm), CO_SIMULATION, 1e-12);
        let run = cs_run(&inst, &file.drive, 8.0, 1000);
        let (d, _) = difference(&run, &quasi);
        eprintln!("Lm = {lm:e} H: {d:.2e} rad from the quasi-static motor");
        // First order in Lm: about a tenth per decade.
        assert!(last.is_infinite() || (last / d - 10.0).abs() < 2.0, "Lm = {lm:e}: {d:e} after {last:e}");
        last = d;
    }
    assert!(last < 1e-4, "{last:e}");
}

#[test]
fn fmi3_co_simulation_and_model_exchange_of_the_qube_follow_the_model() {
    let toml = qube(1.16e-3);
    let (dir, _uri, guid, file) = resources(&toml);
    let drive = file.drive;
    let a = api3();
    let reference = rk4(&file.parameters, &drive, 8.0, 1000, 100);
    let resource_path = Some(dir.path().display().to_string());
    let options =
        |kind| Options3 { token: Some(guid.clone()), resource_path: resource_path.clone(), ..Options3::new(kind) };
    let u = vr(&drive, "voltage");
    let outputs: Vec<u32> = ["theta0", "omega0", "theta1", "omega1", "current"].iter().map(|n| vr(&drive, n)).collect();
    // Co-Simulation.
    let cs = crate::support::fmi3::Instance3::with(options(Kind::CoSimulation)).map_err(|l| l.messages()).unwrap();
    assert_eq!(cs.enter_init(Some(1e-12), 0.0, None), OK);
    assert_eq!(cs.exit_init(), OK);
    let mut run = Vec::new();
    for k in 0..1000u32 {
        // SAFETY: live instance, arrays of their lengths.
        assert_eq!(unsafe { (a.set_float64)(cs.c, &u, 1, &input(k, 8.0), 1) }, OK);
        assert_eq!(cs.do_step(f64::from(k) * 1e-3, 1e-3).status, OK);
        let (s, v) = cs.get_f64_vr(&outputs);
        assert_eq!(s, OK);
        run.push([v[0], v[1], v[2], v[3], v[4]]);
    }
    let (angle, current) = difference(&run, &reference);
    assert!(angle <= 1e-6 && current <= 1e-6, "fmi3 CS: {angle:e} rad, {current:e} A");
    // Model Exchange: five states, their nominals, derivatives at the reference's states.
    let me = crate::support::fmi3::Instance3::with(options(Kind::ModelExchange)).map_err(|l| l.messages()).unwrap();
    assert_eq!(me.enter_init(None, 0.0, None), OK);
    assert_eq!(me.exit_init(), OK);
    assert_eq!(me.enter_continuous_time_mode(), OK);
    let mut n = 0;
    let mut nominals = [0.0; 5];
    // SAFETY: live instance, arrays of their lengths.
    unsafe {
        assert_eq!((a.get_number_of_continuous_states)(me.c, &mut n), OK);
        assert_eq!((a.get_nominals_of_continuous_states)(me.c, nominals.as_mut_ptr(), 5), OK);
        assert_eq!((a.get_nominals_of_continuous_states)(me.c, nominals.as_mut_ptr(), 4), ERROR);
    }
    assert_eq!((n, nominals), (5, [1.0; 5]));
    let y = reference[150];
    let mut d = [0.0; 5];
    // SAFETY: as above.
    unsafe {
        assert_eq!(me.enter_event_mode(), OK);
        assert_eq!((a.set_float64)(me.c, &u, 1, &8.0, 1), OK);
        assert_eq!(me.enter_continuous_time_mode(), OK);
        assert_eq!((a.set_continuous_states)(me.c, y.as_ptr(), 5), OK);
        assert_eq!((a.get_continuous_state_derivatives)(me.c, d.as_mut_ptr(), 5), OK);
        assert_eq!((a.get_continuous_state_derivatives)(me.c, d.as_mut_ptr(), 4), ERROR);
    }
    assert_eq!(d, derivative_with_current(&file.parameters, &drive, &y, 8.0));
    // The adjoint over the five states is the transposed directional derivative.
    let knowns: Vec<u32> =
        ["theta0", "omega0", "theta1", "omega1", "current", "voltage"].iter().map(|s| vr(&drive, s)).collect();
    let unknowns: Vec<u32> =
        ["der(omega0)", "der(omega1)", "der(current)", "tau"].iter().map(|s| vr(&drive, s)).collect();
    let seed = [0.5, -1.0, 2.0, 3.0];
    let mut adjoint = [0.0; 6];
    // SAFETY: as above.
    let s = unsafe {
        (a.get_adjoint_derivative)(
            me.c,
            unknowns.as_ptr(),
            4,
            knowns.as_ptr(),
            6,
            seed.as_ptr(),
            4,
            adjoint.as_mut_ptr(),
            6,
        )
    };
    assert_eq!(s, OK);
    for (j, known) in knowns.iter().enumerate() {
        let mut column = [0.0; 4];
        // SAFETY: as above.
        let s = unsafe {
            (a.get_directional_derivative)(me.c, unknowns.as_ptr(), 4, known, 1, &1.0, 1, column.as_mut_ptr(), 4)
        };
        assert_eq!(s, OK);
        let expected: f64 = column.iter().zip(seed).map(|(c, s)| c * s).sum();
        assert!((adjoint[j] - expected).abs() <= 1e-12 * expected.abs().max(1.0), "{j}: {} vs {expected}", adjoint[j]);
    }
}

#[test]
fn directional_derivatives_over_the_five_states_match_central_differences() {
    for toml in [qube(1.16e-3), current_loop(200.0)] {
        let (_d, inst, file) = instance(&toml, MODEL_EXCHANGE, 1e-10);
        let drive = file.drive;
        let m = me();
        let mut info = EventInfo::default();
        // SAFETY: live instance throughout, arrays of the lengths given.
        unsafe {
            assert_eq!(inst.set_real_vr(&[vr(&drive, drive.kind.input_name())], &[1.5]), OK);
            assert_eq!((m.new_discrete_states)(inst.c, &mut info), OK);
            assert_eq!((m.enter_continuous_time_mode)(inst.c), OK);
        }
        let y = [0.3, 1.7, 2.1, -3.2, 0.4];
        // SAFETY: live instance, five states.
        let set = |y: &[f64; 5]| unsafe { assert_eq!((m.set_continuous_states)(inst.c, y.as_ptr(), 5), OK) };
        let unknown_names =
            ["der(theta0)", "der(omega0)", "der(theta1)", "der(omega1)", "der(current)", "current", "tau"];
        let unknowns: Vec<u32> = unknown_names.iter().map(|n| vr(&drive, n)).collect();
        let knowns = ["theta0", "omega0", "theta1", "omega1", "current"];
        for (j, known) in knowns.iter().enumerate() {
            set(&y);
            let mut exact = [f64::NAN; 7];
            // SAFETY: as above.
            let s = unsafe {
                (api().get_directional_derivative)(
                    inst.c,
                    unknowns.as_ptr(),
                    7,
                    &vr(&drive, known),
                    1,
                    &1.0,
                    exact.as_mut_ptr(),
                )
            };
            assert_eq!(s, OK, "{:?}", inst.log.last());
            let h = 1e-6;
            let at = |d: f64| {
                let mut z = y;
                z[j] += d;
                set(&z);
                reals(&inst, &drive, &unknown_names)
            };
            let (p, q) = (at(h), at(-h));
            for (k, name) in unknown_names.iter().enumerate() {
                let fd = (p[k] - q[k]) / (2.0 * h);
                let scale = fd.abs().max(exact[k].abs()).max(1e-3);
                assert!((exact[k] - fd).abs() <= 1e-6 * scale, "d {name}/d {known}: {} vs {fd}", exact[k]);
            }
        }
        // The output `current` is the state: its derivative by the current is 1, by the others 0.
        set(&y);
        let mut d = [0.0];
        // SAFETY: as above.
        let s = unsafe {
            (api().get_directional_derivative)(
                inst.c,
                &vr(&drive, "current"),
                1,
                &vr(&drive, "current"),
                1,
                &1.0,
                d.as_mut_ptr(),
            )
        };
        assert_eq!((s, d[0]), (OK, 1.0));
    }
}

#[test]
fn the_dependencies_of_the_five_state_fmus_are_the_nonzero_partial_derivatives() {
    for toml in [qube(1.16e-3), current_loop(200.0)] {
        let (_d, inst, file) = instance(&toml, CO_SIMULATION, 1e-10);
        let drive = file.drive;
        assert_eq!(inst.set_real_vr(&[vr(&drive, drive.kind.input_name())], &[1.5]), OK);
        // An arm spring, so that the accelerations depend on theta0 as declared.
        assert_eq!(inst.set_real_vr(&[vr(&drive, "k0")], &[2e-3]), OK);
        assert_eq!(inst.do_step(0.0, 0.05), OK, "away from rest: every rate and the current non-zero");
        let table = variables_for(drive);
        let knowns = ["theta0", "omega0", "theta1", "omega1", "current", drive.kind.input_name()];
        for v in table.iter().filter(|v| v.ty == furuta_fmu::VarType::Real) {
            let Some(deps) = v.dependencies(furuta_fmu::Phase::Continuous) else { continue };
            for known in knowns {
                let mut d = [0.0];
                // SAFETY: live instance, arrays of the lengths given.
                let s = unsafe {
                    (api().get_directional_derivative)(
                        inst.c,
                        &v.value_reference,
                        1,
                        &vr(&drive, known),
                        1,
                        &1.0,
                        d.as_mut_ptr(),
                    )
                };
                assert_eq!(s, OK, "{} on {known}", v.name);
                // A state output lists its own state (d theta0/d theta0 = 1).
                let declared = deps.iter().any(|k| k.name == known);
                assert_eq!(d[0] != 0.0, declared, "{} on {known}: {}", v.name, d[0]);
            }
        }
    }
}

#[test]
fn five_state_states_serialize_in_version_9_and_other_structures_refuse_them() {
    let toml = qube(1.16e-3);
    let (_d, inst, file) = instance(&toml, CO_SIMULATION, 1e-10);
    let drive = file.drive;
    assert_eq!(inst.set_real_vr(&[vr(&drive, "voltage")], &[5.0]), OK);
    assert_eq!(inst.do_step(0.0, 0.01), OK);
    let (s, mut snap) = inst.get_fmu_state();
    assert_eq!(s, OK);
    let (s, bytes) = inst.serialize(snap);
    assert_eq!(s, OK);
    assert_eq!(u16::from_le_bytes([bytes[8], bytes[9]]), furuta_fmu::CURRENT_STATE_FORMAT_VERSION);
    assert_eq!(bytes.len(), furuta_fmu::serialized_size(drive));
    assert_eq!(bytes.len(), furuta_fmu::serialized_size(DriveKind::Voltage) + 8, "the motor current's 8 bytes");
    let names = ["theta0", "omega0", "theta1", "omega1", "current"];
    let after = reals(&inst, &drive, &names);
    assert!(after[4].abs() > 0.1, "a current flows: {after:?}");
    assert_eq!(inst.do_step(0.01, 0.01), OK);
    assert_ne!(reals(&inst, &drive, &names), after);
    // Back into the same FMU: exactly the state it was, the current included.
    let (s, mut back) = inst.deserialize(&bytes);
    assert_eq!(s, OK, "{:?}", inst.log.last());
    assert_eq!(inst.set_fmu_state(back), OK);
    assert_eq!(reals(&inst, &drive, &names), after);
    // The quasi-static voltage FMU (same drive, four states) refuses it, and its state is refused here.
    let (_d2, quasi, _) = instance(&qube(0.0), CO_SIMULATION, 1e-10);
    let (s, _) = quasi.deserialize(&bytes);
    assert_eq!(s, ERROR);
    let text = quasi.log.last().text;
    assert!(text.contains("structure") && text.contains("inductance"), "{text}");
    let (_, mut qsnap) = quasi.get_fmu_state();
    let (_, qbytes) = quasi.serialize(qsnap);
    assert_eq!(u16::from_le_bytes([qbytes[8], qbytes[9]]), furuta_fmu::DRIVE_FORMAT_VERSION);
    let (s, _) = inst.deserialize(&qbytes);
    assert_eq!(s, ERROR);
    assert!(inst.log.last().text.contains("structure"), "{:?}", inst.log.last());
    // An FMU state pointer of the other structure is refused by fmi2SetFMUstate too.
    assert_eq!(inst.set_fmu_state(qsnap), ERROR);
    assert!(inst.log.last().text.contains("structure"), "{:?}", inst.log.last());
    assert_eq!(quasi.free_fmu_state(&mut qsnap), OK);
    // The current-loop FMU (another drive, five states) refuses it naming the drives.
    let (_d3, lp, _) = instance(&current_loop(200.0), CO_SIMULATION, 1e-10);
    let (s, _) = lp.deserialize(&bytes);
    assert_eq!(s, ERROR);
    assert!(lp.log.last().text.contains("voltage FMU"), "{:?}", lp.log.last());
    // Version 9 relabelled as 8 (its length is not version 8's), as version 3 (the format
    // before the encoders' samples), as version 6 (the format before the optional terms), or
    // as an unknown version.
    for (version, says) in [(8u8, "payload"), (3, "version 3"), (6, "version 6"), (10, "version 10")] {
        let mut b = bytes.clone();
        b[8] = version;
        let (s, _) = inst.deserialize(&b);
        assert_eq!(s, ERROR);
        assert!(inst.log.last().text.contains(says), "{version}: {:?}", inst.log.last());
    }
    // Any single bit flipped is refused.
    for bit in (0..bytes.len() * 8).step_by(7) {
        let mut b = bytes.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        let (s, st) = inst.deserialize(&b);
        assert_eq!((s, st.is_null()), (ERROR, true), "bit {bit} flipped was read");
    }
    assert_eq!(inst.free_fmu_state(&mut snap), OK);
    assert_eq!(inst.free_fmu_state(&mut back), OK);
}

#[test]
fn the_motor_current_is_a_state_to_set_before_initialization_and_wc_or_lm_stay_positive() {
    let (_dir, uri, guid, file) = resources(&current_loop(200.0));
    let drive = file.drive;
    let inst = Instance::with(InstantiateOptions { resource_location: Some(uri), guid, ..Default::default() }).unwrap();
    // initial="exact": the start of the current is settable before initialization.
    assert_eq!(inst.set_real_vr(&[vr(&drive, "current")], &[1.25]), OK);
    assert_eq!(inst.setup(Some(1e-10), 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(reals(&inst, &drive, &["current", "tau"]), [1.25, 0.05 * 1.25]);
    // After initialization the current is a state, not settable; wc is tunable but stays > 0.
    assert_eq!(inst.set_real_vr(&[vr(&drive, "current")], &[0.0]), ERROR);
    assert_eq!(inst.set_real_vr(&[vr(&drive, "wc")], &[0.0]), ERROR);
    assert!(inst.log.last().text.contains("wc"), "{:?}", inst.log.last());
    assert_eq!(inst.set_real_vr(&[vr(&drive, "wc")], &[400.0]), OK);
    assert_eq!(inst.set_real_vr(&[vr(&drive, "current_command")], &[0.0]), OK);
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    // The loop decays from 1.25 A toward the 0 A command at 400 rad/s.
    let i = reals(&inst, &drive, &["current"])[0];
    assert!((i - 1.25 * (-0.4f64).exp()).abs() < 1e-12, "{i}");
    let (_dir, uri, guid, file) = resources(&qube(1.16e-3));
    let q = Instance::with(InstantiateOptions { resource_location: Some(uri), guid, ..Default::default() }).unwrap();
    assert_eq!(q.set_real_vr(&[vr(&file.drive, "Lm")], &[0.0]), ERROR);
    assert_eq!(q.set_real_vr(&[vr(&file.drive, "Lm")], &[-1e-3]), ERROR);
    assert_eq!(q.set_real_vr(&[vr(&file.drive, "Lm")], &[2e-3]), OK);
    // A negative wc or Lm is told the range of this FMU (> 0), not that of the others (>= 0).
    for (inst, name) in [(&q, "Lm"), (&inst, "wc")] {
        let d = if name == "Lm" { &file.drive } else { &drive };
        assert_eq!(inst.set_real_vr(&[vr(d, name)], &[-1.0]), ERROR);
        let text = inst.log.last().text;
        assert!(text.contains(name) && text.contains("must be > 0 in this FMU"), "{text}");
    }
    assert_eq!(q.set_real_vr(&[vr(&file.drive, "km")], &[-1.0]), ERROR);
    assert!(!q.log.last().text.contains("motor current is a state"), "{:?}", q.log.last());
}

#[test]
fn the_initialization_note_shows_all_five_states() {
    let (_dir, uri, guid, file) = resources(&qube(1.16e-3));
    let inst = Instance::with(InstantiateOptions { resource_location: Some(uri), guid, ..Default::default() }).unwrap();
    assert_eq!(inst.set_real_vr(&[vr(&file.drive, "current")], &[0.375]), OK);
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    let note = inst.log.last().text;
    assert!(note.starts_with("initialized at t = 0 s"), "{note}");
    assert!(note.contains(", 0.375]") && note.contains("current"), "the motor current is missing: {note}");
}

#[test]
fn guids_differ_from_the_four_state_fmus_of_the_same_drive() {
    let (_d, uri, guid, _) = resources(&qube(1.16e-3));
    let quasi = furuta_fmu::guid_of(DriveKind::Voltage);
    assert_ne!(&guid[..19], &quasi[..19]);
    let five = Structure { drive: DriveKind::Voltage, current_state: true };
    assert_eq!(&guid[..19], &furuta_fmu::guid_of(five)[..19]);
    // The four-state voltage GUID with five-state resources: refused, naming both structures.
    let log = Instance::with(InstantiateOptions { resource_location: Some(uri), guid: quasi, ..Default::default() })
        .err()
        .expect("refused");
    let text = log.last().text;
    assert!(text.contains("inductance") && text.contains("parameters.toml"), "{text}");
}
