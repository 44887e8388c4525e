//! `furuta animate`: a self-contained HTML page that shows the rig moving in 3-D.
//!
//! The page (`src/animate/page.html`, embedded at build time) carries its own
//! small renderer on a `<canvas>` — perspective projection, painter's
//! algorithm — and the trajectories as JSON, so it needs no network when it is
//! viewed. It exposes `window.furuta = { poseAt(t, k), seek(t), drawnPose(k) }`
//! for tests, and `?t=1.0` in its address shows that frame paused and writes
//! the drawn poses into the element `#furuta-pose`.

use super::plot::{TrajectoryColumns, TrajectoryReader};
use crate::cli::AnimateArgs;
use anyhow::{Context, Result, bail};
use furuta_ident::inputs::Inputs;
use furuta_model::Parameters;
use furuta_model::state::{THETA0, THETA1};
use serde::Serialize;
use std::path::Path;
use std::process::ExitCode;

/// The page template; `/*FURUTA_DATA*/` is replaced by the page's JSON.
const TEMPLATE: &str = include_str!("../animate/page.html");

/// Where the JSON goes in [`TEMPLATE`].
const DATA_MARK: &str = "/*FURUTA_DATA*/";

/// Height of the arm above the floor in the drawing, H [m]. Not a model
/// parameter: enough for the hanging pendulum (2·l1 = 0.295 m) to clear the base.
const PIVOT_HEIGHT_MARGIN: f64 = 0.09;

/// Frames embedded by default; longer trajectories are decimated.
pub const DEFAULT_MAX_FRAMES: usize = 5000;

/// The drawn rig's dimensions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RigGeometry {
    /// Arm length from the motor axis to the pendulum pivot, L0 [m]. Table I: 0.1414.
    pub arm_length: f64,
    /// Pendulum length, 2·l1 for a uniform rod [m]. Table I: 0.295.
    pub pendulum_length: f64,
    /// Height of the arm above the floor [m]: the pendulum length plus a margin for the base.
    pub pivot_height: f64,
}

impl RigGeometry {
    /// The geometry of a rig with these parameters: L0, and 2·l1 as the pendulum's length.
    pub fn from_parameters(p: &Parameters) -> Self {
        let pendulum_length = 2.0 * p.l1;
        Self { arm_length: p.l0, pendulum_length, pivot_height: pendulum_length + PIVOT_HEIGHT_MARGIN }
    }
}

/// How two trajectories are shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Each on its own rig, side by side.
    SideBySide,
    /// The second drawn translucent on the first one's rig.
    Ghost,
}

/// One trajectory as the page holds it.
#[derive(Debug, Serialize)]
struct PageTrajectory {
    name: String,
    /// Rows of the source file.
    source_rows: usize,
    /// One row in every `stride` is embedded (1: all of them).
    stride: usize,
    t: Vec<f64>,
    theta0: Vec<f64>,
    theta1: Vec<f64>,
    tau: Option<Vec<f64>>,
}

/// Everything the page's script reads.
#[derive(Debug, Serialize)]
struct PageData<'a> {
    title: &'a str,
    layout: &'static str,
    geometry: RigGeometry,
    trajectories: Vec<PageTrajectory>,
}

/// The rows kept when at most `max_frames` of `n` are embedded: every k-th and the last.
fn decimation(n: usize, max_frames: usize) -> (usize, Vec<usize>) {
    let max_frames = max_frames.max(2);
    if n <= max_frames {
        return (1, (0..n).collect());
    }
    let stride = (n - 1).div_ceil(max_frames - 1);
    let mut rows: Vec<usize> = (0..n).step_by(stride).collect();
    if rows.last() != Some(&(n - 1)) {
        rows.push(n - 1);
    }
    (stride, rows)
}

/// `v` rounded to a multiple of 1/`scale` (dividing by the exact power of ten, so the JSON gets the short decimal).
fn rounded(v: f64, scale: f64) -> f64 {
    (v * scale).round() / scale
}

/// The trajectory as embedded: checked, decimated, rounded to 1e-6 s and rad, 1e-7 N·m.
fn page_trajectory(tr: &TrajectoryColumns, max_frames: usize) -> Result<PageTrajectory> {
    let (Some(theta0), Some(theta1)) = (&tr.theta0, &tr.theta1) else {
        bail!("{}: the trajectory needs both θ0 and θ1", tr.name);
    };
    let n = tr.t.len();
    if n < 2 || theta0.len() != n || theta1.len() != n || tr.tau.as_ref().is_some_and(|v| v.len() != n) {
        bail!("{}: columns of different lengths, or fewer than two rows", tr.name);
    }
    if let Some(k) = tr.t.windows(2).position(|w| w[1] < w[0]) {
        bail!(
            "{}: data row {} (after the header), column `t`: {} s comes before the previous row's {} s; times must not decrease",
            tr.name,
            k + 2,
            tr.t[k + 1],
            tr.t[k]
        );
    }
    let (stride, rows) = decimation(n, max_frames);
    let pick = |v: &[f64], q: f64| rows.iter().map(|&i| rounded(v[i], q)).collect::<Vec<_>>();
    Ok(PageTrajectory {
        name: tr.name.clone(),
        source_rows: n,
        stride,
        t: pick(&tr.t, 1e6),
        theta0: pick(theta0, 1e6),
        theta1: pick(theta1, 1e6),
        tau: tr.tau.as_deref().map(|v| pick(v, 1e7)),
    })
}

