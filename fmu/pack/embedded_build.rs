//! The build-script half of the embedded FMU library, included by the `furuta` program's
//! build.rs and the Python extension's (`#[path] mod embedded_build;`): it tells the crate
//! being built where cargo puts the FMU library (the `furuta-fmu` cdylib) in this very build,
//! so that the crate's `furuta_fmu_pack::embedded_fmu_library!()` takes it in.
//!
//! The crate depends on `furuta-fmu`, whose `[lib]` is a cdylib as well as an rlib, so cargo
//! links `libfuruta_fmu.so` into the build's `deps/` folder as part of building that
//! dependency, and the crate (linked only once its dependencies are complete) is compiled after
//! it. The library is the same unit, profile and features as the code the crate links.
//!
//! No cargo is run from here (an earlier nested `cargo build -p furuta-fmu` failed now and then
//! at its first rustc call in fresh-clone builds). Where the folder layout is not cargo's
//! `<profile>/build/<package>/out` beside `<profile>/deps`, or the target is not Linux, the
//! crate is built without the library, with a warning.

use std::path::{Path, PathBuf};

/// File name of the FMU library as cargo builds it on Linux.
pub const LIBRARY: &str = "libfuruta_fmu.so";

/// Emits the cfg `furuta_embedded_fmu` and the env `FURUTA_EMBEDDED_FMU` (the library's path)
/// for the crate being built, or a warning that `what` (e.g. "the program") will not carry the
/// library and `fallback` (what it does instead). `FURUTA_NO_EMBEDDED_FMU` turns it off.
pub fn emit(what: &str, fallback: &str) {
    println!("cargo::rustc-check-cfg=cfg(furuta_embedded_fmu)");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=FURUTA_NO_EMBEDDED_FMU");
    if std::env::var_os("FURUTA_NO_EMBEDDED_FMU").is_some() {
        println!("cargo::warning=FURUTA_NO_EMBEDDED_FMU is set: {what} will not carry the FMU library");
        return;
    }
    match library_path() {
        Ok(library) => {
            println!("cargo::rustc-cfg=furuta_embedded_fmu");
            println!("cargo::rustc-env=FURUTA_EMBEDDED_FMU={}", library.display());
        }
        Err(reason) => println!("cargo::warning=the FMU library is not built into {what} ({reason}); {fallback}"),
    }
}

/// Where cargo writes the dependency's cdylib in this build: `<profile>/deps/` of
/// `OUT_DIR = <profile>/build/<package>-<hash>/out`. The file itself does not exist yet when
/// the build script runs on a clean build; it does when the crate is compiled.
fn library_path() -> Result<PathBuf, String> {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if os != "linux" {
        return Err(format!("the target OS is {os:?}, and only Linux's {LIBRARY} is packed"));
    }
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").ok_or("cargo did not set OUT_DIR")?);
    let build = out_dir.parent().and_then(Path::parent).ok_or("OUT_DIR has no grandparent")?;
    if build.file_name().is_none_or(|n| n != "build") {
        return Err(format!("OUT_DIR {} is not in cargo's <profile>/build folder", out_dir.display()));
    }
    let deps = build.parent().ok_or("the build folder has no parent")?.join("deps");
    if !deps.is_dir() {
        return Err(format!("{} is not a folder", deps.display()));
    }
    let library = deps.join(LIBRARY);
    // The path goes inside an assembler string.
    let text = library.to_str().ok_or("the path of the deps folder is not UTF-8")?;
    if text.contains(['"', '\\', '\n']) {
        return Err(format!("the path {text} has a quote, backslash or newline"));
    }
    Ok(library)
}
