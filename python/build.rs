//! Tells the Python extension where cargo puts the FMU library (the `furuta-fmu` cdylib) in
//! this very build, so that the extension carries it inside itself and `furuta.fmu()` packs an
//! FMU wherever the wheel is installed: the program's mechanism, fmu/pack/embedded_build.rs
//! (src/fmu.rs takes the file in). Where it cannot, `furuta.fmu()` needs `library=`.

#[path = "../fmu/pack/embedded_build.rs"]
mod embedded_build;

fn main() {
    println!("cargo::rerun-if-changed=../fmu/pack/embedded_build.rs");
    embedded_build::emit("the extension", "`furuta.fmu()` will need library=PATH");
}
