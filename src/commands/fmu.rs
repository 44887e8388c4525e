//! `furuta fmu`: pack the built library into an FMI 2.0 Co-Simulation and Model Exchange FMU.

use crate::cli::FmuArgs;
use anyhow::{Context, Result, bail};
use furuta_model::Parameters;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// File name of the FMU library as cargo builds it.
const LIBRARY: &str = "libfuruta_fmu.so";

/// Runs `furuta fmu`.
pub fn run(a: &FmuArgs) -> Result<ExitCode> {
    if a.variables {
        print!("{}", variables_markdown());
        return Ok(ExitCode::SUCCESS);
    }
    let params = super::load_params(a.params.as_deref())?;
    let library = match &a.library {
        Some(l) => l.clone(),
        None => find_library()?,
    };
    write_fmu(&library, &params, &a.output)?;
    eprintln!("wrote {} (library {})", a.output.display(), library.display());
    Ok(ExitCode::SUCCESS)
}

/// Packs `library` with `params` baked in and writes the FMU to `out` (whole or not at all).
pub fn write_fmu(library: &Path, params: &Parameters, out: &Path) -> Result<()> {
    let fmu = furuta_fmu_pack::pack(library, params).with_context(|| format!("cannot write {}", out.display()))?;
    crate::output::write_atomic(out, &fmu)
}

/// The library cargo built with this program: `deps/libfuruta_fmu.so` beside it
/// (it is a dependency of the `furuta` package), or beside it directly.
pub fn find_library() -> Result<PathBuf> {
    let exe = std::env::current_exe().context("cannot locate this program")?;
    let dir = exe.parent().context("cannot locate this program's folder")?;
    let candidates = [dir.join("deps").join(LIBRARY), dir.join(LIBRARY)];
    for c in &candidates {
        if c.is_file() {
            return Ok(c.clone());
        }
    }
    bail!(
        "the FMU library {LIBRARY} is not in {} (looked for {} and {}): build it with \
         `cargo build --release`, or pass --library FILE",
        dir.display(),
        candidates[0].display(),
        candidates[1].display()
    )
}

/// The FMU's variables as a Markdown table, from the variable table the FMU itself uses
/// (start values those of an FMU packed with the Table I defaults).
pub fn variables_markdown() -> String {
    use furuta_fmu::StartValue;
    let defaults = furuta_model::table1();
    let mut s = String::from(
        "| name | value ref. | type | causality | variability | initial | start | unit | meaning |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for v in furuta_fmu::variables() {
        let start = match v.start(&defaults) {
            Some(StartValue::Real(x)) if x == std::f64::consts::PI => "π".into(),
            Some(StartValue::Real(x)) => format!("{x}"),
            Some(StartValue::Integer(n)) => format!("{n}"),
            None => String::new(),
        };
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} | {start} | {} | {} |\n",
            v.name,
            v.value_reference,
            v.ty,
            v.causality,
            v.variability,
            v.initial.map_or("", |i| i.as_str()),
            v.unit.unwrap_or(""),
            v.description
        ));
    }
    s
}
