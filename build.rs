//! Builds the FMU library (the `furuta-fmu` cdylib) for the `furuta` program to carry
//! inside itself, so that `furuta fmu` and `furuta demo` pack an FMU wherever the program
//! is copied or installed.
//!
//! A nested `cargo build -p furuta-fmu --lib` of this workspace, in the profile of this
//! build, into a target folder of its own under OUT_DIR (the outer build holds the lock of
//! its own target folder). It runs against the workspace's Cargo.lock, offline first (every
//! crate it needs is one the outer build has already fetched), then once more allowed to
//! fetch (`cargo install` without `--locked` may have resolved other versions). When it
//! fails the build goes on without the library, with a warning: the program then looks for
//! the library beside itself and takes `--library FILE`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// File name of the FMU library as cargo builds it on Linux.
const LIBRARY: &str = "libfuruta_fmu.so";

fn main() {
    println!("cargo::rustc-check-cfg=cfg(furuta_embedded_fmu)");
    println!("cargo::rerun-if-changed=build.rs");
    let manifest_dir = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    for source in ["fmu/src", "fmu/Cargo.toml", "model/src", "model/Cargo.toml", "Cargo.toml", "Cargo.lock"] {
        println!("cargo::rerun-if-changed={}", manifest_dir.join(source).display());
    }
    println!("cargo::rerun-if-env-changed=FURUTA_NO_EMBEDDED_FMU");
    if std::env::var_os("FURUTA_NO_EMBEDDED_FMU").is_some() {
        println!("cargo::warning=FURUTA_NO_EMBEDDED_FMU is set: the program will not carry the FMU library");
        return;
    }
    match build_library(&manifest_dir) {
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

/// Builds the cdylib and returns the path of the built library.
fn build_library(manifest_dir: &Path) -> Result<PathBuf, String> {
    // Offline, again after pauses (a failure that does not repeat is not the sources'), then
    // allowed to fetch.
    let again = |pause: u64| {
        std::thread::sleep(std::time::Duration::from_secs(pause));
        build_library_with(manifest_dir, true)
    };
    build_library_with(manifest_dir, true)
        .or_else(|_| again(3))
        .or_else(|_| again(10))
        .or_else(|_| build_library_with(manifest_dir, false))
}

/// One nested build, `--offline` or not.
fn build_library_with(manifest_dir: &Path, offline: bool) -> Result<PathBuf, String> {
    let var = |name: &str| std::env::var(name).map_err(|_| format!("cargo did not set {name}"));
    let out_dir = PathBuf::from(var("OUT_DIR")?);
    let cargo = var("CARGO")?;
    let (target, host) = (var("TARGET")?, var("HOST")?);
    // PROFILE is `release` for the release profile and those inheriting from it, `debug` otherwise.
    let release = var("PROFILE")? == "release";
    let target_dir = out_dir.join("fmu-target");
    let mut cmd = Command::new(&cargo);
    cmd.arg("build")
        .arg("--manifest-path")
        .arg(manifest_dir.join("Cargo.toml"))
        .args(["-p", "furuta-fmu", "--lib", "--quiet"])
        .arg("--target-dir")
        .arg(&target_dir);
    if offline {
        cmd.arg("--offline");
    }
    if manifest_dir.join("Cargo.lock").is_file() {
        cmd.arg("--locked");
    }
    if release {
        cmd.arg("--release");
    }
    if target != host {
        cmd.args(["--target", &target]);
    }
    // A wrapper of the outer build (clippy-driver under `cargo clippy`) is not for this build;
    // the outer build's target folder is not this one's.
    // Nor are the outer build's jobserver (CARGO_MAKEFLAGS) and the library path it gives build
    // scripts: in fresh-clone runs the nested cargo's first rustc call failed now and then
    // (exit status 1), and these are what it inherits of the outer build's running state.
    for name in [
        "RUSTC_WORKSPACE_WRAPPER",
        "CARGO_TARGET_DIR",
        "CARGO_BUILD_TARGET_DIR",
        "CARGO_BUILD_TARGET",
        "CARGO_MAKEFLAGS",
        "MAKEFLAGS",
        "MFLAGS",
        "LD_LIBRARY_PATH",
    ] {
        cmd.env_remove(name);
    }
    let out = cmd.output().map_err(|e| format!("cannot run {cargo}: {e}"))?;
    if !out.status.success() {
        // The first error says what went wrong (the last line only counts the errors).
        let stderr = String::from_utf8_lossy(&out.stderr);
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        let first = lines.iter().position(|l| l.trim_start().starts_with("error"));
        let shown = match first {
            Some(i) => lines[i..].iter().take(4).copied().collect::<Vec<_>>().join(" | "),
            None => lines.last().copied().unwrap_or("no message").to_string(),
        };
        return Err(format!("`cargo build -p furuta-fmu` failed: {shown}"));
    }
    let mut built = target_dir;
    if target != host {
        built.push(&target);
    }
    built.push(if release { "release" } else { "debug" });
    built.push(LIBRARY);
    if built.is_file() { Ok(built) } else { Err(format!("{} was not built", built.display())) }
}