/// The HTML page of one or two trajectories.
///
/// # Errors
/// No trajectory or more than two, a trajectory without θ0 or θ1, times that decrease.
pub fn page(
    trajs: &[TrajectoryColumns],
    rig: RigGeometry,
    layout: Layout,
    title: &str,
    max_frames: usize,
) -> Result<String> {
    if trajs.is_empty() || trajs.len() > 2 {
        bail!("the page shows one or two trajectories, not {}", trajs.len());
    }
    let data = PageData {
        title,
        layout: match layout {
            Layout::SideBySide => "side-by-side",
            Layout::Ghost => "ghost",
        },
        geometry: rig,
        trajectories: trajs.iter().map(|t| page_trajectory(t, max_frames)).collect::<Result<_>>()?,
    };
    // `<` escaped so that no name can close the <script> element holding the JSON.
    let json = serde_json::to_string(&data).context("cannot encode the trajectories as JSON")?.replace('<', "\\u003c");
    Ok(TEMPLATE.replacen(DATA_MARK, &json, 1))
}

/// Writes the page to `path` atomically, unless it is one of `inputs`.
///
/// # Errors
/// Those of [`page`], and a file that cannot be written.
pub fn write_page(
    path: &Path,
    trajs: &[TrajectoryColumns],
    rig: RigGeometry,
    layout: Layout,
    title: &str,
    max_frames: usize,
    inputs: &Inputs,
) -> Result<()> {
    crate::output::write_atomic(path, page(trajs, rig, layout, title, max_frames)?.as_bytes(), inputs)
}

/// The columns of a simulated trajectory, as the page takes them.
pub fn simulated(name: &str, tr: &furuta_model::Trajectory) -> TrajectoryColumns {
    TrajectoryColumns {
        name: name.to_string(),
        t: tr.t.clone(),
        theta0: Some(tr.x.iter().map(|x| x[THETA0]).collect()),
        theta1: Some(tr.x.iter().map(|x| x[THETA1]).collect()),
        tau: Some(tr.tau.clone()),
        ..Default::default()
    }
}

/// Writes the page of one simulated trajectory on the geometry of `params` (not over one of `inputs`).
///
/// # Errors
/// Those of [`write_page`].
pub fn write_simulation_page(
    path: &Path,
    name: &str,
    tr: &furuta_model::Trajectory,
    params: &Parameters,
    title: &str,
    inputs: &Inputs,
) -> Result<()> {
    write_page(
        path,
        &[simulated(name, tr)],
        RigGeometry::from_parameters(params),
        Layout::SideBySide,
        title,
        DEFAULT_MAX_FRAMES,
        inputs,
    )
}

/// Reads a trajectory file that has `t`, `theta0` and `theta1` (and maybe `tau`), or a log in
/// the layout `reader` reads; an arm-locked log's arm is at rest, θ0 = 0. The file read is noted in
/// `inputs`.
fn read_animatable(path: &Path, reader: &TrajectoryReader, inputs: &mut Inputs) -> Result<TrajectoryColumns> {
    let mut tr = reader.read(path, inputs)?;
    if reader.arm_locked() && tr.theta0.is_none() {
        tr.theta0 = Some(vec![0.0; tr.t.len()]);
    }
    for (column, option, present, what) in [
        ("theta0", "--theta0-column", tr.theta0.is_some(), "the arm angle θ0 [rad]"),
        ("theta1", "--theta1-column", tr.theta1.is_some(), "the pendulum angle θ1 [rad]"),
    ] {
        if !present {
            let header = csv::ReaderBuilder::new()
                .trim(csv::Trim::All)
                .comment(Some(b'#'))
                .from_path(path)
                .and_then(|mut r| r.headers().map(|h| h.iter().collect::<Vec<_>>().join(", ")))
                .unwrap_or_default();
            bail!(
                "{}: line 1: no `{column}` column ({what}); the header has: {header}. \
                 Give the column with {option}, or animate a file that `furuta simulate` or `furuta synth` wrote",
                path.display()
            );
        }
    }
    if let Some(k) = tr.t.windows(2).position(|w| w[1] < w[0]) {
        bail!(
            "{}: data row {} (after the header), column `t`: {} s comes before the previous row's {} s; times must not decrease",
            path.display(),
            k + 2,
            tr.t[k + 1],
            tr.t[k]
        );
    }
    Ok(tr)
}

