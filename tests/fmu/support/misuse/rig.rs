//! The FMUs the catalogue runs on ([`Rig`]: the torque FMU, and FMUs packed with a parameter
//! file that names a drive), a group run on each of them ([`per_rig`]), and how heavy the
//! catalogue is ([`Scale`]).

use super::super::fmu::{Instance, InstantiateOptions, OK};
use furuta_fmu::{Defaults, Structure, Variable, serialized_size, variables_for};
use furuta_model::{
    DriveKind, Excitation, ParameterFile, Pulse, Tolerances, simulate_with_current, simulate_with_drive,
};
use std::ffi::c_int;

/// The value reference of the input in every FMU of this library: the torque `tau`
/// [N·m], the current command `current_command` [A] or the voltage `voltage` [V].
pub const INPUT: u32 = 1;

/// The parameter file of the current-drive FMU: Table I on a servo drive with
/// km = 0.05 N·m/A and i_max = 2.5 A.
pub const CURRENT_RIG: &str = "drive = \"current\"\nkm = 0.05\ni_max = 2.5\n";
/// The parameter file of the voltage-drive FMU: Table I on a DC motor with
/// km = 0.05 N·m/A, Rm = 2 Ω and v_max = 12 V.
pub const VOLTAGE_RIG: &str = "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nv_max = 12.0\n";
/// The parameter file of the current-loop FMU (the motor current a state): [`CURRENT_RIG`]
/// with a loop bandwidth wc = 200 rad/s.
pub const CURRENT_LOOP_RIG: &str = "drive = \"current\"\nkm = 0.05\ni_max = 2.5\nwc = 200.0\n";
/// The parameter file of the FMU of a motor with inductance (the motor current a state):
/// [`VOLTAGE_RIG`] with Lm = 1 mH (Lm/Rm = 0.5 ms).
pub const INDUCTANCE_RIG: &str = "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nLm = 1e-3\nv_max = 12.0\n";

/// An FMU the catalogue runs on: the torque FMU (no resources: Table I), or an FMU packed
/// with a parameter file that names a drive, whose resources folder this owns.
pub struct Rig {
    /// The drive, which sets the FMU's input, variables and state format.
    pub kind: DriveKind,
    /// The drive and whether the motor current is a state: the FMU's variable table, GUID
    /// and state format.
    pub structure: Structure,
    /// The parameter file's text (empty for the torque FMU).
    pub toml: &'static str,
    /// The fmuResourceLocation (a file URI of the folder with parameters.toml), if any.
    pub uri: Option<String>,
    /// The FMU's GUID.
    pub guid: String,
    /// The folder `uri` names, removed on drop.
    _dir: Option<tempfile::TempDir>,
}

impl Rig {
    /// The torque FMU with the Table I defaults.
    pub fn torque() -> Rig {
        let structure = Structure::from(DriveKind::Torque);
        Rig { kind: DriveKind::Torque, structure, toml: "", uri: None, guid: furuta_fmu::guid(), _dir: None }
    }

