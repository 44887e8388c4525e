//! The optional terms of real rigs (arm spring k0, bias torque tau_bias, Stribeck friction
//! fs0, fs1, vs0, vs1, the drive's offset v_offset or i_offset) in every FMU: interface
//! revision 4 keeps every value reference of revision 3 (the fixture [`REVISION_3`], taken
//! from the descriptions before the terms) and appends the terms after them; set through
//! fmi2SetReal or fmi3SetFloat64 they change the trajectory exactly as the model's own
//! simulation with them; a Stribeck torque below its joint's Coulomb torque is refused with
//! fmi2Error / fmi3Error naming the variable.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose
use crate::support::fmi3::{Instance3, Kind, Options3, assert_logged_error};
use crate::support::fmu::{CO_SIMULATION, ERROR, Instance, InstantiateOptions, OK};
use furuta_fmu::{Defaults, Structure};
use furuta_model::{
    DriveKind, DriveParameterId, Excitation, PARAMETERS, ParameterFile, Pulse, TERM_PARAMETERS, Tolerances,
    simulate_with_drive,
};

/// The variables of interface revision 3 from `time` (0) to `der(omega1)` (25) but the input
/// (1): the same in every FMU.
const COMMON: [(&str, u32); 25] = [
    ("time", 0),
    ("I0", 2),
    ("L0", 3),
    ("m1", 4),
    ("l1", 5),
    ("J1", 6),
    ("g", 7),
    ("b0", 8),
    ("fc0", 9),
    ("b1", 10),
    ("fc1", 11),
    ("eps", 12),
    ("cpr0", 13),
    ("cpr1", 14),
    ("theta0", 15),
    ("omega0", 16),
    ("theta1", 17),
    ("omega1", 18),
    ("energy", 19),
    ("counts0", 20),
    ("counts1", 21),
    ("der(theta0)", 22),
    ("der(omega0)", 23),
    ("der(theta1)", 24),
    ("der(omega1)", 25),
];

/// One FMU of interface revision 3: its parameter file (empty: the torque FMU), its input
/// (value reference 1) and the variables after `der(omega1)`, each with its value reference.
struct Revision3 {
    toml: &'static str,
    input: &'static str,
    tail: &'static [(&'static str, u32)],
}

/// The value references of interface revision 3 of every FMU (the contract an importer
/// stored; read from the descriptions the FMUs had before the optional terms).
const REVISION_3: [Revision3; 5] = [
    Revision3 { toml: "", input: "tau", tail: &[("encoder_period", 26)] },
    Revision3 {
        toml: "drive = \"current\"\nkm = 0.05\ni_max = 2.5\n",
        input: "current_command",
        tail: &[("km", 26), ("i_max", 27), ("current", 28), ("tau", 29), ("encoder_period", 30)],
    },
    Revision3 {
        toml: "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nv_max = 12.0\n",
        input: "voltage",
        tail: &[("km", 26), ("Rm", 27), ("v_max", 28), ("current", 29), ("tau", 30), ("encoder_period", 31)],
    },
    Revision3 {
        toml: "drive = \"current\"\nkm = 0.05\ni_max = 2.5\nwc = 200.0\n",
        input: "current_command",
        tail: &[
            ("km", 26),
            ("wc", 27),
            ("i_max", 28),
            ("current", 29),
            ("tau", 30),
            ("der(current)", 31),
            ("encoder_period", 32),
        ],
    },
    Revision3 {
        toml: "drive = \"voltage\"\nkm = 0.042\nRm = 8.4\nLm = 1.16e-3\nv_max = 10.0\n",
        input: "voltage",
        tail: &[
            ("km", 26),
            ("Rm", 27),
            ("Lm", 28),
            ("v_max", 29),
            ("current", 30),
            ("tau", 31),
            ("der(current)", 32),
            ("encoder_period", 33),
        ],
    },
];

impl Revision3 {
    /// The start values of the FMU packed with this parameter file.
    fn defaults(&self) -> Defaults {
        if self.toml.is_empty() {
            Defaults::table1()
        } else {
            Defaults::from_file(&ParameterFile::with_current_from_toml_str(self.toml).unwrap())
        }
    }

    /// Every variable of revision 3, by value reference.
    fn variables(&self) -> Vec<(&'static str, u32)> {
        let mut v: Vec<_> = COMMON.to_vec();
        v.insert(1, (self.input, 1));
        v.extend(self.tail);
        v
    }
}

