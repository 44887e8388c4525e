//! Drive FMUs through the C ABI: an FMU whose resources/parameters.toml names a current or
//! voltage drive takes the drive's command (`current_command` [A], `voltage` [V]) as its
//! input, has the drive's parameters as variables and the motor current and the torque as
//! outputs, steps like the model with that drive, and serializes its state in format
//! version 8, which an FMU of another drive refuses.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose
use crate::support::Rng;
use crate::support::fmu::{CO_SIMULATION, DISCARD, ERROR, Instance, InstantiateOptions, MODEL_EXCHANGE, OK};
use furuta_fmu::{Defaults, VarType, lookup_for, variables_for};
use furuta_model::{DriveKind, Excitation, ParameterFile, Pulse, Tolerances, simulate_with_drive};

/// The Table I rig on a DC motor: km = 0.05 N·m/A, Rm = 2 Ω, v_max = 12 V.
const VOLTAGE_RIG: &str = "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nv_max = 12.0\n";
/// The Table I rig on a servo drive: km = 0.05 N·m/A, i_max = 2.5 A.
const CURRENT_RIG: &str = "drive = \"current\"\nkm = 0.05\ni_max = 2.5\n";

/// A resources folder holding `toml` as parameters.toml, and the GUID of the FMU packed with it.
fn resources(toml: &str) -> (tempfile::TempDir, String, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("parameters.toml"), toml).unwrap();
    let file = ParameterFile::from_toml_str(toml).unwrap();
    let guid = furuta_fmu::guid_for(&Defaults::from_file(&file));
    let uri = format!("file://{}/", dir.path().display());
    (dir, uri, guid)
}