    /// The FMU packed with the parameter file `toml`.
    pub fn packed(toml: &'static str) -> Rig {
        let file = ParameterFile::with_current_from_toml_str(toml).unwrap();
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(furuta_fmu::PARAMETER_FILE), toml).unwrap();
        let uri = format!("file://{}/", dir.path().display());
        let guid = furuta_fmu::guid_for(&Defaults::from_file(&file));
        let structure = Structure::from(&file.drive);
        Rig { kind: file.drive.kind, structure, toml, uri: Some(uri), guid, _dir: Some(dir) }
    }

    /// The five FMUs of the catalogue: torque, [`CURRENT_RIG`], [`VOLTAGE_RIG`], and with the
    /// motor current as a state [`CURRENT_LOOP_RIG`], [`INDUCTANCE_RIG`].
    pub fn all() -> [Rig; 5] {
        [
            Rig::torque(),
            Rig::packed(CURRENT_RIG),
            Rig::packed(VOLTAGE_RIG),
            Rig::packed(CURRENT_LOOP_RIG),
            Rig::packed(INDUCTANCE_RIG),
        ]
    }

    /// The folder with this FMU's parameters.toml as a plain path (FMI 3.0's resourcePath),
    /// if it has one.
    pub fn resource_path(&self) -> Option<String> {
        self._dir.as_ref().map(|d| format!("{}/", d.path().display()))
    }

    /// The instantiation options of this FMU (Co-Simulation, logging on).
    pub fn options(&self) -> InstantiateOptions<'static> {
        InstantiateOptions { resource_location: self.uri.clone(), guid: self.guid.clone(), ..Default::default() }
    }

    /// A new Co-Simulation instance of this FMU.
    pub fn instance(&self) -> Instance {
        Instance::with(self.options()).map_err(|log| log.messages()).expect("fmi2Instantiate")
    }

    /// An instance set up (tolerance if given, start 0, stop if given) and initialized.
    pub fn initialized(&self, tolerance: Option<f64>, stop: Option<f64>) -> Instance {
        let inst = self.instance();
        assert_eq!(inst.setup(tolerance, 0.0, stop), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), OK);
        inst
    }

    /// Every variable of this FMU.
    pub fn variables(&self) -> &'static [Variable] {
        variables_for(self.structure)
    }

    /// The value reference of the variable `name` of this FMU.
    pub fn vr(&self, name: &str) -> u32 {
        let v = self.variables().iter().find(|v| v.name == name);
        v.unwrap_or_else(|| panic!("the {} FMU has no variable {name}", self.structure)).value_reference
    }

    /// Sets the Real variables `names` of `inst` (an instance of this FMU) to `values`.
    pub fn set(&self, inst: &Instance, names: &[&str], values: &[f64]) -> c_int {
        let vrs: Vec<u32> = names.iter().map(|n| self.vr(n)).collect();
        inst.set_real_vr(&vrs, values)
    }

    /// The length of this FMU's serialized state [bytes].
    pub fn size(&self) -> usize {
        serialized_size(self.structure)
    }

    /// An input that moves the arm about as the paper's pulse does: 0.17 N·m, or the
    /// command that gives about 0.1 N·m through the drive (2 A, 6 V).
    pub fn amplitude(&self) -> f64 {
        match self.kind {
            DriveKind::Torque => 0.17,
            DriveKind::Current => 2.0,
            DriveKind::Voltage => 6.0,
        }
    }

    /// Makes the next step of `inst` (an instance of this FMU, before initialization)
    /// fail: an absurd input of 1e300 (for a drive with its limit raised to 1e300, so
    /// that the drive passes it on), so that the integrator gives up.
    pub fn absurd_input(&self, inst: &Instance) {
        let limit = match self.kind {
            DriveKind::Torque => None,
            DriveKind::Current => Some("i_max"),
            DriveKind::Voltage => Some("v_max"),
        };
        if let Some(limit) = limit {
            assert_eq!(self.set(inst, &[limit], &[1e300]), OK);
        }
        assert_eq!(inst.set_real_vr(&[INPUT], &[1e300]), OK);
    }

    /// The model's own solution (furuta-model, tolerance 1e-12) of this FMU's rig driven by
    /// `amplitude` on [0, 0.2 s), then 0, from hanging at rest: the state (θ0, θ̇0, θ1, θ̇1)
    /// at `t` [s].
    pub fn simulated(&self, amplitude: f64, t: f64) -> [f64; 4] {
        let file = ParameterFile::with_current_from_toml_str(self.toml).unwrap();
        let pulse = Excitation::Pulse(Pulse { amplitude, start: 0.0, duration: 0.2 });
        let tol = Tolerances::uniform(1e-12).unwrap();
        let x0 = [0.0, 0.0, std::f64::consts::PI, 0.0];
        if self.structure.current_state {
            // The five-state model, from the motor current at rest.
            let y0 = [x0[0], x0[1], x0[2], x0[3], furuta_model::LOOP_INITIAL_CURRENT];
            let (traj, _) = simulate_with_current(&file.parameters, &file.drive, y0, &pulse, t, t, tol).unwrap();
            return *traj.x.last().unwrap();
        }
        let traj = simulate_with_drive(&file.parameters, &file.drive, x0, &pulse, t, t, tol).unwrap();
        *traj.x.last().unwrap()
    }
}

/// Runs `group` on each FMU of [`Rig::all`]; returns (structure, cases) for each.
pub fn per_rig(group: impl Fn(&Rig) -> usize) -> Vec<(Structure, usize)> {
    Rig::all().iter().map(|rig| (rig.structure, group(rig))).collect()
}

/// The total of [`per_rig`].
pub(super) fn on_all(group: impl Fn(&Rig) -> usize) -> usize {
    per_rig(group).iter().map(|(_, n)| n).sum()
}

/// How heavy the catalogue is: `full` for the test suite, `light` under valgrind.
#[derive(Debug, Clone, Copy)]
pub struct Scale {
    /// fmi2Instantiate/fmi2FreeInstance cycles.
    pub cycles: u32,
    /// Whether to run all three 1e6 s steps (each about a million integrator steps
    /// before the step budget gives up) on every FMU; without, only the one at rest
    /// with its stop time on it, which reaches the same fmi2Discard, on the torque FMU.
    pub long_steps: bool,
    /// Threads in the concurrency case.
    pub threads: usize,
    /// Communication steps per thread.
    pub thread_steps: u32,
}

impl Scale {
    pub const FULL: Scale = Scale { cycles: 10_000, long_steps: true, threads: 8, thread_steps: 1500 };
    pub const LIGHT: Scale = Scale { cycles: 300, long_steps: false, threads: 8, thread_steps: 100 };
}
