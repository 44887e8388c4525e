//! Tells the Python extension where cargo puts the FMU library (the `furuta-fmu` cdylib) in
//! this very build, so that the extension carries it inside itself and `furuta.fmu()` packs an
//! FMU wherever the wheel is installed (the same mechanism as the program's build.rs).
//!
//! The program depends on `furuta-fmu`, whose `[lib]` is a cdylib as well as an rlib, so cargo
//! links `libfuruta_fmu.so` into the build's `deps/` folder as part of building that
//! dependency, and the program (a binary: cargo starts linking it only once its dependencies
//! are complete) is compiled after it. The library is the same unit, profile and features as
//! the code the program links. src/commands/fmu.rs takes the file in with the assembler's
//! `.incbin`, read when the program's code is generated: `cargo check` and clippy, which
//! generate no code, never read it.
//!
//! No cargo is run from here (an earlier nested `cargo build -p furuta-fmu` failed now and then
//! at its first rustc call in fresh-clone builds). Where the folder layout is not cargo's
//! `<profile>/build/<package>/out` beside `<profile>/deps`, or the target is not Linux, the
//! program is built without the library, with a warning, and looks for it beside itself or
//! takes `--library FILE`.

use std::path::{Path, PathBuf};

/// File name of the FMU library as cargo builds it on Linux.
const LIBRARY: &str = "libfuruta_fmu.so";

fn main() {
    println!("cargo::rustc-check-cfg=cfg(furuta_embedded_fmu)");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=FURUTA_NO_EMBEDDED_FMU");
    if std::env::var_os("FURUTA_NO_EMBEDDED_FMU").is_some() {
        println!("cargo::warning=FURUTA_NO_EMBEDDED_FMU is set: the program will not carry the FMU library");
        return;
    }
    match library_path() {
        Ok(library) => {
            println!("cargo::rustc-cfg=furuta_embedded_fmu");
            println!("cargo::rustc-env=FURUTA_EMBEDDED_FMU={}", library.display());
        }
        Err(reason) => println!(
            "cargo::warning=the FMU library is not built into the program ({reason}); \
             `furuta fmu` will look for {LIBRARY} beside the program or take --library FILE"
        ),
    }
}

/// Where cargo writes the dependency's cdylib in this build: `<profile>/deps/` of
/// `OUT_DIR = <profile>/build/furuta-<hash>/out`. The file itself does not exist yet when
/// this script runs on a clean build; it does when the program is compiled.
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