/// An instance of the FMU packed with `toml`, set up with tolerance `tol` and initialized.
fn drive_instance(toml: &str, fmu_type: std::ffi::c_int, tol: f64) -> (tempfile::TempDir, Instance) {
    let (dir, uri, guid) = resources(toml);
    let inst =
        Instance::with(InstantiateOptions { resource_location: Some(uri), guid, fmu_type, ..Default::default() })
            .unwrap_or_else(|log| panic!("{:?}", log.messages()));
    assert_eq!(inst.setup(Some(tol), 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    (dir, inst)
}

/// The value reference of `name` in the FMU of drive `kind`.
fn dvr(kind: DriveKind, name: &str) -> u32 {
    variables_for(kind).iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no {name}")).value_reference
}

fn reals(inst: &Instance, kind: DriveKind, names: &[&str]) -> Vec<f64> {
    let vrs: Vec<u32> = names.iter().map(|n| dvr(kind, n)).collect();
    let (s, v) = inst.get_real_vr(&vrs);
    assert_eq!(s, OK, "{names:?}: {:?}", inst.log.messages().last());
    v
}

/// Steps `inst` through a 0.2 s pulse of `amplitude` on its input, then 0, in 1 ms steps to
/// 3 s; returns (t, state, current, tau) every 0.5 s and checks `check` at every step.
fn pulse_run(
    inst: &Instance,
    kind: DriveKind,
    amplitude: f64,
    mut check: impl FnMut(f64, [f64; 4], f64, f64),
) -> Vec<(f64, [f64; 4])> {
    let input = dvr(kind, kind.input_name());
    let mut out = Vec::new();
    for k in 0..3000u32 {
        let u = if k < 200 { amplitude } else { 0.0 };
        assert_eq!(inst.set_real_vr(&[input], &[u]), OK);
        assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK, "{:?}", inst.log.messages().last());
        let v = reals(inst, kind, &["theta0", "omega0", "theta1", "omega1", "current", "tau"]);
        let x = [v[0], v[1], v[2], v[3]];
        // The outputs at the end of the step, with the input the step was taken with.
        check(u, x, v[4], v[5]);
        if (k + 1) % 500 == 0 {
            out.push((f64::from(k + 1) * 1e-3, x));
        }
    }
    out
}

/// The model's own simulation of the same pulse with the same drive, every 0.5 s.
fn simulated(toml: &str, amplitude: f64) -> Vec<(f64, [f64; 4])> {
    let file = ParameterFile::from_toml_str(toml).unwrap();
    let pulse = Excitation::Pulse(Pulse { amplitude, start: 0.0, duration: 0.2 });
    let tol = Tolerances::uniform(1e-12).unwrap();
    let x0 = [0.0, 0.0, std::f64::consts::PI, 0.0];
    let traj = simulate_with_drive(&file.parameters, &file.drive, x0, &pulse, 3.0, 0.5, tol).unwrap();
    traj.t.iter().zip(&traj.x).skip(1).map(|(&t, &x)| (t, x)).collect()
}

fn assert_close(fmu: &[(f64, [f64; 4])], model: &[(f64, [f64; 4])], eps: f64) {
    assert_eq!(fmu.len(), model.len());
    for ((t, a), (s, b)) in fmu.iter().zip(model) {
        assert!((t - s).abs() < 1e-12, "{t} vs {s}");
        for i in 0..4 {
            assert!((a[i] - b[i]).abs() < eps * (1.0 + b[i].abs()), "t = {t}, x[{i}]: FMU {} vs model {}", a[i], b[i]);
        }
    }
}

#[test]
fn a_voltage_fmu_steps_like_the_model_with_the_voltage_drive() {
    let (_dir, inst) = drive_instance(VOLTAGE_RIG, CO_SIMULATION, 1e-12);
    assert_eq!(reals(&inst, DriveKind::Voltage, &["km", "Rm", "v_max"]), [0.05, 2.0, 12.0]);
    let (km, rm) = (0.05, 2.0);
    let mut moved = false;
    let fmu = pulse_run(&inst, DriveKind::Voltage, 6.0, |v, x, i, tau| {
        let expected = (v - km * x[1]) / rm;
        assert!((i - expected).abs() <= 1e-14 * expected.abs().max(1.0), "current {i} vs {expected}");
        assert!((tau - km * i).abs() <= 1e-15, "tau {tau} vs km*i {}", km * i);
        moved |= x[1].abs() > 1.0;
    });
    assert!(moved, "the pulse moves the arm");
    assert_close(&fmu, &simulated(VOLTAGE_RIG, 6.0), 1e-9);
}

#[test]
fn the_voltage_is_clamped_at_v_max() {
    let (_dir, inst) = drive_instance(VOLTAGE_RIG, CO_SIMULATION, 1e-10);
    assert_eq!(inst.set_real_vr(&[dvr(DriveKind::Voltage, "voltage")], &[100.0]), OK);
    let v = reals(&inst, DriveKind::Voltage, &["current", "voltage"]);
    assert_eq!(v, [12.0 / 2.0, 100.0], "the input keeps its value, the motor sees 12 V");
}

#[test]
fn a_current_fmu_steps_like_the_model_with_the_current_drive() {
    let (_dir, inst) = drive_instance(CURRENT_RIG, CO_SIMULATION, 1e-12);
    let fmu = pulse_run(&inst, DriveKind::Current, 3.0, |u, _, i, tau| {
        assert_eq!(i, u.clamp(-2.5, 2.5));
        assert!((tau - 0.05 * i).abs() <= 1e-16);
    });
    assert_close(&fmu, &simulated(CURRENT_RIG, 3.0), 1e-9);
}

#[test]
fn a_voltage_fmu_in_model_exchange_gives_the_drives_derivatives() {
    let (_dir, inst) = drive_instance(VOLTAGE_RIG, MODEL_EXCHANGE, 1e-10);
    let k = DriveKind::Voltage;
    let v = 5.0;
    assert_eq!(inst.set_real_vr(&[dvr(k, "voltage")], &[v]), OK);
    // In Model Exchange the states are set through fmi2SetContinuousStates; the input alone
    // already shows the drive: at rest the torque is km v / Rm.
    let d = reals(&inst, k, &["der(omega0)", "tau", "current"]);
    assert_eq!(d[2], v / 2.0);
    assert_eq!(d[1], 0.05 * v / 2.0);
    let p = furuta_model::table1();
    let x = [0.0, 0.0, std::f64::consts::PI, 0.0];
    let expected = furuta_model::state_derivative(&p, &x, 0.05 * v / 2.0)[1];
    assert!((d[0] - expected).abs() <= 1e-12 * expected.abs(), "{} vs {expected}", d[0]);
}

#[test]
fn a_drive_fmu_names_its_input_and_has_no_torque_input() {
    for (kind, input, unit, offset) in
        [(DriveKind::Voltage, "voltage", "V", "v_offset"), (DriveKind::Current, "current_command", "A", "i_offset")]
    {
        let table = variables_for(kind);
        let v = lookup_for(kind, VarType::Real, 1).unwrap();
        assert_eq!((v.name, v.unit), (input, Some(unit)));
        assert_eq!(table.iter().filter(|v| v.causality == furuta_fmu::Causality::Input).count(), 1);
        let tau = table.iter().find(|v| v.name == "tau").unwrap();
        assert_eq!(tau.causality, furuta_fmu::Causality::Output);
        // The torque FMU's value references stay those of the torque FMU up to the encoders'
        // period, which every FMU has after its variables of interface revision 2; the optional
        // terms' parameters follow the period in every FMU, and the drive's offset comes last.
        let torque = furuta_fmu::variables();
        let period = |t: &[furuta_fmu::Variable]| t.iter().position(|v| v.name == "encoder_period").unwrap();
        let (pt, pd) = (period(torque), period(table));
        for (a, b) in torque[..pt].iter().zip(table).skip(2) {
            assert_eq!((a.name, a.value_reference), (b.name, b.value_reference));
        }
        let names = |t: &[furuta_fmu::Variable]| t.iter().map(|v| v.name).collect::<Vec<_>>();
        assert_eq!(names(&table[pd + 1..table.len() - 1]), names(&torque[pt + 1..]), "{kind:?}");
        assert_eq!(table.last().unwrap().name, offset);
    }
}

#[test]
fn a_drive_parameter_is_tunable_and_checked() {
    let (_dir, inst) = drive_instance(VOLTAGE_RIG, CO_SIMULATION, 1e-10);
    let k = DriveKind::Voltage;
    assert_eq!(inst.set_real_vr(&[dvr(k, "Rm")], &[4.0]), OK);
    assert_eq!(inst.set_real_vr(&[dvr(k, "voltage")], &[2.0]), OK);
    assert_eq!(reals(&inst, k, &["current"]), [0.5]);
    assert_eq!(inst.set_real_vr(&[dvr(k, "Rm")], &[0.0]), ERROR);
    assert!(inst.log.last().text.contains("Rm"), "{:?}", inst.log.last());
    assert_eq!(inst.set_real_vr(&[dvr(k, "current")], &[1.0]), ERROR, "an output is not settable");
    assert_eq!(reals(&inst, k, &["Rm"]), [4.0]);
}

#[test]
fn guids_differ_between_drives_and_an_instance_refuses_another_drives_guid() {
    let torque = furuta_fmu::guid();
    let (voltage, current) = (furuta_fmu::guid_of(DriveKind::Voltage), furuta_fmu::guid_of(DriveKind::Current));
    assert_ne!(&voltage[..19], &torque[..19]);
    assert_ne!(&current[..19], &torque[..19]);
    assert_ne!(&current[..19], &voltage[..19]);
    assert_eq!(torque, furuta_fmu::guid_for(&Defaults::table1()), "the torque FMU keeps its GUID");
    let (_dir, uri, guid) = resources(VOLTAGE_RIG);
    assert_eq!(&guid[..19], &voltage[..19]);
    // The torque FMU's GUID with the voltage resources, and the voltage GUID without them.
    let log = Instance::with(InstantiateOptions { resource_location: Some(uri), ..Default::default() })
        .err()
        .expect("refused");
    assert!(log.last().text.contains("voltage"), "{:?}", log.last());
    let log = Instance::with(InstantiateOptions { guid, ..Default::default() }).err().expect("refused");
    assert!(log.last().text.contains("torque drive"), "{:?}", log.last());
}

#[test]
fn a_negative_inductance_or_bandwidth_is_refused_at_instantiation() {
    for (toml, key, kind) in [
        ("drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nLm = -1e-3\n", "Lm", DriveKind::Voltage),
        ("drive = \"current\"\nkm = 0.05\nwc = -100.0\n", "wc", DriveKind::Current),
    ] {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("parameters.toml"), toml).unwrap();
        let uri = format!("file://{}/", dir.path().display());
        let guid = furuta_fmu::guid_of(kind);
        let log = Instance::with(InstantiateOptions { resource_location: Some(uri), guid, ..Default::default() })
            .err()
            .expect("refused");
        let text = log.last().text;
        assert!(text.contains(key) && text.contains("parameters.toml") && text.contains(">= 0"), "{text}");
    }
}

