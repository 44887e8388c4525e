//! Writing files whole or not at all: the one atomic writer ([`write_file_with`]) and its
//! shorthand for contents in memory ([`write_file`]), a leaf beside the CSV text of
//! `csv_out`. The log type (`RigLog::write_csv`), the reports (`report`) and the program write
//! through them.

use std::io::Write;
use std::path::Path;

use crate::IdentError;

/// Writes `contents` (text or bytes) to `path` atomically: they go to a temporary file in
/// the same directory, which is flushed to disk and then renamed over `path`.
/// Readers see the old file or the new one, never a half-written one, and a
/// failure leaves no temporary file behind. No check against the caller's inputs (see
/// [`write_file_with`]).
///
/// # Errors
/// [`IdentError::Io`] naming `path` if the directory is not writable or the write fails.
pub fn write_file(path: &Path, contents: impl AsRef<[u8]>) -> Result<(), IdentError> {
    write_file_with(path, |file, _| file.write_all(contents.as_ref()))
}

/// The one atomic writer: `fill` writes the contents into a temporary file
/// (`tempfile::NamedTempFile`) in the folder of `path`, given both the open file
/// and its path (the name ends in the extension of `path`, for writers that pick
/// the format by name); the file is then flushed to disk and renamed over `path`.
/// On any failure the temporary file is removed and `path` is left as it was.
///
/// Nothing here knows which files the caller has read: `path` is replaced whatever it is. A
/// caller that must never replace one of its inputs checks first with `inputs::Inputs::refuse`,
/// or writes through `inputs::Inputs::write_file_with` (as the `furuta` program does).
///
/// # Errors
/// [`IdentError::Io`] naming `path` if the folder is not writable, `fill` fails, or the rename
/// fails.
pub fn write_file_with(
    path: &Path,
    fill: impl FnOnce(&mut std::fs::File, &Path) -> std::io::Result<()>,
) -> Result<(), IdentError> {
    let io = |error: std::io::Error| IdentError::Io { file: path.display().to_string(), error };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| io(std::io::Error::new(std::io::ErrorKind::InvalidInput, "the path names no file")))?;
    let mut prefix = std::ffi::OsString::from(".");
    prefix.push(name);
    prefix.push(".");
    let mut suffix = std::ffi::OsString::from(".tmp");
    if let Some(ext) = path.extension() {
        suffix.push(".");
        suffix.push(ext);
    }
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(&suffix);
    // A new file's usual permissions (0666 less the umask), not the temporary file's private 0600.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let mut tmp = builder.tempfile_in(dir).map_err(|e| io(without_temporary_path(e)))?;
    let tmp_path = tmp.path().to_path_buf();
    fill(tmp.as_file_mut(), &tmp_path).map_err(io)?;
    tmp.as_file_mut().flush().map_err(io)?;
    // `fill` may have written through the path (a new handle on the same file): sync that.
    std::fs::File::open(&tmp_path).and_then(|f| f.sync_all()).map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// tempfile's error for a temporary file it could not create, without the
/// ` at path "…/.name.XXXX.tmp"` it appends: the user named `path`, which the
/// error already carries, and has never heard of the temporary file.
fn without_temporary_path(e: std::io::Error) -> std::io::Error {
    let text = e.to_string();
    match text.split_once(" at path \"") {
        Some((cause, _)) => std::io::Error::new(e.kind(), cause.to_string()),
        None => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_file_replaces_atomically_and_reports_bad_paths() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.json");
        write_file(&path, "first").unwrap();
        write_file(&path, "second").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "second");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let bad = dir.path().join("no/such/dir/out.json");
        let e = write_file(&bad, "x").unwrap_err();
        assert!(matches!(e, IdentError::Io { ref file, .. } if file.contains("out.json")), "{e}");
        assert!(!e.to_string().contains(" at path "), "the error names the temporary file: {e}");
        assert!(!bad.exists());
    }

    #[cfg(unix)]
    #[test]
    fn written_files_have_the_permissions_of_a_new_file() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("plain");
        std::fs::write(&plain, "x").unwrap();
        let atomic = dir.path().join("atomic.png");
        write_file_with(&atomic, |_, tmp| {
            assert!(tmp.to_string_lossy().ends_with(".png"), "{}", tmp.display());
            std::fs::write(tmp, "by name")
        })
        .unwrap();
        assert_eq!(std::fs::read_to_string(&atomic).unwrap(), "by name");
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&atomic), mode(&plain));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }
}
