//! The .fmu packer: a zip archive laid out as FMI 2.0 §2.4 (or FMI 3.0 §2.5) prescribes.
//!
//! ```text
//! modelDescription.xml
//! binaries/linux64/Furuta.so        (FMI 3.0: binaries/x86_64-linux/Furuta.so)
//! resources/parameters.toml
//! documentation/index.html
//! ```
//! The binary is the same library in both: it exports the fmi2 and the fmi3 functions.
//! The archive is built in memory; the caller writes it out (whole or not at
//! all). Entries carry the zip epoch as their date, so the same inputs give the
//! same bytes.

use crate::description::model_description;
use crate::description3::{fmi3_type_name, model_description_fmi3};
use crate::walk::xml_double;
use furuta_fmu::{
    Causality, Defaults, MODEL_IDENTIFIER, PARAMETER_FILE, StartValue, Structure, Variability, variables_for,
};
use furuta_model::DriveKind;
use furuta_model::ModelError;
use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};
use thiserror::Error;
use zip::CompressionMethod;
use zip::result::ZipError;
use zip::write::{SimpleFileOptions, ZipWriter};

/// Everything that can go wrong when packing a .fmu archive.
#[derive(Debug, Error)]
pub enum PackError {
    /// The shared library to pack could not be read.
    #[error("cannot read the FMU library {path}: {source}")]
    ReadLibrary {
        /// The library's path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The library given is not an ELF shared object exporting the FMI functions.
    #[error("{source_name} is not the FMU library (no ELF header, or no {entry_points} in it)")]
    NotALibrary {
        /// Where the library came from: the path given, or what [`pack_library`] was told.
        source_name: String,
        /// The entry points looked for (`fmi2Instantiate/fmi2DoStep`, or FMI 3.0's).
        entry_points: String,
    },
    /// The parameters to bake in are invalid.
    #[error("invalid parameters: {0}")]
    Parameters(#[from] ModelError),
    /// The zip writer failed.
    #[error("cannot build the archive: {0}")]
    Zip(#[from] ZipError),
}

/// The FMI version of an FMU archive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FmiVersion {
    /// FMI 2.0 (Co-Simulation and Model Exchange).
    #[default]
    V2,
    /// FMI 3.0 (Co-Simulation and Model Exchange).
    V3,
}

impl FmiVersion {
    /// The version as modelDescription.xml's `fmiVersion` spells it.
    pub fn as_str(self) -> &'static str {
        match self {
            FmiVersion::V2 => "2.0",
            FmiVersion::V3 => "3.0",
        }
    }

    /// The version of a `--fmi-version` argument (2 or 3), if it names one.
    pub fn from_major(major: &str) -> Option<FmiVersion> {
        match major {
            "2" => Some(FmiVersion::V2),
            "3" => Some(FmiVersion::V3),
            _ => None,
        }
    }

    /// The symbols the library must export for this version.
    fn entry_points(self) -> [&'static [u8]; 2] {
        match self {
            FmiVersion::V2 => [b"fmi2Instantiate", b"fmi2DoStep"],
            FmiVersion::V3 => [b"fmi3InstantiateCoSimulation", b"fmi3DoStep"],
        }
    }

    /// Path of the shared library inside the archive (the platform folder of x86_64 Linux).
    pub fn binary_path(self) -> String {
        match self {
            FmiVersion::V2 => format!("binaries/linux64/{MODEL_IDENTIFIER}.so"),
            FmiVersion::V3 => format!("binaries/x86_64-linux/{MODEL_IDENTIFIER}.so"),
        }
    }
}

/// The FMU around the already-built shared library at `library`, as the bytes
/// of a .fmu archive, with `defaults` (a [`Defaults`], or `&Parameters` with the default
/// encoders) as the start values in modelDescription.xml and as
/// `resources/parameters.toml` (which the instance reads at fmi2Instantiate).
///
/// # Errors
/// [`PackError::ReadLibrary`] / [`PackError::NotALibrary`] for a missing or
/// non-ELF library, [`PackError::Parameters`] for invalid parameters,
/// [`PackError::Zip`] if the zip writer fails.
pub fn pack(library: &Path, defaults: impl Into<Defaults>) -> Result<Vec<u8>, PackError> {
    let so = std::fs::read(library).map_err(|source| PackError::ReadLibrary { path: library.into(), source })?;
    pack_library(&so, &library.display().to_string(), &defaults.into())
}

/// [`pack`] for a library already in memory (`so`, the bytes of `libfuruta_fmu.so`);
/// `source_name` says where it came from in the [`PackError::NotALibrary`] message.
///
/// # Errors
/// [`PackError::NotALibrary`] for bytes that are not the FMU library,
/// [`PackError::Parameters`] for invalid parameters, [`PackError::Zip`] if the zip writer fails.
pub fn pack_library(so: &[u8], source_name: &str, defaults: &Defaults) -> Result<Vec<u8>, PackError> {
    pack_library_version(so, source_name, defaults, FmiVersion::V2)
}

/// [`pack_library`] as an FMU of FMI version `version`: its modelDescription.xml and its
/// binaries folder (the library is the same).
///
/// # Errors
/// As [`pack_library`]; [`PackError::NotALibrary`] also for a library without the entry points
/// of `version`.
pub fn pack_library_version(
    so: &[u8],
    source_name: &str,
    defaults: &Defaults,
    version: FmiVersion,
) -> Result<Vec<u8>, PackError> {
    defaults.parameters.validate()?;
    // An ELF file that does not export the FMI entry points is some other library.
    let exports = |name: &[u8]| so.windows(name.len()).any(|w| w == name);
    let entry = version.entry_points();
    if !so.starts_with(b"\x7fELF") || !entry.iter().all(|e| exports(e)) {
        let names: Vec<String> = entry.iter().map(|e| String::from_utf8_lossy(e).into_owned()).collect();
        return Err(PackError::NotALibrary { source_name: source_name.to_string(), entry_points: names.join("/") });
    }
    if let Some(j) = defaults.cpr.iter().position(|&c| c < 1) {
        return Err(PackError::Parameters(ModelError::InvalidSetting {
            name: furuta_model::ENCODER_KEYS[j],
            value: f64::from(defaults.cpr[j]),
            reason: "must be at least 1 line per revolution",
        }));
    }
    let description = match version {
        FmiVersion::V2 => model_description(*defaults),
        FmiVersion::V3 => model_description_fmi3(*defaults),
    };
    let mut zip = ZipWriter::new(Cursor::new(Vec::new()));
    let text = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated).unix_permissions(0o644);
    let binary = text.unix_permissions(0o755);
    let entries: [(String, Vec<u8>, SimpleFileOptions); 4] = [
        ("modelDescription.xml".into(), description.into_bytes(), text),
        (version.binary_path(), so.to_vec(), binary),
        (format!("resources/{PARAMETER_FILE}"), defaults.to_file().to_toml_string().into_bytes(), text),
        ("documentation/index.html".into(), documentation(defaults, version).into_bytes(), text),
    ];
    for (name, bytes, options) in entries {
        zip.start_file(name, options)?;
        zip.write_all(&bytes).map_err(ZipError::Io)?;
    }
    Ok(zip.finish()?.into_inner())
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// documentation/index.html: the variables, generated from the same table.
fn documentation(params: &Defaults, version: FmiVersion) -> String {
    let mut rows = String::new();
    for v in variables_for(params.drive) {
        let start = match v.start(params) {
            Some(StartValue::Real(s)) => xml_double(s),
            Some(StartValue::Integer(s)) => s.to_string(),
            None => String::new(),
        };
        let kind = match (v.causality, v.variability) {
            (Causality::Parameter, Variability::Tunable) => "tunable parameter",
            (Causality::Parameter, _) => "parameter",
            (Causality::Input, _) => "input",
            (Causality::Output, _) => "output",
            (Causality::Independent, _) => "independent",
            (Causality::Local, _) => "state derivative (Model Exchange)",
        };
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{kind}</td><td>{}</td><td>{}</td><td>{start}</td><td>{}</td></tr>\n",
            v.name,
            v.value_reference,
            match version {
                FmiVersion::V2 => v.ty.as_str(),
                FmiVersion::V3 => fmi3_type_name(v.ty),
            },
            escape(v.unit.unwrap_or("")),
            escape(v.description)
        ));
    }
    let structure = Structure::from(&params.drive);
    let input = match structure.drive {
        DriveKind::Torque => "motor torque <code>tau</code> [N.m]",
        DriveKind::Current => {
            "current command <code>current_command</code> [A] of a servo drive (outputs: the motor current \
             <code>current</code> and the torque <code>tau</code> = km&middot;i on the arm)"
        }
        DriveKind::Voltage => {
            "voltage <code>voltage</code> [V] applied to a DC motor (outputs: the motor current \
             <code>current</code> and the torque <code>tau</code> = km&middot;i on the arm)"
        }
    };
    let states = if structure.current_state {
        "the five continuous states of Model Exchange: theta0, omega0, theta1, omega1 and the motor current \
         <code>current</code>"
    } else {
        "the continuous states of Model Exchange"
    };
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Furuta pendulum FMU</title></head><body>\n\
         <h1>Furuta pendulum (FMI {} Co-Simulation and Model Exchange)</h1>\n\
         <p>Rotary inverted pendulum after Antonio-Cruz et al. (2015), eqs. (10)&ndash;(11), with viscous and \
         Coulomb friction on both joints. Input: {input}, held constant over each \
         communication step in Co-Simulation. The initial state is set through the start values of the state \
         outputs, which are {states}. Directional derivatives are exact.</p>\n\
         <p>The encoder counts <code>counts0</code>, <code>counts1</code> are those of the angles at each \
         communication point in Co-Simulation; in Model Exchange they are sampled at initialization and at the \
         time events t = k&middot;<code>encoder_period</code> (default 1 ms, announced as the next event time) \
         and keep their sample in between. Use the angles for the trajectory, the counts for what a controller \
         sampling the encoders sees.</p>\n\
         <table border=\"1\"><tr><th>name</th><th>vr</th><th>kind</th><th>type</th><th>unit</th><th>start</th>\
         <th>description</th></tr>\n{rows}</table>\n</body></html>\n",
        version.as_str()
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    fn fake_library(dir: &Path) -> PathBuf {
        let lib = dir.join("libfuruta_fmu.so");
        std::fs::write(&lib, b"\x7fELF fake shared object with fmi2Instantiate and fmi2DoStep").unwrap();
        lib
    }

    #[test]
    fn the_documentation_names_the_input_and_the_states_of_the_fmu() {
        let torque = documentation(&Defaults::table1(), FmiVersion::V2);
        assert!(torque.contains("Input: motor torque <code>tau</code>"), "{torque}");
        assert!(torque.contains("k&middot;<code>encoder_period</code>"), "{torque}");
        let file = furuta_model::ParameterFile::with_current_from_toml_str(
            "drive = \"voltage\"\nkm = 0.042\nRm = 8.4\nLm = 1.16e-3\nv_max = 10\n",
        )
        .unwrap();
        let qube = documentation(&Defaults::from_file(&file), FmiVersion::V3);
        assert!(qube.contains("Input: voltage <code>voltage</code> [V]"), "{qube}");
        assert!(!qube.contains("motor torque <code>tau</code>"), "{qube}");
        assert!(qube.contains("five continuous states") && qube.contains("motor current <code>current</code>"));
    }

    #[test]
    fn regression_another_shared_library_was_packed_as_the_fmu() {
        let dir = tempfile::tempdir().unwrap();
        let other = dir.path().join("libz.so");
        std::fs::write(&other, b"\x7fELF some other library").unwrap();
        let e = pack(&other, furuta_model::table1()).unwrap_err();
        assert!(matches!(e, PackError::NotALibrary { .. }), "{e}");
        assert!(
            e.to_string().contains("is not the FMU library (no ELF header, or no fmi2Instantiate/fmi2DoStep in it)")
        );
    }

    #[test]
    fn archive_has_the_standard_layout() {
        let dir = tempfile::tempdir().unwrap();
        let lib = fake_library(dir.path());
        let mut p = furuta_model::table1();
        p.fc0 = 2.5e-3;
        let mut zip = zip::ZipArchive::new(Cursor::new(pack(&lib, p).unwrap())).unwrap();
        let mut names: Vec<_> = zip.file_names().map(str::to_string).collect();
        names.sort();
        assert_eq!(
            names,
            [
                "binaries/linux64/Furuta.so",
                "documentation/index.html",
                "modelDescription.xml",
                "resources/parameters.toml"
            ]
        );
        let mut toml = String::new();
        zip.by_name("resources/parameters.toml").unwrap().read_to_string(&mut toml).unwrap();
        assert_eq!(furuta_model::Parameters::from_toml_str(&toml).unwrap(), p);
        assert_eq!(furuta_model::ParameterFile::from_toml_str(&toml).unwrap().cpr, [Some(500), Some(1024)]);
        let mut xml = String::new();
        zip.by_name("modelDescription.xml").unwrap().read_to_string(&mut xml).unwrap();
        assert_eq!(xml, model_description(p));
        let mode = |zip: &mut zip::ZipArchive<_>, name| zip.by_name(name).unwrap().unix_mode().map(|m| m & 0o777);
        assert_eq!(mode(&mut zip, "binaries/linux64/Furuta.so"), Some(0o755));
        assert_eq!(mode(&mut zip, "documentation/index.html"), Some(0o644));
    }

    #[test]
    fn an_fmi3_archive_has_the_fmi3_layout_and_description() {
        let so = b"\x7fELF fake with fmi2Instantiate fmi2DoStep fmi3InstantiateCoSimulation fmi3DoStep";
        let defaults = Defaults::table1();
        let bytes = pack_library_version(so, "fake", &defaults, FmiVersion::V3).unwrap();
        let mut zip = zip::ZipArchive::new(Cursor::new(bytes)).unwrap();
        let mut names: Vec<_> = zip.file_names().map(str::to_string).collect();
        names.sort();
        assert_eq!(
            names,
            [
                "binaries/x86_64-linux/Furuta.so",
                "documentation/index.html",
                "modelDescription.xml",
                "resources/parameters.toml"
            ]
        );
        let mut xml = String::new();
        zip.by_name("modelDescription.xml").unwrap().read_to_string(&mut xml).unwrap();
        assert_eq!(xml, model_description_fmi3(defaults));
        // A library of FMI 2.0 only is not packed as an FMI 3.0 FMU.
        let old = pack_library_version(b"\x7fELF fmi2Instantiate fmi2DoStep", "old.so", &defaults, FmiVersion::V3);
        let e = old.unwrap_err();
        assert!(
            e.to_string().contains("old.so") && e.to_string().contains("fmi3InstantiateCoSimulation/fmi3DoStep"),
            "{e}"
        );
    }

    #[test]
    fn versions_read_from_their_major_number() {
        assert_eq!(FmiVersion::from_major("2"), Some(FmiVersion::V2));
        assert_eq!(FmiVersion::from_major("3"), Some(FmiVersion::V3));
        assert_eq!(FmiVersion::from_major("3.0"), None);
        assert_eq!(FmiVersion::default(), FmiVersion::V2);
    }

    #[test]
    fn bad_inputs_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("nope.so");
        assert!(matches!(pack(&missing, furuta_model::table1()), Err(PackError::ReadLibrary { .. })));
        let text = dir.path().join("text.so");
        std::fs::write(&text, "not a library").unwrap();
        assert!(matches!(pack(&text, furuta_model::table1()), Err(PackError::NotALibrary { .. })));
        let mut p = furuta_model::table1();
        p.l1 = -1.0;
        assert!(matches!(pack(&fake_library(dir.path()), p), Err(PackError::Parameters(_))));
    }

    #[test]
    fn same_inputs_give_the_same_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let lib = fake_library(dir.path());
        assert_eq!(pack(&lib, furuta_model::table1()).unwrap(), pack(&lib, furuta_model::table1()).unwrap());
    }
}
