//! Figures with plotters: stacked time plots in the layout of the paper's Figs. 4, 6, 10 and 11.

use anyhow::{Result, anyhow, bail};
use furuta_ident::inputs::Inputs;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One curve of a panel.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// Times [s].
    pub t: Vec<f64>,
    /// Values, in the panel's unit; a non-finite value breaks the line there (the runs on
    /// either side are drawn unjoined).
    pub y: Vec<f64>,
}

/// One panel: a quantity over time, several curves overlaid.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Axis label with its unit, e.g. `θ0 [rad]`.
    pub y_label: String,
    /// The curves.
    pub curves: Vec<Curve>,
}

/// Colours that stay apart for colour-blind readers (Okabe & Ito).
const COLOURS: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// Checks that a figure's file name ends in .svg or .png.
pub fn check_extension(path: &Path) -> Result<()> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg" | "png") => Ok(()),
        _ => bail!("{}: the figure's file name must end in .svg or .png", path.display()),
    }
}

/// Writes the panels stacked over a shared time axis, as SVG or PNG (by the
/// file's extension), whole or not at all, and not over one of `inputs` (through
/// [`Inputs::write_file_with`]).
pub fn stacked(path: &Path, title: &str, panels: &[Panel], inputs: &Inputs) -> Result<()> {
    let size = (1000, 260 * panels.len() as u32 + 60);
    render(path, size, inputs, |root| draw(root, title, panels), |root| draw(root, title, panels))
}

/// Writes a figure of `size` pixels drawn by `svg` (on the SVG backend) or `png` (on the bitmap
/// backend), by the file's extension, whole or not at all and not over one of `inputs` (through
/// [`Inputs::write_file_with`]). The two closures are one drawing, once per backend type.
fn render(
    path: &Path,
    size: (u32, u32),
    inputs: &Inputs,
    svg: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<()>,
    png: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<()>,
) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("svg") => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                svg(&root)?;
                root.present().map_err(|e| anyhow!("cannot draw {}: {e}", path.display()))?;
            }
            crate::output::write_atomic(path, text.as_bytes(), inputs)
        }
        Some("png") => {
            // Drawn into the atomic writer's temporary file (named *.png, so the encoder picks PNG).
            let mut drawn = Ok(());
            let written = inputs.write_file_with(path, |_, tmp| {
                let root = BitMapBackend::new(tmp, size).into_drawing_area();
                drawn = png(&root)
                    .and_then(|()| root.present().map_err(|e| anyhow!("cannot draw {}: {e}", path.display())));
                drawn.as_ref().map(|_| ()).map_err(|e| std::io::Error::other(e.to_string()))
            });
            drawn?;
            Ok(written?)
        }
        _ => bail!("{}: the figure's file name must end in .svg or .png", path.display()),
    }
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, title: &str, panels: &[Panel]) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing failed: {e}");
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(err)?;
    draw_panels(&root, panels, 1)
}

/// Blocks of panels, one under the other, each titled (a log's path) and its panels in two
/// columns over a time axis of its own, under the figure's `title`.
fn draw_blocks<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    blocks: &[(String, Vec<Panel>)],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing failed: {e}");
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(err)?;
    for ((name, panels), area) in blocks.iter().zip(root.split_evenly((blocks.len().max(1), 1))) {
        let area = area.titled(name, ("sans-serif", 18)).map_err(err)?;
        draw_panels(&area, panels, 2)?;
    }
    Ok(())
}

/// The panels in `columns` columns, row by row, over one time axis (that of all their curves).
fn draw_panels<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, panels: &[Panel], columns: usize) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing failed: {e}");
    let columns = columns.clamp(1, panels.len().max(1));
    let areas = root.split_evenly((panels.len().div_ceil(columns).max(1), columns));
    let t_min =
        panels.iter().flat_map(|p| p.curves.iter().flat_map(|c| c.t.first().copied())).fold(f64::INFINITY, f64::min);
    let t_max =
        panels.iter().flat_map(|p| p.curves.iter().flat_map(|c| c.t.last().copied())).fold(f64::NEG_INFINITY, f64::max);
    let (t_min, t_max) = if t_min.is_finite() && t_max > t_min { (t_min, t_max) } else { (0.0, 1.0) };
    for (panel, area) in panels.iter().zip(&areas) {
        let ys = panel.curves.iter().flat_map(|c| c.y.iter().copied()).filter(|v| v.is_finite());
        let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let (lo, hi) = if !lo.is_finite() {
            (-1.0, 1.0)
        } else if hi - lo < 1e-12 {
            (lo - 0.5, hi + 0.5)
        } else {
            (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
        };
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(70)
            .build_cartesian_2d(t_min..t_max, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 14))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for (i, c) in panel.curves.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            // Each run of finite values is its own line: a break is never joined across.
            let mut runs = runs(&c.t, &c.y).into_iter();
            let first = runs.next().unwrap_or_default();
            chart
                .draw_series(LineSeries::new(first, colour.stroke_width(2)))
                .map_err(err)?
                .label(c.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
            for run in runs {
                chart.draw_series(LineSeries::new(run, colour.stroke_width(2))).map_err(err)?;
            }
        }
        if panel.curves.len() > 1 || panel.curves.iter().any(|c| !c.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(err)?;
        }
    }
    Ok(())
}

