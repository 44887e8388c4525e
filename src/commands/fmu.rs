//! `furuta fmu`: pack the built library into an FMI 2.0 Co-Simulation FMU.

use crate::cli::FmuArgs;
use anyhow::{Context, Result, bail};
use std::path::PathBuf;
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
    furuta_fmu::write_fmu(&library, &params, &a.output)
        .with_context(|| format!("cannot write {}", a.output.display()))?;
    eprintln!("wrote {} (library {})", a.output.display(), library.display());
    Ok(ExitCode::SUCCESS)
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

/// The FMU's variables as a Markdown table, from the variable table the FMU itself uses.
pub fn variables_markdown() -> String {
    use furuta_fmu::{Causality, Initial, Slot, VarType, Variability};
    let mut s = String::from(
        "| name | value ref. | type | causality | variability | initial | start | unit | meaning |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for v in furuta_fmu::variables() {
        let start = match v.slot {
            Slot::Parameter(i) => format!("{}", furuta_model::PARAMETERS[i].default),
            Slot::State(i) => {
                let x = furuta_fmu::DEFAULT_STATE[i];
                if x == std::f64::consts::PI { "π".into() } else { format!("{x}") }
            }
            Slot::Tau => "0".into(),
            Slot::Cpr(i) => format!("{}", furuta_fmu::DEFAULT_CPR[i]),
            _ => "".into(),
        };
        let ty = match v.ty {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        };
        let causality = match v.causality {
            Causality::Independent => "independent",
            Causality::Input => "input",
            Causality::Parameter => "parameter",
            Causality::Output => "output",
        };
        let variability = match v.variability {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        };
        let initial = match v.initial {
            Some(Initial::Exact) => "exact",
            Some(Initial::Calculated) => "calculated",
            None => "",
        };
        s.push_str(&format!(
            "| `{}` | {} | {ty} | {causality} | {variability} | {initial} | {start} | {} | {} |\n",
            v.name,
            v.value_reference,
            v.unit.unwrap_or(""),
            v.description
        ));
    }
    s
}
