//! Reports of a fit: a table for the terminal, JSON, a parameter file, and
//! atomic file writing.

use std::io::Write;
use std::path::Path;

use crate::IdentError;

/// Writes `contents` to `path` atomically: the text goes to a temporary file in
/// the same directory, is flushed to disk, and is then renamed over `path`.
/// Readers see the old file or the new one, never a half-written one, and a
/// failure leaves no temporary file behind.
///
/// # Errors
/// [`IdentError::Io`] naming `path` if the directory is not writable or the write fails.
pub fn write_file(path: &Path, contents: &str) -> Result<(), IdentError> {
    let io = |source: std::io::Error| IdentError::Io { file: path.display().to_string(), source };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path.file_name().ok_or_else(|| {
        io(std::io::Error::new(std::io::ErrorKind::InvalidInput, "the path names no file"))
    })?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = dir.join(tmp_name);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(io(e));
    }
    Ok(())
}