/// The (name, value reference) of every variable of a modelDescription.xml (FMI 2.0 or
/// 3.0: both write `name="…" valueReference="…"`), in the XML's order.
fn described(xml: &str) -> Vec<(String, u32)> {
    let mut out = Vec::new();
    let mut rest = xml;
    while let Some(at) = rest.find(" name=\"") {
        rest = &rest[at + 7..];
        let name = &rest[..rest.find('"').unwrap()];
        let after = &rest[name.len() + 1..];
        if let Some(vr) = after.strip_prefix(" valueReference=\"") {
            out.push((name.to_string(), vr[..vr.find('"').unwrap()].parse().unwrap()));
        }
    }
    out
}

/// The XML element of variable `name` (FMI 2.0: the ScalarVariable with its type element;
/// FMI 3.0: the empty Float64 element).
fn element<'x>(xml: &'x str, name: &str) -> &'x str {
    let at = xml.find(&format!(" name=\"{name}\" ")).unwrap_or_else(|| panic!("no {name}"));
    let rest = &xml[at..];
    let end = if xml.contains("fmiVersion=\"3.0\"") { rest.find("/>") } else { rest.find("</ScalarVariable>") };
    &rest[..end.unwrap()]
}

/// Both descriptions (FMI 2.0, FMI 3.0) of the FMU packed with `defaults`.
fn descriptions(defaults: &Defaults) -> [(&'static str, String); 2] {
    [
        ("FMI 2.0", furuta_fmu_pack::model_description(*defaults)),
        ("FMI 3.0", furuta_fmu_pack::model_description_fmi3(*defaults)),
    ]
}

/// The names of the variables appended in revision 4 to the FMU of `drive`: the optional
/// terms' parameters, then the drive's offset.
fn appended(drive: DriveKind) -> Vec<&'static str> {
    let mut names: Vec<_> = TERM_PARAMETERS.iter().map(|id| id.info().name).collect();
    names.extend(furuta_fmu::drive_offset(drive).map(|id| id.info().name));
    names
}

#[test]
fn every_value_reference_of_interface_revision_3_is_kept_and_the_terms_are_appended() {
    for fmu in &REVISION_3 {
        let defaults = fmu.defaults();
        let old = fmu.variables();
        let n = old.len() as u32;
        for (version, xml) in descriptions(&defaults) {
            let now = described(&xml);
            let context = format!("{version}, {} FMU", Structure::from(&defaults.drive));
            let kept: Vec<(&str, u32)> = now.iter().filter(|v| v.1 < n).map(|(s, vr)| (s.as_str(), *vr)).collect();
            assert_eq!(kept, old, "{context}: the variables of revision 3");
            let names = appended(defaults.drive.kind);
            let added: Vec<(&str, u32)> = now.iter().filter(|v| v.1 >= n).map(|(s, vr)| (s.as_str(), *vr)).collect();
            let expected: Vec<(&str, u32)> = names.iter().zip(n..).map(|(&s, vr)| (s, vr)).collect();
            assert_eq!(added, expected, "{context}: appended in revision 4, in table order");
            assert_eq!(now.len(), old.len() + names.len(), "{context}");
        }
    }
}

#[test]
fn the_appended_variables_are_tunable_parameters_with_the_models_units_meanings_and_ranges() {
    for fmu in &REVISION_3 {
        let defaults = fmu.defaults();
        for (version, xml) in descriptions(&defaults) {
            for id in TERM_PARAMETERS {
                let p = id.info();
                let e = element(&xml, p.name);
                let context = format!("{version}, {}: {e}", p.name);
                assert!(e.contains("causality=\"parameter\"") && e.contains("variability=\"tunable\""), "{context}");
                assert!(e.contains(&format!("description=\"{}\"", p.description)), "{context}");
                assert!(e.contains(&format!("unit=\"{}\"", p.unit)), "{context}");
                assert!(e.contains(&format!("start=\"{}\"", fmt(p.default))), "{context}");
                // Signed (k0, tau_bias): no lower bound; fs >= 0; vs > 0 (checked when set).
                let min = if p.min == f64::NEG_INFINITY { None } else { Some("min=\"0\"") };
                match min {
                    Some(m) => assert!(e.contains(m), "{context}"),
                    None => assert!(!e.contains("min="), "{context}"),
                }
            }
            if let Some(id) = furuta_fmu::drive_offset(defaults.drive.kind) {
                let p = id.info();
                let e = element(&xml, p.name);
                assert!(e.contains("causality=\"parameter\"") && e.contains("variability=\"tunable\""), "{e}");
                assert!(e.contains(&format!("description=\"{}\"", p.description)), "{e}");
                assert!(e.contains(&format!("unit=\"{}\"", p.unit)) && e.contains("start=\"0\""), "{e}");
                assert!(!e.contains("min="), "a signed offset has no lower bound: {e}");
            }
        }
    }
    assert_eq!(PARAMETERS.len(), furuta_model::N_CORE_PARAMETERS + TERM_PARAMETERS.len());
}

