//! The FMUs an instance of the fuzz driver can be of ([`Fmus`]): the torque FMU and the FMUs
//! packed with the parameter files of [`DRIVE_RIGS`], each drive's resources folder made for
//! the run.

use super::super::fmu::{self, InstantiateOptions};
use furuta_fmu::{Defaults, Structure, variables_for};
use furuta_model::{DriveKind, ParameterFile};
use std::ffi::{CString, c_char};

/// The parameter files of the drive FMUs besides the torque FMU: Table I on a servo drive
/// (km = 0.05 N·m/A, i_max = 2.5 A) and on a DC motor (km = 0.05 N·m/A, Rm = 2 Ω, v_max = 12 V),
/// then the same with the motor current as a state: a current loop of wc = 200 rad/s and a
/// winding inductance Lm = 1 mH.
pub const DRIVE_RIGS: [&str; 4] = [
    "drive = \"current\"\nkm = 0.05\ni_max = 2.5\n",
    "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nv_max = 12.0\n",
    "drive = \"current\"\nkm = 0.05\ni_max = 2.5\nwc = 200.0\n",
    "drive = \"voltage\"\nkm = 0.05\nRm = 2.0\nLm = 1e-3\nv_max = 12.0\n",
];

/// How many FMUs an instance can be of: the torque FMU and those of [`DRIVE_RIGS`], in the
/// order of [`Structure::ALL`].
pub const N_FMUS: usize = 1 + DRIVE_RIGS.len();

/// The FMUs an instance can be of: the torque FMU, then those of [`DRIVE_RIGS`].
pub struct Fmus {
    /// (structure, fmuResourceLocation, GUID) of each.
    fmus: Vec<(Structure, Option<CString>, CString)>,
    /// The resources folders of the drive FMUs, removed on drop.
    _dirs: Vec<tempfile::TempDir>,
}

impl Fmus {
    /// The torque FMU (no resources) and the drive FMUs, each drive's parameters.toml
    /// written into a new folder.
    pub fn new() -> Fmus {
        let mut fmus = vec![(Structure::from(DriveKind::Torque), None, CString::new(furuta_fmu::guid()).unwrap())];
        let mut dirs = Vec::new();
        for toml in DRIVE_RIGS {
            let file = ParameterFile::with_current_from_toml_str(toml).unwrap();
            let dir = tempfile::tempdir().unwrap();
            std::fs::write(dir.path().join(furuta_fmu::PARAMETER_FILE), toml).unwrap();
            let uri = CString::new(format!("file://{}/", dir.path().display())).unwrap();
            let guid = CString::new(furuta_fmu::guid_for(&Defaults::from_file(&file))).unwrap();
            fmus.push((Structure::from(&file.drive), Some(uri), guid));
            dirs.push(dir);
        }
        Fmus { fmus, _dirs: dirs }
    }

    /// The structure of FMU `k` (0 torque, 1 current, 2 voltage, 3 current loop, 4 inductance).
    pub(super) fn kind(&self, k: usize) -> Structure {
        self.fmus[k].0
    }

    /// The fmuResourceLocation of FMU `k`, or NULL.
    pub(super) fn location(&self, k: usize) -> *const c_char {
        self.fmus[k].1.as_ref().map_or(std::ptr::null(), |u| u.as_ptr())
    }

    /// The GUID of FMU `k`.
    pub(super) fn guid(&self, k: usize) -> &CString {
        &self.fmus[k].2
    }

    /// A Co-Simulation instance of FMU `k`, with a logger.
    pub(super) fn instance(&self, k: usize) -> fmu::Instance {
        let (_, uri, guid) = &self.fmus[k];
        let opts = InstantiateOptions {
            resource_location: uri.as_ref().map(|u| u.to_str().unwrap().to_string()),
            guid: guid.to_str().unwrap().to_string(),
            ..Default::default()
        };
        fmu::Instance::with(opts).map_err(|log| log.messages()).expect("fmi2Instantiate")
    }
}

impl Default for Fmus {
    fn default() -> Self {
        Fmus::new()
    }
}

/// The number of variables of the FMU of `kind` (value references 0 up to it).
pub(super) fn n_variables(kind: Structure) -> u8 {
    variables_for(kind).len() as u8
}

/// Whether value reference `vr` of the FMU of drive `kind` is a drive's limit (i_max, v_max),
/// for which +inf is legal.
pub(super) fn is_limit(kind: Structure, vr: u32) -> bool {
    variables_for(kind).get(vr as usize).is_some_and(|v| matches!(v.name, "i_max" | "v_max"))
}
