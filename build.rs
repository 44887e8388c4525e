//! Tells the `furuta` program where cargo puts the FMU library (the `furuta-fmu` cdylib) in
//! this very build, so that the program carries it inside itself and `furuta fmu` and
//! `furuta demo` pack an FMU wherever the program is copied or installed
//! (fmu/pack/embedded_build.rs; src/commands/fmu.rs takes the file in). Where it cannot, the
//! program looks for the library beside itself or takes `--library FILE`.

#[path = "fmu/pack/embedded_build.rs"]
mod embedded_build;

fn main() {
    println!("cargo::rerun-if-changed=fmu/pack/embedded_build.rs");
    embedded_build::emit(
        "the program",
        &format!("`furuta fmu` will look for {} beside the program or take --library FILE", embedded_build::LIBRARY),
    );
}