#[test]
fn a_four_state_guid_with_a_five_state_parameter_file_is_refused() {
    // Lm > 0 and wc > 0 make the current a state: the FMU of the four-state GUID is another one.
    for (toml, key, kind) in [
        ("drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nLm = 1e-3\n", "Lm > 0", DriveKind::Voltage),
        ("drive = \"current\"\nkm = 0.05\nwc = 100.0\n", "wc > 0", DriveKind::Current),
    ] {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("parameters.toml"), toml).unwrap();
        let uri = format!("file://{}/", dir.path().display());
        let guid = furuta_fmu::guid_of(kind);
        let log = Instance::with(InstantiateOptions { resource_location: Some(uri), guid, ..Default::default() })
            .err()
            .expect("refused");
        let text = log.last().text;
        assert!(text.contains(key) && text.contains("parameters.toml"), "{text}");
    }
}

#[test]
fn drive_states_serialize_in_version_8_and_another_drive_refuses_them() {
    let (_dir, volt) = drive_instance(VOLTAGE_RIG, CO_SIMULATION, 1e-10);
    assert_eq!(volt.set_real_vr(&[dvr(DriveKind::Voltage, "voltage")], &[3.0]), OK);
    assert_eq!(volt.do_step(0.0, 0.01), OK);
    let (s, mut snap) = volt.get_fmu_state();
    assert_eq!(s, OK);
    let (s, bytes) = volt.serialize(snap);
    assert_eq!(s, OK);
    assert_eq!(u16::from_le_bytes([bytes[8], bytes[9]]), furuta_fmu::DRIVE_FORMAT_VERSION);
    assert_eq!(bytes.len(), furuta_fmu::serialized_size(DriveKind::Voltage));
    assert!(bytes.len() > furuta_fmu::SERIALIZED_SIZE);
    // Back into the voltage FMU: exactly the state it was.
    let after = volt.state();
    assert_eq!(volt.do_step(0.01, 0.01), OK);
    let (s, mut back) = volt.deserialize(&bytes);
    assert_eq!(s, OK, "{:?}", volt.log.last());
    assert_eq!(volt.set_fmu_state(back), OK);
    assert_eq!(volt.state(), after);
    assert_eq!(reals(&volt, DriveKind::Voltage, &["voltage"]), [3.0]);
    // Into a torque FMU, and a torque state into the voltage FMU: refused with a message.
    let torque = Instance::initialized(None, None);
    let (s, _) = torque.deserialize(&bytes);
    assert_eq!(s, ERROR);
    let text = torque.log.last().text;
    assert!(text.contains("voltage FMU") && text.contains("tau FMU"), "{text}");
    let (_, mut tsnap) = torque.get_fmu_state();
    let (_, tbytes) = torque.serialize(tsnap);
    assert_eq!(u16::from_le_bytes([tbytes[8], tbytes[9]]), furuta_fmu::FORMAT_VERSION);
    let (s, _) = volt.deserialize(&tbytes);
    assert_eq!(s, ERROR);
    assert!(volt.log.last().text.contains("voltage FMU"), "{:?}", volt.log.last());
    assert_eq!(torque.free_fmu_state(&mut tsnap), OK);
    // A current-drive FMU refuses the voltage state too.
    let (_dir2, cur) = drive_instance(CURRENT_RIG, CO_SIMULATION, 1e-10);
    let (s, _) = cur.deserialize(&bytes);
    assert_eq!(s, ERROR);
    assert!(cur.log.last().text.contains("current_command FMU"), "{:?}", cur.log.last());
    // An unknown version is refused with both versions named.
    let mut v12 = bytes.clone();
    v12[8] = 12;
    let (s, _) = volt.deserialize(&v12);
    assert_eq!(s, ERROR);
    assert!(volt.log.last().text.contains("version 12"), "{:?}", volt.log.last());
    assert_eq!(volt.free_fmu_state(&mut snap), OK);
    assert_eq!(volt.free_fmu_state(&mut back), OK);
}

