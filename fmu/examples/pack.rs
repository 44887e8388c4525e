//! Packs the built FMU library into a .fmu, with the command line's syntax:
//!
//! ```text
//! cargo build --release -p furuta-fmu --example pack
//! target/release/examples/pack fmu [--params FILE] [--library LIB] -o Furuta.fmu
//! ```
//! LIB defaults to `libfuruta_fmu.so` in the directory above this program, or
//! in its `deps/` (where cargo puts the crate's cdylib).

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pack: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let (mut params, mut library, mut out) = (None, None, None);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "fmu" => {}
            "--params" => params = Some(PathBuf::from(value()?)),
            "--library" => library = Some(PathBuf::from(value()?)),
            "-o" | "--output" => out = Some(PathBuf::from(value()?)),
            _ => return Err(format!("unknown argument {a}")),
        }
    }
    let out = out.ok_or("-o OUT is required")?;
    let library = match library {
        Some(l) => l,
        None => {
            let exe = std::env::current_exe().map_err(|e| e.to_string())?;
            let profile = exe.parent().and_then(|d| d.parent()).ok_or("no directory above the program")?;
            let beside = profile.join("libfuruta_fmu.so");
            if beside.exists() { beside } else { profile.join("deps/libfuruta_fmu.so") }
        }
    };
    let p = match params {
        Some(f) => {
            let text = std::fs::read_to_string(&f).map_err(|e| format!("{}: {e}", f.display()))?;
            furuta_model::Parameters::from_toml_str(&text).map_err(|e| format!("{}: {e}", f.display()))?
        }
        None => furuta_model::table1(),
    };
    furuta_fmu::write_fmu(&library, &p, &out).map_err(|e| e.to_string())
}