/// Runs `furuta animate`.
pub fn run(a: &AnimateArgs) -> Result<ExitCode> {
    let given: Vec<&Path> =
        std::iter::once(a.input.as_path()).chain(a.second.as_deref()).chain(a.params.as_deref()).collect();
    crate::output::check_not_input(&[(a.output.as_path(), "--output")], &given)?;
    let reader = TrajectoryReader::new(&a.format)?;
    let mut inputs = Inputs::new();
    let mut trajs = vec![read_animatable(&a.input, &reader, &mut inputs)?];
    if let Some(second) = &a.second {
        trajs.push(read_animatable(second, &reader, &mut inputs)?);
        // Tell equal stems apart by their paths, and one file given twice by its position.
        if trajs[0].name == trajs[1].name {
            trajs[0].name = a.input.display().to_string();
            trajs[1].name = second.display().to_string();
        }
        if trajs[0].name == trajs[1].name {
            trajs[0].name.push_str(" (first)");
            trajs[1].name.push_str(" (second)");
        }
    }
    let params = super::params::load_params(a.params.as_deref(), &mut inputs)?;
    let layout = if a.ghost { Layout::Ghost } else { Layout::SideBySide };
    let rig = RigGeometry::from_parameters(&params);
    write_page(&a.output, &trajs, rig, layout, &a.title, a.max_frames as usize, &inputs)?;
    let frames: Vec<String> =
        trajs.iter().map(|t| decimation(t.t.len(), a.max_frames as usize).1.len().to_string()).collect();
    eprintln!("wrote {} ({} frames; open it in a browser)", a.output.display(), frames.join(" + "));
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trajectory(n: usize) -> TrajectoryColumns {
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        TrajectoryColumns {
            name: "run".into(),
            theta0: Some(t.iter().map(|s| 2.0 * s).collect()),
            theta1: Some(t.iter().map(|s| std::f64::consts::PI - s).collect()),
            tau: None,
            t,
            ..Default::default()
        }
    }

    fn embedded(html: &str) -> serde_json::Value {
        let start = html.find(r#"id="furuta-data">"#).expect("data element") + r#"id="furuta-data">"#.len();
        let end = start + html[start..].find("</script>").expect("end of data");
        serde_json::from_str(&html[start..end]).expect("valid JSON")
    }

    #[test]
    fn short_trajectories_are_embedded_whole() {
        let (stride, rows) = decimation(3001, 5000);
        assert_eq!((stride, rows.len()), (1, 3001));
    }

    #[test]
    fn long_trajectories_are_decimated_keeping_both_ends() {
        for n in [5001, 10_001, 123_457] {
            let (stride, rows) = decimation(n, 5000);
            assert!(rows.len() <= 5000, "{n}: {} rows", rows.len());
            assert!(stride > 1);
            assert_eq!((rows[0], *rows.last().expect("rows")), (0, n - 1));
            assert!(rows.windows(2).all(|w| w[1] > w[0] && w[1] - w[0] <= stride));
        }
    }

    #[test]
    fn page_embeds_the_data_and_geometry_as_json() {
        let html = page(
            &[trajectory(10_001)],
            RigGeometry::from_parameters(&Parameters::default()),
            Layout::SideBySide,
            "T",
            5000,
        )
        .expect("page");
        assert!(!html.contains(DATA_MARK));
        let data = embedded(&html);
        assert_eq!(data["geometry"]["arm_length"], 0.1414);
        assert!((data["geometry"]["pendulum_length"].as_f64().expect("number") - 0.295).abs() < 1e-12);
        let tr = &data["trajectories"][0];
        assert_eq!(tr["source_rows"], 10_001);
        let t = tr["t"].as_array().expect("t");
        assert!(t.len() <= 5000);
        assert_eq!(t.last().and_then(|v| v.as_f64()), Some(10.0));
        assert!(tr["tau"].is_null());
    }

    #[test]
    fn names_cannot_close_the_script_element() {
        let mut tr = trajectory(5);
        tr.name = "</script><b>x".into();
        let html =
            page(&[tr], RigGeometry::from_parameters(&Parameters::default()), Layout::Ghost, "T", 5000).expect("page");
        assert_eq!(html.matches("</script>").count(), TEMPLATE.matches("</script>").count());
        assert_eq!(embedded(&html)["trajectories"][0]["name"], "</script><b>x");
    }

    #[test]
    fn decreasing_times_are_an_error_naming_the_row() {
        let mut tr = trajectory(5);
        tr.t[3] = 0.0;
        let e = page(&[tr], RigGeometry::from_parameters(&Parameters::default()), Layout::Ghost, "T", 5000)
            .expect_err("decreasing t");
        assert!(e.to_string().contains("data row 4"), "{e}");
    }

    #[test]
    fn a_trajectory_without_angles_is_an_error() {
        let mut tr = trajectory(5);
        tr.theta1 = None;
        assert!(page(&[tr], RigGeometry::from_parameters(&Parameters::default()), Layout::Ghost, "T", 5000).is_err());
    }
}
