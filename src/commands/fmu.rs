//! `furuta fmu`: pack the FMU library into an FMI 2.0 (or, `--fmi-version 3`, FMI 3.0)
//! Co-Simulation and Model Exchange FMU.
//!
//! The library is the one built into this program (by build.rs), so a copied or
//! installed `furuta` packs FMUs wherever it runs; `--library FILE` packs another build.

use crate::cli::FmuArgs;
use anyhow::{Context, Result, bail};
use furuta_fmu::Defaults;
use furuta_fmu_pack::FmiVersion;
use furuta_ident::inputs::Inputs;
use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// File name of the FMU library as cargo builds it.
const LIBRARY: &str = "libfuruta_fmu.so";

// The FMU library taken in by the assembler from the path build.rs gives (cargo's own
// `deps/libfuruta_fmu.so` of this build): `embedded()`.
furuta_fmu_pack::embedded_fmu_library!();

/// What `fmu` and `demo` pack: the library's bytes and where they came from.
pub struct Library {
    /// The bytes of `libfuruta_fmu.so`.
    pub bytes: Cow<'static, [u8]>,
    /// Where they came from, for messages.
    pub source: String,
}

/// Runs `furuta fmu`.
pub fn run(a: &FmuArgs) -> Result<ExitCode> {
    let Some(version) = FmiVersion::from_major(&a.fmi_version) else {
        bail!("--fmi-version {} is not an FMI version this program writes: give 2 or 3", a.fmi_version)
    };
    let mut inputs = Inputs::new();
    let defaults = load_defaults(a.params.as_deref(), &mut inputs)?;
    if a.variables {
        print!("{}", variables_markdown_version(&defaults, version));
        return Ok(ExitCode::SUCCESS);
    }
    let library = library(a.library.as_deref())?;
    write_fmu_version(&library, &defaults, &a.output, version, &inputs)?;
    eprintln!("wrote {} ({})", a.output.display(), library.source);
    Ok(ExitCode::SUCCESS)
}

/// The FMU's defaults from a parameter file (its parameters and its `cpr0`/`cpr1`), or
/// Table I and the default encoders when `path` is `None`; the file read is noted in `inputs`.
pub fn load_defaults(path: Option<&Path>, inputs: &mut Inputs) -> Result<Defaults> {
    let Some(path) = path else { return Ok(Defaults::table1()) };
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    inputs.note(path);
    let file = furuta_model::ParameterFile::with_current_from_toml_str(&text)
        .with_context(|| format!("{}", path.display()))?;
    // The file's drive is checked where it is read, at its keys; wc > 0 or Lm > 0 makes the
    // motor current the FMU's fifth state.
    Ok(Defaults::from_file(&file))
}

/// Packs `library` with `defaults` baked in and writes the FMI 2.0 FMU to `out` (whole or not at
/// all, and not if `out` is one of `inputs`).
pub fn write_fmu(library: &Library, defaults: &Defaults, out: &Path, inputs: &Inputs) -> Result<()> {
    write_fmu_version(library, defaults, out, FmiVersion::V2, inputs)
}

/// [`write_fmu`] for an FMU of FMI version `version`.
pub fn write_fmu_version(
    library: &Library,
    defaults: &Defaults,
    out: &Path,
    version: FmiVersion,
    inputs: &Inputs,
) -> Result<()> {
    let fmu = furuta_fmu_pack::pack_library_version(&library.bytes, &library.source, defaults, version)
        .with_context(|| format!("cannot write {}", out.display()))?;
    crate::output::write_atomic(out, &fmu, inputs)
}

/// The library to pack: the file `given` (`--library`), else the one built into this
/// program, else `libfuruta_fmu.so` where cargo or an install puts it beside the program.
pub fn library(given: Option<&Path>) -> Result<Library> {
    let read = |path: &Path| -> Result<Library> {
        let bytes = std::fs::read(path).with_context(|| format!("cannot read the FMU library {}", path.display()))?;
        Ok(Library { bytes: Cow::Owned(bytes), source: format!("library {}", path.display()) })
    };
    if let Some(path) = given {
        return read(path);
    }
    if let Some(bytes) = embedded() {
        return Ok(Library { bytes: Cow::Borrowed(bytes), source: "the FMU library built into this program".into() });
    }
    read(&find_library()?)
}

/// `libfuruta_fmu.so` beside this program: in `deps/` (cargo's layout), in its folder,
/// or in `../lib` of it (an install's layout).
fn find_library() -> Result<PathBuf> {
    let exe = std::env::current_exe().context("cannot locate this program")?;
    let dir = exe.parent().context("cannot locate this program's folder")?;
    let candidates = [dir.join("deps").join(LIBRARY), dir.join(LIBRARY), dir.join("../lib").join(LIBRARY)];
    if let Some(found) = candidates.iter().find(|c| c.is_file()) {
        return Ok(found.clone());
    }
    let looked: Vec<String> = candidates.iter().map(|c| c.display().to_string()).collect();
    bail!(
        "this program was built without the FMU library in it, and {LIBRARY} is not beside it (looked for {}): \
         pass the built library with --library FILE (`cargo build --release -p furuta-fmu` writes \
         target/release/{LIBRARY})",
        looked.join(", ")
    )
}

/// The variables of the FMU that `defaults` give (its drive's table, its start values) as a
/// Markdown table, from the variable table the FMU itself uses, with the type names of FMI
/// version `version` (Real/Integer, or Float64/Int32).
pub fn variables_markdown_version(defaults: &Defaults, version: FmiVersion) -> String {
    use furuta_fmu::StartValue;
    let mut s = String::from(
        "| name | value ref. | type | causality | variability | initial | start | unit | meaning |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for v in furuta_fmu::variables_for(defaults.drive) {
        let start = match v.start(defaults) {
            Some(StartValue::Real(x)) if x == std::f64::consts::PI => "π".into(),
            Some(StartValue::Real(x)) => format!("{x}"),
            Some(StartValue::Integer(n)) => format!("{n}"),
            None => String::new(),
        };
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} | {start} | {} | {} |\n",
            v.name,
            v.value_reference,
            match version {
                FmiVersion::V2 => v.ty.as_str(),
                FmiVersion::V3 => furuta_fmu_pack::fmi3_type_name(v.ty),
            },
            v.causality,
            v.variability,
            v.initial.map_or("", |i| i.as_str()),
            v.unit.unwrap_or(""),
            v.description
        ));
    }
    s
}
