//! The files a command has read as inputs (logs, parameter files, input tables), held by the
//! caller as a value ([`Inputs`]) and passed to the writer ([`Inputs::write_file`]), which
//! never replaces one of them: an output path given by mistake as an input
//! (`identify log.csv --json log.csv`, through a link or another relative spelling) is refused
//! and loses nothing.
//!
//! The library's readers do not record what they read: the caller knows every path it hands
//! them and notes it ([`Inputs::note`]). Writing through [`crate::io::write_file`] directly
//! checks nothing.

use std::path::{Path, PathBuf};

use crate::IdentError;

/// One input: the path as given, its absolute form and the file's identity.
struct Input {
    given: PathBuf,
    absolute: PathBuf,
    id: FileId,
}

/// What makes two paths the same file: device and inode on Unix (links and relative
/// spellings included), the canonical path elsewhere.
#[derive(PartialEq, Eq)]
enum FileId {
    #[cfg(unix)]
    Inode(u64, u64),
    #[cfg_attr(unix, allow(dead_code))]
    Canonical(PathBuf),
}

fn file_id(path: &Path) -> Option<FileId> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let m = std::fs::metadata(path).ok()?;
        Some(FileId::Inode(m.dev(), m.ino()))
    }
    #[cfg(not(unix))]
    {
        std::fs::canonicalize(path).ok().map(FileId::Canonical)
    }
}

/// The files one command has read, each once, in the order first noted.
#[derive(Default)]
pub struct Inputs {
    files: Vec<Input>,
}

impl Inputs {
    /// No inputs (a command that reads no file): every output is written.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records `path` as an input (a file that exists; others are ignored).
    pub fn note(&mut self, path: &Path) {
        if let Some(id) = file_id(path) {
            if !self.files.iter().any(|i| i.id == id) {
                let absolute = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
                self.files.push(Input { given: path.to_path_buf(), absolute, id });
            }
        }
    }

    /// The input that `path` is the same file as, as it was given, if any. An input deleted since
    /// it was read is none: its inode may now belong to another file.
    pub fn same_as(&self, path: &Path) -> Option<PathBuf> {
        let id = file_id(path)?;
        self.files
            .iter()
            .find(|i| i.id == id && file_id(&i.absolute).is_some_and(|now| now == i.id))
            .map(|i| i.given.clone())
    }

    /// Checks that `path` is none of the inputs, before it is written.
    ///
    /// # Errors
    /// [`IdentError::Io`] naming `path` and the input it is.
    pub fn refuse(&self, path: &Path) -> Result<(), IdentError> {
        match self.same_as(path) {
            Some(input) => Err(IdentError::Io {
                file: path.display().to_string(),
                error: std::io::Error::new(
                    std::io::ErrorKind::AlreadyExists,
                    format!(
                        "is an input of this command ({}): refusing to overwrite it; give another output path",
                        input.display()
                    ),
                ),
            }),
            None => Ok(()),
        }
    }

    /// [`crate::io::write_file`] unless `path` is one of the inputs ([`Inputs::refuse`]).
    ///
    /// # Errors
    /// Those of [`Inputs::refuse`] and [`crate::io::write_file`].
    pub fn write_file(&self, path: &Path, contents: impl AsRef<[u8]>) -> Result<(), IdentError> {
        self.refuse(path)?;
        crate::io::write_file(path, contents)
    }

    /// [`crate::io::write_file_with`] unless `path` is one of the inputs ([`Inputs::refuse`]).
    ///
    /// # Errors
    /// Those of [`Inputs::refuse`] and [`crate::io::write_file_with`].
    pub fn write_file_with(
        &self,
        path: &Path,
        fill: impl FnOnce(&mut std::fs::File, &Path) -> std::io::Result<()>,
    ) -> Result<(), IdentError> {
        self.refuse(path)?;
        crate::io::write_file_with(path, fill)
    }
}

/// Whether `a` and `b` name the same existing file (for checks before anything is read).
pub fn same_file(a: &Path, b: &Path) -> bool {
    matches!((file_id(a), file_id(b)), (Some(x), Some(y)) if x == y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_input_is_found_by_any_spelling_of_its_path() {
        let dir = tempfile::tempdir().unwrap();
        let log = dir.path().join("log.csv");
        std::fs::write(&log, "t,tau,theta0,theta1\n").unwrap();
        let other = dir.path().join("other.csv");
        std::fs::write(&other, "x").unwrap();
        let mut inputs = Inputs::new();
        inputs.note(&log);
        assert_eq!(inputs.same_as(&log), Some(log.clone()));
        assert_eq!(inputs.same_as(&dir.path().join(".").join("log.csv")), Some(log.clone()));
        #[cfg(unix)]
        {
            let link = dir.path().join("link.csv");
            std::os::unix::fs::symlink(&log, &link).unwrap();
            assert_eq!(inputs.same_as(&link), Some(log.clone()));
            assert!(same_file(&link, &log));
        }
        assert_eq!(inputs.same_as(&other), None);
        assert_eq!(inputs.same_as(&dir.path().join("new.csv")), None, "a file that does not exist is no input");
        // Deleted, its inode may be reused by a new file, which is no input.
        std::fs::remove_file(&log).unwrap();
        std::fs::write(dir.path().join("reuse.csv"), "y").unwrap();
        assert_eq!(inputs.same_as(&dir.path().join("reuse.csv")), None);
    }
}
