//! `furuta rig-params`: the model's parameters derived from a geometry file (the arm and
//! the pendulum as rods or tubes, hub and rotor inertias, point masses), written as a
//! parameter file whose every derived value says how it was derived.

use crate::cli::RigParamsArgs;
use crate::output::{check_not_input, check_writable, write_or_stdout};
use anyhow::{Context, Result};
use furuta_ident::inputs::Inputs;
use furuta_model::Geometry;
use std::path::Path;
use std::process::ExitCode;

/// Runs `furuta rig-params`.
pub fn run(a: &RigParamsArgs) -> Result<ExitCode> {
    let out = a.output.as_deref().filter(|o| *o != Path::new("-"));
    if let Some(out) = out {
        check_writable(out, "--output")?;
        check_not_input(&[(out, "--output")], &[&a.geometry])?;
    }
    let text = std::fs::read_to_string(&a.geometry)
        .with_context(|| format!("cannot read the geometry file {}", a.geometry.display()))?;
    let mut inputs = Inputs::new();
    inputs.note(&a.geometry);
    let geometry = Geometry::from_toml_str(&text).with_context(|| format!("{}", a.geometry.display()))?;
    let derived = geometry.derive();
    derived.parameters.validate().with_context(|| format!("{}: the derived parameters", a.geometry.display()))?;
    let file = geometry.to_parameter_file(&a.geometry.display().to_string());
    write_or_stdout(out, file.as_bytes(), &inputs)?;
    let p = &derived.parameters;
    eprintln!(
        "{}: I0 = {:.5e} kg·m², L0 = {:.5e} m, m1 = {:.5e} kg, l1 = {:.5e} m, J1 = {:.5e} kg·m²{}",
        a.geometry.display(),
        p.i0,
        p.l0,
        p.m1,
        p.l1,
        p.j1,
        out.map_or(String::new(), |o| format!(" (wrote {})", o.display()))
    );
    Ok(ExitCode::SUCCESS)
}
