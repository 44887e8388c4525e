//! Writing output files whole or not at all, never over one of the command's inputs.
//!
//! Each command owns the [`Inputs`] it has read (it notes every log, parameter file and table
//! it reads) and passes them to the writers here, which refuse an output path that is one of
//! them (by any spelling, or through a link).

use anyhow::{Context, Result, bail};
use furuta_ident::inputs::Inputs;
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` whole or not at all, through the one atomic writer
/// [`furuta_ident::io::write_file`] (a `tempfile` temporary file in the same
/// folder, persisted over `path`), unless `path` is one of `inputs`.
pub fn write_atomic(path: &Path, bytes: &[u8], inputs: &Inputs) -> Result<()> {
    Ok(inputs.write_file(path, bytes)?)
}

/// Writes to `path` (unless it is one of `inputs`), or to standard output when `path` is
/// `None` or `-`.
pub fn write_or_stdout(path: Option<&Path>, bytes: &[u8], inputs: &Inputs) -> Result<()> {
    match path {
        Some(p) if p != Path::new("-") => write_atomic(p, bytes, inputs),
        _ => {
            let mut out = std::io::stdout().lock();
            out.write_all(bytes).context("cannot write to standard output")?;
            out.flush().context("cannot write to standard output")
        }
    }
}

/// Checks, before any work, that `path` can be written: its folder exists and
/// it is not itself a folder. `option` names the command-line option in the error.
pub fn check_writable(path: &Path, option: &str) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        bail!("{option} {}: the folder {} does not exist", path.display(), dir.display());
    }
    if path.is_dir() {
        bail!("{option} {}: is a folder, not a file name", path.display());
    }
    Ok(())
}

/// Checks, before anything is read, that no output (path, option) is one of `inputs`: the
/// same file under any spelling or link. The writers refuse it too (given the [`Inputs`] read);
/// this check costs the user no work first.
pub fn check_not_input(outputs: &[(&Path, &str)], inputs: &[&Path]) -> Result<()> {
    for (out, option) in outputs {
        if let Some(input) = inputs.iter().find(|i| furuta_ident::inputs::same_file(out, i)) {
            bail!(
                "{option} {}: is an input of this command ({}): refusing to overwrite it; give another output path",
                out.display(),
                input.display()
            );
        }
    }
    Ok(())
}
