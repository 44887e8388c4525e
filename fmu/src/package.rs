//! The .fmu packer: a zip archive laid out as FMI 2.0 §2.4 prescribes.
//!
//! ```text
//! modelDescription.xml
//! binaries/linux64/Furuta.so
//! resources/parameters.toml
//! documentation/index.html
//! ```
//! The archive is written to a temporary file in the target's directory and
//! renamed over the target only when complete, so a failed run never leaves a
//! half-written .fmu behind. Entries carry the zip epoch as their date, so the
//! same inputs give the same bytes.

use crate::error::FmuError;
use crate::resources::PARAMETER_FILE;
use crate::variables::{Causality, Variability, variables};
use crate::{MODEL_IDENTIFIER, description::xml_double, model_description};
use furuta_model::Parameters;
use std::io::Write;
use std::path::Path;
use zip::CompressionMethod;
use zip::write::{SimpleFileOptions, ZipWriter};

/// Path of the shared library inside the archive.
pub fn binary_path() -> String {
    format!("binaries/linux64/{MODEL_IDENTIFIER}.so")
}

/// Packs the already-built shared library at `library` into the FMU `out`,
/// with `params` as the start values in modelDescription.xml and as
/// `resources/parameters.toml` (which the instance reads at fmi2Instantiate).
///
/// # Errors
/// [`FmuError::ReadLibrary`] / [`FmuError::NotALibrary`] for a missing or
/// non-ELF library, [`FmuError::Parameters`] for invalid parameters,
/// [`FmuError::Write`] / [`FmuError::Zip`] if the archive cannot be written
/// (the target is then left untouched).
pub fn write_fmu(library: &Path, params: &Parameters, out: &Path) -> Result<(), FmuError> {
    params.validate()?;
    let so = std::fs::read(library).map_err(|source| FmuError::ReadLibrary { path: library.into(), source })?;
    // An ELF file that does not export the FMI entry points is some other library.
    let exports = |name: &[u8]| so.windows(name.len()).any(|w| w == name);
    if !so.starts_with(b"\x7fELF") || !exports(b"fmi2Instantiate") || !exports(b"fmi2DoStep") {
        return Err(FmuError::NotALibrary { path: library.into() });
    }
    let write_err = |source| FmuError::Write { path: out.into(), source };
    let zip_err = |source| FmuError::Zip { path: out.into(), source };
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    // An ordinary file's mode (0644 before the umask), not the temporary file's private 0600.
    let mode = std::os::unix::fs::PermissionsExt::from_mode(0o644);
    let tmp = tempfile::Builder::new()
        .prefix(".furuta-fmu-")
        .suffix(".tmp")
        .permissions(mode)
        .tempfile_in(dir)
        .map_err(write_err)?;
    let mut zip = ZipWriter::new(tmp.reopen().map_err(write_err)?);
    let text = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated).unix_permissions(0o644);
    let binary = text.unix_permissions(0o755);
    let entries: [(String, Vec<u8>, SimpleFileOptions); 4] = [
        ("modelDescription.xml".into(), model_description(params).into_bytes(), text),
        (binary_path(), so, binary),
        (format!("resources/{PARAMETER_FILE}"), params.to_toml_string().into_bytes(), text),
        ("documentation/index.html".into(), documentation(params).into_bytes(), text),
    ];
    for (name, bytes, options) in entries {
        zip.start_file(name, options).map_err(zip_err)?;
        zip.write_all(&bytes).map_err(write_err)?;
    }
    let file = zip.finish().map_err(zip_err)?;
    file.sync_all().map_err(write_err)?;
    tmp.persist(out).map_err(|e| write_err(e.error))?;
    Ok(())
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// documentation/index.html: the variables, generated from the same table.
fn documentation(params: &Parameters) -> String {
    let mut rows = String::new();
    for v in variables() {
        let start = match v.start(params) {
            Some(crate::variables::StartValue::Real(s)) => xml_double(s),
            Some(crate::variables::StartValue::Integer(s)) => s.to_string(),
            None => String::new(),
        };
        let kind = match (v.causality, v.variability) {
            (Causality::Parameter, Variability::Tunable) => "tunable parameter",
            (Causality::Parameter, _) => "parameter",
            (Causality::Input, _) => "input",
            (Causality::Output, _) => "output",
            (Causality::Independent, _) => "independent",
        };
        let ty = format!("{:?}", v.ty);
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{kind}</td><td>{ty}</td><td>{}</td><td>{start}</td><td>{}</td></tr>\n",
            v.name,
            v.value_reference,
            escape(v.unit.unwrap_or("")),
            escape(v.description)
        ));
    }
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Furuta pendulum FMU</title></head><body>\n\
         <h1>Furuta pendulum (FMI 2.0 Co-Simulation)</h1>\n\
         <p>Rotary inverted pendulum after Antonio-Cruz et al. (2015), eqs. (10)&ndash;(11), with viscous and \
         Coulomb friction on both joints. Input: motor torque <code>tau</code>, held constant over each \
         communication step. The initial state is set through the start values of the state outputs.</p>\n\
         <table border=\"1\"><tr><th>name</th><th>vr</th><th>kind</th><th>type</th><th>unit</th><th>start</th>\
         <th>description</th></tr>\n{rows}</table>\n</body></html>\n"
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    fn fake_library(dir: &Path) -> std::path::PathBuf {
        let lib = dir.join("libfuruta_fmu.so");
        std::fs::write(&lib, b"\x7fELF fake shared object with fmi2Instantiate and fmi2DoStep").unwrap();
        lib
    }

    #[test]
    fn regression_another_shared_library_was_packed_as_the_fmu() {
        let dir = tempfile::tempdir().unwrap();
        let other = dir.path().join("libz.so");
        std::fs::write(&other, b"\x7fELF some other library").unwrap();
        let out = dir.path().join("Furuta.fmu");
        let e = write_fmu(&other, &furuta_model::table1(), &out).unwrap_err();
        assert!(matches!(e, FmuError::NotALibrary { .. }), "{e}");
        assert!(!out.exists());
    }

    #[test]
    fn the_fmu_is_readable_by_others_not_private_like_a_temporary_file() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let lib = fake_library(dir.path());
        let out = dir.path().join("Furuta.fmu");
        write_fmu(&lib, &furuta_model::table1(), &out).unwrap();
        let mode = std::fs::metadata(&out).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode & 0o044, 0o044, "mode {mode:o}");
    }

    #[test]
    fn archive_has_the_standard_layout() {
        let dir = tempfile::tempdir().unwrap();
        let lib = fake_library(dir.path());
        let out = dir.path().join("Furuta.fmu");
        let mut p = furuta_model::table1();
        p.fc0 = 2.5e-3;
        write_fmu(&lib, &p, &out).unwrap();
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&out).unwrap()).unwrap();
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
        assert_eq!(Parameters::from_toml_str(&toml).unwrap(), p);
        let mut xml = String::new();
        zip.by_name("modelDescription.xml").unwrap().read_to_string(&mut xml).unwrap();
        assert_eq!(xml, model_description(&p));
        let so = zip.by_name("binaries/linux64/Furuta.so").unwrap();
        assert_eq!(so.unix_mode().map(|m| m & 0o777), Some(0o755));
        let leftovers = std::fs::read_dir(dir.path())
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".tmp"));
        assert_eq!(leftovers.count(), 0);
    }

    #[test]
    fn bad_inputs_leave_no_output() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("Furuta.fmu");
        let missing = dir.path().join("nope.so");
        assert!(matches!(write_fmu(&missing, &furuta_model::table1(), &out), Err(FmuError::ReadLibrary { .. })));
        let text = dir.path().join("text.so");
        std::fs::write(&text, "not a library").unwrap();
        assert!(matches!(write_fmu(&text, &furuta_model::table1(), &out), Err(FmuError::NotALibrary { .. })));
        let mut p = furuta_model::table1();
        p.l1 = -1.0;
        assert!(matches!(write_fmu(&fake_library(dir.path()), &p, &out), Err(FmuError::Parameters(_))));
        assert!(!out.exists());
        let nowhere = dir.path().join("no/such/dir/Furuta.fmu");
        assert!(matches!(
            write_fmu(&fake_library(dir.path()), &furuta_model::table1(), &nowhere),
            Err(FmuError::Write { .. })
        ));
    }

    #[test]
    fn same_inputs_give_the_same_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let lib = fake_library(dir.path());
        let (a, b) = (dir.path().join("a.fmu"), dir.path().join("b.fmu"));
        write_fmu(&lib, &furuta_model::table1(), &a).unwrap();
        write_fmu(&lib, &furuta_model::table1(), &b).unwrap();
        assert_eq!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    }
}