/// The runs of points (t [s], y) between non-finite values of `y`, each with at least one point.
fn runs(t: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let points: Vec<(f64, f64)> = t.iter().copied().zip(y.iter().copied()).collect();
    points.split(|(_, v)| !v.is_finite()).filter(|run| !run.is_empty()).map(<[(f64, f64)]>::to_vec).collect()
}

/// Wraps an angle into (−π, π] [rad].
pub fn wrap(a: f64) -> f64 {
    let w = (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
    if w == -std::f64::consts::PI { std::f64::consts::PI } else { w }
}

/// An angle trajectory `a` [rad] at times `t` [s] wrapped into [−π, π] for drawing, with a
/// break (a NaN value) where it crosses ±π: each run ends on the boundary it leaves by and the
/// next one starts on the opposite boundary, at the crossing time interpolated between the two
/// samples. A step between samples is taken the short way round (|Δ| ≤ π), so angles that are
/// already wrapped (by a logger) are drawn alike. Returns the times [s] and values [rad].
pub fn wrapped_with_breaks(t: &[f64], a: &[f64]) -> (Vec<f64>, Vec<f64>) {
    use std::f64::consts::PI;
    let mut out_t = Vec::with_capacity(t.len());
    let mut out_y = Vec::with_capacity(a.len());
    for (k, (&s, &v)) in t.iter().zip(a).enumerate() {
        if k == 0 {
            out_t.push(s);
            out_y.push(wrap(v));
            continue;
        }
        // The value drawn last (in [−π, π]), the step from it the short way round, and where it ends.
        let prev = out_y.last().copied().unwrap_or_default();
        let step = wrap(v - a[k - 1]);
        let end = prev + step;
        if end.abs() <= PI {
            out_t.push(s);
            out_y.push(end);
            continue;
        }
        let edge = PI.copysign(end);
        let f = ((edge - prev) / step).clamp(0.0, 1.0);
        let crossing = t[k - 1] + f * (s - t[k - 1]);
        out_t.extend([crossing, crossing, crossing, s]);
        out_y.extend([edge, f64::NAN, -edge, end - 2.0 * edge]);
    }
    (out_t, out_y)
}

/// The unwrapped angle [rad]: `a` with each step between samples taken the short way round
/// (|Δ| ≤ π), starting at `a[0]`, so a logger's wraps into (−π, π] or [0, 2π) are undone.
pub fn unwrapped(a: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(a.len());
    for (k, &v) in a.iter().enumerate() {
        out.push(if k == 0 { v } else { out[k - 1] + wrap(v - a[k - 1]) });
    }
    out
}

/// Most logs drawn in one fit figure: one more, and each log has a figure of its own
/// ([`fit_figure`]).
pub const MAX_LOGS_PER_FIGURE: usize = 4;

/// The paper's Figs. 10 and 11 for a fit, for every log: measured and simulated (free-run)
/// θ0, θ1 and their errors e0 = |θ0e − θ0sm|, e1 = |θ1e − θ1sm|, each log's panels titled with
/// its path. Up to [`MAX_LOGS_PER_FIGURE`] logs are drawn one under the other in one figure at
/// `path`; more are drawn one figure each, at `path` with `-K-NAME` before its extension (K the
/// log's number from 1, NAME its file's stem: `fit.png` → `fit-1-run_a.png`, …). Each file is
/// written whole, unless it is one of `inputs`; the files written are returned.
///
/// # Errors
/// A fit without a trajectory (no initial state of a log), a free run that fails, a file that
/// cannot be written.
pub fn fit_figure(
    logs: &[furuta_ident::RigLog],
    fit: &furuta_ident::Fit,
    path: &Path,
    inputs: &Inputs,
) -> Result<Vec<std::path::PathBuf>> {
    if logs.is_empty() || fit.initial_states.len() < logs.len() {
        bail!("no fitted trajectory to plot (the fit estimated no initial state of a log)");
    }
    let blocks: Vec<(String, Vec<Panel>)> = logs
        .iter()
        .zip(&fit.initial_states)
        .map(|(log, x0)| Ok((log.source.clone(), fit_panels(log, fit, *x0)?)))
        .collect::<Result<_>>()?;
    let subtitle = "measured and simulated (free run)";
    if blocks.len() == 1 {
        let (name, panels) = &blocks[0];
        stacked(path, &format!("{name}: {subtitle}"), panels, inputs)?;
        return Ok(vec![path.to_path_buf()]);
    }
    if blocks.len() <= MAX_LOGS_PER_FIGURE {
        let height = blocks.iter().map(|(_, p)| 250 * p.len().div_ceil(2) as u32 + 40).sum::<u32>() + 60;
        let title = format!("{} logs: {subtitle}", blocks.len());
        let draw_svg = |root: &DrawingArea<SVGBackend, Shift>| draw_blocks(root, &title, &blocks);
        let draw_png = |root: &DrawingArea<BitMapBackend, Shift>| draw_blocks(root, &title, &blocks);
        render(path, (1400, height), inputs, draw_svg, draw_png)?;
        return Ok(vec![path.to_path_buf()]);
    }
    let mut written = Vec::new();
    for (k, (name, panels)) in blocks.iter().enumerate() {
        let file = numbered(path, k + 1, name);
        let title = format!("{name} (log {} of {}): {subtitle}", k + 1, blocks.len());
        stacked(&file, &title, panels, inputs)?;
        written.push(file);
    }
    Ok(written)
}

/// `path` with `-K-NAME` before its extension, NAME the stem of the log file `source` with
/// every character but letters, digits, `-` and `_` replaced by `_`.
fn numbered(path: &Path, k: usize, source: &str) -> std::path::PathBuf {
    let stem = Path::new(source).file_stem().map_or_else(|| "log".into(), |s| s.to_string_lossy().into_owned());
    let name: String =
        stem.chars().map(|c| if c.is_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect();
    let own = path.file_stem().map_or_else(|| "fit".into(), |s| s.to_string_lossy().into_owned());
    let ext = path.extension().map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
    path.with_file_name(format!("{own}-{k}-{name}{ext}"))
}

/// One log's panels of the fit figure: θ0 (not of an arm-locked log), θ1 measured and
/// simulated from its fitted initial state `x0`, and their errors.
fn fit_panels(log: &furuta_ident::RigLog, fit: &furuta_ident::Fit, x0: furuta_model::State) -> Result<Vec<Panel>> {
    let drive = fit.drive.as_ref().map_or(furuta_model::DriveParameters::DEFAULT, |d| d.parameters);
    let sim = furuta_ident::quality::free_run_driven(log, &fit.parameters, &drive, x0)?;
    let t = log.t.clone();
    let curve = |label: &str, y: Vec<f64>| Curve { label: label.into(), t: t.clone(), y };
    let mut panels = Vec::new();
    if !log.arm_locked {
        panels.push(Panel {
            y_label: "θ0 [rad]".into(),
            curves: vec![curve("measured", log.theta0.clone()), curve("simulated", sim.iter().map(|s| s.0).collect())],
        });
    }
    panels.push(Panel {
        y_label: "θ1 [rad]".into(),
        curves: vec![curve("measured", log.theta1.clone()), curve("simulated", sim.iter().map(|s| s.1).collect())],
    });
    if !log.arm_locked {
        panels.push(Panel {
            y_label: "e0 [rad]".into(),
            curves: vec![curve("|θ0e − θ0sm|", log.theta0.iter().zip(&sim).map(|(m, s)| (m - s.0).abs()).collect())],
        });
    }
    panels.push(Panel {
        y_label: "e1 [rad]".into(),
        curves: vec![curve("|θ1e − θ1sm|", log.theta1.iter().zip(&sim).map(|(m, s)| (m - s.1).abs()).collect())],
    });
    Ok(panels)
}

/// The profile likelihoods of a fit ([`furuta_ident::Fit::profiles`]), one panel per profiled
/// parameter: the likelihood-ratio statistic 2·Δcost/s² [1] against the parameter's value, the
/// χ²₁ threshold 3.84, the 95 % interval (shaded, its ends as vertical lines), the estimate, and
/// the parabola ((v − p̂)/σ)² of the reported standard error σ for comparison; written to `path`
/// unless it is one of `inputs`.
pub fn profile_figure(fit: &furuta_ident::Fit, path: &Path, inputs: &Inputs) -> Result<()> {
    if fit.profiles.is_empty() {
        bail!("no profile to plot: give --profile NAMES");
    }
    let size = (900, 340 * fit.profiles.len() as u32 + 60);
    let title = format!("profile likelihood: {}", fit.logs.join(", "));
    render(path, size, inputs, |root| draw_profiles(root, &title, fit), |root| draw_profiles(root, &title, fit))
}

fn draw_profiles<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, title: &str, fit: &furuta_ident::Fit) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing failed: {e}");
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, ("sans-serif", 20)).map_err(err)?;
    let areas = root.split_evenly((fit.profiles.len(), 1));
    for (p, area) in fit.profiles.iter().zip(&areas) {
        let xs = p.points.iter().map(|q| q.value).chain(std::iter::once(p.estimate)).filter(|v| v.is_finite());
        let (x_lo, x_hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let (x_lo, x_hi) = if x_lo.is_finite() && x_hi > x_lo {
            (x_lo, x_hi)
        } else {
            let w = if p.stderr.is_finite() && p.stderr > 0.0 { 3.0 * p.stderr } else { 1.0 };
            (p.estimate - w, p.estimate + w)
        };
        let lr_max = p.points.iter().map(|q| q.lr).filter(|v| v.is_finite()).fold(0.0, f64::max);
        let y_hi = lr_max.max(1.5 * p.threshold);
        let interval = |v: Option<f64>| v.map_or("open".to_string(), |v| format!("{v:.4e}"));
        let caption = format!(
            "{} [{}]: 95 % interval [{}, {}], estimate {:.4e}",
            p.parameter.name(),
            p.parameter.unit(),
            interval(p.interval95[0]),
            interval(p.interval95[1]),
            p.estimate
        );
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .caption(caption, ("sans-serif", 16))
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x_lo..x_hi, 0.0..y_hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(format!("{} [{}]", p.parameter.name(), p.parameter.unit()))
            .y_desc("2·Δcost / s²")
            .x_label_formatter(&|v| tick_label(*v, x_hi - x_lo))
            .label_style(("sans-serif", 14))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        // The interval, shaded from end to end (to the plot's edge on an open side).
        let (lo, hi) = (p.interval95[0].unwrap_or(x_lo).max(x_lo), p.interval95[1].unwrap_or(x_hi).min(x_hi));
        if hi > lo {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(lo, 0.0), (hi, p.threshold)],
                    COLOURS[2].mix(0.15).filled(),
                )))
                .map_err(err)?
                .label("95 % interval")
                .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], COLOURS[2].mix(0.3).filled()));
        }
        for end in p.interval95.iter().flatten() {
            chart.draw_series(LineSeries::new([(*end, 0.0), (*end, y_hi)], COLOURS[2].stroke_width(2))).map_err(err)?;
        }
        chart
            .draw_series(DashedLineSeries::new([(x_lo, p.threshold), (x_hi, p.threshold)], 8, 5, BLACK.stroke_width(1)))
            .map_err(err)?
            .label(format!("χ²₁ 95 % = {:.2}", p.threshold))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
        if p.stderr.is_finite() && p.stderr > 0.0 {
            let n = 200;
            let parabola = (0..=n).map(|i| {
                let v = x_lo + (x_hi - x_lo) * i as f64 / n as f64;
                (v, ((v - p.estimate) / p.stderr).powi(2))
            });
            let parabola: Vec<(f64, f64)> = parabola.filter(|&(_, y)| y <= y_hi).collect();
            chart
                .draw_series(DashedLineSeries::new(parabola, 4, 4, COLOURS[1].stroke_width(1)))
                .map_err(err)?
                .label("((value − estimate) / stderr)²")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], COLOURS[1].stroke_width(1)));
        }
        let points: Vec<(f64, f64)> =
            p.points.iter().filter(|q| q.value.is_finite() && q.lr.is_finite()).map(|q| (q.value, q.lr)).collect();
        chart
            .draw_series(LineSeries::new(points.iter().copied(), COLOURS[0].stroke_width(2)))
            .map_err(err)?
            .label("profile (refits)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], COLOURS[0].stroke_width(2)));
        chart.draw_series(points.iter().map(|&(x, y)| Circle::new((x, y), 3, COLOURS[0].filled()))).map_err(err)?;
        chart
            .draw_series(std::iter::once(Cross::new((p.estimate, 0.0), 6, BLACK.stroke_width(2))))
            .map_err(err)?
            .label("estimate")
            .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperMiddle)
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// A tick label of `v` with as many digits as an axis spanning `range` needs to tell ticks apart.
fn tick_label(v: f64, range: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let digits =
        if range > 0.0 && range.is_finite() { ((v.abs() / range).log10().ceil().max(0.0) as usize) + 1 } else { 3 };
    format!("{v:.*e}", digits.min(9))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_maps_into_the_half_open_interval() {
        use std::f64::consts::PI;
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-0.5) + 0.5).abs() < 1e-12);
        assert!((wrap(2.0 * PI + 0.25) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn wrapped_lines_break_on_the_boundary_they_cross() {
        use std::f64::consts::PI;
        // A ramp over three turns, and the same ramp as a logger wraps it into [0, 2π).
        let t: Vec<f64> = (0..=600).map(|k| k as f64 * 0.01).collect();
        let ramp: Vec<f64> = t.iter().map(|s| 0.5 + PI * s).collect();
        let logged: Vec<f64> = ramp.iter().map(|a| a.rem_euclid(2.0 * PI)).collect();
        for a in [&ramp, &logged] {
            let (tt, y) = wrapped_with_breaks(&t, a);
            let runs = runs(&tt, &y);
            assert_eq!(runs.len(), 1 + ((0.5 + 6.0 * PI + PI) / (2.0 * PI)).floor() as usize);
            for (k, run) in runs.iter().enumerate() {
                assert!(run.iter().all(|(_, v)| v.abs() <= PI + 1e-12));
                assert!(run.windows(2).all(|w| (w[1].1 - w[0].1).abs() < 0.1), "run {k} has no jump");
                if k + 1 < runs.len() {
                    assert_eq!(run.last().map(|p| p.1), Some(PI), "run {k} ends on +π");
                    assert_eq!(runs[k + 1][0].1, -PI, "run {} starts on −π", k + 1);
                    assert_eq!(run.last().map(|p| p.0), Some(runs[k + 1][0].0), "at one crossing time");
                }
            }
        }
        // Reaching −π exactly from above is no crossing and is drawn at −π, not +π.
        let (_, y) = wrapped_with_breaks(&[0.0, 1.0], &[-3.0, -PI]);
        assert_eq!(y, vec![-3.0, -PI]);
        let u = unwrapped(&logged);
        assert!(u.iter().zip(&ramp).all(|(a, b)| (a - b).abs() < 1e-9));
    }

    #[test]
    fn tick_labels_tell_close_ticks_apart() {
        // Ticks 1e-8 apart on values near 2.755e-4 need five significant digits.
        assert_ne!(tick_label(2.7546e-4, 1e-7), tick_label(2.7547e-4, 1e-7));
        assert_eq!(tick_label(0.0, 1.0), "0");
        assert_eq!(tick_label(2.0e-7, 4e-7), "2.0e-7");
    }

    #[test]
    fn writes_svg_and_png_and_refuses_other_names() {
        let dir = tempfile::tempdir().unwrap();
        let panel = Panel {
            y_label: "θ0 [rad]".into(),
            curves: vec![Curve { label: "a".into(), t: vec![0.0, 1.0, 2.0], y: vec![0.0, 1.0, 0.5] }],
        };
        for name in ["f.svg", "f.png"] {
            let path = dir.path().join(name);
            stacked(&path, "test", std::slice::from_ref(&panel), &Inputs::new()).unwrap();
            assert!(std::fs::metadata(&path).unwrap().len() > 1000, "{name}");
        }
        let svg = std::fs::read_to_string(dir.path().join("f.svg")).unwrap();
        assert!(svg.contains("θ0 [rad]"));
        assert!(stacked(&dir.path().join("f.pdf"), "x", &[panel], &Inputs::new()).is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2, "no temporary files left");
    }
}
