//! The FMU's resources folder: where it is, and the baked parameter file in it.

use crate::variables::Defaults;
use furuta_model::ParameterFile;
use std::path::PathBuf;

/// Name of the baked parameter file inside `resources/`.
pub const PARAMETER_FILE: &str = "parameters.toml";

/// Where the instance's parameters come from.
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterSource {
    /// Read from this file.
    File(PathBuf),
    /// Table I defaults, and why no file was used.
    Defaults(String),
}

/// The local directory a `fmuResourceLocation` URI names, if it is a `file:` URI.
///
/// Accepts `file:///abs/path`, `file://localhost/abs/path` and `file:/abs/path`,
/// percent-encoded (as RFC 8089 and FMI 2.0 §2.1.5 allow), with or without a trailing slash.
pub fn local_path(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file:").or_else(|| uri.strip_prefix("FILE:"))?;
    let path = if let Some(authority_and_path) = rest.strip_prefix("//") {
        let (host, path) = authority_and_path.split_at(authority_and_path.find('/')?);
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return None;
        }
        path
    } else if rest.starts_with('/') {
        rest
    } else {
        return None;
    };
    Some(PathBuf::from(percent_decode(path)?))
}

/// Decodes `%XX` escapes; `None` for a malformed escape or a result that is not UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = s.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The parameters and encoder resolutions an instance starts from, given its `fmuResourceLocation`.
///
/// No location, a location that is not a local `file:` URI, or no parameter
/// file there: Table I and the default encoders (with the reason in
/// [`ParameterSource::Defaults`]). A file's `cpr0`/`cpr1` set the encoders.
///
/// # Errors
/// A message naming the file when a parameter file exists but cannot be read
/// or is not a valid parameter file.
pub fn load_parameters(resource_location: Option<&str>) -> Result<(Defaults, ParameterSource), String> {
    let table1 = Defaults::table1;
    let Some(uri) = resource_location.filter(|s| !s.is_empty()) else {
        return Ok((table1(), ParameterSource::Defaults("no fmuResourceLocation given".into())));
    };
    let Some(dir) = local_path(uri) else {
        return Ok((
            table1(),
            ParameterSource::Defaults(format!("fmuResourceLocation `{uri}` is not a local file URI")),
        ));
    };
    load_from(&dir)
}

/// The parameters and encoder resolutions an instance starts from, given FMI 3.0's
/// `resourcePath`: the native path of the resources folder (FMI 3.0 §2.3.1), not a URI.
///
/// No path, or no parameter file there: Table I and the default encoders (with the reason
/// in [`ParameterSource::Defaults`]).
///
/// # Errors
/// As [`load_parameters`].
pub fn load_parameters_from_dir(resource_path: Option<&str>) -> Result<(Defaults, ParameterSource), String> {
    match resource_path.filter(|s| !s.is_empty()) {
        Some(dir) => load_from(std::path::Path::new(dir)),
        None => Ok((Defaults::table1(), ParameterSource::Defaults("no resourcePath given".into()))),
    }
}

/// The parameter file in the resources folder `dir`, or Table I where it has none.
fn load_from(dir: &std::path::Path) -> Result<(Defaults, ParameterSource), String> {
    let table1 = Defaults::table1;
    let file = dir.join(PARAMETER_FILE);
    match std::fs::read_to_string(&file) {
        Ok(text) => match ParameterFile::with_current_from_toml_str(&text) {
            Ok(f) => Ok((Defaults::from_file(&f), ParameterSource::File(file))),
            Err(e) => Err(format!("{}: {e}", file.display())),
        },
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            Ok((table1(), ParameterSource::Defaults(format!("no {} in the resources", PARAMETER_FILE))))
        }
        Err(e) => Err(format!("cannot read {}: {e}", file.display())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_in_every_legal_spelling() {
        assert_eq!(local_path("file:///tmp/x/resources"), Some(PathBuf::from("/tmp/x/resources")));
        assert_eq!(local_path("file:/tmp/x/resources/"), Some(PathBuf::from("/tmp/x/resources/")));
        assert_eq!(local_path("file://localhost/tmp/a%20b"), Some(PathBuf::from("/tmp/a b")));
        assert_eq!(local_path("file:///tmp/%C3%A9t%C3%A9"), Some(PathBuf::from("/tmp/été")));
        assert_eq!(local_path("file://server/share"), None);
        assert_eq!(local_path("http://example.invalid/r"), None);
        assert_eq!(local_path("file:///bad%zz"), None);
        assert_eq!(local_path("file:relative"), None);
    }

    #[test]
    fn missing_location_or_file_gives_table1() {
        let (p, src) = load_parameters(None).unwrap();
        assert_eq!(p, Defaults::table1());
        assert!(matches!(src, ParameterSource::Defaults(_)));
        let dir = tempfile::tempdir().unwrap();
        let uri = format!("file://{}", dir.path().display());
        let (p, src) = load_parameters(Some(&uri)).unwrap();
        assert_eq!(p, Defaults::table1());
        assert!(matches!(src, ParameterSource::Defaults(ref m) if m.contains("parameters.toml")));
    }

    #[test]
    fn a_baked_file_is_read_and_a_bad_one_refused() {
        let dir = tempfile::tempdir().unwrap();
        let uri = format!("file://{}/", dir.path().display());
        std::fs::write(dir.path().join(PARAMETER_FILE), "b0 = 2e-4\nm1 = 0.05\ncpr1 = 2048\n").unwrap();
        let (d, src) = load_parameters(Some(&uri)).unwrap();
        let p = d.parameters;
        assert_eq!((p.b0, p.m1, p.l1), (2e-4, 0.05, furuta_model::table1().l1));
        assert_eq!(d.cpr, [500, 2048]);
        assert!(matches!(src, ParameterSource::File(_)));
        std::fs::write(dir.path().join(PARAMETER_FILE), "m1 = -1\n").unwrap();
        let e = load_parameters(Some(&uri)).unwrap_err();
        assert!(e.contains("m1") && e.contains("parameters.toml"), "{e}");
    }

    #[test]
    fn an_fmi3_resource_path_is_a_plain_folder() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(PARAMETER_FILE), "b1 = 3e-5\n").unwrap();
        let path = format!("{}/", dir.path().display());
        let (d, src) = load_parameters_from_dir(Some(&path)).unwrap();
        assert_eq!(d.parameters.b1, 3e-5);
        assert!(matches!(src, ParameterSource::File(_)));
        let (d, src) = load_parameters_from_dir(None).unwrap();
        assert_eq!(d, Defaults::table1());
        assert!(matches!(src, ParameterSource::Defaults(ref m) if m.contains("resourcePath")));
    }
}
