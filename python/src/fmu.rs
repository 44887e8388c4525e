//! `furuta.fmu`: packs the FMU library that this extension carries (taken in by the assembler
//! from cargo's own `deps/libfuruta_fmu.so` of this build, as the `furuta` program does; see
//! build.rs) into an FMI 2.0 or 3.0 FMU with a rig's values as its defaults.

use furuta_fmu::Defaults;
use furuta_fmu_pack::FmiVersion;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;

#[cfg(furuta_embedded_fmu)]
std::arch::global_asm!(
    ".pushsection .rodata.furuta_embedded_fmu,\"a\"",
    ".balign 16",
    ".globl furuta_embedded_fmu_start",
    ".hidden furuta_embedded_fmu_start",
    "furuta_embedded_fmu_start:",
    concat!(".incbin \"", env!("FURUTA_EMBEDDED_FMU"), "\""),
    ".globl furuta_embedded_fmu_end",
    ".hidden furuta_embedded_fmu_end",
    "furuta_embedded_fmu_end:",
    ".popsection",
);

#[cfg(furuta_embedded_fmu)]
unsafe extern "C" {
    /// First byte of the embedded library.
    static furuta_embedded_fmu_start: u8;
    /// One past its last byte.
    static furuta_embedded_fmu_end: u8;
}

/// The FMU library built into this extension, if the build found where cargo writes it.
#[cfg(furuta_embedded_fmu)]
fn embedded() -> Option<&'static [u8]> {
    // SAFETY: the two symbols bound the bytes the assembler put in the read-only section above,
    // which live as long as the extension is loaded and are never written.
    let bytes = unsafe {
        let start = &raw const furuta_embedded_fmu_start;
        let end = &raw const furuta_embedded_fmu_end;
        std::slice::from_raw_parts(start, end as usize - start as usize)
    };
    (!bytes.is_empty()).then_some(bytes)
}

/// The FMU library built into this extension: none in this build.
#[cfg(not(furuta_embedded_fmu))]
fn embedded() -> Option<&'static [u8]> {
    None
}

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