/// A start value as the XML writes the defaults of the terms (0, 0.1).
fn fmt(v: f64) -> String {
    format!("{v}")
}

/// The model's parameters with every optional term on, at values that move the trajectory:
/// an arm spring, a bias torque, and Stribeck friction on the pendulum over a Coulomb torque.
const TERMS: [(&str, f64); 7] =
    [("k0", 4e-3), ("tau_bias", -2e-3), ("fc1", 1e-4), ("fs1", 3e-4), ("vs1", 0.5), ("b0", 1e-4), ("fc0", 5e-4)];

/// The parameter file of the torque FMU with [`TERMS`].
fn terms_file(drive: &str) -> ParameterFile {
    let mut toml: String = TERMS.iter().map(|(n, v)| format!("{n} = {v:e}\n")).collect();
    toml.push_str(drive);
    ParameterFile::from_toml_str(&toml).unwrap()
}

/// The model's own simulation of a 0.2 s pulse of `amplitude` on the input of `file`'s drive,
/// every 0.5 s to 3 s, from hanging at rest.
fn simulated(file: &ParameterFile, amplitude: f64) -> Vec<(f64, [f64; 4])> {
    let pulse = Excitation::Pulse(Pulse { amplitude, start: 0.0, duration: 0.2 });
    let tol = Tolerances::uniform(1e-12).unwrap();
    let x0 = [0.0, 0.0, std::f64::consts::PI, 0.0];
    let traj = simulate_with_drive(&file.parameters, &file.drive, x0, &pulse, 3.0, 0.5, tol).unwrap();
    traj.t.iter().zip(&traj.x).skip(1).map(|(&t, &x)| (t, x)).collect()
}

/// Runs a 0.2 s pulse of `amplitude` on input `u` then 0, in 1 ms steps to 3 s, through
/// `step` (set the input, do one step, read the four states); the states every 0.5 s.
fn pulse_run(amplitude: f64, mut step: impl FnMut(u32, f64) -> [f64; 4]) -> Vec<(f64, [f64; 4])> {
    let mut out = Vec::new();
    for k in 0..3000u32 {
        let x = step(k, if k < 200 { amplitude } else { 0.0 });
        if (k + 1) % 500 == 0 {
            out.push((f64::from(k + 1) * 1e-3, x));
        }
    }
    out
}

fn assert_close(fmu: &[(f64, [f64; 4])], model: &[(f64, [f64; 4])], eps: f64, context: &str) {
    assert_eq!(fmu.len(), model.len());
    for ((t, a), (s, b)) in fmu.iter().zip(model) {
        assert!((t - s).abs() < 1e-12, "{t} vs {s}");
        for i in 0..4 {
            assert!((a[i] - b[i]).abs() < eps * (1.0 + b[i].abs()), "{context}, t = {t}, x[{i}]: {} vs {}", a[i], b[i]);
        }
    }
}

/// The FMI 2.0 Co-Simulation run of the torque FMU with [`TERMS`] set through fmi2SetReal.
fn fmi2_run() -> Vec<(f64, [f64; 4])> {
    let inst = Instance::new();
    let (names, values): (Vec<&str>, Vec<f64>) = TERMS.iter().copied().unzip();
    assert_eq!(inst.set_real(&names, &values), OK, "{:?}", inst.log.messages());
    assert_eq!(inst.setup(Some(1e-12), 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK, "{:?}", inst.log.messages());
    assert_eq!(inst.real(&names), values, "read back");
    pulse_run(0.17, |k, u| {
        assert_eq!(inst.set_real(&["tau"], &[u]), OK);
        assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK, "{:?}", inst.log.messages().last());
        inst.state()
    })
}

#[test]
fn the_terms_set_through_fmi2_set_real_step_like_the_models_simulation_with_them() {
    let fmu = fmi2_run();
    let file = terms_file("");
    assert_close(&fmu, &simulated(&file, 0.17), 1e-9, "FMI 2.0 with the terms");
    // The terms matter: without them the arm ends elsewhere.
    let plain = simulated(&ParameterFile::from_toml_str("").unwrap(), 0.17);
    let moved = (fmu[5].1[0] - plain[5].1[0]).abs();
    assert!(moved > 1e-2, "the spring and the bias move the arm by {moved} rad only");
}

