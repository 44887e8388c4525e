//! The files this process has read as inputs (logs, parameter files), so that the one
//! atomic writer ([`crate::report::write_file_with`]) never replaces one of them: an output
//! path given by mistake as an input (`identify log.csv --json log.csv`, through a link or
//! another relative spelling) is refused and loses nothing.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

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

static INPUTS: Mutex<Vec<Input>> = Mutex::new(Vec::new());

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

/// Records `path` as an input of this process (a file that exists; others are ignored).
pub fn note(path: &Path) {
    if let (Some(id), Ok(mut inputs)) = (file_id(path), INPUTS.lock()) {
        if !inputs.iter().any(|i| i.id == id) {
            let absolute = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
            inputs.push(Input { given: path.to_path_buf(), absolute, id });
        }
    }
}

/// The input that `path` is the same file as, as it was given, if any. An input deleted since
/// it was read is none: its inode may now belong to another file.
pub fn same_as(path: &Path) -> Option<PathBuf> {
    let id = file_id(path)?;
    let inputs = INPUTS.lock().ok()?;
    inputs.iter().find(|i| i.id == id && file_id(&i.absolute).is_some_and(|now| now == i.id)).map(|i| i.given.clone())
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
        note(&log);
        assert_eq!(same_as(&log), Some(log.clone()));
        assert_eq!(same_as(&dir.path().join(".").join("log.csv")), Some(log.clone()));
        #[cfg(unix)]
        {
            let link = dir.path().join("link.csv");
            std::os::unix::fs::symlink(&log, &link).unwrap();
            assert_eq!(same_as(&link), Some(log.clone()));
            assert!(same_file(&link, &log));
        }
        assert_eq!(same_as(&other), None);
        assert_eq!(same_as(&dir.path().join("new.csv")), None, "a file that does not exist is no input");
        // Deleted, its inode may be reused by a new file, which is no input.
        std::fs::remove_file(&log).unwrap();
        std::fs::write(dir.path().join("reuse.csv"), "y").unwrap();
        assert_eq!(same_as(&dir.path().join("reuse.csv")), None);
    }
}