/// A value for the fuzz to set: ordinary, huge, zero, negative, non-finite.
fn value(rng: &mut Rng) -> f64 {
    const SPECIAL: [f64; 8] = [0.0, -1.0, 1e300, -1e300, f64::NAN, f64::INFINITY, 1e-300, 12.0];
    match rng.below(3) {
        0 => SPECIAL[rng.below(SPECIAL.len())],
        _ => (rng.next() as f64 / u64::MAX as f64 - 0.5) * 40.0,
    }
}

#[test]
fn fuzzed_calls_on_the_drive_variables_never_break_an_instance() {
    let mut rng = Rng(0x5eed_d81e_f00d_cafe);
    for (toml, kind) in [(VOLTAGE_RIG, DriveKind::Voltage), (CURRENT_RIG, DriveKind::Current)] {
        let n = variables_for(kind).len() as u32;
        let (_dir, inst) = drive_instance(toml, CO_SIMULATION, 1e-8);
        let (mut t, mut oks, mut refusals) = (0.0, 0, 0);
        for _ in 0..3000 {
            match rng.below(4) {
                // Any value reference, the drive's included, and some past the table's end.
                0 | 1 => {
                    let vr = rng.below(n as usize + 3) as u32;
                    let before = inst.get_real_vr(&(0..n).collect::<Vec<_>>()).1;
                    let s = inst.set_real_vr(&[vr], &[value(&mut rng)]);
                    assert!(s == OK || s == ERROR, "fmi2SetReal({vr}) = {s}");
                    if s == ERROR {
                        refusals += 1;
                        // All or nothing: a refused set changes no value (NaN compares by bits).
                        let after = inst.get_real_vr(&(0..n).collect::<Vec<_>>()).1;
                        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&before), bits(&after), "refused set of {vr} changed a value");
                    }
                }
                2 => {
                    let h = [1e-3, 0.05, 0.5][rng.below(3)];
                    let s = inst.do_step(t, h);
                    assert!(s == OK || s == DISCARD || s == ERROR, "fmi2DoStep = {s}");
                    if s == OK {
                        t += h;
                        oks += 1;
                    } else {
                        // A failed step leaves the instance usable after a reset to a fresh start.
                        assert_eq!(inst.reset(), OK);
                        assert_eq!(inst.setup(Some(1e-8), 0.0, None), OK);
                        assert_eq!(inst.enter_init(), OK);
                        assert_eq!(inst.exit_init(), OK);
                        t = 0.0;
                    }
                }
                _ => {
                    // Every Real the table has: fmi2OK with finite values, or an error naming one.
                    for v in variables_for(kind).iter().filter(|v| v.ty == VarType::Real) {
                        let (s, x) = inst.get_real_vr(&[v.value_reference]);
                        assert!(s == OK || s == ERROR, "fmi2GetReal({}) = {s}", v.name);
                        assert!(s != OK || x[0].is_finite() || v.name == "time", "{} = {} with fmi2OK", v.name, x[0]);
                    }
                }
            }
        }
        assert!(oks > 10 && refusals > 10, "{kind}: both outcomes occur ({oks} steps, {refusals} refusals)");
    }
}