#[test]
fn the_terms_set_through_fmi3_set_float64_step_as_in_fmi2() {
    let inst = Instance3::new(Kind::CoSimulation);
    let (names, values): (Vec<&str>, Vec<f64>) = TERMS.iter().copied().unzip();
    assert_eq!(inst.set_f64(&names, &values), OK, "{:?}", inst.log.messages());
    assert_eq!(inst.enter_init(Some(1e-12), 0.0, None), OK);
    assert_eq!(inst.exit_init(), OK, "{:?}", inst.log.messages());
    let fmu3 = pulse_run(0.17, |k, u| {
        assert_eq!(inst.set_f64(&["tau"], &[u]), OK);
        assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3).status, OK, "{:?}", inst.log.messages().last());
        let x = inst.f64s(&["theta0", "omega0", "theta1", "omega1"]);
        [x[0], x[1], x[2], x[3]]
    });
    assert_eq!(fmu3, fmi2_run(), "FMI 3.0 and FMI 2.0 bit for bit");
    assert_close(&fmu3, &simulated(&terms_file(""), 0.17), 1e-9, "FMI 3.0 with the terms");
}

#[test]
fn a_voltage_offset_set_through_fmi2_set_real_steps_like_the_models_drive_with_it() {
    let rig = "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nv_max = 12.0\n";
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(furuta_fmu::PARAMETER_FILE), rig).unwrap();
    let base = ParameterFile::from_toml_str(rig).unwrap();
    let guid = furuta_fmu::guid_for(&Defaults::from_file(&base));
    let uri = format!("file://{}/", dir.path().display());
    let inst = Instance::with(InstantiateOptions {
        resource_location: Some(uri),
        guid,
        fmu_type: CO_SIMULATION,
        ..Default::default()
    })
    .unwrap_or_else(|log| panic!("{:?}", log.messages()));
    let table = furuta_fmu::variables_for(DriveKind::Voltage);
    let vr = |name: &str| table.iter().find(|v| v.name == name).unwrap().value_reference;
    let offset = -0.4;
    assert_eq!(inst.set_real_vr(&[vr("v_offset"), vr("k0")], &[offset, 2e-3]), OK, "{:?}", inst.log.messages());
    assert_eq!(inst.setup(Some(1e-12), 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    let states = [vr("theta0"), vr("omega0"), vr("theta1"), vr("omega1")];
    let fmu = pulse_run(6.0, |k, u| {
        assert_eq!(inst.set_real_vr(&[vr("voltage")], &[u]), OK);
        assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK, "{:?}", inst.log.messages().last());
        let (s, x) = inst.get_real_vr(&states);
        assert_eq!(s, OK);
        [x[0], x[1], x[2], x[3]]
    });
    let mut file = base;
    file.drive.parameters[DriveParameterId::VOffset] = offset;
    file.parameters.k0 = 2e-3;
    assert_close(&fmu, &simulated(&file, 6.0), 1e-9, "voltage FMU with v_offset");
}

#[test]
fn a_stribeck_torque_below_the_coulomb_torque_is_refused_naming_the_variable() {
    // FMI 2.0: each value in its range when set; the set refused at the end of initialization.
    let inst = Instance::new();
    assert_eq!(inst.set_real(&["fc1", "fs1"], &[2e-4, 1e-4]), OK);
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), ERROR);
    let m = inst.log.last();
    assert!(m.text.starts_with("fmi2ExitInitializationMode") && m.text.contains("fs1"), "{m:?}");
    // Corrected, the run starts; moving fc1 above fs1 during it is refused and changes nothing.
    assert_eq!(inst.set_real(&["fs1"], &[2e-4]), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.set_real(&["fc1"], &[3e-4]), ERROR);
    assert!(inst.log.last().text.contains("fs1"), "{:?}", inst.log.last());
    assert_eq!(inst.real(&["fc1", "fs1"]), [2e-4, 2e-4]);
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    // FMI 3.0 the same.
    let inst3 = Instance3::with(Options3::new(Kind::ModelExchange)).unwrap();
    assert_eq!(inst3.set_f64(&["fc0", "fs0"], &[1e-3, 5e-4]), OK);
    assert_eq!(inst3.enter_init(None, 0.0, None), OK);
    assert_logged_error(&inst3, inst3.exit_init(), "fmi3ExitInitializationMode");
    assert!(inst3.log.last().text.contains("fs0"), "{:?}", inst3.log.last());
    assert_eq!(inst3.set_f64(&["fs0"], &[0.0]), OK, "0: no Stribeck term");
    assert_eq!(inst3.exit_init(), OK);
}
