//! `furuta.fmu`: packs the FMU library that this extension carries (taken in by the assembler
//! from cargo's own `deps/libfuruta_fmu.so` of this build, as the `furuta` program does; see
//! build.rs) into an FMI 2.0 or 3.0 FMU with a rig's values as its defaults.

use furuta_fmu::Defaults;
use furuta_fmu_pack::FmiVersion;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;

// The FMU library taken in by the assembler from the path build.rs gives (cargo's own
// `deps/libfuruta_fmu.so` of this build): `embedded()`.
furuta_fmu_pack::embedded_fmu_library!();

/// Writes the FMU to `path`: FMI 2.0 (`fmi_version=2`) or 3.0 (`3`), Co-Simulation and Model
/// Exchange, with `rig`'s values (a Rig, a Fit, or a parameter file's path) as its defaults,
/// Table I without one. Returns the path.
#[pyfunction]
#[pyo3(signature = (path, rig=None, fmi_version=2, library=None))]
pub fn fmu(
    path: PathBuf,
    rig: Option<&Bound<'_, PyAny>>,
    fmi_version: u32,
    library: Option<PathBuf>,
) -> PyResult<PathBuf> {
    let version = FmiVersion::from_major(&fmi_version.to_string()).ok_or_else(|| {
        PyValueError::new_err(format!(
            "fmi_version {fmi_version} is not an FMI version this package writes: give 2 or 3"
        ))
    })?;
    let defaults = match rig {
        None => Defaults::table1(),
        Some(r) => Defaults::from_file(&crate::tools::rig_of(r)?.file),
    };
    let (bytes, source) = match (&library, embedded()) {
        (Some(p), _) => {
            (std::fs::read(p).map_err(|e| crate::errors::io_error(p, e))?, format!("library {}", p.display()))
        }
        (None, Some(b)) => (b.to_vec(), "the FMU library built into the furuta package".to_string()),
        (None, None) => {
            return Err(PyRuntimeError::new_err(
                "this build of the furuta package carries no FMU library: pass library=PATH to libfuruta_fmu.so",
            ));
        }
    };
    let packed = furuta_fmu_pack::pack_library_version(&bytes, &source, &defaults, version)
        .map_err(|e| PyValueError::new_err(format!("cannot write {}: {e}", path.display())))?;
    crate::errors::write_file(&path, &packed)?;
    Ok(path)
}