#[test]
fn any_single_bit_flip_of_a_drive_state_is_refused() {
    let (_dir, inst) = drive_instance(VOLTAGE_RIG, CO_SIMULATION, 1e-10);
    assert_eq!(inst.set_real_vr(&[dvr(DriveKind::Voltage, "voltage")], &[5.0]), OK);
    assert_eq!(inst.do_step(0.0, 0.1), OK);
    let (_, mut snap) = inst.get_fmu_state();
    let (_, bytes) = inst.serialize(snap);
    for bit in 0..bytes.len() * 8 {
        let mut b = bytes.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        let (s, st) = inst.deserialize(&b);
        assert_eq!((s, st.is_null()), (ERROR, true), "bit {bit} flipped was read");
    }
    for len in 0..bytes.len() {
        assert_eq!(inst.deserialize(&bytes[..len]).0, ERROR, "truncated to {len}");
    }
    assert_eq!(inst.free_fmu_state(&mut snap), OK);
}

#[test]
fn directional_derivatives_carry_the_drive() {
    let (_dir, inst) = drive_instance(VOLTAGE_RIG, CO_SIMULATION, 1e-10);
    let k = DriveKind::Voltage;
    let (km, rm, v0) = (0.05, 2.0, 4.0);
    assert_eq!(inst.set_real_vr(&[dvr(k, "voltage")], &[v0]), OK);
    assert_eq!(inst.do_step(0.0, 0.1), OK, "the arm turns: omega0 is not 0");
    let unknowns: Vec<u32> = ["current", "tau", "der(omega0)", "der(omega1)"].iter().map(|n| dvr(k, n)).collect();
    let derivative = |known: &str| {
        let mut d = [f64::NAN; 4];
        // SAFETY: live instance; arrays of the lengths given.
        let s = unsafe {
            (crate::support::fmu::api().get_directional_derivative)(
                inst.c,
                unknowns.as_ptr(),
                4,
                &dvr(k, known),
                1,
                &1.0,
                d.as_mut_ptr(),
            )
        };
        assert_eq!(s, OK, "{:?}", inst.log.last());
        d
    };
    let by_v = derivative("voltage");
    let by_w = derivative("omega0");
    assert!((by_v[0] - 1.0 / rm).abs() < 1e-15 && (by_v[1] - km / rm).abs() < 1e-15, "{by_v:?}");
    assert!((by_w[0] + km / rm).abs() < 1e-15 && (by_w[1] + km * km / rm).abs() < 1e-15, "{by_w:?}");
    // d der(...)/d voltage against central differences of fmi2GetReal.
    let h = 1e-4;
    let at = |v: f64| {
        assert_eq!(inst.set_real_vr(&[dvr(k, "voltage")], &[v]), OK);
        reals(&inst, k, &["der(omega0)", "der(omega1)"])
    };
    let (p, m) = (at(v0 + h), at(v0 - h));
    for i in 0..2 {
        let fd = (p[i] - m[i]) / (2.0 * h);
        assert!((by_v[2 + i] - fd).abs() <= 1e-6 * fd.abs().max(1e-3), "der[{i}]: {} vs {fd}", by_v[2 + i]);
        assert!(fd.abs() > 1e-3, "the voltage moves the accelerations");
    }
}
